#include "can_port.hpp"

#include <chrono>
#include <cstring>
#include <deque>

#include <lcm/lcm-cpp.hpp>

#include "gg_lcm/can_batch_t.hpp"

#ifdef __linux__
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#endif

namespace gg::host {

namespace {

class LcmPort : public CanPort {
public:
    LcmPort(const std::string& channel, const std::string& url, std::int64_t node_id)
        : lcm_(url), channel_(channel), sender_(node_id) {
        if (lcm_.good()) lcm_.subscribe(channel_, &LcmPort::on_datagram, this);
    }
    void set_time_us(std::int64_t t) override { time_us_ = t; }
    bool good() const override { return const_cast<lcm::LCM&>(lcm_).good(); }
    void send(const bus::CanFrame& f) override { send_batch(&f, 1); }
    void send_batch(const bus::CanFrame* f, int n) override {
        if (n <= 0) return;
        batch_.utime = time_us_;
        batch_.sender = sender_;
        batch_.frames.resize(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            gg_lcm::can_frame_t& m = batch_.frames[static_cast<std::size_t>(i)];
            m.utime = time_us_;
            m.sender = sender_;
            m.id = static_cast<std::int32_t>(f[i].id);
            m.dlc = static_cast<std::int8_t>(f[i].dlc);
            std::memcpy(m.data, f[i].data, 8);
            m.is_error = false;
        }
        batch_.n_frames = static_cast<std::int16_t>(n);
        lcm_.publish(channel_, &batch_);
    }
    bool receive(bus::CanFrame& f, int timeout_ms) override {
        if (queue_.empty()) lcm_.handleTimeout(timeout_ms);
        while (queue_.empty()) {  // drain what is already there without waiting
            if (lcm_.handleTimeout(0) <= 0) break;
        }
        if (queue_.empty()) return false;
        f = queue_.front();
        queue_.pop_front();
        return true;
    }
    std::uint64_t malformed() const override { return malformed_; }
    lcm::LCM& lcm() { return lcm_; }
private:
    // Raw datagrams, decoded here: a datagram that is not a can_batch_t (wrong fingerprint, short
    // body, a frame with a dlc beyond 8) is counted and dropped, with one line on stderr for the
    // first and then one per 1000 (lcm-cpp's typed handler printed a line for every one).
    void on_datagram(const lcm::ReceiveBuffer* rbuf, const std::string&) {
        if (rx_batch_.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) {
            note_malformed("not a can_batch_t");
            return;
        }
        on_batch(rx_batch_);
    }
    void note_malformed(const char* why) {
        if (malformed_++ % 1000 == 0)
            std::fprintf(stderr, "glider_fw: dropped a malformed datagram on %s (%s); %llu so far\n", channel_.c_str(),
                         why, static_cast<unsigned long long>(malformed_));
    }
    void on_batch(const gg_lcm::can_batch_t& b) {
        if (b.sender == sender_) return;  // our own batch, looped back
        for (const gg_lcm::can_frame_t& m : b.frames) {
            if (m.dlc < 0 || m.dlc > 8) { note_malformed("frame dlc beyond 8"); return; }
        }
        for (const gg_lcm::can_frame_t& m : b.frames) {
            if (m.is_error) continue;
            bus::CanFrame f;
            f.id = static_cast<std::uint32_t>(m.id);
            f.dlc = static_cast<std::uint8_t>(m.dlc);
            std::memcpy(f.data, m.data, 8);
            queue_.push_back(f);
        }
    }
    lcm::LCM lcm_;
    std::string channel_;
    std::int64_t sender_ = 0;
    std::int64_t time_us_ = 0;
    std::deque<bus::CanFrame> queue_;
    gg_lcm::can_batch_t batch_{};  // reused: no allocation per step once grown
    gg_lcm::can_batch_t rx_batch_{};
    std::uint64_t malformed_ = 0;
};

#ifdef __linux__
class SocketCanPort : public CanPort {
public:
    explicit SocketCanPort(const std::string& iface) {
        fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
        if (fd_ < 0) return;
        ifreq ifr{};
        std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
        if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) { ::close(fd_); fd_ = -1; return; }
        sockaddr_can addr{};
        addr.can_family = AF_CAN;
        addr.can_ifindex = ifr.ifr_ifindex;
        if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) { ::close(fd_); fd_ = -1; }
    }
    ~SocketCanPort() override { if (fd_ >= 0) ::close(fd_); }
    bool good() const override { return fd_ >= 0; }
    void send(const bus::CanFrame& f) override {
        can_frame cf{};
        cf.can_id = f.id & CAN_SFF_MASK;
        cf.can_dlc = f.dlc;
        std::memcpy(cf.data, f.data, 8);
        (void)::write(fd_, &cf, sizeof(cf));
    }
    bool receive(bus::CanFrame& f, int timeout_ms) override {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, timeout_ms) <= 0) return false;
        can_frame cf{};
        if (::read(fd_, &cf, sizeof(cf)) != static_cast<ssize_t>(sizeof(cf))) return false;
        if (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) return false;
        f.id = cf.can_id & CAN_SFF_MASK;
        f.dlc = cf.can_dlc;
        std::memcpy(f.data, cf.data, 8);
        return true;
    }
private:
    int fd_ = -1;
};
#endif

}  // namespace

std::unique_ptr<CanPort> open_can_port(const std::string& spec, const std::string& lcm_url, std::int64_t node_id,
                                       std::string& error) {
    const auto colon = spec.find(':');
    const std::string kind = spec.substr(0, colon), name = colon == std::string::npos ? "" : spec.substr(colon + 1);
    if (name.empty()) { error = "--can needs KIND:NAME, e.g. lcm:CAN0 or socketcan:vcan0"; return nullptr; }
    std::unique_ptr<CanPort> port;
    if (kind == "lcm") port = std::make_unique<LcmPort>(name, lcm_url, node_id);
#ifdef __linux__
    else if (kind == "socketcan") port = std::make_unique<SocketCanPort>(name);
#endif
    else { error = "unknown CAN port kind '" + kind + "' (lcm or socketcan)"; return nullptr; }
    if (!port->good()) {
        error = kind == "lcm" ? "cannot open LCM (is multicast routed? see README: private network namespace)"
                              : "cannot open SocketCAN interface '" + name + "' (is it up? modprobe vcan?)";
        return nullptr;
    }
    return port;
}

}  // namespace gg::host

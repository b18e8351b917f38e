// A CAN port for the host build: LCM (batches of raw frames on a channel, interfaces/lcm/
// can_batch_t.lcm) or SocketCAN.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "frames.hpp"

namespace gg::host {

class CanPort {
public:
    virtual ~CanPort() = default;
    virtual bool good() const = 0;
    virtual void send(const bus::CanFrame& f) = 0;
    // Puts n frames on the bus at one instant, in order (LCM: one datagram; SocketCAN: n writes).
    virtual void send_batch(const bus::CanFrame* f, int n) {
        for (int i = 0; i < n; ++i) send(f[i]);
    }
    // Waits up to timeout_ms for one frame; false on timeout.
    virtual bool receive(bus::CanFrame& f, int timeout_ms) = 0;
    // Timestamp for the frames sent next (lockstep: sim time, so logs are reproducible).
    virtual void set_time_us(std::int64_t) {}
    // Datagrams (or frames) that could not be decoded, dropped and counted.
    virtual std::uint64_t malformed() const { return 0; }
};

// spec "lcm:CHANNEL" or "socketcan:IFACE"; lcm_url empty = LCM's default (LCM_DEFAULT_URL).
// node_id tags LCM frames so a node can drop its own (plant 1, firmware 2 by convention).
std::unique_ptr<CanPort> open_can_port(const std::string& spec, const std::string& lcm_url, std::int64_t node_id,
                                       std::string& error);

}  // namespace gg::host

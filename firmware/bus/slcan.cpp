#include "slcan.hpp"

namespace gg::bus {

namespace {
const char hex_digits[] = "0123456789ABCDEF";
int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}
}  // namespace

int slcan_format(const CanFrame& f, char* buf) {
    int n = 0;
    buf[n++] = 't';
    buf[n++] = hex_digits[(f.id >> 8) & 0x7u];
    buf[n++] = hex_digits[(f.id >> 4) & 0xFu];
    buf[n++] = hex_digits[f.id & 0xFu];
    const int dlc = f.dlc > 8 ? 8 : f.dlc;
    buf[n++] = hex_digits[dlc];
    for (int i = 0; i < dlc; ++i) {
        buf[n++] = hex_digits[f.data[i] >> 4];
        buf[n++] = hex_digits[f.data[i] & 0xFu];
    }
    buf[n++] = '\r';
    return n;
}

int SlcanParser::feed(char c, CanFrame& out) {
    if (c != '\r' && c != '\n') {
        if (len_ < static_cast<int>(sizeof(line_))) line_[len_++] = c; else overflow_ = true;
        return 0;
    }
    const int n = len_;
    const bool overflow = overflow_;
    len_ = 0;
    overflow_ = false;
    if (n == 0) return 0;
    if (overflow) { ++malformed_; return -1; }
    if (line_[0] != 't') return 2;  // open/close/bitrate commands: acknowledge
    if (n < 5) { ++malformed_; return -1; }
    int id = 0;
    for (int i = 1; i <= 3; ++i) {
        const int v = hexval(line_[i]);
        if (v < 0) { ++malformed_; return -1; }
        id = id * 16 + v;
    }
    if (id > 0x7FF) { ++malformed_; return -1; }  // 't' frames have 11-bit IDs (issue 11: 0x800.. lost their top bit)
    const int dlc = hexval(line_[4]);
    if (dlc < 0 || dlc > 8 || n != 5 + 2 * dlc) { ++malformed_; return -1; }
    out.id = static_cast<std::uint32_t>(id);
    out.dlc = static_cast<std::uint8_t>(dlc);
    for (int i = 0; i < dlc; ++i) {
        const int hi = hexval(line_[5 + 2 * i]), lo = hexval(line_[6 + 2 * i]);
        if (hi < 0 || lo < 0) { ++malformed_; return -1; }
        out.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    return 1;
}

}  // namespace gg::bus

#include "crc8.hpp"

namespace gg::bus {

namespace {
// Table-free bitwise CRC: 8 shifts a byte, ~80 instructions a frame; no 256-byte table in flash.
std::uint8_t update(std::uint8_t crc, std::uint8_t b) {
    crc = static_cast<std::uint8_t>(crc ^ b);
    for (int i = 0; i < 8; ++i)
        crc = static_cast<std::uint8_t>((crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1));
    return crc;
}
}  // namespace

std::uint8_t crc8_j1850(const std::uint8_t* data, int n, std::uint8_t crc) {
    for (int i = 0; i < n; ++i) crc = update(crc, data[i]);
    return crc;
}

std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data) {
    const std::uint8_t idb[2] = {static_cast<std::uint8_t>(id & 0xFFu), static_cast<std::uint8_t>((id >> 8) & 0xFFu)};
    return static_cast<std::uint8_t>(crc8_j1850(data, 7, crc8_j1850(idb, 2)) ^ 0xFFu);
}

}  // namespace gg::bus

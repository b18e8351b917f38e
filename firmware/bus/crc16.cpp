#include "crc16.hpp"

namespace gg::bus {

// Bitwise: a mission block is a few dozen bytes, once per upload; a table would cost 512 B of flash.
std::uint16_t crc16_ccitt(const std::uint8_t* data, int n, std::uint16_t crc) {
    for (int i = 0; i < n; ++i) {
        crc = static_cast<std::uint16_t>(crc ^ (data[i] << 8));
        for (int b = 0; b < 8; ++b)
            crc = static_cast<std::uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
    }
    return crc;
}

}  // namespace gg::bus

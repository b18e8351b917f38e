// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF), as interfaces/glider.dbc specifies for
// safety frames: over the 11-bit ID (two bytes, little-endian) and data bytes 0..6.
#pragma once

#include <cstdint>

namespace gg::bus {

std::uint8_t crc8_j1850(const std::uint8_t* data, int n, std::uint8_t crc = 0xFF);
std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data);

}  // namespace gg::bus

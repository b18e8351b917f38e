// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no xor-out): the mission block's
// CRC, as interfaces/glider.dbc specifies it (MISSION_HEADER.block_crc).
#pragma once

#include <cstdint>

namespace gg::bus {

std::uint16_t crc16_ccitt(const std::uint8_t* data, int n, std::uint16_t crc = 0xFFFFu);

}  // namespace gg::bus

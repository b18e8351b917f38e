// SLCAN (Lawicel) ASCII framing of classic CAN frames, so a python-can `slcan` bus can talk
// to the firmware over a UART: "tIIIL<data hex>\r" for an 11-bit frame.
#pragma once

#include <cstdint>

#include "frames.hpp"

namespace gg::bus {

// Writes "tIIILDD..\r" into buf (at least 22 bytes); returns its length.
int slcan_format(const CanFrame& f, char* buf);

// Byte-wise parser. feed() returns 1 when a frame is complete (in `out`), 0 while collecting,
// -1 for a malformed line (counted, discarded) and 2 for a command line the caller should
// acknowledge with "\r" (O, C, S, ... as python-can sends when it opens the port).
class SlcanParser {
public:
    int feed(char c, CanFrame& out);
    std::uint32_t malformed() const { return malformed_; }
private:
    char line_[32] = {};
    int len_ = 0;
    bool overflow_ = false;
    std::uint32_t malformed_ = 0;
};

}  // namespace gg::bus

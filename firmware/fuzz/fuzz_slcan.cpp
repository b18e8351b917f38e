// libFuzzer target: arbitrary bytes into the SLCAN parser (the flight image's UART). A parsed
// frame must have an 11-bit id and a dlc <= 8, and must survive a format/parse round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "slcan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    gg::bus::SlcanParser p;
    gg::bus::CanFrame f;
    for (std::size_t i = 0; i < size; ++i) {
        if (p.feed(static_cast<char>(data[i]), f) != 1) continue;
        if (f.id > 0x7FFu || f.dlc > 8) std::abort();
        char line[32];
        const int n = gg::bus::slcan_format(f, line);
        gg::bus::SlcanParser q;
        gg::bus::CanFrame g;
        int r = 0;
        for (int k = 0; k < n; ++k) r = q.feed(line[k], g);
        if (r != 1 || g.id != f.id || g.dlc != f.dlc || std::memcmp(g.data, f.data, f.dlc) != 0) std::abort();
    }
    return 0;
}

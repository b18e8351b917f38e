// Flight image: lockstep guidance over SLCAN on UART0 (python-can `slcan` talks to it).
#include "board.hpp"
#include "lockstep.hpp"
#include "slcan.hpp"

namespace {
std::uint32_t t0 = 0;
std::uint32_t cost(bool start) {
    if (start) { t0 = board::systick_now(); return 0; }
    const std::uint32_t ticks = (t0 - board::systick_now()) & 0x00FFFFFFu;
    return ticks * (1000000000u / board::core_hz);  // ns at the core clock
}
gg::Config config() {
    gg::Config c;
    return c;
}
gg::Lockstep lockstep(config(), cost);
gg::bus::SlcanParser parser;
}  // namespace

int main() {
    board::systick_start();
    board::uart_init();
    gg::bus::CanFrame in, out[gg::Lockstep::max_out];
    char line[24];
    for (;;) {
        char c;
        while (!board::uart_getc(c)) board::wait_for_interrupt();
        const int r = parser.feed(c, in);
        if (r == 2) board::uart_write("\r", 1);  // acknowledge open/bitrate commands
        if (r != 1) continue;
        const int n = lockstep.on_frame(in, out);
        for (int i = 0; i < n; ++i) board::uart_write(line, gg::bus::slcan_format(out[i], line));
    }
}

// mps2-an386 board support: FPU, SysTick, CMSDK UART0, semihosting. Registers from the
// ARMv7-M architecture manual and the CMSDK APB UART TRM.
#pragma once

#include <cstdint>

namespace board {

void semihost_write(const char* s);
[[noreturn]] void semihost_exit(int code);

void systick_start();                 // free-running 24-bit down-counter at the core clock
std::uint32_t systick_now();
inline constexpr std::uint32_t core_hz = 25000000u;   // mps2-an386 system clock
// Under QEMU -icount shift=0 one instruction takes 1 ns, so one 25 MHz tick is 40 instructions.
inline constexpr std::uint32_t instructions_per_tick = 40u;

void uart_init();
bool uart_getc(char& c);              // from the RX ring buffer (filled by the RX interrupt)
void uart_write(const char* s, int n);
void wait_for_interrupt();

}  // namespace board

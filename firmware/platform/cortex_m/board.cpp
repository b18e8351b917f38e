#include "board.hpp"

namespace board {

namespace {
inline volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
constexpr std::uint32_t SYST_CSR = 0xE000E010u, SYST_RVR = 0xE000E014u, SYST_CVR = 0xE000E018u;
constexpr std::uint32_t NVIC_ISER0 = 0xE000E100u;
constexpr std::uint32_t UART0 = 0x40004000u;
constexpr std::uint32_t U_DATA = UART0 + 0x00u, U_STATE = UART0 + 0x04u, U_CTRL = UART0 + 0x08u,
                        U_INT = UART0 + 0x0Cu, U_BAUDDIV = UART0 + 0x10u;
constexpr int ring_size = 512;
volatile char ring[ring_size];
volatile int head = 0, tail = 0;

int semihost(int op, const void* arg) {
    register int r0 asm("r0") = op;
    register const void* r1 asm("r1") = arg;
    asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
}  // namespace

void semihost_write(const char* s) { semihost(0x04, s); }  // SYS_WRITE0

void semihost_exit(int code) {
    // SYS_EXIT_EXTENDED (0x20) with ADP_Stopped_ApplicationExit carries the exit code to QEMU.
    const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(code)};
    semihost(0x20, block);
    semihost(0x18, reinterpret_cast<const void*>(0x20026u));  // SYS_EXIT fallback
    for (;;) {}
}

void systick_start() {
    reg(SYST_RVR) = 0x00FFFFFFu;
    reg(SYST_CVR) = 0u;
    reg(SYST_CSR) = 0x5u;  // processor clock, enabled, no interrupt
}
std::uint32_t systick_now() { return reg(SYST_CVR) & 0x00FFFFFFu; }

void uart_init() {
    reg(U_BAUDDIV) = 16u;           // irrelevant under QEMU, required non-zero by the TRM
    reg(U_CTRL) = 0x1u | 0x2u | 0x8u;  // TX enable, RX enable, RX interrupt enable
    reg(NVIC_ISER0) = 1u << 0;      // UART0 RX is IRQ 0
}

bool uart_getc(char& c) {
    if (head == tail) return false;
    c = ring[tail];
    tail = (tail + 1) % ring_size;
    return true;
}

void uart_write(const char* s, int n) {
    for (int i = 0; i < n; ++i) {
        while (reg(U_STATE) & 0x1u) {}  // TX buffer full
        reg(U_DATA) = static_cast<std::uint8_t>(s[i]);
    }
}

void wait_for_interrupt() { asm volatile("wfi"); }

extern "C" void uart0_rx_irq() {
    // Clear the flag before reading: a byte arriving in between then raises a new interrupt
    // (the other order loses it and freezes the link; see shared/notes).
    reg(U_INT) = 0x2u;
    while (reg(U_STATE) & 0x2u) {
        const char c = static_cast<char>(reg(U_DATA) & 0xFFu);
        const int next = (head + 1) % ring_size;
        if (next != tail) { ring[head] = c; head = next; }
    }
}

}  // namespace board

// newlib's assert() handler formats with fiprintf, which pulls in stdio and malloc: report
// through semihosting instead, with no allocation, and stop.
extern "C" [[noreturn]] void __assert_func(const char* file, int, const char*, const char* expr) {
    board::semihost_write("assertion failed: ");
    board::semihost_write(expr);
    board::semihost_write(" in ");
    board::semihost_write(file);
    board::semihost_write("\n");
    board::semihost_exit(4);
}

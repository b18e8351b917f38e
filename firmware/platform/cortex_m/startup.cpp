// Reset handler and vector table for the Cortex-M4F. The FPU is enabled before any float code.
#include <cstdint>

#include "board.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void uart0_rx_irq();

[[noreturn]] void Reset_Handler() {
    *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= (0xFu << 20);  // CPACR: CP10, CP11 full access
    asm volatile("dsb\n isb" ::: "memory");
    // The bounds are linker-defined symbols of one section each: comparing them is the point.
    // cppcheck-suppress comparePointers
    for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
    // cppcheck-suppress comparePointers
    for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
    // cppcheck-suppress comparePointers
    for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
    board::semihost_exit(main());
}

[[noreturn]] void Fault_Handler() {
    board::semihost_write("fault: hard fault or unexpected exception\n");
    board::semihost_exit(3);
}

void Default_Handler() {}

__attribute__((section(".isr_vector"), used)) void* const vector_table[16 + 32] = {
    &_estack, reinterpret_cast<void*>(Reset_Handler),
    reinterpret_cast<void*>(Fault_Handler), reinterpret_cast<void*>(Fault_Handler),   // NMI, HardFault
    reinterpret_cast<void*>(Fault_Handler), reinterpret_cast<void*>(Fault_Handler),   // MemManage, BusFault
    reinterpret_cast<void*>(Fault_Handler), nullptr, nullptr, nullptr, nullptr,      // UsageFault, reserved
    reinterpret_cast<void*>(Default_Handler), reinterpret_cast<void*>(Default_Handler), nullptr,  // SVC, DebugMon
    reinterpret_cast<void*>(Default_Handler), reinterpret_cast<void*>(Default_Handler),           // PendSV, SysTick
    reinterpret_cast<void*>(uart0_rx_irq),                                                         // IRQ 0: UART0 RX
};
}

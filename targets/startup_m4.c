/* SPDX-License-Identifier: MIT */
/*
 * Start-up code of the Cortex-M4F images: the vector table, the reset handler
 * (FPU on, .data copied, .bss zeroed, SysTick started, main called, exit via
 * semihosting) and a fault handler that reports and stops instead of hanging.
 */
#include <stdint.h>

#include "board.h"
#include "semihost.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern int main(void);

void wl_reset_handler(void);
void wl_fault_handler(void);
void wl_default_handler(void);

#define SCB_CPACR (*(volatile uint32_t *)0xe000ed88u)
#define SYST_CSR (*(volatile uint32_t *)0xe000e010u)
#define SYST_RVR (*(volatile uint32_t *)0xe000e014u)
#define SYST_CVR (*(volatile uint32_t *)0xe000e018u)

typedef void (*wl_vector_t)(void);

/* Initial stack pointer, reset, NMI, HardFault, MemManage, BusFault, UsageFault, reserved x4, SVC, DebugMon, reserved, PendSV, SysTick. */
__attribute__((section(".vectors"), used)) const wl_vector_t wl_vectors[16] = {
    (wl_vector_t)(uintptr_t)&__stack_top,
    wl_reset_handler,
    wl_default_handler,
    wl_fault_handler,
    wl_fault_handler,
    wl_fault_handler,
    wl_fault_handler,
    0, 0, 0, 0,
    wl_default_handler,
    wl_default_handler,
    0,
    wl_default_handler,
    wl_default_handler,
};

void wl_reset_handler(void)
{
    uint32_t *src, *dst;
    /* CP10 and CP11 full access: without this the first FPU instruction faults. */
    SCB_CPACR |= (0xfu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (src = &__data_load, dst = &__data_start; dst < &__data_end;) {
        *dst++ = *src++;
    }
    for (dst = &__bss_start; dst < &__bss_end;) {
        *dst++ = 0u;
    }
    board_systick_start();
    sh_exit(main());
}

void wl_fault_handler(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    sh_puts("\nFAULT exception ");
    sh_putu(ipsr & 0x1ffu);
    sh_puts("\n");
    sh_exit(3);
}

void wl_default_handler(void)
{
    sh_puts("\nFAULT unexpected interrupt\n");
    sh_exit(4);
}

void board_systick_start(void)
{
    SYST_RVR = BOARD_SYSTICK_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
}

uint32_t board_calibrate(uint32_t n)
{
    uint32_t t0, t1;
    t0 = board_systick();
    __asm__ volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    t1 = board_systick();
    return board_ticks(t0, t1);
}

#define STACK_PATTERN 0x5a5aa5a5u

static volatile uint32_t *paint_lo, *paint_hi;

__attribute__((noinline)) void board_stack_paint(void)
{
    volatile uint32_t *p;
    /* 64 bytes of margin below this function's own frame. */
    paint_hi = (volatile uint32_t *)((board_sp() - 64u) & ~(uintptr_t)3u);
    paint_lo = paint_hi - BOARD_PAINT_BYTES / 4u;
    for (p = paint_lo; p < paint_hi; p++) {
        *p = STACK_PATTERN;
    }
}

__attribute__((noinline)) uintptr_t board_stack_low(void)
{
    volatile uint32_t *p = paint_lo;
    while (p < paint_hi && *p == STACK_PATTERN) {
        p++;
    }
    return (uintptr_t)p;
}

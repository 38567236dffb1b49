/* SPDX-License-Identifier: MIT */
/*
 * Start-up and board of bench/footprint.py's Cortex-M0 speed image (QEMU microbit: an nRF51, Cortex-M0,
 * ARMv6-M, the instruction set of the M0+; no FPU, so the float library runs on libgcc's soft-float
 * helpers): the vector table, the reset handler (.data copied, .bss zeroed, SysTick started, main called,
 * exit via semihosting), a fault handler that reports, and targets/board.h's SysTick functions.
 * Under QEMU -icount shift=0 one instruction is one virtual nanosecond and the microbit's SysTick counts its
 * 16 MHz clock: 62.5 instructions a tick, which board_calibrate() measures.
 */
#include <stdint.h>

#include "board.h"
#include "semihost.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern int main(void);

void wl_m0_reset(void);
void wl_m0_fault(void);

#define SYST_CSR (*(volatile uint32_t *)0xe000e010u)
#define SYST_RVR (*(volatile uint32_t *)0xe000e014u)
#define SYST_CVR (*(volatile uint32_t *)0xe000e018u)

typedef void (*wl_vector_t)(void);

__attribute__((section(".vectors"), used)) const wl_vector_t wl_m0_vectors[16] = {
    (wl_vector_t)(uintptr_t)&__stack_top,
    wl_m0_reset,
    wl_m0_fault,
    wl_m0_fault,
    0, 0, 0, 0, 0, 0, 0,
    wl_m0_fault,
    0, 0,
    wl_m0_fault,
    wl_m0_fault,
};

void wl_m0_reset(void)
{
    uint32_t *src, *dst;
    for (src = &__data_load, dst = &__data_start; dst < &__data_end;) {
        *dst++ = *src++;
    }
    for (dst = &__bss_start; dst < &__bss_end;) {
        *dst++ = 0u;
    }
    board_systick_start();
    sh_exit(main());
}

void wl_m0_fault(void)
{
    sh_puts("\nFAULT on the Cortex-M0\n");
    sh_exit(3);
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
    __asm__ volatile(".syntax unified\n1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    t1 = board_systick();
    return board_ticks(t0, t1);
}

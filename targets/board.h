/* SPDX-License-Identifier: MIT */
/*
 * The board support of the Cortex-M4F images (QEMU mps2-an386): the SysTick
 * timer, used as the instruction counter of the benchmark, and stack painting,
 * used to measure the real stack depth of each call (including libm).
 *
 * Instruction counting: QEMU run with `-icount shift=0` advances its virtual
 * clock by exactly 1 ns per executed instruction, and the mps2 SysTick counts
 * the 25 MHz system clock of that virtual time, so one SysTick tick is 40
 * instructions.  The images do not assume the 40: board_calibrate() times a
 * loop of a known instruction count, and the tools divide by what it measured.
 * (The DWT cycle counter would be the natural choice on silicon; QEMU does
 * not model it.)
 */
#ifndef WL_BOARD_H
#define WL_BOARD_H

#include <stdint.h>

#define BOARD_SYSTICK_MASK 0x00ffffffu

/* Start SysTick free-running from the processor clock, no interrupt. */
void board_systick_start(void);

/* The current SysTick value (counts down, 24 bits). */
static inline uint32_t board_systick(void)
{
    return *(volatile const uint32_t *)0xe000e018u;
}

/* Ticks elapsed from t0 to t1 (two board_systick() readings, less than 2^24 ticks apart). */
static inline uint32_t board_ticks(uint32_t t0, uint32_t t1)
{
    return (t0 - t1) & BOARD_SYSTICK_MASK;
}

/* Run a loop of exactly 2 * n instructions (subs + bne) and return the ticks it took. */
uint32_t board_calibrate(uint32_t n);

/* The stack pointer. */
static inline uintptr_t board_sp(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

/* Fill the BOARD_PAINT_BYTES of unused stack below the current frame with a pattern.
 * Use:  sp = board_sp(); board_stack_paint(); f(...); depth = sp - board_stack_low(); */
#define BOARD_PAINT_BYTES 8192u
void board_stack_paint(void);
/* The lowest address overwritten since board_stack_paint (the deepest use). */
uintptr_t board_stack_low(void);

#endif

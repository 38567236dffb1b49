/* SPDX-License-Identifier: MIT */
/*
 * The start-up of bench/footprint.py's images, the same in the empty image and in every configuration:
 * Cortex-M (vector table: stack pointer and reset) or RISC-V (_start sets the stack pointer); the reset
 * calls main() and stays.  The images are linked and measured, not run: a board's start-up would also copy
 * .data and zero .bss, a fixed cost that is the same with and without wlgen.
 */
#include <stdint.h>

extern int main(void);
extern uint32_t fp_stack[256];
void fp_reset(void);

uint32_t fp_stack[256];

#if defined(__arm__)
__attribute__((section(".vectors"), used)) void *const fp_vectors[2] = { &fp_stack[256], (void *)fp_reset };

void fp_reset(void)
{
    (void)main();
    for (;;) {
    }
}
#elif defined(__riscv)
__attribute__((naked)) void fp_reset(void)
{
    __asm__ volatile("la sp, fp_stack + 1024\n\tcall main\n1:\tj 1b");
}
#else
#error "footprint_startup.c: Cortex-M or RISC-V"
#endif

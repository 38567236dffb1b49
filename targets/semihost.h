/* SPDX-License-Identifier: MIT */
/*
 * Minimal ARM semihosting for the Cortex-M test images (QEMU -semihosting):
 * console output and exit.  No libc stdio is used, so the images contain no
 * printf and the only float-to-text conversion is the exact hex dump below.
 */
#ifndef WL_SEMIHOST_H
#define WL_SEMIHOST_H

#include <stdint.h>

/* Write a NUL-terminated string to the host console (buffered until '\n' or full). */
void sh_puts(const char *s);
/* Write one character. */
void sh_putc(char c);
/* Write an unsigned integer in decimal. */
void sh_putu(uint32_t u);
/* Write the 32 bits of x as 8 lower-case hex digits (exact, no rounding). */
void sh_puthex(uint32_t x);
/* Write the bit pattern of a float as 8 hex digits. */
void sh_putf(float x);
/* Flush buffered output. */
void sh_flush(void);
/* Flush and end the emulation with the given status (0: success). */
void sh_exit(int status) __attribute__((noreturn));

#endif

/* SPDX-License-Identifier: MIT */
/* ARM semihosting (SYS_WRITE0, SYS_EXIT_EXTENDED) for the Cortex-M test images. */
#include "semihost.h"

#include <string.h>

#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static uint32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static char sh_buf[256];
static unsigned sh_len;

void sh_flush(void)
{
    if (sh_len > 0u) {
        sh_buf[sh_len] = '\0';
        (void)sh_call(SYS_WRITE0, sh_buf);
        sh_len = 0u;
    }
}

void sh_putc(char c)
{
    sh_buf[sh_len++] = c;
    if (c == '\n' || sh_len >= sizeof sh_buf - 1u) {
        sh_flush();
    }
}

void sh_puts(const char *s)
{
    while (*s != '\0') {
        sh_putc(*s++);
    }
}

void sh_putu(uint32_t u)
{
    char d[11];
    int n = 0;
    do {
        d[n++] = (char)('0' + (char)(u % 10u));
        u /= 10u;
    } while (u != 0u);
    while (n > 0) {
        sh_putc(d[--n]);
    }
}

void sh_puthex(uint32_t x)
{
    static const char hex[] = "0123456789abcdef";
    int s;
    for (s = 28; s >= 0; s -= 4) {
        sh_putc(hex[(x >> s) & 0xfu]);
    }
}

void sh_putf(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    sh_puthex(u);
}

void sh_exit(int status)
{
    /* ARMv7-M is a 32-bit target: SYS_EXIT_EXTENDED takes {reason, status}. */
    uint32_t block[2];
    sh_flush();
    block[0] = ADP_STOPPED_APPLICATION_EXIT;
    block[1] = (uint32_t)status;
    (void)sh_call(SYS_EXIT_EXTENDED, block);
    (void)sh_call(SYS_EXIT, (const void *)(uintptr_t)ADP_STOPPED_APPLICATION_EXIT); /* older hosts */
    for (;;) {
    }
}

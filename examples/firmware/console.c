/* console.c: see console.h. */
#include "console.h"

#ifdef FIRMWARE_SEMIHOSTING
#include "semihost.h" /* targets/semihost.h: SYS_WRITE0 and SYS_EXIT_EXTENDED */
static void out_char(char c) { sh_putc(c); }
void console_exit(int status) { sh_exit(status); }
#else
#include <stdio.h>
#include <stdlib.h>
static void out_char(char c) { putchar(c); }
void console_exit(int status)
{
    fflush(stdout);
    exit(status);
}
#endif

void console_puts(const char *s)
{
    while (*s) {
        out_char(*s++);
    }
}

void console_putu(unsigned long u)
{
    char buf[24];
    int n = 0;
    do {
        buf[n++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u > 0u);
    while (n > 0) {
        out_char(buf[--n]);
    }
}

void console_putfixed(float x, int decimals)
{
    unsigned long scale = 1u, v, whole, frac;
    int i;
    if (!(x == x)) {
        console_puts("nan");
        return;
    }
    for (i = 0; i < decimals; i++) {
        scale *= 10u;
    }
    if (x < 0.0f) {
        out_char('-');
        x = -x;
    }
    v = (unsigned long)(x * (float)scale + 0.5f);
    whole = v / scale;
    frac = v % scale;
    console_putu(whole);
    out_char('.');
    for (scale /= 10u; scale > 0u; scale /= 10u) {
        out_char((char)('0' + (int)(frac / scale % 10u)));
    }
}

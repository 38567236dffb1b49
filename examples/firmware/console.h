/*
 * console.h: text output of the example firmware without printf: on the host through stdio, on the
 * emulated Cortex-M4F through semihosting (the debugger's console; a UART on a real board).
 */
#ifndef CONSOLE_H
#define CONSOLE_H

void console_puts(const char *s);
/* x with `decimals` digits after the point (|x| < 2^31 / 10^decimals), e.g. -0.123456. */
void console_putfixed(float x, int decimals);
void console_putu(unsigned long u);
/* Flush and end the program with this status (0: success). */
void console_exit(int status);

#endif

/* SPDX-License-Identifier: MIT */
/* A stub of the board the README's main.c drives (tests/test_readme.py): ideal motors (a set-point is reached at
 * once), a simulated 1 kHz clock, a fixed twist (TWIST_VX, TWIST_VY, TWIST_WZ) sent every 100 ms; after
 * BOARD_TICKS ticks it prints the last set-points, one wheel a line, and exits. */
#ifndef BOARD_H
#define BOARD_H
#include "wl_common.h"

wl_time_t board_micros(void);
void board_wait_tick(void);
int board_twist(float *vx, float *vy, float *wz);
wl_hal_t board_motors(void);
void board_fault(wl_status_t why);

#endif

/* SPDX-License-Identifier: MIT */
/*
 * The cross-check image: runs a fixed table of commands through one vehicle's
 * generated C on the target and prints every result bit-exactly (floats as
 * their 32-bit patterns in hex) over semihosting, for tests/test_targets.py to
 * compare with the host C and the Python backend.
 *
 * Built once per vehicle, like tests/c/test_api.c:
 *     -DVEH=rocky8 -DVEH_U=ROCKY8 (targets/wl_veh.h)
 * plus a commands.h written by targets/m4image.py (the table wl_cmds[] and the
 * previous-steer rows wl_prevs[][VEH_N]).  The vehicle is used only through
 * its public header.
 *
 * Output, one line each:
 *     R <index> <status> V <steer x N> <speed x N> <scale>
 *     R <index> <status> S <count> <pose x 3> <cost> then per segment:
 *         <mode> <steer x N> <drive x N> <twist x 3> <length> <heading> <icr x 2> <icr_valid>
 *     STACK <op> <bytes>     deepest stack use of the op over the table (stack painting)
 *     END
 */
#include "wl_veh.h"

#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "semihost.h"


enum { OP_VELOCITY, OP_ARC, OP_TURN, OP_CRAB, OP_MOVE, OP_MOVE_POSE, OP_TWO_ARC, OP_COUNT };

typedef struct {
    int op;
    float a, b, c;
    int prev; /* row of wl_prevs, or -1 for NULL */
} wl_cmd_t;

#include "commands.h"

static const char *const op_names[OP_COUNT] = { "velocity", "arc", "turn", "crab", "move", "move_pose", "two_arc" };

static void put_reals(const wl_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        sh_putc(' ');
        sh_putf(x[i]);
    }
}

static void put_int(int x)
{
    sh_putc(' ');
    if (x < 0) {
        sh_putc('-');
        x = -x;
    }
    sh_putu((uint32_t)x);
}

static F(sequence_t) seq;
static F(wheel_cmd_t) cmd;

int main(void)
{
    uint32_t depth[OP_COUNT] = { 0 };
    int used[OP_COUNT] = { 0 };
    int i, k;
    for (i = 0; i < WL_N_CMDS; i++) {
        const wl_cmd_t *c = &wl_cmds[i];
        const wl_real_t *prev = c->prev >= 0 ? wl_prevs[c->prev] : NULL;
        wl_status_t st = WL_EINVAL;
        uintptr_t sp, low;
        sp = board_sp();
        board_stack_paint();
        switch (c->op) {
        case OP_VELOCITY:
            st = F(velocity)(c->a, c->b, c->c, prev, &cmd);
            break;
        case OP_ARC:
            st = F(arc)(c->a, c->b, prev, &seq);
            break;
        case OP_TURN:
            st = F(turn)(c->a, prev, &seq);
            break;
        case OP_CRAB:
            st = F(crab)(c->a, c->b, prev, &seq);
            break;
        case OP_MOVE:
            st = F(move)(c->a, c->b, prev, &seq);
            break;
        case OP_MOVE_POSE:
            st = F(move_pose)(c->a, c->b, c->c, prev, &seq);
            break;
        case OP_TWO_ARC:
            st = F(two_arc)(c->a, c->b, c->c, prev, &seq);
            break;
        default:
            sh_puts("bad op\n");
            return 1;
        }
        low = board_stack_low();
        if (sp - low > depth[c->op]) {
            depth[c->op] = (uint32_t)(sp - low);
        }
        used[c->op] = 1;
        sh_putc('R');
        put_int(i);
        put_int((int)st);
        if (c->op == OP_VELOCITY) {
            sh_puts(" V");
            put_reals(cmd.steer, VEH_N);
            put_reals(cmd.speed, VEH_N);
            put_reals(&cmd.scale, 1);
        } else {
            sh_puts(" S");
            put_int((int)seq.count);
            put_reals(seq.pose, 3);
            put_reals(&seq.cost, 1);
            for (k = 0; k < (int)seq.count && k < (int)(sizeof seq.segment / sizeof seq.segment[0]); k++) {
                const F(segment_t) *g = &seq.segment[k];
                put_int((int)g->mode);
                put_reals(g->steer, VEH_N);
                put_reals(g->drive, VEH_N);
                put_reals(g->twist, 3);
                put_reals(&g->length, 1);
                put_reals(&g->heading, 1);
                put_reals(g->icr, 2);
                put_int(g->icr_valid);
            }
        }
        sh_putc('\n');
    }
    for (k = 0; k < OP_COUNT; k++) {
        if (used[k]) {
            sh_puts("STACK ");
            sh_puts(op_names[k]);
            put_int((int)depth[k]);
            sh_putc('\n');
        }
    }
    sh_puts("END\n");
    return 0;
}

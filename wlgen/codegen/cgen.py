"""C from a CasADi SX function's instruction list.

CasADi's own CodeGenerator writes double literals, calls double libm
(``sin``, ``atan2``), keeps a work array and checks every output pointer for
NULL; compiled as a float build for a Cortex-M that means double promotion
and soft-double calls.  This emitter walks the same SX algorithm (after
CasADi's common-subexpression elimination) and writes one straight-line
``static`` function per map: precision-neutral ``WL_C()`` literals and
``WL_*`` math macros, each work value a ``const`` local, no arrays, no branches
beyond the selections the expression itself asks for.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import casadi as cs

_BIN = {
    cs.OP_ADD: "({a} + {b})",
    cs.OP_SUB: "({a} - {b})",
    cs.OP_MUL: "({a} * {b})",
    cs.OP_DIV: "({a} / {b})",
    cs.OP_ATAN2: "WL_ATAN2({a}, {b})",
    cs.OP_POW: "WL_POW({a}, {b})",
    cs.OP_CONSTPOW: "WL_POW({a}, {b})",
    cs.OP_FMIN: "WL_FMIN({a}, {b})",
    cs.OP_FMAX: "WL_FMAX({a}, {b})",
    cs.OP_FMOD: "WL_FMOD({a}, {b})",
    cs.OP_COPYSIGN: "WL_COPYSIGN({a}, {b})",
    cs.OP_HYPOT: "WL_HYPOT({a}, {b})",
    cs.OP_LT: "WL_BOOL({a} < {b})",
    cs.OP_LE: "WL_BOOL({a} <= {b})",
    cs.OP_EQ: "WL_BOOL({a} == {b})",
    cs.OP_NE: "WL_BOOL({a} != {b})",
    cs.OP_AND: "WL_BOOL({a} != WL_C(0.0) && {b} != WL_C(0.0))",
    cs.OP_OR: "WL_BOOL({a} != WL_C(0.0) || {b} != WL_C(0.0))",
    cs.OP_IF_ELSE_ZERO: "({a} != WL_C(0.0) ? {b} : WL_C(0.0))",
}
_UN = {
    cs.OP_NEG: "(-{a})",
    cs.OP_SQ: "({a} * {a})",
    cs.OP_TWICE: "({a} + {a})",
    cs.OP_INV: "(WL_C(1.0) / {a})",
    cs.OP_SQRT: "WL_SQRT({a})",
    cs.OP_SIN: "WL_SIN({a})",
    cs.OP_COS: "WL_COS({a})",
    cs.OP_TAN: "WL_TAN({a})",
    cs.OP_ASIN: "WL_ASIN({a})",
    cs.OP_ACOS: "WL_ACOS({a})",
    cs.OP_ATAN: "WL_ATAN({a})",
    cs.OP_EXP: "WL_EXP({a})",
    cs.OP_LOG: "WL_LOG({a})",
    cs.OP_FABS: "WL_FABS({a})",
    cs.OP_FLOOR: "WL_FLOOR({a})",
    cs.OP_CEIL: "WL_CEIL({a})",
    cs.OP_NOT: "WL_BOOL({a} == WL_C(0.0))",
    cs.OP_SIGN: "WL_SIGN({a})",
    cs.OP_ASSIGN: "{a}",
}


def number(value: float) -> str:
    """The body of a WL_C() literal: the exact decimal of the double, never an integer form."""
    if not math.isfinite(value):
        raise ValueError(f"non-finite constant {value!r}")
    text = repr(float(value))
    return text if ("e" in text or "." in text) else text + ".0"


def literal(value: float) -> str:
    """A precision-neutral C constant; a negative one as a negated literal (WL_C pastes a suffix)."""
    return f"WL_C({number(value)})" if value >= 0 else f"(-WL_C({number(-value)}))"


def _ssa(fn: cs.Function, cname: str, literal_of):
    """(ops, names, reads, keep) of fn's instruction list in SSA form, dead values dropped."""
    n = fn.n_instructions()
    ops = [(fn.instruction_id(k), fn.instruction_input(k), fn.instruction_output(k), k) for k in range(n)]
    # Work slots are reused by CasADi; give every write a fresh SSA name so each
    # value can be a const local and dead values can be dropped.
    version: dict[int, str] = {}
    names: list[str | None] = []  # per instruction: name of the value it defines (or None)
    reads: list[list[str]] = []  # per instruction: names it reads
    for op, ins, outs, k in ops:
        if op == cs.OP_OUTPUT:
            reads.append([version[ins[0]]])
            names.append(None)
            continue
        if op == cs.OP_CONST:
            # Constants are written in place: a literal reads better than a name.
            reads.append([])
            version[outs[0]] = literal_of(fn.instruction_constant(k))
            names.append(None)
            continue
        if op == cs.OP_INPUT:
            reads.append([])
        elif op in _BIN:
            reads.append([version[ins[0]], version[ins[1]]])
        elif op in _UN:
            reads.append([version[ins[0]]])
        else:
            raise NotImplementedError(f"{cname}: CasADi operation {op} has no C form in wlgen")
        nm = f"t{k}"
        version[outs[0]] = nm
        names.append(nm)
    live = set()
    keep = [False] * n
    for k in range(n - 1, -1, -1):
        op = ops[k][0]
        if op == cs.OP_OUTPUT or (names[k] is not None and names[k] in live):
            keep[k] = True
            live.update(reads[k])
    return ops, names, reads, keep


def emit_function(fn: cs.Function, cname: str, doc: str, storage: str = "static") -> str:
    """``<storage> void cname(inputs..., outputs...)`` computing ``fn``."""
    ops, names, reads, keep = _ssa(fn, cname, literal)
    params = []
    for i in range(fn.n_in()):
        params.append(f"const wl_real_t *{fn.name_in(i)}")
    for i in range(fn.n_out()):
        params.append(f"wl_real_t *{fn.name_out(i)}_out")
    lines = [f"/* {doc} */", f"{storage} void {cname}({', '.join(params)})", "{"]
    uses_input = set()
    # x / sin x with that sin read nowhere else: WL_XCSC(x) (float: a polynomial, no sin, no division)
    n_reads: dict[str, int] = {}
    for k in range(len(ops)):
        if keep[k]:
            for r in reads[k]:
                n_reads[r] = n_reads.get(r, 0) + 1
    sin_of = {names[k]: k for k, (op, *_) in enumerate(ops) if keep[k] and op == cs.OP_SIN}
    xcsc, dropped = {}, set()
    for k, (op, *_) in enumerate(ops):
        if keep[k] and op == cs.OP_DIV and reads[k][1] in sin_of:
            j = sin_of[reads[k][1]]
            if reads[j][0] == reads[k][0] and n_reads[names[j]] == 1:
                xcsc[k] = f"WL_XCSC({reads[k][0]})"
                dropped.add(j)
    # sin and cos of the same value: one WL_SINCOS (one range reduction), written where the first is
    trig: dict[str, dict[int, int]] = {}  # argument name -> {op: instruction}
    for k, (op, _ins, _outs, _) in enumerate(ops):
        if keep[k] and k not in dropped and op in (cs.OP_SIN, cs.OP_COS):
            trig.setdefault(reads[k][0], {}).setdefault(op, k)
    fused = {}  # instruction -> the line that defines both, or "" for the second of a pair
    for arg, by_op in trig.items():
        if len(by_op) == 2:
            ks, kc = by_op[cs.OP_SIN], by_op[cs.OP_COS]
            first, second = min(ks, kc), max(ks, kc)
            fused[first] = f"    wl_real_t {names[ks]}, {names[kc]};\n    WL_SINCOS({arg}, &{names[ks]}, &{names[kc]});"
            fused[second] = ""
    for k, (op, ins, outs, _) in enumerate(ops):
        if not keep[k] or op == cs.OP_CONST:
            continue
        if k in dropped:
            continue
        if k in fused:
            if fused[k]:
                lines.append(fused[k])
            continue
        if op == cs.OP_OUTPUT:
            lines.append(f"    {fn.name_out(outs[0])}_out[{outs[1]}] = {reads[k][0]};")
            continue
        if op == cs.OP_INPUT:
            expr = f"{fn.name_in(ins[0])}[{ins[1]}]"
            uses_input.add(ins[0])
        elif k in xcsc:
            expr = xcsc[k]
        elif op in _BIN:
            expr = _BIN[op].format(a=reads[k][0], b=reads[k][1])
        else:
            expr = _UN[op].format(a=reads[k][0])
        lines.append(f"    const wl_real_t {names[k]} = {expr};")
    for i in range(fn.n_in()):
        if i not in uses_input:
            lines.insert(3, f"    (void){fn.name_in(i)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# The same instruction list rendered as Python (the Python 2-arc planner's maps)
# ---------------------------------------------------------------------------


def _py_div(a, b):
    try:
        return a / b
    except ZeroDivisionError:
        return math.nan if a == 0.0 or math.isnan(a) else math.copysign(math.inf, a) * math.copysign(1.0, b)


def _py_sqrt(a):
    return math.sqrt(a) if a >= 0.0 else math.nan


def _py_fmin(a, b):
    return b if math.isnan(a) else (a if math.isnan(b) else min(a, b))


def _py_fmax(a, b):
    return b if math.isnan(a) else (a if math.isnan(b) else max(a, b))


_PY_BIN = {
    cs.OP_ADD: "({a} + {b})",
    cs.OP_SUB: "({a} - {b})",
    cs.OP_MUL: "({a} * {b})",
    cs.OP_DIV: "_div({a}, {b})",
    cs.OP_ATAN2: "_m.atan2({a}, {b})",
    cs.OP_FMIN: "_fmin({a}, {b})",
    cs.OP_FMAX: "_fmax({a}, {b})",
    cs.OP_COPYSIGN: "_m.copysign({a}, {b})",
    cs.OP_HYPOT: "_m.hypot({a}, {b})",
    cs.OP_LT: "float({a} < {b})",
    cs.OP_LE: "float({a} <= {b})",
    cs.OP_EQ: "float({a} == {b})",
    cs.OP_NE: "float({a} != {b})",
    cs.OP_AND: "float({a} != 0.0 and {b} != 0.0)",
    cs.OP_OR: "float({a} != 0.0 or {b} != 0.0)",
    cs.OP_IF_ELSE_ZERO: "({b} if {a} != 0.0 else 0.0)",
}
_PY_UN = {
    cs.OP_NEG: "(-{a})",
    cs.OP_SQ: "({a} * {a})",
    cs.OP_TWICE: "({a} + {a})",
    cs.OP_INV: "_div(1.0, {a})",
    cs.OP_SQRT: "_sqrt({a})",
    cs.OP_SIN: "_m.sin({a})",
    cs.OP_COS: "_m.cos({a})",
    cs.OP_TAN: "_m.tan({a})",
    cs.OP_ATAN: "_m.atan({a})",
    cs.OP_EXP: "_m.exp({a})",
    cs.OP_FABS: "abs({a})",
    cs.OP_FLOOR: "float(_m.floor({a}))",
    cs.OP_CEIL: "float(_m.ceil({a}))",
    cs.OP_NOT: "float({a} == 0.0)",
    cs.OP_ASSIGN: "{a}",
}


def python_function(fn: cs.Function) -> Callable[..., Any]:
    """A plain-Python callable computing ``fn`` from the same SX instruction list as the C.

    Arguments: one float (scalar input) or sequence of floats per input; result: a tuple with
    one float (scalar output) or list per output.  The Python planner calls its maps a few
    hundred times a solve, where a ``casadi.Function`` call costs several microseconds; this
    rendering evaluates the identical graph (tests compare it with ``casadi.Function``).
    """
    ops, names, reads, keep = _ssa(fn, fn.name(), lambda v: repr(float(v)))
    scalar_in = [fn.sparsity_in(i).numel() == 1 for i in range(fn.n_in())]
    sizes_out = [fn.sparsity_out(i).numel() for i in range(fn.n_out())]
    args = [f"i{i}" for i in range(fn.n_in())]
    lines = [f"def {fn.name()}({', '.join(args)}):"]
    for i in range(fn.n_out()):
        lines.append(f"    o{i} = [0.0] * {sizes_out[i]}")
    for k, (op, ins, outs, _) in enumerate(ops):
        if not keep[k] or op == cs.OP_CONST:
            continue
        if op == cs.OP_OUTPUT:
            lines.append(f"    o{outs[0]}[{outs[1]}] = {reads[k][0]}")
            continue
        if op == cs.OP_INPUT:
            expr = f"i{ins[0]}" if scalar_in[ins[0]] else f"i{ins[0]}[{ins[1]}]"
        elif op in _PY_BIN:
            expr = _PY_BIN[op].format(a=reads[k][0], b=reads[k][1])
        elif op in _PY_UN:
            expr = _PY_UN[op].format(a=reads[k][0])
        else:
            raise NotImplementedError(f"{fn.name()}: CasADi operation {op} has no Python form in wlgen")
        lines.append(f"    {names[k]} = {expr}")
    outs = [f"o{i}[0]" if sizes_out[i] == 1 else f"o{i}" for i in range(fn.n_out())]
    lines.append(f"    return ({', '.join(outs)}{',' if len(outs) == 1 else ''})")
    scope = {"_m": math, "_div": _py_div, "_sqrt": _py_sqrt, "_fmin": _py_fmin, "_fmax": _py_fmax}
    exec(compile("\n".join(lines) + "\n", f"<wlgen map {fn.name()}>", "exec"), scope)  # noqa: S102
    made: Callable[..., Any] = scope[fn.name()]  # type: ignore[assignment]
    return made

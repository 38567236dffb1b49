"""The stack bounds the headers state (python3 -m wlgen.tools.stack): they hold for the example vehicles, random
valid ones and the largest a file may describe, in every configuration the docs allow, and they are not far
above what the code takes; the analysis itself on programs of known shape, and against stack painting on the
emulated Cortex-M4F; `wlgen size` gives the same figures; docs/targets.md is the one page with the figures.

The figures: gcc's own frames (-fstack-usage, -fcallgraph-info=su) summed along the deepest path of the call
graph (wlgen/tools/stack.py).  Run time: about 2.5 CPU minutes (the library once per configuration; 4
minutes on a shared 2-core machine).
"""

from __future__ import annotations

import re
import sys
import textwrap

import pytest

from conftest import ROOT, VEHICLE_FILES, need
from wlgen.codegen.cbuild import BuildError
from wlgen.tools import stack, toolchains

sys.path.insert(0, str(ROOT / "tests" / "repro"))
from generate_all import random_vehicles  # noqa: E402

#: The largest vehicle a file may describe (32 wheels, WL_MAX_WHEELS), 28 of them steered: the per-wheel
#: arrays and the unrolled steer choice at their largest.
WIDE = (
    "name: wide32\nwheel_diameter: 0.3\naxles:\n"
    + "".join(
        f"  - x: {x}\n    steered: {'false' if i == 3 else 'true'}\n"
        f"    wheels: [{-1.1 + 0.013 * i:.3f}, {-0.4 - 0.05 * i:.3f}, {0.45 + 0.07 * i:.3f}, {1.0 + 0.02 * i:.3f}]\n"
        for i, x in enumerate((2.1, 1.5, 0.9, 0.3, -0.3, -0.9, -1.5, -2.1))
    )
    + "limits:\n  steer: [-0.7, 0.9]\n  steer_rate: 1.0\n  wheel_speed: 1.0\n  wheel_accel: 1.0\n"
)

#: car4 with an odometry: noise model: the functions its covariance adds or changes (rt_step books it).
ODOMETRY = (ROOT / "vehicles" / "car4.yaml").read_text().replace("name: car4", "name: car4odo") + (
    "odometry: {wheel_noise: 0.02, steer_noise: 0.01}\n"
)


#: The configuration macros' builds the bounds must hold in too (a vehicle that needs a wheel module's code is
#: left out of the builds without it).
FEATURES = [
    ("WL_NO_TWO_ARC",),
    ("WL_NO_POSITION", "WL_NO_OWN_RANGES", "WL_NO_STEER_OFFSETS"),
    ("WL_NO_OWN_RANGES", "WL_NO_STEER_OFFSETS"),
]


def _toolchains():
    for t in toolchains.TARGETS.values():
        need(toolchains.probe(t), t.title)


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """Every configuration (caps: the vehicle's, the kink of the planner's buffers, the default) of the example
    vehicles, two random ones and WIDE, generated fresh from the templates."""
    _toolchains()
    from wlgen.codegen import emit_c
    from wlgen.frontend.model import load_vehicle, parse_vehicle

    tmp = tmp_path_factory.mktemp("stack")
    vs = [load_vehicle(str(p), f"vehicles/{p.name}") for p in VEHICLE_FILES]
    vs += [parse_vehicle(t, f"{k}.yaml") for k, t in random_vehicles(2, 2026).items()]
    vs.append(parse_vehicle(WIDE, "wide32.yaml"))
    vs.append(parse_vehicle(ODOMETRY, "car4odo.yaml"))
    assert max(v.n for v in vs) == 32
    for rel, text in emit_c.outputs(vs).items():
        (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp / rel).write_text(text)
    kink = int(re.search(r"#define WL_P2A_MAX_INTERVALS (\d+)", (tmp / "wl" / "wl_abi.h").read_text()).group(1)) - 1
    folders = [tmp / v.name for v in vs]
    cfgs = stack.configs(caps=["vehicle", str(kink), "default"])
    # the configuration macros (wl_common.h), in float (the firmware precision; the double figures stay the
    # default build's, to keep this file's time)
    cfgs += stack.configs(precisions=["float"], caps=["vehicle"], defines=FEATURES)
    measures = stack.Builder(tmp / "obj").measure(folders, cfgs)
    return {"examples": [v.name for v in vs[: len(VEHICLE_FILES)]], "measures": measures}


def test_headers_bound_every_public_function_in_every_configuration(measured):
    """Each public function's comment states its stack, the worst path never exceeds it (any vehicle, target,
    level, precision, cap), and somewhere it comes within SLACK of it (the figure describes the code)."""
    problems = stack.check(measured["measures"], stack.SLACK)
    assert not problems, "python3 -m wlgen.tools.stack generated/*/ prints the measurements:\n" + "\n".join(problems)


def test_the_planner_buffers_are_what_the_default_cap_costs(measured):
    """The 2-arc's stack with WL_P2A_ENDPOINT_CAP at its default (the 2.4 KB planner frame of issue 22) is
    stated: the bound at the default cap covers it, and the cap the vehicle needs takes most of it away."""
    ms = [m for m in measured["measures"] if m.vehicle == "car4" and m.cfg.target.name == "cortex-m4f"]
    by_cap = {}
    for m in ms:
        if m.cfg.opt == "-Os" and m.cfg.precision == "float" and not m.cfg.defines:
            by_cap[m.cfg.cap] = m.worst["car4_two_arc"].bytes
    bound = stack.bounds_of(ms[0].folder)["car4_two_arc"]["float"]
    assert by_cap["default"] > 2400  # the planner's own frame at the default cap: 2,456 bytes at -Os
    assert by_cap["default"] <= bound.at(stack.default_cap(ms[0].folder))
    assert by_cap["vehicle"] < by_cap["default"] / 2


def test_docs_table_is_the_measurement(measured):
    """docs/targets.md holds the stack figures (the output of the command beside it, within the slack the
    headers have), the header column exactly; docs/c-api.md links there instead of repeating them."""
    examples = [
        m
        for m in measured["measures"]
        if m.vehicle in measured["examples"] and not m.cfg.cap.isdigit() and not m.cfg.defines
    ]
    fresh = stack.format_summary(examples, markdown=True).splitlines()
    text = (ROOT / "docs" / "targets.md").read_text()
    assert "python3 -m wlgen.tools.stack generated/*/ --markdown" in text
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("| function ") and "header:" in ln)
    doc = lines[
        start : next(i for i in range(start, len(lines) + 1) if i == len(lines) or not lines[i].startswith("|"))
    ]
    cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in fresh]
    dcells = [[c.strip() for c in ln.strip("|").split("|")] for ln in doc]
    now = "\n".join(fresh)
    assert [r[0] for r in dcells] == [r[0] for r in cells], f"docs/targets.md: the stack table's rows; now:\n{now}"
    bad = []
    for want, got in zip(cells[2:], dcells[2:]):
        for i, (w, g) in enumerate(zip(want, got)):
            if i == len(want) - 2 or not w.isdigit():
                if w != g:
                    bad.append(f"{want[0]}: {g!r}, the command prints {w!r}")
            elif not g.isdigit() or abs(int(g) - int(w)) > stack.SLACK * int(w) + stack.SLACK_BYTES:
                bad.append(f"{want[0]}, {cells[0][i]}: {g}, the command prints {w}")
    assert not bad, "docs/targets.md's stack table is stale:\n" + "\n".join(bad) + f"\nnow:\n{now}"
    api = (ROOT / "docs" / "c-api.md").read_text()
    assert not re.search(r"(?is)\bstack\b[^|\n]{0,160}?\b\d{2,} (bytes|B)\b", api), (
        "docs/c-api.md repeats stack figures"
    )
    assert "targets.md#stack" in api


def test_wlgen_size_reports_the_same_stack(tmp_path):
    """`wlgen size` follows the calls through the vehicle's wheel map too (it stopped at the pointer, and gave
    rocky8_velocity 304 bytes on Cortex-M4F -Os where its path through velocity saturation takes 400)."""
    from wlgen.tools import size

    t = toolchains.TARGETS["cortex-m4f"]
    need(toolchains.probe(t), t.title)
    folder = ROOT / "generated" / "rocky8"
    rep = size.measure(folder, t, "-Os", tmp_path / "size")
    m = stack.Builder(tmp_path / "stack").measure(
        [folder], stack.configs(["cortex-m4f"], ["-Os"], ["float"], ["vehicle"])
    )[0]
    assert {fn: b for fn, (b, _, _) in rep.stack.items()} == {fn: m.worst[fn].bytes for fn in rep.stack}
    path = m.worst["rocky8_velocity"].path
    assert "rocky8_wheels" in path[path.index("wl_velocity_saturate") :]


# ------------------------------------------------------------------ the analysis on programs of known shape
_KNOWN = r"""
typedef int (*wheels_fn)(int);
typedef struct { wheels_fn wheels; } veh_t;
typedef struct { void *user; void (*steer_to)(void *user, int wheel); } hal_t;
int top(int x);
int drive(const hal_t *hal, int x);
static __attribute__((noipa)) int leaf_small(int x) { volatile char b[40]; b[x & 31] = 1; return b[3]; }
static __attribute__((noipa)) int leaf_big(int x) { volatile char b[400]; b[x & 255] = 1; return b[3]; }
static __attribute__((noipa)) int wheel_map(int x) { volatile char b[600]; b[x & 511] = 1; return b[1] + leaf_small(x); }
static const veh_t veh = { wheel_map };
static __attribute__((noipa)) int mid(const veh_t *v, int x)
{
    volatile char b[100];
    b[x & 63] = 1;
    return v->wheels(x) + leaf_big(x) + b[2];
}
int top(int x) { return mid(&veh, x) + leaf_small(x); }
int drive(const hal_t *hal, int x)
{
    volatile char b[50];
    b[x & 31] = 0;
    hal->steer_to(hal->user, b[1]);
    return b[2];
}
"""


def _analyse(tmp_path, code, opt="-O2", flags=()):
    src = tmp_path / "prog.c"
    src.write_text(textwrap.dedent(code))
    g = stack.Builder(tmp_path / "obj").compile(stack.HOST, opt, list(flags), tmp_path, src)
    return {stack.name_of(k): w for k, w in stack.worst_paths(g).items()}


def test_the_deepest_path_of_a_program_of_known_shape(tmp_path):
    """top -> mid -> (the wheel map through the descriptor's pointer) -> leaf_small is the deepest path: at
    least the 740 bytes of its arrays, little more; the HAL call is named, its frame not counted."""
    w = _analyse(tmp_path, _KNOWN)
    assert w["top"].path == ("top", "mid", "wheel_map", "leaf_small")
    assert 100 + 600 + 40 <= w["top"].bytes <= 100 + 600 + 40 + 4 * 64
    assert w["drive"].excluded == frozenset({"HAL"}) and 50 <= w["drive"].bytes <= 50 + 64


@pytest.mark.parametrize(
    "code, flags, why",
    [
        (
            "int f(int x);\nint g(int x);\nint f(int x) { volatile int b[4]; b[0] = x; return x > 0 ? 2 * g(x - 1) + b[0] : 0; }\n"
            "int g(int x) { volatile int b[4]; b[0] = x; return x > 1 ? 3 * f(x - 2) + b[0] : 1; }\n",
            (),
            "recursion",
        ),
        (
            "int f(int n);\nint f(int n) { volatile char *p = __builtin_alloca((unsigned long)n); p[0] = 1; return p[0]; }\n",
            (),
            "alloca",
        ),
        ("int f(int n);\nint f(int n) { volatile char b[n]; b[0] = 1; return b[0]; }\n", ("-Wno-vla",), "alloca"),
        ("int f(int (*cb)(int), int x);\nint f(int (*cb)(int), int x) { return cb(x) + 1; }\n", (), "pointer"),
        ("int mystery(int x);\nint f(int x);\nint f(int x) { return mystery(x) + 1; }\n", (), "no object"),
    ],
    ids=["recursion", "alloca", "vla", "unknown-pointer", "undefined-function"],
)
def test_refuses_what_it_cannot_bound(tmp_path, code, flags, why):
    with pytest.raises(stack.StackError, match=why):
        _analyse(tmp_path, code, "-O0", flags)


def test_a_vla_does_not_even_build(tmp_path):
    """The strict warning set every build uses refuses VLAs (-Wvla -Werror) before the analysis sees one."""
    with pytest.raises(BuildError, match="vla"):
        _analyse(tmp_path, "int f(int n);\nint f(int n) { volatile char b[n]; b[0] = 1; return b[0]; }\n", "-O0")


def test_the_command_line_names_what_it_refuses(tmp_path, capsys):
    """A folder whose code has no bound: exit 1 and the reason on one line."""
    gen = ROOT / "generated"
    for part in ("diff2", "wl"):
        dst = tmp_path / part
        dst.mkdir()
        for p in (gen / part).iterdir():
            dst.joinpath(p.name).write_text(p.read_text())
    rt = tmp_path / "diff2" / "diff2_runtime.c"
    rt.write_text(
        rt.read_text()
        + "\nint diff2_rt_depth(int n);\n"
        + "int diff2_rt_depth(int n) { volatile int b[2]; b[0] = n ? diff2_rt_depth(n - 1) : 0; return b[0] + b[1]; }\n"
    )
    code = stack.main(
        [str(tmp_path / "diff2"), "--target", "x86-64", "--opt", "Os", "--precision", "float", "--cap", "vehicle"]
    )
    err = capsys.readouterr().err
    assert code == 1 and "recursion" in err and len(err.strip().splitlines()) == 1, err


def test_a_bad_vehicle_file_is_one_line(tmp_path, capsys):
    """A vehicle file the parser refuses: `wlgen: error: FILE:LINE: ...`, exit 2, no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwheel_diameter: 0.3\n")
    assert stack.main([str(bad), "--target", "x86-64"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wlgen: error: {bad}:1: "), err


#: What newlib's float libm may add below a call on the M4 (sqrtf's errno path, fmodf; sinf and cosf only
#: beyond the library's own kernels' range): the static figures leave it out, stack painting counts it.
LIBM_ALLOWANCE = 128


@pytest.mark.parametrize("name", ["rocky8", "car4"])
def test_painted_stack_on_the_m4_stays_within_the_static_figure(name, tmp_path):
    """An independent measurement: stack painting on the emulated Cortex-M4F (targets/crosscheck_main.c, the
    deepest use of each operation over its command table, libm included) never exceeds the analysis's worst
    path for the same build (-O2, float, the vehicle's cap) by more than what libm may add."""
    sys.path.insert(0, str(ROOT / "targets"))
    import m4image
    from test_targets import crosscheck_commands

    need("; ".join(m4image.missing_tools()) or None, "Cortex-M4F image (arm-none-eabi-gcc, newlib, qemu-system-arm)")
    folder = ROOT / "generated" / name
    n = int(re.search(r"_N_WHEELS (\d+)", (folder / f"{name}.h").read_text()).group(1))
    elf = m4image.build_image(
        folder,
        ROOT / "targets" / "crosscheck_main.c",
        tmp_path / "img",
        headers={"commands.h": m4image.command_table(crosscheck_commands(name), n)},
        defines=m4image.vehicle_defines(name),
    )
    _, painted = m4image.parse_crosscheck(m4image.run_qemu(elf, timeout=120), n)
    cfg = stack.configs(["cortex-m4f"], ["-O2"], ["float"], ["vehicle"])
    worst = stack.Builder(tmp_path / "obj").measure([folder], cfg)[0].worst
    assert painted and set(painted) <= {s.split("_", 1)[1] for s in worst if s.startswith(name + "_")}
    over = {
        op: (d, worst[f"{name}_{op}"].bytes)
        for op, d in painted.items()
        if d > worst[f"{name}_{op}"].bytes + LIBM_ALLOWANCE
    }
    assert not over, f"painted above the static figure + {LIBM_ALLOWANCE} (painted, static): {over}"
    print(
        f"\n{name}: painted / static: "
        + ", ".join(f"{op} {d}/{worst[name + '_' + op].bytes}" for op, d in sorted(painted.items()))
    )

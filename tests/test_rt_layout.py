"""The ctypes mirrors in wlgen/abi.py have the C structs' layout, field by field.

The simulator and the C backend marshal through abi.py's ctypes layouts, written beside the C headers by
hand (csrc/wl_runtime.h's wl_rt_t, wl_common.h's wl_hal_t and wl_wheel_state_t, wl_kinematics.h's
wl_icr_set_t, wl_plan2arc.h's wl_p2a_stats_t and each generated vehicle's <name>_segment_t, _sequence_t,
_wheel_cmd_t and _runtime_t).  Here every field the ctypes declare, and every field of the structs it
holds, is compared with the C compiler's offsetof and sizeof (and the element size of arrays), in the
float and the double build on the host, and for the Cortex-M4F (arm-none-eabi-gcc's one-byte enums and
32-bit pointers, compile only: the numbers are read from its assembly).  The field names come from both
sides: the ctypes ``_fields_``, and the C structs' fields as clang's AST lists them, so a field added,
removed, renamed or moved on one side only fails.
"""

import ctypes
import json
import re
import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES, need_target, need_tools, vehicle
from wlgen import abi

CSRC = ROOT / "csrc"
GENERATED = ROOT / "generated"


def ctypes_layouts(real, ptr=None, enum_t=ctypes.c_int, host=True):
    """{C type name: ctypes Structure} of every mirrored struct, for one precision and target.

    host: also the structs whose ctypes hold host pointers (wl_hal_t, wl_icr_set_t, wl_p2a_stats_t)."""
    out = {}
    for name in VEHICLES:
        n = vehicle(name).n
        rt = abi.runtime_type(n, real, ptr, enum_t)
        seg, seq, cmd = (dict(rt._fields_)[f] for f in ("partial", "seq", "vel"))
        out.update(
            {f"{name}_runtime_t": rt, f"{name}_segment_t": seg, f"{name}_sequence_t": seq, f"{name}_wheel_cmd_t": cmd}
        )
    rt = out[f"{VEHICLES[0]}_runtime_t"]
    out["wl_rt_t"] = dict(rt._fields_)["core"]
    out["wl_wheel_state_t"] = dict(rt._fields_)["meas"]._type_
    if host:
        out["wl_hal_t"] = abi.hal_type(real)[0]
        out["wl_icr_set_t"] = abi.icr_set_type(real)
        out["wl_p2a_stats_t"] = abi.P2AStats
    return out


def expected(layouts):
    """[(label, C expression, value)]: sizeof each struct; per field (and per field of a struct it holds,
    by the member path) its offsetof, sizeof and, for arrays, the element's sizeof."""
    rows = []

    def walk(cname, S, prefix, base):
        for fname, ftype in S._fields_:
            path, field = f"{prefix}{fname}", getattr(S, fname)
            member = f"((({cname} *)0)->{path})"
            rows.append((f"{cname}.{path} offset", f"offsetof({cname}, {path})", base + field.offset))
            rows.append((f"{cname}.{path} size", f"sizeof{member}", field.size))
            if fname == "hal" and issubclass(ftype, ctypes.Array):
                # wl_rt_t's copy of the wl_hal_t, in ctypes an array of the target's pointers: element k is
                # the HAL's k-th member (user, then the callbacks in abi.HAL_CALLBACKS' order)
                members = ["user"] + [name for name, _ in abi.HAL_CALLBACKS]
                assert len(members) == ftype._length_
                step = ctypes.sizeof(ftype._type_)
                for k, m in enumerate(members):
                    rows.append(
                        (f"{cname}.{path}.{m} offset", f"offsetof({cname}, {path}.{m})", base + field.offset + k * step)
                    )
                    rows.append((f"{cname}.{path}.{m} size", f"sizeof{member}.{m}", step))
            elif issubclass(ftype, ctypes.Array):
                rows.append((f"{cname}.{path} element size", f"sizeof{member}[0]", ctypes.sizeof(ftype._type_)))
            elif issubclass(ftype, ctypes.Structure):
                walk(cname, ftype, f"{path}.", base + field.offset)

    for cname, S in layouts.items():
        rows.append((f"sizeof({cname})", f"sizeof({cname})", ctypes.sizeof(S)))
        walk(cname, S, "", 0)
    return rows


def probe_source(rows):
    """A C file whose wl_layout[] holds every row's value, in order; main prints them (hosted builds)."""
    includes = ["wl_runtime.h", "wl_plan2arc.h"] + [f"{n}/{n}_runtime.h" for n in VEHICLES]
    body = ",\n".join(f"    (unsigned long)({expr})" for _, expr, _ in rows)
    return (
        "#include <stddef.h>\n#include <stdio.h>\n"
        + "".join(f'#include "{h}"\n' for h in includes)
        + f"const unsigned long wl_layout[{len(rows)}] = {{\n{body}\n}};\n"
        "#ifndef WL_NO_MAIN\nint main(void) {\n    size_t i;\n"
        '    for (i = 0; i < sizeof wl_layout / sizeof wl_layout[0]; i++) printf("%lu\\n", wl_layout[i]);\n'
        "    return 0;\n}\n#endif\n"
    )


def include_flags(csrc=CSRC):
    """csrc/ first: the generated vehicles' headers include the library's from there, not generated/wl/."""
    return [f"-I{csrc}", f"-I{GENERATED}"]


def compare(rows, got):
    assert len(got) == len(rows)
    return [f"{label}: C {g}, ctypes {want}" for (label, _, want), g in zip(rows, got) if g != want]


@pytest.mark.parametrize("precision", ["float", "double"])
def test_every_field_has_the_ctypes_offset_and_size_on_the_host(precision, tmp_path):
    need_tools(["gcc"], "the host C compiler")
    real = ctypes.c_double if precision == "double" else ctypes.c_float
    rows = expected(ctypes_layouts(real))
    bad = compare(rows, host_layout(tmp_path, rows, precision))
    assert not bad, "abi.py's ctypes and the C headers disagree:\n" + "\n".join(bad)
    assert len(rows) > 300  # every struct of every vehicle, not a sample


def _assembly_words(asm: str, symbol: str) -> list:
    """The .word/.long/.quad values that follow symbol's label in gcc's -S output."""
    lines = asm.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.strip() == f"{symbol}:")
    out = []
    for ln in lines[start + 1 :]:
        m = re.match(r"\s*\.(word|long|quad|4byte|8byte)\s+(\d+)\s*$", ln)
        if not m:
            if ln.strip().startswith(".") and not out:
                continue
            break
        out.append(int(m.group(2)))
    return out


def test_every_field_has_the_ctypes_offset_and_size_on_cortex_m4f(tmp_path):
    """arm-none-eabi (AAPCS): one-byte enums, 32-bit pointers, float; compiled only, the values read back from
    the assembly of wl_layout[]."""
    t = need_target("cortex-m4f")
    rows = expected(ctypes_layouts(ctypes.c_float, ctypes.c_uint32, ctypes.c_uint8, host=False))
    src = tmp_path / "layout.c"
    src.write_text(probe_source(rows))
    asm = tmp_path / "layout.s"
    r = subprocess.run(
        [
            t.cc,
            "-std=c99",
            "-Wall",
            "-Werror",
            *t.flags(),
            "-DWL_NO_MAIN",
            "-O0",
            *include_flags(),
            "-S",
            str(src),
            "-o",
            str(asm),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    got = _assembly_words(asm.read_text(), "wl_layout")
    bad = compare(rows, got)
    assert not bad, "abi.py's ctypes and the C headers disagree on the Cortex-M4F:\n" + "\n".join(bad)


def c_struct_fields(tmp_path, names, csrc=CSRC):
    """{typedef name: [field names in order]} of the C structs, from clang's AST of the headers."""
    src = tmp_path / "fields.c"
    src.write_text(probe_source([]).replace("const unsigned long wl_layout[0] = {\n\n};\n", ""))
    r = subprocess.run(
        [
            "clang",
            "-std=c99",
            "-fsyntax-only",
            "-DWL_NO_MAIN",
            *include_flags(csrc),
            "-Xclang",
            "-ast-dump=json",
            str(src),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    records, typedefs = {}, {}
    for node in json.loads(r.stdout)["inner"]:
        if node.get("kind") == "RecordDecl" and node.get("tagUsed") == "struct" and "inner" in node:
            records[node["id"]] = [f["name"] for f in node["inner"] if f.get("kind") == "FieldDecl"]
        elif node.get("kind") == "TypedefDecl" and node.get("name") in names:
            owned = [
                m.group(1)
                for m in re.finditer(
                    r'"(?:ownedTagDecl|decl)":\{"id":"(0x[0-9a-f]+)"', json.dumps(node, separators=(",", ":"))
                )
            ]
            typedefs[node["name"]] = next((records[i] for i in owned if i in records), None)
    return typedefs


def test_the_c_structs_have_the_ctypes_fields(tmp_path):
    """The other direction: a field only the C has (or in another order) fails too."""
    need_tools(["clang"], "clang (its AST lists the C structs' fields)")
    layouts = ctypes_layouts(ctypes.c_float)
    fields = c_struct_fields(tmp_path, set(layouts))
    bad = []
    for cname, S in layouts.items():
        mine = [f for f, _ in S._fields_]
        if cname == "wl_hal_t":
            mine = ["user"] + [name for name, _ in abi.HAL_CALLBACKS]
        theirs = fields.get(cname)
        if theirs != mine:
            bad.append(f"{cname}: C {theirs}, ctypes {mine}")
    assert not bad, "\n".join(bad)


def host_layout(tmp_path, rows, precision="float", csrc=CSRC):
    src = tmp_path / "layout.c"
    src.write_text(probe_source(rows))
    exe = tmp_path / "layout"
    r = subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-Wall",
            "-Werror",
            *(["-DWL_DOUBLE"] if precision == "double" else []),
            *include_flags(csrc),
            str(src),
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return [int(x) for x in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]


def test_a_swapped_field_fails(tmp_path):
    """The check itself: wl_rt_t's state and error swapped in a copy of csrc/wl_runtime.h are reported by the
    offsets (both enums: the sizes agree) and by the field order."""
    need_tools(["gcc", "clang"], "the C compilers")
    copy = tmp_path / "csrc"
    shutil.copytree(CSRC, copy)
    h = copy / "wl_runtime.h"
    text = h.read_text()
    state = "    wl_state_t state;\n"
    error = re.search(r"    wl_status_t error;[^\n]*\n", text).group(0)
    assert text.count(state + error) == 1
    h.write_text(text.replace(state + error, error + state))
    rows = expected(ctypes_layouts(ctypes.c_float))
    bad = compare(rows, host_layout(tmp_path, rows, csrc=copy))
    labels = {b.split(":")[0] for b in bad}
    assert {"wl_rt_t.state offset", "wl_rt_t.error offset", f"{VEHICLES[0]}_runtime_t.core.state offset"} <= labels
    assert all(re.search(r"\.(state|error) offset$", x) for x in labels), bad
    fields = c_struct_fields(tmp_path, {"wl_rt_t"}, copy)["wl_rt_t"]
    assert fields.index("error") < fields.index("state")

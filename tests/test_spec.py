"""The key table (wlgen/frontend/spec.py): the JSON Schema `wlgen schema` prints and the validator (wlgen/frontend/model.py) agree on
every example vehicle and every file of tests/hostile/; docs/vehicle-file.md is rendered from the same table."""

import json
import math
import os
import re
import subprocess
import sys

import pytest
import yaml

# The [test] extra installs jsonschema: skipped without it on a developer machine, an import error under CI.
jsonschema = __import__("jsonschema") if os.environ.get("CI") else pytest.importorskip("jsonschema")
YAML = (
    __import__("ruamel.yaml", fromlist=["YAML"]) if os.environ.get("CI") else pytest.importorskip("ruamel.yaml")
).YAML

from conftest import ROOT
from wlgen.frontend import model, spec

FILES = sorted((ROOT / "vehicles").glob("*.yaml")) + sorted((ROOT / "tests" / "hostile").glob("*.yaml"))

#: Refusals the schema cannot express: rules across keys (a JSON Schema checks each value on its own).
ACROSS_KEYS = {
    "two wheels at the same place": "positions of two wheels compared",
    "already used by wheel": "wheel names unique over all axles",
    "axles at one x must agree on steering": "two axles compared",
    "it could not turn": "skid steering needs wheels at two y: a property of all wheels together",
    "too many wheels": "at most 32 wheels counted over all axles",
    "cannot tell its turns": "the vehicle's extent: the distances between all its wheels and R",
    "the file says": "steering: the class the axles give, compared with the one stated",
    "a steer range on a wheel of a fixed axle": "a wheel's own steer range, compared with its axle's steered",
    "needs a steered wheel": "steer_offset: the wheel's axle steered (axles[].steered), a key of another section",
    "half the distance to wheel": "steer_offset: bounded by the distances to the other wheels",
    "needs a vehicle of two wheels": "steer_offset: the number of wheels over all axles",
}

#: Refusals of the forms whose meaning differs between YAML 1.1 and 1.2 (010, 0b1, 1_000): a YAML 1.2 reader
#: gives them a number the schema may accept; the validator refuses them so that no reader misreads the file.
YAML_FORMS = ("YAML 1.1 reads",)


class NotJSON(Exception):
    """The file is no JSON document, so no schema can judge it (not UTF-8, not YAML, aliases, NaN, ...)."""


def _json(x):
    """YAML 1.2 data as JSON data, or NotJSON."""
    if isinstance(x, dict):
        if not all(isinstance(k, str) for k in x):
            raise NotJSON("a key that is not a string")
        return {k: _json(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        raise NotJSON("a number JSON cannot hold")
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    raise NotJSON(f"YAML type {type(x).__name__}")


def instance(path):
    """The YAML 1.2 reading an editor's YAML language server gives, as JSON data: ruamel.yaml's YAML 1.2 safe
    loader (independent of model.py's reading)."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
        for ev in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(ev, yaml.AliasEvent):
                raise NotJSON("an alias")
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise NotJSON(type(exc).__name__) from None
    reader = YAML(typ="safe", pure=True)
    reader.version = (1, 2)
    try:
        data = reader.load(text)
    except Exception as exc:  # any error of the reader: a duplicate key, a tag it cannot construct, ...
        raise NotJSON(type(exc).__name__) from None
    if data is None:
        raise NotJSON("empty")
    return _json(data)


VALIDATOR = jsonschema.Draft202012Validator(spec.schema())


def test_the_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(spec.schema())


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_schema_and_validator_agree(path):
    try:
        model.load_vehicle(str(path), path.name)
        refusal = None
    except model.VehicleError as exc:
        refusal = exc.message
    try:
        data = instance(path)
    except NotJSON:
        assert refusal is not None, "a file that is no JSON document was accepted"
        return
    errors = sorted(VALIDATOR.iter_errors(data), key=str)
    if refusal is None:
        assert errors == [], [e.message for e in errors]
    elif any(words in refusal for words in ACROSS_KEYS):
        assert errors == [], ("refused by a rule across keys only the validator checks", refusal)
    elif any(words in refusal for words in YAML_FORMS):
        return  # the validator refuses the form, whatever number a YAML 1.2 reader makes of it
    else:
        assert errors, f"the validator refuses ({refusal}) but the schema accepts"


def test_the_corpus_exercises_each_kind_of_agreement():
    kinds = {"accepted": 0, "refused": 0, "across": 0, "not json": 0}
    for path in FILES:
        try:
            data = instance(path)
        except NotJSON:
            kinds["not json"] += 1
            continue
        try:
            model.load_vehicle(str(path), path.name)
            kinds["accepted"] += 1
        except model.VehicleError as exc:
            kinds["across" if any(w in exc.message for w in ACROSS_KEYS) else "refused"] += 1
        del data
    assert kinds["accepted"] >= 15 and kinds["refused"] >= 60 and kinds["across"] >= 3 and kinds["not json"] >= 10, (
        kinds
    )


def test_schema_carries_units_defaults_and_bounds():
    s = spec.schema()
    d = s["properties"]["wheel_diameter"]
    assert d["x-unit"] == "m" and d["minimum"] == 1e-3 and d["maximum"] == 100 and "metres" in d["description"]
    steer = s["$defs"]["limits"]["properties"]["steer"]
    assert steer["default"] == pytest.approx([-math.pi / 2, math.pi / 2]) and steer["x-unit"] == "rad"
    assert s["$defs"]["control"]["properties"]["velocity_limit"]["enum"] == ["saturate", "refuse"]
    assert s["properties"]["version"]["const"] == 1 and s["required"] == ["name", "wheel_diameter", "axles"]


def test_wlgen_schema_prints_the_schema():
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "schema"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "" and json.loads(r.stdout) == spec.schema()


def test_a_section_added_to_the_table_reaches_validator_and_schema(monkeypatch):
    """The one step that adds a section: its entry in spec.SECTIONS (here a made-up `sensors:`)."""
    sensors = spec.Section(
        "sensors",
        "test section",
        (
            spec.Key(
                "mass", "number", "vehicle mass", unit="kg", default=10.0, minimum=0.1, maximum=1e4, positive=True
            ),
            spec.Key("model", "choice", "a choice", default="rigid", choices=("rigid", "slip")),
        ),
    )
    monkeypatch.setitem(spec.SECTIONS, "sensors", sensors)
    base = (ROOT / "vehicles" / "car4.yaml").read_text()
    v = model.parse_vehicle(base + "sensors:\n  mass: 250\n", "p.yaml")
    assert v.section("sensors")["mass"] == 250 and v.section("sensors")["model"] == "rigid"
    assert v.section("sensors").defaults == {"model"}
    with pytest.raises(model.VehicleError, match=r"sensors.mass: expected at most 10000 kg, found 1e9"):
        model.parse_vehicle(base + "sensors:\n  mass: 1e9\n", "p.yaml")
    with pytest.raises(model.VehicleError, match="sensors.model: expected one of rigid, slip"):
        model.parse_vehicle(base + "sensors:\n  model: soft\n", "p.yaml")
    s = spec.schema()
    assert s["$defs"]["sensors"]["properties"]["mass"]["maximum"] == 1e4
    assert s["properties"]["sensors"]["$ref"] == "#/$defs/sensors"
    data = yaml.safe_load(base)
    check = jsonschema.Draft202012Validator(s)
    assert check.is_valid({**data, "sensors": {"mass": 250}})
    assert not check.is_valid({**data, "sensors": {"mass": 1e9}})
    assert "sensors" in spec.markdown()


def test_slip_hints_only_where_the_slipped_unit_fits():
    d = spec.top().key("wheel_diameter")
    assert "millimetres" in spec.slip_hint(d, 200) and spec.slip_hint(d, 1e6) == ""
    steer = spec.LIMITS.key("steer")
    assert "degrees" in spec.slip_hint(steer, -52) and spec.slip_hint(steer, -500) == ""


def test_the_reference_is_fresh_and_documents_every_schema_key():
    doc = (ROOT / spec.DOC_PATH).read_text()
    assert doc == spec.markdown(), "run `python3 -m wlgen.tools.refresh`"

    def keys(obj):
        for name, sub in obj.get("properties", {}).items():
            yield name, sub
            yield from keys(sub)

    s = spec.schema()
    every = list(keys(s)) + [kv for d in s["$defs"].values() for kv in keys(d)]
    assert len(every) >= 15
    for name, sub in every:
        row = re.search(rf"^\| `{name}` \| [^\n]*$", doc, re.M)
        assert row, name
        for bound in ("minimum", "maximum"):
            if bound in sub and name != "steer":
                assert f"{sub[bound]:g}" in row.group(0), (name, bound)
        if "x-unit" in sub:
            assert f"| {sub['x-unit']} |" in row.group(0), name


_BASE = {
    "name": "rover",
    "wheel_diameter": "0.2",
    "x": "0.5",
    "steered": "true",
    "steering": "partially",  # the axles below: a steered one and a fixed one
    "wheels": None,
    "y": "0.3",
    "wname": "l",
    "limits": "{}",
    "control": "{}",
    "physics": "{}",
    "skid": "{}",
    "odometry": "{}",
    "version": "1",
}
_FILE = """name: {name}
wheel_diameter: {wheel_diameter}
axles:
  - x: {x}
    steered: {steered}
    wheels: {wheels}
  - x: -0.5
    wheels: [0.3, -0.3]
limits: {limits}
control: {control}
physics: {physics}
skid: {skid}
odometry: {odometry}
steering: {steering}
version: {version}
"""


def _file_with(sec, key, value):
    f = dict(_BASE)
    if key.kind == "axles":
        return f"name: rover\nwheel_diameter: 0.2\naxles: {value}\n"
    if sec.name == "":
        f[key.name] = value
    elif sec.name == "axles[]":
        f[key.name] = value
    elif sec.name == "axles[].wheels[]" and key.name in ("steer", "diameter"):  # on a wheel of the steered axle
        f["wheels"] = f"[{{y: {f['y']}, name: {f['wname']}, {key.name}: {value}}}, -0.3]"
    elif sec.name == "axles[].wheels[]":
        f[{"y": "y", "steer_offset": "offset"}.get(key.name, "wname")] = value
    else:
        f[sec.name] = f"{{{key.name}: {value}}}"
    if f["wheels"] is None:
        off = f", steer_offset: {f['offset']}" if "offset" in f else ""
        f["wheels"] = f"[{{y: {f['y']}, name: {f['wname']}{off}}}, -0.3]"
    return _FILE.format(**f)


EXAMPLES = [
    (sec, key, value, message)
    for sec in spec.tables()
    for key in sec.keys
    for value, message in spec.error_examples(sec, key)
]


def test_the_base_file_of_the_examples_is_valid():
    model.parse_vehicle(_file_with(spec.top(), spec.top().key("name"), "rover"), "e.yaml")


@pytest.mark.parametrize(
    "sec,key,value,message", EXAMPLES, ids=[f"{s.name or 'top'}.{k.name}={v}" for s, k, v, _ in EXAMPLES]
)
def test_every_documented_error_is_the_validators(sec, key, value, message):
    """docs/vehicle-file.md's error table: each value, written into a vehicle file, gives exactly that message."""
    with pytest.raises(model.VehicleError) as info:
        model.parse_vehicle(_file_with(sec, key, value), "e.yaml")
    assert info.value.message == message
    assert key.name in info.value.path or sec.name.startswith("axles[].wheels") or key.kind == "section"


def test_the_rules_across_keys_in_the_reference_are_the_corpus_messages():
    """Each rule the schema cannot express, as docs/vehicle-file.md quotes it, is what a hostile file gets, and each
    is one of the exclusions of the agreement test above."""
    doc = (ROOT / spec.DOC_PATH).read_text()
    section = doc.split("## Rules across keys", 1)[1].split("\n## ", 1)[0]
    quoted = re.findall(r"^- [^`]*`([^`]+)`", section, re.M)
    outcomes = (ROOT / "tests" / "hostile" / "outcomes.tsv").read_text()
    assert len(quoted) == len(ACROSS_KEYS)
    for message in quoted:
        assert message in outcomes, message
        assert sum(words in message for words in ACROSS_KEYS) == 1, message

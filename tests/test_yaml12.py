"""Vehicle files read as the YAML 1.2 core schema reads them (issue 22, points 1, 2 and 5).

The hostile corpus (tests/hostile/outcomes.tsv) holds the refused forms with their exact messages; this file
checks the values the accepted forms give, against what YAML 1.2 defines them to be."""

import pytest

from wlgen.frontend.model import VehicleError, parse_vehicle

BASE = """name: rover
wheel_diameter: {d}
axles:
  - x: {x}
    steered: {s}
    wheels: [{y}, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
"""


@pytest.mark.parametrize(
    "text, value",
    [
        ("0o17", 15.0),
        ("0x10", 16.0),
        ("+.5", 0.5),
        ("1e0", 1.0),
        ("1.", 1.0),
        ("-0.25", -0.25),
        ("1E-1", 0.1),
        ("!!float 1", 1.0),
        ("!!float '0.75'", 0.75),
        ("!!int 0o7", 7.0),
        ("!!int 12", 12.0),
        ("0", 0.0),
        ("017.5", 17.5),  # a leading zero in a float: 17.5 in both YAML versions
    ],
)
def test_numbers_have_their_yaml12_values(text, value):
    v = parse_vehicle(BASE.format(d="0.2", x=text, s="true", y="0.3"), "r.yaml")
    assert v.axles[0].x == value


@pytest.mark.parametrize(
    "text, value",
    [("true", True), ("True", True), ("TRUE", True), ("false", False), ("False", False), ("!!bool true", True)],
)
def test_booleans_have_their_yaml12_values(text, value):
    v = parse_vehicle(BASE.format(d="0.2", x="0.5", s=text, y="0.3"), "r.yaml")
    assert v.axles[0].steered is value


@pytest.mark.parametrize(
    "text, why",
    [
        ("010", "YAML 1.1 reads as the octal 8 and YAML 1.2 as 10"),
        ("-010", "octal -8"),
        ("1:30", "base-60"),
        ("0b1", "binary"),
        ("1__0", "without its '_'"),
        ("1_000.5", "without its '_'"),
        ("!!int 1.5", "not an integer"),
        ("!!float 0x10", "not a number"),
        ("!!int ''", "not an integer"),
        ("'1.5'", "the string '1.5'"),
        ("!!str 2", "the string '2'"),
        ("1" * 101, "101 characters"),
        ("1e-31", "magnitude at least 1e-30"),
        ("-5e-324", "magnitude at least 1e-30"),
        (".inf", "finite"),
    ],
)
def test_forms_yaml12_does_not_share_are_refused_with_why(text, why):
    with pytest.raises(VehicleError) as e:
        parse_vehicle(BASE.format(d="0.2", x=text, s="true", y="0.3"), "r.yaml")
    assert e.value.path == "axles[0].x" and e.value.line == 4 and why in e.value.message, e.value.message


@pytest.mark.parametrize("text", ["yes", "no", "on", "Off"])
def test_yaml11_booleans_are_refused(text):
    with pytest.raises(VehicleError) as e:
        parse_vehicle(BASE.format(d="0.2", x="0.5", s=text, y="0.3"), "r.yaml")
    assert "YAML 1.1 reads as a boolean and YAML 1.2 as a string" in e.value.message


def test_zero_offsets_stay_allowed():
    v = parse_vehicle(BASE.format(d="0.2", x="0.5", s="true", y="0"), "r.yaml")
    assert v.wheels[0].y == 0.0

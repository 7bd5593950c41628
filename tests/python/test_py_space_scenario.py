"""tether.Scenario with the space-tether tables ([[structure.quad]],
[electrodynamic], [[applied_force]], [severance], [retrieval], the skip rope
of [deployment]): from_toml / to_toml, to_dict / from_dict, set into arrays of
tables, pickling, and errors naming the key. Nothing here runs a simulation."""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import pytest

import tether

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli")

SPACE = """\
name = "space"
units = "si"

[simulation]
end_time = 20

[environment]
frame = "orbital"
mean_motion = 0.00113
atmosphere = "vacuum"

[release]
altitude = 0

[lead]
mass = 400000
area = 0
motion = "fixed"

[follower]
mass = 50
area = 0

[tether]
length = 100
linear_density = 0.01
diameter = 0.002
stiffness = 1e4
beads = 10

[reel]
radius = 0.1

[deployment]
method = "fully-deployed"
direction = [0, 0, -1]
skip_rope_speed = 0.3
skip_rope_direction = [0, 1, 0]

[[structure.quad]]
name = "solar panel"
corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]
thickness = 0.05
friction = 0.4

[[structure.quad]]
corners = [[-5, -5, -60], [5, -5, -60], [5, -5, -50], [-5, -5, -50]]
thickness = 0.1

[electrodynamic]
current = 2.0
magnetic_field = [0, 3e-5, 0]

[[applied_force]]
target = "follower"
force = [0, 0, 1.5]
start = 0
end = 2

[severance]
element = 5
time = 12.0
breaking_load = 200

[retrieval]
law = "rate"
start_time = 1
rate = 0.5
stop_line_out = 10
"""

SECTIONS = [
    "[[structure.quad]]",
    "[electrodynamic]",
    "[[applied_force]]",
    "[severance]",
    "[retrieval]",
    "skip_rope_speed",
]


@pytest.fixture
def space_file(tmp_path: Path) -> Path:
    p = tmp_path / "space.toml"
    p.write_text(SPACE)
    return p


def test_from_toml_to_toml_keeps_the_space_tables(space_file: Path) -> None:
    s = tether.Scenario.from_toml(space_file)
    assert s.warnings == []
    text = s.to_toml()
    for section in SECTIONS:
        assert section in text, section
    back = tether.Scenario.from_str(text, origin="again.toml", base_dir=s.base_dir)
    assert back.to_dict() == s.to_dict()
    assert tomllib.loads(text) == s.to_dict()
    d = s.to_dict()
    assert len(d["structure"]["quad"]) == 2
    assert d["structure"]["quad"][0]["name"] == "solar panel"
    assert d["applied_force"][0]["target"] == "follower"
    assert d["retrieval"]["law"] == "rate"
    assert d["deployment"]["skip_rope_direction"] == [0, 1, 0]


def test_from_dict_round_trip(space_file: Path) -> None:
    s = tether.Scenario.from_toml(space_file)
    again = tether.Scenario.from_dict(s.to_dict())
    assert again.to_dict() == s.to_dict()
    assert tether.Scenario.from_str(again.to_toml()).to_dict() == s.to_dict()


def test_set_and_get_in_arrays_of_tables(space_file: Path) -> None:
    s = tether.Scenario.from_toml(space_file)
    # Defaults of absent keys of an existing quad.
    assert s.get("structure.quad[1].friction") == 0.3
    assert s.get("structure.quad[1].restitution") == 0.5
    assert s.get("structure.quad[0].friction") == 0.4
    s.set("structure.quad[1].friction", 0.7)
    assert s.get("structure.quad[1].friction") == 0.7
    s.set("applied_force[0].end", 3)
    s.update({"retrieval.law": "torque", "retrieval.torque": 2.5})
    assert s.to_dict()["retrieval"]["torque"] == 2.5
    # The rate of the old law is kept in the document, ignored with a warning.
    assert any(w.startswith("retrieval.rate is ignored") for w in s.warnings)
    s.set(
        "applied_force",
        [
            {"target": "bead 2", "force": [0, 0, 1], "start": 0, "end": 1},
            {"target": "lead", "force": (1.0, 0.0, 0.0), "start": 1, "end": 2},
        ],
    )
    forces = s.to_dict()["applied_force"]
    assert [f["target"] for f in forces] == ["bead 2", "lead"]
    back = tether.Scenario.from_str(s.to_toml())
    assert back.to_dict() == s.to_dict()
    p = pickle.loads(pickle.dumps(s))
    assert p.to_dict() == s.to_dict()


def test_errors_name_the_key(space_file: Path) -> None:
    s = tether.Scenario.from_toml(space_file)
    with pytest.raises(tether.ScenarioError, match=r"structure\.quad\[0\]\.restitution"):
        s.set("structure.quad[0].restitution", 1.5)
    with pytest.raises(tether.ScenarioError, match="did you mean `friction`"):
        s.set("structure.quad[0].frction", 0.1)
    with pytest.raises(tether.ScenarioError, match=r"bead 0: expected a bead from 1 to 10"):
        s.set("applied_force[0].target", "bead 0")
    # A failed set leaves the scenario unchanged.
    assert s.to_dict()["applied_force"][0]["target"] == "follower"
    bad = space_file.with_name("bad.toml")
    bad.write_text(SPACE.replace("rate = 0.5\n", ""))
    with pytest.raises(tether.ScenarioError) as info:
        tether.Scenario.from_toml(bad)
    line = SPACE.splitlines().index("[retrieval]") + 1
    assert str(info.value).startswith(f"{bad}:{line}:1: retrieval.rate: missing required key")

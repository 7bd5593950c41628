"""tether.Scenario: reading from a file, a dict and text; set/update with the
same key paths and units as --set; to_toml / to_dict round trips; copies and
pickling."""

from __future__ import annotations

import copy
import pickle
import sys
from pathlib import Path

import pytest

import tether

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.toml"

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli")


def test_from_toml_properties() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    assert s.name == "quickstart"
    assert s.units == "si"
    assert s.output_rate == 50.0
    assert s.path == QUICKSTART
    assert s.base_dir == QUICKSTART.parent
    assert s.origin == str(QUICKSTART)
    assert s.description and "drogue" in s.description
    assert s.warnings == []
    assert "quickstart" in repr(s)
    # A str path works as well as a Path.
    assert tether.Scenario.from_toml(str(QUICKSTART)).name == "quickstart"


def test_get_and_set_in_scenario_units() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    assert s.get("tether.stiffness") == 50000.0
    assert s.get("release.velocity[0]") == 100.0
    assert s.get("name") == "quickstart"  # every kind of value (was None before)
    s.set("tether.stiffness", 1.0e4)
    assert s.get("tether.stiffness") == 1.0e4
    s.set("deployment.method", "all-out")
    assert s.to_dict()["deployment"]["method"] == "all-out"
    s.set("release.velocity", [120, 0, -5.5])
    assert s.get("release.velocity[2]") == -5.5
    # A failed set leaves the scenario unchanged.
    with pytest.raises(tether.ScenarioError):
        s.set("tether.stiffness", -1.0)
    assert s.get("tether.stiffness") == 1.0e4


def test_us_units_follow_set() -> None:
    # In a US scenario values are in ft, lbf, slug: 62500 lbf of EA.
    nominal = REPO / "scenarios" / "frost1999" / "nominal.toml"
    s = tether.Scenario.from_toml(nominal)
    assert s.units == "us"
    s.set("tether.stiffness", 1.0e4)
    assert s.get("tether.stiffness") == 1.0e4
    assert s.to_dict()["tether"]["stiffness"] == 1.0e4


def test_update_validates_once() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    # reel.law = line-out alone is invalid (it needs r1 and r2).
    with pytest.raises(tether.ScenarioError, match="r1"):
        s.set("reel.law", "line-out")
    s.update({"reel.law": "line-out", "reel.r1": 20, "reel.r2": 50})
    reel = s.to_dict()["reel"]
    assert (reel["law"], reel["r1"], reel["r2"]) == ("line-out", 20, 50)
    s.update([("tether.beads", 7)])
    assert s.get("tether.beads") == 7


def test_to_toml_reads_back_to_the_same_scenario() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.set("tether.beads", 12)
    text = s.to_toml()
    assert "--set tether.beads=12" in text  # the resolved header
    back = tether.Scenario.from_str(text, origin="again.toml", base_dir=s.base_dir)
    assert back.to_dict() == s.to_dict()
    assert tomllib.loads(text) == s.to_dict()
    r1 = tether.run(s, output_rate=5).summary
    r2 = tether.run(back, output_rate=5).summary
    r1.pop("wall_time_s")
    r2.pop("wall_time_s")
    assert r1 == r2


def test_from_dict() -> None:
    d = tomllib.loads(QUICKSTART.read_text())
    s = tether.Scenario.from_dict(d)
    assert s.name == "quickstart"
    assert s.origin == "<dict>"
    assert s.to_dict() == tether.Scenario.from_toml(QUICKSTART).to_dict()
    # Tuples, numpy numbers and arrays are accepted too.
    np = pytest.importorskip("numpy")
    d["release"]["velocity"] = np.array([90.0, 0.0, 0.0])
    d["tether"]["beads"] = np.int64(9)
    d["simulation"]["end_time"] = np.float64(2.0)
    d["name"] = "from-numpy"
    s = tether.Scenario.from_dict(d)
    assert s.get("release.velocity[0]") == 90.0
    assert s.get("tether.beads") == 9
    assert s.name == "from-numpy"
    with pytest.raises(TypeError):
        tether.Scenario.from_dict({"name": None})


def test_copy_and_pickle() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    c = s.copy()
    c.set("tether.beads", 5)
    assert s.get("tether.beads") == 20
    assert copy.copy(s).get("tether.beads") == 20
    assert copy.deepcopy(c).get("tether.beads") == 5
    p = pickle.loads(pickle.dumps(c))
    assert p.to_dict() == c.to_dict()
    assert p.base_dir == c.base_dir

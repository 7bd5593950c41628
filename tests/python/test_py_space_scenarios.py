"""The four shipped space-tether scenarios (scenarios/space/*.toml) run from
Python give what `tether run` writes: the same summary (but for
wall_time_s), the same events and the same contact table. For the
solar-panel swing (the collision Note's Fig. 3 case) the Python result also
goes through the Note's stages: contact with the wing's edge, face impacts
while in contact, release by sliding off the edge; and its contact arrays
agree with the contact table.

The command is $TETHER_BIN, else target/release/tether or target/debug/tether
of this repository.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pandas as pd
import pytest

import tether
from _helpers import REPO, run_cli

SCENARIOS = REPO / "scenarios" / "space"
NAMES = [
    "solar-panel-swing",
    "too-fast-retrieval",
    "skip-rope-retrieval",
    "severance-recoil",
    # The severance recoil against the example station, read from a mesh
    # (station.obj beside the scenario file; docs/space.md).
    "station-severance-recoil",
]


def without_wall_time(d: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v for k, v in d.items() if k != "wall_time_s"}


@pytest.mark.parametrize("name", NAMES)
def test_scenario_from_python_matches_the_cli(name: str, tmp_path: Path) -> None:
    path = SCENARIOS / f"{name}.toml"
    scenario = tether.Scenario.from_toml(path)
    assert scenario.name == name
    assert scenario.get("environment.mean_motion") == pytest.approx(0.00113)
    run_cli(path, tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    result = tether.run(scenario)
    py = result.summary
    assert set(py) == set(cli)
    assert without_wall_time(py) == without_wall_time(cli)
    assert [(t, k, d) for t, k, d in result.events] == [
        (e["time_s"], e["kind"], e["detail"]) for e in cli["events"]
    ]
    assert result.has_structure
    assert py["contacts"] >= 1
    csv = pd.read_csv(tmp_path / "cli" / "contacts.csv", engine="python")
    pd.testing.assert_frame_equal(result.contacts_to_pandas(), csv, check_exact=True)


def test_solar_panel_swing_stages_from_python() -> None:
    result = tether.run(tether.Scenario.from_toml(SCENARIOS / "solar-panel-swing.toml"))
    s = result.summary
    kinds = [k for _, k, _ in result.events]
    made = [t for t, k, _ in result.events if k == "contact-made"]
    released = [(t, d) for t, k, d in result.events if k == "contact-released"]
    impacts = [t for t, k, _ in result.events if k == "face-impact"]
    assert made and released and impacts, kinds
    assert made[0] == s["first_contact_time_s"]
    assert all(made[0] < t < released[0][0] for t in impacts)
    assert "slid off" in released[0][1]
    assert s["face_impacts"] == len(impacts)

    # The contact arrays: one row per active contact per sample, on the
    # wing's outer edge (x = 15 m, z = 4 m), sliding along it (y falls by
    # more than a metre to the edge's end, y = 2 m).
    c = result.contacts
    t = result.time
    index = np.searchsorted(t, c["time_s"])
    assert (t[index] == c["time_s"]).all()
    assert (np.bincount(index, minlength=len(t)) == result.active_contacts).all()
    assert np.allclose(c["point_x_m"], 15.0) and np.allclose(c["point_z_m"], 4.0)
    assert c["point_y_m"].max() - c["point_y_m"].min() > 1.0
    assert c["point_y_m"][-1] - 2.0 < 0.2
    assert c["sliding"].any()
    # The summary's largest force (taken at every step) bounds the samples'.
    force = np.sqrt(c["force_x_n"] ** 2 + c["force_y_n"] ** 2 + c["force_z_n"] ** 2)
    assert force.max() <= s["max_contact_force_n"] * (1 + 1e-12)
    # The follower never speeds up (the beads start at rest, vacuum).
    speed = np.linalg.norm(result.follower.velocity, axis=1)
    assert speed.max() <= speed[0] * (1 + 2e-3)


def test_station_mesh_is_read_relative_to_the_scenario_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A scenario naming a mesh finds it beside the scenario file, whatever
    the working directory; from text, beside ``base_dir``."""
    monkeypatch.chdir(tmp_path)
    path = SCENARIOS / "station-severance-recoil.toml"
    from_file = tether.Scenario.from_toml(path)
    assert from_file.get("structure.mesh") == "station.obj"
    text = path.read_text()
    from_text = tether.Scenario.from_str(text, base_dir=SCENARIOS)
    assert from_text.to_toml() == from_file.to_toml()
    with pytest.raises(tether.ScenarioError, match="station.obj"):
        tether.Scenario.from_str(text, base_dir=tmp_path)

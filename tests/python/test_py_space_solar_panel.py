"""The shipped solar-panel swing scenario (the collision Note's Fig. 3 case)
runs from Python and gives the summary `tether run` writes to summary.json.
"""

from __future__ import annotations

import json
from pathlib import Path

import tether
from _helpers import REPO, run_cli

SCENARIO = REPO / "scenarios" / "space" / "solar-panel-swing.toml"


def test_solar_panel_swing_from_python_matches_the_cli(tmp_path: Path) -> None:
    run_cli(SCENARIO, tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    result = tether.run(tether.Scenario.from_toml(SCENARIO))
    py = result.summary
    for key in [
        "contacts",
        "first_contact_time_s",
        "max_contact_force_n",
        "time_in_contact_s",
        "face_impacts",
        "steps_accepted",
        "rhs_evals",
        "max_tension_n",
    ]:
        assert py[key] == cli[key], key
    assert py["contacts"] >= 1 and py["face_impacts"] >= 1
    kinds = [e["kind"] for e in cli["events"]]
    assert kinds.index("contact-made") < kinds.index("contact-released")
    assert result.has_structure

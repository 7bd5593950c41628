"""tether.run from Python against the `tether run` command.

The same scenario (with the same overrides) gives the same summary.json from
both, except wall_time_s; the recorded arrays have their documented shapes,
units and values, and Result.to_pandas() equals timeseries.csv.

The command is $TETHER_BIN, else target/release/tether or target/debug/tether
of this repository.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Dict, Sequence

import numpy as np
import pandas as pd
import pytest

import tether
from _helpers import REPO, tether_bin

QUICKSTART = REPO / "scenarios" / "quickstart.toml"


def cli_run(scenario: Path, out: Path, sets: Sequence[str] = ()) -> Dict[str, Any]:
    cmd = [str(tether_bin()), "run", str(scenario), "--out", str(out), "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    doc: Dict[str, Any] = json.loads((out / "summary.json").read_text())
    return doc


def without_wall_time(d: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v for k, v in d.items() if k != "wall_time_s"}


@pytest.fixture(scope="module")
def quick() -> tether.Result:
    return tether.run(tether.Scenario.from_toml(QUICKSTART))


def test_summary_equals_cli_summary_json(tmp_path: Path, quick: tether.Result) -> None:
    cli = cli_run(QUICKSTART, tmp_path / "out")
    py = quick.summary
    assert set(py) == set(cli)
    assert without_wall_time(py) == without_wall_time(cli)
    assert py["program"] == "tether"
    assert py["scenario_name"] == "quickstart"
    assert isinstance(py["wall_time_s"], float)


def test_set_matches_cli_set(tmp_path: Path) -> None:
    sets = {"tether.beads": 8, "reel.law": "line-out", "reel.r1": 20, "reel.r2": 50.5}
    cli = cli_run(QUICKSTART, tmp_path / "out", [f"{k}={v}" for k, v in sets.items()])
    s = tether.Scenario.from_toml(QUICKSTART)
    s.update(sets)  # validated once, as several --set are
    py = tether.run(s).summary
    assert without_wall_time(py) == without_wall_time(cli)
    assert py["scenario"]["tether"]["beads"] == 8
    assert py["scenario"]["reel"]["law"] == "line-out"


def test_to_pandas_equals_timeseries_csv(tmp_path: Path, quick: tether.Result) -> None:
    cli_run(QUICKSTART, tmp_path / "out")
    csv = pd.read_csv(tmp_path / "out" / "timeseries.csv", engine="python")
    df = quick.to_pandas()
    assert list(df.columns) == list(csv.columns) == tether.TIMESERIES_COLUMNS
    pd.testing.assert_frame_equal(df, csv, check_exact=True)


def test_shapes(quick: tether.Result) -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    end, rate = 10.0, s.output_rate
    t = int(round(end * rate)) + 1
    beads = quick.summary["scenario"]["tether"]["beads"]
    assert quick.time.shape == (t,)
    assert len(quick) == t
    for body in (quick.lead, quick.follower):
        for a in (body.position, body.velocity, body.acceleration):
            assert a.shape == (t, 3)
            assert a.dtype == np.float64
    assert quick.beads.shape == (t, beads, 3)
    assert quick.tension.shape == (t, beads + 1)
    for a in (quick.reel.line_out, quick.reel.rate, quick.reel.resistance):
        assert a.shape == (t,)
    np.testing.assert_allclose(quick.time, np.arange(t) / rate, rtol=0, atol=1e-12)


def test_initial_state_and_units(quick: tether.Result) -> None:
    # quickstart: released at 3000 m and 100 m/s forward (SI).
    np.testing.assert_array_equal(quick.lead.position[0], [0.0, 0.0, 3000.0])
    np.testing.assert_array_equal(quick.lead.velocity[0], [100.0, 0.0, 0.0])
    np.testing.assert_array_equal(quick.follower.position[0], [0.0, 0.0, 3000.0])
    # Falling: z decreases, gravity pulls down at ~1 g before any line load.
    assert quick.lead.position[-1, 2] < 3000.0
    assert -10.0 < quick.lead.acceleration[0, 2] < -9.0
    # Pop-out: every bead on the reel at t = 0 (NaN), every bead out at the end.
    assert np.isnan(quick.beads[0]).all()
    assert not np.isnan(quick.beads[-1]).any()
    assert (quick.tension >= 0).all()
    assert quick.reel.line_out[0] == 0.0
    assert quick.reel.line_out[-1] == pytest.approx(100.0)


def test_follower_range_at_end(quick: tether.Result) -> None:
    summary = quick.summary
    # The run ends at end_time without impact: the range is measured at the
    # final state, which is the last sample.
    assert summary["follower_impact_time_s"] is None
    assert summary["end_time_s"] == quick.time[-1] == 10.0
    release = quick.lead.position[0, :2]
    horizontal = np.hypot(*(quick.follower.position[-1, :2] - release))
    assert horizontal == pytest.approx(summary["follower_range_m"], rel=1e-9)
    lead = np.hypot(*(quick.lead.position[-1, :2] - release))
    assert lead == pytest.approx(summary["lead_range_m"], rel=1e-9)


def cumulative_trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    dt = np.diff(t)[:, None]
    steps = (y[1:] + y[:-1]) / 2 * dt
    return np.concatenate([np.zeros((1, y.shape[1])), np.cumsum(steps, axis=0)])


def test_arrays_agree_with_each_other_and_the_summary(quick: tether.Result) -> None:
    # Position is the integral of velocity, velocity that of acceleration
    # (checked on a finely sampled run: the snatch is sharp).
    fine = tether.run(tether.Scenario.from_toml(QUICKSTART), output_rate=1000.0)
    for body in (fine.lead, fine.follower):
        p = body.position[0] + cumulative_trapezoid(body.velocity, fine.time)
        np.testing.assert_allclose(p, body.position, rtol=0, atol=0.01)
        v = body.velocity[0] + cumulative_trapezoid(body.acceleration, fine.time)
        np.testing.assert_allclose(v, body.velocity, rtol=0, atol=0.01)
    # A finer output rate samples the same trajectory.
    np.testing.assert_allclose(fine.follower.position[::20], quick.follower.position, atol=1e-6)
    # The summary's extremes are taken at the accepted integration steps; the
    # samples (dense output between them) agree with them closely.
    s = quick.summary
    assert quick.tension.max() == pytest.approx(s["max_tension_n"], rel=0.01)
    assert quick.reel.rate.max() == pytest.approx(s["max_line_out_rate_m_s"], rel=0.01)
    g = np.linalg.norm(quick.follower.acceleration, axis=1).max() / 9.80665
    assert g == pytest.approx(s["max_follower_accel_g"], rel=0.05)
    # The per-sample columns are views of the same arrays.
    np.testing.assert_array_equal(quick.max_tension, quick.tension.max(axis=1))
    np.testing.assert_array_equal(quick.max_tension_element, quick.tension.argmax(axis=1))
    np.testing.assert_array_equal(quick.tension_lead_end, quick.tension[:, 0])
    out = quick.beads.shape[1] - np.isnan(quick.beads[:, :, 0]).sum(axis=1)
    full = out == quick.beads.shape[1]
    np.testing.assert_array_equal(quick.tension_follower_end[full], quick.tension[full, -1])
    df = quick.to_pandas()
    np.testing.assert_array_equal(df["tension_lead_end_n"], quick.tension_lead_end)
    np.testing.assert_array_equal(df["tension_follower_end_n"], quick.tension_follower_end)
    np.testing.assert_array_equal(df["line_out_m"], quick.reel.line_out)
    speed = np.sqrt((quick.follower.velocity**2).sum(axis=1))
    np.testing.assert_allclose(df["follower_speed_m_s"], speed, rtol=1e-15)


def test_summary_does_not_depend_on_the_output_rate(quick: tether.Result) -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    coarse = tether.run(s, output_rate=7.0).summary
    assert without_wall_time(coarse) == without_wall_time(quick.summary)


def test_events(quick: tether.Result) -> None:
    events = quick.events
    assert events[0] == (0.0, "separation", "")
    assert all(isinstance(e, tuple) and len(e) == 3 for e in events)
    times = [e[0] for e in events]
    assert times == sorted(times)
    assert [list(e) for e in events] == [
        [e["time_s"], e["kind"], e["detail"]] for e in quick.summary["events"]
    ]
    releases = [e for e in events if e[1] == "bead-release"]
    assert len(releases) == quick.beads.shape[1]
    # A bead is NaN before its release and placed after it.
    for time_s, _, detail in releases:
        j = int(detail.split()[-1])
        col = quick.beads[:, j - 1, 0]
        assert np.isnan(col[quick.time < time_s]).all()
        assert not np.isnan(col[quick.time > time_s]).any()
    kinds = [e[1] for e in events]
    assert "line-fully-out" in kinds and "snatch" in kinds
    full = next(e[0] for e in events if e[1] == "line-fully-out")
    assert quick.summary["line_fully_out_time_s"] == full


def test_output_rate_override() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    r = tether.run(s, output_rate=10.0)
    assert r.time.shape == (101,)
    np.testing.assert_allclose(r.time, np.arange(101) / 10.0, atol=1e-12)
    with pytest.raises(tether.ScenarioError, match="output_rate"):
        tether.run(s, output_rate=0.0)


def test_result_is_a_snapshot(quick: tether.Result) -> None:
    summary = quick.summary
    summary["max_tension_n"] = -1.0
    assert quick.summary["max_tension_n"] > 0
    events = quick.events
    events.clear()
    assert quick.events
    assert "quickstart" in repr(quick)

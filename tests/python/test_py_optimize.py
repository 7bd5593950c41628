"""tether.optimize mirrors `tether optimize`: the same optimum.json fields and
the history.csv table."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pandas as pd
import pytest

import tether
from _helpers import REPO, tether_bin

QUICKSTART = REPO / "scenarios" / "quickstart.toml"
SETS = {"simulation.end_time": 6}


def scenario() -> tether.Scenario:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.update(SETS)
    return s


@pytest.fixture(scope="module")
def result() -> tether.OptimizeResult:
    return tether.optimize(scenario(), "line-out-rate", starts=2, max_iters=3)


def test_fields(result: tether.OptimizeResult) -> None:
    assert result.law == "line-out-rate"
    assert result.units == "si"
    assert result.r1 == result.r1_si > 0 and result.r2 == result.r2_si > 0
    assert (result.r1_unit, result.r2_unit) == ("N/(m/s)^2", "m/s")
    assert result.weights == [1.0, 1.0, 1.0, 1.0]
    assert len(result.starts) == 2
    assert isinstance(result.feasible, bool)
    # The search ran at the looser search tolerance (history.csv's costs);
    # the optimum was rerun at the scenario's own (cost and quantities).
    assert result.search_tolerance == 1e-5
    assert result["cost"] == result.cost
    assert result.cost == pytest.approx(result.history["cost"].min(), rel=1e-4)
    assert list(result.history.columns) == ["start", "iteration", "r1", "r2", "cost", "best_cost"]
    assert set(result.history["start"]) == {0, 1}
    assert result.summary["max_tension_n"] > 0
    assert set(result.quantities_si) == {"accel_g", "tss_s", "tension_n", "deviation_m"}


def test_search_at_the_scenarios_tolerance_gives_the_history_minimum() -> None:
    r = tether.optimize(scenario(), "line-out-rate", starts=1, max_iters=2, search_tol="same")
    assert r.search_tolerance is None
    assert r.cost == r.history["cost"].min()
    with pytest.raises(tether.ScenarioError, match="search_tol"):
        tether.optimize(scenario(), "line-out-rate", max_iters=1, search_tol="loose")


def test_equals_cli(tmp_path: Path, result: tether.OptimizeResult) -> None:
    cmd = [str(tether_bin()), "optimize", str(QUICKSTART), "--law", "line-out-rate"]
    cmd += ["--starts", "2", "--max-iters", "3", "--out", str(tmp_path), "--quiet"]
    for k, v in SETS.items():
        cmd += ["--set", f"{k}={v}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    cli = json.loads((tmp_path / "optimum.json").read_text())
    py = result.to_dict()
    cli["summary"].pop("wall_time_s")
    py["summary"].pop("wall_time_s")
    assert py == cli
    history = pd.read_csv(tmp_path / "history.csv", engine="python")
    pd.testing.assert_frame_equal(result.history, history, check_dtype=False)


def test_limits_as_a_mapping() -> None:
    limits = {"max_accel_g": 80, "max_tss_s": 30, "max_tension_n": 5000, "max_abs_deviation_m": 300}
    r = tether.optimize(scenario(), "line-out", limits=limits, max_iters=1)
    assert r.limits_si == {k: float(v) for k, v in limits.items()}

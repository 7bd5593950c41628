"""tether.dispersion: in-process, against `tether dispersion`'s
dispersion.csv, and on a Dask LocalCluster of two worker processes (the same
table bit for bit), with the shipped frost1999 spec at 4 beads (the snatch is
at about 24 s, the lead lands at about 43 s)."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest
from dask import distributed

import tether
from tether._dask import run_dispersion_batch
from _helpers import REPO, tether_bin

REEL = REPO / "scenarios" / "frost1999" / "reel-line-out-rate.toml"
SPEC = REPO / "scenarios" / "frost1999" / "studies" / "dispersion.toml"
RUNS = 12
SETS = {"tether.beads": 4}


def scenario() -> tether.Scenario:
    s = tether.Scenario.from_toml(REEL)
    for k, v in SETS.items():
        s.set(k, v)
    return s


@pytest.fixture(scope="module")
def in_process() -> pd.DataFrame:
    return tether.dispersion(scenario(), SPEC, RUNS)


def test_columns_and_rows(in_process: pd.DataFrame) -> None:
    df = in_process
    assert len(df) == RUNS
    assert list(df.columns[:7]) == [
        "index",
        "drop-speed",
        "altitude",
        "drag-ratio",
        "stiffness",
        "reel.r1",
        "units",
    ]
    assert df.columns[-1] == "error"
    assert "wall_time_s" not in df.columns
    assert df["error"].isna().all()
    assert list(df["index"]) == list(range(RUNS))
    # The bands of the spec (uniform, scenario units).
    assert df["altitude"].between(24500, 25500).all()
    assert df["reel.r1"].between(1697.26 * 0.9, 1697.26 * 1.1).all()
    assert (df["snatch_load_n"] > 0).all()


def test_equals_cli_dispersion_csv(tmp_path: Path, in_process: pd.DataFrame) -> None:
    cmd = [str(tether_bin()), "dispersion", str(REEL), "--spec", str(SPEC)]
    cmd += ["--runs", str(RUNS), "--out", str(tmp_path), "--no-figures", "--quiet"]
    for k, v in SETS.items():
        cmd += ["--set", f"{k}={v}"]
    subprocess.run(cmd, check=True)
    cli = pd.read_csv(tmp_path / "dispersion.csv", engine="python")  # exact float parsing
    cli["error"] = cli["error"].astype(object).where(cli["error"].notna(), None)
    for c in in_process.columns:
        if c in ("units", "error"):
            assert list(cli[c]) == list(in_process[c]), c
        else:
            a, b = cli[c].to_numpy(dtype=float), in_process[c].to_numpy(dtype=float)
            assert ((a == b) | (pd.isna(a) & pd.isna(b))).all(), c


def test_batches_equal_the_whole_study(in_process: pd.DataFrame) -> None:
    text = SPEC.read_text()
    s = scenario()
    base = os.path.abspath(os.fspath(s.base_dir))
    part = run_dispersion_batch(s.to_toml(), base, s.origin, text, str(SPEC), RUNS, 5, 4)
    frame = pd.DataFrame(part)
    pd.testing.assert_frame_equal(
        frame.reset_index(drop=True),
        in_process.iloc[5:9].reset_index(drop=True),
        check_exact=True,
    )


def test_dask_local_cluster_equals_in_process(in_process: pd.DataFrame) -> None:
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        t0 = time.perf_counter()
        on_dask = tether.dispersion(scenario(), SPEC, RUNS, client=client, batch=5)
        elapsed = time.perf_counter() - t0
        workers = client.run(os.getpid)
        assert len(workers) == 2 and os.getpid() not in workers.values()
    pd.testing.assert_frame_equal(on_dask, in_process, check_exact=True)
    print(f"dask: {RUNS} runs in {elapsed:.2f} s")


def test_saltelli_blocks_and_spec_errors() -> None:
    spec = (
        'sampling = "saltelli"\nseed = 3\nmetrics = ["snatch_load_n"]\n'
        '[[input]]\nparam = "stiffness"\ndist = "uniform"\nrel = 0.1\n'
        '[[input]]\nparam = "drag-ratio"\ndist = "normal"\nstd_rel = 0.05\n'
    )
    df = tether.dispersion(scenario(), spec, 2)
    assert list(df["block"]) == ["A", "B", "AB1", "AB2"] * 2
    # AB1 is A with the first input from B.
    a, b, ab1 = df.iloc[0], df.iloc[1], df.iloc[2]
    assert ab1["stiffness"] == b["stiffness"] and ab1["drag-ratio"] == a["drag-ratio"]

    bad = 'seed = 1\n[[input]]\nparam = "stiffness"\ndist = "gaussian"\nstd = 1\n'
    with pytest.raises(tether.ScenarioError) as e:
        tether.dispersion(scenario(), bad, 4)
    assert e.value.line == 4 and e.value.column == 8
    assert e.value.key == "input[0].dist"
    assert isinstance(e.value, ValueError)

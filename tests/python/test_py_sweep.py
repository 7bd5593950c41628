"""tether.sweep: the columns and values of `tether envelope`'s envelope.csv,
in-process (rayon) and on a Dask LocalCluster of two worker processes, which
must give the same table."""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tether
from tether._dask import run_sweep_point
from _helpers import REPO, tether_bin

QUICKSTART = REPO / "scenarios" / "quickstart.toml"
# One value is bad: the scenario rejects a negative stiffness (an error row).
VALUES = [2.0e4, 5.0e4, -1.0, 1.0e5]


def scenario() -> tether.Scenario:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.set("simulation.end_time", 4)
    return s


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=["wall_time_s"])


@pytest.fixture(scope="module")
def in_process() -> pd.DataFrame:
    return tether.sweep(scenario(), "stiffness", VALUES)


def test_columns_and_rows(in_process: pd.DataFrame) -> None:
    df = in_process
    columns = list(df.columns)
    assert columns[:3] == ["index", "stiffness", "units"] and columns[-1] == "error"
    assert columns[3 : 3 + len(tether.METRIC_COLUMNS)] == tether.METRIC_COLUMNS
    assert set(df["units"]) == {"si"}
    assert "transient_max_tension_n" in columns  # as tether envelope writes it
    assert df["index"].tolist() == list(range(len(VALUES)))
    assert df["stiffness"].tolist() == VALUES
    ok = df[df["error"].isna()]
    bad = df[df["error"].notna()]
    assert bad["stiffness"].tolist() == [-1.0]
    assert "tether.stiffness" in bad["error"].iloc[0]
    assert bad[columns[3:-1]].isna().all(axis=None)
    assert (ok["max_tension_n"] > 0).all()
    # A stiffer line snatches harder.
    assert ok["snatch_load_n"].is_monotonic_increasing
    assert df["error"].iloc[0] is None


def test_a_point_equals_a_run(in_process: pd.DataFrame) -> None:
    s = scenario()
    s.set("tether.stiffness", VALUES[1])
    summary = tether.run(s).summary
    row = in_process.iloc[1]
    for k in tether.METRIC_COLUMNS:
        if k == "wall_time_s":
            continue
        v = summary[k]
        assert (math.isnan(row[k]) if v is None else row[k] == v), k


def test_jobs_do_not_change_the_result(in_process: pd.DataFrame) -> None:
    one = tether.sweep(scenario(), "stiffness", np.array(VALUES), jobs=1)
    pd.testing.assert_frame_equal(comparable(one), comparable(in_process))


def test_equals_cli_envelope_csv(tmp_path: Path, in_process: pd.DataFrame) -> None:
    cmd = [
        str(tether_bin()),
        "envelope",
        str(QUICKSTART),
        "--set",
        "simulation.end_time=4",
        "--param",
        "stiffness",
        "--values",
        ",".join(repr(v) for v in VALUES),
        "--out",
        str(tmp_path),
        "--quiet",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    csv = pd.read_csv(tmp_path / "envelope.csv", engine="python", keep_default_na=False)
    assert list(csv.columns) == list(in_process.columns)
    for k in csv.columns:
        if k in ("wall_time_s",):
            continue
        for i, (a, b) in enumerate(zip(csv[k], in_process[k])):
            if k == "error":
                assert (a or None) == b, (k, i)
            elif k == "units":
                assert a == b, (k, i)
            elif a == "":
                assert math.isnan(b), (k, i)
            else:
                assert float(a) == b, (k, i)


def test_dask_task_function_is_the_in_process_row(in_process: pd.DataFrame) -> None:
    s = scenario()
    row = run_sweep_point(s.to_toml(), str(s.base_dir), "stiffness", VALUES[0])
    assert set(row) == set(in_process.columns) - {"index"}
    for k, v in row.items():
        if k != "wall_time_s":
            expected = in_process.iloc[0][k]
            assert v == expected or (v != v and expected != expected), k


def test_dask_local_cluster_equals_in_process(in_process: pd.DataFrame) -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        on_dask = tether.sweep(scenario(), "stiffness", VALUES, client=client)
        # Every run was a task on a worker process, not in this one.
        workers = client.run(os.getpid)
        assert len(workers) == 2 and os.getpid() not in workers.values()
    pd.testing.assert_frame_equal(comparable(on_dask), comparable(in_process))

"""Node states from Python: tether.run(…, nodes=True) against the files of
`tether run --nodes` (nodes.csv and elements.csv hold the same numbers, bit
for bit), their shapes and NaN conventions, a run without them unchanged,
and Result.to_xarray() (xarray is in tests/python/requirements.txt; without
it to_xarray must raise ImportError).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tether
from _helpers import REPO, tether_bin

QUICKSTART = REPO / "scenarios" / "quickstart.toml"


@pytest.fixture(scope="module")
def with_nodes() -> tether.Result:
    return tether.run(tether.Scenario.from_toml(QUICKSTART), nodes=True)


def test_node_arrays_equal_the_node_files(tmp_path: Path, with_nodes: tether.Result) -> None:
    out = tmp_path / "out"
    proc = subprocess.run(
        [str(tether_bin()), "run", str(QUICKSTART), "--out", str(out), "--quiet", "--nodes"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    r = with_nodes
    t, n = r.beads.shape[0], r.beads.shape[1]
    e = r.tension.shape[1]
    assert r.has_nodes
    assert r.bead_velocity.shape == (t, n, 3)
    assert r.bead_acceleration is not None and r.bead_acceleration.shape == (t, n, 3)
    assert r.node_drag is not None and r.node_drag.shape == (t, n + 2, 3)
    assert r.strain is not None and r.strain.shape == (t, e)
    assert r.strain_rate is not None and r.strain_rate.shape == (t, e)
    nodes = pd.read_csv(out / "nodes.csv")
    elements = pd.read_csv(out / "elements.csv")
    assert len(nodes) == t * (n + 2) and len(elements) == t * e
    drag = nodes[["drag_x_n", "drag_y_n", "drag_z_n"]].to_numpy().reshape(t, n + 2, 3)
    np.testing.assert_array_equal(drag, r.node_drag)
    acc = nodes[["ax_m_s2", "ay_m_s2", "az_m_s2"]].to_numpy().reshape(t, n + 2, 3)
    np.testing.assert_array_equal(acc[:, 1:-1], r.bead_acceleration)
    np.testing.assert_array_equal(acc[:, 0], r.lead.acceleration)
    vel = nodes[["vx_m_s", "vy_m_s", "vz_m_s"]].to_numpy().reshape(t, n + 2, 3)
    np.testing.assert_array_equal(vel[:, 1:-1], r.bead_velocity)
    np.testing.assert_array_equal(elements["strain"].to_numpy().reshape(t, e), r.strain)
    np.testing.assert_array_equal(
        elements["strain_rate_1_s"].to_numpy().reshape(t, e), r.strain_rate
    )
    # A bead on the reel has NaN everywhere; a released one none.
    on_reel = np.isnan(r.beads[:, :, 0])
    assert on_reel.any() and (~on_reel).any()
    assert (np.isnan(r.bead_acceleration[:, :, 0]) == on_reel).all()
    assert (np.isnan(r.node_drag[:, 1:-1, 0]) == on_reel).all()


def test_without_nodes_the_arrays_are_none_and_the_run_is_the_same(
    with_nodes: tether.Result,
) -> None:
    r = tether.run(tether.Scenario.from_toml(QUICKSTART))
    assert not r.has_nodes
    assert r.bead_acceleration is None and r.node_drag is None
    assert r.strain is None and r.strain_rate is None
    np.testing.assert_array_equal(r.tension, with_nodes.tension)
    np.testing.assert_array_equal(r.beads, with_nodes.beads)
    np.testing.assert_array_equal(r.bead_velocity, with_nodes.bead_velocity)
    a = {k: v for k, v in r.summary.items() if k != "wall_time_s"}
    b = {k: v for k, v in with_nodes.summary.items() if k != "wall_time_s"}
    assert a == b


def test_to_xarray_has_time_node_element_dimensions(with_nodes: tether.Result) -> None:
    r = with_nodes
    try:
        import xarray  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError):
            r.to_xarray()
        return
    ds = r.to_xarray()
    t, n = r.beads.shape[:2]
    e = r.tension.shape[1]
    assert dict(ds.sizes) == {"time": t, "node": n + 2, "element": e, "component": 3}
    assert ds.position.dims == ("time", "node", "component")
    assert ds.strain.dims == ("time", "element")
    np.testing.assert_array_equal(ds.position.values[:, 1:-1], r.beads)
    np.testing.assert_array_equal(ds.position.values[:, 0], r.lead.position)
    np.testing.assert_array_equal(ds.position.values[:, -1], r.follower.position)
    np.testing.assert_array_equal(ds.drag.values, r.node_drag)
    np.testing.assert_array_equal(ds.strain.values, r.strain)
    np.testing.assert_array_equal(ds.time.values, r.time)
    assert ds.drag.attrs["units"] == "N" and ds.strain_rate.attrs["units"] == "1/s"
    # Without node states the dataset has the states every run has.
    plain = tether.run(tether.Scenario.from_toml(QUICKSTART)).to_xarray()
    assert "position" in plain and "velocity" in plain and "tension" in plain
    assert "drag" not in plain and "strain" not in plain

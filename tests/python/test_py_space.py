"""tether.run on a scenario with a structure, against `tether run`'s files.

The Python result's summary equals summary.json (but for wall_time_s), its
to_pandas() equals timeseries.csv with the contact columns, its contact
table equals contacts.csv; and the contact arrays agree with each other:
as many contact rows at each sample as active_contacts, contact_force the
sum of their force magnitudes, the sampled largest force at most the
summary's, the first contact-made event at first_contact_time_s, every
contact point on the panel's edge. A scenario without a structure has no
contact columns and an empty contact table.

The command is $TETHER_BIN, else target/release/tether or target/debug/tether
of this repository.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, Tuple

import numpy as np
import pandas as pd
import pytest

import tether
from _helpers import (
    REPO,
    SPACE_CONTACT_EDGE,
    SPACE_QUAD_CORNERS,
    SPACE_QUAD_FRICTION,
    SPACE_SCENARIO,
    run_cli,
)

SPACE_METRICS = [
    "contacts",
    "first_contact_time_s",
    "max_contact_force_n",
    "time_in_contact_s",
    "face_impacts",
    "time_through_panel_s",
    "first_through_panel_time_s",
    "max_through_panel_depth_m",
    "max_wrap_rad",
    "entangled_time_s",
    "severance_time_s",
    "beads_absorbed",
]


@pytest.fixture(scope="module")
def space(tmp_path_factory: pytest.TempPathFactory) -> Tuple[tether.Result, Path]:
    tmp = tmp_path_factory.mktemp("space")
    scenario = tmp / "edge-swing.toml"
    scenario.write_text(SPACE_SCENARIO)
    out = tmp / "out"
    run_cli(scenario, out)
    return tether.run(tether.Scenario.from_toml(scenario)), out


def without_wall_time(d: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v for k, v in d.items() if k != "wall_time_s"}


def test_summary_equals_summary_json(space: Tuple[tether.Result, Path]) -> None:
    result, out = space
    cli = json.loads((out / "summary.json").read_text())
    py = result.summary
    assert set(py) == set(cli)
    assert without_wall_time(py) == without_wall_time(cli)
    for k in SPACE_METRICS:
        assert k in py, k
    assert py["contacts"] >= 1
    assert isinstance(py["contacts"], int)
    assert py["max_contact_force_n"] > 0
    assert py["time_in_contact_s"] > 0
    assert py["severance_time_s"] is None
    assert py["time_through_panel_s"] == 0.0
    assert py["first_through_panel_time_s"] is None
    assert py["max_through_panel_depth_m"] is None
    assert result.has_structure


def test_to_pandas_equals_timeseries_csv(space: Tuple[tether.Result, Path]) -> None:
    result, out = space
    csv = pd.read_csv(out / "timeseries.csv", engine="python")
    df = result.to_pandas()
    want = tether.TIMESERIES_COLUMNS + tether.TIMESERIES_CONTACT_COLUMNS
    assert tether.TIMESERIES_CONTACT_COLUMNS == ["contact_force_n", "active_contacts"]
    assert list(df.columns) == list(csv.columns) == want
    pd.testing.assert_frame_equal(df, csv, check_exact=True)


def test_contacts_equal_contacts_csv(space: Tuple[tether.Result, Path]) -> None:
    result, out = space
    csv = pd.read_csv(out / "contacts.csv", engine="python")
    assert list(csv.columns) == tether.CONTACTS_COLUMNS
    assert len(csv) > 0
    df = result.contacts_to_pandas()
    assert list(df.columns) == tether.CONTACTS_COLUMNS
    pd.testing.assert_frame_equal(df, csv, check_exact=True)
    table = result.contacts
    assert list(table) == tether.CONTACTS_COLUMNS
    assert table["sliding"].dtype == np.bool_
    assert table["id"].dtype == np.int64
    assert table["point_x_m"].dtype == np.float64
    # A fresh copy each time.
    table["id"][:] = -1
    assert (result.contacts["id"] >= 1).all()


def test_contact_arrays_agree(space: Tuple[tether.Result, Path]) -> None:
    result, _ = space
    s = result.summary
    t = result.time
    c = result.contacts
    assert result.contact_force.shape == t.shape
    assert result.active_contacts.shape == t.shape
    assert result.active_contacts.dtype == np.int64
    # As many rows at each sample as active contacts there, in time order.
    index = np.searchsorted(t, c["time_s"])
    assert (t[index] == c["time_s"]).all()
    assert (np.diff(c["time_s"]) >= 0).all()
    counts = np.bincount(index, minlength=len(t))
    assert (counts == result.active_contacts).all()
    assert result.active_contacts.sum() == len(c["time_s"])
    # contact_force is the sum of the rows' force magnitudes.
    force = np.stack([c["force_x_n"], c["force_y_n"], c["force_z_n"]], axis=1)
    magnitude = np.linalg.norm(force, axis=1)
    total = np.zeros_like(t)
    np.add.at(total, index, magnitude)
    np.testing.assert_allclose(result.contact_force, total, rtol=1e-12, atol=1e-12)
    # Sampled at 1 kHz, the largest force is nearly the summary's (taken at
    # every step) and does not exceed it beyond interpolation.
    sampled = magnitude.max()
    assert sampled <= s["max_contact_force_n"] * 1.01
    assert sampled >= s["max_contact_force_n"] * 0.5
    # The first contact-made event is at first_contact_time_s; one per contact.
    made = [time for time, kind, _ in result.events if kind == "contact-made"]
    assert made[0] == s["first_contact_time_s"]
    assert len(made) == s["contacts"]
    assert c["time_s"][0] >= s["first_contact_time_s"]
    assert set(np.unique(c["id"])) <= set(range(1, s["contacts"] + 1))
    # Time in contact: the samples with a contact, within a sample interval
    # at each end of each contact.
    dt = 1.0 / 1000.0
    in_contact = (result.active_contacts > 0).sum() * dt
    assert abs(in_contact - s["time_in_contact_s"]) <= 2 * dt * s["contacts"] + 1e-12


def test_contacts_lie_on_the_panel_edge(space: Tuple[tether.Result, Path]) -> None:
    c = space[0].contacts
    assert (c["quad"] == 0).all()
    assert (c["edge"] == SPACE_CONTACT_EDGE).all()
    assert ((c["element"] >= 1) & (c["element"] <= 5)).all()
    a = np.array(SPACE_QUAD_CORNERS[SPACE_CONTACT_EDGE])
    b = np.array(SPACE_QUAD_CORNERS[(SPACE_CONTACT_EDGE + 1) % 4])
    p = np.stack([c["point_x_m"], c["point_y_m"], c["point_z_m"]], axis=1)
    u = (b - a) / np.linalg.norm(b - a)
    s = np.clip((p - a) @ u, 0.0, np.linalg.norm(b - a))
    off = np.linalg.norm(p - (a + s[:, None] * u), axis=1)
    assert off.max() < 1e-6
    # Along the edge (y), at most friction times the rest of the force.
    along = np.abs(c["force_y_n"])
    normal = np.hypot(c["force_x_n"], c["force_z_n"])
    assert (along <= SPACE_QUAD_FRICTION * normal * (1 + 1e-6) + 1e-9).all()


def test_sweep_reports_the_contact_metrics(space: Tuple[tether.Result, Path]) -> None:
    for k in SPACE_METRICS:
        assert k in tether.METRIC_COLUMNS, k
    _, out = space
    scenario = tether.Scenario.from_toml(out.parent / "edge-swing.toml")
    df = tether.sweep(scenario, "tether.stiffness", [1e4, 2e4], jobs=2)
    assert df["error"].isna().all(), df["error"]
    # The first row is the scenario as it is: the same metrics as tether.run.
    s = space[0].summary
    for k in SPACE_METRICS:
        want = s[k]
        got = df.loc[0, k]
        if want is None:
            assert np.isnan(got), k
        else:
            assert got == want, k
    # Another run with a stiffer line: its own run gives the same metrics.
    scenario.set("tether.stiffness", 2e4)
    stiff = tether.run(scenario).summary
    assert df.loc[1, "max_contact_force_n"] == stiff["max_contact_force_n"]
    assert df.loc[1, "contacts"] == stiff["contacts"]


def test_no_structure_no_contacts() -> None:
    r = tether.run(tether.Scenario.from_toml(REPO / "scenarios" / "quickstart.toml"))
    assert not r.has_structure
    assert list(r.to_pandas().columns) == tether.TIMESERIES_COLUMNS
    assert (r.contact_force == 0).all() and r.contact_force.shape == r.time.shape
    assert (r.active_contacts == 0).all()
    c = r.contacts
    assert list(c) == tether.CONTACTS_COLUMNS
    assert all(len(v) == 0 for v in c.values())
    assert list(r.contacts_to_pandas().columns) == tether.CONTACTS_COLUMNS
    s = r.summary
    assert s["contacts"] == 0 and s["face_impacts"] == 0 and s["beads_absorbed"] == 0
    assert s["first_contact_time_s"] is None and s["max_contact_force_n"] is None
    assert s["time_in_contact_s"] == 0.0

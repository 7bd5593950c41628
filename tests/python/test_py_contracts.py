"""The documented contracts of Scenario.get, set under threads, sweep's
jobs, atmosphere's argument, Scenario pickling and Result arrays (issue 15,
item 7; issue 14, item 12)."""

import pickle
import threading
import time

import numpy as np
import pytest

import tether
from _helpers import REPO

QUICKSTART = REPO / "scenarios" / "quickstart.toml"


@pytest.fixture()
def s():
    return tether.Scenario.from_toml(QUICKSTART)


# --- Scenario.get -------------------------------------------------------


@pytest.mark.parametrize(
    "key, what",
    [
        ("tether.beads[0]", "single value"),
        ("simulation.end_time[3]", "single value"),
        ("release.velocity[99]", "index 99 is out of range"),
        ("release.velocity[3]", "index 3 is out of range"),
        ("tether.stifness", "did you mean `stiffness`"),
        ("nosuch", "unknown key `nosuch`"),
        ("tether", "is a table"),
        ("tether..beads", "malformed"),
    ],
)
def test_get_of_a_key_set_would_reject_raises_naming_it(s, key, what):
    with pytest.raises(tether.ScenarioError) as e:
        s.get(key)
    assert what in str(e.value), str(e.value)
    assert key.split("[")[0].split("..")[0] in str(e.value)
    # set rejects the same key paths.
    with pytest.raises(tether.ScenarioError):
        s.set(key, 1.0)


def test_get_returns_the_documents_value_or_the_default_for_every_kind(s):
    # In the document: numbers (as float), strings, vectors and elements.
    assert s.get("tether.stiffness") == 50000.0
    assert s.get("tether.beads") == 20.0
    assert s.get("deployment.method") == "pop-out"
    assert s.get("reel.law") == "none"
    assert s.get("release.velocity") == [100.0, 0.0, 0.0]
    assert s.get("release.velocity[0]") == 100.0
    assert s.get("release.velocity[2]") == 0.0
    # Not in the document: the default, whole vectors like their elements.
    s2 = tether.Scenario.from_str(
        QUICKSTART.read_text().replace("velocity = [100, 0, 0]", ""), origin="q.toml"
    )
    assert s2.get("release.velocity[1]") == 0.0
    assert s2.get("release.velocity") == [0.0, 0.0, 0.0]
    assert s2.get("simulation.rtol") == s.get("simulation.rtol")
    # A valid key with no numeric default and not in the document: None.
    assert s.get("reel.r1") is None
    # A value set is what get gives back, in the scenario's units.
    s.set("release.velocity[1]", 5.0)
    assert s.get("release.velocity") == [100.0, 5.0, 0.0]
    s.set("deployment.method", "all-out")
    assert s.get("deployment.method") == "all-out"


# --- set while another thread uses the scenario ---------------------------


class SlowNumber:
    """A value whose conversion runs Python code (and so lets other
    threads run): numpy-like ``tolist``."""

    def __init__(self, v):
        self.v = v

    def tolist(self):
        time.sleep(0.05)
        return self.v


def test_set_while_another_thread_runs_the_scenario_is_never_already_borrowed(s):
    errors = []
    stop = threading.Event()

    def runner():
        try:
            while not stop.is_set():
                tether.run(s, output_rate=1.0)
        except BaseException as e:  # noqa: B036 - a PanicException is a BaseException
            errors.append(e)

    def setter():
        try:
            for i in range(10):
                s.set("tether.stiffness", SlowNumber(4.0e4 + i))
        except BaseException as e:  # noqa: B036
            errors.append(e)

    t1 = threading.Thread(target=runner)
    t2 = threading.Thread(target=setter)
    t1.start()
    t2.start()
    t2.join(30)
    stop.set()
    t1.join(30)
    assert not errors, errors
    assert s.get("tether.stiffness") == 4.0e4 + 9


# --- sweep jobs -----------------------------------------------------------


def test_sweep_jobs_minus_one_is_every_core(s):
    s.set("simulation.end_time", 1.0)
    a = tether.sweep(s, "stiffness", [3e4, 5e4], jobs=-1)
    b = tether.sweep(s, "stiffness", [3e4, 5e4], jobs=1)
    cols = [c for c in a.columns if c != "wall_time_s"]
    assert a[cols].equals(b[cols])


@pytest.mark.parametrize("jobs", [0, -2, -(2**70), 2**70])
def test_sweep_bad_jobs_is_a_value_error_naming_jobs(s, jobs):
    with pytest.raises(ValueError, match="jobs"):
        tether.sweep(s, "stiffness", [3e4], jobs=jobs)


@pytest.mark.parametrize("jobs", [1.5, "2", True])
def test_sweep_jobs_of_the_wrong_type_is_a_type_error(s, jobs):
    with pytest.raises(TypeError, match="jobs"):
        tether.sweep(s, "stiffness", [3e4], jobs=jobs)


@pytest.mark.parametrize("name, value", [("starts", 0), ("starts", -1), ("max_iters", -5)])
def test_optimize_bad_counts_are_value_errors_naming_them(s, name, value):
    with pytest.raises(ValueError, match=name):
        tether.optimize(s, "line-out", **{name: value})


# --- atmosphere -----------------------------------------------------------


@pytest.mark.parametrize(
    "bad", [None, "1000", b"1000", True, np.bool_(False), [1.0, None], ["1"], np.array([True]), 1j]
)
def test_atmosphere_refuses_what_is_not_a_real_number_naming_the_argument(bad):
    with pytest.raises(TypeError, match="altitude_m"):
        tether.atmosphere(bad)


def test_atmosphere_takes_ints_floats_and_arrays_of_them():
    assert tether.atmosphere(0).temperature_k == pytest.approx(288.15)
    assert tether.atmosphere(np.int32(0)).temperature_k == pytest.approx(288.15)
    assert tether.atmosphere([0, 1000]).density_kg_m3.shape == (2,)


# --- pickling -------------------------------------------------------------


def test_pickle_keeps_the_path_origin_and_base_dir(s):
    t = pickle.loads(pickle.dumps(s))
    assert t.path == s.path is not None
    assert t.origin == s.origin
    assert t.base_dir == s.base_dir
    assert t.to_toml() == s.to_toml()
    u = tether.Scenario.from_str(QUICKSTART.read_text())
    assert pickle.loads(pickle.dumps(u)).path is None


# --- Result arrays --------------------------------------------------------


def test_result_arrays_are_read_only_so_never_shared_and_mutable(s):
    r = tether.run(s, output_rate=10.0)
    arrays = {
        "time": r.time,
        "lead.position": r.lead.position,
        "follower.velocity": r.follower.velocity,
        "beads": r.beads,
        "tension": r.tension,
        "reel.line_out": r.reel.line_out,
        "max_tension": r.max_tension,
        "max_tension_element": r.max_tension_element,
        "contact_force": r.contact_force,
        "active_contacts": r.active_contacts,
        "tension_lead_end": r.tension_lead_end,
    }
    for name, a in arrays.items():
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[...] = 0
    # Copies are the user's: writable, and independent of the result.
    t = np.array(r.time)
    t[:] = -1.0
    assert r.time[0] == 0.0
    frame = r.to_pandas()
    frame["time_s"] = -1.0
    assert r.time[0] == 0.0
    c = r.contacts
    assert all(v.flags.writeable for v in c.values())

"""``progress=`` of sweep and optimize (issue 14, item 8): a callback gets
(done, total) on the calling thread, done rising by one to total; True
draws a bar (tqdm when installed, else a plain line); default off."""

import sys
import threading

import pytest

import tether
from _helpers import REPO


@pytest.fixture()
def s():
    s = tether.Scenario.from_toml(REPO / "scenarios" / "quickstart.toml")
    s.update({"simulation.end_time": 1.0, "tether.beads": 5})
    return s


@pytest.mark.parametrize("jobs", [1, 2])
def test_sweep_progress_callback_counts_every_run_on_the_calling_thread(s, jobs):
    calls = []
    values = [2e4, 3e4, 4e4, 5e4, 6e4]
    frame = tether.sweep(
        s,
        "stiffness",
        values,
        jobs=jobs,
        progress=lambda done, total: calls.append((done, total, threading.get_ident())),
    )
    assert [(d, t) for d, t, _ in calls] == [(i, len(values)) for i in range(1, len(values) + 1)]
    assert {th for _, _, th in calls} == {threading.get_ident()}
    assert len(frame) == len(values)


def test_sweep_progress_does_not_change_the_table(s):
    a = tether.sweep(s, "stiffness", [2e4, 3e4], jobs=1)
    b = tether.sweep(s, "stiffness", [2e4, 3e4], jobs=1, progress=lambda d, t: None)
    cols = [c for c in a.columns if c != "wall_time_s"]
    assert a[cols].equals(b[cols])


def test_an_exception_in_the_callback_stops_the_sweep_and_propagates(s):
    class Stop(Exception):
        pass

    def cb(done, total):
        raise Stop(done)

    with pytest.raises(Stop):
        tether.sweep(s, "stiffness", [2e4, 3e4, 4e4], jobs=1, progress=cb)


def test_optimize_progress_counts_iterations_to_starts_times_max_iters(s):
    calls = []
    r = tether.optimize(
        s, "line-out", starts=2, jobs=2, max_iters=3, progress=lambda d, t: calls.append((d, t))
    )
    assert calls, "no progress reported"
    total = 2 * 3
    assert all(t == total for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done) and done[-1] == total
    assert all(1 <= d <= total for d in done)
    assert r.r1 > 0


def test_progress_true_without_tqdm_writes_a_plain_line(s, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    tether.sweep(s, "stiffness", [2e4, 3e4], jobs=1, progress=True)
    err = capsys.readouterr().err
    assert "sweep: 2/2 runs" in err


def test_progress_true_uses_tqdm_when_installed(s, monkeypatch):
    created = []

    class FakeTqdm:
        def __init__(self, total=None, desc=None, unit=None):
            self.total, self.n, self.closed = total, 0, False
            created.append(self)

        def update(self, k):
            self.n += k

        def refresh(self):
            pass

        def close(self):
            self.closed = True

    fake = type(sys)("tqdm.auto")
    fake.tqdm = FakeTqdm
    monkeypatch.setitem(sys.modules, "tqdm.auto", fake)
    monkeypatch.setitem(sys.modules, "tqdm", type(sys)("tqdm"))
    tether.sweep(s, "stiffness", [2e4, 3e4, 4e4], jobs=1, progress=True)
    (bar,) = created
    assert (bar.n, bar.total, bar.closed) == (3, 3, True)


def test_progress_is_off_by_default(s, capsys):
    tether.sweep(s, "stiffness", [2e4], jobs=1)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("bad", [1, "yes", 2.0])
def test_a_progress_that_is_not_a_flag_or_callable_is_a_type_error(s, bad):
    with pytest.raises(TypeError, match="progress"):
        tether.sweep(s, "stiffness", [2e4], jobs=1, progress=bad)

"""tether.start / Run.step_to / Run.checkpoint / tether.restore / Run.finish.

The reference is tether.run of the same scenario: a run stepped to any times,
or checkpointed, restored and finished, takes the same integration steps, so
its summary (except wall_time_s) and every recorded array must be equal bit
for bit — for a drop checkpointed while beads pop out, and for a space run
checkpointed while the line is in contact with a panel.
"""

from __future__ import annotations

import math
import random
import threading
import time
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import tether
from _helpers import REPO

NOMINAL = REPO / "scenarios" / "frost1999" / "nominal.toml"
SWING = REPO / "scenarios" / "space" / "solar-panel-swing.toml"
QUICKSTART = REPO / "scenarios" / "quickstart.toml"


def drop() -> tether.Scenario:
    s = tether.Scenario.from_toml(NOMINAL)
    s.set("tether.beads", 20)
    s.set("simulation.end_time", 12)
    return s


def without_wall_time(d: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v for k, v in d.items() if k != "wall_time_s"}


def assert_same_result(a: tether.Result, b: tether.Result) -> None:
    assert without_wall_time(a.summary) == without_wall_time(b.summary)
    assert a.events == b.events
    for name in ("time", "beads", "tension", "max_tension", "contact_force"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert np.array_equal(x, y, equal_nan=True), name
    for body in ("lead", "follower"):
        for q in ("position", "velocity", "acceleration"):
            x = getattr(getattr(a, body), q)
            y = getattr(getattr(b, body), q)
            assert np.array_equal(x, y), f"{body}.{q}"
    assert np.array_equal(a.reel.line_out, b.reel.line_out)
    for k, v in a.contacts.items():
        assert np.array_equal(v, b.contacts[k]), k


def test_checkpoint_mid_pop_out_restores_bit_identical() -> None:
    s = drop()
    ref = tether.run(s)
    run = tether.start(s)
    run.step_to(0.9)
    out = np.isfinite(run.positions[1:-1, 0]).sum()
    assert 0 < out < 20, f"{out} beads out: the checkpoint is to be mid pop-out"
    data = run.checkpoint()
    assert isinstance(data, bytes)
    del run
    restored = tether.restore(data)
    assert restored.time == 0.9
    assert_same_result(restored.finish(), ref)


def test_checkpoint_in_contact_restores_bit_identical() -> None:
    s = tether.Scenario.from_toml(SWING)
    ref = tether.run(s)
    t_check = 70.0
    i = int(np.searchsorted(ref.time, t_check))
    assert ref.active_contacts[i] > 0, "the line is on the wing's edge at the checkpoint"
    run = tether.start(s)
    run.step_to(t_check)
    restored = tether.restore(run.checkpoint())
    assert_same_result(restored.finish(), ref)
    # The run checkpointed goes on unchanged too.
    assert_same_result(run.finish(), ref)


def test_step_to_100_irregular_times_gives_the_run_result() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    ref = tether.run(s)
    end = float(ref.summary["end_time_s"])
    rng = random.Random(20261218)
    times = sorted(rng.uniform(0.0, end) for _ in range(100))
    run = tether.start(s)
    for t in times:
        run.step_to(t)
        assert run.time == t
        p, v, tn = run.positions, run.velocities, run.tensions
        assert p.shape == v.shape and p.shape[1] == 3
        assert tn.shape == (p.shape[0] - 1,)
        assert np.all(tn >= 0.0)
        assert run.reel["mode"] in ("running", "stalled", "locked", "retrieving")
    assert_same_result(run.finish(), ref)


def test_bad_requests_raise_clear_errors() -> None:
    run = tether.start(tether.Scenario.from_toml(QUICKSTART))
    run.step_to(1.0)
    with pytest.raises(ValueError, match="step_to"):
        run.step_to(0.5)
    with pytest.raises(ValueError, match="simulation.end_time"):
        run.step_to(math.inf)
    nodes = run.positions.shape[0]
    with pytest.raises(IndexError, match=f"node {nodes}"):
        run.set_force(nodes, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        run.set_force(1, [math.nan, 0.0, 0.0])
    with pytest.raises((TypeError, ValueError)):
        run.set_force(1, [1.0, 2.0])  # type: ignore[list-item]
    with pytest.raises(OverflowError):
        run.set_force(-1, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="reel resistance"):
        run.set_reel_resistance(-5.0)
    with pytest.raises(ValueError, match="not a tether.Run checkpoint"):
        tether.restore(b"hello")
    data = run.checkpoint()
    with pytest.raises(ValueError, match="not a tether.Run checkpoint"):
        tether.restore(data[: len(data) // 2])
    assert run.time == 1.0
    run.finish()
    with pytest.raises(RuntimeError, match="finished"):
        run.step_to(2.0)


def test_set_force_moves_the_follower() -> None:
    """An upward force of twice the follower's weight on the quickstart's
    follower makes it climb relative to the run without it."""
    s = tether.Scenario.from_toml(QUICKSTART)
    free = tether.start(s)
    pushed = tether.start(s)
    free.step_to(1.0)
    pushed.step_to(1.0)
    follower = pushed.positions.shape[0] - 1
    mass = float(s.to_dict()["follower"]["mass"])  # kg: the quickstart is in SI
    pushed.set_force(follower, [0.0, 0.0, 2.0 * 9.81 * mass])
    free.step_to(2.0)
    pushed.step_to(2.0)
    # Numerical noise from the restart alone is ~1e-9 m; the push lifts it by metres.
    assert pushed.positions[follower, 2] > free.positions[follower, 2] + 0.1


def test_gil_released_while_stepping() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.set("simulation.end_time", 40)
    run = tether.start(s)
    count = [0]
    stop = threading.Event()

    def counter() -> None:
        while not stop.is_set():
            count[0] += 1

    th = threading.Thread(target=counter, daemon=True)
    th.start()
    time.sleep(0.01)
    before = count[0]
    run.step_to(40.0)
    after = count[0]
    stop.set()
    th.join()
    assert after - before > 10_000

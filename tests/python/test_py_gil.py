"""Runs, sweeps and optimisations release the GIL while they simulate: a
Python thread keeps counting meanwhile, and two runs in two threads overlap."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Callable, List

import tether

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.toml"


def long_scenario() -> tether.Scenario:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.set("simulation.end_time", 40)  # a few tenths of a second of work
    return s


def counted_during(work: Callable[[], object]) -> int:
    """How far a Python thread counts while ``work`` runs in this thread."""
    count = [0]
    started = threading.Event()
    stop = threading.Event()

    def counter() -> None:
        started.set()
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=counter, daemon=True)
    t.start()
    started.wait()
    time.sleep(0.01)
    before = count[0]
    work()
    after = count[0]
    stop.set()
    t.join()
    return after - before


def test_counter_thread_progresses_during_run() -> None:
    s = long_scenario()
    t0 = time.perf_counter()
    n = counted_during(lambda: tether.run(s))
    elapsed = time.perf_counter() - t0
    # Holding the GIL for the whole call would leave the counter at ~0.
    assert n > 10_000, (n, elapsed)


def test_counter_thread_progresses_during_sweep() -> None:
    s = long_scenario()
    n = counted_during(lambda: tether.sweep(s, "stiffness", [4e4], jobs=1))
    assert n > 10_000


def test_two_runs_in_two_threads() -> None:
    s = long_scenario()
    results: List[tether.Result] = []
    lock = threading.Lock()

    def work() -> None:
        r = tether.run(s, output_rate=10)
        with lock:
            results.append(r)

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    a, b = (r.summary for r in results)
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b

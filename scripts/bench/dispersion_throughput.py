#!/usr/bin/env python3
"""Throughput of a dispersion study, in-process and on a Dask LocalCluster.

Runs the shipped frost1999 dispersion spec
(``scenarios/frost1999/studies/dispersion.toml``) on the reel-line-out-rate
design at the given bead counts, first in-process (``tether.dispersion`` on
every core, no client), then on a ``dask.distributed.LocalCluster`` of
``--workers`` worker processes with one thread each, and reports for each:

* the wall time and runs per second of wall time;
* the CPU time (user + system) of everything that did the runs: the
  calling process for the in-process study; the worker processes for the
  cluster study (each worker's ``resource.getrusage(RUSAGE_SELF)`` read
  through ``client.run`` before and after, so the workers' start and import
  are not counted — they are reported separately), plus the client's own;
* CPU per run and the runs per second that CPU time gives on ``--workers``
  free cores (the figure to scale from on a shared machine, where the wall
  time depends on the load);
* the workers' CPU when idle, per second of wall time (dask's heartbeats
  and event loops), measured after the study for as long as it took (at
  most 30 s): on a loaded machine the study's wall time, and so this share
  of its CPU, grows;
* whether the two tables are equal bit for bit
  (``pandas.testing.assert_frame_equal(..., check_exact=True)``).

Usage (with the package installed, e.g. ``pip install ./crates/tether-py``):

    python scripts/bench/dispersion_throughput.py --beads 20 --runs 400
    python scripts/bench/dispersion_throughput.py --beads 100 --runs 40

Prints one Markdown table row per (beads, mode).
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import pandas as pd

import tether

REPO = Path(__file__).resolve().parents[2]
REEL = REPO / "scenarios" / "frost1999" / "reel-line-out-rate.toml"
SPEC = REPO / "scenarios" / "frost1999" / "studies" / "dispersion.toml"


def _cpu_self() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _scenario(beads: int) -> tether.Scenario:
    s = tether.Scenario.from_toml(REEL)
    s.set("tether.beads", beads)
    return s


def _in_process(beads: int, runs: int) -> tuple[pd.DataFrame, float, float]:
    c0, w0 = _cpu_self(), time.perf_counter()
    df = tether.dispersion(_scenario(beads), SPEC, runs)
    return df, time.perf_counter() - w0, _cpu_self() - c0


def _cluster(beads: int, runs: int, workers: int) -> tuple[pd.DataFrame, float, float, float, float]:
    from dask.distributed import Client, LocalCluster

    w_start = time.perf_counter()
    with LocalCluster(n_workers=workers, processes=True, threads_per_worker=1) as cluster, Client(
        cluster
    ) as client:
        client.run(lambda: __import__("tether"))  # the import is start-up, not the study
        start_cost = time.perf_counter() - w_start
        before = client.run(_cpu_self)
        c0, w0 = _cpu_self(), time.perf_counter()
        df = tether.dispersion(_scenario(beads), SPEC, runs, client=client)
        wall = time.perf_counter() - w0
        client_cpu = _cpu_self() - c0
        after = client.run(_cpu_self)
        # The workers' own CPU when idle for as long (heartbeats, event loops):
        # what the cluster costs whether or not it runs anything.
        time.sleep(min(wall, 30.0))
        idle = client.run(_cpu_self)
        idle_rate = sum(idle[k] - after[k] for k in idle) / min(wall, 30.0)
    cpu = client_cpu + sum(after[k] - before[k] for k in after)
    return df, wall, cpu, start_cost, idle_rate


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beads", type=int, nargs="+", default=[20, 100])
    ap.add_argument("--runs", type=int, nargs="+", default=[400, 40], help="runs per bead count (one each, or one for all)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    runs = args.runs if len(args.runs) == len(args.beads) else args.runs[:1] * len(args.beads)
    print(f"load average {os.getloadavg()[0]:.1f}; {os.cpu_count()} cores; tether {tether.__version__}")
    print("| beads | runs | mode | wall (s) | runs/s (wall) | CPU (s) | CPU per run (ms) | runs/s on free cores | equal |")
    print("|---|---|---|---|---|---|---|---|---|")
    for beads, n in zip(args.beads, runs):
        a, wa, ca = _in_process(beads, n)
        b, wb, cb, start, idle_rate = _cluster(beads, n, args.workers)
        try:
            pd.testing.assert_frame_equal(a, b, check_exact=True)
            same = "bit for bit"
        except AssertionError as e:  # reported, and the exit status says so
            same = f"NO: {str(e).splitlines()[0]}"
        cores = args.workers
        for mode, w, c in (("in-process", wa, ca), (f"LocalCluster {cores}×1", wb, cb)):
            print(
                f"| {beads} | {n} | {mode} | {w:.2f} | {n / w:.2f} | {c:.2f} | {1000 * c / n:.1f} | "
                f"{cores * n / c:.1f} | {same} |"
            )
        print(
            f"(cluster start-up and import: {start:.2f} s wall, not in the cluster row; the idle workers use "
            f"{idle_rate:.3f} s of CPU per second of wall, i.e. {idle_rate * wb:.2f} s of the cluster row's CPU)"
        )
        if not same.startswith("bit"):
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

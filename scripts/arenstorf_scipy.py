#!/usr/bin/env python3
"""Arenstorf orbit benchmark: SciPy's RK45 and DOP853 beside tether's DOPRI5.

Integrates one period of the Arenstorf orbit (problem AREN of Hairer,
Norsett & Wanner, Solving ODEs I, section II.0) with
``scipy.integrate.solve_ivp`` (methods "RK45" and "DOP853", dense output off)
at rtol = atol in (1e-6, 1e-8, 1e-10) and prints a table of RHS evaluations
(nfev), steps (len(t) - 1) and the return error: the Euclidean distance
between the final and the initial position (x, y). When available it also
runs Hairer's Fortran DOPRI5 through the legacy ``scipy.integrate.ode``
wrapper ("Hairer DOPRI5": steps = accepted steps; Hairer does not count
rejections before the first accepted step).

Beside them it prints the figures of the project's example
``crates/tether-core/examples/arenstorf.rs``: either the binary given with
``--tether BIN`` or, by default, ``cargo run --release -q -p tether-core
--example arenstorf -- TOL`` run from the repository root. ``--no-tether``
skips it.

SciPy is not a dependency of the project; install it in your own
environment first::

    pip install scipy

Usage::

    python3 scripts/arenstorf_scipy.py [--tether BIN | --no-tether]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys

MU = 0.012277471
Y0 = [0.994, 0.0, 0.0, -2.00158510637908252240537862224]
PERIOD = 17.0652165601579625588917206249
TOLS = (1e-6, 1e-8, 1e-10)
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def arenstorf(_t, y):
    """Right-hand side of the restricted three-body problem (rotating frame)."""
    x, z, vx, vz = y
    mu1 = 1.0 - MU
    d1 = ((x + MU) ** 2 + z * z) ** 1.5
    d2 = ((x - mu1) ** 2 + z * z) ** 1.5
    return [
        vx,
        vz,
        x + 2.0 * vz - mu1 * (x + MU) / d1 - MU * (x - mu1) / d2,
        z - 2.0 * vx - mu1 * z / d1 - MU * z / d2,
    ]


def scipy_row(method: str, tol: float) -> dict:
    """One SciPy run; returns nfev, steps and return error."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(arenstorf, (0.0, PERIOD), Y0, method=method, rtol=tol, atol=tol)
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp {method} failed at rtol={tol}: {sol.message}")
    x, z = sol.y[0, -1], sol.y[1, -1]
    return {
        "nfev": int(sol.nfev),
        "steps": len(sol.t) - 1,
        "return_error": math.hypot(x - Y0[0], z - Y0[1]),
    }


def hairer_row(tol: float) -> dict | None:
    """Hairer's Fortran DOPRI5 (default parameters, PI controller with
    beta = 0.04) through the legacy ``scipy.integrate.ode`` wrapper; the
    same algorithm as tether's, so its counters are a reference for them.
    Returns None if this SciPy no longer ships the wrapper."""
    try:
        from scipy.integrate import ode
    except ImportError:
        return None
    r = ode(arenstorf).set_integrator("dopri5", rtol=tol, atol=tol, nsteps=10**6)
    r.set_initial_value(Y0, 0.0)
    y = r.integrate(PERIOD)
    if not r.successful():
        raise RuntimeError(f"dopri5 failed at rtol={tol}")
    iwork = r._integrator.iwork  # IWORK(17..20): NFCN, NSTEP, NACCPT, NREJCT
    return {
        "nfev": int(iwork[16]),
        "steps": int(iwork[18]),
        "rejected": int(iwork[19]),
        "return_error": math.hypot(y[0] - Y0[0], y[1] - Y0[1]),
    }


def tether_row(tol: float, binary: str | None) -> dict:
    """One run of the project's example; returns its parsed JSON line."""
    if binary:
        cmd = [binary, repr(tol)]
    else:
        cmd = ["cargo", "run", "--release", "-q", "-p", "tether-core",
               "--example", "arenstorf", "--", repr(tol)]
    out = subprocess.run(cmd, cwd=REPO, check=True, capture_output=True, text=True)
    line = out.stdout.strip().splitlines()[-1]
    return json.loads(line)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--tether", metavar="BIN", help="path to the built arenstorf example")
    group.add_argument("--no-tether", action="store_true", help="SciPy figures only")
    args = parser.parse_args()

    try:
        import scipy  # noqa: F401
    except ImportError:
        print("scipy is not installed: pip install scipy", file=sys.stderr)
        return 2

    header = f"{'rtol':>7}  {'method':<14} {'nfev':>6} {'steps':>6} {'rejected':>8}  {'return_error':>12}"
    print(header)
    print("-" * len(header))
    for tol in TOLS:
        for method in ("RK45", "DOP853"):
            r = scipy_row(method, tol)
            print(f"{tol:>7.0e}  {'scipy ' + method:<14} {r['nfev']:>6} {r['steps']:>6} "
                  f"{'':>8}  {r['return_error']:>12.3e}")
        h = hairer_row(tol)
        if h is not None:
            print(f"{tol:>7.0e}  {'Hairer DOPRI5':<14} {h['nfev']:>6} {h['steps']:>6} "
                  f"{h['rejected']:>8}  {h['return_error']:>12.3e}")
        if not args.no_tether:
            try:
                t = tether_row(tol, args.tether)
            except (OSError, subprocess.CalledProcessError, ValueError) as e:
                print(f"tether example failed: {e}", file=sys.stderr)
                return 1
            print(f"{tol:>7.0e}  {'tether DOPRI5':<14} {t['rhs_evals']:>6} {t['accepted']:>6} "
                  f"{t['rejected']:>8}  {t['return_error']:>12.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

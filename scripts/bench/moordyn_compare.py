#!/usr/bin/env python3
"""MoorDyn beside tether on the same line: a swinging elastic pendulum.

An elastic line of length L hangs from a fixed anchor with a mass at its
free end; it starts straight, horizontal, unstretched and at rest, and is
released under gravity so that it swings down through the vertical and up
the other side. Both codes simulate it to the same end time:

* MoorDyn 2 (Python wheel, PyPI ``moordyn``): one line of N equal segments
  from a Fixed point to a Free point carrying the end mass, at its own
  stability limit: the largest ``dtM`` (found by bisection to 1 %) for
  which the run completes with a finite, bounded state, for each explicit
  scheme in ``--schemes``; the compared runs use 90 % of it (at the limit
  itself a run is marginal: the same steps rounded differently can blow
  up).
* tether (``crates/tether-core/examples/swing.rs``): the anchor as a fixed
  lead, the end mass as the follower, N-1 beads, default tolerances
  (rtol = atol = 1e-6).

Both are checked against a converged reference: tether with many beads
(``--ref-beads``, default 159) at rtol = atol = 1e-10. The script also
runs the reference at half the beads and reports the difference, the
reference's own error scale.

Matching the line models
------------------------
* Stiffness: MoorDyn's segment tension is EA (l_s - l)/l, ours k = EA/l.
* Internal damping: MoorDyn's BA (N s, positive) gives a segment damping
  force BA/l * dl_s/dt, exactly our ``Damping::Viscous`` (c = BA/l).
  MoorDyn applies it also in compression and when slack, ours only to a
  stretched element (tension-only Voigt element); the two agree while the
  line is taut, which the swinging line is after the first few
  milliseconds.
* Masses: MoorDyn lumps m_l L/N on each internal node and half that on the
  end nodes (the free end's half segment goes to the end point); ours puts
  m_l L/(N-1) on each bead with half-length end elements (Frost 1999,
  eqs. 11-12). Same total mass, different discretisations: the converged
  reference measures both.
* Environment: "vacuum" is MoorDyn's WtrDnsty = 0 (no buoyancy, no drag, no
  added mass) and our Atmosphere::Vacuum. Added-mass coefficients are 0
  and the point has no volume. With ``--density RHO`` (air) both get drag
  (MoorDyn Cd/CdAx, our flat-plate/skin-friction coefficients, the same
  forms) and MoorDyn's buoyancy is compensated by an equivalent line
  density: Mass/m = m_l + RHO A, so that MoorDyn's net weight
  (rho_line - RHO) A g equals ours (its inertia is then m_l + RHO A,
  0.1 % more at sea-level air). The whole line sits 1 m below MoorDyn's
  "water" surface (so it is fully "submerged" in the fluid) and the seabed
  is 1000 m down.
* Initial state: MoorDyn's Init_NoIC still lays a line with horizontal
  span out as a catenary (sagging, pre-tensioned). The script replaces the
  internal node positions in MoorDyn's serialised state by the straight
  line (every exact occurrence of each node's x and z) and deserialises
  it, so both codes start from the same straight, unstretched line.

Output: a markdown table (and ``--json FILE`` with everything): wall time
(median of ``--repeat`` runs without output, MoorDyn as one Step call),
wall time per simulated second, the end-mass trajectory error against the
reference (max and RMS of the distance at 1 kHz samples) and the peak
anchor tension (max over the 1 kHz samples).

Setup (MoorDyn only in this benchmark's own venv, not a project
dependency)::

    python3 -m venv /tmp/mdvenv
    /tmp/mdvenv/bin/pip install moordyn numpy
    cargo build --release -p tether-core --example swing
    /tmp/mdvenv/bin/python scripts/bench/moordyn_compare.py
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_BIN = os.path.join(REPO, "target", "release", "examples", "swing")

INPUT = """--------------------- MoorDyn Input File ------------------------------------
swinging line (tether benchmark)
----------------------- LINE TYPES ------------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (-) (-) (-) (-) (-)
rope {d} {w} {ea} {ba} 0 {cd} 0.0 {cdax} 0.0
---------------------- POINTS --------------------------------
ID Type X Y Z Mass Volume CdA Ca
(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
1 Fixed 0 0 {z0} 0 0 0 0
2 Free {L} 0 {z0} {m} 0 0 0
---------------------- LINES ----------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs
(#) (name) (#) (#) (m) (-) (-)
1 rope 1 2 {L} {N} -
---------------------- OPTIONS -----------------------------------------
{scheme} tScheme
{dt} dtM
{rho} WtrDnsty
1000 WtrDpth
{g} g
1 disableOutTime
------------------------- need this line --------------------------------------
"""

Z0 = -1.0  # MoorDyn anchor depth below its fluid surface, m
MARGIN = 0.9  # MoorDyn runs at this fraction of its largest stable dtM


class Params:
    """The swing case (SI); defaults match swing.rs."""

    def __init__(self, a):
        self.L = a.length
        self.w = a.mass_per_length
        self.d = a.diameter
        self.ea = a.ea
        self.ba = a.ba
        self.m = a.end_mass
        self.g = a.gravity
        self.rho = a.density
        self.cd = a.cd_normal
        self.cdax = a.cd_axial
        self.t_end = a.t_end

    def tether_args(self):
        return [
            f"length={self.L}", f"mass_per_length={self.w}", f"diameter={self.d}",
            f"ea={self.ea}", f"ba={self.ba}", f"end_mass={self.m}", f"gravity={self.g}",
            f"density={self.rho}", f"cd_normal={self.cd}", f"cd_axial={self.cdax}",
            f"t_end={self.t_end}",
        ]


# ---------------------------------------------------------------- MoorDyn

def _quiet_moordyn():
    import moordyn  # noqa: F401  (import check)
    return moordyn


class MoorDynRun:
    """One MoorDyn system in a temporary directory."""

    def __init__(self, p: Params, segments: int, steps: int, scheme: str):
        """`steps` MoorDyn time steps of h = t_end / steps. (dtM is written
        a hair above h, so that MoorDyn's sub-step count ceil(dt / dtM) of
        an outer step of k h is exactly k.)"""
        self.md = _quiet_moordyn()
        self.steps = steps
        self.h = p.t_end / steps
        dt = self.h * (1.0 + 1e-9)
        self.dir = tempfile.mkdtemp(prefix="mdswing-")
        area = math.pi / 4 * p.d * p.d
        # Buoyancy compensation: net weight (w' / A - rho) A g = w g.
        w_eff = p.w + p.rho * area
        text = INPUT.format(d=p.d, w=w_eff, ea=p.ea, ba=p.ba, cd=p.cd, cdax=p.cdax, z0=Z0,
                            L=p.L, m=p.m, N=segments, scheme=scheme, dt=repr(dt), rho=p.rho, g=p.g)
        self.path = os.path.join(self.dir, "swing.txt")
        with open(self.path, "w") as f:
            f.write(text)
        self.p = p
        self.segments = segments

    def start(self):
        md = self.md
        cwd = os.getcwd()
        os.chdir(self.dir)  # MoorDyn writes its .out/.log files next to the input
        try:
            with open(os.devnull, "w") as null:
                old = os.dup(1)
                os.dup2(null.fileno(), 1)  # silence the banner
                try:
                    s = md.Create(self.path)
                    md.Init_NoIC(s, [], [])
                finally:
                    os.dup2(old, 1)
                    os.close(old)
        finally:
            os.chdir(cwd)
        self.s = s
        self.line = md.GetLine(s, 1)
        self.point = md.GetPoint(s, 2)
        self._straighten()
        return self

    def _straighten(self):
        """Replaces the catenary initial profile by the straight line."""
        md, s, line = self.md, self.s, self.line
        n = md.GetLineNumberNodes(line)
        raw = md.Serialize(s)
        nd = len(raw) // 8
        vals = list(struct.unpack("<%dd" % nd, raw[: nd * 8]))
        a0 = md.GetLineNodePos(line, 0)
        replaced = 0
        for i in range(1, n - 1):
            p = md.GetLineNodePos(line, i)
            target = (a0[0] + self.p.L * i / (n - 1), a0[1], a0[2])
            for c in (0, 2):
                if p[c] == target[c]:
                    continue
                for k, x in enumerate(vals):
                    if x == p[c]:
                        vals[k] = target[c]
                        replaced += 1
        md.Deserialize(s, struct.pack("<%dd" % nd, *vals) + raw[nd * 8:])
        for i in range(1, n - 1):
            p = md.GetLineNodePos(line, i)
            if abs(p[2] - a0[2]) > 1e-12 or abs(p[0] - (a0[0] + self.p.L * i / (n - 1))) > 1e-12:
                raise RuntimeError(f"could not straighten MoorDyn's initial line (node {i}: {p})")

    def run(self, sampled: bool):
        """Runs to t_end in steps of exactly dtM. Without `sampled`, as one
        Step call (the timed run); with it, one Step call per dtM, sampling
        the end mass and the tensions after each. Returns (wall seconds of
        the stepping, samples)."""
        md = self.md
        samples = []
        if not sampled:
            t0 = time.perf_counter()
            md.Step(self.s, [], [], 0.0, self.p.t_end)
            wall = time.perf_counter() - t0
            samples.append(self._sample(self.p.t_end))
        else:
            samples.append(self._sample(0.0))
            t0 = time.perf_counter()
            for k in range(self.steps):
                md.Step(self.s, [], [], k * self.h, self.h)
                samples.append(self._sample((k + 1) * self.h))
            wall = time.perf_counter() - t0
        return wall, samples

    def _sample(self, t):
        md = self.md
        x, y, z = md.GetPointPos(self.point)
        ten = md.GetLineNodeTen(self.line, 0)
        return (t, (x, y, z - Z0), math.sqrt(sum(c * c for c in ten)), md.GetLineMaxTen(self.line))

    def close(self):
        try:
            self.md.Close(self.s)
        except Exception:
            pass


def sane(p: Params, samples) -> bool:
    """Every sample finite, the end mass within 1.5 L of the anchor and the
    anchor tension below 100 times the total weight."""
    weight = (p.m + p.w * p.L) * p.g
    for _, pos, ten, tmax in samples:
        if not all(math.isfinite(c) for c in pos) or not (math.isfinite(ten) and math.isfinite(tmax)):
            return False
        if math.sqrt(sum(c * c for c in pos)) > 1.5 * p.L or ten > 100.0 * weight:
            return False
    return True


class _Silenced:
    """Sends file descriptors 1 and 2 to /dev/null (MoorDyn prints its node
    dump when a trial step size blows up)."""

    def __enter__(self):
        sys.stdout.flush()
        sys.stderr.flush()
        self.null = open(os.devnull, "w")
        self.saved = [os.dup(1), os.dup(2)]
        os.dup2(self.null.fileno(), 1)
        os.dup2(self.null.fileno(), 2)
        return self

    def __exit__(self, *exc):
        for fd, saved in zip((1, 2), self.saved):
            os.dup2(saved, fd)
            os.close(saved)
        self.null.close()
        return False


def moordyn_ok(p: Params, segments: int, steps: int, scheme: str) -> bool:
    """Whether a full run in `steps` steps (sampled after every step)
    completes with a sane state throughout."""
    run = MoorDynRun(p, segments, steps, scheme)
    try:
        run.start()
        with _Silenced():
            _, samples = run.run(sampled=True)
    except Exception:
        return False
    finally:
        run.close()
    return sane(p, samples)


def stability_limit(p: Params, segments: int, scheme: str) -> int:
    """The fewest steps (largest stable dtM) by bisection to 1 %."""
    stable, unstable = int(p.t_end / 1e-4), max(1, int(p.t_end / 1e-1))
    while not moordyn_ok(p, segments, stable, scheme):
        unstable, stable = stable, 4 * stable
        if stable > p.t_end / 1e-7:
            raise RuntimeError(f"MoorDyn {scheme} unstable even at dtM = 1e-7")
    while stable > 1.01 * unstable and stable - unstable > 1:
        mid = int(round(math.sqrt(stable * unstable)))
        mid = min(max(mid, unstable + 1), stable - 1)
        if moordyn_ok(p, segments, mid, scheme):
            stable = mid
        else:
            unstable = mid
    return stable


def interpolate(ts, values, grid):
    """Piecewise-linear interpolation of samples (scalars or 3-lists)."""
    out, j = [], 0
    for t in grid:
        while j + 2 < len(ts) and ts[j + 1] < t:
            j += 1
        t0, t1 = ts[j], ts[j + 1]
        f = 0.0 if t1 == t0 else min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        a, b = values[j], values[j + 1]
        if isinstance(a, (list, tuple)):
            out.append([x + f * (y - x) for x, y in zip(a, b)])
        else:
            out.append(a + f * (b - a))
    return out


def moordyn_case(p: Params, segments: int, scheme: str, steps: int, grid, repeat: int, limit: int):
    walls = []
    for _ in range(repeat):
        run = MoorDynRun(p, segments, steps, scheme).start()
        try:
            w, last = run.run(sampled=False)
        finally:
            run.close()
        if not sane(p, last):
            raise RuntimeError(f"MoorDyn {scheme} with {steps} steps went unstable")
        walls.append(w)
    run = MoorDynRun(p, segments, steps, scheme).start()
    try:
        _, samples = run.run(sampled=True)
    finally:
        run.close()
    if not sane(p, samples):
        raise RuntimeError(f"MoorDyn {scheme} with {steps} steps went unstable")
    ts = [s[0] for s in samples]
    return {
        "solver": f"MoorDyn {scheme}",
        "settings": f"N = {segments} segments, dtM = {p.t_end / steps:.3e} s "
                    f"(90 % of the limit {p.t_end / limit:.3e} s)",
        "wall_time_s": statistics.median(walls),
        "wall_times_s": walls,
        "steps": steps,
        "t": list(grid),
        "end_mass": interpolate(ts, [list(s[1]) for s in samples], grid),
        "anchor_tension": interpolate(ts, [s[2] for s in samples], grid),
        "peak_tension_steps_n": max(s[3] for s in samples),
    }


# ----------------------------------------------------------------- tether

def tether_case(p: Params, binary: str, beads: int, tol: float, rate: float, repeat: int):
    cmd = [binary] + p.tether_args() + [f"beads={beads}", f"rtol={tol}", f"atol={tol}",
                                         f"rate={rate}", f"repeat={repeat}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    d = json.loads(out.stdout)
    return {
        "solver": "tether DOPRI5",
        "settings": f"{beads} beads, rtol = atol = {tol:g}",
        "wall_time_s": d["wall_time_s"],
        "wall_times_s": d["wall_times_s"],
        "steps": d["steps_accepted"],
        "rejected": d["steps_rejected"],
        "rhs_evals": d["rhs_evals"],
        "t": d["t"],
        "end_mass": d["end_mass"],
        "anchor_tension": None,
        "peak_anchor_tension_n": d["peak_anchor_tension_n"],
        "peak_tension_steps_n": d["peak_tension_steps_n"],
    }


# ---------------------------------------------------------------- compare

def errors(case, ref):
    """Max and RMS end-mass distance from the reference at common samples."""
    assert len(case["t"]) == len(ref["t"]), "sample counts differ"
    d = []
    for a, b, ta, tb in zip(case["end_mass"], ref["end_mass"], case["t"], ref["t"]):
        assert abs(ta - tb) < 1e-9, (ta, tb)
        d.append(math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b))))
    return max(d), math.sqrt(sum(x * x for x in d) / len(d))


def peak_anchor(case):
    if case.get("anchor_tension") is not None:
        return max(case["anchor_tension"])
    return case["peak_anchor_tension_n"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--length", type=float, default=10.0)
    ap.add_argument("--mass-per-length", type=float, default=0.1)
    ap.add_argument("--diameter", type=float, default=0.01)
    ap.add_argument("--ea", type=float, default=1e5)
    ap.add_argument("--ba", type=float, default=30.0, help="internal damping BA, N s")
    ap.add_argument("--end-mass", type=float, default=5.0)
    ap.add_argument("--gravity", type=float, default=9.80665)
    ap.add_argument("--density", type=float, default=0.0, help="fluid (air) density; 0 = vacuum")
    ap.add_argument("--cd-normal", type=float, default=1.2)
    ap.add_argument("--cd-axial", type=float, default=0.008)
    ap.add_argument("--t-end", type=float, default=3.0)
    ap.add_argument("--segments", default="20", help="MoorDyn segment counts N, comma-separated")
    ap.add_argument("--beads", default="", help="tether bead counts (default: N-1 for each N)")
    ap.add_argument("--schemes", default="RK2,RK4")
    ap.add_argument("--ref-beads", type=int, default=159)
    ap.add_argument("--ref-tol", type=float, default=1e-10)
    ap.add_argument("--tol", type=float, default=1e-6, help="tether's tolerances")
    ap.add_argument("--rate", type=float, default=1000.0, help="sample rate for errors and peaks, Hz")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tether", default=DEFAULT_BIN, help="the built swing example")
    ap.add_argument("--json", help="write all results here")
    a = ap.parse_args()
    try:
        _quiet_moordyn()
    except ImportError:
        print("moordyn is not installed: python3 -m venv /tmp/mdvenv && "
              "/tmp/mdvenv/bin/pip install moordyn numpy", file=sys.stderr)
        return 2
    if not os.path.exists(a.tether):
        print(f"{a.tether} not found: cargo build --release -p tether-core --example swing",
              file=sys.stderr)
        return 2
    p = Params(a)
    segments = [int(x) for x in a.segments.split(",") if x.strip()]
    beads = [int(x) for x in a.beads.split(",") if x.strip()] or [n - 1 for n in segments]

    log = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    log(f"reference: tether, {a.ref_beads} beads, rtol = atol = {a.ref_tol:g} ...")
    ref = tether_case(p, a.tether, a.ref_beads, a.ref_tol, a.rate, 1)
    half = max(2, (a.ref_beads + 1) // 2 - 1)
    ref_half = tether_case(p, a.tether, half, a.ref_tol, a.rate, 1)
    ref_conv = errors(ref_half, ref)
    ref_peak = peak_anchor(ref)
    grid = ref["t"]

    rows = []

    def add(case, own):
        emax, erms = errors(case, ref)
        imax, _ = errors(case, own)
        peak = peak_anchor(case)
        rows.append({
            "solver": case["solver"], "settings": case["settings"],
            "wall_ms": 1e3 * case["wall_time_s"],
            "wall_per_sim_s_ms": 1e3 * case["wall_time_s"] / p.t_end,
            "steps": case["steps"], "rhs_evals": case.get("rhs_evals"),
            "integration_err_max_mm": 1e3 * imax,
            "err_max_mm": 1e3 * emax, "err_rms_mm": 1e3 * erms,
            "peak_anchor_tension_n": peak,
            "peak_err_pct": 100.0 * (peak - ref_peak) / ref_peak,
            "own_peak_anchor_tension_n": peak_anchor(own),
        })

    for n in segments:
        limits = {}
        for scheme in [x.strip() for x in a.schemes.split(",") if x.strip()]:
            log(f"MoorDyn {scheme}, N = {n}: searching the stability limit ...")
            limits[scheme] = stability_limit(p, n, scheme)
        # MoorDyn's own time-converged solution: RK4 at 1/16 of its limit.
        conv_steps = 16 * limits.get("RK4", max(limits.values()))
        log(f"MoorDyn RK4, N = {n}, {conv_steps} steps (time-converged) ...")
        own = moordyn_case(p, n, "RK4", conv_steps, grid, 1, conv_steps)
        for scheme, limit in limits.items():
            # At the limit itself the run is marginal (a different rounding
            # of the same steps can blow up): run at 90 % of the limiting dtM.
            steps = int(math.ceil(limit / MARGIN))
            add(moordyn_case(p, n, scheme, steps, grid, a.repeat, limit), own)
    for b in beads:
        log(f"tether, {b} beads ...")
        own = tether_case(p, a.tether, b, a.ref_tol, a.rate, 1)
        add(tether_case(p, a.tether, b, a.tol, a.rate, a.repeat), own)

    env = "vacuum" if p.rho == 0 else f"fluid density {p.rho} kg/m^3"
    print(f"Swinging line: L = {p.L} m, m_l = {p.w} kg/m, d = {p.d} m, EA = {p.ea:g} N, "
          f"BA = {p.ba} N s, end mass {p.m} kg, g = {p.g} m/s^2, {env}; released straight, "
          f"horizontal and unstretched; t_end = {p.t_end} s.")
    print(f"Reference: tether, {a.ref_beads} beads, rtol = atol = {a.ref_tol:g}: peak anchor "
          f"tension {ref_peak:.2f} N, end mass at t_end ({ref['end_mass'][-1][0]:.4f}, "
          f"{ref['end_mass'][-1][2]:.4f}) m. The same at {half} beads differs by "
          f"{1e3 * ref_conv[0]:.2f} mm max ({1e3 * ref_conv[1]:.2f} mm RMS), peak "
          f"{peak_anchor(ref_half):.2f} N.\n")
    print("| solver | settings | wall (ms) | per simulated s (ms) | steps | integration error, max (mm) | "
          "error vs reference, max / RMS (mm) | peak anchor tension (N) | vs reference |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['solver']} | {r['settings']} | {r['wall_ms']:.1f} | {r['wall_per_sim_s_ms']:.2f} | "
              f"{r['steps']} | {r['integration_err_max_mm']:.3f} | "
              f"{r['err_max_mm']:.2f} / {r['err_rms_mm']:.2f} | "
              f"{r['peak_anchor_tension_n']:.2f} | {r['peak_err_pct']:+.2f} % |")
    print("\nintegration error: against the same code and discretisation converged in time "
          "(MoorDyn RK4 at 1/16 of its limiting dtM; tether at rtol = atol = "
          f"{a.ref_tol:g}).")
    md_rows = [r for r in rows if r["solver"].startswith("MoorDyn")]
    t_rows = [r for r in rows if r["solver"].startswith("tether")]
    print("\nEqual or better accuracy: a tether run whose trajectory error (max, or RMS) is at "
          "most 5 % above the MoorDyn run's and whose peak-tension error is no larger.")
    for m in md_rows:
        for metric in ("err_max_mm", "err_rms_mm"):
            ok = [t for t in t_rows if t[metric] <= 1.05 * m[metric]
                  and abs(t["peak_err_pct"]) <= abs(m["peak_err_pct"]) + 1e-9]
            label = "max" if metric == "err_max_mm" else "RMS"
            if ok:
                best = min(ok, key=lambda t: t["wall_ms"])
                print(f"- vs {m['solver']}, {m['settings']} ({label}): {best['settings']} is "
                      f"{m['wall_ms'] / best['wall_ms']:.2f}x faster")
            else:
                print(f"- vs {m['solver']}, {m['settings']} ({label}): no tether run at equal or "
                      "better accuracy")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"params": vars(a), "reference": {"beads": a.ref_beads, "tol": a.ref_tol,
                       "peak_anchor_tension_n": ref_peak, "half_beads": half,
                       "half_beads_error_mm": [1e3 * ref_conv[0], 1e3 * ref_conv[1]]},
                       "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""MoorDyn beside tether on the issue-20 tow case: a 100 m line towed at 50 m/s.

The case (``scenarios/bench/tow.toml``, with the two changes listed under
"Matching the models"): a 100 m line of the thesis' nominal material
(EA = 278,013 N, 0.1459 N/m, d = 0.0025 m) towed by a point flying level
at 50 m/s through still air, a 5 kg drogue (C_D A = 0.2 m²) at the far
end. The line starts straight, unstretched, trailing behind the towing
point and moving with it; 30 s are simulated, by which time the line has
long settled into its steady towed shape. The compared quantity is that
steady state at t = 30 s: the towed shape (node positions relative to the
towing point, interpolated at 5 m steps of unstretched arc length), the
drogue's position and the tension at the towing point, each against a
converged reference: tether with ``--ref-beads`` (399) beads at
rtol = atol = ``--ref-tol`` (1e-8).

* MoorDyn 2 (Python wheel ``moordyn``), each explicit scheme of
  ``--schemes`` at 90 % of its stability limit (the largest stable dtM,
  found by bisection to 1 % on a ``--bisect-time`` (5 s) run, as in
  ``moordyn_compare.py``; the compared runs are the full 30 s and are
  checked to be sane throughout).
* tether (``tether run``, the CLI: parsing, setup and output included in
  its time), each of ``--integrators`` at ``--tols``.

Matching the models
-------------------
* Frame: MoorDyn has no prescribed-velocity point that starts its line
  moving, and its Init_NoIC starts every node at rest. So MoorDyn runs in
  the towing point's frame: the towing point is a Fixed point and the air
  is a uniform current of -50 m/s (``Currents 1``, ``current_profile.txt``);
  the line at rest in that frame is the line moving with the towing point,
  tether's initial state. (Galilean invariance: gravity is the same, the
  only velocity-dependent forces are the drags, which see the relative
  velocity in both codes.) tether runs the scenario as shipped: the lead
  prescribed at 50 m/s through still air.
* Air: MoorDyn's fluid density WtrDnsty = 1.1117 kg/m³ (U.S. Standard
  Atmosphere 1976 at 1000 m, the scenario's altitude); tether gets
  ``atmosphere = "constant"`` with the same density (``tow.toml`` uses
  "us1976", whose density varies by ≈ 0.2 % over the line's 20 m of drop;
  MoorDyn has one density). MoorDyn adds buoyancy ρ A g per metre, which
  tether does not have: MoorDyn's Mass/m is m_l + ρ A, so that its net
  weight equals ours (its inertia is 0.04 % higher). Added-mass
  coefficients 0 (Ca, CaAx; the drogue's Ca), no volume at the drogue.
* Line drag: MoorDyn's transverse ½ ρ Cd d l |v_n| v_n and axial
  ½ ρ CdAx π d l |v_t| v_t are tether's flat-plate (C_fp = 1.1) and
  skin-friction (C_sf = 0.007) forms: Cd = C_fp, CdAx = C_sf (checked:
  the axial drag MoorDyn reports on a straight line in the current is
  ½ ρ CdAx π d l V²). One difference: MoorDyn splits a node's velocity
  with the node's tangent (the mean of its two segments) and uses the
  node's whole length, tether splits it with each adjacent element's own
  direction for half of that element: the same on a straight line, a
  second-order difference on the gently curved towed line.
* Drogue drag: MoorDyn's point CdA = 0.2 m² gives ½ ρ CdA |v| v, tether's
  follower ½ ρ C_D A |v| v with A = 0.2 m², C_D = 1.
* Internal damping: ``tow.toml``'s damping ratio 0.30 is per element
  (c = 2 ζ √(k m_bead)), which at 100 beads is a material damping
  BA = c l = 2 ζ √(EA m_l) L/100 = 38.6 N s; both codes get that BA
  (tether ``damping_coefficient``, MoorDyn positive BA), so the physics
  does not change with the bead or segment count. (Damping has no effect
  on the steady state; it sets how fast the start transient dies.)
* Discretisation: MoorDyn's N equal segments (half-segment masses at the
  ends, the drogue's half going to the point), tether's n beads with
  half-length end elements; both against the same converged reference.

Setup (MoorDyn only in a benchmark venv, not a project dependency)::

    python3 -m venv /tmp/mdvenv && /tmp/mdvenv/bin/pip install moordyn
    cargo build --release -p tether-cli
    /tmp/mdvenv/bin/python scripts/bench/moordyn_tow.py
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
DEFAULT_BIN = os.path.join(REPO, "target", "release", "tether")

G = 9.80665  # m/s^2
L = 100.0  # m
W = 0.1459  # N/m (0.01 lbf/ft)
M_L = W / G  # kg/m
D = 0.0025  # m
EA = 278013.0  # N
BA = 2.0 * 0.30 * math.sqrt(EA * M_L) * L / 100.0  # N s, tow.toml's zeta at 100 beads
M_END = 5.0  # kg
CDA_END = 0.2  # m^2
RHO = 1.1117  # kg/m^3, US 1976 at 1000 m
V = 50.0  # m/s
CD_N = 1.1  # tether's flat_plate_coefficient default
CD_AX = 0.007  # tether's skin_friction_coefficient default
T_END = 30.0  # s
Z0 = -1.0  # MoorDyn: towing point depth below its fluid surface, m
MARGIN = 0.9  # MoorDyn runs at this fraction of its largest stable dtM
SETTLED = 1e-3  # m/s: a run has settled when no node is faster (towing frame)
OUTER = 0.05  # s, MoorDyn's outer step during the bisection and the sampled run
GRID = [L * k / 20 for k in range(21)]  # arc-length stations of the shape, m

INPUT = """--------------------- MoorDyn Input File ------------------------------------
tow case (tether benchmark, issue 20)
----------------------- LINE TYPES ------------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (-) (-) (-) (-) (-)
rope {d} {w} {ea} {ba} 0 {cd} 0.0 {cdax} 0.0
---------------------- POINTS --------------------------------
ID Type X Y Z Mass Volume CdA Ca
(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
1 Fixed 0 0 {z0} 0 0 0 0
2 Free {xe} 0 {z0} {m} 0 {cda} 0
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
0 WaveKin
1 Currents
1 disableOutTime
------------------------- need this line --------------------------------------
"""

CURRENT = "z ux uy uz\n(m) (m/s) (m/s) (m/s)\n-1000 {u} 0 0\n0 {u} 0 0\n"


class Silenced:
    """File descriptors 1 and 2 to /dev/null (MoorDyn's banner and dumps)."""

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


def interp_shape(s_nodes, pos, grid):
    """Node positions (3-lists) at arc lengths `s_nodes`, linearly
    interpolated at the stations of `grid`."""
    out, j = [], 0
    for s in grid:
        while j + 2 < len(s_nodes) and s_nodes[j + 1] < s:
            j += 1
        s0, s1 = s_nodes[j], s_nodes[j + 1]
        f = min(max((s - s0) / (s1 - s0), 0.0), 1.0)
        out.append([a + f * (b - a) for a, b in zip(pos[j], pos[j + 1])])
    return out


# ---------------------------------------------------------------- MoorDyn

class MoorDynTow:
    """One MoorDyn system of the tow case in a temporary directory."""

    def __init__(self, segments: int, substeps: int, scheme: str):
        """dtM = OUTER / substeps (written a hair above, so that each outer
        step of OUTER is exactly `substeps` MoorDyn steps)."""
        import moordyn
        self.md = moordyn
        self.segments, self.substeps, self.scheme = segments, substeps, scheme
        self.h = OUTER / substeps
        self.dir = tempfile.mkdtemp(prefix="mdtow-")
        area = math.pi / 4 * D * D
        text = INPUT.format(d=D, w=M_L + RHO * area, ea=EA, ba=BA, cd=CD_N, cdax=CD_AX, z0=Z0,
                            xe=-L, m=M_END, cda=CDA_END, L=L, N=segments, scheme=scheme,
                            dt=repr(self.h * (1.0 + 1e-9)), rho=RHO, g=G)
        with open(os.path.join(self.dir, "tow.txt"), "w") as f:
            f.write(text)
        with open(os.path.join(self.dir, "current_profile.txt"), "w") as f:
            f.write(CURRENT.format(u=-V))

    def start(self):
        md = self.md
        cwd = os.getcwd()
        os.chdir(self.dir)  # MoorDyn reads current_profile.txt and writes its logs here
        try:
            with Silenced():
                self.s = md.Create("tow.txt")
                md.Init_NoIC(self.s, [], [])
        finally:
            os.chdir(cwd)
        self.line = md.GetLine(self.s, 1)
        self.point = md.GetPoint(self.s, 2)
        self._straighten()
        return self

    def _straighten(self):
        """Init_NoIC lays the line as a sagging catenary; this replaces its
        internal node positions in the serialised state by the straight
        line (as moordyn_compare.py does), velocities stay zero (at rest in
        the towing frame)."""
        md, s, line = self.md, self.s, self.line
        n = md.GetLineNumberNodes(line)
        raw = md.Serialize(s)
        nd = len(raw) // 8
        vals = list(struct.unpack("<%dd" % nd, raw[: nd * 8]))
        a0 = md.GetLineNodePos(line, 0)
        target = lambda i: (a0[0] - L * i / (n - 1), a0[1], a0[2])  # noqa: E731
        for i in range(1, n - 1):
            p = md.GetLineNodePos(line, i)
            for c in (0, 2):
                if p[c] == target(i)[c]:
                    continue
                for k, x in enumerate(vals):
                    if x == p[c]:
                        vals[k] = target(i)[c]
        md.Deserialize(s, struct.pack("<%dd" % nd, *vals) + raw[nd * 8:])
        for i in range(1, n - 1):
            p = md.GetLineNodePos(line, i)
            if max(abs(p[c] - target(i)[c]) for c in (0, 2)) > 1e-12:
                raise RuntimeError(f"could not straighten MoorDyn's initial line (node {i}: {p})")

    def sane(self) -> bool:
        md = self.md
        x, y, z = md.GetPointPos(self.point)
        ten = md.GetLineMaxTen(self.line)
        if not all(math.isfinite(c) for c in (x, y, z, ten)):
            return False
        return math.sqrt(x * x + y * y + (z - Z0) ** 2) < 1.5 * L and ten < 1e5

    def run_checked(self, t_end: float) -> bool:
        """Steps to t_end in outer steps of OUTER; False when a state goes
        insane or MoorDyn reports an error."""
        k_end = int(round(t_end / OUTER))
        try:
            with Silenced():
                for k in range(k_end):
                    self.md.Step(self.s, [], [], k * OUTER, OUTER)
                    if not self.sane():
                        return False
        except Exception:
            return False
        return True

    def run_timed(self) -> float:
        """The whole run in outer steps of OUTER (600 Step calls, the same
        steps as `run_checked`, no checks); process CPU seconds."""
        k_end = int(round(T_END / OUTER))
        md, s = self.md, self.s
        c0 = time.process_time()
        for k in range(k_end):
            md.Step(s, [], [], k * OUTER, OUTER)
        return time.process_time() - c0

    def max_speed(self) -> float:
        """The largest node speed (towing frame), m/s: ~0 once settled."""
        md, line = self.md, self.line
        v = [md.GetLineNodeVel(line, i) for i in range(md.GetLineNumberNodes(line))]
        v.append(md.GetPointVel(self.point))
        return max(math.sqrt(sum(c * c for c in x)) for x in v)

    def steady(self):
        md, line = self.md, self.line
        n = md.GetLineNumberNodes(line)
        pos = []
        for i in range(n):
            x, y, z = md.GetLineNodePos(line, i)
            pos.append([x, y, z - Z0])
        s_nodes = [L * i / (n - 1) for i in range(n)]
        ten = md.GetLineNodeTen(line, 0)
        return {"shape": interp_shape(s_nodes, pos, GRID), "drogue": pos[-1],
                "nodes_s": s_nodes, "nodes": pos,
                "tension_n": math.sqrt(sum(c * c for c in ten))}

    def close(self):
        try:
            self.md.Close(self.s)
        except Exception:
            pass
        shutil.rmtree(self.dir, ignore_errors=True)


def md_ok(segments, substeps, scheme, t_end):
    run = MoorDynTow(segments, substeps, scheme)
    try:
        run.start()
        return run.run_checked(t_end)
    except Exception:
        return False
    finally:
        run.close()


def md_settled(segments, substeps, scheme):
    """Whether a full 30 s run is sane throughout and ends settled (every
    node slower than SETTLED m/s in the towing frame)."""
    run = MoorDynTow(segments, substeps, scheme)
    try:
        run.start()
        return run.run_checked(T_END) and run.max_speed() < SETTLED
    except Exception:
        return False
    finally:
        run.close()


def settling_limit(segments, scheme, limit):
    """The fewest substeps per OUTER (largest dtM) whose run settles, to
    2 %, searched from 90 % of the stability limit down."""
    unsettled = int(math.ceil(limit / MARGIN))
    if md_settled(segments, unsettled, scheme):
        return unsettled
    settled = 2 * unsettled
    while not md_settled(segments, settled, scheme):
        unsettled, settled = settled, 2 * settled
        if settled > 1e5:
            raise RuntimeError(f"MoorDyn {scheme} never settles")
    while settled > 1.02 * unsettled and settled - unsettled > 1:
        mid = int(round(math.sqrt(settled * unsettled)))
        mid = min(max(mid, unsettled + 1), settled - 1)
        if md_settled(segments, mid, scheme):
            settled = mid
        else:
            unsettled = mid
    return settled


def stability_limit(segments, scheme, t_bis):
    """The fewest substeps per OUTER (largest stable dtM), to 1 %."""
    stable, unstable = 400, 1
    while not md_ok(segments, stable, scheme, t_bis):
        unstable, stable = stable, 4 * stable
        if stable > 1e6:
            raise RuntimeError(f"MoorDyn {scheme} unstable even at dtM = {OUTER / stable:g}")
    while stable > 1.01 * unstable and stable - unstable > 1:
        mid = int(round(math.sqrt(stable * unstable)))
        mid = min(max(mid, unstable + 1), stable - 1)
        if md_ok(segments, mid, scheme, t_bis):
            stable = mid
        else:
            unstable = mid
    return stable


def moordyn_case(segments, scheme, limit, repeat, substeps=None, label=""):
    substeps = substeps or int(math.ceil(limit / MARGIN))
    # Sane throughout the full 30 s at this step?
    run = MoorDynTow(segments, substeps, scheme).start()
    try:
        if not run.run_checked(T_END):
            raise RuntimeError(f"MoorDyn {scheme} N = {segments} at 90 % of its limit went unstable")
        st = run.steady()
        st["max_speed_m_s"] = run.max_speed()
    finally:
        run.close()
    cpus = []
    for _ in range(repeat):
        run = MoorDynTow(segments, substeps, scheme).start()
        try:
            with Silenced():
                cpus.append(run.run_timed())
            timed = run.steady()
        finally:
            run.close()
    assert max(abs(a - b) for a, b in zip(timed["drogue"], st["drogue"])) < 1e-9, \
        "the timed and the checked runs disagree"
    h = OUTER / substeps
    return dict(st, solver=f"MoorDyn {scheme}", settings=f"N = {segments}, dtM {h:.3e} s "
                f"({100 * limit / substeps:.0f} % of the limit {OUTER / limit:.3e}){label}", cpu_s=min(cpus), cpu_all_s=cpus,
                steps=int(round(T_END / h)), dtm_s=h, limit_dtm_s=OUTER / limit)


# ----------------------------------------------------------------- tether

TOML = """name = "tow-moordyn"
description = "tow.toml as matched to MoorDyn (scripts/bench/moordyn_tow.py)"
units = "si"

[simulation]
end_time = {t_end}
output_rate = 1
integrator = "{integrator}"
rtol = {tol}
atol = {tol}

[environment]
atmosphere = "constant"
density = {rho}
speed_of_sound = 336.4
gravity = {g}
ground = false

[release]
altitude = 1000
velocity = [{v}, 0, 0]

[lead]
mass = 1000
area = 1
motion = "prescribed"
velocity = [{v}, 0, 0]

[follower]
mass = {m}
area = {cda}
drag = {{ mach = [0], cd = [1.0] }}

[tether]
length = {L}
linear_weight = {w}
diameter = {d}
stiffness = {ea}
damping_coefficient = {ba}
skin_friction_coefficient = {cdax}
flat_plate_coefficient = {cd}
beads = {beads}

[deployment]
method = "fully-deployed"
"""


def tether_case(binary, beads, integrator, tol, repeat):
    d = tempfile.mkdtemp(prefix="ttow-")
    path = os.path.join(d, "tow.toml")
    with open(path, "w") as f:
        f.write(TOML.format(t_end=T_END, integrator=integrator, tol=tol, rho=RHO, g=G, v=V,
                            m=M_END, cda=CDA_END, L=L, w=W, d=D, ea=EA, ba=BA, cdax=CD_AX,
                            cd=CD_N, beads=beads))
    cpus = []
    try:
        for _ in range(repeat):
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([binary, "run", path, "--nodes", "--out", os.path.join(d, "out")],
                           check=True, capture_output=True, text=True)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
        out = os.path.join(d, "out")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        pos, vel, ten = {}, {}, None
        with open(os.path.join(out, "nodes.csv")) as f:
            for row in csv.DictReader(f):
                if abs(float(row["time_s"]) - T_END) < 1e-9:
                    pos[int(row["node"])] = [float(row[k]) for k in ("x_m", "y_m", "z_m")]
                    vel[int(row["node"])] = [float(row[k]) for k in ("vx_m_s", "vy_m_s", "vz_m_s")]
        with open(os.path.join(out, "elements.csv")) as f:
            for row in csv.DictReader(f):
                if abs(float(row["time_s"]) - T_END) < 1e-9 and int(row["element"]) == 0:
                    ten = float(row["tension_n"])
    finally:
        shutil.rmtree(d, ignore_errors=True)
    n = beads
    lead = pos[0]
    rel = [[p[c] - lead[c] for c in range(3)] for _, p in sorted(pos.items())]
    s_nodes = [0.0] + [(j - 0.5) * L / n for j in range(1, n + 1)] + [L]
    integ = summary["integrator"]
    return {"solver": f"tether {integrator}", "settings": f"{beads} beads, rtol = atol = {tol:g}",
            "shape": interp_shape(s_nodes, rel, GRID), "drogue": rel[-1], "tension_n": ten,
            "nodes_s": s_nodes, "nodes": rel,
            "max_speed_m_s": max(dist(v, vel[0]) for v in vel.values()),
            "cpu_s": min(cpus), "cpu_all_s": cpus, "steps": summary["steps_accepted"],
            "rejected": summary["steps_rejected"],
            "jacobians": sum(v.get("jacobian_evals", 0) for v in integ.values()
                             if isinstance(v, dict))}


# ---------------------------------------------------------------- compare

def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def errors(case, ref):
    """Shape: the largest distance of the case's own nodes from the
    reference's shape at the same unstretched arc length (the reference,
    399 beads, interpolated; no interpolation of the case's nodes, which
    would favour a discretisation whose nodes fall on a fixed grid)."""
    at = interp_shape(ref["nodes_s"], ref["nodes"], case["nodes_s"])
    return {"shape_err_m": max(dist(a, b) for a, b in zip(case["nodes"], at)),
            "drogue_err_m": dist(case["drogue"], ref["drogue"]),
            "tension_err_pct": 100.0 * (case["tension_n"] - ref["tension_n"]) / ref["tension_n"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--segments", default="20,50,100", help="MoorDyn segment counts")
    ap.add_argument("--schemes", default="RK4,RK2", help="MoorDyn explicit schemes")
    ap.add_argument("--beads", default="19,49,99", help="tether bead counts")
    ap.add_argument("--integrators", default="auto", help="tether integrators")
    ap.add_argument("--tols", default="1e-6,1e-4", help="tether tolerances")
    ap.add_argument("--ref-beads", type=int, default=399)
    ap.add_argument("--ref-tol", type=float, default=1e-8)
    ap.add_argument("--bisect-time", type=float, default=5.0, help="s simulated per bisection trial")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs each (the minimum is quoted)")
    ap.add_argument("--tether", default=DEFAULT_BIN, help="the built tether CLI")
    ap.add_argument("--json", help="write all results here")
    ap.add_argument("--ref-json", help="take the reference from an earlier --json file")
    ap.add_argument("--known", help="skip the bisections: a --json file of an earlier run whose "
                    "MoorDyn rows (scheme, N, dtM) are rerun, CPU times re-measured")
    ap.add_argument("--accuracy", default="2,1,0.1",
                    help="shape error mm, drogue error mm, |tension error| %%: the cheapest run of "
                         "each code meeting all three is compared")
    a = ap.parse_args()
    try:
        import moordyn  # noqa: F401
    except ImportError:
        print("moordyn is not installed: pip install moordyn (in a venv)", file=sys.stderr)
        return 2
    log = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    if a.ref_json:
        with open(a.ref_json) as f:
            old = json.load(f)
        ref, half, ref_half = old["reference"], old["half_beads"], old["half_beads_errors"]
        a.ref_beads, a.ref_tol = old["params"]["ref_beads"], old["params"]["ref_tol"]
    else:
        log(f"reference: tether auto, {a.ref_beads} beads, rtol = atol = {a.ref_tol:g} ...")
        ref = tether_case(a.tether, a.ref_beads, "auto", a.ref_tol, 1)
        half = (a.ref_beads + 1) // 2 - 1
        ref_half = errors(tether_case(a.tether, half, "auto", a.ref_tol, 1), ref)

    rows = []
    known = []
    if a.known:
        with open(a.known) as f:
            known = [r for r in json.load(f)["rows"] if r["solver"].startswith("MoorDyn")]
        a.segments = ""
    for r in known:
        scheme = r["solver"].split()[1]
        n = int(r["settings"].split(",")[0].split("=")[1])
        limit = int(round(OUTER / r["limit_dtm_s"]))
        sub = int(round(OUTER / r["dtm_s"]))
        log(f"MoorDyn {scheme}, N = {n}, {sub} substeps (known) ...")
        c = moordyn_case(n, scheme, limit, a.repeat, sub,
                         ", settles" if r["settings"].endswith("settles") else "")
        rows.append(dict(c, **errors(c, ref)))
    for n in [int(x) for x in a.segments.split(",") if x.strip()]:
        for scheme in [x.strip() for x in a.schemes.split(",") if x.strip()]:
            log(f"MoorDyn {scheme}, N = {n}: stability limit ...")
            limit = stability_limit(n, scheme, a.bisect_time)
            log(f"  dtM limit {OUTER / limit:.3e} s; timed runs ...")
            c = moordyn_case(n, scheme, limit, a.repeat)
            rows.append(dict(c, **errors(c, ref)))
            log(f"  largest dtM that settles ...")
            sl = settling_limit(n, scheme, limit)
            if sl != int(math.ceil(limit / MARGIN)):
                c = moordyn_case(n, scheme, limit, a.repeat, sl, ", settles")
                rows.append(dict(c, **errors(c, ref)))
    for b in [int(x) for x in a.beads.split(",") if x.strip()]:
        for integ in [x.strip() for x in a.integrators.split(",") if x.strip()]:
            for tol in [float(x) for x in a.tols.split(",") if x.strip()]:
                log(f"tether {integ}, {b} beads, {tol:g} ...")
                c = tether_case(a.tether, b, integ, tol, a.repeat)
                rows.append(dict(c, **errors(c, ref)))

    print(f"Tow case: L = {L} m, m_l = {M_L:.6f} kg/m, d = {D} m, EA = {EA:g} N, BA = {BA:.2f} N s, "
          f"drogue {M_END} kg with C_D A = {CDA_END} m^2, air {RHO} kg/m^3 at {V} m/s, "
          f"Cd = {CD_N}, CdAx = {CD_AX}; steady state at t = {T_END} s.")
    print(f"Reference: tether auto, {a.ref_beads} beads, rtol = atol = {a.ref_tol:g}: tension at "
          f"the towing point {ref['tension_n']:.3f} N, drogue at ({ref['drogue'][0]:.3f}, "
          f"{ref['drogue'][2]:.3f}) m from it. {half} beads differ from it by "
          f"{1e3 * ref_half['shape_err_m']:.2f} mm (shape), {1e3 * ref_half['drogue_err_m']:.2f} mm "
          f"(drogue), {ref_half['tension_err_pct']:+.4f} % (tension).\n")
    print("| solver | settings | CPU (s) | steps | max node speed at t_end (m/s) | shape error, max (mm) "
          "| drogue error (mm) | tension at towing point (N) | vs reference |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['solver']} | {r['settings']} | {r['cpu_s']:.3f} | {r['steps']} | "
              f"{r.get('max_speed_m_s', float('nan')):.1e} | "
              f"{1e3 * r['shape_err_m']:.1f} | {1e3 * r['drogue_err_m']:.1f} | "
              f"{r['tension_n']:.3f} | {r['tension_err_pct']:+.3f} % |")
    print("\nMoorDyn at 90 % of its stability limit stays bounded but does not settle (nodes "
          f"still faster than {SETTLED} m/s at t = {T_END} s); the rows marked 'settles' use the "
          "largest dtM (to 2 %) whose run does.")
    print("\nEqual or better accuracy (settled MoorDyn runs only): a tether run whose shape and drogue errors are at most 5 % "
          "above the MoorDyn run's and whose tension error is no larger.")
    md_rows = [r for r in rows if r["solver"].startswith("MoorDyn")]
    t_rows = [r for r in rows if r["solver"].startswith("tether")]
    for m in md_rows:
        if m["max_speed_m_s"] >= SETTLED:
            continue
        ok = [t for t in t_rows if t["shape_err_m"] <= 1.05 * m["shape_err_m"]
              and t["drogue_err_m"] <= 1.05 * m["drogue_err_m"]
              and abs(t["tension_err_pct"]) <= abs(m["tension_err_pct"]) + 1e-9]
        if ok:
            best = min(ok, key=lambda t: t["cpu_s"])
            print(f"- vs {m['solver']}, {m['settings']}: {best['solver']}, {best['settings']} is "
                  f"{m['cpu_s'] / best['cpu_s']:.1f}x faster ({m['cpu_s']:.3f} vs "
                  f"{best['cpu_s']:.3f} CPU s)")
        else:
            print(f"- vs {m['solver']}, {m['settings']}: no tether run at equal or better accuracy")
    shape_mm, drogue_mm, ten_pct = [float(x) for x in a.accuracy.split(",")]
    meets = lambda r: (1e3 * r["shape_err_m"] <= shape_mm and 1e3 * r["drogue_err_m"] <= drogue_mm  # noqa: E731
                       and abs(r["tension_err_pct"]) <= ten_pct
                       and r.get("max_speed_m_s", 0.0) < SETTLED)
    print(f"\nAt a fixed accuracy (shape within {shape_mm} mm, drogue within {drogue_mm} mm, tension "
          f"within {ten_pct} %, settled), the cheapest run of each:")
    best_t = min([t for t in t_rows if meets(t)], key=lambda t: t["cpu_s"], default=None)
    for scheme in sorted({m["solver"] for m in md_rows}):
        ok = [m for m in md_rows if m["solver"] == scheme and meets(m)]
        if not ok or best_t is None:
            print(f"- {scheme}: none meets it" if not ok else "- tether: none meets it")
            continue
        bm = min(ok, key=lambda m: m["cpu_s"])
        print(f"- {scheme}, {bm['settings']}: {bm['cpu_s']:.3f} CPU s; {best_t['solver']}, "
              f"{best_t['settings']}: {best_t['cpu_s']:.3f} CPU s: {bm['cpu_s'] / best_t['cpu_s']:.1f}x")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"params": vars(a), "reference": ref, "half_beads": half,
                       "half_beads_errors": ref_half, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    rc = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(rc)  # the moordyn wheel can crash in its finalisers at interpreter exit

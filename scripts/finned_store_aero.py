#!/usr/bin/env python3
"""Writes scenarios/frost1999/finned-store-aero.csv: plausible body-axis
aerodynamic coefficients of a generic finned store of 1.5 ft (0.457 m)
diameter (the thesis' reference area 1.77 ft^2) and 4 calibers length, for
the rigid follower of scenarios/frost1999/rigid-follower.toml.

Derivation (documented in docs/model.md, "Rigid end bodies"):
- axial force at zero incidence CA0(M) = 2 x the generic low-drag-bomb
  Cd(M) of tether_core::drag_table (the thesis' follower has twice the
  lead's drag coefficient, so the rigid follower has the point-mass
  follower's drag at zero angle of attack); CA = CA0 cos(alpha);
- normal force after Allen & Perkins (NACA TR 1048, 1951): potential term
  (CNa/2) sin(2 alpha) plus viscous crossflow eta Cdc sin^2(alpha), with
  CNa = 8 /rad (slender body 2 /rad plus a cruciform tail) below Mach 0.8,
  9 /rad transonic, 7 /rad at Mach 2, and eta Cdc = 1.2;
- pitching moment about the centre of mass for a static margin of 1.5
  calibers at small incidence: Cm = -1.5 CNa sin(alpha) (restoring at every
  alpha in (0, 180) deg, zero and unstable at 180 deg, flying tail first).
The pitch-damping sum Cmq + Cmalphadot and the roll damping Clp are per
Mach in the scenario itself.

Run: python3 scripts/finned_store_aero.py
"""
import math
import os

BOMB = [(0.00, 0.200), (0.30, 0.200), (0.50, 0.202), (0.60, 0.205), (0.70, 0.212),
        (0.80, 0.228), (0.85, 0.245), (0.90, 0.280), (0.95, 0.340), (1.00, 0.395),
        (1.05, 0.430), (1.10, 0.435), (1.20, 0.420), (1.40, 0.385), (1.60, 0.355),
        (1.80, 0.330), (2.00, 0.310)]


def bomb_cd(m):
    for (m0, c0), (m1, c1) in zip(BOMB, BOMB[1:]):
        if m0 <= m <= m1:
            return c0 + (c1 - c0) * (m - m0) / (m1 - m0)
    return BOMB[-1][1]


def cn_alpha(m):
    pts = [(0.0, 8.0), (0.8, 8.0), (1.0, 9.0), (1.2, 9.0), (2.0, 7.0)]
    for (m0, c0), (m1, c1) in zip(pts, pts[1:]):
        if m0 <= m <= m1:
            return c0 + (c1 - c0) * (m - m0) / (m1 - m0)
    return pts[-1][1]


MACH = [0.0, 0.5, 0.8, 0.9, 1.0, 1.1, 1.4, 2.0]
ALPHA = [0, 2, 4, 6, 8, 10, 15, 20, 30, 45, 60, 90, 120, 150, 180]


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "scenarios", "frost1999",
                       "finned-store-aero.csv")
    with open(out, "w") as f:
        f.write("# Generic finned store, written by scripts/finned_store_aero.py (see there).\n")
        f.write("# alpha: total angle of attack, deg; coefficients on S = 1.77 ft^2, d = 1.5 ft;\n")
        f.write("# cm about the centre of mass.\n")
        f.write("mach,alpha,ca,cn,cm\n")
        for m in MACH:
            for a in ALPHA:
                r = math.radians(a)
                ca = 2.0 * bomb_cd(m) * math.cos(r)
                cn = 0.5 * cn_alpha(m) * math.sin(2 * r) + 1.2 * math.sin(r) ** 2
                cm = -1.5 * cn_alpha(m) * math.sin(r)
                f.write(f"{m},{a},{ca:.6f},{cn:.6f},{cm:.6f}\n")
    print("wrote", os.path.normpath(out))


if __name__ == "__main__":
    main()

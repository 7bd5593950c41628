#!/usr/bin/env python3
"""Reference numbers of the rigid-body validation tests
(crates/tether-core/tests/val_rigid_body.rs), from closed forms:

1. the polhode period of a torque-free body (Euler's equations solved with
   Jacobi elliptic functions, Landau & Lifshitz, Mechanics, section 37):
   with principal moments I1 < I2 < I3, angular momentum M and energy E,
   for M^2 > 2 E I2
       omega_p = sqrt((I3 - I2)(M^2 - 2 E I1) / (I1 I2 I3)),
       k^2     = (I2 - I1)(2 E I3 - M^2) / ((I3 - I2)(M^2 - 2 E I1)),
   (I1 and I3 swapped for M^2 < 2 E I2), and the angular velocity repeats
   after T = 4 K(k) / omega_p (cn and sn have period 4K);
2. the compound pendulum's small-oscillation period 2 pi sqrt(I_pivot/(m g d))
   and the slow mode of the same body hung by a massless rod of length L.

Run: python3 scripts/rigid_body_reference.py (needs numpy and scipy).
"""
import numpy as np
from scipy.special import ellipk


def polhode_period(inertia, omega):
    i1, i2, i3 = inertia
    w = np.asarray(omega, dtype=float)
    moments = np.asarray(inertia, dtype=float)
    m2 = float(np.sum((moments * w) ** 2))
    e2 = float(np.sum(moments * w * w))  # 2 E
    if m2 < e2 * i2:
        i1, i3 = i3, i1
    wp = np.sqrt((i3 - i2) * (m2 - e2 * i1) / (i1 * i2 * i3))
    k2 = (i2 - i1) * (e2 * i3 - m2) / ((i3 - i2) * (m2 - e2 * i1))
    return 4.0 * ellipk(k2) / wp, k2


def main():
    cases = [((1.0, 2.0, 3.0), (0.5, 0.0, 3.0)), ((1.0, 2.0, 3.0), (3.0, 0.0, 0.5))]
    for inertia, omega in cases:
        t, k2 = polhode_period(inertia, omega)
        print(f"polhode I={inertia} omega0={omega}: k^2 = {k2:.15g}, T = {t:.15g} s")
    m, g, i_cm, d, rod = 10.0, 9.80665, 0.4, 0.5, 0.01
    ip = i_cm + m * d * d
    print(f"compound pendulum m={m} I_cm={i_cm} d={d}: T = {2*np.pi*np.sqrt(ip/(m*g*d)):.15g} s")
    mass = np.array([[m * rod * rod, m * rod * d], [m * rod * d, m * d * d + i_cm]])
    stiff = np.array([[m * g * rod, 0.0], [0.0, m * g * d]])
    w2 = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real
    print(f"  hung by a rod of {rod} m: slow-mode T = {2*np.pi/np.sqrt(w2.min()):.15g} s")


if __name__ == "__main__":
    main()

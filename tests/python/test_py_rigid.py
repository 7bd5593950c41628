"""Rigid end bodies from Python: `Result.rotation()` of the shipped
rigid-follower scenario (scenarios/frost1999/rigid-follower.toml) against
independent facts.

- the attitude is a unit quaternion;
- the Euler angles are those of the quaternion, by this file's own formulas
  (the rotation matrix of q by the quaternion product, and the angles of
  R = R_z(psi) R_y(-theta) R_x(phi), docs/model.md "Axes and attitude");
- every array equals the `tether run` command's bodies.csv, bit for bit;
- the angular velocity is 2 q* (x) dq/dt of the attitude's finite differences;
- alpha, beta and the total angle of attack follow from the attachment
  point's velocity (Result.follower), the rates and the attachment offset;
- the summary's rigid_bodies extremes bound the samples' and its impact
  attitude is the last airborne attitude.

The command is $TETHER_BIN, else target/release/tether or target/debug/tether
of this repository.
"""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path
from typing import Any, Dict

import numpy as np
import numpy.typing as npt
import pytest

import tether
from _helpers import REPO, tether_bin

SCENARIO = REPO / "scenarios" / "frost1999" / "rigid-follower.toml"
#: Shortened to 20 s (the snatch at about 5.8 s and the follower's pitch
#: response after it; the impact needs the whole 45 s) and 40 beads, to keep
#: the test short, and sampled at 1 kHz for the finite differences (the
#: store's short-period pitch oscillation after the snatch is about 7 Hz);
#: both runs use the same overrides.
SETS = {"simulation.end_time": 20.0, "tether.beads": 40, "simulation.output_rate": 1000.0}
#: The attachment point, body axes, m: [3, 0, 0] ft in the scenario.
ATTACHMENT_M = np.array([3 * 0.3048, 0.0, 0.0])


def scenario() -> tether.Scenario:
    s = tether.Scenario.from_toml(SCENARIO)
    for k, v in SETS.items():
        s.set(k, v)
    return s


@pytest.fixture(scope="module")
def result() -> tether.Result:
    return tether.run(scenario())


@pytest.fixture(scope="module")
def rot(result: tether.Result) -> Dict[str, npt.NDArray[np.float64]]:
    r = result.rotation("follower")
    assert r is not None
    return r


@pytest.fixture(scope="module")
def bodies_csv(tmp_path_factory: pytest.TempPathFactory) -> Dict[str, Any]:
    out = tmp_path_factory.mktemp("rigid") / "out"
    cmd = [str(tether_bin()), "run", str(SCENARIO), "--out", str(out), "--quiet"]
    for k, v in SETS.items():
        cmd += ["--set", f"{k}={v:g}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    with open(out / "bodies.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {
        "rows": rows,
        "summary": json.loads((out / "summary.json").read_text()),
    }


def quat_matrix(q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Rotation matrices (T, 3, 3) of unit quaternions (T, 4) = (w, x, y, z),
    column j = q (x) e_j (x) q*, by the Hamilton product."""

    def mul(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        aw, ax, ay, az = a.T
        bw, bx, by, bz = b.T
        return np.stack(
            [
                aw * bw - ax * bx - ay * by - az * bz,
                aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw,
            ],
            axis=1,
        )

    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    cols = []
    for j in range(3):
        e = np.zeros_like(q)
        e[:, j + 1] = 1.0
        cols.append(mul(mul(q, e), conj)[:, 1:])
    return np.stack(cols, axis=2)


def euler_matrix(ypr: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """R_z(psi) R_y(-theta) R_x(phi) for rows (psi, theta, phi)."""

    def rz(a: float) -> npt.NDArray[np.float64]:
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def ry(a: float) -> npt.NDArray[np.float64]:
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def rx(a: float) -> npt.NDArray[np.float64]:
        c, s = np.cos(a), np.sin(a)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    return np.stack([rz(p) @ ry(-t) @ rx(f) for p, t, f in ypr])


def test_arrays_and_shapes(result: tether.Result, rot: Dict[str, Any]) -> None:
    assert result.rotation("lead") is None  # the lead is a point mass
    with pytest.raises(ValueError, match="lead"):
        result.rotation("reel")
    t = len(result.time)
    shapes = {
        "attitude": (t, 4),
        "yaw_pitch_roll": (t, 3),
        "angular_velocity": (t, 3),
        "centre_of_mass": (t, 3),
        "aero_moment": (t, 3),
        "alpha": (t,),
        "beta": (t,),
        "total_alpha": (t,),
    }
    assert {k: v.shape for k, v in rot.items()} == shapes
    for v in rot.values():
        assert np.all(np.isfinite(v))
    # The follower pitches after the snatch: it does turn, and the air
    # pushes back.
    assert np.max(np.abs(rot["angular_velocity"])) > 0.1
    assert np.max(np.abs(rot["aero_moment"])) > 1.0


def test_attitude_is_a_unit_quaternion(rot: Dict[str, Any]) -> None:
    n = np.linalg.norm(rot["attitude"], axis=1)
    assert np.max(np.abs(n - 1.0)) < 1e-12


def test_euler_angles_are_the_quaternion_s(rot: Dict[str, Any]) -> None:
    q = rot["attitude"]
    r = quat_matrix(q)
    # Own formulas for R = R_z(psi) R_y(-theta) R_x(phi): its first column is
    # (cos psi cos theta, sin psi cos theta, sin theta), its last row
    # (., cos theta sin phi, cos theta cos phi).
    psi = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    theta = np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0))
    phi = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    ypr = rot["yaw_pitch_roll"]
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    for k, mine in enumerate([psi, theta, phi]):
        assert np.max(np.abs(wrap(ypr[:, k] - mine))) < 1e-9, k
    # And the other way: the matrix of the angles is the quaternion's.
    assert np.max(np.abs(euler_matrix(ypr) - r)) < 1e-9
    # The follower pitches in the vertical plane of its flight: pitch moves,
    # yaw and roll stay near zero (a symmetric release).
    assert np.ptp(ypr[:, 1]) > 0.05


def test_arrays_equal_the_cli_bodies_csv(
    result: tether.Result, rot: Dict[str, Any], bodies_csv: Dict[str, Any]
) -> None:
    rows = [r for r in bodies_csv["rows"] if r["body"] == "follower"]
    assert len(rows) == len(bodies_csv["rows"]) == len(result.time)
    col = lambda name: np.array([float(r[name]) for r in rows])  # noqa: E731
    np.testing.assert_array_equal(col("time_s"), result.time)
    pairs = {
        "attitude": ["qw", "qx", "qy", "qz"],
        "yaw_pitch_roll": ["yaw_rad", "pitch_rad", "roll_rad"],
        "angular_velocity": ["p_rad_s", "q_rad_s", "r_rad_s"],
        "centre_of_mass": ["cm_x_m", "cm_y_m", "cm_z_m"],
        "aero_moment": ["moment_x_n_m", "moment_y_n_m", "moment_z_n_m"],
    }
    for key, cols in pairs.items():
        for k, c in enumerate(cols):
            np.testing.assert_array_equal(rot[key][:, k], col(c), err_msg=c)
    for key, c in [("alpha", "alpha_rad"), ("beta", "beta_rad"), ("total_alpha", "total_alpha_rad")]:
        np.testing.assert_array_equal(rot[key], col(c), err_msg=c)
    py = {k: v for k, v in result.summary.items() if k != "wall_time_s"}
    cli = {k: v for k, v in bodies_csv["summary"].items() if k != "wall_time_s"}
    assert py["rigid_bodies"] == cli["rigid_bodies"]


def test_angular_velocity_is_the_attitude_s_rate(result: tether.Result, rot: Dict[str, Any]) -> None:
    # q' = 1/2 q (x) (0, w), so (0, w) = 2 q* (x) q'; q' by central
    # differences of the sampled attitude (1 kHz).
    t = result.time
    q = rot["attitude"]
    dq = (q[2:] - q[:-2]) / (t[2:] - t[:-2])[:, None]
    w, x, y, z = q[1:-1].T
    dw, dx, dy, dz = dq.T
    # Vector part of 2 conj(q) (x) dq.
    fd = 2.0 * np.stack(
        [
            w * dx - x * dw - y * dz + z * dy,
            w * dy + x * dz - y * dw - z * dx,
            w * dz - x * dy + y * dx - z * dw,
        ],
        axis=1,
    )
    omega = rot["angular_velocity"][1:-1]
    scale = np.max(np.abs(omega))
    assert scale > 0.1
    # The error of a central difference is h^2/6 |q'''|; for the 7 Hz
    # oscillation sampled at 1 kHz, (2 pi 7 / 1000)^2 / 6 = 0.03 % of its
    # amplitude.
    err = np.max(np.abs(fd - omega))
    assert err < 0.002 * scale, (err, scale)


def test_angles_of_attack_from_the_attachment_point_velocity(
    result: tether.Result, rot: Dict[str, Any]
) -> None:
    # Still air: the centre of mass's air velocity is the attachment point's
    # velocity minus (R w) x (R r); alpha = atan2(-w_b, u_b), beta =
    # atan2(-v_b, sqrt(u_b^2 + w_b^2)), total alpha = atan2(|(v_b, w_b)|, u_b).
    r = quat_matrix(rot["attitude"])
    v_att = result.follower.velocity
    omega_w = np.einsum("tij,tj->ti", r, rot["angular_velocity"])
    rho = np.einsum("tij,j->ti", r, ATTACHMENT_M)
    v_cm = v_att - np.cross(omega_w, rho)
    u, v, w = np.einsum("tji,tj->ti", r, v_cm).T
    assert np.min(np.hypot(u, np.hypot(v, w))) > 50.0
    np.testing.assert_allclose(rot["alpha"], np.arctan2(-w, u), rtol=0, atol=1e-9)
    np.testing.assert_allclose(rot["beta"], np.arctan2(-v, np.hypot(u, w)), rtol=0, atol=1e-9)
    np.testing.assert_allclose(rot["total_alpha"], np.arctan2(np.hypot(v, w), u), rtol=0, atol=1e-9)
    # And the centre of mass is the attachment point minus R r.
    np.testing.assert_allclose(
        rot["centre_of_mass"], result.follower.position - rho, rtol=0, atol=1e-6
    )


def test_summary_extremes_bound_the_samples(result: tether.Result, rot: Dict[str, Any]) -> None:
    s = result.summary["rigid_bodies"]
    assert s["lead"] is None
    f = s["follower"]
    # Extremes over the accepted steps, the samples' over the 1 ms grid of
    # the dense output: the same to within what the body turns in a step.
    assert f["max_total_alpha_rad"] == pytest.approx(np.max(rot["total_alpha"]), rel=0.01)
    i = int(np.argmax(rot["total_alpha"]))
    assert f["max_total_alpha_time_s"] == pytest.approx(result.time[i], abs=0.005)
    rate = np.linalg.norm(rot["angular_velocity"], axis=1)
    assert f["max_angular_rate_rad_s"] == pytest.approx(np.max(rate), rel=0.01)
    i = int(np.argmax(rate))
    assert f["max_angular_rate_time_s"] == pytest.approx(result.time[i], abs=0.005)
    # 20 s: not landed yet.
    assert f["impact_attitude"] is None and f["impact_yaw_pitch_roll_rad"] is None


def test_impact_attitude_is_the_landed_attitude() -> None:
    # Released at 2000 ft instead of 25000 ft so that the store lands
    # 14 s after release; the run ends at its impact.
    s = scenario()
    s.set("release.altitude", 2000.0)
    s.set("simulation.end_time", 45.0)
    s.set("simulation.output_rate", 100.0)
    res = tether.run(s)
    f = res.summary["rigid_bodies"]["follower"]
    t_impact = res.summary["follower_impact_time_s"]
    assert t_impact is not None and 0 <= t_impact - res.time[-1] < 0.01
    q = np.array(f["impact_attitude"])
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    rot = res.rotation("follower")
    assert rot is not None
    # The last sample is less than 10 ms before the impact: since |q'| =
    # |w| / 2, the attitude moved by at most that times the gap since
    # (with a 10 % margin for the rate's change).
    gap = t_impact - res.time[-1]
    bound = 1.1 * 0.5 * np.linalg.norm(rot["angular_velocity"][-1]) * gap + 1e-9
    assert np.linalg.norm(rot["attitude"][-1] - q) <= bound
    # Its Euler angles, by this file's formulas.
    r = quat_matrix(q[None, :])[0]
    mine = [
        np.arctan2(r[1, 0], r[0, 0]),
        np.arcsin(np.clip(r[2, 0], -1.0, 1.0)),
        np.arctan2(r[2, 1], r[2, 2]),
    ]
    np.testing.assert_allclose(f["impact_yaw_pitch_roll_rad"], mine, rtol=0, atol=1e-9)
    # Nose down into the ground.
    assert f["impact_yaw_pitch_roll_rad"][1] < -0.3

#!/usr/bin/env python3
"""The rigid-follower study of docs/frost1999.md ("Rigid follower"): runs
scenarios/frost1999/nominal.toml and rigid-follower.toml and draws
docs/figures/frost1999-rigid-follower.png (follower pitch, total angle of
attack and pitch rate through the snatch; follower-end tension of both).

Run: TETHER_BIN=target/release/tether python3 scripts/rigid_follower_study.py
(needs matplotlib).
"""
import csv
import json
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..")
BIN = os.environ.get("TETHER_BIN", "tether")


def run(name, out):
    subprocess.run([BIN, "run", os.path.join(ROOT, "scenarios", "frost1999", name + ".toml"),
                    "--out", out, "--quiet"], check=True)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "timeseries.csv")) as f:
        series = list(csv.DictReader(f))
    bodies = []
    if os.path.exists(os.path.join(out, "bodies.csv")):
        with open(os.path.join(out, "bodies.csv")) as f:
            bodies = [r for r in csv.DictReader(f) if r["body"] == "follower"]
    return summary, series, bodies


def main():
    tmp = tempfile.mkdtemp()
    pm, pm_ts, _ = run("nominal", os.path.join(tmp, "pm"))
    rb, rb_ts, rb_bodies = run("rigid-follower", os.path.join(tmp, "rb"))
    metrics = ["snatch_time_s", "snatch_load_n", "lead_range_m", "lead_impact_deviation_m",
               "follower_range_m", "steps_accepted", "rhs_evals"]
    for k in metrics:
        a, b = pm["metrics"].get(k) if "metrics" in pm else pm.get(k), \
            rb["metrics"].get(k) if "metrics" in rb else rb.get(k)
        print(f"{k:28s} point mass {a}   rigid {b}")
    t = [float(r["time_s"]) for r in rb_bodies]
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax[0].plot(t, [57.29578 * float(r["pitch_rad"]) for r in rb_bodies], label="pitch θ")
    ax[0].plot(t, [57.29578 * float(r["total_alpha_rad"]) for r in rb_bodies], label="total α")
    ax[0].set_ylabel("deg")
    ax[0].legend()
    ax[1].plot(t, [57.29578 * float(r["q_rad_s"]) for r in rb_bodies], label="pitch rate q (body)")
    ax[1].set_ylabel("deg/s")
    ax[1].legend()
    for ts, label in [(pm_ts, "point-mass follower"), (rb_ts, "rigid follower")]:
        ax[2].plot([float(r["time_s"]) for r in ts],
                   [float(r["tension_follower_end_n"]) / 1000 for r in ts], label=label)
    ax[2].set_ylabel("follower-end tension, kN")
    ax[2].set_xlabel("time, s")
    ax[2].legend()
    ax[2].set_xlim(4.5, 12)
    fig.suptitle("Frost (1999) nominal case: rigid finned follower towed at its nose")
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "figures", "frost1999-rigid-follower.png")
    fig.savefig(out, dpi=110)
    print("wrote", os.path.normpath(out))


if __name__ == "__main__":
    main()

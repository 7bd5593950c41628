"""Helpers shared by the Python tests (imported as a plain module: pytest puts
this folder on sys.path)."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def tether_bin() -> Path:
    """The `tether` binary: $TETHER_BIN, else target/release or target/debug."""
    env = os.environ.get("TETHER_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "tether"
        if p.exists():
            return p
    pytest.skip("no tether binary: build it (cargo build -p tether-cli) or set TETHER_BIN")


#: A scenario with a structure: a 2 m tether of 4 beads hanging from a fixed
#: lead swings (the follower starts at 5 m/s sideways) up into the edge of a
#: horizontal panel above it (edge 3, along y at x = 0.8 m, z = -0.6 m),
#: bends round the edge and swings back off it; flat Earth, vacuum, 1.5 s
#: at 1 kHz.
SPACE_SCENARIO = """
name = "edge-swing"
units = "si"

[simulation]
end_time = 1.5
output_rate = 1000
rtol = 1e-8
atol = 1e-9

[environment]
gravity = 9.81
atmosphere = "vacuum"
ground = false

[release]
altitude = 0

[lead]
mass = 100
area = 0
motion = "fixed"

[follower]
mass = 1
area = 0
velocity = [5, 0, 0]

[tether]
length = 2
linear_density = 0.01
diameter = 0.001
stiffness = 1e4
damping_ratio = 0
beads = 4

[deployment]
method = "fully-deployed"
direction = [0, 0, -1]

[[structure.quad]]
name = "solar panel"
corners = [[0.8, -1, -0.6], [2, -1, -0.6], [2, 1, -0.6], [0.8, 1, -0.6]]
thickness = 0.01
friction = 0.3
restitution = 0.5
"""

#: The quad of SPACE_SCENARIO: its name, corners (m) and friction.
SPACE_QUAD_NAME = "solar panel"
SPACE_QUAD_CORNERS = [[0.8, -1.0, -0.6], [2.0, -1.0, -0.6], [2.0, 1.0, -0.6], [0.8, 1.0, -0.6]]
SPACE_QUAD_FRICTION = 0.3
#: The edge of that quad the line meets (from corner 3 to corner 0).
SPACE_CONTACT_EDGE = 3


def run_cli(scenario: Path, out: Path) -> None:
    """Runs `tether run SCENARIO --out OUT --quiet`; fails the test on an error."""
    import subprocess

    proc = subprocess.run(
        [str(tether_bin()), "run", str(scenario), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr

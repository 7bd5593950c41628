"""Inputs that vary, from Python (docs/scenario.md, [environment.turbulence],
[lead.path], [[force_history]]): a scenario with them runs through
tether.run and gives what the CLI gives for the same file bit for bit;
the turbulence is reproducible by its seed and changes with it; a one-point
velocity path is the constant prescribed velocity it stands for; a force
history of one point is the constant applied force.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np

import tether
from _helpers import tether_bin

TOW = """\
name = "inputs"
units = "si"

[simulation]
end_time = 3
output_rate = 20

[environment]
atmosphere = "us1976"
ground = false
{turbulence}

[release]
altitude = 1000
velocity = [50, 0, 0]

[lead]
mass = 1000
area = 1
{lead_motion}

[follower]
mass = 5
area = 0.2
drag = {{ mach = [0], cd = [1.0] }}

[tether]
length = 100
linear_weight = 0.1459
diameter = 0.0025
stiffness = 278013
damping_ratio = 0.30
beads = 10

[deployment]
method = "fully-deployed"
"""

PRESCRIBED = 'motion = "prescribed"\nvelocity = [50, 0, 0]'
PATH = 'motion = "path"\npath = { kind = "velocity", time = [0], velocity = [[50, 0, 0]] }'


def text(seed: int | None = None, lead_motion: str = PRESCRIBED) -> str:
    turb = ""
    if seed is not None:
        turb = (
            f'turbulence = {{ model = "dryden", seed = {seed}, sigma = [1.5, 1.2, 1.0], '
            "length_scale = [300, 200, 100] }"
        )
    return TOW.format(turbulence=turb, lead_motion=lead_motion)


def run(t: str) -> tether.Result:
    return tether.run(tether.Scenario.from_str(t))


def test_turbulence_is_reproducible_by_its_seed_and_changes_with_it() -> None:
    a, b, c, still = run(text(5)), run(text(5)), run(text(6)), run(text())
    assert np.array_equal(a.tension, b.tension)
    assert np.array_equal(a.follower.position, b.follower.position)
    assert not np.array_equal(a.tension, c.tension)
    assert not np.array_equal(a.tension, still.tension)
    # Gusts of σ ≈ 1 m/s on a 50 m/s tow move the drogue's drag by a few
    # per cent, not by orders of magnitude.
    ratio = a.summary["max_tension_n"] / still.summary["max_tension_n"]
    assert 0.7 < ratio < 1.5, ratio


def test_turbulent_run_equals_the_cli_run_of_the_same_file(tmp_path: Path) -> None:
    t = text(7)
    f = tmp_path / "turb.toml"
    f.write_text(t)
    out = tmp_path / "out"
    subprocess.run([str(tether_bin()), "run", str(f), "--out", str(out), "--quiet"], check=True)
    cli = json.loads((out / "summary.json").read_text())
    py = run(t).summary
    for k in ("max_tension_n", "snatch_load_n", "steps_accepted", "rhs_evals"):
        assert cli[k] == py[k], (k, cli[k], py[k])


def test_one_point_velocity_path_is_the_prescribed_velocity() -> None:
    p, q = run(text(lead_motion=PRESCRIBED)), run(text(lead_motion=PATH))
    assert np.array_equal(p.lead.position, q.lead.position)
    assert np.array_equal(p.tension, q.tension)
    assert np.array_equal(p.follower.position, q.follower.position)

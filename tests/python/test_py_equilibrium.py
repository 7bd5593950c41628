"""The static-equilibrium start from Python: deployment.initial_shape =
"equilibrium" through tether.Scenario and tether.run (docs/scenario.md,
[deployment]); a run started from the towed equilibrium stays there, and a
scenario without an equilibrium raises ScenarioError naming the key."""

from __future__ import annotations

import numpy as np
import pytest

import tether

TOWED = """\
name = "towed"
units = "si"

[simulation]
end_time = 2
output_rate = 10

[environment]
atmosphere = "us1976"
ground = false

[release]
altitude = 1000
velocity = [50, 0, 0]

[lead]
mass = 1000
area = 1
motion = "prescribed"
velocity = [50, 0, 0]

[follower]
mass = 5
area = 0.2
drag = { mach = [0], cd = [1.0] }

[tether]
length = 100
linear_weight = 0.1459
diameter = 0.0025
stiffness = 278013
damping_ratio = 0.30
beads = 10

[deployment]
method = "fully-deployed"
initial_shape = "equilibrium"
"""


def test_a_run_from_the_towed_equilibrium_stays_there() -> None:
    r = tether.run(tether.Scenario.from_str(TOWED))
    lead = np.asarray(r.lead.position)
    beads = np.asarray(r.beads) - lead[:, None, :]
    # The drogue hangs below the lead, and nothing moves relative to it.
    assert np.asarray(r.follower.position)[0, 2] < lead[0, 2] - 5.0
    assert np.max(np.abs(beads - beads[0])) < 1e-5
    tension = np.asarray(r.tension)
    assert np.max(np.abs(tension - tension[0])) < 1e-5 * np.max(tension)


def test_no_equilibrium_names_the_key() -> None:
    s = tether.Scenario.from_str(TOWED)
    with pytest.raises(tether.ScenarioError, match="deployment.initial_shape"):
        s.set("lead.motion", "free")
        tether.run(s)

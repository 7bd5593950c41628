"""Property tests (hypothesis) of the Python API's conversions (issue 15,
item 15): whatever a user passes to ``Scenario.set``, ``update``,
``Scenario.from_dict``, ``sweep``'s values or ``atmosphere``, the call
either succeeds or raises one of the documented exceptions; it never
crashes the interpreter, never raises anything else, and a failed
``set`` leaves the scenario unchanged.

Profiles (``HYPOTHESIS_PROFILE``): ``ci`` (the default: derandomized, so
every run tries the same inputs, 60 examples per test, a few seconds in
all) and ``long`` (random, 5,000 examples per test, or
``TETHER_HYPOTHESIS_EXAMPLES``: the documented long run,
``HYPOTHESIS_PROFILE=long pytest tests/python/test_py_hypothesis.py``).
"""

import math
import os

import numpy as np
import pytest

from hypothesis import HealthCheck, given, settings  # tests/python/requirements.txt
from hypothesis import strategies as st

import tether
from _helpers import REPO

settings.register_profile(
    "ci",
    max_examples=60,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    print_blob=True,
)
settings.register_profile(
    "long",
    max_examples=int(os.environ.get("TETHER_HYPOTHESIS_EXAMPLES", "5000")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    print_blob=True,
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

QUICKSTART = REPO / "scenarios" / "quickstart.toml"
BASE = tether.Scenario.from_toml(QUICKSTART)

#: What a bad input may raise: a TetherError (ScenarioError for a bad
#: value), TypeError for a value of a type TOML cannot hold.
ALLOWED = (tether.TetherError, TypeError)

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.binary(max_size=8),
    st.complex_numbers(max_magnitude=1e6),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.tuples(inner, inner),
        st.dictionaries(st.one_of(st.text(max_size=8), st.integers()), inner, max_size=4),
    ),
    max_leaves=20,
)

# Key paths: real ones, real ones with indices, and near misses.
REAL_KEYS = [
    "tether.stiffness",
    "tether.beads",
    "tether.length",
    "release.velocity",
    "release.velocity[0]",
    "release.velocity[2]",
    "release.altitude",
    "deployment.method",
    "reel.law",
    "reel.r1",
    "lead.drag",
    "lead.drag.mach",
    "simulation.end_time",
    "simulation.output_rate",
    "environment.ground",
    "name",
    "units",
]
keys = st.one_of(
    st.sampled_from(REAL_KEYS),
    st.builds(lambda k, i: f"{k}[{i}]", st.sampled_from(REAL_KEYS), st.integers(-3, 2**65)),
    st.text(alphabet="abcdefghijklmnopqrstuvwxyz._[]0123456789 =\"'", max_size=30),
)


@given(key=keys, value=values)
def test_set_raises_only_documented_errors_and_is_atomic(key, value):
    s = BASE.copy()
    before = s.to_toml()
    try:
        s.set(key, value)
    except ALLOWED:
        assert s.to_toml() == before
    else:
        # What was set reads back (as the same key path).
        s.get(key)


@given(items=st.lists(st.tuples(keys, values), max_size=4))
def test_update_raises_only_documented_errors_and_is_atomic(items):
    s = BASE.copy()
    before = s.to_toml()
    try:
        s.update(items)
    except ALLOWED:
        assert s.to_toml() == before


@given(key=keys)
def test_get_raises_only_scenario_errors(key):
    try:
        v = BASE.get(key)
    except tether.ScenarioError:
        return
    assert v is None or isinstance(v, (float, str, bool, list, dict))


def _mutate(doc, path, value):
    d = doc
    for k in path[:-1]:
        d = d.setdefault(k, {}) if isinstance(d, dict) else d
    if isinstance(d, dict):
        d[path[-1]] = value


@given(
    table=st.sampled_from(["tether", "release", "lead", "reel", "simulation", "deployment", "zzz"]),
    key=st.text(max_size=12) | st.sampled_from(["stiffness", "velocity", "beads", "mass", "law"]),
    value=values,
)
def test_from_dict_raises_only_documented_errors(table, key, value):
    doc = BASE.to_dict()
    _mutate(doc, [table, key], value)
    try:
        s = tether.Scenario.from_dict(doc)
    except ALLOWED:
        return
    # What was accepted writes back to a document that reads the same.
    assert tether.Scenario.from_str(s.to_toml()).to_toml() == s.to_toml()


@given(
    v=st.one_of(
        values,
        st.lists(st.floats(), max_size=6),
        st.lists(st.integers(-10, 10**6), max_size=6),
    )
)
def test_sweep_values_raise_only_documented_errors(v):
    s = BASE.copy()
    # Cheap runs whatever the value: a stiff line fails at max_steps quickly.
    s.update({"simulation.end_time": 0.05, "tether.beads": 2, "simulation.max_steps": 300})
    try:
        frame = tether.sweep(s, "stiffness", v, jobs=1)
    except ALLOWED:
        return
    assert list(frame["stiffness"]) == pytest.approx(
        [float(x) for x in np.asarray(v, dtype=float).reshape(-1)], nan_ok=True
    )


@given(
    h=st.one_of(
        values,
        st.floats(),
        st.lists(st.floats(min_value=-5000, max_value=86000), max_size=5),
    )
)
def test_atmosphere_inputs_raise_only_documented_errors(h):
    try:
        a = tether.atmosphere(h)
    except (tether.ScenarioError, TypeError):
        return
    t = np.asarray(a.temperature_k, dtype=float)
    # The 1976 atmosphere from -5 km to 86 km: 186.87 K (86 km) to 320.65 K (-5 km).
    assert np.all((t > 186.8) & (t < 320.7)), t
    assert not isinstance(h, (bool, str, bytes)) and h is not None
    if isinstance(h, float):
        assert math.isfinite(h)

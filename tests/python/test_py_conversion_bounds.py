"""Python values that cannot be a scenario value raise, never crash the
interpreter (issue 15, item 5): a list or dict that contains itself, and
nesting deeper than ``tether.MAX_NESTING`` (the documented bound).

Each case runs in a child interpreter, so that a regression that kills the
interpreter (a stack overflow: rc 139) fails the test instead of killing
pytest.
"""

import subprocess
import sys
import textwrap

import pytest

import tether

CASES = {
    "set_self_list": """
        a = []; a.append(a)
        s.set("release.velocity", a)
    """,
    "set_self_dict": """
        d = {}; d["k"] = d
        s.set("lead.drag", d)
    """,
    "set_deep_list": """
        x = 1.0
        for _ in range(100_000):
            x = [x]
        s.set("release.velocity", x)
    """,
    "set_deep_dict": """
        x = {}
        for _ in range(100_000):
            x = {"k": x}
        s.set("lead.drag", x)
    """,
    "update_self_list": """
        a = [1.0]; a.append(a)
        s.update({"release.velocity": a})
    """,
    "from_dict_self": """
        d = s.to_dict(); d["tether"]["me"] = d
        tether.Scenario.from_dict(d)
    """,
    "from_dict_deep": """
        d = s.to_dict()
        x = 1.0
        for _ in range(100_000):
            x = [x]
        d["release"]["velocity"] = x
        tether.Scenario.from_dict(d)
    """,
    "from_dict_mutual": """
        a = []; b = [a]; a.append(b)
        d = s.to_dict(); d["release"]["velocity"] = a
        tether.Scenario.from_dict(d)
    """,
    "optimize_limits_self": """
        lim = {"max_accel_g": 1.0}; lim["x"] = lim
        tether.optimize(s, "line-out", limits=lim, max_iters=1)
    """,
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_self_referential_or_deep_value_is_a_scenario_error(case):
    from _helpers import REPO

    code = (
        "import tether\n"
        f"s = tether.Scenario.from_toml({str(REPO / 'scenarios/quickstart.toml')!r})\n"
        "try:\n"
        + textwrap.indent(textwrap.dedent(CASES[case]), "    ")
        + "except tether.ScenarioError as e:\n"
        "    print('SCENARIOERROR', e)\n"
        "else:\n"
        "    print('NO ERROR')\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, f"rc {proc.returncode}: {proc.stderr[-2000:]}"
    assert proc.stdout.startswith("SCENARIOERROR"), proc.stdout + proc.stderr[-2000:]
    msg = proc.stdout
    if "self" in case or "mutual" in case:
        assert "contains itself" in msg, msg
    else:
        assert f"more than {tether.MAX_NESTING} levels" in msg, msg


def test_nesting_up_to_the_bound_is_converted():
    # The bound rejects only what is deeper: a number inside MAX_NESTING
    # lists still reaches the scenario, whose own checks then judge it.
    s = tether.Scenario.from_toml(str(__import__("_helpers").REPO / "scenarios/quickstart.toml"))
    x = 1.0
    for _ in range(tether.MAX_NESTING):
        x = [x]
    with pytest.raises(tether.ScenarioError) as e:
        s.set("release.velocity", x)
    assert "levels" not in str(e.value)
    x = [x]
    with pytest.raises(tether.ScenarioError, match="levels"):
        s.set("release.velocity", x)


def test_a_value_shared_twice_is_not_a_cycle():
    # The same list twice (side by side, not inside itself) is fine.
    s = tether.Scenario.from_toml(str(__import__("_helpers").REPO / "scenarios/quickstart.toml"))
    v = [0.0, 0.0, -1.0]
    d = s.to_dict()
    d["deployment"]["direction"] = v
    d["release"]["velocity"] = [100.0, 0.0, 0.0]
    d["follower"]["velocity"] = v
    tether.Scenario.from_dict(d)

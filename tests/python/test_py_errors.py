"""Each kind of failure raises its exception class, with the command line's
message (`tether` prints `error: <message>` on stderr)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import List

import pytest

import tether
from _helpers import REPO, tether_bin

QUICKSTART = REPO / "scenarios" / "quickstart.toml"


def cli_error(args: List[str], cwd: Path) -> str:
    proc = subprocess.run(
        [str(tether_bin()), *args], capture_output=True, text=True, cwd=cwd, check=False
    )
    assert proc.returncode != 0
    assert proc.stderr.startswith("error: "), proc.stderr
    return proc.stderr[len("error: ") :].rstrip("\n")


def test_hierarchy() -> None:
    assert issubclass(tether.TetherError, Exception)
    assert issubclass(tether.ScenarioError, tether.TetherError)
    assert issubclass(tether.ScenarioError, ValueError)
    assert issubclass(tether.SimulationError, tether.TetherError)
    assert issubclass(tether.SimulationError, RuntimeError)
    assert not issubclass(tether.ScenarioError, RuntimeError)
    assert tether.ScenarioError.__module__ == "tether"


def test_bad_toml_is_a_scenario_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('units = "si"\n[tether\nlength = 3\n')
    with pytest.raises(tether.ScenarioError) as info:
        tether.Scenario.from_toml(bad)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, tether.TetherError)
    assert str(info.value).startswith(f"{bad}:2:")
    assert "invalid TOML" in str(info.value)
    assert str(info.value) == cli_error(["run", "bad.toml", "--quiet"], tmp_path).replace(
        "bad.toml", str(bad), 1
    )
    with pytest.raises(ValueError, match="invalid TOML"):
        tether.Scenario.from_str("a = = 1", origin="inline.toml")


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(tether.ScenarioError, match="cannot read scenario"):
        tether.Scenario.from_toml(tmp_path / "nope.toml")


def test_wrong_type_names_file_line_column_and_key(tmp_path: Path) -> None:
    text = QUICKSTART.read_text().replace("beads = 20", 'beads = "twenty"')
    path = tmp_path / "typed.toml"
    path.write_text(text)
    with pytest.raises(tether.ScenarioError) as info:
        tether.Scenario.from_toml(path)
    first = str(info.value).splitlines()[0]
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("beads"))
    assert first.startswith(f"{path}:{line}:9: tether.beads: ")
    e = info.value
    assert (e.file, e.line, e.column, e.key) == (str(path), line, 9, "tether.beads")
    assert str(info.value) == cli_error(["check", str(path)], tmp_path)


def test_set_errors_match_cli_set_errors(tmp_path: Path) -> None:
    for key, value in [("tether.stifness", 1), ("tether.length", -1), ("tether.beads", 2.5)]:
        s = tether.Scenario.from_toml(QUICKSTART)
        with pytest.raises(tether.ScenarioError) as info:
            s.set(key, value)
        cli = cli_error(["check", str(QUICKSTART), "--set", f"{key}={value}"], tmp_path)
        assert str(info.value) == cli, key
        assert str(info.value).startswith("--set:1:")
        assert info.value.file == "--set" and info.value.line == 1


def test_simulation_failure_is_a_simulation_error(tmp_path: Path) -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    s.set("simulation.max_steps", 5)
    with pytest.raises(tether.SimulationError) as info:
        tether.run(s)
    assert isinstance(info.value, RuntimeError)
    assert not isinstance(info.value, ValueError)
    assert str(info.value).startswith("simulation failed: ")
    cli = cli_error(
        ["run", str(QUICKSTART), "--set", "simulation.max_steps=5", "--quiet", "--out", "o"],
        tmp_path,
    )
    assert str(info.value) == cli


def test_input_errors_are_scenario_errors() -> None:
    s = tether.Scenario.from_toml(QUICKSTART)
    with pytest.raises(tether.ScenarioError):
        tether.run(s, output_rate=-1.0)
    with pytest.raises(tether.ScenarioError, match="unknown sweep parameter"):
        tether.sweep(s, "stifness", [1.0])
    with pytest.raises(tether.ScenarioError, match="unknown law"):
        tether.optimize(s, "quadratic")
    with pytest.raises(tether.ScenarioError, match="unknown limit set"):
        tether.optimize(s, "line-out", limits="lenient")
    with pytest.raises(tether.ScenarioError, match="--weights"):
        tether.optimize(s, "line-out", weights=[1, 1, -1, 1])
    with pytest.raises(tether.ScenarioError, match="altitude"):
        tether.atmosphere(1.0e6)

"""tether.atmosphere: the U.S. Standard Atmosphere 1976, vectorised over
numpy arrays, equal to scalar calls and to `tether atmosphere --json`."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import tether
from _helpers import REPO, tether_bin

FIELDS = ["density_kg_m3", "pressure_pa", "temperature_k", "speed_of_sound_m_s"]


def test_sea_level() -> None:
    a = tether.atmosphere(0.0)
    assert isinstance(a.density_kg_m3, float)
    assert a.density_kg_m3 == pytest.approx(1.225, rel=1e-5)
    assert a.pressure_pa == pytest.approx(101325.0)
    assert a.temperature_k == pytest.approx(288.15)
    assert a.speed_of_sound_m_s == pytest.approx(340.294, rel=1e-5)
    assert a["pressure_pa"] == a.pressure_pa
    assert a.keys() == FIELDS
    assert a.to_dict() == {k: getattr(a, k) for k in FIELDS}


def test_vectorised_equals_scalar_calls() -> None:
    h = np.linspace(-5000.0, 86000.0, 57)
    v = tether.atmosphere(h)
    for k in FIELDS:
        arr = getattr(v, k)
        assert isinstance(arr, np.ndarray) and arr.dtype == np.float64
        assert arr.shape == h.shape
        assert arr.tolist() == [getattr(tether.atmosphere(float(x)), k) for x in h]


def test_shapes_and_inputs() -> None:
    grid = np.arange(12.0).reshape(3, 4) * 1000.0
    v = tether.atmosphere(grid)
    assert v.density_kg_m3.shape == (3, 4)
    np.testing.assert_array_equal(
        v.temperature_k[1], tether.atmosphere(grid[1]).temperature_k
    )
    # Lists, ints, non-contiguous views and 0-d arrays.
    assert tether.atmosphere([0, 1000]).pressure_pa.shape == (2,)
    assert tether.atmosphere(1000).temperature_k == tether.atmosphere(1000.0).temperature_k
    strided = tether.atmosphere(grid[:, ::2])
    np.testing.assert_array_equal(strided.pressure_pa, v.pressure_pa[:, ::2])
    zero_d = tether.atmosphere(np.array(500.0))
    assert isinstance(zero_d.density_kg_m3, np.ndarray) and zero_d.density_kg_m3.shape == ()
    assert tether.atmosphere(np.float64(500.0)).density_kg_m3 == float(zero_d.density_kg_m3)
    assert tether.atmosphere([]).density_kg_m3.shape == (0,)
    # Temperature falls 6.5 K/km in the troposphere, is constant from 11 km geopotential.
    t = tether.atmosphere([0.0, 1000.0, 12000.0, 15000.0]).temperature_k
    assert t[0] - t[1] == pytest.approx(6.5, rel=1e-3)
    assert t[2] == pytest.approx(t[3])


def test_out_of_range() -> None:
    for bad in (-5001.0, 86001.0, float("nan")):
        with pytest.raises(tether.ScenarioError) as info:
            tether.atmosphere(bad)
        assert isinstance(info.value, ValueError)
    with pytest.raises(ValueError, match="altitude"):
        tether.atmosphere(np.array([0.0, 1.0e5]))


def test_equals_cli(tmp_path: Path) -> None:
    h = [0.0, 1000.5, 11000.0, 25000.0, 71000.0]
    proc = subprocess.run(
        [str(tether_bin()), "atmosphere", "--altitude", ",".join(map(str, h)), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = json.loads(proc.stdout)
    v = tether.atmosphere(h)
    for i, row in enumerate(rows):
        assert row["altitude_m"] == h[i]
        for k in FIELDS:
            assert getattr(v, k)[i] == row[k]
    proc = subprocess.run(
        [str(tether_bin()), "atmosphere", "--altitude", "100000"],
        capture_output=True,
        text=True,
        check=False,
    )
    with pytest.raises(tether.ScenarioError) as info:
        tether.atmosphere(100000.0)
    assert proc.stderr == f"error: {info.value}\n"

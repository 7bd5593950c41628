"""tether: two bodies joined by a tether paying out from a reel (Frost 1999).

The simulator is written in Rust; this package drives it from Python:

- :class:`Scenario` reads a scenario file (``Scenario.from_toml``), a dict
  (``Scenario.from_dict``) or text, and changes values with
  :meth:`Scenario.set` (the same key paths and units as ``tether run --set``);
- :func:`run` simulates it (without holding the GIL) and returns a
  :class:`Result`: the ``summary.json`` document as a dict and every sample as
  numpy arrays (SI units);
- :func:`atmosphere` is the U.S. Standard Atmosphere 1976 over numpy arrays;
- :func:`sweep` runs one scenario for many values of a parameter, in-process
  on every core or one task per run on a Dask cluster, into a pandas
  DataFrame with the columns of ``envelope.csv``;
- :func:`optimize` designs the reel resistance (R1, R2) as ``tether
  optimize`` does.

Errors are :class:`TetherError`: :class:`ScenarioError` (also a
``ValueError``) for a bad scenario or input, :class:`SimulationError` (also
a ``RuntimeError``) when the integration fails, with the command line's
messages.
"""

from __future__ import annotations

import os
import uuid
from dataclasses import dataclass
from typing import (
    TYPE_CHECKING,
    Any,
    Dict,
    Generic,
    List,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    TypeVar,
    Union,
    overload,
)

import numpy as np
import numpy.typing as npt

from tether import _tether
from tether._tether import (
    METRIC_COLUMNS,
    TIMESERIES_COLUMNS,
    Body,
    Reel,
    Result,
    Scenario,
    ScenarioError,
    SimulationError,
    TetherError,
    __version__,
    run,
)

if TYPE_CHECKING:
    import pandas

__all__ = [
    "METRIC_COLUMNS",
    "TIMESERIES_COLUMNS",
    "AtmosphereState",
    "Body",
    "OptimizeResult",
    "Reel",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "TetherError",
    "__version__",
    "atmosphere",
    "optimize",
    "run",
    "sweep",
]

FloatArray = npt.NDArray[np.float64]
_T = TypeVar("_T", float, FloatArray)


@dataclass(frozen=True)
class AtmosphereState(Generic[_T]):
    """The U.S. Standard Atmosphere 1976 at the altitudes asked for.

    Each field has the shape of the altitudes given (a ``float`` for a
    scalar altitude). Also readable as ``state["density_kg_m3"]``.
    """

    #: Density, kg/m³.
    density_kg_m3: _T
    #: Pressure, Pa.
    pressure_pa: _T
    #: Kinetic temperature, K.
    temperature_k: _T
    #: Speed of sound, m/s.
    speed_of_sound_m_s: _T

    def __getitem__(self, name: str) -> _T:
        if name not in self.__dataclass_fields__:
            raise KeyError(name)
        value: _T = getattr(self, name)
        return value

    def keys(self) -> List[str]:
        """The four field names."""
        return list(self.__dataclass_fields__)

    def to_dict(self) -> Dict[str, _T]:
        """The four fields as a dict."""
        return {k: self[k] for k in self.keys()}


@overload
def atmosphere(altitude_m: float) -> AtmosphereState[float]: ...


@overload
def atmosphere(altitude_m: npt.ArrayLike) -> AtmosphereState[FloatArray]: ...


def atmosphere(altitude_m: Any) -> Any:
    """The U.S. Standard Atmosphere 1976 at geometric altitudes (m).

    ``altitude_m`` is a number or anything numpy turns into an array of
    numbers; the result's fields have its shape (floats for a Python or
    numpy scalar). Altitudes must lie in [-5 km, 86 km]: one outside (or
    NaN) raises :class:`ScenarioError` with the ``tether atmosphere``
    message.
    """
    h = np.asarray(altitude_m, dtype=np.float64)
    density, pressure, temperature, sound = _tether._atmosphere(h)
    if h.ndim == 0 and not isinstance(altitude_m, np.ndarray):
        return AtmosphereState(
            float(density), float(pressure), float(temperature), float(sound)
        )
    return AtmosphereState(density, pressure, temperature, sound)


def _values_list(values: npt.ArrayLike) -> List[float]:
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim > 1:
        raise ValueError(f"sweep values must be one-dimensional, got shape {arr.shape}")
    return [float(v) for v in arr.reshape(-1)]


def sweep(
    scenario: Scenario,
    param: str,
    values: npt.ArrayLike,
    jobs: Optional[int] = None,
    client: Any = None,
) -> pandas.DataFrame:
    """Run ``scenario`` once for each value of ``param``; one row per run.

    ``param`` is a sweep parameter as for ``tether sweep``: ``mass-ratio``
    (a fraction), ``drag-ratio``, ``stiffness``, ``drop-speed``, ``beads``,
    ``altitude``, or any numeric key path such as ``tether.damping_ratio``;
    ``values`` are in the scenario's units.

    Without ``client`` the runs go in-process on ``jobs`` threads (None:
    every core), without the GIL. With a ``dask.distributed.Client`` each run
    is one task (:func:`tether._dask.run_sweep_point`) on the cluster, whose
    workers must have ``tether`` installed and see the scenario's
    ``base_dir``; ``jobs`` is then unused. Both give the same table.

    Returns a DataFrame with the columns of ``envelope.csv``: ``index``, the
    parameter (named ``param``), every metric of :data:`METRIC_COLUMNS` (SI;
    NaN when it did not occur) and ``error`` (None for a successful run, else
    why the run failed), in parameter order.
    """
    import pandas as pd

    columns = _tether._sweep_columns(param)
    vals = _values_list(values)
    rows: List[Dict[str, Any]]
    if client is None:
        rows = list(_tether._sweep(scenario, param, vals, jobs))
    else:
        from tether._dask import run_sweep_point

        n = len(vals)
        text = scenario.to_toml()
        base_dir = os.fspath(scenario.base_dir)
        tag = uuid.uuid4().hex[:8]
        futures = client.map(
            run_sweep_point,
            [text] * n,
            [base_dir] * n,
            [param] * n,
            vals,
            [scenario.origin] * n,
            key=[f"tether-sweep-{tag}-{i}" for i in range(n)],
            pure=False,
        )
        rows = list(client.gather(futures))
    for i, row in enumerate(rows):
        row["index"] = i
    frame = pd.DataFrame.from_records(rows, columns=columns)
    if len(frame):
        frame["error"] = frame["error"].astype(object).where(frame["error"].notna(), None)
    return frame


@dataclass(frozen=True)
class OptimizeResult:
    """The outcome of :func:`optimize`.

    R1 and R2 are in SI (:attr:`units`), and also in the scenario's units
    (:attr:`r1_scenario_units`, :attr:`r2_scenario_units`,
    :attr:`scenario_units`).
    """

    #: ``line-out`` or ``line-out-rate``.
    law: str
    #: Optimal R1, SI.
    r1: float
    #: Optimal R2, SI.
    r2: float
    #: The cost J at the optimum.
    cost: float
    #: Every summary metric of the run at the optimum (SI).
    summary: Dict[str, Any]
    #: Every evaluation: start, iteration, r1, r2 (SI), cost, best_cost.
    history: pandas.DataFrame
    #: Whether every constrained quantity is within its limit.
    feasible: bool
    #: The four constrained quantities at the optimum (SI).
    quantities: Dict[str, Optional[float]]
    #: The limits used (SI).
    limits: Dict[str, float]
    #: The weights C1..C4 used.
    weights: List[float]
    #: Each start's outcome, in start order.
    starts: List[Dict[str, Any]]
    #: The SI unit symbols of R1 and R2.
    units: Tuple[str, str]
    #: Optimal R1 in the scenario's units.
    r1_scenario_units: float
    #: Optimal R2 in the scenario's units.
    r2_scenario_units: float
    #: The unit symbols of R1 and R2 in the scenario's units.
    scenario_units: Tuple[str, str]
    #: The reference deviation subtracted from the lead's deviation d, m.
    deviation_offset_m: Optional[float]

    def __getitem__(self, name: str) -> Any:
        if name not in self.__dataclass_fields__:
            raise KeyError(name)
        return getattr(self, name)


LimitsArg = Union[str, "os.PathLike[str]", Mapping[str, float]]


def optimize(
    scenario: Scenario,
    law: str,
    limits: LimitsArg = "maximum",
    weights: Optional[Sequence[float]] = None,
    starts: int = 1,
    jobs: Optional[int] = None,
) -> OptimizeResult:
    """Choose R1, R2 of a reel resistance law as ``tether optimize`` does.

    ``law`` is ``line-out`` or ``line-out-rate``; ``limits`` a built-in set
    (``maximum``, ``conservative``), a limits TOML file, or a mapping with
    its keys (``max_accel_g``, ``max_tss_s``, ``max_tension_n`` or
    ``max_tension_lbf``, ``max_abs_deviation_m`` or ``max_abs_deviation_ft``);
    ``weights`` the four weights C1..C4 (default 1 each); ``starts`` the
    number of Nelder-Mead starts, run in parallel on ``jobs`` threads
    without the GIL.
    """
    import pandas as pd

    w: Optional[List[float]] = None
    if weights is not None:
        w = [float(x) for x in weights]
        if len(w) != 4:
            raise ScenarioError(f"weights: expected 4 numbers, got {len(w)}")
    d = _tether._optimize(scenario, law, limits, w, starts, jobs)
    history = pd.DataFrame.from_records(
        d["history"], columns=["start", "iteration", "r1", "r2", "cost", "best_cost"]
    )
    return OptimizeResult(
        law=d["law"],
        r1=d["r1"],
        r2=d["r2"],
        cost=d["cost"],
        summary=d["summary"],
        history=history,
        feasible=d["feasible"],
        quantities=d["quantities"],
        limits=d["limits"],
        weights=d["weights"],
        starts=d["starts"],
        units=tuple(d["units"]),
        r1_scenario_units=d["r1_scenario_units"],
        r2_scenario_units=d["r2_scenario_units"],
        scenario_units=tuple(d["scenario_units"]),
        deviation_offset_m=d["deviation_offset_m"],
    )

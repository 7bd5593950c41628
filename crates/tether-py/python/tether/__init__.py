"""tether: two bodies joined by a tether paying out from a reel (Frost 1999).

The simulator is written in Rust; this package drives it from Python:

- :class:`Scenario` reads a scenario file (``Scenario.from_toml``), a dict
  (``Scenario.from_dict``) or text, and changes values with
  :meth:`Scenario.set` (the same key paths and units as ``tether run --set``);
- :func:`run` simulates it (without holding the GIL) and returns a
  :class:`Result`: the ``summary.json`` document as a dict and every sample as
  numpy arrays (SI units), with the contacts of the tether with a structure
  (``Result.contact_force``, ``Result.contacts``) for a space scenario;
- :func:`start` begins a run to step from Python (``run.step_to(t)``,
  ``run.positions``, ``run.tensions``, ``run.set_force(node, f)``,
  ``run.checkpoint()``, :func:`restore`, ``run.finish()``) — the coupling
  loop of a host simulator or a winch controller;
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
    CONTACTS_COLUMNS,
    METRIC_COLUMNS,
    TIMESERIES_COLUMNS,
    TIMESERIES_CONTACT_COLUMNS,
    Body,
    Reel,
    Result,
    Run,
    Scenario,
    ScenarioError,
    SimulationError,
    TetherError,
    __version__,
    restore,
    run,
    start,
)

if TYPE_CHECKING:
    # pandas is imported when first needed (it is slow to import).
    import pandas as _pd  # type: ignore[import-untyped, unused-ignore]

__all__ = [
    "CONTACTS_COLUMNS",
    "METRIC_COLUMNS",
    "TIMESERIES_COLUMNS",
    "TIMESERIES_CONTACT_COLUMNS",
    "AtmosphereState",
    "Body",
    "OptimizeResult",
    "Reel",
    "Result",
    "Run",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "TetherError",
    "__version__",
    "atmosphere",
    "optimize",
    "restore",
    "run",
    "start",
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
        raise ScenarioError(f"sweep values must be one-dimensional, got shape {arr.shape}")
    return [float(v) for v in arr.reshape(-1)]


def sweep(
    scenario: Scenario,
    param: str,
    values: npt.ArrayLike,
    jobs: Optional[int] = None,
    client: Any = None,
) -> _pd.DataFrame:
    """Run ``scenario`` once for each value of ``param``; one row per run.

    ``param`` is a sweep parameter as for ``tether envelope --param``: ``mass-ratio``
    (a fraction), ``drag-ratio``, ``stiffness``, ``drop-speed``, ``beads``,
    ``altitude``, or any numeric key path such as ``tether.damping_ratio``;
    ``values`` are in the scenario's units.

    Without ``client`` the runs go in-process on ``jobs`` threads (None:
    every core), without the GIL. With a ``dask.distributed.Client`` each run
    is one task (:func:`tether._dask.run_sweep_point`) on the cluster, whose
    workers must have ``tether`` installed and see the scenario's
    ``base_dir``; ``jobs`` is then unused. Both give the same table.

    Returns a DataFrame with the columns of ``tether envelope``'s
    ``envelope.csv``: ``index``, the parameter (named ``param``), every metric
    of :data:`METRIC_COLUMNS` (SI; NaN when it did not occur), the transient
    line load ``transient_max_tension_n`` (N: the largest tension before
    steady state) and ``error`` (None for a successful run, else why the run
    failed), in parameter order.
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
        # Absolute, so that a worker with another working directory finds it.
        base_dir = os.path.abspath(os.fspath(scenario.base_dir))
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
    """The outcome of :func:`optimize`: the fields of ``optimum.json`` and
    the ``history.csv`` table of ``tether optimize``.

    :attr:`r1`, :attr:`r2` are in the scenario's units (:attr:`r1_unit`,
    :attr:`r2_unit`), :attr:`r1_si`, :attr:`r2_si` in SI.
    """

    #: The scenario's name.
    scenario_name: str
    #: ``line-out`` or ``line-out-rate``.
    law: str
    #: The scenario's unit system, ``si`` or ``us``.
    units: str
    #: Optimal R1 in the scenario's units.
    r1: float
    #: Unit of :attr:`r1`.
    r1_unit: str
    #: Optimal R2 in the scenario's units.
    r2: float
    #: Unit of :attr:`r2`.
    r2_unit: str
    #: Optimal R1, SI.
    r1_si: float
    #: Optimal R2, SI.
    r2_si: float
    #: The cost J at the optimum.
    cost: float
    #: Whether every constrained quantity is within its limit there.
    feasible: bool
    #: The weights C1..C4 used.
    weights: List[float]
    #: The limits used, SI.
    limits_si: Dict[str, float]
    #: The four constrained quantities at the optimum, SI.
    quantities_si: Dict[str, Optional[float]]
    #: The reference deviation subtracted from the lead's deviation d, m.
    deviation_offset_m: Optional[float]
    #: Each start's outcome, in start order.
    starts: List[Dict[str, Any]]
    #: Every summary metric of the run at the optimum, SI.
    summary: Dict[str, Any]
    #: One row per cost evaluation: start, iteration, r1, r2 (scenario
    #: units), cost, best_cost (the columns of ``history.csv``).
    history: _pd.DataFrame

    def __getitem__(self, name: str) -> Any:
        if name not in self.__dataclass_fields__:
            raise KeyError(name)
        return getattr(self, name)

    def to_dict(self) -> Dict[str, Any]:
        """The ``optimum.json`` document."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "history"}


LimitsArg = Union[str, "os.PathLike[str]", Mapping[str, float]]

#: The columns of ``history.csv``.
HISTORY_COLUMNS = ["start", "iteration", "r1", "r2", "cost", "best_cost"]


def optimize(
    scenario: Scenario,
    law: str,
    limits: LimitsArg = "maximum",
    weights: Optional[Sequence[float]] = None,
    starts: int = 1,
    jobs: Optional[int] = None,
    max_iters: int = 60,
    deviation_from: str = "no-resistance",
) -> OptimizeResult:
    """Choose R1, R2 of a reel resistance law as ``tether optimize`` does.

    ``law`` is ``line-out`` or ``line-out-rate``; ``limits`` a built-in set
    (``maximum``, ``conservative``), a limits TOML file, or a mapping with
    its keys (``max_accel_g``, ``max_tss_s``, ``max_tension_n`` or
    ``max_tension_lbf``, ``max_abs_deviation_m`` or ``max_abs_deviation_ft``);
    ``weights`` the four weights C1..C4 of Tg, tss, Tt, |d| (default 1
    each); ``starts`` the number of Nelder-Mead starts, run in parallel on
    ``jobs`` threads (None: every core) without the GIL; ``max_iters`` the
    most iterations per start; ``deviation_from`` where the lead's impact
    deviation is measured from (``no-resistance`` or ``untethered``).
    Bad settings raise :class:`ScenarioError`; a failed reference run
    :class:`SimulationError`.
    """
    import pandas as pd

    w = None if weights is None else [float(x) for x in weights]
    d = _tether._optimize(
        scenario, law, limits, w, starts, jobs, max_iters, deviation_from
    )
    history = pd.DataFrame.from_records(d.pop("history"), columns=HISTORY_COLUMNS)
    fields = {k: d[k] for k in OptimizeResult.__dataclass_fields__ if k != "history"}
    return OptimizeResult(history=history, **fields)

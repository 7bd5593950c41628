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

import contextlib
import os
import sys
import uuid
from dataclasses import dataclass
from typing import (
    TYPE_CHECKING,
    Any,
    Callable,
    Dict,
    Generic,
    Iterator,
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
    MAX_NESTING,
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
    "MAX_NESTING",
    "METRIC_COLUMNS",
    "TIMESERIES_COLUMNS",
    "TIMESERIES_CONTACT_COLUMNS",
    "AtmosphereState",
    "Body",
    "OptimizeResult",
    "ProgressArg",
    "Reel",
    "Result",
    "Run",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "TetherError",
    "__version__",
    "atmosphere",
    "dispersion",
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
    message. Anything that is not a real number or an array of them
    (``None``, a string such as ``"1000"``, ``True``, an array of bools,
    strings or objects, a complex number) raises :class:`TypeError`
    naming ``altitude_m``.
    """
    h = _altitudes(altitude_m)
    density, pressure, temperature, sound = _tether._atmosphere(h)
    if h.ndim == 0 and not isinstance(altitude_m, np.ndarray):
        return AtmosphereState(
            float(density), float(pressure), float(temperature), float(sound)
        )
    return AtmosphereState(density, pressure, temperature, sound)


def _altitudes(altitude_m: Any) -> FloatArray:
    """``altitude_m`` as a float64 array; TypeError unless it holds real numbers."""

    def refuse(what: str) -> TypeError:
        return TypeError(
            f"atmosphere: altitude_m must be a number or an array of numbers (m), got {what}"
        )

    if altitude_m is None or isinstance(altitude_m, (bool, np.bool_, str, bytes)):
        raise refuse(repr(altitude_m))
    try:
        arr = np.asarray(altitude_m)
    except (TypeError, ValueError, RecursionError) as e:
        raise refuse(f"{type(altitude_m).__name__} ({e})") from None
    if arr.dtype.kind not in "iuf":
        raise refuse(f"{type(altitude_m).__name__} of dtype {arr.dtype}")
    return arr.astype(np.float64)


def _values_list(values: npt.ArrayLike) -> List[float]:
    """The sweep ``values`` as floats: TypeError unless real numbers,
    ScenarioError for more than one dimension."""
    if values is None or isinstance(values, (str, bytes)):
        raise TypeError(f"sweep: values must be numbers, got {values!r}")
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError, RecursionError) as e:
        raise TypeError(f"sweep: values must be a sequence of numbers ({e})") from None
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"sweep: values must be numbers, got {type(values).__name__} of dtype {arr.dtype}"
        )
    arr = arr.astype(np.float64)
    if arr.ndim > 1:
        raise ScenarioError(f"sweep values must be one-dimensional, got shape {arr.shape}")
    return [float(v) for v in arr.reshape(-1)]


#: A ``progress=`` argument: off (``False``/``None``), a bar (``True``),
#: or a callable receiving ``(done, total)``.
ProgressArg = Union[bool, None, Callable[[int, int], Any]]


class _PlainBar:
    """The progress bar without tqdm: ``desc: done/total`` on stderr,
    rewritten in place on a terminal, one line per tenth otherwise."""

    def __init__(self, desc: str, unit: str) -> None:
        self.desc, self.unit, self.last = desc, unit, -1
        self.tty = sys.stderr.isatty()

    def __call__(self, done: int, total: int) -> None:
        tenth = (10 * done) // max(total, 1)
        if self.tty:
            sys.stderr.write(f"\r{self.desc}: {done}/{total} {self.unit}")
        elif tenth != self.last or done == total:
            sys.stderr.write(f"{self.desc}: {done}/{total} {self.unit}\n")
        self.last = tenth
        sys.stderr.flush()

    def close(self) -> None:
        if self.tty and self.last >= 0:
            sys.stderr.write("\n")
            sys.stderr.flush()


class _TqdmBar:
    """The progress bar through ``tqdm.auto`` (a widget in Jupyter)."""

    def __init__(self, tqdm: Any, desc: str, unit: str) -> None:
        self.bar = tqdm(total=None, desc=desc, unit=unit)

    def __call__(self, done: int, total: int) -> None:
        if self.bar.total != total:
            self.bar.total = total
            self.bar.refresh()
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        self.bar.close()


@contextlib.contextmanager
def _progress(progress: ProgressArg, desc: str, unit: str) -> Iterator[Optional[Callable[[int, int], Any]]]:
    """The callback of a ``progress=`` argument (None when off), closing a
    bar at the end."""
    if progress is None or progress is False:
        yield None
        return
    if progress is True:
        bar: Union[_PlainBar, _TqdmBar]
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]
        except ImportError:
            bar = _PlainBar(desc, unit)
        else:
            bar = _TqdmBar(tqdm, desc, unit)
        try:
            yield bar
        finally:
            bar.close()
        return
    if not callable(progress):
        raise TypeError(
            f"progress must be True, False, None or a callable(done, total), got {progress!r}"
        )
    yield progress


#: The most threads ``jobs`` may ask for.
_MAX_JOBS = 65536


def _jobs(jobs: Optional[int]) -> Optional[int]:
    """``jobs`` for the native layer: None (every core) for None or -1,
    else a positive count; anything else is a ScenarioError (a ValueError)."""
    if jobs is None:
        return None
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)):
        raise TypeError(f"jobs must be an int or None, got {jobs!r}")
    if jobs == -1:
        return None
    if not 1 <= jobs <= _MAX_JOBS:
        raise ScenarioError(
            f"jobs = {jobs}: expected a number of threads from 1 to {_MAX_JOBS}, "
            "or None or -1 for every core"
        )
    return int(jobs)


def _count(name: str, value: int) -> int:
    """A whole number >= 1 (``starts``, ``max_iters``), else an error naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {value!r}")
    if not 1 <= value < 2**63:
        raise ScenarioError(f"{name} = {value}: expected a whole number from 1 to 2**63 - 1")
    return int(value)


def sweep(
    scenario: Scenario,
    param: str,
    values: npt.ArrayLike,
    jobs: Optional[int] = None,
    client: Any = None,
    progress: ProgressArg = False,
) -> _pd.DataFrame:
    """Run ``scenario`` once for each value of ``param``; one row per run.

    ``param`` is a sweep parameter as for ``tether envelope --param``: ``mass-ratio``
    (a fraction), ``drag-ratio``, ``stiffness``, ``drop-speed``, ``beads``,
    ``altitude``, or any numeric key path such as ``tether.damping_ratio``;
    ``values`` are in the scenario's units.

    Without ``client`` the runs go in-process on ``jobs`` threads (None or
    -1: every core; 0, below -1 or above 65536 raise :class:`ScenarioError`),
    without the
    GIL; Ctrl-C stops every run within milliseconds and raises
    ``KeyboardInterrupt``. With a ``dask.distributed.Client`` each run
    is one task (:func:`tether._dask.run_sweep_point`) on the cluster, whose
    workers must have ``tether`` installed and see the scenario's
    ``base_dir``; ``jobs`` is then unused. Both give the same table.

    Returns a DataFrame with the columns of ``tether envelope``'s
    ``envelope.csv``: ``index``, the parameter (named ``param``), every metric
    of :data:`METRIC_COLUMNS` (SI; NaN when it did not occur), the transient
    line load ``transient_max_tension_n`` (N: the largest tension before
    steady state) and ``error`` (None for a successful run, else why the run
    failed), in parameter order.

    ``progress`` (default off): ``True`` draws a bar (``tqdm.auto`` when
    tqdm is installed, so a widget in Jupyter; else a ``sweep: done/total
    runs`` line on stderr); a callable is called as ``progress(done,
    total)`` on the calling thread after each run finishes, ``done`` going
    1, 2, ..., ``total`` = ``len(values)``. An exception it raises stops
    the sweep and propagates. ``values`` that are not real numbers raise
    :class:`TypeError`.
    """
    import pandas as pd

    columns = _tether._sweep_columns(param)
    vals = _values_list(values)
    threads = _jobs(jobs)
    rows: List[Dict[str, Any]]
    with _progress(progress, "sweep", "runs") as report:
        if client is None:
            rows = list(_tether._sweep(scenario, param, vals, threads, report))
        else:
            rows = _sweep_dask(client, scenario, param, vals, report)
    for i, row in enumerate(rows):
        row["index"] = i
    frame = pd.DataFrame.from_records(rows, columns=columns)
    if len(frame):
        frame["error"] = frame["error"].astype(object).where(frame["error"].notna(), None)
    return frame


def _sweep_dask(
    client: Any,
    scenario: Scenario,
    param: str,
    vals: List[float],
    report: Optional[Callable[[int, int], Any]],
) -> List[Dict[str, Any]]:
    """The rows of a sweep run on a Dask cluster, one task per value."""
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
    if report is not None:
        from distributed import as_completed

        for done, _ in enumerate(as_completed(futures), start=1):
            report(done, n)
    return list(client.gather(futures))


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
    #: The tolerance (rtol = atol) the search ran at, or None when it ran at
    #: the scenario's own (the optimum is always rerun at the scenario's).
    search_tolerance: Optional[float]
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
    progress: ProgressArg = False,
    search_tol: Union[str, float] = "auto",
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
    deviation is measured from (``no-resistance`` or ``untethered``);
    ``search_tol`` the integration tolerance (rtol = atol) of the search
    runs, as ``tether optimize --search-tol``: ``"auto"`` (ten times the
    scenario's, at most 1e-5), ``"same"`` (the scenario's) or a number > 0;
    the optimum is rerun at the scenario's own tolerances and everything
    returned comes from that run (:attr:`OptimizeResult.search_tolerance`).
    Bad settings raise :class:`ScenarioError` (``jobs`` as for
    :func:`sweep`; ``starts`` and ``max_iters`` whole numbers >= 1); a
    failed reference run :class:`SimulationError`. Ctrl-C stops it within
    milliseconds and raises ``KeyboardInterrupt``.

    ``progress`` is as for :func:`sweep`, counting Nelder-Mead iterations:
    ``total`` = ``starts * max_iters``; a start that meets its tolerance
    early counts its remaining iterations as done, so the last call is
    ``(total, total)``.
    """
    import pandas as pd

    w = None if weights is None else [float(x) for x in weights]
    threads = _jobs(jobs)
    with _progress(progress, "optimize", "iterations") as report:
        d = _tether._optimize(
            scenario,
            law,
            limits,
            w,
            _count("starts", starts),
            threads,
            _count("max_iters", max_iters),
            deviation_from,
            report,
            search_tol if isinstance(search_tol, str) else repr(float(search_tol)),
        )
    history = pd.DataFrame.from_records(d.pop("history"), columns=HISTORY_COLUMNS)
    fields = {k: d[k] for k in OptimizeResult.__dataclass_fields__ if k != "history"}
    return OptimizeResult(history=history, **fields)


SpecArg = Union[str, "os.PathLike[str]"]


def _spec_text(spec: SpecArg) -> Tuple[str, str]:
    """The text of a dispersion spec and its name in error messages: a
    path to a TOML file, or the TOML text itself (a str with a newline or
    an ``=``)."""
    if isinstance(spec, str) and ("\n" in spec or "=" in spec):
        return spec, "<spec>"
    path = os.fspath(spec)
    try:
        with open(path, encoding="utf-8") as f:
            return f.read(), str(path)
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read the dispersion spec: {e.strerror or e}") from None


def dispersion(
    scenario: Scenario,
    spec: SpecArg,
    runs: int,
    client: Any = None,
    jobs: Optional[int] = None,
    batch: Optional[int] = None,
    progress: ProgressArg = False,
) -> _pd.DataFrame:
    """Run a dispersion study as ``tether dispersion`` does; one row per run.

    ``spec`` is a dispersion spec (a TOML file path, or its text; keys in
    docs/dispersion.md): the uncertain inputs with their distributions, the
    correlation, the sampling method and seed. ``runs`` is the number of
    samples (with ``sampling = "saltelli"`` the base samples: the study then
    has ``runs * (inputs + 2)`` rows). A bad spec raises
    :class:`ScenarioError` with ``file``, ``line``, ``column`` and ``key``.

    Without ``client`` the runs go in-process on ``jobs`` threads (None or
    -1: every core) without the GIL; Ctrl-C stops them and raises
    ``KeyboardInterrupt``. With a ``dask.distributed.Client`` the study is
    cut into batches of ``batch`` consecutive runs (default: about four
    batches per worker thread, at most 2000 runs each), each one task
    (:func:`tether._dask.run_dispersion_batch`, one thread per task) whose
    workers must have ``tether`` installed and see the scenario's
    ``base_dir``. Every sample depends only on the seed and the run index,
    so both give the same table, bit for bit.

    Returns a DataFrame with the columns of ``dispersion.csv``: ``index``,
    ``block`` (Saltelli only: ``A``, ``B``, ``AB1`` ...), each input (named
    as in the spec, scenario units), ``units``, every metric of
    :data:`METRIC_COLUMNS` except ``wall_time_s`` (SI; NaN when it did not
    occur or the run failed), the ground-impact points ``lead_impact_x_m``,
    ``lead_impact_y_m``, ``follower_impact_x_m``, ``follower_impact_y_m``
    (horizontal, from the release point, m; NaN for a body still in the air)
    and ``error`` (None for a successful run).
    ``progress`` is as for :func:`sweep` (runs, or batches with a client).
    """
    import pandas as pd

    text, origin = _spec_text(spec)
    n = _count("runs", runs)
    columns, total = _tether._dispersion_plan(scenario, text, origin, n)
    with _progress(progress, "dispersion", "runs" if client is None else "batches") as report:
        if client is None:
            cols = _tether._dispersion(scenario, text, origin, n, _jobs(jobs), report)
        else:
            cols = _dispersion_dask(client, scenario, text, origin, n, total, batch, report)
    frame = pd.DataFrame(cols, columns=columns)
    frame["error"] = frame["error"].astype(object).where(frame["error"].notna(), None)
    return frame


def _dispersion_dask(
    client: Any,
    scenario: Scenario,
    text: str,
    origin: str,
    samples: int,
    total: int,
    batch: Optional[int],
    report: Optional[Callable[[int, int], Any]],
) -> Dict[str, List[Any]]:
    """The columns of a dispersion run on a Dask cluster, one task per batch
    of consecutive runs, concatenated in run order."""
    from tether._dask import run_dispersion_batch

    if batch is None:
        try:
            threads = sum(client.nthreads().values())
        except Exception:
            threads = 1
        batch = max(1, min(2000, -(-total // (4 * max(1, threads)))))
    size = _count("batch", batch)
    starts = list(range(0, total, size))
    counts = [min(size, total - s) for s in starts]
    scen = scenario.to_toml()
    base_dir = os.path.abspath(os.fspath(scenario.base_dir))
    tag = uuid.uuid4().hex[:8]
    k = len(starts)
    futures = client.map(
        run_dispersion_batch,
        [scen] * k,
        [base_dir] * k,
        [scenario.origin] * k,
        [text] * k,
        [origin] * k,
        [samples] * k,
        starts,
        counts,
        key=[f"tether-dispersion-{tag}-{i}" for i in range(k)],
        pure=False,
    )
    if report is not None:
        from distributed import as_completed

        for done, _ in enumerate(as_completed(futures), start=1):
            report(done, k)
    parts = client.gather(futures)
    out: Dict[str, List[Any]] = {}
    for part in parts:
        for name, values in part.items():
            out.setdefault(name, []).extend(values)
    return out

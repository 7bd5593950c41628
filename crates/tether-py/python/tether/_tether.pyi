"""Type stubs of the native module ``tether._tether`` (written in Rust)."""

import os
import pathlib
from typing import Any, Callable, Iterable, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt
import pandas  # type: ignore[import-untyped, unused-ignore]

__all__ = [
    "TetherError",
    "ScenarioError",
    "SimulationError",
    "Scenario",
    "Result",
    "Body",
    "Reel",
    "run",
    "Run",
    "start",
    "restore",
    "_atmosphere",
    "_sweep_columns",
    "_sweep",
    "_sweep_point",
    "_optimize",
    "_dispersion_plan",
    "_dispersion",
    "_dispersion_batch",
    "MAX_NESTING",
    "METRIC_COLUMNS",
    "TIMESERIES_COLUMNS",
    "TIMESERIES_CONTACT_COLUMNS",
    "CONTACTS_COLUMNS",
    "__version__",
]

__version__: str
#: The deepest a value given to Scenario.set/update/from_dict may be nested
#: (lists and dicts inside each other); deeper, or a container inside
#: itself, is a ScenarioError.
MAX_NESTING: int
#: Every summary metric of a sweep row, by its summary.json name.
METRIC_COLUMNS: List[str]
#: The columns of timeseries.csv (and of Result.to_pandas()), in order.
TIMESERIES_COLUMNS: List[str]
#: The columns timeseries.csv (and Result.to_pandas()) adds after
#: TIMESERIES_COLUMNS for a scenario with a structure.
TIMESERIES_CONTACT_COLUMNS: List[str]
#: The columns of contacts.csv (and of Result.contacts), in order.
CONTACTS_COLUMNS: List[str]

_Path = Union[str, "os.PathLike[str]"]
_F64 = np.float64

class TetherError(Exception):
    """Base class of every error raised by tether."""

class ScenarioError(TetherError, ValueError):
    """An invalid scenario, assignment, parameter or input."""

    #: The scenario file (``--set`` for an assignment), when known.
    file: Optional[str]
    #: 1-based line, when known.
    line: Optional[int]
    #: 1-based column, when known.
    column: Optional[int]
    #: The key path concerned, when known.
    key: Optional[str]

class SimulationError(TetherError, RuntimeError):
    """The simulation failed."""

@final
class Scenario:
    """A scenario read from TOML, in its units, converted to SI and validated."""

    @staticmethod
    def from_toml(path: _Path) -> Scenario: ...
    @staticmethod
    def from_str(
        text: str, origin: str = "<string>", base_dir: Optional[_Path] = None
    ) -> Scenario: ...
    @staticmethod
    def from_dict(
        d: Mapping[str, Any], origin: str = "<dict>", base_dir: Optional[_Path] = None
    ) -> Scenario: ...
    def set(self, key: str, value: Any) -> None: ...
    def update(
        self, values: Union[Mapping[str, Any], Iterable[Tuple[str, Any]]]
    ) -> None: ...
    def get(self, key: str) -> Union[float, str, bool, List[Any], Dict[str, Any], None]: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, _memo: Any) -> Scenario: ...
    def __reduce__(
        self,
    ) -> Tuple[Any, Tuple[str, str, pathlib.Path, Optional[pathlib.Path]]]: ...
    @staticmethod
    def _unpickle(
        text: str, origin: str, base_dir: _Path, path: Optional[_Path] = None
    ) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> Optional[str]: ...
    @property
    def units(self) -> str: ...
    @property
    def output_rate(self) -> float: ...
    @property
    def path(self) -> Optional[pathlib.Path]: ...
    @property
    def base_dir(self) -> pathlib.Path: ...
    @property
    def origin(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...

@final
class Body:
    """Position (m), velocity (m/s) and acceleration (m/s²) of an end body, (T, 3) each."""

    @property
    def position(self) -> npt.NDArray[_F64]: ...
    @property
    def velocity(self) -> npt.NDArray[_F64]: ...
    @property
    def acceleration(self) -> npt.NDArray[_F64]: ...

@final
class Reel:
    """Line out (m), line-out rate (m/s) and reel resistance (N), (T,) each."""

    @property
    def line_out(self) -> npt.NDArray[_F64]: ...
    @property
    def rate(self) -> npt.NDArray[_F64]: ...
    @property
    def resistance(self) -> npt.NDArray[_F64]: ...

@final
class Result:
    """The recorded run: summary and samples (SI)."""

    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def time(self) -> npt.NDArray[_F64]: ...
    @property
    def lead(self) -> Body: ...
    @property
    def follower(self) -> Body: ...
    @property
    def beads(self) -> npt.NDArray[_F64]: ...
    @property
    def tension(self) -> npt.NDArray[_F64]: ...
    @property
    def bead_velocity(self) -> npt.NDArray[_F64]:
        """Bead velocities, m/s, (T, N, 3); NaN before release."""
    @property
    def bead_acceleration(self) -> Optional[npt.NDArray[_F64]]:
        """Bead accelerations, m/s², (T, N, 3); None unless ``run(…, nodes=True)``."""
    @property
    def node_drag(self) -> Optional[npt.NDArray[_F64]]:
        """Air drag on every node, N, (T, N + 2, 3): lead, beads, follower; None unless ``nodes=True``."""
    @property
    def strain(self) -> Optional[npt.NDArray[_F64]]:
        """Element strain (d − l)/l, (T, E); None unless ``nodes=True``."""
    @property
    def strain_rate(self) -> Optional[npt.NDArray[_F64]]:
        """Element strain rate, 1/s, (T, E); None unless ``nodes=True``."""
    @property
    def has_nodes(self) -> bool: ...
    @property
    def reel(self) -> Reel: ...
    @property
    def tension_lead_end(self) -> npt.NDArray[_F64]: ...
    @property
    def tension_follower_end(self) -> npt.NDArray[_F64]: ...
    @property
    def max_tension(self) -> npt.NDArray[_F64]: ...
    @property
    def max_tension_element(self) -> npt.NDArray[np.int64]: ...
    @property
    def contact_force(self) -> npt.NDArray[_F64]: ...
    @property
    def active_contacts(self) -> npt.NDArray[np.int64]: ...
    @property
    def has_structure(self) -> bool: ...
    @property
    def contacts(self) -> Dict[str, npt.NDArray[Any]]: ...
    @property
    def events(self) -> List[Tuple[float, str, str]]: ...
    def to_pandas(self) -> pandas.DataFrame: ...
    def contacts_to_pandas(self) -> pandas.DataFrame: ...
    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` (dims time × node / element × component); needs xarray."""
    def rotation(self, body: str) -> Optional[Dict[str, npt.NDArray[_F64]]]:
        """A rigid end body's rotation over the samples (None for a point
        mass): attitude (T, 4) quaternion (w, x, y, z) body to world,
        yaw_pitch_roll (T, 3) rad, angular_velocity (T, 3) rad/s in body
        axes, centre_of_mass (T, 3) m, alpha, beta, total_alpha (T,) rad,
        aero_moment (T, 3) N m in body axes. ValueError unless body is
        "lead" or "follower"."""
        ...
    def __len__(self) -> int: ...

def run(scenario: Scenario, output_rate: Optional[float] = None, nodes: bool = False) -> Result: ...
@final
class Run:
    """A run in progress: stepped, read, driven and checkpointed from Python."""

    @property
    def time(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    @property
    def positions(self) -> npt.NDArray[_F64]: ...
    @property
    def velocities(self) -> npt.NDArray[_F64]: ...
    @property
    def tensions(self) -> npt.NDArray[_F64]: ...
    @property
    def reel(self) -> Dict[str, Any]: ...
    def step_to(self, t: float) -> None: ...
    def set_force(self, node: int, force: Sequence[float]) -> None: ...
    def set_end_velocity(self, node: int, velocity: Sequence[float]) -> None: ...
    def set_reel_resistance(self, resistance: Optional[float]) -> None: ...
    def checkpoint(self) -> bytes: ...
    def finish(self) -> Result: ...

def start(scenario: Scenario, output_rate: Optional[float] = None) -> Run: ...
def restore(data: bytes) -> Run: ...
def _atmosphere(
    altitude_m: npt.NDArray[_F64]
) -> Tuple[npt.NDArray[_F64], npt.NDArray[_F64], npt.NDArray[_F64], npt.NDArray[_F64]]: ...
def _sweep_columns(param: str) -> List[str]: ...
def _sweep(
    scenario: Scenario,
    param: str,
    values: Sequence[float],
    jobs: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> List[Dict[str, Any]]: ...
def _sweep_point(
    scenario_toml_text: str,
    base_dir: _Path,
    param: str,
    value: float,
    origin: str = "<scenario>",
) -> Dict[str, Any]: ...
def _optimize(
    scenario: Scenario,
    law: str,
    limits: Any = None,
    weights: Optional[Sequence[float]] = None,
    starts: int = 1,
    jobs: Optional[int] = None,
    max_iters: int = 60,
    deviation_from: str = "no-resistance",
    progress: Optional[Callable[[int, int], Any]] = None,
    search_tol: str = "auto",
) -> Dict[str, Any]: ...
def _dispersion_plan(
    scenario: Scenario, spec_text: str, spec_origin: str, samples: int
) -> Tuple[List[str], int]: ...
def _dispersion(
    scenario: Scenario,
    spec_text: str,
    spec_origin: str,
    samples: int,
    jobs: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, List[Any]]: ...
def _dispersion_batch(
    scenario_toml_text: str,
    base_dir: _Path,
    origin: str,
    spec_text: str,
    spec_origin: str,
    samples: int,
    start: int,
    count: int,
    jobs: Optional[int] = None,
) -> Dict[str, List[Any]]: ...

"""The task that :func:`tether.sweep` runs on a Dask cluster.

It is a module-level function so that workers import it by name
(``tether._dask.run_sweep_point``): every worker needs the ``tether``
package installed, and nothing here imports Dask. Each task loads the
scenario from its TOML text, sets the parameter and runs it in Rust with
the GIL released; the row it returns is the same dict the in-process sweep
builds, so both paths give identical tables.
"""

from __future__ import annotations

from typing import Dict, Optional, Union

from tether import _tether

#: One sweep row: the parameter (by name), every metric, ``error``.
Row = Dict[str, Union[float, str, None]]


def run_sweep_point(
    scenario_toml_text: str,
    base_dir: str,
    param: str,
    value: float,
    origin: Optional[str] = None,
) -> Row:
    """Run one sweep point and return its row.

    ``scenario_toml_text`` is the scenario's :meth:`tether.Scenario.to_toml`,
    ``base_dir`` the directory its relative table files are read from (it
    must exist on the worker), ``param`` a sweep parameter as on the command
    line (``stiffness``, ``mass-ratio``, ... or a key path) and ``value`` its
    value in the scenario's units. ``origin`` names the scenario in error
    messages. A failed run is a row whose ``error`` says why (metrics NaN);
    only a bad ``param`` or scenario text raises.
    """
    return _tether._sweep_point(
        scenario_toml_text,
        base_dir,
        param,
        float(value),
        origin if origin is not None else "<scenario>",
    )


def run_dispersion_batch(
    scenario_toml_text: str,
    base_dir: str,
    origin: str,
    spec_text: str,
    spec_origin: str,
    samples: int,
    start: int,
    count: int,
) -> Dict[str, list]:
    """Run runs ``start .. start + count`` of a dispersion study.

    The study is the scenario text (tables read relative to ``base_dir``)
    with the spec text ``spec_text`` and ``samples`` samples, as in
    :func:`tether.dispersion`; the batch runs on one thread (a Dask worker
    runs one task per thread). Returns the batch's columns (a dict of
    lists, the columns of ``dispersion.csv``); a failed run is a row whose
    ``error`` says why, a bad spec raises :class:`tether.ScenarioError`.
    """
    return _tether._dispersion_batch(
        scenario_toml_text,
        base_dir,
        origin,
        spec_text,
        spec_origin,
        int(samples),
        int(start),
        int(count),
        1,
    )

"""``Result.to_xarray()``: a recorded run as an :class:`xarray.Dataset`.

Dimensions ``time`` (s), ``node`` (0 = the lead, 1…N the beads counted from
the lead, N + 1 the follower), ``element`` (0…E − 1, element e joining node
e and node e + 1; element 0 leaves the lead) and ``component`` (x, y, z).
Variables (SI, each with a ``units`` attribute):

- ``position`` (time, node, component), m; ``velocity``, m/s — every run;
- ``acceleration``, m/s², and ``drag``, N (time, node, component) — only a
  run with ``nodes=True`` (the lead's and follower's accelerations are in
  every run as ``result.lead.acceleration``);
- ``tension`` (time, element), N — every run; ``strain`` (–) and
  ``strain_rate`` (1/s) — only with ``nodes=True``;
- ``line_out`` (m), ``line_out_rate`` (m/s), ``reel_resistance`` (N),
  ``max_tension`` (N) (time).

NaN marks a bead still on the reel or an element not in the air. xarray is
an optional dependency: without it ``to_xarray()`` raises ImportError.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def _nodes(lead: Any, beads: Any, follower: Any) -> np.ndarray:
    """(T, N + 2, 3): the lead, the beads, the follower."""
    return np.concatenate(
        [np.asarray(lead)[:, None, :], np.asarray(beads), np.asarray(follower)[:, None, :]],
        axis=1,
    )


def to_dataset(result: Any) -> Any:
    """The :class:`xarray.Dataset` of ``result`` (see the module doc)."""
    import xarray as xr  # type: ignore[import-not-found, import-untyped, unused-ignore]

    time = np.asarray(result.time)
    tension = np.asarray(result.tension)
    n_elements = tension.shape[1]
    node = np.arange(n_elements + 1)
    element = np.arange(n_elements)
    vec = ("time", "node", "component")
    data: dict[str, Any] = {
        "position": (
            vec,
            _nodes(result.lead.position, result.beads, result.follower.position),
            {"units": "m", "long_name": "node position"},
        ),
        "velocity": (
            vec,
            _nodes(result.lead.velocity, result.bead_velocity, result.follower.velocity),
            {"units": "m/s", "long_name": "node velocity"},
        ),
        "tension": (("time", "element"), tension, {"units": "N", "long_name": "element tension"}),
        "line_out": ("time", np.asarray(result.reel.line_out), {"units": "m"}),
        "line_out_rate": ("time", np.asarray(result.reel.rate), {"units": "m/s"}),
        "reel_resistance": ("time", np.asarray(result.reel.resistance), {"units": "N"}),
        "max_tension": ("time", np.asarray(result.max_tension), {"units": "N"}),
    }
    if result.has_nodes:
        data["acceleration"] = (
            vec,
            _nodes(
                result.lead.acceleration,
                result.bead_acceleration,
                result.follower.acceleration,
            ),
            {"units": "m/s^2", "long_name": "node acceleration"},
        )
        data["drag"] = (
            vec,
            np.asarray(result.node_drag),
            {"units": "N", "long_name": "air drag on the node (line drag, plus body drag at the ends)"},
        )
        data["strain"] = (
            ("time", "element"),
            np.asarray(result.strain),
            {"units": "1", "long_name": "engineering strain (d - l)/l"},
        )
        data["strain_rate"] = (
            ("time", "element"),
            np.asarray(result.strain_rate),
            {"units": "1/s", "long_name": "strain rate"},
        )
    coords = {
        "time": ("time", time, {"units": "s"}),
        "node": ("node", node, {"long_name": "node (0 = lead, last = follower)"}),
        "element": ("element", element, {"long_name": "element (0 leaves the lead)"}),
        "component": ("component", np.array(["x", "y", "z"])),
    }
    summary = result.summary
    attrs = {
        "scenario": str(summary.get("scenario_name", summary.get("name", ""))),
        "program": str(summary.get("program", "")),
        "version": str(summary.get("version", "")),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)

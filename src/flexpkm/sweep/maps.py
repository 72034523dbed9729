"""Maps and statistics of sweep results: 2-D slices of the workspace, per direction.

:func:`workspace_map` cuts a variable (minimum dynamic stiffness, dominant frequency, peak
compliance) on two dimensions of a sweep — an x–y slice at a height for a pose grid, or
two joint axes — with every other dimension held at a chosen value; points that were not
computed (infeasible, pending) are NaN.  :func:`sweep_statistics` gives the range of each
variable per direction and where its extremes lie: the configuration dependence of the
thesis's Figs 3.12–3.16, over the whole sweep instead of 8 configurations.

References
----------
Thesis section 3.3.1, Figs 3.12–3.16 (configuration dependence of the tool-tip FRF),
section 6.2 (workspace-wide dynamic stiffness).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from flexpkm.errors import InputError

__all__ = [
    "MAP_VARIABLES",
    "SCALAR_MAP_VARIABLES",
    "point_dims",
    "sweep_statistics",
    "workspace_map",
]

#: Variables with a ``direction`` dimension that :func:`workspace_map` draws.
MAP_VARIABLES = ("min_dynamic_stiffness", "dominant_frequency", "peak_compliance")
#: One value per point (a chatter sweep, :class:`~flexpkm.sweep.ChatterStability`).
SCALAR_MAP_VARIABLES = ("min_critical_depth", "rpm_of_min", "zoa_absolute_limit")
#: The key of a scalar variable's statistics in :func:`sweep_statistics`.
ALL = "all"
_EXTRA = ("direction", "mode", "joint", "pose_coordinate")


def point_dims(ds: Any) -> tuple[str, ...]:
    """The point dimensions of a sweep Dataset (those of ``status``)."""
    return tuple(str(d) for d in ds["status"].dims)


def workspace_map(
    ds: Any,
    variable: str = "min_dynamic_stiffness",
    direction: str | None = None,
    *,
    x: str | None = None,
    y: str | None = None,
    at: Mapping[str, float] | None = None,
) -> Any:
    """A 2-D slice ``(y, x)`` of ``variable`` in ``direction``.

    Parameters
    ----------
    ds : xarray.Dataset
        Sweep results (:func:`flexpkm.sweep.open_sweep`).
    variable : str
        One of :data:`MAP_VARIABLES` or :data:`SCALAR_MAP_VARIABLES`.
    direction : {"x", "y", "z"}, optional
        Direction of the tool-tip receptance (default ``"x"``); none for a scalar
        variable.
    x, y : str, optional
        The two dimensions of the map; default ``x`` and ``y`` when the sweep has them,
        else its first two dimensions with more than one value.
    at : mapping, optional
        Values (SI, nearest point) of the other dimensions; default their first value.

    Returns
    -------
    xarray.DataArray
        ``(y, x)``, NaN where a point was not computed; attributes ``units``,
        ``long_name`` and ``at`` (the values the other dimensions were held at).

    Raises
    ------
    InputError
        Unknown variable, direction or dimension; fewer than two dimensions.
    """
    known = (*MAP_VARIABLES, *SCALAR_MAP_VARIABLES)
    if variable not in known:
        raise InputError(f"variable must be one of {', '.join(known)}, got {variable!r}")
    if variable not in ds:
        raise InputError(f"this sweep has no variable {variable!r}")
    scalar = variable in SCALAR_MAP_VARIABLES
    if scalar and direction is not None:
        raise InputError(f"{variable} has one value per point, no direction (got {direction!r})")
    if not scalar:
        direction = "x" if direction is None else direction
        dirs = [str(v) for v in ds["direction"].values]
        if direction not in dirs:
            raise InputError(f"direction must be one of {', '.join(dirs)}, got {direction!r}")
    dims = point_dims(ds)
    if x is None or y is None:
        varied = [d for d in dims if ds.sizes[d] > 1]
        pick = ["x", "y"] if {"x", "y"} <= set(varied) else varied[:2]
        if len(pick) < 2:
            raise InputError(
                "a map needs two dimensions with more than one value; this sweep has "
                + ", ".join(f"{d} ({ds.sizes[d]})" for d in dims)
            )
        x = x or pick[0]
        y = y or (pick[1] if pick[1] != x else pick[0])
    for name in (x, y):
        if name not in dims:
            raise InputError(f"unknown dimension {name!r}; the sweep has {', '.join(dims)}")
    if x == y:
        raise InputError(f"x and y must be different dimensions, got {x!r} twice")
    held: dict[str, float] = {}
    sel: dict[str, Any] = {}
    for d in dims:
        if d in (x, y):
            continue
        coord = np.asarray(ds[d].values, dtype=float)
        k = int(np.argmin(np.abs(coord - float(at[d])))) if at is not None and d in at else 0
        sel[d] = k
        held[d] = float(coord[k])
    if at is not None:
        unknown = set(at) - set(dims)
        if unknown:
            raise InputError(
                f"at names unknown dimension(s) {', '.join(sorted(unknown))}; "
                f"the sweep has {', '.join(dims)}"
            )
    da = ds[variable].isel(sel)
    if not scalar:
        da = da.sel(direction=direction)
    ok = ds["status"].isel(sel) == 0
    out = da.where(ok).transpose(y, x).load()
    out.attrs = {
        "units": ds[variable].attrs.get("units", ""),
        "long_name": ds[variable].attrs.get("long_name", variable),
        "direction": direction if direction is not None else "",
        "at": held,
        "held_units": {d: ds[d].attrs.get("units", "") for d in held},
    }
    return out


def sweep_statistics(ds: Any) -> dict[str, Any]:
    """Counts per status and, per map variable and direction, its range over the sweep.

    Returns
    -------
    dict
        ``{"points", "status": {name: count}, "variables": {variable: {direction:
        {"min", "max", "median", "argmin", "argmax"}}}}``; ``argmin``/``argmax`` give the
        coordinates (SI) of the extreme points; a scalar variable (a chatter sweep's) has
        the one entry ``"all"`` instead of the directions.
    """
    status = np.asarray(ds["status"].values)
    codes = {int(k): v for k, v in ds.attrs.get("status_codes", {}).items()}
    out: dict[str, Any] = {
        "points": int(status.size),
        "status": {name: int(np.count_nonzero(status == c)) for c, name in codes.items()},
        "variables": {},
    }
    dims = point_dims(ds)
    ok = status == 0
    for var in (*MAP_VARIABLES, *SCALAR_MAP_VARIABLES):
        if var not in ds:
            continue
        data = np.asarray(ds[var].values)
        if var in SCALAR_MAP_VARIABLES:
            columns = [(ALL, data)]
        else:
            columns = [(str(d), data[..., j]) for j, d in enumerate(ds["direction"].values)]
        per: dict[str, Any] = {}
        for d, col in columns:
            v = np.where(ok, col, np.nan)
            if not np.any(np.isfinite(v)):
                continue
            per[d] = {
                "min": float(np.nanmin(v)),
                "max": float(np.nanmax(v)),
                "median": float(np.nanmedian(v)),
                "argmin": _where(ds, dims, v.shape, int(np.nanargmin(v))),
                "argmax": _where(ds, dims, v.shape, int(np.nanargmax(v))),
            }
        out["variables"][var] = {"units": ds[var].attrs.get("units", ""), **per}
    return out


def _where(ds: Any, dims: tuple[str, ...], shape: tuple[int, ...], k: int) -> dict[str, float]:
    """Coordinates (SI) of flat point index ``k``."""
    idx = np.unravel_index(k, shape)
    return {n: float(np.asarray(ds[n].values)[i]) for n, i in zip(dims, idx, strict=True)}

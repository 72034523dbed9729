"""Validation helpers that name the argument, what was expected and what came."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm.errors import InputError


def _plain(value: Any) -> Any:
    """numpy scalars and arrays (also inside tuples and lists) as Python numbers and lists."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def describe(value: Any) -> str:
    """``value`` as an error message shows it: numbers and arrays plainly (``-222.63``,
    ``[1.0, 2.0]``, never ``np.float64(-222.63)`` or ``array([...])``), strings quoted, at
    most 60 characters (issue 15 item 8)."""
    text = repr(_plain(value))
    return text if len(text) <= 60 else text[:57] + "..."


def check_real(
    name: str,
    value: Any,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    allow_inf: bool = False,
) -> float:
    """Return ``value`` as a float after checking it is a finite real in the given range.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : Any
        Value to check.
    lo, hi : float, optional
        Bounds; closed unless ``lo_open``/``hi_open``.
    allow_inf : bool
        Accept ``+inf`` (e.g. a rigid spring).

    Raises
    ------
    InputError
        With a message such as ``"mass_ratio must be >= 0, got -0.3"``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a real number, got {describe(value)}")
    x = float(value)
    if math.isnan(x) or (math.isinf(x) and not (allow_inf and x > 0)):
        raise InputError(f"{name} must be a finite number, got {x!r}")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise InputError(f"{name} must be {'>' if lo_open else '>='} {lo:g}, got {x!r}")
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise InputError(f"{name} must be {'<' if hi_open else '<='} {hi:g}, got {x!r}")
    return x


def check_positive(name: str, value: Any, *, allow_inf: bool = False) -> float:
    """Check ``value > 0`` (finite unless ``allow_inf``)."""
    return check_real(name, value, lo=0.0, lo_open=True, allow_inf=allow_inf)


def check_nonnegative(name: str, value: Any, *, allow_inf: bool = False) -> float:
    """Check ``value >= 0`` (finite unless ``allow_inf``)."""
    return check_real(name, value, lo=0.0, allow_inf=allow_inf)


def check_int(name: str, value: Any, *, lo: int | None = None, hi: int | None = None) -> int:
    """Check that ``value`` is an integer in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {describe(value)}")
    i = int(value)
    if lo is not None and i < lo:
        raise InputError(f"{name} must be >= {lo}, got {i}")
    if hi is not None and i > hi:
        raise InputError(f"{name} must be <= {hi}, got {i}")
    return i


def check_array(
    name: str,
    value: ArrayLike,
    *,
    ndim: int | None = None,
    shape: tuple[int | None, ...] | None = None,
    lo: float | None = None,
    lo_open: bool = False,
    allow_inf: bool = False,
    dtype: type = float,
) -> NDArray[Any]:
    """Return a read-only copy of ``value`` as an array after checking it.

    ``shape`` entries of ``None`` match any length.  Values must be finite (``+inf`` too
    when ``allow_inf``) and, if ``lo`` is given, ``>= lo`` (``> lo`` when ``lo_open``).
    """
    try:
        arr: NDArray[Any] = np.array(value, dtype=dtype, copy=True)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers, got {describe(value)}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise InputError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    if shape is not None and (
        arr.ndim != len(shape)
        or any(s is not None and s != a for s, a in zip(shape, arr.shape, strict=True))
    ):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    if np.issubdtype(arr.dtype, np.number):
        bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
        if allow_inf:
            bad |= np.isneginf(arr)
        if np.any(bad):
            raise InputError(
                f"{name} must contain only finite numbers, got {describe(arr[bad].flat[0])}"
            )
        if lo is not None:
            low = arr <= lo if lo_open else arr < lo
            if np.any(low):
                raise InputError(
                    f"{name} must be {'>' if lo_open else '>='} {lo:g} everywhere, "
                    f"got {describe(arr[low].flat[0])}"
                )
    arr.setflags(write=False)
    return arr


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of ``choices`` (strings)."""
    options = list(choices)
    if not isinstance(value, str) or value not in options:
        raise InputError(f"{name} must be one of {', '.join(options)}; got {describe(value)}")
    return value


def readonly(arr: NDArray[Any]) -> NDArray[Any]:
    """Mark ``arr`` read-only and return it (no copy)."""
    arr.setflags(write=False)
    return arr

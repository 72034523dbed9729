"""Inputs of a time simulation: tool-tip impulse or force, actuator forces, trajectories.

* :class:`ToolImpulse` — an impulse [N s] at the tool tip at t = 0 (the excitation of
  thesis section 2.2.3);
* :class:`ToolForce` — a force history [N] at the tool tip (piecewise linear; a step with
  :meth:`ToolForce.step`);
* :class:`ActuatorForces` — force/torque histories on the actuated joints [N, N m]
  (piecewise linear): the actuated joints are then free coordinates;
* :class:`ActuatorTrajectory` — prescribed actuated-joint values against time (a C2 cubic
  spline through the samples; :func:`read_trajectory_csv` reads them from a CSV file).

References
----------
Thesis section 2.2.3 (impulse at the tool tip), eq. (2.27)–(2.29) (actuator forces
``tau`` and external forces ``F_e``).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, describe, readonly
from flexpkm.errors import InputError

Array = NDArray[np.float64]


def _times(name: str, t: ArrayLike) -> Array:
    ta = check_array(name, t, ndim=1)
    if ta.size < 2:
        raise InputError(f"{name} must have at least 2 samples, got {ta.size}")
    if np.any(np.diff(ta) <= 0):
        k = int(np.flatnonzero(np.diff(ta) <= 0)[0])
        raise InputError(
            f"{name} must increase strictly, but sample {k + 2} ({describe(ta[k + 1])} s) does not "
            f"follow sample {k + 1} ({describe(ta[k])} s)"
        )
    if ta[0] > 0.0:
        raise InputError(f"{name} must start at or before t = 0, got {describe(ta[0])} s")
    return ta


@dataclass(frozen=True)
class ToolImpulse:
    """An impulse at the tool tip at t = 0.

    Parameters
    ----------
    impulse : (3,) array_like
        ``(I_x, I_y, I_z)`` in the base frame [N s].
    """

    impulse: Array

    def __post_init__(self) -> None:
        object.__setattr__(self, "impulse", check_array("impulse", self.impulse, shape=(3,)))


@dataclass(frozen=True)
class ToolForce:
    """A force history at the tool tip, piecewise linear between samples.

    Parameters
    ----------
    t : (n_t,) array_like
        Sample times [s], strictly increasing, starting at or before 0; held after the last.
    force : (3, n_t) array_like
        Force in the base frame [N].
    """

    t: Array
    force: Array

    def __post_init__(self) -> None:
        t = _times("t", self.t)
        f = check_array("force", self.force, shape=(3, t.size))
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "force", f)

    @classmethod
    def step(cls, force: ArrayLike, t_on: float = 0.0) -> ToolForce:
        """A step of ``force`` (3,) [N] switched on at ``t_on`` [s] (held for ever)."""
        f = check_array("force", force, shape=(3,))
        t0 = float(t_on)
        if not math.isfinite(t0) or t0 < 0:
            raise InputError(f"t_on must be >= 0, got {describe(t_on)}")
        if t0 == 0.0:
            return cls(np.array([0.0, 1.0]), np.column_stack((f, f)))
        return cls(np.array([0.0, t0, t0 * (1 + 1e-12)]), np.column_stack((0 * f, 0 * f, f)))

    def at(self, t: float) -> Array:
        """Force at time ``t`` [N], shape (3,)."""
        return np.array([np.interp(t, self.t, self.force[k]) for k in range(3)])


@dataclass(frozen=True)
class ActuatorForces:
    """Force/torque histories on the actuated joints, piecewise linear.

    Parameters
    ----------
    t : (n_t,) array_like
        Sample times [s], strictly increasing, starting at or before 0.
    forces : (n_actuated, n_t) array_like
        Generalised forces on the actuated joints, in ``machine.actuated_names`` order
        [N m for a rail angle, N for a slide].
    """

    t: Array
    forces: Array

    def __post_init__(self) -> None:
        t = _times("t", self.t)
        f = check_array("forces", self.forces, ndim=2)
        if f.shape[1] != t.size:
            raise InputError(f"forces must have shape (n_actuated, {t.size}), got {f.shape}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "forces", f)

    def at(self, t: float) -> Array:
        """Forces at time ``t``, shape (n_actuated,)."""
        return np.array([np.interp(t, self.t, row) for row in self.forces])


@dataclass(frozen=True, eq=False)
class ActuatorTrajectory:
    """Prescribed actuated-joint values against time (C2 cubic spline through samples).

    Parameters
    ----------
    t : (n_t,) array_like
        Sample times [s], strictly increasing, starting at or before 0.
    q : (n_actuated, n_t) array_like
        Joint values [rad, m] in ``machine.actuated_names`` order.

    Notes
    -----
    The spline has zero slope at both ends (clamped), so a trajectory starts and ends at
    rest; after the last sample the joints are held.
    """

    t: Array
    q: Array

    def __post_init__(self) -> None:
        t = _times("t", self.t)
        q = check_array("q", self.q, ndim=2)
        if q.shape[1] != t.size:
            raise InputError(f"q must have shape (n_actuated, {t.size}), got {q.shape}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)

    def _spline(self) -> Any:
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.t, self.q, axis=1, bc_type="clamped")

    def at(self, t: float) -> tuple[Array, Array, Array]:
        """Joint values, velocities and accelerations at ``t``, each (n_actuated,)."""
        sp = self.__dict__.get("_sp")
        if sp is None:
            sp = self._spline()
            object.__setattr__(self, "_sp", sp)
        if t >= self.t[-1]:
            return self.q[:, -1].copy(), np.zeros(self.q.shape[0]), np.zeros(self.q.shape[0])
        tc = max(t, float(self.t[0]))
        return np.asarray(sp(tc)), np.asarray(sp(tc, 1)), np.asarray(sp(tc, 2))


def read_trajectory_csv(path: str | Path, actuated_names: tuple[str, ...]) -> ActuatorTrajectory:
    """Read a prescribed actuator trajectory from a CSV file.

    The first line names the columns: ``t_s`` and one column per actuated joint, named as
    ``machine.actuated_names`` with a unit suffix — ``theta1_rad`` or ``theta1_deg`` for a
    rail angle, ``q1_m`` for a slide (e.g. ``t_s,theta1_deg,q1_m,theta2_deg,q2_m,...``).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    actuated_names : tuple of str
        ``machine.actuated_names`` (``("theta1", "q1", ...)``).

    Returns
    -------
    ActuatorTrajectory
        In SI units (degrees converted to radians).

    Raises
    ------
    InputError
        Missing or unknown columns, non-numeric or non-finite values, time not strictly
        increasing (the message names the line).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"trajectory file {str(path)!r} cannot be read: {exc}") from None
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    if len(rows) < 3:
        raise InputError(
            f"trajectory file {str(path)!r} needs a header line and at least 2 samples"
        )
    header = [c.strip() for c in rows[0]]
    if header[0] != "t_s":
        raise InputError(f"trajectory file {str(path)!r}: the first column must be 't_s'")
    scale: list[float] = []
    for name in actuated_names:
        found = None
        for unit, factor in (("rad", 1.0), ("deg", math.pi / 180.0), ("m", 1.0)):
            if f"{name}_{unit}" in header:
                found = (header.index(f"{name}_{unit}"), factor)
        if found is None:
            raise InputError(
                f"trajectory file {str(path)!r}: no column for {name!r} (expected "
                f"{name}_rad, {name}_deg or {name}_m); columns: {', '.join(header)}"
            )
        scale.append(found[1])
    known = {"t_s"} | {f"{n}_{u}" for n in actuated_names for u in ("rad", "deg", "m")}
    unknown = [c for c in header if c not in known]
    if unknown:
        raise InputError(f"trajectory file {str(path)!r}: unknown column(s) {', '.join(unknown)}")
    cols = [
        next(header.index(f"{n}_{u}") for u in ("rad", "deg", "m") if f"{n}_{u}" in header)
        for n in actuated_names
    ]
    data = np.empty((len(rows) - 1, len(header)))
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise InputError(
                f"trajectory file {str(path)!r} line {i}: {len(r)} values, expected {len(header)}"
            )
        try:
            data[i - 2] = [float(c) for c in r]
        except ValueError:
            raise InputError(
                f"trajectory file {str(path)!r} line {i}: not a number in {','.join(r)!r}"
            ) from None
        if not np.all(np.isfinite(data[i - 2])):
            raise InputError(f"trajectory file {str(path)!r} line {i}: non-finite value")
    t = data[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"trajectory file {str(path)!r}: time must increase strictly, but line {k + 3} "
            f"(t = {describe(t[k + 1])} s) does not follow line {k + 2} (t = {describe(t[k])} s)"
        )
    q = np.array([data[:, c] * s for c, s in zip(cols, scale, strict=True)])
    return ActuatorTrajectory(readonly(t.copy()), readonly(q))


__all__ = [
    "ActuatorForces",
    "ActuatorTrajectory",
    "ToolForce",
    "ToolImpulse",
    "read_trajectory_csv",
]

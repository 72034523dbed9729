"""Tool-tip dynamics for the stability analysis: a 2 x 2 FRF in x-y or a modal model.

Both methods read the tool-tip receptance between the cutting forces ``(F_x, F_y)`` and
the tool displacements ``(x, y)`` relative to the workpiece: the zero-order approximation
needs its values on the chatter frequencies (:class:`ToolTipFRF` or any
:class:`~flexpkm.systems.ModalSystem` with two inputs and two outputs), the
semi-discretisation needs the modal model itself (a ``ModalSystem``).  A machine model
gives one through its FE tool-tip system restricted to x and y; a milling model file gives
one mode list per direction (:func:`tool_tip_system`).

References
----------
Altintas (2012), section 3.3 (the tool-tip FRF matrix of eq. 3.48); thesis section 3.1
(tool-tip receptance of the PKM).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, describe, readonly
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem

#: Directions of the tool-tip coordinates, in this order.
DIRECTIONS = ("x", "y")


@dataclass(frozen=True, init=False)
class ToolTipFRF:
    """Tool-tip receptance ``H`` (x, y) <- (F_x, F_y) sampled at frequencies ``omega``.

    A measured FRF file gives one through :func:`tool_tip_frf` (the x and y channels of
    the tool-tip node picked, their signs applied).

    Between samples the receptance is interpolated linearly (real and imaginary parts),
    so the sampling should resolve every resonance peak (a few points per half-power
    bandwidth ``2 zeta omega_r``).

    Attributes
    ----------
    omega : ndarray, shape (n_freq,)
        Strictly increasing angular frequencies [rad/s], > 0.
    H : ndarray, shape (2, 2, n_freq), complex
        Receptance [m/N]; ``H[i, j]`` is displacement ``i`` per unit force ``j``.
    """

    omega: NDArray[np.float64]
    H: NDArray[np.complex128]

    def __init__(self, omega: ArrayLike, H: ArrayLike) -> None:
        w = check_array("omega", omega, ndim=1, lo=0.0, lo_open=True)
        if w.size < 2 or np.any(np.diff(w) <= 0):
            raise InputError(
                f"omega must be strictly increasing with at least 2 values, got {w.size} values"
            )
        h = check_array("H", H, shape=(2, 2, w.size), dtype=complex)
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "H", h)

    @classmethod
    def from_system(cls, system: ModalSystem, omega: ArrayLike) -> ToolTipFRF:
        """Sample the receptance of a two-input, two-output modal system (``D`` included)."""
        check_tool_tip_system(system, feedthrough=True)
        w = check_array("omega", omega, ndim=1, lo=0.0, lo_open=True)
        return cls(w, system.frf(w))

    def evaluate(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Receptance at ``omega`` [rad/s] by linear interpolation: (2, 2, n)."""
        w = np.asarray(omega, dtype=float)
        out = np.empty((2, 2, w.size), dtype=complex)
        for i in range(2):
            for j in range(2):
                out[i, j] = np.interp(w, self.omega, self.H[i, j].real) + 1j * np.interp(
                    w, self.omega, self.H[i, j].imag
                )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "freq_hz": (self.omega / (2 * np.pi)).tolist(),
            "H_re": self.H.real.tolist(),
            "H_im": self.H.imag.tolist(),
        }


def check_tool_tip_system(system: Any, *, feedthrough: bool = False) -> ModalSystem:
    """Check that ``system`` is a receptance model (F_x, F_y) -> (x, y) and return it.

    ``feedthrough=True`` accepts a constant feed-through ``D`` (the residual compliance of
    truncated modes, which the zero-order method adds to the modal FRF); the
    semi-discretisation integrates the modal states only and needs ``D = 0``.
    """
    if not isinstance(system, ModalSystem):
        raise InputError(
            f"dynamics must be a ModalSystem (or a ToolTipFRF), got {type(system).__name__}"
        )
    if system.n_out != 2 or system.n_in != 2:
        raise InputError(
            "dynamics must have 2 outputs (x, y) and 2 inputs (F_x, F_y), got "
            f"{system.n_out} outputs and {system.n_in} inputs"
        )
    if system.n_modes < 1:
        raise InputError("dynamics must have at least one mode, got none")
    if np.any(system.Cv_modal):
        raise InputError("dynamics must be a displacement receptance: Cv_modal must be zero")
    if not feedthrough and np.any(system.D):
        raise InputError(
            "dynamics must have no feed-through D for the semi-discretisation, which "
            "integrates the modal states only (a residual compliance enters the zero-order "
            f"method; build the system without it), got max |D| = {np.abs(system.D).max():.3g}"
        )
    if np.any(system.omega <= 0):
        raise InputError(
            f"dynamics must have no rigid-body mode (omega > 0), got {describe(system.omega.min())}"
        )
    return system


def tool_tip_system(
    omega: ArrayLike,
    zeta: ArrayLike,
    modal_mass: ArrayLike,
    direction: Sequence[str],
    *,
    name: str = "",
) -> ModalSystem:
    """Tool-tip modal model from one mode per entry, each along x or y.

    A mode ``r`` of modal mass ``m_r`` along ``x`` contributes ``1 / (m_r (omega_r^2 -
    w^2 + 2 i zeta_r omega_r w))`` to ``H_xx`` (mass-normalised: ``B = C^T = 1/sqrt(m_r)``
    on its direction); modes along different directions do not couple.

    Parameters
    ----------
    omega : array_like, shape (n_modes,)
        Natural frequencies [rad/s], > 0.
    zeta : array_like, shape (n_modes,) or float
        Damping ratios [-], in [0, 1).
    modal_mass : array_like, shape (n_modes,)
        Modal masses [kg], > 0.
    direction : sequence of {"x", "y"}, length n_modes
        Direction of each mode.

    Returns
    -------
    ModalSystem
        Two inputs (F_x, F_y) and two displacement outputs (x, y).

    References
    ----------
    Insperger and Stépán (2004) (one mode along x); Altintas (2012), section 3.3 (the
    tool-tip FRF matrix).
    """
    w = check_array("omega", omega, ndim=1, lo=0.0, lo_open=True)
    if w.size == 0:
        raise InputError("modes: at least one mode is required, got none")
    m = check_array("modal_mass", modal_mass, shape=(w.size,), lo=0.0, lo_open=True)
    dirs = list(direction)
    if len(dirs) != w.size:
        raise InputError(f"direction must have {w.size} entries (one per mode), got {len(dirs)}")
    bad = [d for d in dirs if d not in DIRECTIONS]
    if bad:
        raise InputError(f"direction entries must be 'x' or 'y', got {describe(bad[0])}")
    b = np.zeros((w.size, 2))
    for r, d in enumerate(dirs):
        b[r, DIRECTIONS.index(d)] = 1.0 / np.sqrt(m[r])
    return ModalSystem(w, zeta, b, b.T.copy(), name=name)


def frf_evaluator(dynamics: Any) -> Callable[[NDArray[np.float64]], Any]:
    """``evaluate(omega) -> H (2, 2, n)`` for a ToolTipFRF (interpolated) or a ModalSystem."""
    if isinstance(dynamics, ToolTipFRF):
        return dynamics.evaluate
    return check_tool_tip_system(dynamics, feedthrough=True).frf


def frequency_grid(dynamics: Any, n_freq: int) -> NDArray[np.float64]:
    """Chatter-frequency samples: the FRF's own, or a grid dense about each mode [rad/s].

    For a modal model: ``n_freq // 3`` geometric points over [0.3, 3] times the span of
    the modes plus, about each mode ``r``, points ``omega_r (1 + zeta_r t)`` with ``t``
    in [-40, 80] spaced by ``asinh`` (dense within the half-power band).
    """
    if isinstance(dynamics, ToolTipFRF):
        return dynamics.omega
    system = check_tool_tip_system(dynamics, feedthrough=True)
    wn = system.omega
    n_base = max(n_freq // 3, 50)
    n_mode = max((n_freq - n_base) // wn.size, 50)
    parts = [np.geomspace(0.3 * wn.min(), 3.0 * wn.max(), n_base)]
    t = np.sinh(np.linspace(np.arcsinh(-40.0), np.arcsinh(80.0), n_mode))
    for w_r, z_r in zip(wn, system.zeta, strict=True):
        parts.append(w_r * (1.0 + max(z_r, 1e-4) * t))
    grid = np.unique(np.concatenate(parts))
    return readonly(grid[grid > 0])

"""The milling process: cutter, cutting-force coefficients, engagement, directional factors.

Geometry and sign conventions (Altintas 2012, section 3.3; Insperger and Stépán 2004): the
tool feeds along +x and rotates clockwise; the immersion angle ``phi`` of a tooth is
measured clockwise from the +y axis.  Tooth ``j`` of ``N`` is at ``phi_j = Omega t + 2 pi
j / N``.  It cuts while ``phi_st <= phi_j (mod 2 pi) <= phi_ex``:

* down-milling (climb): ``phi_st = arccos(2 a_e/D - 1)``, ``phi_ex = pi``;
* up-milling (conventional): ``phi_st = 0``, ``phi_ex = arccos(1 - 2 a_e/D)``.

The dynamic chip thickness is ``h_j = (x(t) - x(t - tau)) sin phi_j + (y(t) - y(t - tau))
cos phi_j`` (regenerative, ``tau`` the tooth period), the tangential and normal forces
are ``K_t a h_j`` and ``K_n a h_j`` for an axial depth of cut ``a``, so that the force on
the tool is

    F(t) = -a K(t) (r(t) - r(t - tau)),    r = (x, y)

with the *directional matrix* (per unit depth) [N/m^2]

    K(phi) = sum_j g_j [K_t cos phi_j + K_n sin phi_j ; -K_t sin phi_j + K_n cos phi_j]
                       [sin phi_j, cos phi_j].

Each entry is a combination of ``1, cos 2 phi, sin 2 phi``; its averages over a time step
and, with a helix, over the axial depth are integrated in closed form here (no
quadrature), which keeps the entry and exit of every tooth exact in both methods.

References
----------
Y. Altintas, *Manufacturing Automation*, 2nd ed., Cambridge University Press, 2012,
section 3.3 (chatter stability of milling: directional factors, zero-order solution).
Y. Altintas and E. Budak, "Analytical prediction of stability lobes in milling", CIRP
Annals 44(1), 1995, 357–362.
T. Insperger and G. Stépán, "Updated semi-discretization method for periodic
delay-differential equations with discrete delay", Int. J. Numer. Meth. Eng. 61, 2004,
117–141 (its one-degree-of-freedom milling example).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, check_positive, check_real
from flexpkm.errors import InputError

#: Below this helix lag ``c a`` [rad] the depth integral uses the midpoint rule (error
#: ``(c a)^2 / 24`` relative), which avoids the cancellation of the closed form.
_SMALL_LAG = 1e-4


@dataclass(frozen=True)
class MillingProcess:
    """A milling operation: cutter, cutting-force coefficients and radial engagement.

    Attributes
    ----------
    teeth : int
        Number of teeth ``N`` (uniform pitch) [-].
    tangential_coefficient : float
        Tangential cutting-force coefficient ``K_t`` [N/m^2].
    normal_coefficient : float
        Normal (radial) cutting-force coefficient ``K_n`` [N/m^2].
    radial_immersion : float
        Radial depth of cut over tool diameter ``a_e / D`` in (0, 1] [-].
    direction : {"down", "up"}
        Down-milling (climb) or up-milling (conventional).
    helix_angle : float
        Helix angle ``beta`` of the flutes [rad], in [0, pi/2); 0 for straight teeth.
    diameter : float or None
        Tool diameter ``D`` [m]; needed only with a helix (the lag between the bottom and
        the top of the cut is ``2 a tan(beta) / D``).

    References
    ----------
    Altintas (2012), section 3.3; Insperger and Stépán (2004), milling example.
    """

    teeth: int
    tangential_coefficient: float
    normal_coefficient: float
    radial_immersion: float
    direction: Literal["down", "up"] = "down"
    helix_angle: float = 0.0
    diameter: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "teeth", check_int("teeth", self.teeth, lo=1, hi=1000))
        set_(
            self,
            "tangential_coefficient",
            check_positive("tangential_coefficient", self.tangential_coefficient),
        )
        set_(
            self,
            "normal_coefficient",
            check_positive("normal_coefficient", self.normal_coefficient),
        )
        set_(
            self,
            "radial_immersion",
            check_real("radial_immersion", self.radial_immersion, lo=0.0, hi=1.0, lo_open=True),
        )
        set_(self, "direction", check_choice("direction", self.direction, ("down", "up")))
        beta = check_real("helix_angle", self.helix_angle, lo=0.0, hi=math.pi / 2, hi_open=True)
        set_(self, "helix_angle", beta)
        if self.diameter is not None:
            set_(self, "diameter", check_positive("diameter", self.diameter))
        elif beta > 0:
            raise InputError(
                f"diameter is required with a helix (helix_angle = {beta:g} rad), got None"
            )

    @property
    def entry_angle(self) -> float:
        """Immersion angle at which a tooth enters the cut ``phi_st`` [rad]."""
        if self.direction == "down":
            return float(math.acos(2.0 * self.radial_immersion - 1.0))
        return 0.0

    @property
    def exit_angle(self) -> float:
        """Immersion angle at which a tooth leaves the cut ``phi_ex`` [rad]."""
        if self.direction == "down":
            return math.pi
        return float(math.acos(1.0 - 2.0 * self.radial_immersion))

    @property
    def helix_lag_rate(self) -> float:
        """Lag of the cutting edge per unit height ``c = 2 tan(beta) / D`` [rad/m]."""
        if self.helix_angle == 0.0 or self.diameter is None:
            return 0.0
        return 2.0 * math.tan(self.helix_angle) / self.diameter

    @property
    def pitch_angle(self) -> float:
        """Angle between two teeth ``2 pi / N`` [rad]."""
        return 2.0 * math.pi / self.teeth

    def tooth_period(self, rpm: ArrayLike) -> NDArray[np.float64]:
        """Tooth passing period ``tau = 60 / (N n)`` [s] for spindle speeds ``rpm`` [rev/min]."""
        n = np.asarray(rpm, dtype=float)
        return 60.0 / (self.teeth * n)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (angles in radians, as everywhere in the library)."""
        return {
            "teeth": self.teeth,
            "tangential_coefficient_N_per_m2": self.tangential_coefficient,
            "normal_coefficient_N_per_m2": self.normal_coefficient,
            "radial_immersion": self.radial_immersion,
            "direction": self.direction,
            "helix_angle_rad": self.helix_angle,
            "diameter_m": self.diameter,
            "entry_angle_rad": self.entry_angle,
            "exit_angle_rad": self.exit_angle,
        }


def _basis_coefficients(process: MillingProcess) -> NDArray[np.float64]:
    """Coefficients (2, 2, 3) of ``K(phi)`` on the basis ``(1, cos 2 phi, sin 2 phi)``."""
    kt, kn = process.tangential_coefficient, process.normal_coefficient
    return 0.5 * np.array(
        [
            [[kn, -kn, kt], [kt, kt, kn]],
            [[-kt, kt, kn], [kn, kn, -kt]],
        ]
    )


def _f1(psi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Antiderivative of the basis ``(1, cos 2 psi, sin 2 psi)``, shape (..., 3)."""
    return np.stack([psi, 0.5 * np.sin(2 * psi), -0.5 * np.cos(2 * psi)], axis=-1)


def _f2(psi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Antiderivative of :func:`_f1`, shape (..., 3)."""
    return np.stack([0.5 * psi**2, -0.25 * np.cos(2 * psi), -0.25 * np.sin(2 * psi)], axis=-1)


def _arc_i1(u: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """``int_lo^clip(u) basis`` for one cutting arc [lo, hi]: shape (..., 3)."""
    return _f1(np.clip(u, lo, hi)) - _f1(np.asarray(lo))


def _arc_i2(u: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """``int_lo^u I1(v) dv`` (zero below ``lo``): shape (..., 3)."""
    c = np.clip(u, lo, hi)
    inside = _f2(c) - _f2(np.asarray(lo)) - _f1(np.asarray(lo)) * (c - lo)[..., None]
    return inside + _arc_i1(np.asarray(hi), lo, hi) * (np.maximum(u - hi, 0.0))[..., None]


def _shifts(process: MillingProcess, u_lo: float, u_hi: float) -> NDArray[np.float64]:
    """Angle shifts ``2 pi l / N`` bringing a tooth's arc into the window [u_lo, u_hi]."""
    p = process.pitch_angle
    lo, hi = process.entry_angle, process.exit_angle
    l_min = math.floor((lo - u_hi) / p) - 1
    l_max = math.ceil((hi - u_lo) / p) + 1
    return p * np.arange(l_min, l_max + 1, dtype=float)


def _teeth_sum(
    func: Any, us: tuple[NDArray[np.float64], ...], process: MillingProcess
) -> tuple[NDArray[np.float64], ...]:
    """Sums of a single-arc function over every tooth and turn at each array of tool angles.

    One set of shifts serves every array, so that arcs lying wholly below all the angles
    (which contribute the same constant to each) cancel in differences of the sums.
    """
    u_lo = min(float(np.min(u)) for u in us)
    u_hi = max(float(np.max(u)) for u in us)
    shifts = _shifts(process, u_lo, u_hi)
    lo, hi = process.entry_angle, process.exit_angle
    return tuple(func(u[..., None] + shifts, lo, hi).sum(axis=-2) for u in us)


def _pointwise_basis(process: MillingProcess, phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sum_j g_j (1, cos 2 phi_j, sin 2 phi_j)`` at tool angles ``phi``: (..., 3)."""
    psi = np.mod(phi[..., None] + process.pitch_angle * np.arange(process.teeth), 2 * math.pi)
    inside = (psi >= process.entry_angle) & (psi < process.exit_angle)  # one tooth at a switch
    basis = np.stack([np.ones_like(psi), np.cos(2 * psi), np.sin(2 * psi)], axis=-1)
    out: NDArray[np.float64] = (basis * inside[..., None]).sum(axis=-2)
    return out


def mean_directional_matrix(process: MillingProcess) -> NDArray[np.float64]:
    """Time-averaged directional matrix ``K0 = (1/tau) int_0^tau K(t) dt`` [N/m^2], (2, 2).

    The zero-order approximation replaces ``K(t)`` by this average; it equals
    ``-N K_t / (4 pi)`` times the matrix ``[alpha]`` of Altintas and Budak (1995) (whose
    force is written with ``r(t - tau) - r(t)``), and a helix does not change it (every
    axial slice sees the same average).

    References
    ----------
    Altintas and Budak (1995) (the average directional factors); Altintas (2012), section 3.3.
    """
    lo, hi = process.entry_angle, process.exit_angle
    integral = _arc_i1(np.asarray(hi), lo, hi)  # (3,)
    k0 = _basis_coefficients(process) @ integral * (process.teeth / (2.0 * math.pi))
    return np.asarray(k0)


def directional_matrix(
    process: MillingProcess, angle: ArrayLike, *, depth: float | None = None
) -> NDArray[np.float64]:
    """Directional matrix ``K`` at tool rotation angles ``angle`` [rad]: (2, 2, n_angle).

    ``angle`` is the immersion angle of tooth 0; with a helix it is the angle at the tool
    tip (``z = 0``) and the matrix is averaged over the axial depth ``depth`` [m]
    (``(1/a) int_0^a K(phi - c z) dz``, in closed form), so that the force is
    ``F = -a K (r - r(t - tau))`` in both cases.

    Parameters
    ----------
    process : MillingProcess
    angle : array_like, shape (n_angle,)
        Rotation angle of the tool [rad].
    depth : float, optional
        Axial depth of cut [m]; required when the process has a helix.

    Returns
    -------
    ndarray, shape (2, 2, n_angle)
        [N/m^2]; rows are the force components (x, y), columns the displacements.

    References
    ----------
    Altintas (2012), section 3.3; Insperger and Stépán (2004) (the specific force variation
    ``h(t)`` of their milling example).
    """
    phi = check_array("angle", angle, ndim=1)
    c = process.helix_lag_rate
    coeff = _basis_coefficients(process)
    if c > 0.0:
        if depth is None:
            raise InputError("depth is required for a process with a helix, got None")
        a = check_positive("depth", depth)
        lag = c * a
    else:
        lag = 0.0
    if lag < _SMALL_LAG:
        b = _pointwise_basis(process, phi - 0.5 * lag)
    else:
        top, bottom = _teeth_sum(_arc_i1, (phi, phi - lag), process)
        b = (top - bottom) / lag
    return np.asarray(np.einsum("ijk,nk->ijn", coeff, b))


def step_matrices(
    process: MillingProcess,
    start: NDArray[np.float64],
    step: NDArray[np.float64],
    steps: int,
    depth: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Directional matrices integrated over the depth and averaged over each time step.

    ``W_i = int_0^a (1/dphi) int_{phi_i}^{phi_i + dphi} K(phi - c z) dphi dz`` [N/m] for
    ``phi_i = start + i step``, ``i = 0 .. steps - 1`` (closed form; the entries and exits
    of the teeth inside a step are exact).

    Parameters
    ----------
    process : MillingProcess
    start, step : ndarray, shape (n_points,)
        Tool angle at the first node and angle per step [rad].
    steps : int
        Number of steps.
    depth : ndarray, shape (n_points,)
        Axial depth of cut [m].

    Returns
    -------
    ndarray, shape (n_points, steps, 2, 2)

    References
    ----------
    Insperger and Stépán (2004) (the coefficient matrix averaged over each interval).
    """
    nodes = start[:, None] + step[:, None] * np.arange(steps + 1)  # (P, m + 1)
    lag = process.helix_lag_rate * depth
    j = np.empty((start.size, steps, 3))
    small = lag < _SMALL_LAG
    if np.any(small):
        u = nodes[small] - 0.5 * lag[small, None]
        (i1,) = _teeth_sum(_arc_i1, (u,), process)
        j[small] = (depth[small] / step[small])[:, None, None] * (i1[:, 1:] - i1[:, :-1])
    big = ~small
    if np.any(big):
        top, bottom = _teeth_sum(_arc_i2, (nodes[big], nodes[big] - lag[big, None]), process)
        d = (top[:, 1:] - top[:, :-1]) - (bottom[:, 1:] - bottom[:, :-1])
        j[big] = d / (process.helix_lag_rate * step[big])[:, None, None]
    return np.asarray(np.einsum("ijk,pmk->pmij", _basis_coefficients(process), j))

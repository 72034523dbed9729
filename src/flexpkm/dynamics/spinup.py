"""A single flexible link under prescribed motion: the spin-up beam.

A cantilever of length L on a hub of radius ``r_h`` whose angle follows the spin-up
manoeuvre of Kane, Ryan & Banerjee (1987) (data of Simo & Vu-Quoc 1986)

    theta(t) = (Omega/T) [t^2/2 + (T/2 pi)^2 (cos(2 pi t/T) - 1)]   (t < T),
    theta(t) = Omega (t - T/2)                                       (t >= T).

The transverse deflection ``v(x, t) = sum_k phi_k(x) q_k(t)`` in the rotating frame uses
the clamped–free modes of :mod:`flexpkm.beams`.  Kinematics with the axial
foreshortening ``s(x) = 1/2 int_0^x v'^2`` (an inextensible link) and Lagrange's
equations kept to first order in ``q`` give

    M q'' + [K + theta'^2 (G - M)] q = -theta'' F,

``M = int m phi phi``, ``K = int EI phi'' phi''``, ``F = int m (r_h + x) phi`` and the
geometric (centrifugal) stiffness ``G = int P(x) phi' phi' dx``,
``P(x) = m [r_h (L - x) + (L^2 - x^2)/2]``.  The "linear" model of the early flexible
multibody codes drops ``G`` (no foreshortening): its stiffness ``K - theta'^2 M`` turns
negative once ``theta'`` exceeds the first clamped–free frequency, and the deflection
diverges (3.8 rad/s < 6 rad/s here).

References
----------
T. R. Kane, R. R. Ryan, A. K. Banerjee, "Dynamics of a cantilever beam attached to a
moving base", J. Guidance Control Dyn. 10(2) (1987) 139–151; J. C. Simo, L. Vu-Quoc,
"On the dynamics of flexible beams under large overall motions — the plane case: part
II", J. Appl. Mech. 53 (1986) 855–863; thesis section 2.1 (the assumed-mode link).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from flexpkm._validation import check_int, check_nonnegative, check_positive, readonly
from flexpkm.beams import LinkProperties, assumed_mode_matrices, geometric_stiffness, shape_modes
from flexpkm.dynamics.response import time_grid
from flexpkm.errors import ConvergenceError, InputError

Array = NDArray[np.float64]

#: Deflection beyond which a run is called divergent [multiples of the link length].
DIVERGED = 10.0


def hub_angle(t: ArrayLike, omega: float, ramp_time: float) -> tuple[Array, Array, Array]:
    """Hub angle, rate and acceleration of the spin-up manoeuvre.

    Parameters
    ----------
    t : array_like
        Times [s].
    omega : float
        Final spin rate Omega [rad/s].
    ramp_time : float
        Ramp time T [s].

    Returns
    -------
    theta, theta_dot, theta_ddot : arrays like ``t`` [rad, rad/s, rad/s^2]

    References
    ----------
    Kane, Ryan & Banerjee (1987) eq. (80); Simo & Vu-Quoc (1986).
    """
    ta = np.asarray(t, dtype=float)
    W, T = float(omega), float(ramp_time)
    k = 2.0 * math.pi / T
    ramp = ta < T
    th = np.where(ramp, W / T * (ta**2 / 2 + (np.cos(k * ta) - 1) / k**2), W * (ta - T / 2))
    thd = np.where(ramp, W / T * (ta - np.sin(k * ta) / k), W)
    thdd = np.where(ramp, W / T * (1 - np.cos(k * ta)), 0.0)
    return th, thd, thdd


@dataclass(frozen=True)
class SpinupBeam:
    """A uniform cantilever on a spinning hub.

    Parameters
    ----------
    length : float
        L [m].
    EI : float
        Bending stiffness [N m^2].
    EA : float
        Axial stiffness [N] (the foreshortened model is inextensible; kept for references).
    mass_per_length : float
        rho A [kg/m].
    omega : float
        Final spin rate [rad/s].
    ramp_time : float
        Ramp time T [s].
    hub_radius : float
        Distance of the clamp from the spin axis [m].
    n_modes : int
        Clamped–free modes of the expansion.
    stiffening : bool
        Keep the geometric (centrifugal) stiffness of the foreshortening.
    """

    length: float
    EI: float
    EA: float
    mass_per_length: float
    omega: float
    ramp_time: float
    hub_radius: float = 0.0
    n_modes: int = 4
    stiffening: bool = True

    def __post_init__(self) -> None:
        for name in ("length", "EI", "EA", "mass_per_length", "ramp_time"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "omega", check_nonnegative("omega", self.omega))
        object.__setattr__(self, "hub_radius", check_nonnegative("hub_radius", self.hub_radius))
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=20))
        if not isinstance(self.stiffening, bool):
            raise InputError(f"stiffening must be True or False, got {self.stiffening!r}")

    @classmethod
    def from_model(cls, model: Any) -> SpinupBeam:
        """The beam of a ``kind = "link"`` model (:class:`flexpkm.models.link.LinkModel`)."""
        from flexpkm.models.link import LinkModel

        if not isinstance(model, LinkModel):
            raise InputError(f"model must be a LinkModel, got {type(model).__name__}")
        b, m = model.beam, model.motion
        return cls(
            length=b.length,
            EI=b.youngs_modulus * b.second_moment,
            EA=b.youngs_modulus * b.area,
            mass_per_length=b.density * b.area,
            omega=m.omega_rad_s,
            ramp_time=m.ramp_time_s,
            hub_radius=m.hub_radius,
            n_modes=model.n_modes,
            stiffening=model.stiffening,
        )


@dataclass(frozen=True, eq=False)
class SpinupResponse:
    """Tip deflection of the spin-up beam.

    Attributes
    ----------
    t : (n_t,) array
        Times [s].
    tip_deflection : (1, n_t) array
        Transverse tip deflection in the rotating frame [m] (time history, one signal).
    modal : (n_modes, n_t) array
        Modal coordinates [m].
    beam : SpinupBeam
    diverged : bool
        Whether the deflection exceeded ``DIVERGED`` link lengths (the run stops there;
        the rest of ``tip_deflection`` is NaN).
    """

    t: Array
    tip_deflection: Array
    modal: Array
    beam: SpinupBeam
    diverged: bool

    @property
    def max_abs_deflection(self) -> float:
        """Largest |tip deflection| of the run [m] (inf if it diverged)."""
        return math.inf if self.diverged else float(np.max(np.abs(self.tip_deflection)))

    def to_dict(self) -> dict[str, Any]:
        """What ``flexpkm simulate --link --json`` prints."""
        return {"t_s": self.t.tolist(), "tip_deflection_m": self.tip_deflection[0].tolist()}

    def plot(self, ax: Any = None, *, label: str | None = None) -> Any:
        """Tip deflection against time (``plotting.dynamics.plot_spinup``)."""
        from flexpkm.plotting.dynamics import plot_spinup

        return plot_spinup(self, ax, label=label)


def spinup_matrices(beam: SpinupBeam) -> dict[str, Array]:
    """``M, K, G, F`` and the tip values of the clamped–free expansion (Gauss quadrature).

    ``M``, ``K`` and ``F = int m (r_h + x) phi`` from
    :func:`flexpkm.beams.assumed_mode_matrices`; ``G`` weights ``phi_i' phi_j'`` with the
    centrifugal force per unit spin rate squared ``P(x)``
    (:func:`flexpkm.beams.geometric_stiffness`).
    """
    link = LinkProperties(beam.length, beam.EI, beam.mass_per_length)
    modes = shape_modes("fixed-free", link, n_modes=beam.n_modes)
    L, mu, rh = beam.length, beam.mass_per_length, beam.hub_radius
    n_g = max(48, 8 + 2 * math.ceil(float(np.sqrt(modes.omega[-1] / link.omega_scale))))
    amm = assumed_mode_matrices(modes, n_gauss=n_g)

    def centrifugal(x: Array) -> Array:
        out: Array = mu * (rh * (L - x) + 0.5 * (L * L - x * x))
        return out

    G = geometric_stiffness(modes, centrifugal, n_gauss=n_g)
    F = amm.int_m_x_phi + rh * amm.int_m_phi
    return {
        "M": np.array(amm.mass),
        "K": np.array(amm.stiffness),
        "G": np.array(G),
        "F": np.array(F),
        "tip": np.array(amm.right_values[0]),
    }


def simulate_spinup(
    beam: SpinupBeam,
    *,
    t_end: float = 20.0,
    dt: float = 0.01,
    stiffening: bool | None = None,
    rtol: float = 1e-9,
) -> SpinupResponse:
    """Tip deflection of the spin-up beam (rotating frame).

    Parameters
    ----------
    beam : SpinupBeam
    t_end, dt : float
        End time and output step [s].
    stiffening : bool, optional
        Override ``beam.stiffening`` (False: the diverging "linear" model).
    rtol : float
        Relative tolerance of the integration (DOP853).

    Returns
    -------
    SpinupResponse

    References
    ----------
    Kane, Ryan & Banerjee (1987); Simo & Vu-Quoc (1986).
    """
    if not isinstance(beam, SpinupBeam):
        raise InputError(f"beam must be a SpinupBeam, got {type(beam).__name__}")
    if stiffening is not None:
        beam = replace(beam, stiffening=bool(stiffening))
    t_out = time_grid(t_end, dt)
    mat = spinup_matrices(beam)
    M, K, G, F, tip = mat["M"], mat["K"], mat["G"], mat["F"], mat["tip"]
    Minv = np.linalg.inv(M)
    Gs = G if beam.stiffening else np.zeros_like(G)
    n = beam.n_modes
    limit = DIVERGED * beam.length

    def fun(t: float, y: Array) -> Array:
        _, thd, thdd = hub_angle(t, beam.omega, beam.ramp_time)
        q, qd = y[:n], y[n:]
        acc = Minv @ (-(K + float(thd) ** 2 * (Gs - M)) @ q - float(thdd) * F)
        return np.concatenate((qd, acc))

    def blow_up(t: float, y: Array) -> float:
        return float(limit - abs(tip @ y[:n]))

    blow_up.terminal = True  # type: ignore[attr-defined]
    scale = beam.mass_per_length * beam.length**4 * beam.omega / (beam.EI * beam.ramp_time)
    atol = rtol * max(scale, 1e-6 * beam.length)
    sol = solve_ivp(
        fun,
        (0.0, float(t_out[-1])),
        np.zeros(2 * n),
        method="DOP853",
        rtol=rtol,
        atol=atol,
        dense_output=True,
        events=blow_up,
    )
    if sol.status == -1:
        raise ConvergenceError(
            f"spin-up integration failed at t = {sol.t[-1]:.6g} s: {sol.message}"
        )
    diverged = sol.status == 1
    t_stop = float(sol.t[-1])
    modal = np.full((n, t_out.size), np.nan)
    ok = t_out <= t_stop
    modal[:, ok] = sol.sol(t_out[ok])[:n]
    defl = (tip @ modal)[None, :]
    return SpinupResponse(
        t=t_out,
        tip_deflection=readonly(defl),
        modal=readonly(modal),
        beam=beam,
        diverged=bool(diverged),
    )


__all__ = [
    "DIVERGED",
    "SpinupBeam",
    "SpinupResponse",
    "hub_angle",
    "simulate_spinup",
    "spinup_matrices",
]

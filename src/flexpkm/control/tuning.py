"""Closed-form IRC building blocks: feed-through rule, IRC zero, single-mode optimum.

The robust tuning on the sampled loop is :func:`flexpkm.control.tune_robust`.

References
----------
Thesis section 5.4.1 ("the controller gain k and pole p were tuned ... using numerical
optimisation"; "the feed-through term was calculated ... and ensured that the condition
... is satisfied for all possible plants").
Aphale, Fleming, Moheimani, Smart Mater. Struct. 16 (2007) 439 (IRC design).
A. Preumont, *Vibration Control of Active Structures*, 3rd ed., Springer 2011, section 6.3
(root locus of ``(s^2 + z^2)/(s (s^2 + w^2))``: maximum damping ``(w - z)/(2 z)`` at gain
``w sqrt(w/z)``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize as opt
from numpy.typing import ArrayLike

from flexpkm._validation import (
    check_array,
    check_choice,
    check_int,
    check_positive,
    check_real,
    describe,
)
from flexpkm.control.irc import SCHEMES
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "SingleModeOptimum",
    "check_target_modes",
    "choose_feedthrough",
    "feedthrough_limit",
    "irc_zero",
    "single_mode_optimum",
]


def check_target_modes(
    target_modes: Sequence[int], n_modes: int, name: str = "target_modes"
) -> tuple[int, ...]:
    """Check the targeted modes: at least one, 1-based integers in ``1..n_modes``, distinct.

    A repeated mode would be weighted twice in the worst-case attenuation of the tuning and
    reported twice; it is a typo, not a design choice.
    """
    if isinstance(target_modes, (str, bytes)) or not isinstance(target_modes, Sequence):
        raise InputError(f"{name} must be a sequence of mode numbers, got {describe(target_modes)}")
    targets = tuple(check_int(f"{name}[i]", t, lo=1, hi=n_modes) for t in target_modes)
    if not targets:
        raise InputError(f"{name} must name at least one mode")
    dup = sorted({t for t in targets if targets.count(t) > 1})
    if dup:
        raise InputError(
            f"{name} must be distinct modes, got {describe(list(targets))} ({dup[0]} repeated)"
        )
    return targets


def feedthrough_limit(
    family: ModalFamily, scheme: str = "standard-irc", shift_gain: float = 0.0
) -> float:
    """Largest feed-through keeping the zero-pole pattern for every plant: ``-max G_x(0)``.

    ``G_x + delta`` has a zero below the first resonance for every plant iff
    ``delta < -max_i G_x,i(0)`` (thesis eq. 5.4), with ``G_x(0)`` the static gain of the
    scheme's equivalent plant: ``G(0)``, ``K G(0)/(1 + K G(0))`` or ``G(0)/(1 + K G(0))``.

    References
    ----------
    Thesis eq. (5.4); Aphale et al. (2007), section 3.
    """
    check_choice("scheme", scheme, SCHEMES)
    family.require_collocated("feedthrough_limit")
    g0 = family.dc_gain()
    K = check_real("shift_gain", shift_gain, lo=0.0)
    if scheme == "resonance-shifted-irc":
        g0 = K * g0 / (1 + K * g0)
    elif scheme == "modified-irc":
        g0 = g0 / (1 + K * g0)
    return -float(np.max(g0))


def choose_feedthrough(family: ModalFamily, margin: float = 1.2) -> float:
    """``delta = margin * feedthrough_limit(family)`` (``margin > 1`` keeps a safety gap)."""
    m = check_real("margin", margin, lo=1.0, lo_open=True)
    return m * feedthrough_limit(family)


def irc_zero(omega: ArrayLike, residues: ArrayLike, delta: float) -> float:
    """Zero ``z`` of ``G + delta`` below the first mode (undamped plant) [rad/s].

    Solves ``sum_r F_r / (omega_r^2 - z^2) = -delta`` on ``(0, omega_1)`` by bisection.

    Raises
    ------
    InputError
        If ``delta >= -G(0)`` (no zero below the first mode: IRC would be unstable).

    References
    ----------
    Thesis eq. (5.4).
    """
    w = check_array("omega", omega, ndim=1, lo=0.0, lo_open=True)
    f = check_array("residues", residues, shape=(w.shape[0],), lo=0.0, lo_open=True)
    d = check_real("delta", delta)
    g0 = float(np.sum(f / w**2))
    if d >= -g0:
        raise InputError(
            f"delta must be < -G(0) = {-g0:.6g} for a zero below the first mode, got {d:g}"
        )

    def h(x: float) -> float:
        return float(np.sum(f / (w**2 - x**2))) + d

    z: float = opt.brentq(h, 0.0, float(w[0]) * (1 - 1e-12), xtol=1e-12 * float(w[0]))
    return z


@dataclass(frozen=True)
class SingleModeOptimum:
    """Analytic IRC optimum for one mode ``F/(s^2 + w^2)`` with pure integrator (p = 0).

    Attributes
    ----------
    omega, z : float
        Pole and zero of ``G + delta`` [rad/s].
    k : float
        Optimal integrator gain [rad/s]: ``k |delta| = w sqrt(w/z)``.
    zeta_max : float
        Maximum closed-loop damping ``(w - z)/(2 z)`` [-].

    References
    ----------
    Preumont (2011), section 6.3 (same characteristic equation as IRC, see module doc);
    issue 5 acceptance criterion.
    """

    omega: float
    z: float
    k: float
    zeta_max: float

    def to_dict(self) -> dict[str, float]:
        """JSON-ready fields."""
        return {
            "omega_rad_s": self.omega,
            "z_rad_s": self.z,
            "k_rad_s": self.k,
            "zeta_max": self.zeta_max,
        }


def single_mode_optimum(omega: float, residue: float, delta: float) -> SingleModeOptimum:
    """Closed-form IRC optimum for a single undamped mode.

    The closed loop of ``F/(s^2 + w^2) + delta`` with ``-k/s`` is
    ``s (s^2 + w^2) + a (s^2 + z^2) = 0``, ``a = k |delta|``, ``z^2 = w^2 + F/delta``.
    ``zeta_max = (w - z)/(2 z)`` at ``a = w sqrt(w/z)`` is exact (not only for close
    pole-zero spacing) while it is below 1, i.e. for ``z > w/3``; for ``z <= w/3`` the
    pair can be made critically damped and the formula no longer gives the optimum.

    Parameters
    ----------
    omega : float
        Natural frequency [rad/s] (> 0).
    residue : float
        Modal residue F [V/V rad^2/s^2] (> 0).
    delta : float
        Feed-through [V/V], ``< -F/omega^2``.

    Raises
    ------
    InputError
        If ``delta`` gives no zero below the mode, or ``z <= omega/3`` (``|delta|`` too
        close to ``F/omega^2``: the closed form is outside its range).

    References
    ----------
    Preumont (2011), section 6.3; Aphale et al. (2007).
    """
    w = check_positive("omega", omega)
    f = check_positive("residue", residue)
    z = irc_zero([w], [f], delta)
    if 3 * z <= w:
        raise InputError(
            f"delta = {delta:g} puts the zero at z = {z / w:.4g} omega <= omega/3: the "
            "closed-form optimum zeta_max = (omega - z)/(2 z) >= 1 does not apply there "
            f"(use |delta| > {1.125 * f / w**2:.6g}, i.e. z > omega/3)"
        )
    a = w * np.sqrt(w / z)
    return SingleModeOptimum(omega=w, z=z, k=float(a / abs(delta)), zeta_max=(w - z) / (2 * z))

"""Integral resonant control: standard, resonance-shifted and modified schemes.

Sign conventions (all three schemes)
------------------------------------
The plant is the collocated family of :mod:`flexpkm.control.plants` (positive residues).
The disturbance ``d`` enters at the plant input (the PZT actuator), ``y`` is the sensor
voltage, and each scheme is, seen from the plant, a SISO negative-feedback law

    u = -K_fb(s) y + d,      y = G(s) u,

so ``y/d = G / (1 + K_fb G)`` and the physical loop gain is ``K_fb G``.

* Standard IRC (Aphale, Fleming, Moheimani 2007; thesis section 5.2.1, Fig. 5.1): the
  feed-through ``delta`` (< 0 for positive residues) gives ``G_delta = G + delta`` the
  alternating zero-pole pattern (eq. 5.4) and the compensator ``C(s) = -k/(s + p)`` closes
  ``u = -C(s) y_delta`` (negative feedback of a *negative* integrator). Moving the
  feed-through into the controller (Fig. 5.1b, eq. 5.5) gives
  ``K_fb = C/(1 + C delta) = -k / (s + p - k delta)`` acting on ``y`` alone.
* Resonance-shifted IRC (Namavar, Fleming, Aphale 2013; section 5.2.2, Fig. 5.2): an inner
  unity-feedback loop with the constant gain ``K`` in the *feed-forward* path,
  ``u = K (w - y)``, gives ``G_rs = K G / (1 + K G)`` (eq. 5.6: modes shifted to
  ``sqrt(omega_r^2 + K F_r)`` when the coupling is neglected); the standard IRC
  (same k, p, delta) then closes ``w = -K_eq y`` around it: ``K_fb = K (1 + C_eq)``.
* Modified IRC (thesis section 5.2.3, Figs 5.3-5.4): ``K`` moved to the *feedback* path,
  ``u = w - K y``, so ``G_mod = G / (1 + K G)`` (eq. 5.7) and ``K_fb = K + C_eq``.

The extraction of the thesis lost equations (5.4)-(5.7); the forms above are reconstructed
from the cited papers' published block diagrams and from the surviving text ("the natural
frequencies of the equivalent plant ... are increased to sqrt(omega_r^2 + K F_r)"; "for
K > 1 the equivalent transfer function of the proposed IRC scheme is smaller than those
of the resonance-shifted IRC and the standard IRC").

For QFT (section 5.3) the loop of each scheme is ``L = C (G_x + delta)`` with ``G_x`` the
scheme's equivalent plant (``G``, ``G_rs`` or ``G_mod``), as in the thesis ("for the
standard IRC scheme the loop gain is C (G + delta)").

References
----------
Thesis section 5.2, eq. (5.4)-(5.7), Figs 5.1-5.4.
S. S. Aphale, A. J. Fleming, S. O. R. Moheimani, "Integral resonant control of collocated
smart structures", Smart Mater. Struct. 16 (2007) 439-446.
M. Namavar, A. J. Fleming, S. S. Aphale, "Resonance-shifting integral resonant control
scheme for increasing the positioning bandwidth of nanopositioners", ECC 2013.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_real, readonly
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "MAX_PARAMETER",
    "SCHEMES",
    "GainRange",
    "IRCController",
    "closed_loop_matrices",
    "closed_loop_poles",
    "equivalent_plant_modal",
    "gains_text",
    "stable_gain_range",
]

SCHEMES = ("standard-irc", "resonance-shifted-irc", "modified-irc")

#: Largest |k|, |p|, |delta|, |shift_gain| and |coefficient of K_fb(s)| accepted.  Real IRC
#: gains are O(1e3) rad/s and O(0.1) V/V (thesis Table 5.2); at 1e300 the closed-loop
#: matrices overflowed (LinAlgError) and the stable gain range came out NaN; 1e12 leaves
#: nine orders of headroom and keeps K_fb(s) well conditioned for the discretisation.
MAX_PARAMETER = 1.0e12


@dataclass(frozen=True)
class IRCController:
    """One IRC scheme with its parameters.

    Attributes
    ----------
    scheme : {"standard-irc", "resonance-shifted-irc", "modified-irc"}
    k : float
        Integrator gain of ``C(s) = -k/(s + p)`` [rad/s] (> 0).
    p : float
        Integrator pole [rad/s] (>= 0; 0 is the pure integrator of Aphale et al.).
    delta : float
        Feed-through added to the plant [V/V] (< 0 for positive residues).
    shift_gain : float
        Constant gain ``K`` of the resonance-shifted / modified schemes [V/V] (> 0 there;
        must be 0 for the standard scheme).

    References
    ----------
    Thesis eq. (5.4)-(5.7).
    """

    scheme: str
    k: float
    p: float
    delta: float
    shift_gain: float = 0.0

    def __post_init__(self) -> None:
        check_choice("scheme", self.scheme, SCHEMES)
        check_real("k", self.k, lo=0.0)
        check_real("p", self.p, lo=0.0)
        check_real("delta", self.delta)
        check_real("shift_gain", self.shift_gain, lo=0.0)
        if self.scheme == "standard-irc" and self.shift_gain != 0.0:
            raise InputError("shift_gain must be 0 for the standard-irc scheme")
        for name in ("k", "p", "delta", "shift_gain"):
            if abs(getattr(self, name)) > MAX_PARAMETER:
                raise InputError(
                    f"{name} must be within +-{MAX_PARAMETER:g} (no realisable controller is "
                    f"near; the loop matrices would overflow), got {getattr(self, name):g}"
                )
        num, den = self.feedback_tf()
        if not np.all(np.abs(np.concatenate([num, den])) <= MAX_PARAMETER):
            raise InputError(
                f"the controller's coefficients exceed +-{MAX_PARAMETER:g} (p - k delta = "
                f"{self.p_eq:g} with k = {self.k:g}, p = {self.p:g}, delta = {self.delta:g}, "
                f"shift_gain = {self.shift_gain:g}): use gains of a realisable controller"
            )

    def with_(self, **changes: Any) -> IRCController:
        """Copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    @property
    def p_eq(self) -> float:
        """Pole of the equivalent compensator ``-k/(s + p - k delta)`` [rad/s] (eq. 5.5)."""
        return self.p - self.k * self.delta

    @property
    def feedback_gains(self) -> tuple[float, float, float]:
        """``(K, k_int, p_eq)`` of the physical law ``K_fb(s) = K - k_int / (s + p_eq)``.

        Every scheme is this one family of controllers: standard ``K = 0, k_int = k``;
        modified ``k_int = k``; resonance-shifted ``k_int = K k``.  ``delta`` and ``p``
        enter only through ``p_eq = p - k delta``.
        """
        K = self.shift_gain
        k_int = K * self.k if self.scheme == "resonance-shifted-irc" else self.k
        return K, k_int, self.p_eq

    @classmethod
    def from_feedback(
        cls, scheme: str, K: float, k_int: float, p_eq: float, delta: float
    ) -> IRCController:
        """The scheme's ``(k, p, delta, K)`` realising ``K_fb(s) = K - k_int / (s + p_eq)``
        with the given feed-through ``delta`` (``p = p_eq + k delta`` must be >= 0)."""
        check_choice("scheme", scheme, SCHEMES)
        if scheme == "standard-irc":
            k = k_int
            K = 0.0
        elif scheme == "resonance-shifted-irc":
            k = k_int / check_real("K", K, lo=0.0, lo_open=True)
        else:
            k = k_int
        p = p_eq + k * delta
        if p < 0.0:
            if p > -1e-9 * max(p_eq, 1.0):
                p = 0.0
            else:
                raise InputError(
                    f"p = p_eq + k delta = {p:g} < 0: choose |delta| <= p_eq / k = {p_eq / k:g}"
                )
        return cls(scheme, float(k), float(p), float(delta), float(K))

    def compensator_frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``C(i w) = -k / (i w + p)``, shape ``(n_freq,)``."""
        w = check_array("omega", omega, ndim=1)
        return readonly(-self.k / (1j * w + self.p))

    def equivalent_compensator_frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``C_eq = C / (1 + C delta) = -k / (s + p - k delta)`` (thesis eq. 5.5, Fig. 5.1b)."""
        w = check_array("omega", omega, ndim=1)
        return readonly(-self.k / (1j * w + self.p_eq))

    def feedback_frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Physical controller ``K_fb(i w)`` of ``u = -K_fb y + d``, shape ``(n_freq,)``."""
        c_eq = self.equivalent_compensator_frf(omega)
        K = self.shift_gain
        if self.scheme == "standard-irc":
            return c_eq
        if self.scheme == "resonance-shifted-irc":
            return readonly(K * (1.0 + c_eq))
        return readonly(K + c_eq)

    def feedback_tf(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``K_fb(s)`` as polynomial coefficients ``(num, den)`` in descending powers of s."""
        pe, k, K = self.p_eq, self.k, self.shift_gain
        den = np.array([1.0, pe])
        if self.scheme == "standard-irc":
            num = np.array([0.0, -k])
        elif self.scheme == "resonance-shifted-irc":
            num = np.array([K, K * (pe - k)])
        else:
            num = np.array([K, K * pe - k])
        return readonly(num), readonly(den)

    def controller_state_space(self) -> tuple[float, float, float, float]:
        """Scalars ``(Ac, Bc, Cc, Dc)``: ``xc' = Ac xc + Bc y``, ``u = Cc xc + Dc y = -K_fb y``."""
        K = self.shift_gain
        if self.scheme == "standard-irc":
            return -self.p_eq, self.k, 1.0, 0.0
        if self.scheme == "resonance-shifted-irc":
            return -self.p_eq, K * self.k, 1.0, -K
        return -self.p_eq, self.k, 1.0, -K

    def equivalent_plant(self, G: ArrayLike) -> NDArray[np.complex128]:
        """The scheme's equivalent plant from G: ``G``, ``KG/(1+KG)`` or ``G/(1+KG)``.

        Exact (mode coupling included); eq. (5.6)-(5.7) are its uncoupled approximations,
        see :func:`equivalent_plant_modal`.
        """
        g = np.asarray(G, dtype=complex)
        K = self.shift_gain
        if self.scheme == "standard-irc":
            return readonly(g.copy())
        if self.scheme == "resonance-shifted-irc":
            return readonly(K * g / (1.0 + K * g))
        return readonly(g / (1.0 + K * g))

    def qft_plant_frf(self, family: ModalFamily, omega: ArrayLike) -> NDArray[np.complex128]:
        """QFT plant template ``G_x + delta`` of every plant, shape ``(n_plants, n_freq)``."""
        return readonly(self.equivalent_plant(family.frf(omega)) + self.delta)

    def loop_frf(self, family: ModalFamily, omega: ArrayLike) -> NDArray[np.complex128]:
        """QFT loop ``L = C (G_x + delta)``, shape ``(n_plants, n_freq)`` (thesis eq. 5.8)."""
        return readonly(self.compensator_frf(omega)[None, :] * self.qft_plant_frf(family, omega))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready parameters."""
        out: dict[str, Any] = {
            "k_rad_s": self.k,
            "p_rad_s": self.p,
            "delta_v_per_v": self.delta,
        }
        if self.scheme != "standard-irc":
            out["K"] = self.shift_gain
        return out


#: The thesis symbol of each key of :meth:`IRCController.to_dict` (the key carries the unit).
_SYMBOLS = {"k_rad_s": "k", "p_rad_s": "p", "delta_v_per_v": "delta"}


def gains_text(gains: Mapping[str, float]) -> str:
    """A design's gains (:meth:`IRCController.to_dict`) as tables and the report print them,
    by their thesis symbols: ``"k=2000, p=20, delta=-0.2, K=0.2"``.

    References
    ----------
    Thesis Table 5.2 (the same symbols).
    """
    return ", ".join(f"{_SYMBOLS.get(k, k)}={float(v):.4g}" for k, v in gains.items())


def equivalent_plant_modal(
    family: ModalFamily, shift_gain: float, scheme: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Uncoupled-mode approximation of the shifted plant (thesis eq. 5.6 / 5.7).

    Returns ``(omega_shifted, residues)`` of shape ``(n_plants, n_modes)``:
    ``omega_r' = sqrt(omega_r^2 + K F_r)`` and residues ``K F_r`` (resonance-shifted) or
    ``F_r`` (modified).

    References
    ----------
    Thesis eq. (5.6)-(5.7); Namavar et al. (2013).
    """
    check_choice("scheme", scheme, SCHEMES[1:])
    K = check_real("shift_gain", shift_gain, lo=0.0)
    w = np.sqrt(family.omega**2 + K * family.residues)
    f = K * family.residues if scheme == "resonance-shifted-irc" else family.residues.copy()
    return readonly(w), readonly(np.array(f))


def closed_loop_matrices(
    controller: IRCController, family: ModalFamily, i: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Closed-loop state-space of plant ``i``: states ``[plant, controller]``.

    Returns ``A_cl (n, n)``, ``B_d (n, 1)`` (disturbance at the plant input), ``C_out (2, n)``
    and ``D_out (2, 1)``, whose rows give ``y`` and the control voltage ``u_c = -K_fb y``
    (the controller's output, without the disturbance).  A plant feed-through ``D`` closes
    an algebraic loop with the controller's direct term, solved exactly.
    """
    ss = family.state_space(i)
    A, B, C, D = ss.A, ss.B, ss.C, float(ss.D[0, 0])
    ac, bc, cc, dc = controller.controller_state_space()
    n = A.shape[0]
    # u = cc xc + dc y + d,  y = C x + D u  =>  y = e (C x + D cc xc + D d)
    e = 1.0 / (1.0 - D * dc)
    y_x, y_c, y_d = e * C[0], e * D * cc, e * D
    u_x, u_c, u_d = dc * y_x, cc + dc * y_c, 1.0 + dc * y_d
    A_cl = np.zeros((n + 1, n + 1))
    A_cl[:n, :n] = A + np.outer(B[:, 0], u_x)
    A_cl[:n, n] = u_c * B[:, 0]
    A_cl[n, :n] = bc * y_x
    A_cl[n, n] = ac + bc * y_c
    B_d = np.zeros((n + 1, 1))
    B_d[:n, 0] = u_d * B[:, 0]
    B_d[n, 0] = bc * y_d
    C_out = np.zeros((2, n + 1))
    C_out[0, :n] = y_x
    C_out[0, n] = y_c
    C_out[1, :n] = dc * y_x
    C_out[1, n] = cc + dc * y_c
    D_out = np.array([[y_d], [dc * y_d]])
    return A_cl, B_d, C_out, D_out


def closed_loop_poles(controller: IRCController, family: ModalFamily) -> NDArray[np.complex128]:
    """Closed-loop poles of every plant, shape ``(n_plants, 2 n_modes + 1)`` [rad/s]."""
    out = np.array(
        [
            np.sort_complex(np.linalg.eigvals(closed_loop_matrices(controller, family, i)[0]))
            for i in range(family.n_plants)
        ]
    )
    return readonly(out)


def _max_real(A: NDArray[np.float64]) -> float:
    return float(np.max(np.linalg.eigvals(A).real))


@dataclass(frozen=True)
class GainRange:
    """Stable range of one controller gain over a plant family.

    Attributes
    ----------
    gain : str
        ``"k"`` or ``"shift_gain"``.
    lo, hi : float
        The family's stable interval ``(lo, hi)`` containing the reference gain
        (``hi = inf`` if never unstable); NaN when empty.
    per_plant : ndarray, shape (n_plants, 2)
        Each plant's stable interval containing the reference gain.
    crossing_omega : float
        Frequency [rad/s] at which the pole crosses the imaginary axis at ``hi``.
    reference : float
        The gain the interval was chosen around.
    reference_stable : bool
        Whether the reference gain is stable for every plant.

    References
    ----------
    Thesis section 5.4.1 ("the range of the compensator gain to achieve stability ...
    from the root-locus").
    """

    gain: str
    lo: float
    hi: float
    per_plant: NDArray[np.float64]
    crossing_omega: float
    reference: float
    reference_stable: bool

    def contains(self, value: float) -> bool:
        """True if ``lo < value < hi``."""
        return bool(self.lo < value < self.hi)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary; an infinite end is ``None`` (with a note), never ``"inf"``."""
        ends = [None if not np.isfinite(v) else float(v) for v in (self.lo, self.hi)]
        out: dict[str, Any] = {
            "gain": self.gain,
            "range": ends,
            "crossing_freq_hz": None
            if not np.isfinite(self.crossing_omega)
            else self.crossing_omega / (2 * np.pi),
            "reference": self.reference,
            "reference_stable": self.reference_stable,
        }
        if np.isinf(self.hi):
            out["note"] = (
                "range upper end null: stable for every larger gain searched (no "
                "imaginary-axis crossing up to g_max)"
            )
        elif np.isnan(self.hi):
            out["note"] = "range null: no stable interval"
        return out


def _plant_intervals(
    controller: IRCController, family: ModalFamily, i: int, gain: str, g_max: float
) -> list[tuple[float, float]]:
    """Stable intervals of ``gain`` >= 0 for plant ``i`` (exact crossing points).

    ``A_cl(g) = A0 + g A1`` is affine in the gain.  A pole on the imaginary axis means
    eigenvalues ``lambda`` and ``-lambda`` (or a zero eigenvalue), i.e. a singular
    Kronecker sum ``A (+) A = A x I + I x A``; its singular gains are the generalised
    eigenvalues of the pencil ``(A0 (+) A0, -(A1 (+) A1))``.  They are the only points
    where stability can change; the intervals between them are classified by their
    midpoints.  Crossings above ``g_max`` are ignored (the interval is then open to inf:
    "stable up to at least g_max").
    """
    if float(family.feedthrough[i]) != 0.0 and gain == "shift_gain":
        raise InputError(
            "the exact gain range in shift_gain needs a plant without feed-through (the "
            "closed loop is not affine in K then)"
        )
    A0 = closed_loop_matrices(controller.with_(**{gain: 0.0}), family, i)[0]
    A1 = closed_loop_matrices(controller.with_(**{gain: 1.0}), family, i)[0] - A0
    n = A0.shape[0]
    eye = np.eye(n)
    S0 = np.kron(A0, eye) + np.kron(eye, A0)
    S1 = np.kron(A1, eye) + np.kron(eye, A1)
    with np.errstate(all="ignore"):
        ev = sla.eigvals(S0, -S1)
    ok = np.isfinite(ev) & (np.abs(ev.imag) <= 1e-7 * np.maximum(1.0, np.abs(ev))) & (ev.real > 0)
    cands = np.unique(ev[ok].real)
    cands = cands[cands <= g_max]
    pts = [0.0, *cands.tolist()]
    out: list[tuple[float, float]] = []
    for a, b in zip(pts, [*pts[1:], np.inf], strict=True):
        # last interval: no crossing between a and g_max, so any point there is representative
        last = 0.5 * (a + g_max) if a < g_max else 1.5 * a
        mid = 0.5 * (a + b) if np.isfinite(b) else last
        if _max_real(A0 + mid * A1) < 0.0:
            if out and out[-1][1] == a:
                out[-1] = (out[-1][0], b)
            else:
                out.append((a, b))
    return out


def _crossing(controller: IRCController, family: ModalFamily, gain: str, g: float) -> float:
    best, w = np.inf, np.nan
    for i in range(family.n_plants):
        ev = np.linalg.eigvals(closed_loop_matrices(controller.with_(**{gain: g}), family, i)[0])
        j = int(np.argmax(ev.real))
        if abs(ev[j].real) < best:
            best, w = abs(ev[j].real), abs(ev[j].imag)
    return float(w)


def stable_gain_range(
    controller: IRCController,
    family: ModalFamily,
    gain: str | None = None,
    *,
    reference: float | None = None,
    g_max: float | None = None,
) -> GainRange:
    """Stable interval of one gain (``k`` or ``shift_gain``) over every plant of a family.

    Parameters
    ----------
    controller : IRCController
        The design; the other parameters stay fixed.
    family : ModalFamily
    gain : {"k", "shift_gain"}, optional
        Default ``"k"`` for the standard scheme, ``"shift_gain"`` otherwise.
    reference : float, optional
        The interval containing this gain is returned (default: the controller's value,
        or the first interval starting at 0 if that is unstable).
    g_max : float, optional
        Largest gain searched (default ``1e6 * max(reference, 1)``); ``hi = inf`` means
        stable at least up to ``g_max``.

    Returns
    -------
    GainRange
        Endpoints are the exact gains at which a closed-loop pole crosses the imaginary
        axis (see :func:`_plant_intervals`).

    References
    ----------
    Thesis section 5.4.1 (root locus); Kronecker-sum test for imaginary-axis eigenvalues:
    A. J. Laub, *Matrix Analysis for Scientists and Engineers*, SIAM 2005, ch. 13.
    """
    family.require_collocated("stable_gain_range")
    if gain is None:
        gain = "k" if controller.scheme == "standard-irc" else "shift_gain"
    check_choice("gain", gain, ("k", "shift_gain"))
    if gain == "shift_gain" and controller.scheme == "standard-irc":
        raise InputError("gain='shift_gain' needs the resonance-shifted or modified scheme")
    ref = float(getattr(controller, gain)) if reference is None else float(reference)
    cap = 1e6 * max(ref, 1.0) if g_max is None else check_real("g_max", g_max, lo=0.0)
    per: list[list[tuple[float, float]]] = [
        _plant_intervals(controller, family, i, gain, cap) for i in range(family.n_plants)
    ]
    common = per[0]
    for ivs in per[1:]:
        common = [
            (max(a, c), min(b, d)) for a, b in common for c, d in ivs if max(a, c) < min(b, d)
        ]
    chosen = [iv for iv in common if iv[0] < ref < iv[1]]
    ref_ok = bool(chosen)
    if not chosen:
        chosen = common[:1]
    lo, hi = chosen[0] if chosen else (np.nan, np.nan)
    pp = np.full((family.n_plants, 2), np.nan)
    target = ref if ref_ok else (lo + min(hi, lo + 1.0)) / 2 if chosen else np.nan
    for i, ivs in enumerate(per):
        for a, b in ivs:
            if a <= target <= b:
                pp[i] = (a, b)
    cross = _crossing(controller, family, gain, hi) if np.isfinite(hi) else np.nan
    return GainRange(
        gain=gain,
        lo=float(lo),
        hi=float(hi),
        per_plant=readonly(pp),
        crossing_omega=cross,
        reference=ref,
        reference_stable=ref_ok,
    )

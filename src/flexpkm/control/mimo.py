"""All three PZT pairs at once, and a non-collocated output (thesis section 6.2).

* :class:`MimoSet` -- the smart link with the selected pairs as a MIMO plant (actuators ->
  sensors, plus the tip displacement) for every tip mass in a range and damping in a box,
  with the static correction of the truncated modes.
* :class:`MimoIRC` -- a MIMO IRC law ``u = -sum_m w_m w_m^T K_fb,m(s) y + d``: channel ``m``
  has the SISO law ``K_fb,m = K_m - k_m/(s + p_m)`` and the spatial filter ``w_m`` (unit
  vectors: decentralised; modal directions: centralised).
* :func:`mimo_dc_stability` -- its continuous-time stability over the WHOLE set,
  guaranteed by the MIMO negative-imaginary DC condition; :func:`evaluate_mimo` -- its
  sampled loop (exact ZOH of the MIMO plant with one Bessel filter per sensor, one delay)
  over vertices and random members: eigenvalues and the attenuation of every mode at
  sensor 1 and at the tip for the thesis's disturbance on actuator 1.
* :func:`noncollocated_study` -- actuator 1 to the tip (platform) displacement: the residue
  signs, the non-minimum-phase zeros over the set, and why a feedback of that signal
  cannot be made stable for the whole set while a collocated loop can.

MIMO continuous-time robust stability (proof behind :func:`mimo_dc_stability`)
-----------------------------------------------------------------------------
Identical truly collocated pairs give ``C_modal = kappa B_modal^T`` (``kappa = g C_s/C_a``),
so every member ``G(s) = kappa B^T (s^2 + 2 Z W s + W^2)^{-1} B + D`` is symmetric and
negative imaginary; the direct terms ``K_d = sum_m K_m w_m w_m^T >= 0`` stiffen it
(``G_K = G (I + K_d G)^{-1}`` stays stable and NI) and ``H(s) = sum_m k_m/(s + p_m) w_m
w_m^T`` is strictly NI.  By the MIMO NI theorem (Lanzon & Petersen 2008) the loop is
stable iff ``lambda_max(G_K(0) H(0)) < 1``.  With the static correction ``G(0)`` is the
link's exact static gain matrix, the same for every tip mass, and DIAGONAL: a pair's
actuator moment acts on its own span only (statically determinate cantilever), so it
produces no static slope difference over another pair's span.  The condition is therefore
one number for the whole continuum of tip masses (and decentralised channels decouple:
``lambda = max_j lambda_j``).

References
----------
Thesis section 6.2 (future work: pairs 2 and 3, the TCP output, non-minimum phase).
A. Lanzon, I. R. Petersen, IEEE Trans. Autom. Control 53 (2008) 1042-1046.
A. Preumont, *Vibration Control of Active Structures*, 3rd ed., Springer 2011, ch. 7
(collocated vs non-collocated control, alternating poles and zeros).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.signal as sig
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_real, describe, readonly
from flexpkm.control.discrete import bessel_filter
from flexpkm.control.robust import RobustDesign
from flexpkm.control.sampled import BAND_RATIO, SampledLoop
from flexpkm.control.sets import DCGainBound, PlantSet
from flexpkm.errors import InputError
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.systems import ModalFamily, ModalSystem

__all__ = [
    "MimoEvaluation",
    "MimoIRC",
    "MimoSet",
    "MimoStudy",
    "NonCollocatedStudy",
    "ProjectedSet",
    "evaluate_mimo",
    "mimo_dc_stability",
    "mimo_study",
    "noncollocated_study",
]


@dataclass(frozen=True)
class MimoSet:
    """The smart link as a MIMO plant over a tip-mass range and a damping box.

    A member at tip-mass scale ``s`` and damping ``zeta (n_modes,)`` is the
    :class:`flexpkm.systems.ModalSystem` from the selected pairs' actuators to their
    sensors followed by the tip displacement (last output), with the static correction
    (exact static gains, :func:`flexpkm.piezo.static_gains`,
    :func:`flexpkm.piezo.static_tip_deflection`).

    Attributes
    ----------
    model : SmartLinkModel
    pairs : tuple of int
        1-based pairs (actuator j drives, sensor j measures).
    scale_range : tuple of float
    zeta_range : tuple of float
        One range for every mode's damping.
    n_modes : int
    """

    model: SmartLinkModel
    pairs: tuple[int, ...] = (1, 2, 3)
    scale_range: tuple[float, float] = (1.0, 4.0)
    zeta_range: tuple[float, float] = (0.005, 0.02)
    n_modes: int = 3
    _cache: dict[float, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.model, SmartLinkModel):
            raise InputError(f"model must be a SmartLinkModel, got {type(self.model).__name__}")
        if self.model.base.condition != "fixed":
            raise InputError(
                "a MIMO smart-link set needs a clamped base (base.condition = 'fixed')"
            )
        if not self.pairs or len(set(self.pairs)) != len(self.pairs):
            raise InputError(f"pairs must be distinct pair numbers, got {describe(self.pairs)}")
        for p in self.pairs:
            check_int("pairs[i]", p, lo=1, hi=len(self.model.pzt))
        lo, hi = (check_real("scale_range", v, lo=0.0) for v in self.scale_range)
        if hi < lo:
            raise InputError(f"scale_range must be (lo, hi), got {describe(self.scale_range)}")
        zl, zh = (check_real("zeta_range", v, lo=0.0, lo_open=True, hi=1.0, hi_open=True)
                  for v in self.zeta_range)  # fmt: skip
        if zh < zl:
            raise InputError(f"zeta_range must be (lo, hi), got {describe(self.zeta_range)}")
        check_int("n_modes", self.n_modes, lo=1, hi=40)

    @property
    def n_pairs(self) -> int:
        """Number of pairs (inputs; the outputs are these sensors plus the tip)."""
        return len(self.pairs)

    def _link(self, scale: float) -> Any:
        key = float(scale)
        if key not in self._cache:
            from flexpkm.piezo import build_smartlink, static_tip_deflection

            lk = build_smartlink(
                self.model, tip_mass_scale=key, n_modes=self.n_modes, static_correction=True
            )
            self._cache[key] = (lk, static_tip_deflection(lk.modes.beam, lk.actuator_spans,
                                                          lk.actuator_coefficients))  # fmt: skip
        return self._cache[key]

    def member(self, scale: float, zeta: ArrayLike) -> ModalSystem:
        """The member at tip-mass ``scale`` with damping ``zeta (n_modes,)``."""
        lo, hi = self.scale_range
        s = check_real("scale", scale, lo=lo * (1 - 1e-12), hi=hi * (1 + 1e-12))
        z = check_array("zeta", zeta, shape=(self.n_modes,))
        lk, w_tip = self._link(s)
        j = [p - 1 for p in self.pairs]
        sysm = lk.system
        phi_tip = lk.mode_shapes(np.array([lk.beam_length]))[0]
        b = sysm.B_modal[:, j]
        c = np.vstack([sysm.C_modal[j], phi_tip[None, :]])
        d_tip = w_tip[j] - phi_tip @ (b / sysm.omega[:, None] ** 2)
        d = np.vstack([sysm.D[np.ix_(j, j)], d_tip[None, :]])
        return ModalSystem(sysm.omega, z, b, c, D=d, name=f"smart link x{s:g}")

    def vertices(self) -> list[tuple[float, ModalSystem]]:
        """Both tip-mass ends with every mode's damping at its minimum or maximum."""
        out = []
        for s in sorted({*self.scale_range}):
            for z in self.zeta_range:
                out.append((s, self.member(s, np.full(self.n_modes, z))))
        return out

    def sample(self, n: int, *, seed: int = 0) -> list[tuple[float, ModalSystem]]:
        """``n`` members with uniform tip mass and per-mode damping."""
        k = check_int("n", n, lo=0, hi=10_000)
        rng = np.random.default_rng(check_int("seed", seed, lo=0))
        lo, hi = self.scale_range
        zl, zh = self.zeta_range
        return [
            (float(s), self.member(float(s), zl + (zh - zl) * rng.random(self.n_modes)))
            for s in lo + (hi - lo) * rng.random(k)
        ]

    def static_gain(self) -> NDArray[np.float64]:
        """The exact static gain matrix between the pairs (diagonal: disjoint spans)."""
        lk, _ = self._link(self.scale_range[0])
        j = [p - 1 for p in self.pairs]
        return readonly(np.array(lk.static_gain[np.ix_(j, j)]))


class ProjectedSet(PlantSet):
    """The SISO channel ``w^T G(s) w`` of a :class:`MimoSet` for a unit direction ``w``:
    the plant one centralised (modal) IRC channel sees.

    ``w^T G w = kappa sum_r (w . b_r)^2 / (s^2 + ...) + w^T D w`` is collocated for every
    ``w``; its static gain ``w^T G_static w`` is the same for every tip mass (module
    docstring), which :meth:`dc_gain_bound` returns exactly.
    """

    def __init__(self, mset: MimoSet, direction: ArrayLike, name: str = "") -> None:
        w = check_array("direction", direction, shape=(mset.n_pairs,))
        if abs(float(np.linalg.norm(w)) - 1.0) > 1e-9:
            raise InputError("direction must be a unit vector")
        self.mset, self.w = mset, w
        self.name = name or f"channel {np.round(w, 3).tolist()} of {mset.pairs}"

    @property
    def n_modes(self) -> int:
        """Modes of each member."""
        return self.mset.n_modes

    def _family(self, items: Sequence[tuple[float, ModalSystem]]) -> ModalFamily:
        p = self.mset.n_pairs
        res = np.array(
            [np.einsum("i,ijr,j->r", self.w, m.residues[:p, :p], self.w) for _, m in items]
        )
        d = np.array([float(self.w @ m.D[:p, :p] @ self.w) for _, m in items])
        return ModalFamily(
            np.array([m.omega for _, m in items]),
            res,
            np.array([m.zeta for _, m in items]),
            feedthrough=d,
            parameter=[s for s, _ in items],
            parameter_name="tip_mass_scale",
            name=self.name,
        )

    def _nominal_item(self) -> tuple[float, ModalSystem]:
        s = self.mset.scale_range[0]
        return s, self.mset.member(s, np.full(self.n_modes, float(np.mean(self.mset.zeta_range))))

    def nominal(self) -> ModalFamily:
        """The lightest tip mass with the mid damping."""
        return self._family([self._nominal_item()])

    def vertices(self) -> ModalFamily:
        """Nominal plus the MIMO set's vertices."""
        return self._family([self._nominal_item(), *self.mset.vertices()])

    def sample(self, n: int, *, seed: int = 0) -> ModalFamily:
        """Nominal plus ``n`` random members."""
        return self._family([self._nominal_item(), *self.mset.sample(n, seed=seed)])

    def design_template(self) -> ModalFamily:
        """Nominal plus 7 tip masses with the damping at both ends."""
        items = [self._nominal_item()]
        for sc in np.linspace(*self.mset.scale_range, 7):
            for z in self.mset.zeta_range:
                items.append((float(sc), self.mset.member(float(sc), np.full(self.n_modes, z))))
        return self._family(items)

    def dc_gain_bound(self) -> DCGainBound:
        """``w^T G_static w``, exact for every member (static correction)."""
        return DCGainBound(
            float(self.w @ self.mset.static_gain() @ self.w),
            True,
            "exact: w^T G_static w with the tip-mass independent static gain matrix",
        )

    def reference_members(self) -> tuple[tuple[str, ...], ModalFamily]:
        """Both tip-mass ends with the mid damping."""
        z = np.full(self.n_modes, float(np.mean(self.mset.zeta_range)))
        ends = sorted({*self.mset.scale_range})
        return tuple(f"{v:g}x" for v in ends), self._family(
            [(v, self.mset.member(v, z)) for v in ends]
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "type": "projected MIMO channel",
            "name": self.name,
            "direction": self.w.tolist(),
            "pairs": list(self.mset.pairs),
            "tip_mass_scale_range": list(self.mset.scale_range),
            "zeta_range": list(self.mset.zeta_range),
            "n_modes": self.n_modes,
        }


@dataclass(frozen=True)
class MimoIRC:
    """MIMO IRC ``u = -sum_m w_m w_m^T (K_m - k_m/(s + p_m)) y + d`` on the pairs' sensors.

    Attributes
    ----------
    directions : ndarray, shape (n_channels, n_pairs)
        Unit spatial filters ``w_m`` (rows).
    K, k, p : ndarray, shape (n_channels,)
        Each channel's direct gain [V/V], integrator gain [rad/s] and pole ``p_eq`` [rad/s].
    label : str
    """

    directions: NDArray[np.float64]
    K: NDArray[np.float64]
    k: NDArray[np.float64]
    p: NDArray[np.float64]
    label: str = ""

    def __post_init__(self) -> None:
        w = check_array("directions", self.directions, ndim=2)
        m = w.shape[0]
        nrm = np.linalg.norm(w, axis=1)
        if np.any(np.abs(nrm - 1.0) > 1e-9):
            raise InputError("directions must be unit vectors (rows)")
        for name in ("K", "k", "p"):
            check_array(name, getattr(self, name), shape=(m,), lo=0.0)
        if np.any(np.asarray(self.p) <= 0):
            raise InputError("p must be > 0 for every channel")
        object.__setattr__(self, "directions", w)
        object.__setattr__(self, "K", check_array("K", self.K, shape=(m,), lo=0.0))
        object.__setattr__(self, "k", check_array("k", self.k, shape=(m,), lo=0.0))
        object.__setattr__(self, "p", check_array("p", self.p, shape=(m,), lo=0.0, lo_open=True))

    @classmethod
    def decentralised(cls, designs: Sequence[RobustDesign], n_pairs: int) -> MimoIRC:
        """One SISO design per pair (``designs[j]`` on pair ``j + 1``), side by side."""
        if len(designs) != n_pairs:
            raise InputError(
                f"designs must hold one design per pair ({n_pairs}), got {len(designs)}"
            )
        g = [d.controller.feedback_gains for d in designs]
        return cls(
            np.eye(n_pairs),
            np.array([v[0] for v in g]),
            np.array([v[1] for v in g]),
            np.array([v[2] for v in g]),
            label="decentralised IRC",
        )

    @classmethod
    def modal(
        cls,
        directions: ArrayLike,
        designs: Sequence[RobustDesign],
        plant_set: MimoSet,
        lambda_max: float,
    ) -> MimoIRC:
        """Centralised modal IRC: channel ``m`` with the law of ``designs[m]`` (tuned on the
        channel ``w_m^T G w_m``, :class:`ProjectedSet`) along ``directions[m]``; all
        integrator gains scaled down together if the channels' coupling would break the
        MIMO DC condition ``lambda <= lambda_max``."""
        w = check_array("directions", directions, ndim=2)
        g = [d.controller.feedback_gains for d in designs]
        c = cls(
            w,
            np.array([v[0] for v in g]),
            np.array([v[1] for v in g]),
            np.array([v[2] for v in g]),
            label="centralised modal IRC",
        )
        lam, _ = mimo_dc_stability(c, plant_set)
        if lam > lambda_max:
            c = cls(w, c.K, c.k * lambda_max / lam, c.p, label=c.label)
        return c

    def feedback_frf(self, s: NDArray[Any]) -> NDArray[np.complex128]:
        """``K(s)``, shape ``(n_freq, n_pairs, n_pairs)`` at complex ``s (n_freq,)``."""
        kf = self.K[None, :] - self.k[None, :] / (s[:, None] + self.p[None, :])
        out: NDArray[np.complex128] = np.einsum(
            "fm,mi,mj->fij", kf, self.directions, self.directions
        )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "label": self.label,
            "law": "u = -sum_m w_m w_m^T (K_m - k_m/(s + p_m)) y + d",
            "directions": self.directions.tolist(),
            "K": self.K.tolist(),
            "k_rad_s": self.k.tolist(),
            "p_eq_rad_s": self.p.tolist(),
        }


def mimo_dc_stability(controller: MimoIRC, plant_set: MimoSet) -> tuple[float, bool]:
    """``(lambda, guaranteed)``: the MIMO DC loop gain over the WHOLE set and whether it is
    below 1 (necessary and sufficient, see the module docstring).

    References
    ----------
    Lanzon & Petersen (2008); module docstring.
    """
    g = plant_set.static_gain()
    w = controller.directions
    kd = np.einsum("m,mi,mj->ij", controller.K, w, w)
    h0 = np.einsum("m,mi,mj->ij", controller.k / controller.p, w, w)
    gk = g @ np.linalg.inv(np.eye(g.shape[0]) + kd @ g)
    lam = float(np.max(np.real(np.linalg.eigvals(gk @ h0))))
    return lam, bool(lam < 1.0)


def _continuous_matrices(sysm: ModalSystem, c: MimoIRC) -> NDArray[np.float64]:
    """Continuous closed-loop state matrix (plant states ``[eta, eta']``, one controller
    state per channel)."""
    ss = sysm.to_state_space()
    p = c.directions.shape[1]
    A, B, C, D = ss.A, ss.B, ss.C[:p], ss.D[:p]
    w = c.directions
    kd = np.einsum("m,mi,mj->ij", c.K, w, w)
    # xc' = -p xc + W y ; u = -Kd y + W^T k xc + d ; y = C x + D u
    wk = w.T * c.k[None, :]
    e = np.linalg.inv(np.eye(p) + D @ kd)
    y_x, y_c = e @ C, e @ D @ wk
    u_x, u_c = -kd @ y_x, wk - kd @ y_c
    n, m = A.shape[0], w.shape[0]
    Acl = np.zeros((n + m, n + m))
    Acl[:n, :n] = A + B @ u_x
    Acl[:n, n:] = B @ u_c
    Acl[n:, :n] = w @ y_x
    Acl[n:, n:] = -np.diag(c.p) + w @ y_c
    return Acl


def _sampled_plant(sysm: ModalSystem, loop: SampledLoop) -> tuple[NDArray[Any], ...]:
    """ZOH of the MIMO plant with one Bessel filter per sensor: ``(Ad, Bd, Cm, Cy, Dm, Dy)``,
    ``Cm`` the filtered sensors, ``Cy`` all outputs (sensors and tip)."""
    ss = sysm.to_state_space()
    p = sysm.n_in
    A, B, C, D = ss.A, ss.B, ss.C, ss.D
    n = A.shape[0]
    if loop.aa_cutoff_hz is not None:
        bf, af = bessel_filter(loop.aa_order, loop.aa_cutoff_hz)
        Af, Bf, Cf, Df = (np.atleast_2d(x) for x in sig.tf2ss(bf, af))
        nf = Af.shape[0]
        Ac = np.zeros((n + p * nf, n + p * nf))
        Bc = np.zeros((n + p * nf, p))
        Cm = np.zeros((p, n + p * nf))
        Ac[:n, :n] = A
        Bc[:n] = B
        for i in range(p):
            sl = slice(n + i * nf, n + (i + 1) * nf)
            Ac[sl, :n] = Bf @ C[i : i + 1]
            Ac[sl, sl] = Af
            Bc[sl] = Bf @ D[i : i + 1]
            Cm[i, sl] = Cf[0]
            Cm[i, :n] = Df[0, 0] * C[i]
        Dm = Df[0, 0] * D[:p]
    else:
        Ac, Bc, Cm, Dm = A, B, C[:p], D[:p]
    Cy = np.hstack([C, np.zeros((C.shape[0], Ac.shape[0] - n))])
    Ad, Bd, *_ = sig.cont2discrete((Ac, Bc, Cm, np.zeros((p, p))), loop.T, method="zoh")
    return np.asarray(Ad), np.asarray(Bd), Cm, Cy, Dm, D


def _discrete_channels(c: MimoIRC, loop: SampledLoop) -> tuple[NDArray[Any], ...]:
    """Per channel ``C_m(z) = (b0 + b1 z^-1)/(1 + a1 z^-1)`` of ``-K_fb,m`` (Tustin
    prewarped at the channel's corner, as :func:`flexpkm.control.discretise`)."""
    from flexpkm.control.robust import _ctrl_coefficients

    return _ctrl_coefficients("prewarp", loop.fs_hz, c.K, c.k, c.p)


def _sampled_matrices(sysm: ModalSystem, c: MimoIRC, loop: SampledLoop) -> NDArray[np.float64]:
    """Discrete closed-loop state matrix of the MIMO sampled loop (``delay_samples >= 1``)."""
    Ad, Bd, Cm, _, Dm, _ = _sampled_plant(sysm, loop)
    b0, b1, a1 = _discrete_channels(c, loop)
    w = c.directions
    nd = loop.delay_samples
    if nd < 1:
        raise InputError("the MIMO sampled loop needs delay_samples >= 1")
    nx, p, m = Ad.shape[0], w.shape[1], w.shape[0]
    n = nx + m + nd * p
    A = np.zeros((n, n))
    # channel m: xc+ = -a1 xc + w^T y_m ; v_m = (b1 - a1 b0) xc + b0 w^T y_m ; u = W^T v
    last = slice(nx + m + (nd - 1) * p, nx + m + nd * p)
    A[:nx, :nx] = Ad
    A[:nx, last] = Bd
    ym_x, ym_last = Cm, Dm  # y_m = Cm x + Dm u_applied
    A[nx : nx + m, :nx] = w @ ym_x
    A[nx : nx + m, nx : nx + m] = -np.diag(a1)
    A[nx : nx + m, last] = w @ ym_last
    cc = b1 - a1 * b0
    r0 = slice(nx + m, nx + m + p)
    A[r0, nx : nx + m] = w.T * cc[None, :]
    A[r0, :nx] = w.T @ (b0[:, None] * (w @ ym_x))
    A[r0, last] += w.T @ (b0[:, None] * (w @ ym_last))
    for j in range(1, nd):
        A[nx + m + j * p : nx + m + (j + 1) * p, nx + m + (j - 1) * p : nx + m + j * p] = np.eye(p)
    return A


def _sampled_response(
    sysm: ModalSystem, c: MimoIRC | None, loop: SampledLoop, omega: NDArray[Any]
) -> NDArray[np.complex128]:
    """Sampled ``y/d`` of every output for the disturbance on actuator 1, ``(n_out, n_freq)``
    (``c = None``: open loop)."""
    Ad, Bd, Cm, Cy, Dm, Dy = _sampled_plant(sysm, loop)
    z = np.exp(1j * omega * loop.T)
    n = Ad.shape[0]
    res = np.linalg.solve(
        z[:, None, None] * np.eye(n)[None] - Ad[None], np.broadcast_to(Bd, (z.size, *Bd.shape))
    )
    pm = np.einsum("oi,fij->foj", Cm, res) + Dm[None]
    py = np.einsum("oi,fij->foj", Cy, res) + Dy[None]
    p = sysm.n_in
    e1 = np.zeros(p)
    e1[0] = 1.0
    if c is None:
        u = np.broadcast_to(e1, (z.size, p))
    else:
        b0, b1, a1 = _discrete_channels(c, loop)
        zi = 1.0 / z
        cm = (b0[None, :] + b1[None, :] * zi[:, None]) / (1.0 + a1[None, :] * zi[:, None])
        kz = (
            np.einsum("fm,mi,mj->fij", cm, c.directions, c.directions)
            * zi[:, None, None] ** loop.delay_samples
        )
        # u = e1 d + Kz y_m, y_m = Pm u
        M = np.eye(p)[None] - kz @ pm
        u = np.linalg.solve(M, np.broadcast_to(e1, (z.size, p))[..., None])[..., 0]
    out: NDArray[np.complex128] = np.einsum("foj,fj->of", py, u)
    return out


@dataclass(frozen=True)
class MimoEvaluation:
    """A MIMO IRC judged over a :class:`MimoSet`.

    Attributes
    ----------
    controller : MimoIRC
    dc_loop_gain : float
    continuous_guaranteed : bool
        The MIMO DC condition over the whole set.
    continuous_max_real : float
        Largest closed-loop pole real part over the members (a check) [rad/s].
    sampled_max_radius : float
        Largest sampled closed-loop eigenvalue modulus over the members.
    attenuation_db : ndarray, shape (n_members, n_outputs, n_modes)
        Sampled attenuation of each mode at each output (sensors, tip) for the disturbance
        on actuator 1 [dB] (peaks on a dense grid of each band).
    output_labels : tuple of str
    scales : ndarray, shape (n_members,)
    """

    controller: MimoIRC
    dc_loop_gain: float
    continuous_guaranteed: bool
    continuous_max_real: float
    sampled_max_radius: float
    attenuation_db: NDArray[np.float64]
    output_labels: tuple[str, ...]
    scales: NDArray[np.float64]

    @property
    def sampled_stable(self) -> bool:
        """Every member's sampled loop stable."""
        return bool(self.sampled_max_radius < 1.0)

    def worst(self) -> NDArray[np.float64]:
        """Worst case over the members, ``(n_outputs, n_modes)`` [dB]."""
        return readonly(np.min(self.attenuation_db, axis=0))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        w = self.worst()
        return {
            "controller": self.controller.to_dict(),
            "continuous": {
                "guaranteed": self.continuous_guaranteed,
                "dc_loop_gain": self.dc_loop_gain,
                "condition": "lambda_max(G_K(0) H(0)) < 1 with the exact, tip-mass independent "
                "static gain matrix (MIMO negative-imaginary theorem)",
                "members_max_pole_real_part_rad_s": self.continuous_max_real,
            },
            "sampled": {
                "stable_for_members": self.sampled_stable,
                "max_spectral_radius": self.sampled_max_radius,
                "n_members": int(self.scales.size),
            },
            "worst_case_attenuation_db": {
                lab: {f"mode{r + 1}": float(w[i, r]) for r in range(w.shape[1])}
                for i, lab in enumerate(self.output_labels)
            },
        }


def _band_peak(h: NDArray[Any], w: NDArray[Any], centre: float) -> float:
    sel = (w >= centre / BAND_RATIO) & (w <= centre * BAND_RATIO)
    return float(np.max(np.abs(h[..., sel])))


def evaluate_mimo(
    controller: MimoIRC,
    plant_set: MimoSet,
    *,
    loop: SampledLoop | None = None,
    n_random: int = 24,
    seed: int = 0,
    n_freq: int = 1500,
) -> MimoEvaluation:
    """Judge a MIMO IRC on the vertices and ``n_random`` random members of ``plant_set``.

    Stability: continuous closed-loop poles (and the guaranteed DC condition) and the
    sampled closed-loop eigenvalues of every member; attenuation of every mode at every
    output for the disturbance on actuator 1 (sampled loop, peak of each band on a grid
    dense near the mode).

    References
    ----------
    Thesis section 6.2; module docstring.
    """
    lp = SampledLoop() if loop is None else loop
    if controller.directions.shape[1] != plant_set.n_pairs:
        raise InputError("the controller's directions must match the set's pairs")
    lam, ok = mimo_dc_stability(controller, plant_set)
    members = plant_set.vertices() + plant_set.sample(n_random, seed=seed)
    max_re, max_rho = -np.inf, 0.0
    att = []
    for _, sysm in members:
        max_re = max(
            max_re, float(np.max(np.linalg.eigvals(_continuous_matrices(sysm, controller)).real))
        )
        max_rho = max(
            max_rho,
            float(np.max(np.abs(np.linalg.eigvals(_sampled_matrices(sysm, controller, lp))))),
        )
        w = np.unique(
            np.concatenate(
                [
                    np.geomspace(sysm.omega[0] / 2, 0.999 * lp.nyquist, n_freq // 3),
                    *(
                        wr
                        * (
                            1
                            + sysm.zeta[r]
                            * np.tan(np.linspace(-1.5, 1.5, n_freq // 3 // sysm.n_modes))
                        )
                        for r, wr in enumerate(sysm.omega)
                        if wr < lp.nyquist
                    ),
                ]
            )
        )
        ol = _sampled_response(sysm, None, lp, w)
        cl = _sampled_response(sysm, controller, lp, w)
        a = np.array(
            [
                [
                    20 * np.log10(_band_peak(ol[i], w, wr) / _band_peak(cl[i], w, wr))
                    for wr in sysm.omega
                ]
                for i in range(ol.shape[0])
            ]
        )
        att.append(a)
    labels = (*(f"sensor {p}" for p in plant_set.pairs), "tip")
    return MimoEvaluation(
        controller=controller,
        dc_loop_gain=lam,
        continuous_guaranteed=ok,
        continuous_max_real=max_re,
        sampled_max_radius=max_rho,
        attenuation_db=readonly(np.array(att)),
        output_labels=labels,
        scales=readonly(np.array([s for s, _ in members])),
    )


@dataclass(frozen=True)
class NonCollocatedStudy:
    """Actuator 1 to the tip (platform) displacement over the tip-mass set.

    Attributes
    ----------
    scales : ndarray, shape (n_scales,)
    residues : ndarray, shape (n_scales, n_modes)
        ``B_r phi_r(L)`` [m/V (rad/s)^2].
    rhp_zeros : list of ndarray
        Right-half-plane (non-minimum-phase) transmission zeros of each scale [rad/s].
    sign_changes : list of int
        Modes whose residue sign (relative to mode 1) changes over the scales (1-based).
    collocated_residues : ndarray, shape (n_scales, n_modes)
        Pair 1's collocated residues [(rad/s)^2] (all > 0, for comparison).
    """

    scales: NDArray[np.float64]
    residues: NDArray[np.float64]
    rhp_zeros: list[NDArray[np.complex128]]
    sign_changes: list[int]
    collocated_residues: NDArray[np.float64]

    def statement(self) -> str:
        """Why a feedback of the tip signal cannot hold for the whole set."""
        zmin = min((float(np.min(np.abs(z))) for z in self.rhp_zeros if z.size), default=np.inf)
        modes = ", ".join(str(m) for m in self.sign_changes)
        return (
            "Actuator 1 to the tip displacement is non-collocated: its residues change sign "
            "from mode to mode"
            + (
                f", and the sign of mode(s) {modes} flips within the tip-mass range"
                if modes
                else ""
            )
            + (
                f"; it has right-half-plane zeros down to {zmin / (2 * np.pi):.0f} Hz"
                if np.isfinite(zmin)
                else ""
            )
            + ". A feedback of that signal damps a mode only where its residue has the right "
            "sign, so no fixed controller of the tip signal damps a mode whose residue flips "
            "across the set, and the RHP zeros bound the usable bandwidth (Preumont 2011, "
            "ch. 7). The collocated pair's residues are all positive at every tip mass, which "
            "is what the guaranteed IRC designs rest on; the tip is therefore controlled "
            "through the collocated loops, with the tip displacement as the performance output."
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "tip_mass_scales": self.scales.tolist(),
            "residues_actuator1_to_tip_m_rad2_per_v_s2": self.residues.tolist(),
            "rhp_zeros_hz": [(np.abs(z) / (2 * np.pi)).tolist() for z in self.rhp_zeros],
            "modes_with_sign_change": self.sign_changes,
            "collocated_residues_pair1_rad2_per_s2": self.collocated_residues.tolist(),
            "statement": self.statement(),
        }


def noncollocated_study(
    model: SmartLinkModel,
    scales: ArrayLike = (1.0, 2.0, 3.0, 4.0),
    *,
    n_modes: int = 3,
    pair: int = 1,
) -> NonCollocatedStudy:
    """Residues and non-minimum-phase zeros of actuator ``pair`` to the tip displacement.

    The zeros are those of the undamped modal sum with the static correction:
    ``sum_r R_r prod_{q != r} (s^2 + w_q^2) + D prod_r (s^2 + w_r^2) = 0``; a root with
    positive real part (or a real positive ``s^2`` root pair) is non-minimum phase.

    References
    ----------
    Thesis section 6.2; Preumont (2011), ch. 7.
    """
    sc = check_array("scales", scales, ndim=1, lo=0.0)
    mset = MimoSet(
        model, pairs=(pair,), scale_range=(float(sc.min()), float(sc.max())), n_modes=n_modes
    )
    res, zs, col = [], [], []
    for s in sc:
        m = mset.member(float(s), np.full(n_modes, 0.01))
        r_tip = m.residues[-1, 0]
        res.append(r_tip)
        col.append(m.residues[0, 0])
        d = float(m.D[-1, 0])
        w2 = m.omega**2
        # polynomial in x = s^2
        poly = d * np.poly(-w2)
        for r in range(n_modes):
            poly = np.polyadd(poly, r_tip[r] * np.poly(-np.delete(w2, r)))
        xs = np.roots(poly)
        roots = np.concatenate([np.sqrt(xs.astype(complex)), -np.sqrt(xs.astype(complex))])
        zs.append(roots[roots.real > 1e-9 * np.abs(roots)])
    resa = np.array(res)
    rel = np.sign(resa) * np.sign(resa[:, :1])
    flips = [r + 1 for r in range(n_modes) if np.any(rel[:, r] != rel[0, r])]
    return NonCollocatedStudy(
        scales=readonly(np.array(sc)),
        residues=readonly(resa),
        rhp_zeros=zs,
        sign_changes=flips,
        collocated_residues=readonly(np.array(col)),
    )


@dataclass(frozen=True)
class MimoStudy:
    """Section 6.2's future work on the smart link, in one result.

    Attributes
    ----------
    siso : dict of str to RobustDesign
        SISO designs: pair 1 (modes 1, 3; the thesis's), pair 2 and pair 3 (mode 2, with
        mode 3 capped).
    pair_mode2_db : dict of int to float
        Each pair's best worst-case sampled attenuation of mode 2 alone [dB].
    evaluations : dict of str to MimoEvaluation
        ``"pair 1 alone"``, ``"decentralised"`` (all three pairs), ``"centralised"``
        (modal IRC on modes 1 and 2 through all pairs), judged at every sensor and the tip.
    noncollocated : NonCollocatedStudy
        The tip output seen from actuator 1 (why the guaranteed designs stay collocated;
        the tip is their performance output in ``evaluations``).
    """

    siso: dict[str, RobustDesign]
    pair_mode2_db: dict[int, float]
    evaluations: dict[str, MimoEvaluation]
    noncollocated: NonCollocatedStudy

    def statements(self) -> tuple[str, ...]:
        """Findings computed from the numbers."""
        out = []
        best = max(self.pair_mode2_db, key=lambda p: self.pair_mode2_db[p])
        out.append(
            "Mode 2 (poorly controllable from pair 1): best worst-case sampled attenuation "
            "alone "
            + ", ".join(f"pair {p} {v:.2f} dB" for p, v in self.pair_mode2_db.items())
            + f": pair {best} controls it"
        )
        for name, ev in self.evaluations.items():
            w = ev.worst()
            tip = ev.output_labels.index("tip")
            cont = "guaranteed" if ev.continuous_guaranteed else "NOT guaranteed"
            samp = "stable" if ev.sampled_stable else "UNSTABLE"
            out.append(
                f"{name}: continuous stability {cont} over the set (lambda = "
                f"{ev.dc_loop_gain:.3f}), sampled loop {samp} for the members checked; "
                "worst-case attenuation at the tip "
                + ", ".join(f"mode {r + 1} {w[tip, r]:.2f} dB" for r in range(w.shape[1]))
            )
        out.append(self.noncollocated.statement())
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "siso": {k: v.to_dict() for k, v in self.siso.items()},
            "mode2_best_alone_db": {f"pair {p}": v for p, v in self.pair_mode2_db.items()},
            "mimo": {k: v.to_dict() for k, v in self.evaluations.items()},
            "noncollocated": self.noncollocated.to_dict(),
            "findings": list(self.statements()),
        }


def mimo_study(
    model: SmartLinkModel,
    *,
    loop: SampledLoop | None = None,
    options: Any = None,
    n_random: int = 12,
    seed: int = 0,
) -> MimoStudy:
    """Pairs 2 and 3, all pairs together (decentralised and centralised), the tip output.

    References
    ----------
    Thesis section 6.2.
    """
    from flexpkm.control.robust import TuningOptions, tune_robust
    from flexpkm.control.sets import smartlink_tip_mass_set

    o = TuningOptions() if options is None else options
    lp = SampledLoop() if loop is None else loop
    siso: dict[str, RobustDesign] = {}
    mode2: dict[int, float] = {}
    for pair in (1, 2, 3):
        st = smartlink_tip_mass_set(model, pair=pair)
        # pair 1: the thesis's modes 1 and 3; pairs 2 and 3: mode 2 first, mode 3 capped
        targets = (1, 3) if pair == 1 else (2, 3)
        d = tune_robust(st, "standard-irc", targets, loop=lp, options=o)
        siso[f"pair {pair}"] = d
        mode2[pair] = (
            d.best_alone_db[2]
            if 2 in d.best_alone_db
            else float(tune_robust(st, "standard-irc", (2,), loop=lp, options=o).best_alone_db[2])
        )
    mset = MimoSet(model)
    one = siso["pair 1"].controller.feedback_gains
    pair1 = MimoIRC(
        np.eye(3)[:1], np.array([one[0]]), np.array([one[1]]), np.array([one[2]]),
        label="pair 1 IRC",
    )  # fmt: skip
    decentral = MimoIRC.decentralised([siso[f"pair {p}"] for p in (1, 2, 3)], 3)
    evs = {
        "pair 1 alone": evaluate_mimo(pair1, mset, loop=lp, n_random=n_random, seed=seed),
        "decentralised": evaluate_mimo(decentral, mset, loop=lp, n_random=n_random, seed=seed),
    }
    nom = mset.member(mset.scale_range[0], np.full(mset.n_modes, float(np.mean(mset.zeta_range))))
    B = nom.B_modal[:2]
    W = B / np.linalg.norm(B, axis=1, keepdims=True)
    chans = [tune_robust(ProjectedSet(mset, W[r]), "standard-irc", (r + 1,), loop=lp, options=o)
             for r in range(2)]  # fmt: skip
    evs["centralised"] = evaluate_mimo(
        MimoIRC.modal(W, chans, mset, o.lambda_max), mset, loop=lp, n_random=n_random, seed=seed
    )
    return MimoStudy(
        siso=siso,
        pair_mode2_db=mode2,
        evaluations=evs,
        noncollocated=noncollocated_study(model),
    )

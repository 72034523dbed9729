"""Robust IRC designs over a plant set, judged on the sampled loop.

* :func:`dc_stability` -- the continuous-time stability of collocated IRC over the WHOLE
  set, guaranteed by one number (the negative-imaginary DC condition, proof below).
* :func:`evaluate_design` -- a given controller over a set: the sampled loop (the
  headline) and the continuous one beside it; attenuation of every target mode with every
  peak located exactly; the physical sensitivity and where the disturbance is amplified;
  the sampled-loop stability established by zero exclusion on a template with a margin
  and confirmed on random members and the vertices.
* :func:`tune_robust` -- (k, p, delta, K) of one scheme maximising the worst-case sampled
  attenuation over the set subject to robust stability (a coarse grid screened at
  once, compass search from its best points, the set's worst members added until a
  confirmation sample finds none worse), with the modes that cannot be attenuated at
  the sample rate named.
* :func:`lowest_sample_rate` -- the lowest rate at which a target mode can be attenuated.

Every IRC scheme is, seen from the plant, the law ``u = -K_fb(s) y + d`` with
``K_fb(s) = K - k_int / (s + p_eq)`` (:attr:`IRCController.feedback_gains`): the standard
scheme is ``K = 0``, and the resonance-shifted and modified schemes realise the SAME
family of controllers (``k_int = K k`` and ``k_int = k``), so tuned each for itself on the
physical loop they reach the same controller.  The tuning therefore searches
``(k_int, p_eq, K)`` and reports the scheme's ``(k, p, delta, K)`` with the feed-through
``delta = -(1 + dc_margin) max G_x(0)`` (thesis eq. 5.4 with a margin, ``G_x`` the scheme's
equivalent plant) and ``p = p_eq + k delta >= 0``.

Continuous-time robust stability (the proof behind :func:`dc_stability`)
-----------------------------------------------------------------------
Let every member be ``G = sum_r F_r / (s^2 + 2 zeta_r w_r s + w_r^2) + D`` with ``F_r > 0``,
``zeta_r > 0`` and ``D >= 0`` (a collocated pair): ``G`` is stable and strictly negative
imaginary (NI: ``Im G(i w) < 0`` for ``w > 0``).  With ``K >= 0``, ``G_K = G / (1 + K G)``
is again stable (collocated stiffness ``w_r^2`` plus a positive semi-definite term) and NI
(``Im G_K = Im G / |1 + K G|^2``), and ``G_K(0) = G(0) / (1 + K G(0))``.  The IRC law is
the positive feedback of ``G_K`` with ``H(s) = k_int / (s + p_eq)``, which for
``k_int > 0, p_eq > 0`` is strictly NI with ``H(inf) = 0``.  By the NI stability theorem
(Lanzon & Petersen 2008, Theorem 5) the loop is internally stable IF AND ONLY IF
``G_K(0) H(0) < 1``, i.e. ``lambda = G(0) k_int / ((1 + K G(0)) p_eq) < 1``.  ``lambda``
increases with ``G(0)``, so the loop is stable for every member iff it holds at
``sup G(0)`` over the set (:meth:`flexpkm.control.PlantSet.dc_gain_bound`; exact for a box
and for the smart-link family with static correction, a proven bound otherwise).  For
``p = 0`` (pure integrator) ``lambda < 1`` is exactly the thesis's ``delta < -max G_x(0)``.

References
----------
Thesis sections 5.2-5.4, eq. (5.4)-(5.11), Table 5.1.
A. Lanzon, I. R. Petersen, "Stability robustness of a feedback interconnection of systems
with negative imaginary frequency response", IEEE Trans. Autom. Control 53 (2008)
1042-1046.
I. R. Petersen, A. Lanzon, "Feedback control of negative-imaginary systems", IEEE Control
Syst. Mag. 30(5) (2010) 54-72 (IRC as an NI controller).
B. R. Barmish, *New Tools for Robustness of Linear Systems*, Macmillan 1994, ch. 7 (zero
exclusion).
D. Kraft, "A software package for sequential quadratic programming", DFVLR-FB 88-28, 1988
(SLSQP).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_choice, check_int, check_real, readonly
from flexpkm.control.discrete import METHODS, DiscreteController, discretise
from flexpkm.control.irc import SCHEMES, IRCController
from flexpkm.control.sampled import (
    SampledLoop,
    SampledPlants,
    band_grid,
    band_limits,
    closed_loop_spectral_radius,
    controller_frf,
    first_order_loop_matrices,
    refine_extrema,
    resonance_points,
    sample_plants,
)
from flexpkm.control.sets import DCGainBound, PlantSet
from flexpkm.errors import InputError
from flexpkm.systems import ModalFamily

__all__ = [
    "DCStability",
    "DesignEvaluation",
    "RobustDesign",
    "SampleRateResult",
    "TuningOptions",
    "check_sample_rate",
    "dc_loop_gain",
    "dc_stability",
    "dc_stable_range",
    "evaluate_design",
    "lowest_sample_rate",
    "tune_robust",
]


# --------------------------------------------------------------------------- DC condition


def dc_loop_gain(controller: IRCController, g0: float) -> float:
    """``lambda = G(0) k_int / ((1 + K G(0)) p_eq)``: the DC loop gain of the IRC law
    ``K_fb = K - k_int/(s + p_eq)`` on a plant of static gain ``g0`` (inf if ``p_eq <= 0``).

    References
    ----------
    Lanzon & Petersen (2008), Theorem 5 (see the module docstring).
    """
    K, k_int, p_eq = controller.feedback_gains
    if p_eq <= 0.0:
        return float("inf")
    return float(g0 / (1.0 + K * g0) * k_int / p_eq)


def dc_stable_range(controller: IRCController, g0: float) -> tuple[str, float, float]:
    """``(gain, lo, hi)``: the exact range of ``k`` (standard scheme) or of the shift gain
    ``K`` (shifted schemes), the others fixed, in which ``lambda < 1`` at static gain ``g0``
    -- the continuous loop of every member is stable exactly there (``hi = inf``: no upper
    end).

    * standard: ``lambda = g0 k / (p + k |delta|)``: all ``k`` if ``|delta| >= g0``, else
      ``k < p / (g0 - |delta|)``;
    * modified: ``lambda = g0 k / ((1 + K g0) p_eq)`` falls with K: ``K > (g0 k/p_eq - 1)/g0``;
    * resonance-shifted: ``lambda = K g0 k / ((1 + K g0) p_eq)`` rises to ``k / p_eq``:
      all K if ``k <= p_eq``, else ``K < 1 / (g0 (k/p_eq - 1))``.

    References
    ----------
    Module docstring (negative-imaginary DC condition).
    """
    if controller.scheme == "standard-irc":
        d = -controller.delta  # p_eq = p + k d
        hi = float("inf") if d >= g0 else controller.p / (g0 - d)
        return "k", 0.0, float(hi)
    r = controller.k / controller.p_eq if controller.p_eq > 0 else float("inf")
    if controller.scheme == "modified-irc":
        return "shift_gain", float(max(0.0, (g0 * r - 1.0) / g0)), float("inf")
    return "shift_gain", 0.0, float("inf") if r <= 1.0 else float(1.0 / (g0 * (r - 1.0)))


@dataclass(frozen=True)
class DCStability:
    """Continuous-time stability of an IRC design over a whole plant set.

    Attributes
    ----------
    bound : DCGainBound
        ``sup G(0)`` over the set and how it is known.
    loop_gain : float
        ``lambda`` at that bound (:func:`dc_loop_gain`).
    guaranteed : bool
        ``lambda < 1`` (and ``p_eq > 0``): every member's continuous loop is stable.

    References
    ----------
    Module docstring (negative-imaginary theorem); thesis eq. (5.4).
    """

    bound: DCGainBound
    loop_gain: float
    guaranteed: bool
    gain_range: tuple[str, float, float] = ("k", 0.0, float("inf"))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (an infinite range end is ``None``, with a note)."""
        g, lo, hi = self.gain_range
        out: dict[str, Any] = {
            "guaranteed": self.guaranteed,
            "dc_loop_gain": self.loop_gain,
            "condition": "lambda = G(0) k_int / ((1 + K G(0)) p_eq) < 1 at sup G(0) over the "
            "set (negative-imaginary theorem, Lanzon & Petersen 2008: necessary and "
            "sufficient for every member)",
            "sup_dc_gain": self.bound.to_dict(),
            "stable_gain_range": {
                "gain": g,
                "range": [lo, None if not np.isfinite(hi) else hi],
                "unit": "rad/s" if g == "k" else "V/V",
                "note": "exact over the whole set, the other parameters fixed"
                + ("; upper end null: stable for every larger gain" if np.isinf(hi) else ""),
            },
        }
        return out


def dc_stability(controller: IRCController, plant_set: PlantSet) -> DCStability:
    """The guaranteed continuous-time stability of ``controller`` on every member.

    Parameters
    ----------
    controller : IRCController
    plant_set : PlantSet

    Returns
    -------
    DCStability
        ``guaranteed`` iff ``lambda < 1`` at the set's ``sup G(0)``; the condition is
        necessary and sufficient member by member (see the module docstring for the proof).

    References
    ----------
    Lanzon & Petersen (2008), Theorem 5; thesis eq. (5.4).
    """
    b = plant_set.dc_gain_bound()
    lam = dc_loop_gain(controller, b.value)
    return DCStability(b, lam, bool(lam < 1.0), dc_stable_range(controller, b.value))


# --------------------------------------------------------------------------- options


@dataclass(frozen=True)
class TuningOptions:
    """Options of :func:`tune_robust` and :func:`evaluate_design` (validated).

    Attributes
    ----------
    dc_margin : float
        The DC loop gain is held at ``lambda <= 1 / (1 + dc_margin)``: stability survives
        ``sup G(0)`` underestimated by that factor, and the static amplification of the
        disturbance ``1 / (1 - lambda)`` stays below ``1 + 1/dc_margin``.
    modulus_margin : float
        Sampled loop: ``|1 + L| >= modulus_margin`` (``|S| <= 1/modulus_margin``) for
        every member of the design template at every frequency from ``margin_from_fs x
        fs`` to Nyquist (0.5: ``|S| <= 6 dB``, gain margin >= 2, phase margin >= 29 deg),
        where the hold, the delay and the filter make the sampled loop lose the
        negative-imaginary property that makes the continuous IRC loop stable.  Below it
        the sampled loop is within ~40 deg of the continuous one, whose stability the DC
        condition guarantees; there IRC's positive feedback keeps ``|S|`` near its static
        value ``1/(1 - lambda)`` and only ``|1 + L| >= (1 - lambda_max)/2`` is required.
    margin_from_fs : float
        See ``modulus_margin`` (0.05: from fs/20, 200 Hz at 4 kHz).
    attainable_db : float
        A target mode counts as attenuated at a sample rate when its worst-case sampled
        attenuation over the set can reach this value [dB] (tuned for that mode alone).
    max_amplification_db : float
        A target mode that cannot be attenuated may be amplified by at most this [dB]
        while the others are tuned.
    method : str
        Discretisation of the controller (:func:`flexpkm.control.discretise`).
    n_check : int
        Random members of the confirmation sample (plus the set's vertices).
    seed : int
        Seed of the confirmation sample.
    max_rounds : int
        Rounds of adding the confirmation's worst members to the design template.
    n_band : int
        Points of the per-plant band grids (``2 n + 1``, dense near each mode).
    n_margin : int
        Points of the per-plant modulus-margin grid.
    maxiter : int
        SLSQP iterations per start.

    References
    ----------
    Thesis sections 5.3-5.4.
    """

    dc_margin: float = 0.2
    modulus_margin: float = 0.5
    attainable_db: float = 3.0
    max_amplification_db: float = 1.0
    method: str = "prewarp"
    n_check: int = 400
    seed: int = 0
    max_rounds: int = 6
    margin_from_fs: float = 0.05
    n_band: int = 24
    n_margin: int = 120
    maxiter: int = 80

    def __post_init__(self) -> None:
        check_real("dc_margin", self.dc_margin, lo=0.0, lo_open=True, hi=100.0)
        check_real("modulus_margin", self.modulus_margin, lo=0.0, lo_open=True, hi=1.0)
        check_real("attainable_db", self.attainable_db, lo=0.0, lo_open=True, hi=100.0)
        check_real("max_amplification_db", self.max_amplification_db, lo=0.0, hi=100.0)
        check_choice("method", self.method, METHODS)
        check_int("n_check", self.n_check, lo=0, hi=100_000)
        check_int("seed", self.seed, lo=0)
        check_int("max_rounds", self.max_rounds, lo=0, hi=20)
        check_int("n_band", self.n_band, lo=8, hi=2000)
        check_int("n_margin", self.n_margin, lo=20, hi=20_000)
        check_int("maxiter", self.maxiter, lo=1, hi=10_000)
        check_real("margin_from_fs", self.margin_from_fs, lo=0.0, hi=0.5)

    @property
    def lambda_max(self) -> float:
        """Largest DC loop gain allowed."""
        return 1.0 / (1.0 + self.dc_margin)


# --------------------------------------------------------------------------- grids


def _rows_frf(family: ModalFamily, rows: NDArray[Any], omega: NDArray[Any]) -> NDArray[Any]:
    """Continuous ``G`` of plants ``rows (k,)`` at ``omega (k, q)``."""
    w = family.omega[rows][:, None, :]
    z = family.zeta[rows][:, None, :]
    f = family.residues[rows][:, None, :]
    x = omega[:, :, None]
    out: NDArray[Any] = np.sum(f / (w * w - x * x + 2j * z * w * x), axis=2)
    out += family.feedthrough[rows][:, None]
    return out


def _db(h: NDArray[Any]) -> NDArray[np.float64]:
    """``20 log10 |h|``."""
    out: NDArray[np.float64] = 20 * np.log10(np.abs(h))
    return out


def _split(loop: SampledLoop, o: TuningOptions) -> float:
    """Frequency from which the modulus margin applies [rad/s]."""
    return float(2 * np.pi * o.margin_from_fs * loop.fs_hz)


def _range_grid(
    family: ModalFamily, lo: NDArray[Any], hi: float | NDArray[Any], n: int
) -> NDArray[np.float64]:
    """Per-plant grids over ``[lo_i, hi]``: ``n`` geometric points plus points along every
    mode's resonance circle (clipped to the range;
    :func:`flexpkm.control.sampled.resonance_points`)."""
    lo = np.asarray(lo, dtype=float).reshape(-1, 1)
    hi_a = np.broadcast_to(np.asarray(hi, dtype=float), lo.shape)
    u = np.linspace(0.0, 1.0, n)
    base = lo * (hi_a / lo) ** u[None, :]
    pts = resonance_points(family.omega, family.zeta)  # (n_plants, n_modes, n_pts)
    # only the modes that fall into the range for some plant (the others would be clipped
    # onto its ends)
    inside = np.any((pts >= lo[:, :, None]) & (pts <= hi_a[:, :, None]), axis=(0, 2))
    dense = pts[:, inside, :].reshape(family.n_plants, -1)
    dense = np.clip(dense, lo, hi_a)
    return readonly(np.sort(np.concatenate([base, dense], axis=1), axis=1))


def _gather(v: NDArray[Any], j: NDArray[Any]) -> NDArray[Any]:
    """``v (M, R, m)`` at ``jc - 1, jc, jc + 1`` (``jc = clip(j, 1, m - 2)``) and at ``j``
    of each row: ``(4, M, R)`` (what :func:`_parabola` needs)."""
    n_c, n_r, m = v.shape
    jc = np.clip(j, 1, m - 2)
    ci = np.arange(n_c)[:, None]
    ri = np.arange(n_r)[None, :]
    return np.stack([v[ci, ri, jc - 1], v[ci, ri, jc], v[ci, ri, jc + 1], v[ci, ri, j]])


def _parabola(
    x: NDArray[Any],
    y: NDArray[Any],
    j: NDArray[Any],
    kind: str,
    transform: Callable[[NDArray[Any]], NDArray[Any]] | None = None,
) -> NDArray[np.float64]:
    """Extremum of each row of a gridded function on the grids ``x (R, m)``: the grid
    extremum ``j (M, R)`` improved by the parabola through it and its two neighbours (a
    smooth, cheap estimate for the optimiser), from the values :func:`_gather` took,
    ``y (4, M, R)``, mapped by ``transform`` if given (a monotone map, e.g. to dB: ``j``
    is then the extremum of the unmapped values; only these points are mapped)."""
    sgn = 1.0 if kind == "max" else -1.0
    m = x.shape[1]
    jc = np.clip(j, 1, m - 2)
    ri = np.arange(x.shape[0])[None, :]
    x0, x1, x2 = (x[ri, jc + k] for k in (-1, 0, 1))
    y0, y1, y2, yj = sgn * (y if transform is None else transform(y))
    with np.errstate(divide="ignore", invalid="ignore"):
        f01 = (y1 - y0) / (x1 - x0)
        f12 = (y2 - y1) / (x2 - x1)
        a = (f12 - f01) / (x2 - x0)
        xv = 0.5 * (x0 + x1) - f01 / (2 * a)
        yv = y0 + f01 * (xv - x0) + a * (xv - x0) * (xv - x1)
    inner = (j == jc) & (a < 0) & (xv > x0) & (xv < x2) & np.isfinite(yv)
    at_j = np.where(j == jc, y1, yj)
    out: NDArray[np.float64] = sgn * np.where(inner, np.maximum(yv, y1), at_j)
    return out


def _db_power(y: NDArray[Any]) -> NDArray[Any]:
    """``10 log10 y`` (a power ratio in dB)."""
    out: NDArray[Any] = 10 * np.log10(y)
    return out


def _pick(fam: ModalFamily, idx: Sequence[int]) -> ModalFamily:
    """Exactly the plants ``idx`` of ``fam`` (the first one nominal)."""
    i = list(idx)
    return ModalFamily(
        fam.omega[i],
        fam.residues[i],
        fam.zeta[i],
        feedthrough=fam.feedthrough[i],
        parameter=fam.parameter[i],
        parameter_name=fam.parameter_name,
        name=fam.name,
    )


@dataclass
class _Grids:
    """Plant data of a family on the fixed grids of the optimiser (controller-independent)."""

    family: ModalFamily
    loop: SampledLoop
    targets: tuple[int, ...]
    sp: SampledPlants
    w_band: NDArray[Any]  # (N, nt, m)
    pm_band: NDArray[Any]
    py_band: NDArray[Any]
    g_band: NDArray[Any]
    ol_db: NDArray[Any]  # (N, nt) exact sampled open-loop peaks [dB]
    ol_cont_db: NDArray[Any]  # (N, nt) exact continuous open-loop peaks [dB]
    lo: NDArray[Any]
    hi: NDArray[Any]
    w_m: NDArray[Any]  # (N, q)
    pm_m: NDArray[Any]
    w_low: NDArray[Any]
    pm_low: NDArray[Any]
    fast_band: _FastGrid  # the optimiser's data on the grids
    fast_m: _FastGrid
    fast_low: _FastGrid
    memo: dict[tuple[Any, ...], dict[bytes, tuple[Any, ...]]] = field(default_factory=dict)
    n_computed: int = 0  # controllers evaluated on these grids (memo misses)
    exact_memo: dict[tuple[Any, ...], _Exact] = field(default_factory=dict)


#: Controllers whose summaries a problem memo keeps.
_MEMO_SIZE = 8192

_GRID_CACHE: dict[tuple[Any, ...], tuple[ModalFamily, _Grids]] = {}


def _grids(
    family: ModalFamily, loop: SampledLoop, targets: Sequence[int], o: TuningOptions
) -> _Grids:
    """The controller-independent plant data on the grids (memoised per family object:
    families are immutable, and the cache holds a reference so an id is never reused)."""
    key = (id(family), loop, tuple(targets), o.n_band, o.n_margin, o.margin_from_fs)
    hit = _GRID_CACHE.get(key)
    if hit is not None and hit[0] is family:
        return hit[1]
    gr = _make_grids(family, loop, targets, o)
    if len(_GRID_CACHE) >= 16:
        _GRID_CACHE.pop(next(iter(_GRID_CACHE)))
    _GRID_CACHE[key] = (family, gr)
    return gr


def _make_grids(
    family: ModalFamily, loop: SampledLoop, targets: Sequence[int], o: TuningOptions
) -> _Grids:
    tg = tuple(targets)
    sp = sample_plants(family, loop)
    n, nt = family.n_plants, len(tg)
    upper = 0.999 * loop.nyquist
    lo, hi = band_limits(family.omega, tg, upper=upper)
    t_idx = np.array(tg) - 1
    wb = np.stack(
        [
            band_grid(
                lo[:, j], hi[:, j], family.omega[:, t_idx[j]], family.zeta[:, t_idx[j]], o.n_band
            )
            for j in range(nt)
        ],
        axis=1,
    )
    flat = wb.reshape(n, -1)
    pm, py = sp.frf(flat)
    rows = np.arange(n)
    g = _rows_frf(family, rows, flat)
    shape = wb.shape

    def ol(rows_: NDArray[np.int_], w: NDArray[Any]) -> NDArray[Any]:
        return _db(sp.frf(w, rows_ // nt)[1])

    def olc(rows_: NDArray[np.int_], w: NDArray[Any]) -> NDArray[Any]:
        return _db(_rows_frf(family, rows_ // nt, w))

    wb2 = wb.reshape(n * nt, -1)
    ol_db, _ = refine_extrema(ol, wb2, 20 * np.log10(np.abs(py.reshape(n * nt, -1))))
    olc_db, _ = refine_extrema(olc, wb2, 20 * np.log10(np.abs(g.reshape(n * nt, -1))))
    split = min(_split(loop, o), 0.5 * upper)
    w_first = family.omega[:, 0]
    wm = _range_grid(family, np.full(n, split), upper, o.n_margin)
    wl = _range_grid(family, 1e-3 * np.minimum(w_first, split), split, 40)
    zib, zim, zil = (np.exp(-1j * x * loop.T) for x in (wb, wm, wl))
    pm_m, pm_l = sp.frf_m(wm), sp.frf_m(wl)
    return _Grids(
        family=family,
        loop=loop,
        targets=tg,
        sp=sp,
        w_band=wb,
        pm_band=pm.reshape(shape),
        py_band=py.reshape(shape),
        g_band=g.reshape(shape),
        ol_db=ol_db.reshape(n, nt),
        ol_cont_db=olc_db.reshape(n, nt),
        lo=lo,
        hi=hi,
        w_m=wm,
        pm_m=pm_m,
        w_low=wl,
        pm_low=pm_l,
        fast_band=_fast_grid(wb, zib, pm.reshape(shape), loop.delay_samples, py.reshape(shape)),
        fast_m=_fast_grid(wm[:, None, :], zim[:, None, :], pm_m[:, None, :], loop.delay_samples),
        fast_low=_fast_grid(wl[:, None, :], zil[:, None, :], pm_l[:, None, :], loop.delay_samples),
    )


@dataclass(frozen=True)
class _FastGrid:
    """One grid of the optimiser in real arithmetic, ``(N, R, m)`` each (``R`` rows per
    plant: its target bands, or one): the frequencies, ``z^-1``, ``A = z^-nd P_m`` and
    ``B = z^-1 A`` as real and imaginary parts (with ``C = (b0 + b1 z^-1)/(1 + a1 z^-1)``
    the return difference is ``1 + L = (1 + a1 z^-1 - b0 A - b1 B) / (1 + a1 z^-1)``,
    linear in the controller's coefficients), and ``|P_y|^2`` on the band grids."""

    w: NDArray[Any]
    zr: NDArray[Any]
    zim: NDArray[Any]
    ar: NDArray[Any]
    ai: NDArray[Any]
    br: NDArray[Any]
    bi: NDArray[Any]
    py2: NDArray[Any] | None = None


def _fast_grid(
    w: NDArray[Any], zi: NDArray[Any], pm: NDArray[Any], nd: int, py: NDArray[Any] | None = None
) -> _FastGrid:
    """:class:`_FastGrid` of the grid ``w`` with ``z^-1 = zi`` and ``P_m = pm``."""
    a = zi**nd * pm
    bb = a * zi

    def real(v: NDArray[Any]) -> NDArray[Any]:
        return readonly(np.ascontiguousarray(v))

    return _FastGrid(
        w=real(w),
        zr=real(zi.real),
        zim=real(zi.imag),
        ar=real(a.real),
        ai=real(a.imag),
        br=real(bb.real),
        bi=real(bb.imag),
        py2=None if py is None else real(py.real**2 + py.imag**2),
    )


#: Grid values per work block of :func:`_fast_coeffs` (its temporaries stay in cache).
_BLOCK = 1 << 15


def _fast_extrema(
    fg: _FastGrid, b0: NDArray[Any], b1: NDArray[Any], a1: NDArray[Any]
) -> NDArray[np.float64]:
    """The parabolic extremum (:func:`_parabola`) of every row of one grid for the
    controllers ``(M,)``, ``(M, N, R)``: the maximum of the closed-loop ``|P_y S|`` in dB
    on a band grid, else the minimum of ``|1 + L|^2``.

    With ``n = 1 + a1 z^-1`` and ``d = n - b0 A - b1 B``: ``|P_y S|^2 = |P_y|^2 |n|^2 /
    |d|^2`` and ``|1 + L|^2 = |d|^2 / |n|^2``, evaluated in real arithmetic block by block
    of plants (the operations of the complex expressions, in the same order)."""
    n_c = b0.size
    n, n_r, m = fg.w.shape
    jj = np.empty((n_c, n * n_r), dtype=np.intp)  # each row's grid extremum
    yy = np.empty((4, n_c, n * n_r))  # and the values the parabola needs
    c = max(1, _BLOCK // (n_c * n_r * m))
    shape = (n_c, min(c, n), n_r, m)
    nr, ni, dr, di, tmp = (np.empty(shape) for _ in range(5))
    ex = (slice(None), None, None, None)
    a1e, b0e, b1e = a1[ex], b0[ex], b1[ex]
    py2 = fg.py2
    for i0 in range(0, n, c):
        sl = slice(i0, min(i0 + c, n))
        k = sl.stop - i0
        nr_, ni_, dr_, di_, t_ = (v[:, :k] for v in (nr, ni, dr, di, tmp))
        np.multiply(a1e, fg.zr[sl], out=nr_)
        np.add(nr_, 1.0, out=nr_)
        np.multiply(a1e, fg.zim[sl], out=ni_)
        np.multiply(b0e, fg.ar[sl], out=t_)
        np.subtract(nr_, t_, out=dr_)
        np.multiply(b1e, fg.br[sl], out=t_)
        np.subtract(dr_, t_, out=dr_)
        np.multiply(b0e, fg.ai[sl], out=t_)
        np.subtract(ni_, t_, out=di_)
        np.multiply(b1e, fg.bi[sl], out=t_)
        np.subtract(di_, t_, out=di_)
        # |n|^2 into nr_, |d|^2 into dr_
        np.multiply(nr_, nr_, out=nr_)
        np.multiply(ni_, ni_, out=ni_)
        np.add(nr_, ni_, out=nr_)
        np.multiply(dr_, dr_, out=dr_)
        np.multiply(di_, di_, out=di_)
        np.add(dr_, di_, out=dr_)
        if py2 is not None:
            np.multiply(py2[sl], nr_, out=t_)
            np.divide(t_, dr_, out=t_)
        else:
            np.divide(dr_, nr_, out=t_)
        q = t_.reshape(n_c, k * n_r, m)
        j = np.argmax(q, axis=-1) if py2 is not None else np.argmin(q, axis=-1)
        rows = slice(i0 * n_r, (i0 + k) * n_r)
        jj[:, rows] = j
        yy[:, :, rows] = _gather(q, j)
    if py2 is not None:
        out = _parabola(fg.w.reshape(n * n_r, m), yy, jj, "max", _db_power)
    else:
        out = _parabola(fg.w.reshape(n * n_r, m), yy, jj, "min")
    return out.reshape(n_c, n, n_r)


def _fast(gr: _Grids, dctrl: DiscreteController) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Optimiser's estimates for one (first-order) discrete controller: sampled attenuation
    (N, nt) [dB] and the modulus margin from ``margin_from_fs x fs`` and below it (N,)."""
    b, a = np.asarray(dctrl.b, float), np.asarray(dctrl.a, float)
    b1 = float(b[1]) if b.size > 1 else 0.0
    att, mm, ml = _fast_coeffs(gr, np.array([b[0]]), np.array([b1]), np.array([a[1]]))
    return att[0], mm[0], ml[0]


def _fast_coeffs(
    gr: _Grids, b0: NDArray[Any], b1: NDArray[Any], a1: NDArray[Any]
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Estimates for controllers ``C = (b0 + b1 z^-1)/(1 + a1 z^-1)`` ``(M,)`` at once:
    ``(M, N, nt)``, ``(M, N)``, ``(M, N)`` (products and sums only, see :class:`_FastGrid`)."""
    b0, b1, a1 = (np.asarray(v, dtype=float).reshape(-1) for v in (b0, b1, a1))
    att = gr.ol_db[None] - _fast_extrema(gr.fast_band, b0, b1, a1)
    mm = np.sqrt(np.maximum(_fast_extrema(gr.fast_m, b0, b1, a1)[..., 0], 0.0))
    ml = np.sqrt(np.maximum(_fast_extrema(gr.fast_low, b0, b1, a1)[..., 0], 0.0))
    return att, mm, ml


# --------------------------------------------------------------------------- exact evaluation


@dataclass(frozen=True)
class _Exact:
    att: NDArray[np.float64]  # (N, nt) sampled
    att_where: NDArray[np.float64]  # (N, nt) closed-loop peak frequency [rad/s]
    cl_db: NDArray[np.float64]  # (N, nt) closed-loop peak [dB]
    att_cont: NDArray[np.float64]
    cl_cont_db: NDArray[np.float64]
    margin: NDArray[np.float64]  # (N,) min |1+L| over all frequencies
    margin_hi: NDArray[np.float64]  # (N,) above 0.7 w1
    rho: NDArray[np.float64]  # (N,)


def _exact(gr: _Grids, ctrl: IRCController, dctrl: DiscreteController) -> _Exact:
    """Exact (refined) attenuations and margins of every plant of the grids' family
    (memoised on the grids for the last few controllers: the tuning's confirmation of its
    final design is the evaluation's)."""
    key = (ctrl, np.asarray(dctrl.b).tobytes(), np.asarray(dctrl.a).tobytes(), dctrl.fs_hz)
    hit = gr.exact_memo.get(key)
    if hit is None:
        hit = _exact_eval(gr, ctrl, dctrl)
        if len(gr.exact_memo) >= 4:
            gr.exact_memo.pop(next(iter(gr.exact_memo)))
        gr.exact_memo[key] = hit
    return hit


def _exact_eval(gr: _Grids, ctrl: IRCController, dctrl: DiscreteController) -> _Exact:
    """:func:`_exact` computed."""
    n, nt = gr.family.n_plants, len(gr.targets)
    nd = gr.loop.delay_samples
    sp = gr.sp

    def cl_s(rows: NDArray[np.int_], w: NDArray[Any]) -> NDArray[Any]:
        pm, py = sp.frf(w, rows // nt)
        return _db(py / (1.0 - controller_frf(dctrl, w, nd) * pm))

    def cl_c(rows: NDArray[np.int_], w: NDArray[Any]) -> NDArray[Any]:
        g = _rows_frf(gr.family, rows // nt, w)
        return _db(g / (1.0 + ctrl.feedback_frf(w.ravel()).reshape(w.shape) * g))

    wb2 = gr.w_band.reshape(n * nt, -1)
    rows = np.arange(n * nt)
    pk, where = refine_extrema(cl_s, wb2, cl_s(rows, wb2))
    pkc, _ = refine_extrema(cl_c, wb2, cl_c(rows, wb2))

    def mm(rows_: NDArray[np.int_], w: NDArray[Any]) -> NDArray[Any]:
        return np.abs(1.0 - controller_frf(dctrl, w, nd) * sp.frf_m(w, rows_))

    r = np.arange(n)
    m_hi, _ = refine_extrema(mm, gr.w_m, mm(r, gr.w_m), kind="min")
    m_lo, _ = refine_extrema(mm, gr.w_low, mm(r, gr.w_low), kind="min")
    rho = closed_loop_spectral_radius(sp, dctrl)
    return _Exact(
        att=readonly((gr.ol_db.ravel() - pk).reshape(n, nt)),
        att_where=readonly(where.reshape(n, nt)),
        cl_db=readonly(pk.reshape(n, nt)),
        att_cont=readonly((gr.ol_cont_db.ravel() - pkc).reshape(n, nt)),
        cl_cont_db=readonly(pkc.reshape(n, nt)),
        margin=readonly(np.minimum(m_hi, m_lo)),
        margin_hi=readonly(np.asarray(m_hi)),
        rho=rho,
    )


# --------------------------------------------------------------------------- evaluation result


def _plant_record(fam: ModalFamily, i: int) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "omega_rad_s": fam.omega[i].tolist(),
        "residues_rad2_per_s2": fam.residues[i].tolist(),
        "zeta": fam.zeta[i].tolist(),
        "feedthrough_v_per_v": float(fam.feedthrough[i]),
    }
    if np.isfinite(fam.parameter[i]):
        rec[fam.parameter_name or "parameter"] = float(fam.parameter[i])
    return rec


def _envelope_db(mag: Callable[[NDArray[Any]], NDArray[Any]]) -> Callable[..., NDArray[Any]]:
    """``refine_extrema``'s function of the worst case over members in dB: ``mag(w)`` gives
    ``|x_i(i w)|`` of every member, ``(n_members, n_freq)``, for a 1-D ``w``."""

    def env(rows: NDArray[np.int_], om: NDArray[Any]) -> NDArray[Any]:
        flat = np.asarray(om, dtype=float).ravel()
        out: NDArray[Any] = 20 * np.log10(np.max(mag(flat), axis=0)).reshape(np.shape(om))
        return out

    return env


def _located_peak(
    mag: Callable[[NDArray[Any]], NDArray[Any]], w: NDArray[Any], env_db: NDArray[Any]
) -> dict[str, float]:
    """The worst-case peak ``max_i sup_w |x_i(i w)|`` in dB and where, located between the
    grid points: the envelope's local maxima are smooth maxima of single members (where
    the worst member changes the envelope has a kink pointing down), so each is refined by
    golden section (:func:`~flexpkm.control.sampled.refine_extrema`)."""
    v, at = refine_extrema(_envelope_db(mag), w[None, :], env_db[None, :], kind="max")
    return {"peak_db": float(v[0]), "at_hz": float(at[0] / (2 * np.pi))}


def _bands(
    mag: Callable[[NDArray[Any]], NDArray[Any]], w: NDArray[Any], env_db: NDArray[Any]
) -> list[dict[str, Any]]:
    """Contiguous frequency bands where the worst case ``env_db > 0`` with their peak.

    The edges are the 0 dB crossings bisected between the grid points that bracket them
    (to 1e-10 relative); each band's peak is located by golden section.
    """
    env = _envelope_db(mag)
    above = env_db > 1e-9

    def crossing(lo: float, hi: float, lo_above: bool) -> float:
        for _ in range(200):
            if hi - lo <= 1e-10 * hi:
                break
            mid = 0.5 * (lo + hi)
            if (env(np.zeros(1, dtype=np.int_), np.array([[mid]]))[0, 0] > 1e-9) == lo_above:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    out: list[dict[str, Any]] = []
    n = above.size
    j = 0
    while j < n:
        if not above[j]:
            j += 1
            continue
        k = j
        while k + 1 < n and above[k + 1]:
            k += 1
        f_lo = float(w[j]) if j == 0 else crossing(float(w[j - 1]), float(w[j]), False)
        f_hi = float(w[k]) if k == n - 1 else crossing(float(w[k]), float(w[k + 1]), True)
        seg = slice(j, k + 1)
        v, at = refine_extrema(env, w[None, seg], env_db[None, seg], kind="max")
        out.append(
            {
                "band_hz": [f_lo / (2 * np.pi), f_hi / (2 * np.pi)],
                "max_db": float(v[0]),
                "at_hz": float(at[0] / (2 * np.pi)),
            }
        )
        j = k + 1
    return out


@dataclass(frozen=True)
class DesignEvaluation:
    """A controller judged over a plant set: the sampled loop, the continuous one beside it.

    Attributes
    ----------
    controller : IRCController
    discrete : DiscreteController
    plant_set : PlantSet
    loop : SampledLoop
    target_modes : tuple of int
    family : ModalFamily
        The members evaluated: nominal, vertices and ``n_check`` random members.
    kind : ndarray of str, shape (n_plants,)
        ``"nominal"``, ``"vertex"`` or ``"random"`` for each member.
    attenuation_db : ndarray, shape (n_plants, n_targets)
        Sampled-loop attenuation ``20 log10(max |P_y| / max |P_y S|)`` in each target
        mode's band (both peaks refined) [dB].
    peak_freq : ndarray, shape (n_plants, n_targets)
        Where each sampled closed-loop peak lies [rad/s].
    closed_loop_peak_db, open_loop_peak_db : ndarray, shape (n_plants, n_targets)
        The two sampled peaks [dB V/V].
    attenuation_cont_db : ndarray, shape (n_plants, n_targets)
        The same for the continuous loop ``G / (1 + K_fb G)`` [dB].
    modulus_margin : ndarray, shape (n_plants,)
        ``min_w |1 + L|`` of the sampled loop over all frequencies (refined).
    spectral_radius : ndarray, shape (n_plants,)
        Largest closed-loop eigenvalue modulus of the sampled loop.
    dc : DCStability
        The continuous-time guarantee.
    template_margin : float
        Smallest modulus margin (from ``margin_from_fs x fs``) on the design template.
    sensitivity : dict
        Physical sensitivity ``S = 1/(1 + L)`` and ``T = L/(1 + L)`` peaks and the bands
        where ``|S| > 1`` (disturbance amplified), sampled and continuous.
    curves : dict
        Worst case over the members per frequency (for plots and JSON).
    reference : (labels, ndarray, ndarray) or None
        The set's reference members (thesis: 1x and 4x, nominal damping) and their
        sampled and continuous attenuation ``(n_ref, n_targets)`` [dB].

    References
    ----------
    Thesis sections 5.3-5.4.
    """

    controller: IRCController
    discrete: DiscreteController
    plant_set: PlantSet
    loop: SampledLoop
    target_modes: tuple[int, ...]
    family: ModalFamily
    kind: NDArray[Any]
    attenuation_db: NDArray[np.float64]
    peak_freq: NDArray[np.float64]
    closed_loop_peak_db: NDArray[np.float64]
    open_loop_peak_db: NDArray[np.float64]
    attenuation_cont_db: NDArray[np.float64]
    modulus_margin: NDArray[np.float64]
    spectral_radius: NDArray[np.float64]
    dc: DCStability
    template_margin: float
    template_size: int
    sensitivity: dict[str, Any] = field(default_factory=dict)
    curves: dict[str, Any] = field(default_factory=dict)
    reference: tuple[tuple[str, ...], NDArray[np.float64], NDArray[np.float64]] | None = None

    @property
    def sampled_stable(self) -> bool:
        """Sampled loop established stable over the set: nominal stable, template margin
        above zero, and every confirmation member stable."""
        return bool(np.all(self.spectral_radius < 1.0) and self.template_margin > 0.0)

    @property
    def stable_for_all_plants(self) -> bool:
        """Continuous loop guaranteed AND sampled loop established over the whole set."""
        return bool(self.dc.guaranteed and self.sampled_stable)

    def worst(self, mode: int, *, continuous: bool = False) -> tuple[float, int]:
        """Worst-case attenuation of target ``mode`` over the members and the member."""
        j = self.target_modes.index(mode)
        a = (self.attenuation_cont_db if continuous else self.attenuation_db)[:, j]
        i = int(np.argmin(a))
        return float(a[i]), i

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (see the keys' names for which loop a number belongs to)."""
        fam = self.family
        nom = fam.nominal
        per_mode: dict[str, Any] = {}
        for j, m in enumerate(self.target_modes):
            w_s, i_s = self.worst(m)
            w_c, i_c = self.worst(m, continuous=True)
            refs = {}
            if self.reference is not None:
                labels, a_s, a_c = self.reference
                refs = {
                    lab: {"sampled_db": float(a_s[k, j]), "continuous_db": float(a_c[k, j])}
                    for k, lab in enumerate(labels)
                }
            per_mode[f"mode{m}"] = {
                "reference_plants": refs,
                "sampled_db": {
                    "worst_case": w_s,
                    "worst_case_plant": _plant_record(fam, i_s),
                    "nominal": float(self.attenuation_db[nom, j]),
                    "nominal_closed_loop_peak_db": float(self.closed_loop_peak_db[nom, j]),
                    "nominal_open_loop_peak_db": float(self.open_loop_peak_db[nom, j]),
                    "nominal_peak_freq_hz": float(self.peak_freq[nom, j] / (2 * np.pi)),
                },
                "continuous_db": {
                    "worst_case": w_c,
                    "worst_case_plant": _plant_record(fam, i_c),
                    "nominal": float(self.attenuation_cont_db[nom, j]),
                },
            }
        n_v = int(np.sum(self.kind == "vertex"))
        n_r = int(np.sum(self.kind == "random"))
        return {
            "scheme": self.controller.scheme,
            "gains": self.controller.to_dict(),
            "feedback_law": dict(
                zip(("K", "k_int_rad_s", "p_eq_rad_s"), self.controller.feedback_gains, strict=True)
            ),
            "plant_set": self.plant_set.to_dict(),
            "sampled_loop": self.loop.to_dict(),
            "stable_for_all_plants": self.stable_for_all_plants,
            "stability": {
                "continuous": self.dc.to_dict(),
                "sampled": {
                    "stable": self.sampled_stable,
                    "established_by": "zero exclusion on the design template: every "
                    f"member's |1 + L| >= {self.template_margin:.4g} on the unit circle "
                    "(and the nominal loop stable); confirmed by the "
                    f"closed-loop eigenvalues of {n_v} vertices and {n_r} random members",
                    "template_size": self.template_size,
                    "template_min_modulus_margin": self.template_margin,
                    "confirmation_max_spectral_radius": float(np.max(self.spectral_radius)),
                    "confirmation_min_modulus_margin": float(np.min(self.modulus_margin)),
                    "n_vertices": n_v,
                    "n_random": n_r,
                },
            },
            "attenuation_db": per_mode,
            "attenuation_definition": "20 log10(max |y/d| open loop / max |y/d| closed "
            "loop) in the band w_r/sqrt(2)..sqrt(2) w_r of each member (clipped at the "
            "geometric means of neighbouring modes and at Nyquist); sampled: y/d = "
            "P_y/(1 + L), P_y the ZOH-sampled plant (DAC disturbance to sensor voltage at "
            "the samples); every peak refined by golden-section search",
            "physical_sensitivity": self.sensitivity,
            "discrete": self.discrete.to_dict(),
        }


def _confirmation(plant_set: PlantSet, o: TuningOptions) -> tuple[ModalFamily, NDArray[Any]]:
    v = plant_set.vertices()
    r = plant_set.sample(o.n_check, seed=o.seed)
    fam = v.concatenate(_pick(r, range(1, r.n_plants))) if r.n_plants > 1 else v
    kind = ["nominal"] + ["vertex"] * (v.n_plants - 1) + ["random"] * (fam.n_plants - v.n_plants)
    return fam, np.array(kind)


def _sensitivity(
    gr: _Grids, ctrl: IRCController, dctrl: DiscreteController, n_freq: int = 600
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Physical S and T peaks, amplification bands (worst case over members) and curves."""
    fam, loop = gr.family, gr.loop
    nd = loop.delay_samples
    w_lo = 0.01 * float(fam.omega.min())
    w = np.geomspace(w_lo, 0.999 * loop.nyquist, n_freq)
    w = np.unique(np.concatenate([[0.0], w, fam.omega[fam.omega < loop.nyquist].ravel()[:2000]]))
    pm, py = gr.sp.frf(w)
    L = -controller_frf(dctrl, w, nd)[None, :] * pm
    S = 1.0 / (1.0 + L)
    g = fam.frf(w)
    Lc = ctrl.feedback_frf(w)[None, :] * g
    Sc = 1.0 / (1.0 + Lc)
    hz = w / (2 * np.pi)

    c_lin = ctrl.feedback_frf

    def loop_s(om: NDArray[Any]) -> NDArray[Any]:  # sampled L(i w) of every member
        return -controller_frf(dctrl, om, nd)[None, :] * gr.sp.frf(om)[0]

    def loop_c(om: NDArray[Any]) -> NDArray[Any]:  # continuous L(i w) of every member
        return c_lin(om)[None, :] * fam.frf(om)

    def sens_mag(loop_of: Callable[[NDArray[Any]], NDArray[Any]]) -> Any:
        return lambda om: np.abs(1.0 / (1.0 + loop_of(om)))

    def comp_mag(loop_of: Callable[[NDArray[Any]], NDArray[Any]]) -> Any:
        return lambda om: np.abs(1.0 - 1.0 / (1.0 + loop_of(om)))  # T = L/(1 + L)

    s_db = 20 * np.log10(np.max(np.abs(S), axis=0))
    sc_db = 20 * np.log10(np.max(np.abs(Sc), axis=0))
    t_db = 20 * np.log10(np.max(np.abs(L * S), axis=0))
    tc_db = 20 * np.log10(np.max(np.abs(Lc * Sc), axis=0))
    sens = {
        "definition": "S = 1/(1 + L) = (y/d closed loop)/(y/d open loop) and T = L/(1 + L) of "
        "the physical loop L (sampled: L = -z^-nd C(z) P_m(z); continuous: L = K_fb G), "
        "worst case over the members evaluated; peaks located between the frequencies by "
        "golden section, band edges bisected",
        "sampled": {
            "S": _located_peak(sens_mag(loop_s), w, s_db),
            "T": _located_peak(comp_mag(loop_s), w, t_db),
            "S_at_dc_db": float(s_db[0]),
            "amplified_bands": _bands(sens_mag(loop_s), w, s_db),
        },
        "continuous": {
            "S": _located_peak(sens_mag(loop_c), w, sc_db),
            "T": _located_peak(comp_mag(loop_c), w, tc_db),
            "S_at_dc_db": float(sc_db[0]),
            "amplified_bands": _bands(sens_mag(loop_c), w, sc_db),
        },
    }
    curves = {
        "freq_hz": hz,
        "worst_sampled_closed_loop_db": 20 * np.log10(np.max(np.abs(py * S), axis=0)),
        "worst_open_loop_db": 20 * np.log10(np.max(np.abs(g), axis=0)),
        "worst_continuous_closed_loop_db": 20 * np.log10(np.max(np.abs(g * Sc), axis=0)),
        "worst_sampled_S_db": s_db,
        "worst_continuous_S_db": sc_db,
        "nominal_sampled_closed_loop_db": 20 * np.log10(np.abs(py[fam.nominal] * S[fam.nominal])),
        "nominal_sampled_open_loop_db": 20 * np.log10(np.abs(py[fam.nominal])),
    }
    return sens, curves


def evaluate_design(
    controller: IRCController,
    plant_set: PlantSet,
    target_modes: Sequence[int] = (1, 3),
    *,
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    template: ModalFamily | None = None,
    confirmation: tuple[ModalFamily, NDArray[Any]] | None = None,
) -> DesignEvaluation:
    """Judge ``controller`` on every member of ``plant_set`` (sampled and continuous loops).

    Parameters
    ----------
    controller : IRCController
    plant_set : PlantSet
    target_modes : sequence of int
        1-based modes whose attenuation is reported.
    loop : SampledLoop, optional
        Default ``SampledLoop()`` (thesis target: 4 kHz, one sample, Bessel 2.5 kHz).
    options : TuningOptions, optional
        Confirmation size, seed, grids and discretisation.
    template : ModalFamily, optional
        The members on which zero exclusion is established (default the set's design
        template).
    confirmation : (ModalFamily, ndarray of str), optional
        The confirmation members and their kinds (default: the set's vertices and
        ``options.n_check`` random members).

    Returns
    -------
    DesignEvaluation

    References
    ----------
    Thesis sections 5.3-5.4; Barmish (1994), ch. 7.
    """
    from flexpkm.control.tuning import check_target_modes

    o = TuningOptions() if options is None else options
    lp = SampledLoop() if loop is None else loop
    if not isinstance(o, TuningOptions):
        raise InputError(f"options must be a TuningOptions, got {type(o).__name__}")
    if not isinstance(plant_set, PlantSet):
        raise InputError(f"plant_set must be a PlantSet, got {type(plant_set).__name__}")
    targets = check_target_modes(target_modes, plant_set.n_modes)
    check_sample_rate(lp, plant_set, targets)
    dctrl = discretise(controller, lp.fs_hz, o.method)
    tpl = plant_set.design_template() if template is None else template
    g_t = _grids(tpl, lp, targets, o)
    _, mm_t, _ = _fast(g_t, dctrl)
    ex_t = _exact(g_t, controller, dctrl)
    fam, kind = _confirmation(plant_set, o) if confirmation is None else confirmation
    gr = _grids(fam, lp, targets, o)
    ex = _exact(gr, controller, dctrl)
    sens, curves = _sensitivity(gr, controller, dctrl)
    labels, ref_fam = plant_set.reference_members()
    ex_r = _exact(_grids(ref_fam, lp, targets, o), controller, dctrl)
    return DesignEvaluation(
        controller=controller,
        discrete=dctrl,
        plant_set=plant_set,
        loop=lp,
        target_modes=targets,
        family=fam,
        kind=readonly(kind),
        attenuation_db=ex.att,
        peak_freq=ex.att_where,
        closed_loop_peak_db=ex.cl_db,
        open_loop_peak_db=readonly(gr.ol_db),
        attenuation_cont_db=ex.att_cont,
        modulus_margin=ex.margin,
        spectral_radius=ex.rho,
        dc=dc_stability(controller, plant_set),
        template_margin=float(min(np.min(ex_t.margin), np.min(mm_t)))
        if ex_t.rho[tpl.nominal] < 1.0
        else 0.0,
        template_size=tpl.n_plants,
        sensitivity=sens,
        curves=curves,
        reference=(labels, ex_r.att, ex_r.att_cont),
    )


def check_sample_rate(
    loop: SampledLoop, plant_set: PlantSet, targets: Sequence[int], *, name: str = "fs_hz"
) -> None:
    """Every target mode of the set's vertices must lie below the Nyquist frequency.

    ``name`` is the argument named in the error (the CLI passes ``--fs-hz``).
    """
    v = plant_set.vertices()
    f_max = float(np.max(v.omega[:, [t - 1 for t in targets]])) / (2 * np.pi)
    if loop.fs_hz <= 2 * f_max:
        raise InputError(
            f"{name} must be > 2 x the highest targeted natural frequency of the set "
            f"({2 * f_max:.1f} Hz), got {loop.fs_hz:g}"
        )


# --------------------------------------------------------------------------- tuning


def _g_x(scheme: str, g0: float, K: float) -> float:
    if scheme == "standard-irc":
        return g0
    if scheme == "modified-irc":
        return g0 / (1.0 + K * g0)
    return K * g0 / (1.0 + K * g0)


#: Bounds of ``log(K G0)`` in the search (the resonance-shifted scheme: from 1e-6).
_LOG_KG_MIN, _LOG_KG_MAX = float(np.log(1e-4)), float(np.log(20.0))
_LOG_KG_MIN_RS = float(np.log(1e-6))


def _gains(scheme: str, u: NDArray[Any], g0: float) -> tuple[Any, Any, Any]:
    """``(K, k_int, p_eq)`` from ``u = (log lambda, log p_eq[, v])`` (any leading shape).

    ``K G0 = exp(v)`` for the resonance-shifted scheme (``K > 0``: its law is
    ``K (1 + C_eq)``) and ``exp(v) - 1e-4`` for the modified one, so that its lower bound
    ``K = 0`` is the standard scheme exactly (the modified family contains it).
    """
    lam, p_eq = np.exp(u[..., 0]), np.exp(u[..., 1])
    if scheme == "standard-irc":
        K = np.zeros_like(lam)
    elif scheme == "modified-irc":
        K = np.maximum(np.exp(u[..., 2]) - np.exp(_LOG_KG_MIN), 0.0) / g0
    else:
        K = np.exp(u[..., 2]) / g0
    return K, lam * p_eq * (1.0 + K * g0) / g0, p_eq


def _controller(scheme: str, u: NDArray[Any], g0: float, dc_margin: float) -> IRCController:
    """IRC of ``scheme`` from ``u = log(lambda, p_eq[, K])`` with the canonical feed-through
    ``delta = -(1 + dc_margin) max G_x(0)`` (then ``p >= 0`` while ``lambda <= 1/(1 +
    dc_margin)``; beyond, the pure integrator with ``delta = -p_eq / k``)."""
    K, k_int, p_eq = (float(v) for v in _gains(scheme, np.asarray(u, dtype=float), g0))
    k = k_int / K if scheme == "resonance-shifted-irc" else k_int
    delta = -(1.0 + dc_margin) * _g_x(scheme, g0, K)
    if p_eq + k * delta < 0:
        delta = -p_eq / k
    return IRCController.from_feedback(scheme, K, k_int, p_eq, delta)


def _ctrl_coefficients(
    method: str, fs: float, K: Any, k_int: Any, p_eq: Any
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """``(b0, b1, a1)`` of ``C(z) = (b0 + b1 z^-1) / (1 + a1 z^-1)`` for controllers (M,)
    (the closed forms of :func:`flexpkm.control.discretise` for a first-order law)."""
    K, k, p = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (K, k_int, p_eq))
    if method == "zoh":
        e = np.exp(-p / fs)
        g = np.where(p != 0, (1.0 - e) / np.where(p != 0, p, 1.0), 1.0 / fs)
        return -K, K * e + k * g, -e
    cw = np.full_like(p, 2.0 * fs)
    if method == "prewarp":
        corner = p / (2 * np.pi)
        use = (corner > 0) & (corner < 0.45 * fs)
        wp = np.where(use, p, 1.0)
        cw = np.where(use, wp / np.tan(wp / (2 * fs)), cw)
    a1 = (p - cw) / (cw + p)
    g = k / (cw + p)
    return -K + g, -K * a1 + g, a1


def _nominal_radius(gr: _Grids, method: str, K: Any, k_int: Any, p_eq: Any) -> NDArray[Any]:
    """Closed-loop spectral radius of the nominal sampled loop for controllers (M,)."""
    b0, b1, a1 = _ctrl_coefficients(method, gr.loop.fs_hz, K, k_int, p_eq)
    i = gr.family.nominal
    m = b0.size
    A = first_order_loop_matrices(
        np.broadcast_to(gr.sp.poles[i], (m, gr.sp.poles.shape[1])),
        np.broadcast_to(gr.sp.gain_m[i], (m, gr.sp.gain_m.shape[1])),
        np.full(m, float(gr.sp.direct_m[i])),
        b0,
        b1,
        a1,
        gr.loop.delay_samples,
    )
    out: NDArray[Any] = np.max(np.abs(np.linalg.eigvals(A)), axis=1)
    return out


def _fast_batch(
    gr: _Grids, method: str, K: Any, k_int: Any, p_eq: Any
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """:func:`_fast` for the laws ``(K, k_int, p_eq)`` ``(M,)`` discretised by ``method``."""
    return _fast_coeffs(gr, *_ctrl_coefficients(method, gr.loop.fs_hz, K, k_int, p_eq))


@dataclass(frozen=True)
class RobustDesign:
    """Result of :func:`tune_robust`.

    Attributes
    ----------
    controller : IRCController
    evaluation : DesignEvaluation
        The design judged over the set (confirmation sample, exact peaks).
    target_modes : tuple of int
    attainable : dict of int to bool
        Whether each target mode can be attenuated by ``attainable_db`` at this rate.
    best_alone_db : dict of int to float
        Each target mode's best worst-case sampled attenuation when tuned alone [dB].
    objective_db : float
        Worst-case (template) attenuation of the tuned modes the design reached [dB].
    rounds : int
        Template enlargements.
    n_evaluations : int
        Controller evaluations of the optimiser.
    n_computed : int
        How many of them were computed: a controller evaluated again on the same grids
        (the coarse grid screened for each target mode, a compass poll point visited
        before) is taken from a memo.
    notes : tuple of str
    tuned_modes : tuple of int
        The modes whose worst case was maximised (the others capped).
    joint_db : float
        The best worst case of all attainable modes together [dB].
    """

    controller: IRCController
    evaluation: DesignEvaluation
    target_modes: tuple[int, ...]
    attainable: dict[int, bool]
    best_alone_db: dict[int, float]
    objective_db: float
    rounds: int
    n_evaluations: int
    n_computed: int = 0
    notes: tuple[str, ...] = ()
    tuned_modes: tuple[int, ...] = ()
    joint_db: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the evaluation plus the tuning's own findings."""
        d = self.evaluation.to_dict()
        d["tuning"] = {
            "objective": "maximise the worst-case sampled attenuation over the set of the "
            "attainable target modes, subject to lambda <= 1/(1 + dc_margin), |1 + L| >= "
            "modulus_margin from margin_from_fs x fs on the template (|1 + L| >= (1 - "
            "lambda_max)/2 below), unattainable targets amplified "
            "by at most max_amplification_db",
            "attainable": {f"mode{m}": v for m, v in self.attainable.items()},
            "best_alone_db": {f"mode{m}": v for m, v in self.best_alone_db.items()},
            "tuned_modes": list(self.tuned_modes),
            "objective_db": self.objective_db,
            "attainable_modes_together_db": None
            if not np.isfinite(self.joint_db)
            else self.joint_db,
            "rounds": self.rounds,
            "n_evaluations": self.n_evaluations,
        }
        d["notes"] = list(self.notes)
        return d


class _Problem:
    """The tuning problem on fixed grids: ``u = log(lambda, p_eq[, K])``, the DC condition
    a bound on ``lambda``; the template's worst-case attenuation in epigraph form."""

    def __init__(
        self,
        gr: _Grids,
        scheme: str,
        g0: float,
        o: TuningOptions,
        objective: Sequence[int],
        capped: Sequence[int],
    ) -> None:
        self.gr, self.scheme, self.g0, self.o = gr, scheme, g0, o
        self.obj = [gr.targets.index(m) for m in objective]
        self.cap = [gr.targets.index(m) for m in capped]
        self.n_eval = 0
        self.m_low = 0.5 * (1.0 - o.lambda_max)
        w1 = float(np.min(gr.family.omega[:, 0]))
        w_hi = float(np.max(gr.family.omega[:, max(gr.targets) - 1]))
        n = 2 if scheme == "standard-irc" else 3
        k_min = _LOG_KG_MIN_RS if scheme == "resonance-shifted-irc" else _LOG_KG_MIN
        lo = [np.log(1e-3 * o.lambda_max), np.log(0.02 * w1), k_min]
        hi = [np.log(o.lambda_max), np.log(min(50.0 * w_hi, 0.4 * gr.loop.nyquist)), _LOG_KG_MAX]
        self.lb, self.ub = np.array(lo[:n]), np.array(hi[:n])
        # per-controller summaries, shared by every problem on these grids (tune_robust
        # screens the same coarse grid for each target mode and for all of them)
        self._memo = gr.memo.setdefault((scheme, g0, o.method), {})

    def batch(self, u: NDArray[Any]) -> tuple[NDArray[Any], ...]:
        """Estimates of the controllers ``u (M, n)``: the worst case over the grids' plants
        of each target's attenuation ``(M, nt)``, of the two modulus margins ``(M,)``, and
        the nominal spectral radius ``(M,)``.  A controller already evaluated on these
        grids is not evaluated again (the same numbers, from the memo)."""
        u = np.asarray(u, dtype=float)
        self.n_eval += u.shape[0]
        keys = [row.tobytes() for row in u]
        got = {k: self._memo[k] for k in keys if k in self._memo}
        new = list(dict.fromkeys(k for k in keys if k not in got))
        if new:
            rows = np.array([keys.index(k) for k in new])
            K, k, p = _gains(self.scheme, u[rows], self.g0)
            att, mm, ml = _fast_batch(self.gr, self.o.method, K, k, p)
            rho = _nominal_radius(self.gr, self.o.method, K, k, p)
            summ = (np.min(att, axis=1), np.min(mm, axis=1), np.min(ml, axis=1), rho)
            if len(self._memo) + len(new) > _MEMO_SIZE:
                self._memo.clear()
            for i, key in enumerate(new):
                got[key] = self._memo[key] = tuple(v[i] for v in summ)
            self.gr.n_computed += len(new)
        return tuple(np.array([got[k][q] for k in keys]) for q in range(4))

    def score(self, att: Any, mm: Any, ml: Any, rho: Any) -> tuple[NDArray[Any], NDArray[Any]]:
        """Objective and feasibility of the summaries of :meth:`batch` (a minimum over the
        plants is below a bound iff some plant is)."""
        o = self.o
        obj = np.min(att[:, self.obj], axis=-1) if self.obj else np.zeros(att.shape[0])
        ok = mm >= o.modulus_margin * (1 - 1e-6)
        ok &= ml >= self.m_low * (1 - 1e-6)
        ok &= rho < 1.0 - 1e-9
        if self.cap:
            ok &= np.all(att[:, self.cap] >= -o.max_amplification_db - 1e-5, axis=-1)
        return obj, ok

    def evaluate(self, u: NDArray[Any]) -> tuple[NDArray[Any], NDArray[Any]]:
        """Objective and feasibility of the points ``u (M, n)`` (in batches of 64: the grids
        are worked through block by block, so a batch's memory is its results')."""
        step = 64
        objs, oks = [], []
        for j in range(0, u.shape[0], step):
            ob, ok = self.score(*self.batch(u[j : j + step]))
            objs.append(ob)
            oks.append(ok)
        return np.concatenate(objs), np.concatenate(oks)

    def polish(self, u0: NDArray[Any], v0: float) -> tuple[NDArray[Any], float]:
        """Compass search from the feasible ``u0``: poll ``u +- h e_i`` (all at once), move
        to the best feasible poll point that improves by more than 1e-6 dB, else halve
        ``h``; stop at ``h < 1e-3`` (log units: 0.1 % in the gains).  Infeasible points are
        rejected (extreme barrier); comparisons with a threshold make the path insensitive
        to rounding."""
        n = u0.size
        u, v = np.clip(u0, self.lb, self.ub), v0
        h = np.full(n, 0.5 * np.log(2.0))
        eye = np.eye(n)
        for _ in range(400):
            if np.all(h < 1e-3):
                break
            pts = np.clip(np.vstack([u + h * eye, u - h * eye]), self.lb, self.ub)
            ob, ok = self.evaluate(pts)
            gain = np.where(ok, ob - v, -np.inf)
            j = int(np.argmax(gain))
            if gain[j] > 1e-6:
                u, v = pts[j], float(ob[j])
            else:
                h = h / 2.0
        return u, v

    def grid(self) -> tuple[NDArray[Any], tuple[int, ...]]:
        """The deterministic coarse grid of ``u`` the search starts from (lambda at 0.1 .. 1
        of its maximum, p_eq and K log-spaced over their bounds) and its lattice shape."""
        lam = np.log(np.linspace(0.1, 1.0, 7) * self.o.lambda_max)
        axes = [lam, np.linspace(self.lb[1], self.ub[1], 16)]
        if self.lb.size == 3:
            axes.append(np.linspace(self.lb[2], self.ub[2], 7))
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1), tuple(a.size for a in axes)


def _lattice_maxima(obj: NDArray[Any], ok: NDArray[Any], shape: tuple[int, ...]) -> NDArray[Any]:
    """Indices of the feasible grid points at least as good as every feasible lattice
    neighbour (one per basin), best first."""
    v = np.where(ok, obj, -np.inf).reshape(shape)
    best = np.ones(shape, dtype=bool)
    for ax in range(len(shape)):
        for step in (1, -1):
            nb = np.roll(v, step, axis=ax)
            edge = [slice(None)] * len(shape)
            edge[ax] = slice(0, 1) if step == 1 else slice(-1, None)
            nb[tuple(edge)] = -np.inf
            best &= v >= nb
    idx = np.flatnonzero(best.ravel() & ok)
    return idx[np.argsort(-obj[idx], kind="stable")]


def _optimise(
    gr: _Grids,
    scheme: str,
    g0: float,
    o: TuningOptions,
    objective: Sequence[int],
    capped: Sequence[int],
    extra: Sequence[NDArray[Any]] = (),
) -> tuple[NDArray[Any], float, int]:
    """Best feasible ``u``: a coarse grid (and ``extra`` points) screened at once, compass
    search from the three best feasible ones; ``(u, objective estimate, evaluations)``."""
    prob = _Problem(gr, scheme, g0, o, objective, capped)
    grid, shape = prob.grid()
    obj, ok = prob.evaluate(grid)
    starts = [grid[j] for j in _lattice_maxima(obj, ok, shape)[:3]]
    n_std = 0
    if scheme != "standard-irc":
        # the shifted schemes contain the standard one (K -> 0): start from its optimum too
        u_std, _, n_std = _optimise(gr, "standard-irc", g0, o, objective, capped)
        extra = [*extra, np.array([*u_std, -np.inf])]
    if extra:
        ex = np.clip(np.array(extra), prob.lb, prob.ub)
        _, e_ok = prob.evaluate(ex)
        starts += [ex[j] for j in np.flatnonzero(e_ok)]
    if not starts:
        # nothing feasible: the weakest controller of the grid (lowest lambda, then K)
        u = grid[np.lexsort(tuple(grid[:, k] for k in range(grid.shape[1] - 1, -1, -1)))[0]]
        return u, float(prob.evaluate(u[None])[0][0]), prob.n_eval
    v0 = prob.evaluate(np.array(starts))[0]
    keep = [u0 for u0, v in zip(starts, v0, strict=True) if v >= np.max(v0) - 1.0]
    best_u, best_v = starts[int(np.argmax(v0))], -np.inf
    for u0 in keep:
        u, v = prob.polish(u0, float(prob.evaluate(u0[None])[0][0]))
        if v > best_v + 1e-6:
            best_u, best_v = u, v
    return best_u, best_v, prob.n_eval + n_std


def tune_robust(
    plant_set: PlantSet,
    scheme: str = "modified-irc",
    target_modes: Sequence[int] = (1, 3),
    *,
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    template: ModalFamily | None = None,
) -> RobustDesign:
    """Tune one IRC scheme for the worst-case SAMPLED attenuation over a plant set.

    Parameters
    ----------
    plant_set : PlantSet
        The set the design must hold on (e.g. :func:`flexpkm.control.table51_box`).
    scheme : {"standard-irc", "resonance-shifted-irc", "modified-irc"}
    target_modes : sequence of int
        1-based modes (thesis: 1 and 3).
    loop : SampledLoop, optional
        The sampled loop (default ``SampledLoop()``: 4 kHz, one sample, Bessel 2.5 kHz).
    options : TuningOptions, optional
    template : ModalFamily, optional
        Members of the set to tune on first (default :meth:`PlantSet.design_template`).

    Returns
    -------
    RobustDesign
        Its ``evaluation`` says over which set and how stability is established.

    Notes
    -----
    1. Each target mode is tuned alone; those whose best worst-case attenuation is below
       ``attainable_db`` are *not attainable* at this rate.
    2. The design maximises the worst-case sampled attenuation of the attainable modes
       over the design template (a coarse grid of ``(lambda, p_eq, K)`` screened at
       once, compass search from its three best feasible points), the others capped at
       ``max_amplification_db`` of amplification, subject to the DC condition and the
       modulus margin.
    3. The design is evaluated exactly (refined peaks, eigenvalues) on the vertices and
       ``n_check`` random members; members that break a constraint or fall more than
       0.5 dB below the template's worst case join the template and 2. repeats.

    The optimiser works on cheap fixed-grid estimates that are smooth in the parameters,
    and the plant data enter only through their exact partial-fraction discretisation:
    the result does not depend on how a plant's states are ordered (tested).

    References
    ----------
    Thesis section 5.4.1; Kolda, Lewis, Torczon (2003); see the module docstring.
    """
    from flexpkm.control.tuning import check_target_modes

    check_choice("scheme", scheme, SCHEMES)
    o = TuningOptions() if options is None else options
    if not isinstance(o, TuningOptions):
        raise InputError(f"options must be a TuningOptions, got {type(o).__name__}")
    lp = SampledLoop() if loop is None else loop
    if not isinstance(plant_set, PlantSet):
        raise InputError(f"plant_set must be a PlantSet, got {type(plant_set).__name__}")
    targets = check_target_modes(target_modes, plant_set.n_modes)
    check_sample_rate(lp, plant_set, targets)
    g0 = plant_set.dc_gain_bound().value
    if template is None:
        template = plant_set.design_template()
    elif not isinstance(template, ModalFamily) or template.n_modes != plant_set.n_modes:
        raise InputError("template must be a ModalFamily of the set's members")
    template.require_collocated("tune_robust")
    n_eval = 0
    gr = _grids(template, lp, targets, o)
    used = {id(gr): (gr, gr.n_computed)}  # grids the optimiser ran on, their memo misses
    best_alone: dict[int, float] = {}
    alone_x: list[NDArray[Any]] = []
    for m in targets:
        x, v, ne = _optimise(gr, scheme, g0, o, [m], [])
        best_alone[m] = v
        alone_x.append(x)
        n_eval += ne
    attainable = {m: best_alone[m] >= o.attainable_db for m in targets}
    objective = [m for m in targets if attainable[m]]
    capped = [m for m in targets if not attainable[m]]
    notes: list[str] = []
    if not objective:
        objective, capped = list(targets), []
        notes.append(
            f"no target mode can be attenuated by {o.attainable_db:g} dB at {lp.fs_hz:g} Hz; "
            "the design maximises the worst of them"
        )
    starts = list(alone_x)
    x, v, ne = _optimise(gr, scheme, g0, o, objective, capped, starts)
    n_eval += ne
    joint_db = float(v)
    if len(objective) > 1 and v < o.attainable_db:
        # the attainable modes cannot be attenuated together: the first target mode (the
        # caller's priority) is tuned, the others capped
        notes.append(
            f"modes {', '.join(str(m) for m in objective)} cannot be attenuated together by "
            f"{o.attainable_db:g} dB (best worst case of them {v:.2f} dB; alone "
            + ", ".join(f"{best_alone[m]:.2f}" for m in objective)
            + f" dB): mode {objective[0]} is tuned first, the others amplified by at most "
            f"{o.max_amplification_db:g} dB"
        )
        objective, capped = [objective[0]], [m for m in targets if m != objective[0]]
        starts.append(x)
        x, v, ne = _optimise(gr, scheme, g0, o, objective, capped, starts)
        n_eval += ne
    fam_c, kind_c = _confirmation(plant_set, o)
    gc = _grids(fam_c, lp, targets, o)
    j_obj = [targets.index(m) for m in objective]
    passed: list[tuple[float, int, NDArray[Any], ModalFamily]] = []
    rounds = 0
    while True:
        c = _controller(scheme, x, g0, o.dc_margin)
        ex = _exact(gc, c, discretise(c, lp.fs_hz, o.method))
        bad_stab = (ex.margin_hi < o.modulus_margin * 0.98) | (ex.rho >= 1.0)
        worst_att = np.min(ex.att[:, j_obj], axis=1)
        bad = bad_stab | (worst_att < v - 0.5)
        if not np.any(bad_stab):
            passed.append((float(np.min(worst_att)), -rounds, x, template))
        if not np.any(bad) or rounds >= o.max_rounds:
            break
        rounds += 1
        key = np.where(bad, worst_att - 1e3 * bad_stab, np.inf)
        add = [int(i) for i in np.argsort(key, kind="stable")[: min(16, int(np.sum(bad)))]]
        template = template.concatenate(_pick(fam_c, add))
        gr = _grids(template, lp, targets, o)
        used.setdefault(id(gr), (gr, gr.n_computed))
        x, v, ne = _optimise(gr, scheme, g0, o, objective, capped, [x, *alone_x])
        n_eval += ne
    if passed:
        _, _, x, template = max(passed, key=lambda t: (t[0], t[1]))
    else:
        notes.append(
            f"after {rounds} rounds the design still breaks the sampled-loop constraints "
            "on members of the confirmation sample (see stability)"
        )
    ctrl = _controller(scheme, x, g0, o.dc_margin)
    ev = evaluate_design(
        ctrl, plant_set, targets, loop=lp, options=o, template=template,
        confirmation=(fam_c, kind_c),
    )  # fmt: skip
    for m in capped:
        notes.append(
            f"mode {m} cannot be attenuated at {lp.fs_hz:g} Hz (best worst-case "
            f"{best_alone[m]:.2f} dB alone, below {o.attainable_db:g} dB): see "
            "lowest_sample_rate"
        )
    return RobustDesign(
        controller=ctrl,
        evaluation=ev,
        target_modes=targets,
        attainable=attainable,
        best_alone_db=best_alone,
        objective_db=float(v),
        rounds=rounds,
        n_evaluations=n_eval,
        n_computed=sum(g.n_computed - c0 for g, c0 in used.values()),
        notes=tuple(notes),
        tuned_modes=tuple(objective),
        joint_db=joint_db,
    )


@dataclass(frozen=True)
class SampleRateResult:
    """Result of :func:`lowest_sample_rate`.

    Attributes
    ----------
    mode : int
    fs_hz : float
        Lowest sample rate found at which ``mode`` reaches ``attainable_db`` (NaN if none
        up to ``fs_max_hz``) [Hz], to ``rtol``.
    scheme : str
        The scheme tuned.
    best_db : float
        The mode's best worst-case attenuation there (tuned alone) [dB].
    loop : SampledLoop
        The loop at that rate.
    aa_follows_fs : bool
        Whether the anti-aliasing cut-off was scaled with the rate.
    """

    mode: int
    fs_hz: float
    best_db: float
    loop: SampledLoop
    aa_follows_fs: bool
    scheme: str = "standard-irc"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "mode": self.mode,
            "scheme": self.scheme,
            "lowest_fs_hz": None if not np.isfinite(self.fs_hz) else self.fs_hz,
            "best_worst_case_db": self.best_db,
            "aa_cutoff_hz": self.loop.aa_cutoff_hz,
            "aa_follows_fs": self.aa_follows_fs,
        }


def _rate_loop(loop: SampledLoop, fs: float, follow: bool) -> SampledLoop:
    if follow and loop.aa_cutoff_hz is not None:
        return loop.with_(fs_hz=fs, aa_cutoff_hz=loop.aa_cutoff_hz * fs / loop.fs_hz)
    return loop.with_(fs_hz=fs)


def lowest_sample_rate(
    plant_set: PlantSet,
    mode: int,
    scheme: str = "standard-irc",
    *,
    loop: SampledLoop | None = None,
    options: TuningOptions | None = None,
    fs_max_hz: float | None = None,
    aa_follows_fs: bool = True,
    rtol: float = 0.02,
) -> SampleRateResult:
    """Lowest sample rate at which ``mode`` can be attenuated by ``attainable_db``.

    The mode is tuned alone on the design template (:func:`tune_robust`'s step 1) at
    rates ``fs 2^(k/4)`` up to ``fs_max_hz`` (default 16 ``fs``); between the first rate
    that attains and the one below it, bisection to ``rtol``.  Attainability is NOT
    monotone in the rate in general (IRC damps by positive feedback through the
    controller's lag, which a moderate loop delay can help), so the ladder looks at every
    step and the bisection is confined to the last one.

    Parameters
    ----------
    plant_set, mode, scheme
        The set, the 1-based target mode and the scheme (the modified scheme contains the
        standard one, so its rate is never higher).
    loop : SampledLoop, optional
        The loop whose rate is raised (its delay in samples is kept).
    options : TuningOptions, optional
    fs_max_hz : float, optional
    aa_follows_fs : bool
        Scale the anti-aliasing cut-off with the rate (the same acquisition clocked
        faster).  False keeps the filter (the thesis's 2.5 kHz SCXI filter alone lags
        ~40 deg at 826 Hz).
    rtol : float
        Relative resolution of the rate.

    References
    ----------
    Thesis section 5.4.2.
    """
    from flexpkm.control.tuning import check_target_modes

    check_choice("scheme", scheme, SCHEMES)
    (m,) = check_target_modes([mode], plant_set.n_modes, "mode")
    o = TuningOptions() if options is None else options
    lp = SampledLoop() if loop is None else loop
    hi = 16.0 * lp.fs_hz if fs_max_hz is None else check_real("fs_max_hz", fs_max_hz, lo=lp.fs_hz)
    tol = check_real("rtol", rtol, lo=1e-4, hi=0.5)
    g0 = plant_set.dc_gain_bound().value
    template = plant_set.design_template()

    def best(fs: float) -> float:
        gr = _grids(template, _rate_loop(lp, fs, aa_follows_fs), (m,), o)
        return _optimise(gr, scheme, g0, o, [m], [])[1]

    n_steps = max(int(np.ceil(4 * np.log2(hi / lp.fs_hz) - 1e-9)), 0)
    ladder = [min(lp.fs_hz * 2.0 ** (k / 4), hi) for k in range(n_steps + 1)]
    prev, b = lp.fs_hz, best(lp.fs_hz)
    if b >= o.attainable_db:
        return SampleRateResult(m, lp.fs_hz, b, lp, aa_follows_fs, scheme)
    for fs in ladder[1:]:
        b = best(fs)
        if b >= o.attainable_db:
            lo_f, hi_f, b_hi = prev, fs, b
            while hi_f / lo_f > 1.0 + tol:
                mid = float(np.sqrt(lo_f * hi_f))
                bm = best(mid)
                if bm >= o.attainable_db:
                    hi_f, b_hi = mid, bm
                else:
                    lo_f = mid
            return SampleRateResult(
                m, hi_f, b_hi, _rate_loop(lp, hi_f, aa_follows_fs), aa_follows_fs, scheme
            )
        prev = fs
    return SampleRateResult(
        m, float("nan"), b, _rate_loop(lp, hi, aa_follows_fs), aa_follows_fs, scheme
    )

"""Exact free vibration of multi-segment Euler–Bernoulli beams.

:func:`solve_modes` runs in named phases over :class:`_Bracket` values:

1. *bracket* — an upper bound with at least the wanted number of frequencies below it,
   then bisection on the Wittrick–Williams count (:mod:`flexpkm.beams.counting`) until
   every root has its own bracket, and each bracket is narrow enough (``hi <= 1.5 lo``)
   for one solution basis per segment;
2. *refine* — a bracketed Illinois iteration on the determinant of the pole-free,
   overflow-free boundary and continuity matrix (:mod:`flexpkm.beams._characteristic`),
   all brackets at once;
3. *verify* — the count just below and just above every root;
4. *null vectors* — the segment coefficients of every mode;
5. *normalise* — mass normalisation and sign (:mod:`flexpkm.beams.modes`).

References
----------
Thesis ch. 2.1.4 (exact frequency equations of a link with a platform mass, eq. 2.41–2.42)
and ch. 4.1 (stepped beam).  W. H. Wittrick and F. W. Williams, "A general algorithm for
computing natural frequencies of elastic structures", Q. J. Mech. Appl. Math. 24 (1971)
263–284.  R. D. Blevins, *Formulas for Natural Frequency and Mode Shape* (1979), Table 8-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, check_real, readonly
from flexpkm.beams._characteristic import (
    CharData,
    coefficient_matrices,
    null_vectors,
    polish,
)
from flexpkm.beams.beam import Beam
from flexpkm.beams.counting import (
    _count_data,
    _count_extended,
    _count_many,
    _CountData,
    count_below,
)
from flexpkm.beams.modes import BeamModes, _normalised, _rigid_basis
from flexpkm.errors import ConvergenceError, InputError, RootCountError

Array = NDArray[np.float64]

#: Accepted range of the beam's length [m] and frequency scale sqrt(EI / (m L^4)) [rad/s]:
#: far beyond any physical beam, but inside it omega^2, L^3 and the DSM entries stay
#: representable in double precision.
_LENGTH_RANGE = (1e-30, 1e30)
_OMEGA_RANGE = (1e-60, 1e60)
#: Relative offsets at which a root is checked against the count (see _verify).
_CHECK_OFFSETS = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4)


@dataclass(frozen=True, eq=False)
class _Bracket:
    """A frequency interval ``[lo, hi]`` [rad/s] and what is known at its ends.

    ``below`` and ``above`` are the Wittrick–Williams counts at ``lo`` and ``hi``; the
    bracket isolates mode number ``above`` when ``above == below + 1``.  Once a basis is
    chosen (``krylov``, per segment, at ``hi``), ``f_lo`` and ``f_hi`` are the
    characteristic determinants at the ends.
    """

    lo: float
    hi: float
    below: int
    above: int
    krylov: NDArray[np.bool_] | None = None
    f_lo: float = math.nan
    f_hi: float = math.nan

    @property
    def mid(self) -> float:
        """The midpoint [rad/s]."""
        return 0.5 * (self.lo + self.hi)


def _check_scales(beam: Beam) -> None:
    L = beam.length
    w_ref = min(math.sqrt(s.EI / s.mass_per_length) for s in beam.segments) / L / L
    for name, v, unit, (lo, hi) in (
        ("length", L, "m", _LENGTH_RANGE),
        ("frequency scale sqrt(EI / (m L^4))", w_ref, "rad/s", _OMEGA_RANGE),
    ):
        if not lo <= v <= hi:
            raise InputError(
                f"beam {name} = {v:.3g} {unit} is outside [{lo:g}, {hi:g}]: rescale the "
                "units (the solver works in double precision)"
            )


def _upper_bound(beam: Beam, target: int) -> tuple[float, int]:
    """A frequency [rad/s] with at least ``target`` natural frequencies below, and its count.

    Starts from the ``target + 1``-th pinned–pinned frequency of the mean uniform beam
    (times 1.0813) and doubles until the count reaches ``target``.
    """
    L = beam.length
    EIm = float(np.mean([s.EI for s in beam.segments]))
    mm = float(np.mean([s.mass_per_length for s in beam.segments]))
    w_hi = 1.0813 * ((target + 1) * math.pi / L) ** 2 * math.sqrt(EIm / mm)
    c_hi = count_below(beam, w_hi)
    for _ in range(200):
        if c_hi >= target:
            return w_hi, c_hi
        w_hi *= 2.0
        c_hi = count_below(beam, w_hi)
    raise ConvergenceError(  # pragma: no cover - physically impossible for finite springs
        f"could not bracket {target} natural frequencies"
    )


def _isolate(
    beam: Beam, counts: _CountData, n_rigid: int, target: int, max_bisections: int
) -> list[_Bracket]:
    """Brackets of the modes ``n_rigid + 1 .. target``, one root in each, by mode number.

    Bisection of every unresolved interval, all midpoints of one level counted in one
    batched call (the intervals and midpoints are those of a depth-first bisection; only
    the order of the counts differs).
    """
    w_hi, c_hi = _upper_bound(beam, target)
    found: list[_Bracket] = []
    level = [_Bracket(0.0, w_hi, n_rigid, c_hi)]
    depth = 0
    while level:
        todo = []
        for b in level:
            if b.below >= target or b.above == b.below:
                continue
            if b.above - b.below == 1:
                found.append(b)
                continue
            if depth > max_bisections:
                raise ConvergenceError(
                    f"natural frequencies {b.below + 1}..{b.above} could not be separated "
                    f"near {b.hi:.17g} rad/s (repeated or nearly repeated roots)"
                )
            todo.append(b)
        if not todo:
            break
        mids = [b.mid for b in todo]
        cmids = _count_many(counts, np.array(mids))
        level = []
        for b, mid, cmid in zip(todo, mids, cmids, strict=True):
            level.append(_Bracket(b.lo, mid, b.below, int(cmid)))
            level.append(_Bracket(mid, b.hi, int(cmid), b.above))
        depth += 1
    return sorted(found, key=lambda b: b.above)


def _narrow(counts: _CountData, brackets: list[_Bracket], max_bisections: int) -> list[_Bracket]:
    """Bisect every bracket until ``hi <= 1.5 lo`` (one basis per segment suits it).

    All brackets still too wide are counted in one batched call per step.
    """
    lo = np.array([b.lo for b in brackets])
    hi = np.array([b.hi for b in brackets])
    above = np.array([b.above for b in brackets])
    for _ in range(max_bisections):
        active = np.flatnonzero(~((lo > 0) & (hi <= 1.5 * lo)))
        if not active.size:
            break
        mid = 0.5 * (lo[active] + hi[active])
        up = _count_many(counts, mid) >= above[active]
        hi[active[up]] = mid[up]
        lo[active[~up]] = mid[~up]
    return [replace(b, lo=float(a), hi=float(c)) for b, a, c in zip(brackets, lo, hi, strict=True)]


def _with_sign_change(beam: Beam, char: CharData, brackets: list[_Bracket]) -> list[_Bracket]:
    """Choose the basis of every bracket at ``hi`` and evaluate the determinant at its ends.

    A root that sits on a bracket end to rounding leaves no sign change: the bracket is
    then widened by a hair (relative 1e-9, up to three times) where the count allows it.

    Raises
    ------
    ConvergenceError
        If a bracket reaches down to zero (a near-rigid mode below double precision).
    RootCountError
        If the determinant does not change sign over a bracket of one counted root.
    """
    for b in brackets:
        if b.lo <= 0.0:
            raise ConvergenceError(
                f"natural frequency {b.above} lies below {b.hi:.3g} rad/s, too close to zero "
                "to resolve in double precision (a near-rigid mode: an end spring this soft, "
                "or an end mass this heavy, is best modelled as absent / as a locked end)"
            )
    if not brackets:
        return []
    kry = char.krylov_mask(np.array([b.hi for b in brackets]))
    ends = np.array([[b.lo, b.hi] for b in brackets]).ravel()
    dets = np.linalg.det(coefficient_matrices(char, ends, np.repeat(kry, 2, axis=0)))
    out = []
    for i, b in enumerate(brackets):
        k = b.above
        lo, hi, flo, fhi = b.lo, b.hi, float(dets[2 * i]), float(dets[2 * i + 1])

        def f(w: float, mask: NDArray[np.bool_] = kry[i : i + 1]) -> float:
            return float(np.linalg.det(coefficient_matrices(char, np.array([w]), mask)[0]))

        if flo * fhi > 0:
            for _ in range(3):
                lo2, hi2 = lo * (1 - 1e-9), hi * (1 + 1e-9)
                if count_below(beam, hi2) == k:
                    hi, fhi = hi2, f(hi2)
                if lo2 > 0 and count_below(beam, lo2) == k - 1:
                    lo, flo = lo2, f(lo2)
                if flo * fhi <= 0:
                    break
        if flo * fhi > 0:
            raise RootCountError(
                f"mode {k}: the characteristic determinant does not change sign in "
                f"[{lo:.17g}, {hi:.17g}] rad/s although the Wittrick–Williams count says "
                "one root lies there"
            )
        out.append(replace(b, lo=lo, hi=hi, krylov=kry[i], f_lo=flo, f_hi=fhi))
    return out


def _krylov(brackets: list[_Bracket]) -> NDArray[np.bool_]:
    """The basis masks of the brackets, ``(n_brackets, n_segments)``."""
    return np.array([b.krylov for b in brackets], dtype=bool)


def _refine(char: CharData, brackets: list[_Bracket], rtol: float) -> Array:
    """The root in every bracket (Illinois on the determinant, all brackets at once)."""
    if not brackets:
        return np.zeros(0)
    return polish(
        char,
        np.array([b.lo for b in brackets]),
        np.array([b.hi for b in brackets]),
        np.array([b.f_lo for b in brackets]),
        np.array([b.f_hi for b in brackets]),
        _krylov(brackets),
        rtol,
    )


def _verify(beam: Beam, counts: _CountData, brackets: list[_Bracket], roots: Array) -> None:
    """Count just below and just above every root, inside its isolating bracket.

    Close to a root the count is limited by rounding in the DSM (short, stiff segments give
    entries ~ EI / L_s^3 whose differences carry the small eigenvalue), so the offset grows
    from 1e-8 to 1e-4 until both counts are clear of that noise (or the count is redone in
    extended precision, which resolves it at 1e-8).  The first offset is counted for all
    roots in one batched call; a root that fails it goes through the whole ladder.

    Raises
    ------
    RootCountError
        If no offset gives ``k - 1`` below and ``k`` above root number ``k``.
    """
    eps0 = _CHECK_OFFSETS[0]
    pts = np.array([[r * (1 - eps0), r * (1 + eps0)] for r in roots])
    first = _count_many(counts, pts.ravel()).reshape(-1, 2) if roots.size else pts
    for b, root, (c_lo, c_hi) in zip(brackets, roots, first, strict=True):
        k = b.above
        p_lo, p_hi = root * (1 - eps0), root * (1 + eps0)
        below = int(c_lo) if p_lo > b.lo else k - 1
        above = int(c_hi) if p_hi < b.hi else k
        if below == k - 1 and above == k:
            continue
        for eps in _CHECK_OFFSETS:
            p_lo, p_hi = root * (1 - eps), root * (1 + eps)
            below = count_below(beam, p_lo) if p_lo > b.lo else k - 1
            above = count_below(beam, p_hi) if p_hi < b.hi else k
            if below == k - 1 and above == k:
                break
            if eps == eps0:
                below = _count_extended(beam, p_lo) if p_lo > b.lo else k - 1
                above = _count_extended(beam, p_hi) if p_hi < b.hi else k
                if below == k - 1 and above == k:
                    break
        else:
            raise RootCountError(
                f"root {root:.17g} rad/s was meant to be natural frequency number {k} but "
                f"the Wittrick–Williams count gives {below} below and {above} above it "
                "(offsets 1e-8 ... 1e-4)"
            )


def _modes(
    beam: Beam, char: CharData, brackets: list[_Bracket], roots: Array, rigid: Array
) -> BeamModes:
    """Segment coefficients from the null vectors at the roots; the mass-normalised modes."""
    n_modes, ns = roots.size, beam.n_segments
    kry = _krylov(brackets).reshape(n_modes, ns)
    coefs = np.zeros((n_modes, ns, 4))
    if n_modes:
        coefs[:] = null_vectors(coefficient_matrices(char, roots, kry)).reshape(n_modes, ns, 4)
    raw = BeamModes(
        omega=readonly(np.array(roots, dtype=float)),
        rigid_modes=rigid.shape[1],
        beam=beam,
        _coef=coefs,
        _beta=readonly(char.betas(roots)),
        _krylov=readonly(kry),
        _rigid=readonly(rigid),
    )
    return _normalised(raw)


def solve_modes(
    beam: Beam,
    n_modes: int,
    *,
    rtol: float = 1e-15,
    max_bisections: int = 200,
    check_count: bool = True,
) -> BeamModes:
    """Natural frequencies and mass-normalised mode shapes of a multi-segment beam.

    Parameters
    ----------
    beam : Beam
        The beam.
    n_modes : int
        Number of flexible modes wanted (1 … 1000); rigid-body modes are reported
        separately.
    rtol : float
        Relative width of the final root bracket, 1e-15 … 1e-3.
    max_bisections : int
        Bisection steps allowed to isolate and narrow the root brackets, 20 … 10000.
    check_count : bool
        Verify every root with the Wittrick–Williams count just below and above it: at
        relative offsets of 1e-8, re-counted in extended precision if the double-precision
        count is noisy there, then up to 1e-4 inside its bracket.

    Returns
    -------
    BeamModes

    Raises
    ------
    InputError
        For a bad argument or a beam whose scales double precision cannot hold.
    RootCountError
        If a root does not agree with the Wittrick–Williams count.
    ConvergenceError
        If two frequencies cannot be separated by bisection.

    References
    ----------
    Wittrick & Williams (1971); thesis ch. 2.1.4, eq. (2.41)–(2.42).
    """
    if not isinstance(beam, Beam):
        raise InputError(f"beam must be a Beam, got {type(beam).__name__}")
    n_modes = check_int("n_modes", n_modes, lo=1, hi=1000)
    rtol = check_real("rtol", rtol, lo=1e-15, hi=1e-3)
    max_bisections = check_int("max_bisections", max_bisections, lo=20, hi=10_000)
    if not isinstance(check_count, bool):
        raise InputError(f"check_count must be True or False, got {check_count!r}")
    _check_scales(beam)
    rigid = _rigid_basis(beam)
    n_rigid = rigid.shape[1]
    counts, char = _count_data(beam), CharData.of(beam)
    brackets = _isolate(beam, counts, n_rigid, n_rigid + n_modes, max_bisections)
    brackets = _narrow(counts, brackets, max_bisections)
    brackets = _with_sign_change(beam, char, brackets)
    roots = _refine(char, brackets, rtol)
    if check_count:
        _verify(beam, counts, brackets, roots)
    return _modes(beam, char, brackets, roots, rigid)


__all__ = ["solve_modes"]

"""The thesis's admissible shape functions of a PKM link as named objects.

A link of the 3×PPRS machine runs from the revolute joint (x = 0) to the spherical joint
on the moving platform (x = L).  In the plane of the revolute joint the link is pinned at
x = 0; out of that plane it is clamped.  The platform end carries the point mass
``M = r m_link`` and rotary inertia ``J = j m_link L^2`` (its rotation is otherwise free,
the joint being spherical), where the mass ratio is

    r = (m_platform + m_spindle) / (n m_link)        (thesis section 2.1.4)

and ``j`` (default 0) is the rotary-inertia ratio.  The eight families are

=================  ============  =========  =====================================
name               plane         x = 0      x = L
=================  ============  =========  =====================================
``pinned-free``    in-plane      pinned     free (one rigid rotation about the pin)
``pinned-pinned``  in-plane      pinned     pinned
``pinned-fixed``   in-plane      pinned     fixed
``pinned-mass``    in-plane      pinned     mass r, inertia j (one rigid rotation)
``fixed-free``     out-of-plane  fixed      free
``fixed-pinned``   out-of-plane  fixed      pinned
``fixed-fixed``    out-of-plane  fixed      fixed
``fixed-mass``     out-of-plane  fixed      mass r, inertia j
=================  ============  =========  =====================================

The classical families do not depend on r or j (that is their point in the thesis); only
the ``-mass`` families do.  Everything is expressed through the frequency parameter
``beta L`` with ``(beta L)^4 = omega^2 m L^4 / EI``.

References
----------
Thesis ch. 2.1.4, eq. (2.37)–(2.42) and Figs 2.7–2.10.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import (
    check_array,
    check_int,
    check_nonnegative,
    check_positive,
    describe,
    readonly,
)
from flexpkm.beams._dsm import assemble, clamped_count, negative_count, segment_dsm_terms
from flexpkm.beams._special import KRYLOV_MAX, basis, exp_basis
from flexpkm.beams.beam import Beam, EndCondition, Segment
from flexpkm.beams.modes import BeamModes
from flexpkm.beams.solver import solve_modes
from flexpkm.errors import InputError, RootCountError

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

#: Largest mass ratio accepted by :func:`shape_sweep` (the r -> inf limit is the locked end).
MAX_RATIO = 1e12


@dataclass(frozen=True)
class LinkProperties:
    """Uniform link: length, bending stiffness and mass per length.

    Parameters
    ----------
    length : float
        L [m].
    EI : float
        Bending stiffness [N m^2].
    mass_per_length : float
        m = rho A [kg/m].
    """

    length: float
    EI: float
    mass_per_length: float

    def __post_init__(self) -> None:
        for name in ("length", "EI", "mass_per_length"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))

    @property
    def mass(self) -> float:
        """Link mass m L [kg]."""
        return self.mass_per_length * self.length

    @property
    def omega_scale(self) -> float:
        """``sqrt(EI / (m L^4))`` [rad/s]: ``omega = (beta L)^2 * omega_scale``."""
        return math.sqrt(self.EI / self.mass_per_length) / self.length / self.length

    def omega(self, beta_l: ArrayLike) -> Array:
        """Natural frequency [rad/s] from the frequency parameter ``beta L``."""
        return np.asarray(check_array("beta_l", beta_l), dtype=float) ** 2 * self.omega_scale

    @classmethod
    def from_model(cls, model: PKMModel) -> LinkProperties:
        """The link of a PKM model file (``flexpkm.models.load_model("mmt")``).

        ``EI = E I`` from the link material and tube section, ``m = rho A``.
        """
        mat = model.link_material
        return cls(
            length=model.link.length,
            EI=mat.youngs_modulus * model.link.second_moment,
            mass_per_length=mat.density * model.link.area,
        )

    def to_dict(self) -> dict[str, float]:
        """JSON-ready description."""
        return {
            "length": self.length,
            "EI": self.EI,
            "mass_per_length": self.mass_per_length,
            "mass": self.mass,
        }


@dataclass(frozen=True)
class ShapeFunction:
    """One admissible shape-function family (see the module table).

    Attributes
    ----------
    name : str
        E.g. ``"fixed-mass"``.
    plane : str
        ``"in-plane"`` or ``"out-of-plane"``.
    left : str
        ``"pinned"`` or ``"fixed"`` (revolute-joint end, x = 0).
    right : str
        ``"free"``, ``"pinned"``, ``"fixed"`` or ``"mass"`` (platform end, x = L).
    """

    name: str
    plane: str
    left: str
    right: str

    @property
    def mass_dependent(self) -> bool:
        """Whether the family depends on the mass ratio (the ``-mass`` families)."""
        return self.right == "mass"

    def end_conditions(
        self, link: LinkProperties, mass_ratio: float = 0.0, rotary_inertia_ratio: float = 0.0
    ) -> tuple[EndCondition, EndCondition]:
        """Left and right :class:`EndCondition` for ``link`` at ratios ``r``, ``j``."""
        r = check_nonnegative("mass_ratio", mass_ratio)
        j = check_nonnegative("rotary_inertia_ratio", rotary_inertia_ratio)
        left = EndCondition.pinned() if self.left == "pinned" else EndCondition.fixed()
        right = {
            "free": EndCondition.free,
            "pinned": EndCondition.pinned,
            "fixed": EndCondition.fixed,
        }.get(self.right)
        if right is not None:
            return left, right()
        return left, EndCondition.with_mass(r * link.mass, j * link.mass * link.length**2)

    def beam(
        self, link: LinkProperties, mass_ratio: float = 0.0, rotary_inertia_ratio: float = 0.0
    ) -> Beam:
        """The one-segment :class:`Beam` of this family."""
        left, right = self.end_conditions(link, mass_ratio, rotary_inertia_ratio)
        return Beam((Segment(link.length, link.EI, link.mass_per_length),), left, right)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"name": self.name, "plane": self.plane, "left": self.left, "right": self.right}


SHAPES: dict[str, ShapeFunction] = {
    f"{left}-{right}": ShapeFunction(
        f"{left}-{right}", "in-plane" if left == "pinned" else "out-of-plane", left, right
    )
    for left in ("pinned", "fixed")
    for right in ("free", "pinned", "fixed", "mass")
}
"""Registry of the eight shape-function families, in thesis order."""


def get_shape(name: str) -> ShapeFunction:
    """The shape family called ``name``; unknown names raise :class:`InputError`."""
    if not isinstance(name, str) or name not in SHAPES:
        raise InputError(f"shape must be one of {', '.join(SHAPES)}; got {name!r}")
    return SHAPES[name]


def shape_modes(
    name: str,
    link: LinkProperties,
    mass_ratio: float = 0.0,
    rotary_inertia_ratio: float = 0.0,
    n_modes: int = 4,
) -> BeamModes:
    """Natural frequencies and mode shapes of one shape family for a link.

    Parameters
    ----------
    name : str
        Family name (see :data:`SHAPES`).
    link : LinkProperties
        The link.
    mass_ratio : float
        r = (m_platform + m_spindle) / (n m_link) [-], >= 0 (only ``-mass`` families).
    rotary_inertia_ratio : float
        j = J / (m_link L^2) [-], >= 0 (only ``-mass`` families).
    n_modes : int
        Number of flexible modes.

    References
    ----------
    Thesis eq. (2.37)–(2.42).
    """
    shape = get_shape(name)
    if not isinstance(link, LinkProperties):
        raise InputError(f"link must be LinkProperties, got {type(link).__name__}")
    return solve_modes(shape.beam(link, mass_ratio, rotary_inertia_ratio), n_modes)


# ---------------------------------------------------------------------------------------
# Vectorised sweep over the mass ratio
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ShapeSweep:
    """Frequency parameters of one family over many mass ratios.

    Attributes
    ----------
    name : str
        Family name.
    mass_ratios : ndarray, shape (n_r,)
        r values [-].
    rotary_inertia_ratio : float
        j [-].
    beta_l : ndarray, shape (n_r, n_modes)
        ``beta L`` of the flexible modes, ascending along axis 1.
    rigid_modes : int
        Number of rigid-body modes (not in ``beta_l``).
    """

    name: str
    mass_ratios: NDArray[np.float64]
    rotary_inertia_ratio: float
    beta_l: NDArray[np.float64]
    rigid_modes: int

    def omega(self, link: LinkProperties) -> Array:
        """Natural frequencies [rad/s] for ``link``, shape ``(n_r, n_modes)``."""
        if not isinstance(link, LinkProperties):
            raise InputError(f"link must be LinkProperties, got {type(link).__name__}")
        return readonly(link.omega(self.beta_l))

    def freq_hz(self, link: LinkProperties) -> Array:
        """Natural frequencies [Hz] for ``link``, shape ``(n_r, n_modes)``."""
        return readonly(self.omega(link) / (2.0 * math.pi))

    def records(self, link: LinkProperties) -> list[dict[str, Any]]:
        """One JSON-ready record per mass ratio (the ``flexpkm shapes --json`` objects)."""
        om = self.omega(link)
        return [
            {
                "shape": self.name,
                "mass_ratio": float(r),
                "rotary_inertia_ratio": self.rotary_inertia_ratio,
                "beta_L": self.beta_l[i].tolist(),
                "natural_freq_hz": (om[i] / (2.0 * math.pi)).tolist(),
                "rigid_modes": self.rigid_modes,
            }
            for i, r in enumerate(self.mass_ratios)
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (non-dimensional)."""
        return {
            "shape": self.name,
            "mass_ratios": self.mass_ratios.tolist(),
            "rotary_inertia_ratio": self.rotary_inertia_ratio,
            "beta_L": self.beta_l.tolist(),
            "rigid_modes": self.rigid_modes,
        }

    def plot(self, link: LinkProperties, ax: Any = None, *, mode: int = 0, **kw: Any) -> Any:
        """Plot the ``mode``-th flexible frequency [Hz] versus mass ratio (log axis).

        See :func:`flexpkm.plotting.shapes.plot_shape_sweep`.
        """
        from flexpkm.plotting.shapes import plot_shape_sweep

        return plot_shape_sweep(self, link, ax, mode=mode, **kw)


def _bc_matrix(
    left: str, lam: Array, r: Array, j: float, kind: str
) -> Array:  # (n, 4, 4) non-dimensional boundary matrix of a -mass family
    n = lam.size
    A = np.empty((n, 4, 4))
    zero = np.zeros(n)
    if kind == "krylov":
        b0 = basis(kind, np.zeros(1), 1.0)[:, :, 0]  # independent of lam for this basis
        B1 = basis(kind, lam, 1.0)  # (4, 4, n)
        A[:, 0, :] = b0[0]
        A[:, 1, :] = b0[1] if left == "fixed" else -b0[2]
    else:
        B0e = exp_basis(zero, lam)
        B1 = exp_basis(lam, lam)
        A[:, 0, :] = B0e[0].T
        A[:, 1, :] = (B0e[1] if left == "fixed" else -B0e[2]).T
    A[:, 2, :] = (-B1[3] - (r * lam) * B1[0]).T
    A[:, 3, :] = (B1[2] - (j * lam**3) * B1[1]).T
    return A


def _char(left: str, lam: Array, r: Array, j: float, kind: str) -> Array:
    return np.asarray(np.linalg.det(_bc_matrix(left, lam, r, j, kind)), dtype=float)


def _batch_count(left: str, lam: Array, r: Array, j: float) -> NDArray[np.int64]:
    """Batched Wittrick–Williams count of a ``-mass`` family at ``lam`` (per point r).

    The link is modelled as one piece, or as two halves where ``lam`` is near a
    clamped–clamped frequency of the whole link (the count is invariant; the poles move).
    """
    out = np.empty(lam.size, dtype=np.int64)
    d1 = np.abs(segment_dsm_terms(lam)[6])
    d2 = np.abs(segment_dsm_terms(lam / 2)[6])
    one = d1 >= d2
    for pieces, mask in ((1, one), (2, ~one)):
        if not np.any(mask):
            continue
        lm, rm = lam[mask], r[mask]
        lp = lm / pieces
        terms = segment_dsm_terms(lp)  # the same for every piece
        l4 = lm**4
        # unit link (a = 1, rho = pieces); platform mass r and inertia j at x = L
        free = np.arange(1 if left == "pinned" else 2, 2 * (pieces + 1))
        K = assemble(
            tuple(np.broadcast_to(t[:, None], (lm.size, pieces)) for t in terms),
            1.0,
            float(pieces),
            (None, None, -(rm * l4), -(j * l4)),
            free,
        )
        out[mask] = negative_count(K) + clamped_count(lp, terms[6]) * pieces
    return out


def _bracketed_secant(
    left: str, a: Array, b: Array, r: Array, j: float, kind: str, *, rtol: float = 1e-14
) -> Array:
    """Vectorised Dekker iteration (secant safeguarded by bisection) on the scaled determinant.

    Every point keeps a bracket ``[a, b]`` with a sign change, ``b`` the best iterate; the
    secant step through the last two iterates is taken when it falls between ``b`` and the
    midpoint, otherwise the bracket is bisected (geometrically while its ends differ by
    more than a factor 2: for extreme mass ratios the determinant spans many decades).

    References
    ----------
    T. J. Dekker, "Finding a zero by means of successive linear interpolation", in
    *Constructive Aspects of the Fundamental Theorem of Algebra* (1969) 37–48.
    """
    fa = _char(left, a, r, j, kind)
    fb = _char(left, b, r, j, kind)
    root = np.where(fa == 0.0, a, np.where(fb == 0.0, b, np.nan))
    # No sign change: the root sits on a bracket end to rounding (r -> 0 or r -> inf);
    # take that end — the Wittrick–Williams check afterwards confirms or rejects it.
    same = np.isnan(root) & (np.sign(fa) == np.sign(fb))
    root = np.where(same, np.where(np.abs(fa) < np.abs(fb), a, b), root)
    idx = np.flatnonzero(np.isnan(root))
    a, b, fa, fb, rr = a[idx], b[idx], fa[idx], fb[idx], r[idx]
    # b is the best point so far
    swap = np.abs(fa) < np.abs(fb)
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    fa, fb = np.where(swap, fb, fa), np.where(swap, fa, fb)
    bp, fbp = a.copy(), fa.copy()  # previous iterate
    for _ in range(300):
        if idx.size == 0:
            break
        mid = 0.5 * (a + b)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        mid = np.where(hi > 2.0 * lo, np.sqrt(lo * hi), mid)
        with np.errstate(divide="ignore", invalid="ignore"):
            sec = b - fb * (b - bp) / (fb - fbp)
        ok = np.isfinite(sec) & (np.minimum(b, mid) < sec) & (sec < np.maximum(b, mid))
        c = np.where(ok, sec, mid)
        # a secant step shorter than the tolerance becomes a tolerance step towards a, so
        # that a converged b gets bracketed from the other side and the loop ends
        tol = 0.5 * rtol * np.abs(b)
        tiny = np.isfinite(sec) & (np.abs(sec - b) < tol)
        c = np.where(tiny | (np.abs(c - b) < tol), b + np.sign(a - b) * tol, c)
        fc = _char(left, c, rr, j, kind)
        bp, fbp = b, fb
        b, fb = c, fc
        # keep the sign change between a and b
        keep_a = np.sign(fb) != np.sign(fa)
        a = np.where(keep_a, a, bp)
        fa = np.where(keep_a, fa, fbp)
        swap = np.abs(fa) < np.abs(fb)
        a, b = np.where(swap, b, a), np.where(swap, a, b)
        fa, fb = np.where(swap, fb, fa), np.where(swap, fa, fb)
        done = (fb == 0.0) | (np.abs(b - a) <= rtol * np.abs(b))
        if np.any(done):
            root[idx[done]] = b[done]
            keep = ~done
            idx, a, b, fa, fb, rr, bp, fbp = (x[keep] for x in (idx, a, b, fa, fb, rr, bp, fbp))
    if idx.size:  # pragma: no cover - bisection steps guarantee convergence
        raise RootCountError(f"{idx.size} roots did not converge")
    return root


@functools.lru_cache(maxsize=256)
def _unit_roots(
    left: str, right_springs: tuple[float, float], j: float, n_modes: int
) -> tuple[tuple[float, ...], int]:
    """``beta L`` of a unit one-segment beam (pinned/fixed left; right end with the given
    translational/rotational springs and rotary inertia ``j``) and its rigid-mode count.

    Cached: the classical families are also the r -> 0 / r -> inf limits of the -mass
    families, so a sweep over all eight families solves each only once.
    """
    lend = EndCondition.pinned() if left == "pinned" else EndCondition.fixed()
    kt, kr = right_springs
    right = EndCondition(translational_stiffness=kt, rotational_stiffness=kr, rotary_inertia=j)
    m = solve_modes(Beam((Segment(1.0, 1.0, 1.0),), lend, right), n_modes)
    return tuple(float(v) for v in np.sqrt(m.omega)), m.rigid_modes


def clear_cache() -> None:
    """Forget the cached unit-beam limits (for benchmarks measuring cold calls)."""
    _unit_roots.cache_clear()


def shape_sweep(
    name: str,
    mass_ratios: ArrayLike,
    n_modes: int = 4,
    rotary_inertia_ratio: float = 0.0,
) -> ShapeSweep:
    """``beta L`` of the first ``n_modes`` flexible modes of a family over many mass ratios.

    For a ``-mass`` family, flexible mode k (counting rigid modes first) is bracketed
    between its two limits, which the r-monotonicity (adding mass lowers every frequency)
    and the interlacing of a rank-one change give: ``lam_{k-1}(r -> inf) < lam_k(r) <=
    lam_k(r = 0)`` (r -> inf locks the translation of the platform end).  All brackets are
    refined at once with a vectorised Dekker (bracketed secant) iteration on the
    overflow-free boundary determinant; every root is then checked with a batched
    Wittrick–Williams count just below and above it.  Classical families do not depend
    on r and are solved once.

    Parameters
    ----------
    name : str
        Family name.
    mass_ratios : array_like, shape (n_r,)
        r values [-], finite, >= 0 and <= ``MAX_RATIO`` (1e12).
    n_modes : int
        Number of flexible modes.
    rotary_inertia_ratio : float
        j [-], >= 0.

    Returns
    -------
    ShapeSweep

    Raises
    ------
    RootCountError
        If a root disagrees with the count.

    References
    ----------
    Thesis eq. (2.41)–(2.42), Figs 2.7–2.10; Wittrick & Williams (1971).
    """
    shape = get_shape(name)
    r = np.atleast_1d(check_array("mass_ratios", mass_ratios, lo=0.0)).astype(float)
    if r.ndim != 1:
        raise InputError(f"mass_ratios must be one-dimensional, got shape {r.shape}")
    if np.any(r > MAX_RATIO):
        raise InputError(
            f"mass_ratios must be <= {MAX_RATIO:g} (beyond, the platform end is locked: use "
            f"the -pinned family), got {float(r.max())!r}"
        )
    n_modes = check_int("n_modes", n_modes, lo=1, hi=200)
    j = check_nonnegative("rotary_inertia_ratio", rotary_inertia_ratio)
    if not shape.mass_dependent:
        lam_c, n_rig = _unit_roots(
            shape.left,
            (0.0, 0.0)
            if shape.right == "free"
            else (math.inf, 0.0 if shape.right == "pinned" else math.inf),
            0.0,
            n_modes,
        )
        beta = np.tile(np.array(lam_c), (r.size, 1))
        return ShapeSweep(name, readonly(r.copy()), j, readonly(beta), n_rig)
    left = shape.left
    lam_free, n_rigid = _unit_roots(left, (0.0, 0.0), j, n_modes)
    lam_locked, n_rigid_locked = _unit_roots(left, (math.inf, 0.0), j, n_modes)
    up = np.concatenate((np.zeros(n_rigid), lam_free))
    low = np.concatenate((np.zeros(n_rigid_locked), lam_locked))
    # all (mass ratio, mode) pairs at once, grouped by the basis their bracket needs
    k_tot = n_rigid + 1 + np.arange(n_modes)  # total mode index, 1-based
    a_k = np.array([low[k - 2] if k >= 2 else 0.0 for k in k_tot])
    b_k = up[k_tot - 1]
    beta = np.tile(b_k, (r.size, 1))  # r = 0: the free-end roots
    nz = np.flatnonzero(r != 0.0)
    if nz.size:
        rr = np.repeat(r[nz], n_modes)
        # lower end: the r -> inf limit; for a first mode with no such limit (a = 0) a
        # tenth of Dunkerley's bound lam^4 >= 1 / (1/b^4 + r/3)
        a_rep = np.tile(a_k, nz.size)
        dunk = 0.1 * (1.0 / (1.0 / np.tile(b_k, nz.size) ** 4 + rr / 3.0)) ** 0.25
        aa = np.where(a_rep == 0.0, dunk, a_rep)
        bb = np.tile(b_k, nz.size)
        kk = np.tile(k_tot, nz.size)
        roots = np.empty(rr.size)
        kry = bb <= KRYLOV_MAX
        for kind, mask in (("krylov", kry), ("exp", ~kry)):
            if np.any(mask):
                roots[mask] = _bracketed_secant(left, aa[mask], bb[mask], rr[mask], j, kind)
        # Wittrick–Williams check on both sides of every root
        eps = 1e-9
        counts = _batch_count(
            left, np.concatenate((roots * (1 - eps), roots * (1 + eps))), np.tile(rr, 2), j
        )
        below, above = counts[: rr.size], counts[rr.size :]
        bad = (below != kk - 1) | (above != kk)
        if np.any(bad):
            q = int(np.flatnonzero(bad)[0])
            raise RootCountError(
                f"{name}: root beta L = {describe(roots[q])} at mass ratio {describe(rr[q])} "
                "was meant to be "
                f"mode {kk[q]} but the Wittrick–Williams count gives {below[q]} below and "
                f"{above[q]} above"
            )
        beta[nz] = roots.reshape(nz.size, n_modes)
    return ShapeSweep(name, readonly(r.copy()), j, readonly(beta), n_rigid)


__all__ = [
    "SHAPES",
    "LinkProperties",
    "ShapeFunction",
    "ShapeSweep",
    "get_shape",
    "shape_modes",
    "shape_sweep",
]

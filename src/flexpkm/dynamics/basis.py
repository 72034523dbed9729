"""Assumed-mode basis of one PKM link: shape functions per plane and their integrals.

The elastic displacement of link i (thesis eq. 2.17–2.18) is

    w_out(x, t) = sum_k phi_k^out(x) eta_k^out(t),   w_in(x, t) = sum_k phi_k^in(x) eta_k^in(t)

with any of the eight shape-function families of :mod:`flexpkm.beams` per plane
(``fixed-*`` out of the revolute's plane, ``pinned-*`` in it) and any flexible mode
number of each.  Every shape is scaled to ``max |phi| = 1`` on ``[0, L]`` so that the
modal coordinates are in metres.  The integrals the coupled dynamics needs — the Gram
matrix of the basis ``b(x) = [1, x, phi_1(x), ..., phi_n(x)]`` weighted by the mass per
length, the bending stiffness and the end values — come from
:func:`flexpkm.beams.assumed_mode_matrices` on the bare link (free right end): a
``-mass`` family carries the platform only in its *shape*; the platform stays a rigid
body of its own and is not counted again here.

References
----------
Thesis eq. (2.6), (2.17)–(2.19), section 2.1.4 (eq. 2.37–2.42); Meirovitch,
*Fundamentals of Vibrations* (2001) sec. 8.5 (assumed-modes method).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_nonnegative, describe, readonly
from flexpkm.beams import (
    SHAPES,
    Beam,
    EndCondition,
    LinkProperties,
    Segment,
    assumed_mode_matrices,
    get_shape,
    shape_modes,
)
from flexpkm.errors import InputError

Array = NDArray[np.float64]

#: Highest flexible mode number of a family accepted per shape function.
MAX_MODE_NUMBER = 12

#: Plane names, in the order of a link's modal coordinates.
PLANES = ("out-of-plane", "in-plane")


@dataclass(frozen=True)
class ShapeChoice:
    """One shape function: a family of :data:`flexpkm.beams.SHAPES` and a mode number.

    Parameters
    ----------
    family : str
        E.g. ``"fixed-mass"`` (out-of-plane) or ``"pinned-pinned"`` (in-plane).
    mode : int
        Flexible mode number of the family, 1-based (``1`` = its first flexible mode).
    """

    family: str
    mode: int

    def __post_init__(self) -> None:
        if not isinstance(self.family, str) or self.family not in SHAPES:
            raise InputError(
                f"shape family must be one of {', '.join(SHAPES)}, got {self.family!r}"
            )
        if (
            isinstance(self.mode, bool)
            or not isinstance(self.mode, (int, np.integer))
            or not 1 <= int(self.mode) <= MAX_MODE_NUMBER
        ):
            raise InputError(
                f"mode number of {self.family!r} must be an integer 1..{MAX_MODE_NUMBER}, "
                f"got {describe(self.mode)}"
            )
        object.__setattr__(self, "mode", int(self.mode))

    @property
    def plane(self) -> str:
        """``"in-plane"`` or ``"out-of-plane"``."""
        return get_shape(self.family).plane

    def __str__(self) -> str:
        return f"{self.family}:{self.mode}"


ShapeSpec = ShapeChoice | tuple[str, int]


def as_choices(name: str, specs: Sequence[ShapeSpec], plane: str) -> tuple[ShapeChoice, ...]:
    """Validate a list of shape functions of one plane (``ShapeChoice`` or ``(family, mode)``)."""
    if isinstance(specs, (str, bytes)) or not isinstance(specs, Sequence):
        raise InputError(
            f"{name} must be a sequence of (family, mode) pairs, got {type(specs).__name__}"
        )
    out: list[ShapeChoice] = []
    for s in specs:
        if isinstance(s, ShapeChoice):
            c = s
        elif isinstance(s, tuple) and len(s) == 2:
            c = ShapeChoice(s[0], s[1])
        else:
            raise InputError(f"{name}: each entry must be (family, mode), got {s!r}")
        if c.plane != plane:
            raise InputError(
                f"{name}: {c.family!r} is an {c.plane} family; {name} takes the {plane} "
                f"families ({', '.join(k for k, v in SHAPES.items() if v.plane == plane)})"
            )
        if c in out:
            raise InputError(f"{name}: {c} is listed twice")
        out.append(c)
    return tuple(out)


@dataclass(frozen=True, eq=False)
class LinkBasis:
    """Shape functions of one link and the integrals of its coupled dynamics.

    Attributes
    ----------
    out_of_plane, in_plane : tuple of ShapeChoice
        The shape functions of each plane (modal coordinates: out-of-plane first).
    length : float
        Link length L [m].
    mass_per_length : float
        rho A [kg/m].
    EI_out, EI_in : float
        Bending stiffness out of / in the revolute's plane [N m^2].
    mass_ratio, rotary_inertia_ratio : float
        r and j of the ``-mass`` families [-].
    scale : ndarray, shape (n,)
        Factor from the solver's mass-normalised shape to the unit-amplitude one.
    direction : ndarray of int, shape (n,)
        1 for out-of-plane (along the revolute axis e2), 2 for in-plane (e3 = e1 × e2).
    gram : ndarray, shape (n + 2, n + 2)
        ``int rho A b_i b_j dx`` for ``b = [1, x, phi_1, ..., phi_n]`` [kg m^k].
    first_moments : ndarray, shape (n + 2,)
        ``int rho A b_i dx``.
    stiffness : ndarray, shape (n, n)
        ``EI int phi_i'' phi_j'' dx`` (block diagonal by plane) [N/m].
    tip_values : ndarray, shape (n,)
        ``phi_k(L)`` [-].
    """

    out_of_plane: tuple[ShapeChoice, ...]
    in_plane: tuple[ShapeChoice, ...]
    length: float
    mass_per_length: float
    EI_out: float
    EI_in: float
    mass_ratio: float
    rotary_inertia_ratio: float
    scale: Array
    direction: NDArray[np.int64]
    gram: Array
    first_moments: Array
    stiffness: Array
    tip_values: Array
    _modes: tuple[Any, ...]

    @property
    def n_shapes(self) -> int:
        """Number of modal coordinates of the link."""
        return len(self.out_of_plane) + len(self.in_plane)

    @property
    def choices(self) -> tuple[ShapeChoice, ...]:
        """All shape functions, in modal-coordinate order."""
        return self.out_of_plane + self.in_plane

    @property
    def mass(self) -> float:
        """Link mass [kg]."""
        return self.mass_per_length * self.length

    def shapes(self, x: Any, derivative: int = 0) -> Array:
        """Unit-amplitude shapes (or a derivative 0..3) at ``x`` [m], shape ``(n_x, n)``."""
        xa = np.atleast_1d(np.asarray(x, dtype=float))
        cols = []
        for (modes, k), s in zip(self._modes, self.scale, strict=True):
            cols.append(s * modes.derivatives(xa)[derivative][:, k])
        return readonly(np.column_stack(cols) if cols else np.zeros((xa.size, 0)))

    def modal_damping(self, zeta: float) -> Array:
        """Damping matrix giving ratio ``zeta`` to every mode of the bare link, per plane.

        ``D = M_p V diag(2 zeta omega) V^T M_p`` per plane with ``V^T M_p V = I`` the modes of
        the link's own (bare, ``M_p = int rho A phi phi``) assumed-mode model.
        """
        z = check_nonnegative("zeta", zeta)
        n = self.n_shapes
        D = np.zeros((n, n))
        if z == 0.0 or n == 0:
            return readonly(D)
        import scipy.linalg as sla

        M = self.gram[2:, 2:]
        for d in (1, 2):
            idx = np.flatnonzero(self.direction == d)
            if not idx.size:
                continue
            Mp, Kp = M[np.ix_(idx, idx)], self.stiffness[np.ix_(idx, idx)]
            lam, V = sla.eigh(Kp, Mp)
            w = np.sqrt(np.maximum(lam, 0.0))
            MV = Mp @ V
            D[np.ix_(idx, idx)] = MV @ np.diag(2.0 * z * w) @ MV.T
        return readonly(D)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "out_of_plane": [str(c) for c in self.out_of_plane],
            "in_plane": [str(c) for c in self.in_plane],
            "length": self.length,
            "mass_per_length": self.mass_per_length,
            "EI_out": self.EI_out,
            "EI_in": self.EI_in,
            "mass_ratio": self.mass_ratio,
            "rotary_inertia_ratio": self.rotary_inertia_ratio,
            "tip_values": self.tip_values.tolist(),
        }


def link_basis(
    link: LinkProperties,
    out_of_plane: Sequence[ShapeSpec],
    in_plane: Sequence[ShapeSpec],
    *,
    mass_ratio: float = 0.0,
    rotary_inertia_ratio: float = 0.0,
    EI_in: float | None = None,
) -> LinkBasis:
    """The assumed-mode basis of a link from shape functions per plane.

    Parameters
    ----------
    link : LinkProperties
        Length, bending stiffness (out of plane) and mass per length.
    out_of_plane, in_plane : sequence of ShapeChoice or (family, mode)
        Shape functions of each plane (either may be empty: a rigid plane).
    mass_ratio, rotary_inertia_ratio : float
        r and j of the ``-mass`` families (thesis eq. 2.41–2.42).
    EI_in : float, optional
        In-plane bending stiffness [N m^2] (default ``link.EI``: a tube).

    Returns
    -------
    LinkBasis

    Raises
    ------
    InputError
        Unknown family, a family of the other plane, a mode number out of range.

    References
    ----------
    Thesis eq. (2.17)–(2.19), (2.37)–(2.42).
    """
    if not isinstance(link, LinkProperties):
        raise InputError(f"link must be LinkProperties, got {type(link).__name__}")
    outs = as_choices("out_of_plane", out_of_plane, "out-of-plane")
    ins = as_choices("in_plane", in_plane, "in-plane")
    r = check_nonnegative("mass_ratio", mass_ratio)
    j = check_nonnegative("rotary_inertia_ratio", rotary_inertia_ratio)
    ei_in = link.EI if EI_in is None else check_nonnegative("EI_in", EI_in)
    L, mu = link.length, link.mass_per_length
    # one solve per family (all its requested modes at once)
    need: dict[str, int] = {}
    for c in (*outs, *ins):
        need[c.family] = max(need.get(c.family, 0), c.mode)
    solved = {
        fam: shape_modes(fam, link, r if get_shape(fam).mass_dependent else 0.0, j, n)
        for fam, n in need.items()
    }
    modes = tuple((solved[c.family], c.mode - 1) for c in (*outs, *ins))
    xs = np.linspace(0.0, L, 401)
    scale = np.empty(len(modes))
    for k, (m, i) in enumerate(modes):
        v = m.derivatives(xs)[0][:, i]
        scale[k] = 1.0 / float(np.max(np.abs(v)))
    n = len(modes)
    direction = np.array([1] * len(outs) + [2] * len(ins), dtype=np.int64)
    gram = np.zeros((n + 2, n + 2))
    gram[0, 0], gram[0, 1], gram[1, 1] = mu * L, mu * L * L / 2.0, mu * L**3 / 3.0
    gram[1, 0] = gram[0, 1]
    first = np.zeros(n + 2)
    first[0], first[1] = mu * L, mu * L * L / 2.0
    K = np.zeros((n, n))
    tip = np.zeros(n)
    if n:

        def make(k: int) -> Any:
            m, i = modes[k]
            s = scale[k]
            return lambda x, d: s * m.derivatives(x)[d][:, i]

        bare = Beam((Segment(L, 1.0, mu),), EndCondition.free(), EndCondition.free())
        lam_max = max(float(np.sqrt(m.omega[i] / link.omega_scale)) for m, i in modes)
        amm = assumed_mode_matrices(
            [make(k) for k in range(n)], bare, n_gauss=max(32, 8 + math.ceil(2 * lam_max))
        )
        gram[0, 2:] = gram[2:, 0] = amm.int_m_phi
        gram[1, 2:] = gram[2:, 1] = amm.int_m_x_phi
        gram[2:, 2:] = amm.mass
        first[2:] = amm.int_m_phi
        ei = np.where(direction == 1, link.EI, ei_in)
        same = direction[:, None] == direction[None, :]
        K = np.sqrt(np.outer(ei, ei)) * np.asarray(amm.int_ddphi_ddphi) * same
        tip = np.array(amm.right_values[0])
    return LinkBasis(
        out_of_plane=outs,
        in_plane=ins,
        length=L,
        mass_per_length=mu,
        EI_out=link.EI,
        EI_in=ei_in,
        mass_ratio=r,
        rotary_inertia_ratio=j,
        scale=readonly(scale),
        direction=readonly(direction),
        gram=readonly(gram),
        first_moments=readonly(first),
        stiffness=readonly(0.5 * (K + K.T)),
        tip_values=readonly(tip),
        _modes=modes,
    )


__all__ = ["MAX_MODE_NUMBER", "PLANES", "LinkBasis", "ShapeChoice", "link_basis"]

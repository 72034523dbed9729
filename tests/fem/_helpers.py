"""Shared builders for the FE tests: straight members along global x."""

from __future__ import annotations

import numpy as np

from flexpkm.analysis.modal import ModalResult, modal_analysis
from flexpkm.fem import (
    DEFAULT_N_SUB,
    Element,
    FEModel,
    Frame,
    Material,
    OutputPoint,
    PointMass,
    Section,
    Support,
    assemble,
    rectangle,
)

STEEL = Material(200e9, 7850.0, 0.29, name="steel")
#: width (local y) 10 mm, height (local z) 30 mm: bending in x-y is 9x softer than in x-z,
#: so the in-plane family is cleanly separated from the out-of-plane one.
FLAT = rectangle(0.010, 0.030)


def member(
    length: float,
    *,
    left: str = "fixed",
    right: str = "free",
    n_sub: int = DEFAULT_N_SUB,
    theory: str = "euler-bernoulli",
    section: Section = FLAT,
    material: Material = STEEL,
    tip_mass: float = 0.0,
    tip_inertia: float = 0.0,
) -> Frame:
    """A member from (0,0,0) to (L,0,0); ends 'fixed', 'pinned' or 'free' (in x-y bending).

    'pinned' locks the two transverse translations (and, on the left, the axial
    translation and the twist so that no rigid-body motion remains).
    """
    nodes = np.array([[0.0, length], [0.0, 0.0], [0.0, 0.0]])
    supports = []
    for node, kind in ((0, left), (1, right)):
        if kind == "fixed":
            supports.append(Support(node))
        elif kind == "pinned":
            dofs = "ux,uy,uz,rx" if node == 0 else "uy,uz"
            supports.append(Support(node, dofs))
    masses = ()
    if tip_mass or tip_inertia:
        masses = (PointMass(1, tip_mass, inertia=np.diag([0.0, 0.0, tip_inertia])),)
    return Frame(
        nodes,
        elements=(
            Element(
                (0, 1),
                section,
                material,
                reference=np.array([0.0, 1.0, 0.0]),
                n_sub=n_sub,
                theory=theory,
            ),
        ),
        supports=tuple(supports),
        point_masses=masses,
        outputs=(OutputPoint("tip", 1),),
    )


def in_plane_omegas(fe: FEModel, modes: ModalResult, axis: int = 1) -> np.ndarray:
    """Frequencies of the modes whose translational motion is along global ``axis``.

    Torsion modes (no translation at all: translational kinetic energy < 1e-6 of the
    total) are skipped.
    """
    _, _, direction = fe.energies(modes.shapes)
    total = direction.sum(axis=0)
    return modes.omega[(direction[axis] > 0.99 * total) & (total > 1e-6)]


def in_plane(frame: Frame, n: int, *, options: dict | None = None) -> np.ndarray:
    """First ``n`` in-plane (x-y) bending frequencies [rad/s] of a member."""
    fe = assemble(frame, options=options)
    modes = modal_analysis(fe, 4 * n + 8)
    w = in_plane_omegas(fe, modes)
    assert w.size >= n, f"only {w.size} in-plane modes among {modes.n_modes}"
    return w[:n]

"""The tool-tip modal model of a machine's FE model, for the stability analysis.

The FE modes give the receptance between forces and displacements at the tool tip (thesis
eq. 3.2, :meth:`~flexpkm.analysis.modal.ModalResult.to_system`), a 3 x 3 matrix in x, y,
z.  Milling stability needs the block in the plane of the cut: the feed direction x and
the direction y normal to it, both normal to the tool axis.  By default these are the
base frame's x and y (a tool along z); ``axes`` turns them (a feed direction in the plane,
a tilted tool).

The modes kept are a truncation of the structure's; their missing static compliance,
``Cp K^-1 Cp^T - sum_r c_r c_r^T / omega_r^2``, can be added as the constant feed-through
``D`` of the system (``residual=True``), exactly what
:func:`~flexpkm.analysis.dynamic_stiffness.frf_modal` adds with ``residual=True``.  The
zero-order method uses it; the semi-discretisation integrates the modal states only and
takes the system without it.

References
----------
Thesis eq. (3.2), section 3.1 (tool-tip receptance of the PKM); Ewins (2000) section 2.6
(residual terms); Altintas (2012) section 3.3 (the 2 x 2 tool-tip FRF matrix in the plane
of the cut).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int
from flexpkm.errors import InputError
from flexpkm.systems import ModalSystem

if TYPE_CHECKING:
    from flexpkm.analysis.modal import ModalResult

#: Largest departure of ``axes`` from an orthonormal matrix.
_ORTHO_TOL = 1e-9


def check_axes(axes: ArrayLike | None) -> NDArray[np.float64]:
    """The cutting frame: columns feed x, normal y, tool axis z in base coordinates, (3, 3).

    ``None`` gives the identity.  Raises ``InputError`` unless ``axes`` is a proper
    rotation (orthonormal, determinant +1).
    """
    if axes is None:
        return np.eye(3)
    r = np.array(check_array("axes", axes, shape=(3, 3)))
    if np.max(np.abs(r.T @ r - np.eye(3))) > _ORTHO_TOL or np.linalg.det(r) <= 0:
        raise InputError(
            "axes must be a rotation matrix (orthonormal columns feed x, normal y, tool "
            f"axis z; determinant +1), got {r.tolist()}"
        )
    return r


def rotation_about_z(angle: float) -> NDArray[np.float64]:
    """Cutting frame of a feed direction at ``angle`` [rad] from the base x axis, tool along z."""
    c, s = float(np.cos(angle)), float(np.sin(angle))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def tool_tip_system_from_fe(
    modal: ModalResult,
    *,
    point: str = "tcp",
    n_modes: int | None = None,
    residual: bool = False,
    axes: ArrayLike | None = None,
) -> ModalSystem:
    """Tool-tip receptance (F_x, F_y) -> (x, y) in the plane of the cut, from FE modes.

    Parameters
    ----------
    modal : ModalResult
        Modes of the machine in a configuration
        (:func:`flexpkm.analysis.modal.modal_analysis`), with their modal damping.
    point : str
        Output point of the frame at the tool tip.
    n_modes : int, optional
        Keep the lowest ``n_modes`` flexible modes (default all of ``modal``).
    residual : bool
        Add the static residual compliance of the modes not kept (of every mode of the FE
        model above them, not only those of ``modal``) as the feed-through ``D``; the
        system's FRF then equals the x-y block of
        :func:`~flexpkm.analysis.dynamic_stiffness.frf_modal` with ``residual=True``.
        Only the zero-order method takes a system with ``D``.
    axes : (3, 3) array_like, optional
        Cutting frame in base coordinates, columns: the feed direction x, the normal y and
        the tool axis z (a rotation matrix); default the base frame.  See
        :func:`rotation_about_z` for a feed direction in the base x-y plane.

    Returns
    -------
    ModalSystem
        Inputs (F_x, F_y), displacement outputs (x, y) in the cutting frame, one mode per
        FE mode kept (modes that do not move the tool tip in the plane stay, with zero
        input and output rows).

    Raises
    ------
    InputError
        ``modal`` is not a ModalResult, the frame has no output point ``point``, or the
        structure has rigid-body or mechanism modes (the tool tip is not supported).

    References
    ----------
    Thesis eq. (3.2), section 3.1; Ewins (2000) section 2.6 (residual compliance);
    Altintas (2012) section 3.3 (the tool-tip FRF matrix of the cut).
    """
    from flexpkm.analysis.modal import ModalResult

    if not isinstance(modal, ModalResult):
        raise InputError(
            f"modal must be a ModalResult (flexpkm.analysis.modal.modal_analysis), got "
            f"{type(modal).__name__}"
        )
    if modal.rigid_modes:
        raise InputError(
            f"the structure has {modal.rigid_modes} rigid-body or mechanism mode(s): the tool "
            "tip is not supported, every depth of cut chatters"
        )
    n = modal.n_modes if n_modes is None else check_int("n_modes", n_modes, lo=1, hi=modal.n_modes)
    rot = check_axes(axes)
    fe = modal.fe
    fe.frame.output(point)  # names the known points if ``point`` is not one of them
    full = modal.to_system(inputs=point, outputs=point)
    b3 = np.asarray(full.B_modal)[:n, :3] @ rot  # forces given in the cutting frame
    c3 = rot.T @ np.asarray(full.C_modal)[:3, :n]  # displacements read in it
    d = None
    if residual:
        static = rot.T @ np.asarray(fe.static_compliance(point, dofs=3)) @ rot
        kept = c3 @ (b3 / np.asarray(modal.omega[:n])[:, None] ** 2)
        rest = (static - kept)[:2, :2]
        d = 0.5 * (rest + rest.T)
    return ModalSystem(
        modal.omega[:n],
        modal.zeta[:n],
        b3[:, :2],
        c3[:2, :],
        D=d,
        name=f"{fe.frame.name} {point}",
    )


def residual_share(system: ModalSystem) -> float:
    """Share of the feed-through in the static compliance: ``||D|| / ||H(0)||`` [-].

    For a system from :func:`tool_tip_system_from_fe` with ``residual=True``, how much of
    the tool tip's static compliance the truncated modes carry (Frobenius norms; 0 without
    ``D``).
    """
    h0 = np.asarray(system.C_modal) @ (
        np.asarray(system.B_modal) / np.asarray(system.omega)[:, None] ** 2
    ) + np.asarray(system.D)
    den = float(np.linalg.norm(h0))
    return float(np.linalg.norm(system.D)) / den if den > 0 else 0.0

"""Cross-validation of the linearised assumed-mode PKM with the FE machine model.

The FE model is idealised as the assumed-mode model is: revolute housings clamped
(rigid columns and held actuators), Euler–Bernoulli links, ideal joints and a rigid
platform (:func:`flexpkm.fem.pkm.machine_frame` with ``rigid_columns=True,
theory="euler-bernoulli"``).  Its link-bending modes, classified by plane
(:func:`flexpkm.analysis.shape_accuracy.classify_link_modes`), are compared with the
modes of the linearised assumed-mode model for 1 … 6 shape functions per plane (the
in-plane/out-of-plane split of each assumed-mode mode from its elastic energy).  The
remaining differences at convergence are the FE link's axial and torsional flexibility
and its rotary inertia, which the assumed-mode link (an axially rigid Euler–Bernoulli
line) does not have.

References
----------
Thesis section 2.2.2 (link modes of the whole machine against FE), eq. (2.45); Meirovitch,
*Fundamentals of Vibrations* (2001) sec. 8.5 (Rayleigh–Ritz convergence from above).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, readonly
from flexpkm.beams import get_shape
from flexpkm.errors import InputError
from flexpkm.kinematics import ResolvedConfiguration

Array = NDArray[np.float64]

PLANE_NAMES = ("out-of-plane", "in-plane")


@dataclass(frozen=True, eq=False)
class FEConvergence:
    """Link-mode frequencies of the assumed-mode model against the FE model.

    Attributes
    ----------
    n_shapes : (n_p,) int array
        Shape functions per plane of each assumed-mode model.
    plane : tuple of str
        Plane of each compared mode (row).
    index : (n_rows,) int array
        Mode number within its plane (1-based).
    fe_freq_hz : (n_rows,) array
        FE frequency of each row [Hz].
    amm_freq_hz : (n_rows, n_p) array
        Assumed-mode frequency [Hz] (NaN where the model has fewer modes in that plane).
    families : tuple of str
        The out-of-plane and in-plane families used.
    """

    n_shapes: NDArray[np.int64]
    plane: tuple[str, ...]
    index: NDArray[np.int64]
    fe_freq_hz: Array
    amm_freq_hz: Array
    families: tuple[str, str]

    @property
    def error_percent(self) -> Array:
        """``(f_amm - f_fe) / f_fe * 100`` [%], ``(n_rows, n_p)`` (thesis eq. 2.45, signed)."""
        return readonly((self.amm_freq_hz / self.fe_freq_hz[:, None] - 1.0) * 100.0)

    def rows(self) -> list[list[Any]]:
        """Table rows: plane, mode, FE [Hz], then the error [%] for each ``n_shapes``."""
        err = self.error_percent
        return [
            [p, int(i), float(f), *(float(e) for e in err[k])]
            for k, (p, i, f) in enumerate(zip(self.plane, self.index, self.fe_freq_hz, strict=True))
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "n_shapes": self.n_shapes.tolist(),
            "plane": list(self.plane),
            "index": self.index.tolist(),
            "fe_freq_hz": self.fe_freq_hz.tolist(),
            "amm_freq_hz": [[None if math.isnan(v) else v for v in r] for r in self.amm_freq_hz],
            "families": list(self.families),
        }

    def plot(self, ax: Any = None) -> Any:
        """|error| against the number of shape functions (``plotting.dynamics``)."""
        from flexpkm.plotting.dynamics import plot_fe_convergence

        return plot_fe_convergence(self, ax)


def fe_convergence(
    model: Any,
    config: str | ResolvedConfiguration | None = None,
    *,
    n_shapes: Sequence[int] = (1, 2, 3, 4, 5, 6),
    n_compare: int = 6,
    out_of_plane: str = "fixed-mass",
    in_plane: str = "pinned-pinned",
    link_elements: int = 24,
) -> FEConvergence:
    """Converge the linearised assumed-mode model to the idealised FE model.

    Parameters
    ----------
    model : PKMModel
        The machine (with ``[structure]`` for the FE model).
    config : str or ResolvedConfiguration, optional
        Configuration (default the model's first).
    n_shapes : sequence of int
        Shape functions per plane of the assumed-mode models compared.
    n_compare : int
        Link modes per plane compared (rows of the table).
    out_of_plane, in_plane : str
        Shape-function families of the two planes (modes 1..p of each).
    link_elements : int
        Euler–Bernoulli elements per link of the FE model.

    Returns
    -------
    FEConvergence

    References
    ----------
    Thesis section 2.2.2; Meirovitch (2001) sec. 8.5.
    """
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.analysis.shape_accuracy import classify_link_modes
    from flexpkm.dynamics.linear import linearize
    from flexpkm.dynamics.pkm import pkm_dynamics
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame

    ns = [check_int("n_shapes", p, lo=1, hi=12) for p in n_shapes]
    if not ns:
        raise InputError("n_shapes must list at least one number of shape functions")
    nc = check_int("n_compare", n_compare, lo=1, hi=36)
    for name, fam, plane in (
        ("out_of_plane", out_of_plane, "out-of-plane"),
        ("in_plane", in_plane, "in-plane"),
    ):
        if get_shape(fam).plane != plane:
            raise InputError(f"{name} must be an {plane} family, got {fam!r}")
    mf = machine_frame(
        model,
        config,
        theory="euler-bernoulli",
        rigid_columns=True,
        link_elements=check_int("link_elements", link_elements, lo=2, hi=64),
    )
    modal = modal_analysis(assemble(mf.frame), 6 * nc + 12)
    cls = classify_link_modes(mf, modal)
    fe = {
        p: [float(f) for f, q in zip(cls.freq_hz, cls.plane, strict=True) if q == p]
        for p in PLANE_NAMES
    }
    amm: dict[str, list[list[float]]] = {p: [] for p in PLANE_NAMES}
    for p in ns:
        dyn = pkm_dynamics(
            model,
            mf.configuration,
            out_of_plane=[(out_of_plane, k) for k in range(1, p + 1)],
            in_plane=[(in_plane, k) for k in range(1, p + 1)],
            gravity=False,
        )
        lin = linearize(dyn)
        f = np.asarray(lin.freq_hz)
        inpl = np.asarray(lin.in_plane_share) >= 0.5
        amm["in-plane"].append(sorted(f[inpl].tolist()))
        amm["out-of-plane"].append(sorted(f[~inpl].tolist()))
    planes: list[str] = []
    index: list[int] = []
    f_fe: list[float] = []
    f_amm: list[list[float]] = []
    for plane in PLANE_NAMES:
        for k in range(min(nc, len(fe[plane]))):
            planes.append(plane)
            index.append(k + 1)
            f_fe.append(fe[plane][k])
            f_amm.append([lst[k] if k < len(lst) else math.nan for lst in amm[plane]])
    return FEConvergence(
        n_shapes=readonly(np.array(ns, dtype=np.int64)),
        plane=tuple(planes),
        index=readonly(np.array(index, dtype=np.int64)),
        fe_freq_hz=readonly(np.array(f_fe)),
        amm_freq_hz=readonly(np.array(f_amm)),
        families=(out_of_plane, in_plane),
    )


__all__ = ["FEConvergence", "fe_convergence"]

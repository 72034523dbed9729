"""Accuracy of the link shape functions against whole-machine FE modes (thesis section 2.2.2).

For a PKM model and a range of mass ratios r = m_platform / (n m_link), the whole machine
is modelled with :func:`flexpkm.fem.pkm.machine_frame` (platform + spindle mass set from r),
and its link-dominated modes are identified and classified:

* a mode is *link-dominated* when at least ``link_share`` of its strain energy lies in the
  links (modal strain energy per element group, :func:`flexpkm.analysis.modal.modal_analysis`);
* its *plane* is in-plane (bending in the plane of link and column, normal to the revolute
  axis) or out-of-plane (bending about the in-plane normal), whichever holds more of the
  links' bending strain energy (Euler–Bernoulli bending energy of each link's transverse
  displacement and slope fields, per plane);
  and at least ``bending_share`` of the links' strain energy must be bending (this drops
  the platform modes carried by the links' axial stiffness);
* its *order*: the link-dominated modes of one plane come in families of ``n_chains``
  modes (one per link: e.g. the platform's x, y and yaw modes on the links' out-of-plane
  bending form the first out-of-plane family); mode number m (0-based, ascending) of a plane
  has order ``1 + m // n_chains``.

The FE frequency of the k-th in-/out-of-plane link mode is the lowest mode of that class.
Each of the eight shape functions (``flexpkm.beams.shapes``) gives a frequency for it; the
error is thesis eq. (2.45), ``e = |omega_shape − omega_FE| / omega_FE · 100 %``.  The
recommended shape function per mode is the one with the smallest error, summarised over
contiguous mass-ratio ranges (thesis Table 2.3).

References
----------
Thesis section 2.2.2, eq. (2.45), Figs 2.7–2.10, Table 2.3.  Modal strain energy as a
mode-identification criterion: Ewins, *Modal Testing* (2000) section 6.3; Sturm
oscillation theorem for beams: Gantmacher & Krein, *Oscillation Matrices and Kernels*
(1950/2002) ch. III.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, readonly
from flexpkm.analysis.modal import ModalResult, modal_analysis
from flexpkm.beams.shapes import SHAPES, LinkProperties, shape_sweep
from flexpkm.errors import InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import MachineFrame, link_mass_ratio_model, machine_frame
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

__all__ = [
    "TARGETS",
    "LinkModeClassification",
    "ShapeAccuracyResult",
    "classify_link_modes",
    "shape_function_accuracy",
]

#: The four whole-machine link modes the thesis compares: (plane, order).
TARGETS: tuple[tuple[str, int], ...] = (
    ("out-of-plane", 1),
    ("out-of-plane", 2),
    ("in-plane", 1),
    ("in-plane", 2),
)


def _target_name(plane: str, order: int) -> str:
    return f"{'first' if order == 1 else 'second'} {plane}"


@dataclass(frozen=True)
class LinkModeClassification:
    """Link-mode classification of the modes of one machine model.

    Attributes
    ----------
    freq_hz : (n_modes,) array
        Natural frequencies [Hz].
    link_share : (n_modes,) array
        Fraction of strain energy in the links [-].
    in_plane_share : (n_modes,) array
        Fraction of the links' bending energy that is in-plane [-].
    plane : tuple of str
        ``"in-plane"``, ``"out-of-plane"`` or ``""`` (not link-dominated) per mode.
    order : (n_modes,) int array
        Mode order k (family number within its plane), 0 if not link-dominated.
    link : (n_modes,) int array
        Dominant link (1-based), 0 if not link-dominated.
    """

    freq_hz: Array
    link_share: Array
    in_plane_share: Array
    plane: tuple[str, ...]
    order: NDArray[np.int64]
    link: NDArray[np.int64]

    def frequency(self, plane: str, order: int) -> float:
        """Lowest frequency [Hz] of the ``order``-th ``plane`` link mode (NaN if none)."""
        for k, (p, o) in enumerate(zip(self.plane, self.order, strict=True)):
            if p == plane and int(o) == order:
                return float(self.freq_hz[k])
        return math.nan

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "freq_hz": self.freq_hz.tolist(),
            "link_share": self.link_share.tolist(),
            "in_plane_share": self.in_plane_share.tolist(),
            "plane": list(self.plane),
            "order": self.order.tolist(),
            "link": self.link.tolist(),
        }


def _eb_energy(x: Array, w: Array, slope: Array, EI: float) -> Array:
    """Euler–Bernoulli bending energy of nodal (w, w') fields, per mode.

    ``x`` (n_nodes,), ``w``, ``slope`` (n_nodes, n_modes); cubic Hermite interpolation.
    """
    le = np.diff(x)[:, None]
    w1, w2 = w[:-1], w[1:]
    t1, t2 = slope[:-1], slope[1:]
    # 1/2 d^T k d with k = EI/l^3 [[12, 6l, -12, 6l], [6l, 4l^2, -6l, 2l^2], ...]
    e = (
        12 * (w1 - w2) ** 2
        + 12 * le * (w1 - w2) * (t1 + t2)
        + 4 * le**2 * (t1**2 + t1 * t2 + t2**2)
    )
    out: Array = 0.5 * EI * np.sum(e / le**3, axis=0)
    return out


def _link_fields(
    mf: MachineFrame, modal: ModalResult
) -> list[tuple[Array, Array, Array, Array, Array]]:
    """Per link: (x, w_in, slope_in, w_out, slope_out), deflections (n_nodes, n_modes)."""
    fe = modal.fe
    U = modal.full_shapes()
    out = []
    groups = np.asarray(fe.element_group)
    for i, g in enumerate(mf.link_groups):
        els = fe.element_nodes[groups == g]
        nodes = np.unique(els.ravel())
        B = mf.frame.nodes[:, mf.frame.node_index(f"B{i + 1}")]
        S = mf.frame.nodes[:, mf.frame.node_index(f"S{i + 1}")]
        e = (S - B) / np.linalg.norm(S - B)
        xs = (fe.coordinates[:, nodes] - B[:, None]).T @ e
        order = np.argsort(xs)
        nodes, xs = nodes[order], xs[order]
        t = U[(6 * nodes)[:, None] + np.arange(3)[None, :], :]  # (n, 3, modes)
        r = U[(6 * nodes)[:, None] + np.arange(3, 6)[None, :], :]
        n_in, n_out = mf.in_plane[:, i], mf.out_of_plane[:, i]
        w_in = np.einsum("nam,a->nm", t, n_in)
        w_out = np.einsum("nam,a->nm", t, n_out)
        s_in = np.einsum("nam,a->nm", r, n_out)  # dw_in/dx = psi . a (revolute axis)
        s_out = -np.einsum("nam,a->nm", r, n_in)  # dw_out/dx = -psi . n_in
        out.append((xs, w_in, s_in, w_out, s_out))
    return out


def classify_link_modes(
    mf: MachineFrame,
    modal: ModalResult,
    *,
    link_share: float = 0.5,
    bending_share: float = 0.5,
) -> LinkModeClassification:
    """Classify the modes of a machine model as in-/out-of-plane link modes of order k.

    Parameters
    ----------
    mf : MachineFrame
        The machine frame (:func:`flexpkm.fem.pkm.machine_frame`).
    modal : ModalResult
        Its modes (:func:`flexpkm.analysis.modal.modal_analysis` of ``assemble(mf.frame)``).
    link_share : float
        Minimum fraction of strain energy in the links for a link-dominated mode.
    bending_share : float
        Minimum fraction of the links' strain energy that is bending.

    Returns
    -------
    LinkModeClassification

    References
    ----------
    Thesis section 2.2.2 (link modes of the whole machine, Figs 2.4–2.5).
    """
    EI = mf.model.link_material.youngs_modulus * mf.model.link.second_moment
    groups = modal.groups
    idx = [groups.index(g) for g in mf.link_groups if g in groups]
    share = np.sum(modal.strain_energy[idx], axis=0) if idx else np.zeros(modal.n_modes)
    fields = _link_fields(mf, modal)
    e_in = np.array([_eb_energy(x, wi, si, EI) for x, wi, si, _, _ in fields])  # (links, m)
    e_out = np.array([_eb_energy(x, wo, so, EI) for x, _, _, wo, so in fields])
    tot = e_in.sum(axis=0) + e_out.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        f_in = np.where(tot > 0, e_in.sum(axis=0) / tot, 0.0)
    # strain energy of a mass-normalised mode is omega^2 / 2; links hold share * that
    link_energy = 0.5 * modal.omega**2 * share
    with np.errstate(invalid="ignore", divide="ignore"):
        bend = np.where(link_energy > 0, tot / link_energy, 0.0)
    planes: list[str] = []
    orders = np.zeros(modal.n_modes, dtype=np.int64)
    links = np.zeros(modal.n_modes, dtype=np.int64)
    count = {"in-plane": 0, "out-of-plane": 0}
    n_chains = len(mf.link_groups)
    for k in range(modal.n_modes):
        if share[k] < link_share or tot[k] <= 0 or bend[k] < bending_share:
            planes.append("")
            continue
        plane = "in-plane" if f_in[k] >= 0.5 else "out-of-plane"
        planes.append(plane)
        orders[k] = 1 + count[plane] // n_chains
        count[plane] += 1
        en = e_in[:, k] if plane == "in-plane" else e_out[:, k]
        links[k] = int(np.argmax(en)) + 1
    return LinkModeClassification(
        freq_hz=modal.freq_hz,
        link_share=readonly(np.asarray(share, float)),
        in_plane_share=readonly(np.asarray(f_in, float)),
        plane=tuple(planes),
        order=readonly(orders),
        link=readonly(links),
    )


def _candidates(plane: str, order: int) -> list[tuple[str, int]]:
    """(family, mode index) compared with the ``order``-th ``plane`` link mode.

    Every family of the plane with the same mode index; for the second mode also the
    first mode of the families whose platform end is locked (thesis Fig. 2.8 compares
    "first fixed-pinned" and "first fixed-fixed" with the second out-of-plane mode).
    """
    out = []
    for name, sh in SHAPES.items():
        if sh.plane != plane:
            continue
        out.append((name, order))
        if order == 2 and sh.right in ("pinned", "fixed"):
            out.append((name, 1))
    return out


@dataclass(frozen=True)
class ShapeAccuracyResult:
    """Shape-function accuracy over mass ratios (thesis Figs 2.7–2.10, Table 2.3).

    Attributes
    ----------
    model : str
        Model name.
    mass_ratios : (n_r,) array
        r [-].
    targets : tuple of str
        ``"first out-of-plane"``, ``"second out-of-plane"``, ``"first in-plane"``,
        ``"second in-plane"``.
    fe_freq_hz : (n_targets, n_r) array
        Whole-machine FE frequency of each link mode [Hz] (NaN where not found).
    candidates : tuple of tuple of str
        Per target, the candidate labels (``"second fixed-mass"``, ``"first fixed-pinned"``).
    shape_freq_hz : tuple of (n_cand, n_r) arrays
        Per target, the candidates' frequencies [Hz].
    error_percent : tuple of (n_cand, n_r) arrays
        Eq. (2.45) errors [%].
    recommended : tuple of tuple of str
        Per target and mass ratio, the candidate with the smallest error.
    classifications : tuple of LinkModeClassification
        Per mass ratio, the mode classification (for inspection).
    """

    model: str
    mass_ratios: Array
    targets: tuple[str, ...]
    fe_freq_hz: Array
    candidates: tuple[tuple[str, ...], ...]
    shape_freq_hz: tuple[Array, ...]
    error_percent: tuple[Array, ...]
    recommended: tuple[tuple[str, ...], ...]
    classifications: tuple[LinkModeClassification, ...]

    def table(self) -> list[dict[str, Any]]:
        """Table 2.3: per target, contiguous mass-ratio ranges with the same best candidate
        and the largest error of that candidate in the range."""
        rows = []
        for t, target in enumerate(self.targets):
            rec = self.recommended[t]
            start = 0
            for k in range(1, len(rec) + 1):
                if k == len(rec) or rec[k] != rec[start]:
                    if rec[start]:
                        c = self.candidates[t].index(rec[start])
                        err = self.error_percent[t][c, start:k]
                        rows.append(
                            {
                                "mode": target,
                                "recommended": rec[start],
                                "mass_ratio_from": float(self.mass_ratios[start]),
                                "mass_ratio_to": float(self.mass_ratios[k - 1]),
                                "max_error_percent": float(np.nanmax(err)),
                            }
                        )
                    start = k
        return rows

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "model": self.model,
            "mass_ratios": self.mass_ratios.tolist(),
            "targets": list(self.targets),
            "fe_freq_hz": self.fe_freq_hz.tolist(),
            "candidates": [list(c) for c in self.candidates],
            "shape_freq_hz": [a.tolist() for a in self.shape_freq_hz],
            "error_percent": [a.tolist() for a in self.error_percent],
            "recommended": [list(r) for r in self.recommended],
            "table": self.table(),
        }

    def plot(self, target: int = 0, ax: Any = None) -> Any:
        """FE and shape-function frequencies of ``targets[target]`` vs r (Figs 2.7–2.10).

        See :func:`flexpkm.plotting.shapes.plot_shape_accuracy`.
        """
        from flexpkm.plotting.shapes import plot_shape_accuracy

        return plot_shape_accuracy(self, target, ax)


def shape_function_accuracy(
    model: PKMModel,
    mass_ratios: ArrayLike,
    *,
    config: str | None = None,
    n_modes: int = 40,
    link_share: float = 0.5,
    bending_share: float = 0.5,
    rigid_columns: bool = False,
    rotary_inertia_ratio: float = 0.0,
    theory: str = "timoshenko",
) -> ShapeAccuracyResult:
    """Errors of the eight link shape functions against whole-machine FE link modes.

    Parameters
    ----------
    model : PKMModel
        Any PKM model with ``[kinematics]``, ``[structure]`` and a configuration.
    mass_ratios : (n_r,) array_like
        Mass ratios r = m_platform / (n m_link) [-], > 0.
    config : str, optional
        Configuration name (default the model's first).
    n_modes : int
        FE modes searched for link modes (>= 4).
    link_share, bending_share : float
        Classification thresholds of :func:`classify_link_modes` [-].
    rigid_columns : bool
        Clamp the revolute housings (default False: the whole machine).
    rotary_inertia_ratio : float
        j of the ``-mass`` shape functions [-], >= 0.
    theory : str
        Theory of the FE beams: ``"timoshenko"``, or ``"euler-bernoulli"`` like the shape
        functions.

    Returns
    -------
    ShapeAccuracyResult

    References
    ----------
    Thesis section 2.2.2, eq. (2.45), Figs 2.7–2.10, Table 2.3.
    """
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    r = check_array("mass_ratios", mass_ratios, ndim=1, lo=0.0, lo_open=True)
    if r.size == 0:
        raise InputError("mass_ratios must contain at least one value")
    n_modes = check_int("n_modes", n_modes, lo=4)
    link = LinkProperties.from_model(model)
    cls = []
    fe_f = np.full((len(TARGETS), r.size), np.nan)
    cfg = config if config is not None else None
    for k, rk in enumerate(r):
        mk = link_mass_ratio_model(model, float(rk))
        mf = machine_frame(mk, cfg, rigid_columns=bool(rigid_columns), theory=theory)
        modal = modal_analysis(assemble(mf.frame), n_modes)
        c = classify_link_modes(
            mf,
            modal,
            link_share=float(link_share),
            bending_share=float(bending_share),
        )
        cls.append(c)
        for t, (plane, order) in enumerate(TARGETS):
            fe_f[t, k] = c.frequency(plane, order)
    sweeps = {
        name: shape_sweep(name, r, 3, float(rotary_inertia_ratio)).freq_hz(link) for name in SHAPES
    }
    cand_labels, shape_f, errors, recs = [], [], [], []
    for t, (plane, order) in enumerate(TARGETS):
        cands = _candidates(plane, order)
        labels = tuple(f"{'first' if m == 1 else 'second'} {n}" for n, m in cands)
        fr = np.array([sweeps[n][:, m - 1] for n, m in cands])
        with np.errstate(invalid="ignore"):
            err = np.abs(fr - fe_f[t][None, :]) / fe_f[t][None, :] * 100.0
        rec = tuple(
            "" if np.all(np.isnan(err[:, k])) else labels[int(np.nanargmin(err[:, k]))]
            for k in range(r.size)
        )
        cand_labels.append(labels)
        shape_f.append(readonly(fr))
        errors.append(readonly(err))
        recs.append(rec)
    return ShapeAccuracyResult(
        model=model.name,
        mass_ratios=r,
        targets=tuple(_target_name(p, o) for p, o in TARGETS),
        fe_freq_hz=readonly(fe_f),
        candidates=tuple(cand_labels),
        shape_freq_hz=tuple(shape_f),
        error_percent=tuple(errors),
        recommended=tuple(recs),
        classifications=tuple(cls),
    )

"""Controllability of the smart link's PZT pairs (thesis section 4.2, Fig. 4.8).

The generic Gramians and the index of eqs. (4.18)–(4.23) are
:mod:`flexpkm.systems.gramians`; here they are applied to the smart link of
:mod:`flexpkm.piezo` (state ``[eta, eta']`` of eq. 4.16), each pair alone and all pairs
together, over the tip masses of :func:`flexpkm.piezo.tip_mass_family` and, for a map, over
any model parameter.

References
----------
Thesis section 4.2, eqs. (4.18)–(4.23), section 4.3.2, Fig. 4.8.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_real, describe, readonly
from flexpkm.errors import FlexpkmError, InputError, ModelFileError
from flexpkm.models import with_overrides
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.piezo import SmartLink, check_tip_mass_scales, tip_mass_family
from flexpkm.systems.gramians import controllability_gramian, controllability_index

__all__ = [
    "INFEASIBLE_REASONS",
    "ControllabilitySweep",
    "SmartLinkStudy",
    "controllability_sweep",
    "smartlink_gramians",
    "smartlink_output_matrix",
    "smartlink_study",
]


#: Why a value of a controllability map was not computed (the codes of ``reasons``, named
#: as :data:`flexpkm.sweep.STATUS` names them).
INFEASIBLE_REASONS = {
    "invalid_model": "the model file rejects the value (overlapping PZT pairs, a point "
    "beyond the beam, a non-positive dimension)",
    "analysis_failed": "the smart link at that value could not be analysed",
}


def smartlink_output_matrix(link: SmartLink, position: float | None = None) -> NDArray[Any]:
    """Output matrix of eq. (4.20): per-mode displacement contributions at ``position``.

    Parameters
    ----------
    link : SmartLink
    position : float, optional
        Point of interest x [m] from the base (default: ``link.output_position``, the
        model's ``controllability.output_position`` or the tip).

    Returns
    -------
    ndarray, shape (n_modes, 2 n_modes)
        ``[diag(phi_r(x)), 0]`` acting on the state ``[eta, eta']``.

    References
    ----------
    Thesis eq. (4.20).
    """
    length = link.beam_length
    x = link.output_position if position is None else position
    x = length if x != x else check_real("position", x, lo=0.0, hi=length)
    phi = link.mode_shapes(np.array([x]))[0]
    n = phi.size
    c = np.zeros((n, 2 * n))
    c[:, :n] = np.diag(phi)
    return readonly(c)


def smartlink_gramians(
    link: SmartLink,
    *,
    horizon: float | None = None,
    position: float | None = None,
) -> tuple[NDArray[Any], NDArray[Any]]:
    """State and output Gramians of each PZT pair alone, shapes ``(p, 2n, 2n)``, ``(p, n, n)``.

    Superposition (eq. 4.23): the Gramian of all pairs driven together is the sum over the
    first axis (``B B^T = sum_j b_j b_j^T``).  ``horizon`` [s] and ``position`` [m]
    default to the model's ``[controllability]`` values carried by ``link``.

    References
    ----------
    Thesis eqs. (4.18)–(4.23).
    """
    ss = link.system.to_state_space()
    p = ss.B.shape[1]
    b_each = np.stack([ss.B[:, [j]] for j in range(p)])
    a = np.broadcast_to(ss.A, (p, *ss.A.shape))
    t = link.horizon if horizon is None else horizon
    w = controllability_gramian(a, b_each, horizon=t)
    c = smartlink_output_matrix(link, position)
    wo = c @ w @ c.T
    return readonly(np.array(w)), readonly(np.array(wo))


def _link_indices(
    links: Sequence[SmartLink], horizon: float | None, position: float | None
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Indices (n_links, n_pairs) and superposed (n_links,), one batched Gramian call."""
    n_pairs = links[0].n_pairs
    sss = [lk.system.to_state_space() for lk in links]
    a = np.stack([np.broadcast_to(ss.A, (n_pairs, *ss.A.shape)) for ss in sss])
    b = np.stack([np.stack([ss.B[:, [j]] for j in range(n_pairs)]) for ss in sss])
    t = links[0].horizon if horizon is None else horizon
    w = controllability_gramian(a, b, horizon=t)
    cs = np.stack([smartlink_output_matrix(lk, position) for lk in links])
    wo = cs[:, None] @ w @ np.swapaxes(cs, -1, -2)[:, None]
    return (
        controllability_index(w),
        controllability_index(wo),
        controllability_index(w.sum(axis=1)),
        controllability_index(wo.sum(axis=1)),
    )


@dataclass(frozen=True)
class ControllabilitySweep:
    """State and output controllability indices of each PZT pair versus a parameter.

    Attributes
    ----------
    tip_mass_scale : ndarray, shape (n_scales,)
        Tip mass as a multiple of the model's nominal tip mass [-].
    parameter : str or None
        The swept ``--set`` key (None: tip mass only).
    values : ndarray, shape (n_values,)
        Values of ``parameter`` (``[nan]`` when none is swept).
    state_index, output_index : ndarray, shape (n_values, n_scales, n_pairs)
        Indices of eq. (4.19) / (4.22) for each pair driven alone.
    state_index_all, output_index_all : ndarray, shape (n_values, n_scales)
        Indices of the superposed Gramian of all pairs (eq. 4.23).
    omega : ndarray, shape (n_values, n_scales, n_modes)
        Natural frequencies [rad/s].
    horizon : float
        Gramian horizon [s] (inf: infinite horizon).
    position : float
        Output point of eq. (4.20) [m].
    reasons : tuple of str
        Per value, ``""`` where the map was computed, else why not as
        ``"code: message"`` with a code of :data:`INFEASIBLE_REASONS` (its indices and
        frequencies are NaN).  ``()`` means every value was computed.

    References
    ----------
    Thesis section 4.3.2, Fig. 4.8.
    """

    tip_mass_scale: NDArray[np.float64]
    parameter: str | None
    values: NDArray[np.float64]
    state_index: NDArray[np.float64]
    output_index: NDArray[np.float64]
    state_index_all: NDArray[np.float64]
    output_index_all: NDArray[np.float64]
    omega: NDArray[np.float64]
    horizon: float
    position: float
    reasons: tuple[str, ...] = ()

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Whether the map was computed at each value, shape ``(n_values,)``."""
        if not self.reasons:
            return readonly(np.ones(self.values.size, dtype=bool))
        return readonly(np.array([not r for r in self.reasons], dtype=bool))

    def points(self) -> list[dict[str, Any]]:
        """One record per value: ``{"value", "feasible", "reason", "message"}`` (the reason
        code and the model's message ``None`` where computed)."""
        out = []
        for v, ok, r in zip(
            self.values, self.feasible, self.reasons or [""] * self.values.size, strict=True
        ):
            code, _, msg = r.partition(": ")
            out.append(
                {
                    "value": float(v),
                    "feasible": bool(ok),
                    "reason": code or None,
                    "message": msg or None,
                }
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (NaN where a value was infeasible: ``null`` in the CLI's JSON)."""
        n_bad = int(np.count_nonzero(~self.feasible))
        return {
            "tip_mass_scale": self.tip_mass_scale.tolist(),
            "parameter": self.parameter,
            "values": self.values.tolist(),
            "state_controllability_index": self.state_index.tolist(),
            "output_controllability_index": self.output_index.tolist(),
            "state_controllability_index_all": self.state_index_all.tolist(),
            "output_controllability_index_all": self.output_index_all.tolist(),
            "natural_freq_hz": (self.omega / (2 * np.pi)).tolist(),
            "horizon_s": self.horizon,
            "position_m": self.position,
            "n_values": int(self.values.size),
            "n_infeasible": n_bad,
            "feasibility": self.points(),
        }

    def plot(self, ax: Any = None, *, kind: str = "state") -> Any:
        """Indices of each pair versus tip mass (Fig. 4.8), or versus the swept parameter
        for a map; drawn by :func:`flexpkm.plotting.smartlink.plot_controllability`."""
        from flexpkm.plotting.smartlink import plot_controllability

        return plot_controllability(self, ax, kind=kind)


def controllability_sweep(
    model: SmartLinkModel,
    tip_mass_scales: ArrayLike,
    *,
    n_modes: int = 3,
    parameter: str | None = None,
    values: Iterable[Any] | None = None,
    horizon: float | None = None,
    position: float | None = None,
    uniform: bool = False,
) -> ControllabilitySweep:
    """Controllability indices of every PZT pair over tip masses (and a model parameter).

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model.
    tip_mass_scales : array_like, shape (n_scales,)
        Tip masses as multiples of the nominal one (>= 0), e.g. ``np.linspace(0, 10, 41)``.
    n_modes : int
        Number of modes kept (the thesis controls the first three).
    parameter : str, optional
        A model key in the dotted form of :func:`flexpkm.models.with_overrides`
        (``"pzt.3.center"``, ``"beam.thickness"``) swept over ``values``; the result is a
        map ``(n_values, n_scales, n_pairs)``.
    values : iterable of float, optional
        Values of ``parameter`` (finite reals; numpy arrays allowed).
    horizon : float, optional
        Gramian horizon [s] (``math.inf``: infinite); default the model's
        ``controllability.horizon``.
    position : float, optional
        Output point of eq. (4.20) [m]; default the model's
        ``controllability.output_position`` (or the tip).
    uniform : bool
        Use the uniform-beam model (PZT mechanical effect neglected).

    Returns
    -------
    ControllabilitySweep
        A value of ``parameter`` the model rejects (a PZT pair overlapping its neighbour,
        a point beyond the beam, a non-positive dimension: ``invalid_model``) or whose
        link cannot be analysed (``analysis_failed``) is recorded as infeasible in
        ``reasons``, with NaN indices, as :func:`flexpkm.sweep.run_sweep` records a point;
        the other values are computed as if alone.

    References
    ----------
    Thesis section 4.3.2, eqs. (4.18)–(4.23), Fig. 4.8.
    """
    if not isinstance(model, SmartLinkModel):
        raise InputError(f"model must be a SmartLinkModel, got {type(model).__name__}")
    scales = check_tip_mass_scales(tip_mass_scales)
    if (parameter is None) != (values is None):
        raise InputError("parameter and values must be given together")
    vals: list[float] = (
        [math.nan]
        if values is None
        else [float(v) for v in check_array("values", list(values), ndim=1)]
    )
    if not vals:
        raise InputError("values must hold at least one value")
    base = model
    n_pairs = len(base.pzt)
    st = np.full((len(vals), scales.size, n_pairs), np.nan)
    ou = np.full_like(st, np.nan)
    st_all = np.full((len(vals), scales.size), np.nan)
    ou_all = np.full_like(st_all, np.nan)
    om = np.full((len(vals), scales.size, n_modes), np.nan)
    pos_used = t_used = math.nan
    reasons = [""] * len(vals)
    for iv, val in enumerate(vals):
        if parameter is None:
            links = tip_mass_family(base, scales, n_modes=n_modes, uniform=uniform)
        else:
            try:
                mdl = with_overrides(base, {parameter: val})
            except ModelFileError as exc:
                reasons[iv] = f"invalid_model: {exc}"
                continue
            try:
                links = tip_mass_family(mdl, scales, n_modes=n_modes, uniform=uniform)
            except FlexpkmError as exc:
                reasons[iv] = f"analysis_failed: {exc}"
                continue
        st[iv], ou[iv], st_all[iv], ou_all[iv] = _link_indices(links, horizon, position)
        om[iv] = np.stack([lk.omega for lk in links])
        pos_used = links[0].output_position if position is None else float(position)
        t_used = links[0].horizon if horizon is None else float(horizon)
    return ControllabilitySweep(
        tip_mass_scale=readonly(np.array(scales)),
        parameter=parameter,
        values=readonly(np.array(vals, dtype=float)),
        state_index=readonly(st),
        output_index=readonly(ou),
        state_index_all=readonly(st_all),
        output_index_all=readonly(ou_all),
        omega=readonly(om),
        horizon=t_used,
        position=pos_used,
        reasons=tuple(reasons) if any(reasons) else (),
    )


@dataclass(frozen=True)
class SmartLinkStudy:
    """Frequencies, collocated residues and controllability of selected pairs per tip mass.

    What ``flexpkm smartlink --json`` prints (one record per tip-mass value).

    Attributes
    ----------
    tip_mass_scale : ndarray, shape (n_scales,)
        Tip masses as multiples of the nominal one [-].
    pairs : tuple of int
        The reported PZT pairs (1-based).
    uniform : bool
        Uniform-beam model used.
    omega : ndarray, shape (n_scales, n_modes)
        Natural frequencies [rad/s].
    residues : ndarray, shape (n_scales, n_sel, n_modes)
        Collocated residues F_r of each selected pair [V/V rad^2/s^2].
    state_index, output_index : ndarray, shape (n_scales, n_sel)
        Indices of eqs. (4.19) and (4.22) of each selected pair.
    links : tuple of SmartLink
        The underlying models (for plots).

    References
    ----------
    Thesis sections 4.1.4, 4.2, 4.3; Table 5.1.
    """

    tip_mass_scale: NDArray[np.float64]
    pairs: tuple[int, ...]
    uniform: bool
    omega: NDArray[np.float64]
    residues: NDArray[np.float64]
    state_index: NDArray[np.float64]
    output_index: NDArray[np.float64]
    links: tuple[SmartLink, ...]

    def records(self) -> list[dict[str, Any]]:
        """One JSON-ready record per tip mass."""
        return [
            {
                "tip_mass_scale": float(s),
                "pairs": list(self.pairs),
                "uniform": self.uniform,
                "natural_freq_hz": (self.omega[k] / (2 * np.pi)).tolist(),
                # F_r of G(s) = sum F_r / (s^2 + w_r^2), G in V/V: [rad^2/s^2]
                "residues_rad2_per_s2": self.residues[k].tolist(),
                "state_controllability_index": self.state_index[k].tolist(),
                "output_controllability_index": self.output_index[k].tolist(),
            }
            for k, s in enumerate(self.tip_mass_scale)
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: ``{"pairs", "uniform", "results": records()}``."""
        return {"pairs": list(self.pairs), "uniform": self.uniform, "results": self.records()}


def smartlink_study(
    model: SmartLinkModel,
    tip_mass_scales: ArrayLike,
    *,
    pairs: Sequence[int] | None = None,
    n_modes: int = 3,
    uniform: bool = False,
    horizon: float | None = None,
    position: float | None = None,
) -> SmartLinkStudy:
    """Smart-link summary per tip mass: frequencies, residues, controllability indices.

    Parameters
    ----------
    model : SmartLinkModel
        Smart-link model.
    tip_mass_scales : array_like, shape (n_scales,)
        Tip masses as multiples of the nominal one (>= 0).
    pairs : sequence of int, optional
        PZT pairs to report (1-based; default all).
    n_modes : int
        Modes kept.
    uniform : bool
        Uniform-beam model.
    horizon, position
        As for :func:`controllability_sweep`.

    Returns
    -------
    SmartLinkStudy

    References
    ----------
    Thesis sections 4.1.4–4.3, eqs. (4.17)–(4.23), Table 5.1.
    """
    if not isinstance(model, SmartLinkModel):
        raise InputError(f"model must be a SmartLinkModel, got {type(model).__name__}")
    mdl = model
    scales = check_tip_mass_scales(tip_mass_scales)
    n_pairs = len(mdl.pzt)
    sel = tuple(range(1, n_pairs + 1)) if pairs is None else tuple(pairs)
    for p in sel:
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or not 1 <= p <= n_pairs:
            raise InputError(f"pair must be an integer in 1..{n_pairs}, got {describe(p)}")
    links = tip_mass_family(mdl, scales, n_modes=n_modes, uniform=uniform)
    st, ou, _, _ = _link_indices(links, horizon, position)
    idx = [p - 1 for p in sel]
    res = np.stack([np.stack([lk.residues[j, j] for j in idx]) for lk in links])
    return SmartLinkStudy(
        tip_mass_scale=readonly(np.array(scales)),
        pairs=sel,
        uniform=bool(uniform),
        omega=readonly(np.stack([lk.omega for lk in links])),
        residues=readonly(res),
        state_index=readonly(np.array(st[:, idx])),
        output_index=readonly(np.array(ou[:, idx])),
        links=links,
    )

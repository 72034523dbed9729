"""Model updating from a test: mode pairing, modal damping, parameter identification.

* :func:`compare_modes` pairs test modes with model modes by the modal assurance
  criterion (MAC) and frequency, and tabulates frequency errors and MACs.  Model modes
  whose frequencies coincide (the pairs of a symmetric machine) are one repeated mode: a
  test mode is compared with the *subspace* they span (``MAC = |Q^H a|^2 / |a|^2``, ``Q``
  an orthonormal basis of the model shapes at the test dofs), since the test sees some
  combination of them.
* :func:`update_damping` is the thesis's use of a test (section 3.2.3): the model takes
  the identified modal damping of every paired mode (``damping.zeta``, one value per mode
  in frequency order; a repeated mode's members all take it).
* :func:`update_parameters` identifies chosen model values — any key of
  :func:`flexpkm.models.with_overrides`, e.g. ``"structure.servo_stiffness"`` — by
  least squares on the paired frequencies, the shapes and/or the FRFs, with
  finite-difference sensitivities, and says which of them the test determines.

Residuals (each divided by its a-priori standard deviation ``sigma``)
---------------------------------------------------------------------
* ``"frequency"``: ``omega_model / omega_test - 1`` per paired mode (``sigma_freq``);
* ``"shape"``: the part of the test shape outside the paired model (sub)space,
  ``(a - P a) / |a|`` (real and imaginary parts; its squared norm is ``1 - MAC``;
  ``sigma_shape``);
* ``"frf"``: ``ln|H_model| - ln|H_test|`` on every line of a band and every measured pair
  (``sigma_frf``, plus the random error of an H1 estimate from its coherence and number
  of averages), the model evaluated as the test measured it (form, exponential window).

Parameters are identified as ``ln p`` (positive values; a relative step ``h`` for the
forward-difference sensitivities).  At the solution, the weighted sensitivity matrix
``S = d r / d ln p`` gives the covariance ``(S^T S)^+`` of ``ln p`` (so ``sqrt`` of its
diagonal is the relative standard deviation of ``p``), the correlations, and the singular
values: a direction of parameter space is determined when its singular value is at least
``1 / identifiable_std``; a parameter is determined when its own relative standard
deviation is below ``identifiable_std``.

References
----------
M. I. Friswell, J. E. Mottershead, *Finite Element Model Updating in Structural
Dynamics*, Kluwer 1995, chapters 6-7 (sensitivity-based updating, weighting, ill
conditioning and identifiability by the singular values); R. J. Allemang, "The modal
assurance criterion - twenty years of use and abuse", Sound and Vibration 37(8) (2003)
(MAC, pairing); Thesis section 3.2.3 (modal damping from the tests into the FE model),
section 6.2 (joint stiffness and damping to be obtained from experiments).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel

from flexpkm._validation import check_real, readonly
from flexpkm.ema._adapters import mac, with_overrides
from flexpkm.ema.identify import _ipow, _orthonormal
from flexpkm.ema.records import FRF_FORMS, Channel, FRFData, ModalTable
from flexpkm.ema.setups import ModalPrediction
from flexpkm.errors import InputError

__all__ = [
    "RESIDUALS",
    "DampingUpdate",
    "ModeComparison",
    "ParameterUpdate",
    "TestSetup",
    "compare_modes",
    "model_value",
    "update_damping",
    "update_parameters",
]

#: Residual kinds of :func:`update_parameters`.
RESIDUALS = ("frequency", "shape", "frf")


class TestSetup(Protocol):
    """What the updating needs of a setup (:class:`~flexpkm.ema.MachineSetup`,
    :class:`~flexpkm.ema.SmartLinkSetup`): the model's modes at the test dofs."""

    def predict(self, model: Any) -> ModalPrediction:
        """The model's modes at the test's dofs."""
        ...  # pragma: no cover

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        ...  # pragma: no cover


# ------------------------------------------------------------------------------ pairing


def _match(
    chans: Sequence[Channel], model_chans: Sequence[Channel], what: str
) -> tuple[list[int], list[float]]:
    """Index of each channel among the model's (same node and axis) and the sign between
    their directions."""
    index = {c.dof: (k, c.direction) for k, c in enumerate(model_chans)}
    rows, signs = [], []
    for c in chans:
        if c.dof not in index:
            known = ", ".join(f"{d.label} ({d.name})" if d.name else d.label for d in model_chans)
            raise InputError(
                f"{what} {c.label} has no counterpart in the model; the model's dofs are {known}"
            )
        k, d = index[c.dof]
        rows.append(k)
        signs.append(float(np.sign(c.direction) * np.sign(d)) if c.direction and d else 1.0)
    return rows, signs


def _common_dofs(test: ModalTable, model: ModalTable) -> tuple[NDArray[Any], NDArray[Any]]:
    """Test shapes and model shapes on the test's measured dofs (signs applied)."""
    measured = np.flatnonzero(np.any(np.asarray(test.shapes) != 0, axis=1))  # UFF 55: X, Y, Z
    if not measured.size:
        raise InputError("the test table has no measured dof (every shape component is 0)")
    rows, signs = _match([test.dofs[i] for i in measured], model.dofs, "test dof")
    a = np.asarray(test.shapes)[measured]
    b = np.asarray(model.shapes)[rows] * np.asarray(signs)[:, None]
    return a, b


def _repeated_groups(omega: NDArray[np.float64], tol: float) -> list[list[int]]:
    groups: list[list[int]] = []
    for r in range(omega.size):
        if groups and abs(omega[r] - omega[groups[-1][-1]]) <= tol * omega[r]:
            groups[-1].append(r)
        else:
            groups.append([r])
    return groups


def _mac_matrix(a: NDArray[Any], b: NDArray[Any], groups: list[list[int]]) -> NDArray[np.float64]:
    m = np.array(mac(a, b), dtype=float)
    na = np.real(np.einsum("ij,ij->j", a.conj(), a))
    # a model mode that does not move the measured dofs (round-off-sized shape there) is
    # unobservable: its MAC with anything is 0, not the MAC of round-off
    nb = np.sqrt(np.real(np.einsum("ij,ij->j", b.conj(), b)))
    seen = nb > 1e-8 * max(float(nb.max(initial=0.0)), 1e-300)
    m[:, ~seen] = 0.0
    for g in groups:
        if len(g) > 1 and np.any(seen[g]):
            q = _orthonormal(b[:, g])
            with np.errstate(divide="ignore", invalid="ignore"):
                proj = np.sum(np.abs(q.conj().T @ a) ** 2, axis=0) / na
            m[:, g] = np.nan_to_num(proj)[:, None]
    return np.asarray(np.clip(m, 0.0, 1.0), dtype=float)


def _assign(
    macs: NDArray[np.float64],
    w_test: NDArray[np.float64],
    w_model: NDArray[np.float64],
    freq_weight: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """One model mode per test mode, minimising ``sum (1 - MAC) + w |ln(f_m / f_t)|``."""
    from scipy.optimize import linear_sum_assignment

    cost = (1.0 - macs) + freq_weight * np.abs(np.log(w_model[None, :] / w_test[:, None]))
    rows, cols = linear_sum_assignment(cost)
    return rows.astype(np.int64), cols.astype(np.int64)


@dataclass(frozen=True, eq=False)
class ModeComparison:
    """Test modes against model modes (result of :func:`compare_modes`).

    Attributes
    ----------
    test : ModalTable
        The test's modes.
    model : ModalTable
        The model's modes at the test dofs.
    mac_matrix : ndarray, shape (n_test, n_model)
        MAC of every test mode with every model mode; for a repeated model mode, the MAC
        with the subspace of its members (the same value in each member's column) [-].
    test_index, model_index : ndarray, shape (n_pairs,), int
        The pairs (0-based), sorted by test mode.
    repeated : tuple of tuple of int
        Groups of model modes (0-based) with coinciding frequencies.
    mac_min : float
        Smallest MAC a pair needs [-].
    """

    test: ModalTable
    model: ModalTable
    mac_matrix: NDArray[np.float64]
    test_index: NDArray[np.int64]
    model_index: NDArray[np.int64]
    repeated: tuple[tuple[int, ...], ...]
    mac_min: float

    @property
    def n_pairs(self) -> int:
        """Number of paired modes."""
        return int(self.test_index.size)

    @property
    def mac(self) -> NDArray[np.float64]:
        """MAC of each pair, shape (n_pairs,) [-]."""
        return readonly(self.mac_matrix[self.test_index, self.model_index])

    @property
    def freq_error(self) -> NDArray[np.float64]:
        """``f_model / f_test - 1`` of each pair, shape (n_pairs,) [-]."""
        return readonly(self.model.omega[self.model_index] / self.test.omega[self.test_index] - 1)

    @property
    def unpaired_test(self) -> NDArray[np.int64]:
        """Test modes (0-based) without a model partner."""
        return readonly(np.setdiff1d(np.arange(self.test.n_modes), self.test_index))

    @property
    def unpaired_model_in_band(self) -> NDArray[np.int64]:
        """Model modes (0-based) between the lowest and highest test mode that no test mode
        paired with, nor any member of their repeated group (unobserved modes)."""
        lo, hi = float(self.test.omega.min()), float(self.test.omega.max())
        seen: set[int] = set()
        for m in self.model_index:
            seen.update(next(g for g in self.repeated if m in g))
        w = self.model.omega
        return readonly(
            np.array(
                [r for r in range(w.size) if lo <= w[r] <= hi and r not in seen], dtype=np.int64
            )
        )

    def plot(self, ax: Any = None) -> Any:
        """The MAC matrix (see :func:`flexpkm.plotting.ema.plot_mac`)."""
        from flexpkm.plotting.ema import plot_mac

        return plot_mac(self, ax)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready table: one entry per pair, the unpaired modes, the MAC matrix."""
        pairs = []
        for t, m, e, c in zip(
            self.test_index, self.model_index, self.freq_error, self.mac, strict=True
        ):
            group = next(g for g in self.repeated if int(m) in g)
            pairs.append(
                {
                    "test_mode": int(t) + 1,
                    "model_mode": int(m) + 1,
                    "test_freq_hz": float(self.test.freq_hz[t]),
                    "model_freq_hz": float(self.model.freq_hz[m]),
                    "freq_error": float(e),
                    "mac": float(c),
                    "test_zeta": float(self.test.zeta[t]),
                    "model_zeta": float(self.model.zeta[m]),
                    "repeated_with": [int(g) + 1 for g in group if g != m],
                }
            )
        return {
            "pairs": pairs,
            "unpaired_test_modes": [int(t) + 1 for t in self.unpaired_test],
            "unobserved_model_modes": [
                {"model_mode": int(r) + 1, "model_freq_hz": float(self.model.freq_hz[r])}
                for r in self.unpaired_model_in_band
            ],
            "mac_min": self.mac_min,
            "mac_matrix": self.mac_matrix.tolist(),
        }


def compare_modes(
    test: ModalTable,
    model: ModalTable | ModalPrediction,
    *,
    mac_min: float = 0.8,
    freq_weight: float = 1.0,
    repeated_tol: float = 1e-6,
) -> ModeComparison:
    """Pair test modes with model modes by MAC and frequency.

    The assignment minimises ``sum (1 - MAC) + freq_weight |ln(f_model / f_test)|`` over
    one-to-one pairs (Hungarian algorithm); pairs with ``MAC < mac_min`` are dropped.

    Parameters
    ----------
    test : ModalTable
        Identified modes (shapes at the test's dofs; dofs whose shape is 0 in every mode
        are taken as not measured).
    model : ModalTable or ModalPrediction
        The model's modes at (at least) the test's dofs, matched by node and direction.
    mac_min : float
        Smallest MAC of a pair [-].
    freq_weight : float
        Weight of the frequency distance against ``1 - MAC`` [-].
    repeated_tol : float
        Relative frequency difference below which model modes are one repeated mode [-].

    Returns
    -------
    ModeComparison

    Raises
    ------
    InputError
        A test dof the model does not have, or bad options.

    References
    ----------
    Allemang 2003; Friswell & Mottershead 1995, section 6.2 (mode pairing).
    """
    table = model.modes if isinstance(model, ModalPrediction) else model
    if not isinstance(test, ModalTable) or not isinstance(table, ModalTable):
        raise InputError("test and model must be ModalTable objects (model: or a prediction)")
    mmin = check_real("mac_min", mac_min, lo=0.0, hi=1.0)
    fw = check_real("freq_weight", freq_weight, lo=0.0)
    rtol = check_real("repeated_tol", repeated_tol, lo=0.0, hi=0.1)
    a, b = _common_dofs(test, table)
    groups = _repeated_groups(np.asarray(table.omega), rtol)
    macs = _mac_matrix(a, b, groups)
    rows, cols = _assign(macs, np.asarray(test.omega), np.asarray(table.omega), fw)
    ok = macs[rows, cols] >= mmin
    rows, cols = rows[ok], cols[ok]
    order = np.argsort(rows)
    return ModeComparison(
        test=test,
        model=table,
        mac_matrix=readonly(macs),
        test_index=readonly(rows[order]),
        model_index=readonly(cols[order]),
        repeated=tuple(tuple(g) for g in groups),
        mac_min=mmin,
    )


# ------------------------------------------------------------------------------ damping


@dataclass(frozen=True, eq=False)
class DampingUpdate:
    """Result of :func:`update_damping`.

    Attributes
    ----------
    model : pydantic model
        The updated model (``damping.zeta`` replaced).
    zeta : ndarray, shape (n_model_modes,)
        The new ``damping.zeta`` list (model modes in frequency order) [-].
    updated : ndarray, shape (n_model_modes,), bool
        Which entries came from the test.
    before, after : ModeComparison
        Test against the model before and after the update.
    """

    model: BaseModel
    zeta: NDArray[np.float64]
    updated: NDArray[np.bool_]
    before: ModeComparison
    after: ModeComparison

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: the new damping list and the comparisons."""
        return {
            "damping.zeta": self.zeta.tolist(),
            "updated_modes": [int(r) + 1 for r in np.flatnonzero(self.updated)],
            "before": self.before.to_dict(),
            "after": self.after.to_dict(),
        }


def update_damping(
    model: BaseModel,
    test: ModalTable,
    setup: TestSetup,
    *,
    mac_min: float = 0.8,
    freq_weight: float = 1.0,
) -> DampingUpdate:
    """Give the model the identified modal damping of the modes the test paired.

    Each paired model mode (and every member of its repeated group) takes the test's
    damping ratio, less the share of the model's discrete dashpots; the other modes keep
    theirs.  ``damping.zeta`` then lists one value per model mode in frequency order (a
    list's last value holds for the modes beyond it); it applies by mode number in every
    configuration, as the modal damping of the thesis's FE model does.

    Parameters
    ----------
    model : PKMModel or SmartLinkModel
        The model the setup predicts.
    test : ModalTable
        Identified modes.
    setup : MachineSetup or SmartLinkSetup
        Where the test measured.
    mac_min, freq_weight : float
        Pairing options of :func:`compare_modes`.

    Returns
    -------
    DampingUpdate

    Raises
    ------
    InputError
        If no test mode pairs with a model mode.

    References
    ----------
    Thesis section 3.2.3 ("the damping ratios of the joints were incorporated by updating
    the FE model with the modal damping obtained from experiments").
    """
    pred = setup.predict(model)
    before = compare_modes(test, pred, mac_min=mac_min, freq_weight=freq_weight)
    if before.n_pairs == 0:
        raise InputError(f"no test mode pairs with a model mode (MAC >= {before.mac_min:g})")
    zeta = np.asarray(pred.modes.zeta) - np.asarray(pred.zeta_discrete)
    updated = np.zeros(zeta.size, dtype=bool)
    for t, m in zip(before.test_index, before.model_index, strict=True):
        group = next(g for g in before.repeated if int(m) in g)
        for r in group:
            if r == m or not updated[r]:
                zeta[r] = max(float(test.zeta[t]) - float(pred.zeta_discrete[r]), 0.0)
                updated[r] = True
    new = with_overrides(model, {"damping.zeta": [float(z) for z in zeta]})
    after = compare_modes(test, setup.predict(new), mac_min=mac_min, freq_weight=freq_weight)
    return DampingUpdate(new, readonly(zeta), readonly(updated), before, after)


# --------------------------------------------------------------------------- parameters


def _lookup(data: Any, parts: Sequence[str], key: str) -> Any:
    node = data
    for i, part in enumerate(parts):
        where = ".".join(parts[: i + 1])
        if isinstance(node, Mapping):
            if part not in node:
                raise InputError(f"parameter {key!r}: the model has no key {where!r}")
            node = node[part]
        elif isinstance(node, (list, tuple)):
            if not part.isdigit() or not 1 <= int(part) <= len(node):
                raise InputError(
                    f"parameter {key!r}: {where!r} must number an entry 1..{len(node)}"
                )
            node = node[int(part) - 1]
        else:
            raise InputError(f"parameter {key!r}: {'.'.join(parts[:i])!r} is not a table")
    return node


def model_value(model: BaseModel, key: str) -> Any:
    """The value of a dotted model key (list entries numbered from 1), as
    :func:`flexpkm.models.with_overrides` addresses it.

    Raises
    ------
    InputError
        A key the model does not have.
    """
    if not isinstance(model, BaseModel):
        raise InputError(f"model must be a loaded model, got {type(model).__name__}")
    parts = [p.strip() for p in str(key).split(".")]
    if not parts or any(not p for p in parts):
        raise InputError(f"parameter keys must be dotted.key strings, got {key!r}")
    return _lookup(model.model_dump(mode="python"), parts, key)


@dataclass(frozen=True, eq=False)
class ParameterUpdate:
    """Result of :func:`update_parameters`.

    Attributes
    ----------
    keys : tuple of str
        The identified model keys.
    start, value : ndarray, shape (n_par,)
        Start and identified values (the model's units, SI).
    std : ndarray, shape (n_par,)
        Relative standard deviation of each identified value (1 sigma, from the a-priori
        residual sigmas) [-].
    correlation : ndarray, shape (n_par, n_par)
        Correlation of the identified ``ln p`` [-].
    singular_values : ndarray, shape (n_par,)
        Of the weighted sensitivity matrix, descending [-].
    directions : ndarray, shape (n_par, n_par)
        Column ``k``: the parameter combination (in ``ln p``) of singular value ``k``.
    rank : int
        Number of directions the test determines (singular value ``>= 1 / identifiable_std``).
    identifiable_std : float
        The relative standard deviation below which a parameter counts as determined [-].
    determined : ndarray, shape (n_par,), bool
        Whether each parameter is determined (``std < identifiable_std``).
    statements : tuple of str
        Per parameter, what the test says about it.
    sensitivity : ndarray, shape (n_res, n_par)
        Weighted sensitivities ``d r / d ln p`` at the solution [-].
    residuals : tuple of str
        The residual kinds used.
    residual_rms : float
        RMS of the weighted residuals at the solution (about 1 when the sigmas are right).
    model : pydantic model
        The model with the identified values.
    before, after : ModeComparison
        Test against the start model and the updated one.
    n_evaluations : int
        Model evaluations (FE or smart-link solutions) used.
    message : str
        The optimiser's exit message.
    """

    keys: tuple[str, ...]
    start: NDArray[np.float64]
    value: NDArray[np.float64]
    std: NDArray[np.float64]
    correlation: NDArray[np.float64]
    singular_values: NDArray[np.float64]
    directions: NDArray[np.float64]
    rank: int
    identifiable_std: float
    determined: NDArray[np.bool_]
    statements: tuple[str, ...]
    sensitivity: NDArray[np.float64]
    residuals: tuple[str, ...]
    residual_rms: float
    model: BaseModel
    before: ModeComparison
    after: ModeComparison
    n_evaluations: int
    message: str

    def plot(self) -> Any:
        """Before/after frequency errors and the sensitivities (see
        :func:`flexpkm.plotting.ema.update_figure`)."""
        from flexpkm.plotting.ema import update_figure

        return update_figure(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: the parameters, their identifiability, the comparisons."""
        params = [
            {
                "key": k,
                "start": float(s),
                "value": float(v),
                "std_rel": float(sd),
                "determined": bool(d),
                "statement": st,
            }
            for k, s, v, sd, d, st in zip(
                self.keys,
                self.start,
                self.value,
                self.std,
                self.determined,
                self.statements,
                strict=True,
            )
        ]
        return {
            "parameters": params,
            "residuals": list(self.residuals),
            "residual_rms": self.residual_rms,
            "rank": self.rank,
            "identifiable_std": self.identifiable_std,
            "determined_combinations": [
                {
                    "ln_coefficients": dict(
                        zip(self.keys, (float(v) for v in self.directions[:, k]), strict=True)
                    ),
                    "std": float(1.0 / self.singular_values[k]),
                }
                for k in range(self.rank)
            ],
            "singular_values": self.singular_values.tolist(),
            "directions": self.directions.tolist(),
            "correlation": self.correlation.tolist(),
            "n_evaluations": self.n_evaluations,
            "message": self.message,
            "before": self.before.to_dict(),
            "after": self.after.to_dict(),
        }


def _frf_model(
    pred: ModalPrediction, frf: FRFData, rows: NDArray[Any], cols: NDArray[Any], sign: Any
) -> NDArray[Any]:
    """The model's FRFs of the test's pairs, as measured (form, window): (n_o, n_i, n_f).

    The predictions' systems have displacement outputs only (no ``Cv_modal``, no ``D``)."""
    sysm = pred.system
    s = 1j * np.asarray(frf.omega) + frf.window_decay
    k = FRF_FORMS[frf.form]
    lam_den = (
        s[None, :] ** 2
        + 2 * (sysm.zeta * sysm.omega)[:, None] * s[None, :]
        + (sysm.omega**2)[:, None]
    )
    c = sysm.C_modal[rows]  # (n_o, n_modes)
    b = sysm.B_modal[:, cols]  # (n_modes, n_i)
    h = np.einsum("or,ri,rf->oif", c, b, 1.0 / lam_den) * _ipow(s, k)[None, None, :]
    return np.asarray(h * sign[:, :, None])


class _Problem:
    """The least-squares problem in ``x = ln p`` with the pairing held for the test modes."""

    def __init__(
        self,
        model: BaseModel,
        test: ModalTable,
        setup: TestSetup,
        keys: tuple[str, ...],
        residuals: tuple[str, ...],
        frf: FRFData | None,
        sigma: tuple[float, float, float],
        freq_weight: float,
    ) -> None:
        self.model, self.test, self.setup, self.keys = model, test, setup, keys
        self.residuals, self.frf, self.sigma = residuals, frf, sigma
        self.freq_weight = freq_weight
        self.n_eval = 0
        self.used: NDArray[np.int64] = np.zeros(0, dtype=np.int64)
        self._cache: dict[bytes, tuple[NDArray[Any], ModalPrediction]] = {}
        self._frf_map: tuple[NDArray[Any], NDArray[Any], NDArray[Any]] | None = None

    def model_at(self, x: NDArray[np.float64]) -> BaseModel:
        return with_overrides(
            self.model, {k: float(np.exp(v)) for k, v in zip(self.keys, x, strict=True)}
        )

    def predict(self, x: NDArray[np.float64]) -> ModalPrediction:
        self.n_eval += 1
        return self.setup.predict(self.model_at(x))

    def _frf_pairs(self, pred: ModalPrediction) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
        if self._frf_map is None:
            assert self.frf is not None
            rows, so = _match(self.frf.outputs, pred.modes.dofs, "FRF output")
            cols, si = _match(self.frf.inputs, pred.modes.references, "FRF reference")
            self._frf_map = (np.asarray(rows), np.asarray(cols), np.outer(so, si))
        return self._frf_map

    def frf_sigma(self, floor: float) -> NDArray[np.float64]:
        """Standard deviation of ``ln|H|`` per line: ``floor`` and, with coherence and
        averages, the H1 estimate's random error ``(1 - g^2) / (2 n g^2)`` (Bendat &
        Piersol 2010, chapter 9: random error of a gain-factor estimate), so that noisy
        lines (anti-resonances) weigh less."""
        assert self.frf is not None
        var = np.full(self.frf.H.shape, floor**2)
        coh, n = self.frf.coherence, self.frf.n_averages
        if coh is not None and n:
            g2 = np.clip(np.asarray(coh), 1e-12, 1.0)
            var = var + (1.0 - g2) / (2.0 * n * g2)
        return np.asarray(np.sqrt(var), dtype=float)

    def residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        key = np.asarray(x, float).tobytes()
        if key in self._cache:
            return self._cache[key][0]
        pred = self.predict(x)
        r = self._residual(pred)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = (r, pred)
        return r

    def _residual(self, pred: ModalPrediction) -> NDArray[np.float64]:
        sf, ss, sh = self.sigma
        parts: list[NDArray[np.float64]] = []
        if "frequency" in self.residuals or "shape" in self.residuals:
            a, b = _common_dofs(self.test, pred.modes)
            groups = _repeated_groups(np.asarray(pred.modes.omega), 1e-6)
            a_u = a[:, self.used]
            if b.shape[1] < self.used.size:
                raise InputError(
                    f"the model has {b.shape[1]} modes for {self.used.size} paired test modes"
                )
            macs = _mac_matrix(a_u, b, groups)
            rows, cols = _assign(
                macs,
                np.asarray(self.test.omega)[self.used],
                np.asarray(pred.modes.omega),
                self.freq_weight,
            )
            paired = np.empty(self.used.size, dtype=np.int64)
            paired[rows] = cols
            if "frequency" in self.residuals:
                w_t = np.asarray(self.test.omega)[self.used]
                parts.append((np.asarray(pred.modes.omega)[paired] / w_t - 1.0) / sf)
            if "shape" in self.residuals:
                for i, m in enumerate(paired):
                    group = next(g for g in groups if m in g)
                    q = _orthonormal(b[:, group])
                    v = a_u[:, i]
                    d = (v - q @ (q.conj().T @ v)) / np.linalg.norm(v)
                    parts.append(np.concatenate([d.real, d.imag]) / ss)
        if "frf" in self.residuals:
            assert self.frf is not None
            rows_, cols_, sign = self._frf_pairs(pred)
            hm = _frf_model(pred, self.frf, rows_, cols_, sign)
            with np.errstate(divide="ignore"):
                d = np.log(np.abs(hm) + 1e-300) - np.log(np.abs(np.asarray(self.frf.H)) + 1e-300)
            parts.append((d / self.frf_sigma(sh)).reshape(-1))
        return np.concatenate(parts)

    def jacobian(self, x: NDArray[np.float64], h: float) -> NDArray[np.float64]:
        r0 = self.residual(x)
        J = np.empty((r0.size, x.size))
        for j in range(x.size):
            xp = np.array(x, float)
            xp[j] += h
            J[:, j] = (self.residual(xp) - r0) / h
        return J


def _identifiability(
    S: NDArray[np.float64], keys: tuple[str, ...], std_max: float
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    int,
    NDArray[np.bool_],
    tuple[str, ...],
]:
    from scipy.linalg import null_space

    n = S.shape[1]
    _, sv_, vt = np.linalg.svd(S, full_matrices=False)
    sv = np.zeros(n)
    sv[: sv_.size] = sv_  # fewer residuals than parameters: the rest have no sensitivity
    V = vt.T if vt.shape[0] == n else np.hstack([vt.T, null_space(vt)])
    rank = int(np.count_nonzero(sv >= 1.0 / std_max))
    with np.errstate(divide="ignore"):
        inv = np.where(sv > 1e-12 * max(float(sv[0]), 1e-300), 1.0 / sv**2, np.inf)
    cov = (V * np.where(np.isfinite(inv), inv, 0.0)) @ V.T
    # a direction with no sensitivity leaves its parameters undetermined (infinite variance)
    var = np.diag(cov).copy()
    for k in range(n):
        if not np.isfinite(inv[k]):
            var[np.abs(V[:, k]) > 1e-6] = np.inf
    std = np.sqrt(var)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)
    corr = np.nan_to_num(corr)
    np.fill_diagonal(corr, 1.0)
    col = np.linalg.norm(S, axis=0)
    determined = std < std_max
    statements = []
    for j in range(n):
        if col[j] < 1e-9 * max(float(col.max()), 1e-300) or col[j] == 0:
            statements.append("not determined: the test residuals do not depend on it")
            continue
        if determined[j]:
            statements.append(f"determined to {100 * std[j]:.3g} % (1 sigma)")
            continue
        others = [i for i in range(n) if i != j]
        if others:
            i = max(others, key=lambda ii: abs(corr[j, ii]))
            if abs(corr[j, i]) > 0.95:
                statements.append(
                    f"not determined alone: correlated with {keys[i]} "
                    f"(r = {corr[j, i]:+.3f}), the test fixes a combination of them"
                )
                continue
        if math.isfinite(std[j]):
            statements.append(f"not determined ({100 * std[j]:.3g} % 1 sigma)")
        else:
            statements.append("not determined: no independent sensitivity")
    return (
        std,
        corr,
        sv,
        V,
        rank,
        determined,
        tuple(statements),
    )


def update_parameters(
    model: BaseModel,
    test: ModalTable,
    setup: TestSetup,
    parameters: Mapping[str, float | None],
    *,
    residuals: Sequence[str] = ("frequency",),
    frf: FRFData | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    mac_min: float = 0.8,
    freq_weight: float = 1.0,
    sigma_freq: float = 1e-3,
    sigma_shape: float = 0.02,
    sigma_frf: float = 0.05,
    identifiable_std: float = 0.1,
    step: float = 1e-4,
    max_evaluations: int = 200,
) -> ParameterUpdate:
    """Identify model values from a test by least squares on frequencies, shapes or FRFs.

    The test modes paired at the start (MAC ``>= mac_min``) are fitted; at each model
    evaluation each of them takes the model mode that the pairing assigns to it then (mode
    order may change with the parameters).  If the pairing at the solution pairs other test
    modes, the fit is repeated with those (at most three times).

    Parameters
    ----------
    model : PKMModel or SmartLinkModel
        The start model.
    test : ModalTable
        Identified modes (e.g. :func:`~flexpkm.ema.identify_modes` ``.modes``).
    setup : MachineSetup or SmartLinkSetup
        Where the test measured (configuration and points, or the smart link's tip mass).
    parameters : mapping of str to float or None
        Model keys to identify (dotted, as :func:`flexpkm.models.with_overrides` takes
        them: ``"structure.servo_stiffness"``, ``"structure.revolute_stiffness"``,
        ``"damping.zeta"``, ``"tip.mass"`` ...) and their start values (None: the model's
        value).  Values must be positive (they are identified as ``ln p``).
    residuals : sequence of str
        ``"frequency"``, ``"shape"`` and/or ``"frf"`` (see the module notes).
    frf : FRFData, optional
        The measured FRFs (needed for ``"frf"``; its lines are all used: pass
        ``frf.band(lo, hi)``).
    bounds : mapping of str to (float, float), optional
        Bounds of a parameter (default start / 1000 .. start * 1000).
    mac_min, freq_weight : float
        Pairing options (see :func:`compare_modes`).
    sigma_freq, sigma_shape, sigma_frf : float
        A-priori standard deviations of the residuals [-] (0.1 % on a frequency, 2 % on a
        shape, 5 % on an FRF magnitude).
    identifiable_std : float
        Relative standard deviation below which a parameter counts as determined [-].
    step : float
        Forward-difference step in ``ln p`` [-].
    max_evaluations : int
        Largest number of optimiser iterations per fit.

    Returns
    -------
    ParameterUpdate

    Raises
    ------
    InputError
        Unknown or non-positive parameters, bad options, no paired mode, an FRF residual
        without FRFs.

    References
    ----------
    Friswell & Mottershead 1995, chapters 6-7; Thesis section 6.2 (joint stiffness and
    damping from experiments).
    """
    from scipy.optimize import least_squares

    if not isinstance(test, ModalTable):
        raise InputError(f"test must be a ModalTable, got {type(test).__name__}")
    if not isinstance(parameters, Mapping) or not parameters:
        raise InputError("parameters must map at least one model key to a start value or None")
    res_kinds = (residuals,) if isinstance(residuals, str) else tuple(residuals)
    if not res_kinds or any(r not in RESIDUALS for r in res_kinds):
        raise InputError(f"residuals must be some of {', '.join(RESIDUALS)}, got {residuals!r}")
    if "frf" in res_kinds and not isinstance(frf, FRFData):
        raise InputError("the 'frf' residual needs the measured FRFs (frf=FRFData)")
    keys = tuple(str(k) for k in parameters)
    start = []
    for key in keys:
        value = parameters[key]
        if value is None:
            value = model_value(model, key)
        else:
            model_value(model, key)  # the key must exist
        if value is None:
            raise InputError(f"parameter {key!r} has no value in the model: give a start value")
        start.append(check_real(f"parameter {key!r}", value, lo=0.0, lo_open=True))
    x0 = np.log(np.asarray(start, dtype=float))
    lo, hi = x0 - np.log(1e3), x0 + np.log(1e3)
    for key, b in (bounds or {}).items():
        if key not in keys:
            raise InputError(f"bounds: {key!r} is not an identified parameter")
        if not (isinstance(b, (tuple, list)) and len(b) == 2):
            raise InputError(f"bounds[{key!r}] must be (low, high), got {b!r}")
        b0 = check_real(f"bounds[{key!r}][0]", b[0], lo=0.0, lo_open=True)
        b1 = check_real(f"bounds[{key!r}][1]", b[1], lo=b0, lo_open=True)
        i = keys.index(key)
        lo[i], hi[i] = math.log(b0), math.log(b1)
        if not lo[i] <= x0[i] <= hi[i]:
            raise InputError(f"the start value of {key!r} lies outside its bounds")
    sigma = (
        check_real("sigma_freq", sigma_freq, lo=0.0, lo_open=True),
        check_real("sigma_shape", sigma_shape, lo=0.0, lo_open=True),
        check_real("sigma_frf", sigma_frf, lo=0.0, lo_open=True),
    )
    std_max = check_real("identifiable_std", identifiable_std, lo=0.0, lo_open=True)
    h = check_real("step", step, lo=1e-10, hi=0.1)
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int):
        raise InputError(f"max_evaluations must be an integer, got {max_evaluations!r}")
    prob = _Problem(
        model,
        test,
        setup,
        keys,
        res_kinds,
        frf,
        sigma,
        check_real("freq_weight", freq_weight, lo=0.0),
    )
    pred0 = prob.predict(x0)
    before = compare_modes(test, pred0, mac_min=mac_min, freq_weight=freq_weight)
    if before.n_pairs == 0 and res_kinds != ("frf",):
        raise InputError(f"no test mode pairs with a model mode (MAC >= {mac_min:g})")
    x = x0
    used = before.test_index
    message = ""
    after = before
    for _ in range(3):
        prob.used = np.asarray(used, dtype=np.int64)
        sol = least_squares(
            prob.residual,
            x,
            jac=lambda xx: prob.jacobian(xx, h),
            bounds=(lo, hi),
            method="trf",
            x_scale=1.0,
            max_nfev=max(int(max_evaluations), 1),
        )
        x, message = np.asarray(sol.x), str(sol.message)
        after = compare_modes(test, prob.predict(x), mac_min=mac_min, freq_weight=freq_weight)
        if np.array_equal(after.test_index, used) or after.n_pairs == 0:
            break
        used = after.test_index
    S = prob.jacobian(x, h)
    r = prob.residual(x)
    std, corr, sv, V, rank, determined, statements = _identifiability(S, keys, std_max)
    return ParameterUpdate(
        keys=keys,
        start=readonly(np.exp(x0)),
        value=readonly(np.exp(x)),
        std=readonly(std),
        correlation=readonly(corr),
        singular_values=readonly(sv),
        directions=readonly(V),
        rank=rank,
        identifiable_std=std_max,
        determined=readonly(determined),
        statements=statements,
        sensitivity=readonly(S),
        residuals=res_kinds,
        residual_rms=float(np.sqrt(np.mean(r**2))),
        model=prob.model_at(x),
        before=before,
        after=after,
        n_evaluations=prob.n_eval,
        message=message,
    )

"""A fast emulator of the tool-tip dynamic stiffness over pose × roll (thesis section 6.2).

The thesis proposes training an emulator (an artificial neural network) on the FE model's
dynamic-stiffness results so that the redundant configuration can be optimised on line
along a tool path.  Here the emulator is a Gaussian-process regression (scikit-learn, the
optional extra ``flexpkm[ml]``) of

* ``log k_min`` in x, y and z (the minimum dynamic stiffness per direction, located
  exactly by :func:`~flexpkm.analysis.dynamic_stiffness.min_dynamic_stiffness_exact`), and
* the lowest natural frequencies,

over the six pose coordinates (position, tilts and the roll ``c``) scaled to a box about a
centre pose (Matérn-5/2 kernel with one length scale per coordinate, fitted by maximum
marginal likelihood).  Its objective, like
:func:`~flexpkm.analysis.redundancy.pose_stiffness`'s, is the smallest predicted ``k_min``
over the chosen directions.  The dominant frequency (the peak that sets the objective)
jumps from mode to mode across the workspace, so it is not regressed directly: the mode
that carries the peak is taken from the nearest training point (distance scaled by the
fitted length scales) and its natural frequency from the regression.

Workflow: :func:`sample_training_set` draws feasible poses (a scrambled Sobol sequence in
the box, infeasible ones replaced) and evaluates each with the FE model;
:func:`train_emulator` fits the regressions on part of it and measures the error on the
held-out rest; :meth:`StiffnessEmulator.save` / :func:`load_emulator` store the training
data and the fitted kernel hyperparameters as ``.npz`` (no pickle): loading refits the
regression with those hyperparameters.

References
----------
Thesis section 6.2 and the conclusion of ch. 3 (an emulator of the FE dynamic stiffness for
on-line optimisation); C. E. Rasmussen, C. K. I. Williams, *Gaussian Processes for Machine
Learning*, MIT Press 2006, ch. 2 and 5 (regression, marginal-likelihood hyperparameters).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_real, readonly
from flexpkm.analysis.redundancy import DEFAULT_BAND, pose_stiffness
from flexpkm.errors import ConfigurationError, ConvergenceError, DependencyMissingError, InputError
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

__all__ = [
    "DEFAULT_HALF_RANGES",
    "N_MODES_EMULATED",
    "EmulatorError",
    "StiffnessEmulator",
    "TrainingSet",
    "load_emulator",
    "nearest_mode",
    "sample_training_set",
    "train_emulator",
]

#: Default half-ranges of the emulator's box about the centre pose: x, y, z [m], tilts
#: a, b [rad] and roll c [rad].
DEFAULT_HALF_RANGES = (
    0.010,
    0.010,
    0.010,
    math.radians(8.0),
    math.radians(8.0),
    math.radians(25.0),
)

_DIRS = ("x", "y", "z")

#: Natural frequencies kept per training point (the emulator predicts them).
N_MODES_EMULATED = 8


def _sklearn() -> Any:
    try:
        import sklearn.gaussian_process as gp
    except ImportError:  # pragma: no cover - exercised only without the extra
        raise DependencyMissingError(
            "the stiffness emulator needs scikit-learn: pip install 'flexpkm[ml]'"
        ) from None
    return gp


@dataclass(frozen=True, eq=False)
class TrainingSet:
    """FE evaluations of one model over poses (the emulator's data).

    Attributes
    ----------
    model : str
        Model name.
    centre, half_ranges : (6,) arrays
        The sampling box [m, rad].
    poses : (n, 6) array
        Evaluated poses [m, rad].
    k_min : (n, 3) array
        Minimum dynamic stiffness in x, y, z [N/m].
    peak_hz : (n, 3) array
        Frequency of each direction's compliance peak [Hz].
    modes_hz : (n, n_f) array
        Lowest natural frequencies [Hz].
    peak_mode : (n, 3) int array
        Index (into ``modes_hz``) of the natural frequency nearest each direction's peak.
    band : (float, float)
        Frequency band [rad/s].
    seconds : float
        Wall time of the FE evaluations [s].

    References
    ----------
    Thesis section 6.2 (FE results as the emulator's training data).
    """

    model: str
    centre: Array
    half_ranges: Array
    poses: Array
    k_min: Array
    peak_hz: Array
    modes_hz: Array
    peak_mode: NDArray[np.int64]
    band: tuple[float, float]
    seconds: float

    @property
    def n(self) -> int:
        """Number of evaluated poses."""
        return int(self.poses.shape[0])


def sample_training_set(
    model: PKMModel,
    n: int,
    *,
    centre: ArrayLike | None = None,
    half_ranges: ArrayLike = DEFAULT_HALF_RANGES,
    seed: int = 0,
    band: tuple[float, float] = DEFAULT_BAND,
    n_modes: int = 20,
) -> TrainingSet:
    """Evaluate ``n`` feasible poses of a box with the FE model.

    Poses come from a scrambled Sobol sequence over ``centre ± half_ranges`` (seeded);
    those outside the workspace or the joint limits are skipped and the sequence continues
    until ``n`` feasible poses are evaluated (at most ``20 n`` candidates).

    Parameters
    ----------
    model : PKMModel
    n : int
        Feasible poses to evaluate (>= 2).
    centre : (6,) array_like, optional
        Centre pose [m, rad] (default the model's ``home_pose``).
    half_ranges : (6,) array_like
        Half-widths [m, rad] (>= 0).
    seed : int
        Seed of the scrambled Sobol sequence.
    band : (float, float)
        Frequency band of the minimum dynamic stiffness [rad/s].
    n_modes : int
        Modes in the superposition.

    Returns
    -------
    TrainingSet

    Raises
    ------
    ConfigurationError
        Fewer than ``n`` feasible poses among ``20 n`` candidates.

    References
    ----------
    Thesis section 6.2; I. M. Sobol', USSR Comput. Math. Math. Phys. 7 (1967) 86–112.
    """
    import time

    from scipy.stats import qmc

    from flexpkm.kinematics import machine_from_model

    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    count = check_int("n", n, lo=2)
    c = np.array(
        machine_from_model(model).home
        if centre is None
        else check_array("centre", centre, shape=(6,))
    )
    r = np.array(check_array("half_ranges", half_ranges, shape=(6,), lo=0.0))
    sob = qmc.Sobol(6, scramble=True, seed=int(seed))
    t0 = time.perf_counter()
    X: list[Array] = []
    K: list[Array] = []
    F: list[Array] = []
    M: list[Array] = []
    tried = 0
    while len(X) < count:
        if tried >= 20 * count:
            raise ConfigurationError(
                f"only {len(X)} of {count} poses feasible among {tried} candidates: "
                "shrink half_ranges or move the centre"
            )
        batch = c + (2.0 * sob.random(16) - 1.0) * r
        tried += 16
        for x in batch:
            try:
                res = pose_stiffness(model, x, band=band, n_modes=n_modes)
            except (ConfigurationError, ConvergenceError):
                continue
            X.append(x)
            K.append(res.k_min)
            F.append(res.peak_hz)
            M.append(res.modes_hz[:N_MODES_EMULATED])
            if len(X) == count:
                break
    return TrainingSet(
        model=model.name,
        centre=readonly(c),
        half_ranges=readonly(r),
        poses=readonly(np.array(X)),
        k_min=readonly(np.array(K)),
        peak_hz=readonly(np.array(F)),
        modes_hz=readonly(np.array(M)),
        peak_mode=readonly(nearest_mode(np.array(F), np.array(M))),
        band=(float(band[0]), float(band[1])),
        seconds=time.perf_counter() - t0,
    )


def nearest_mode(peak_hz: Array, modes_hz: Array) -> NDArray[np.int64]:
    """Per row and direction, the index of the natural frequency nearest the peak.

    Parameters
    ----------
    peak_hz : (n, 3) array
        Frequency of each direction's compliance peak [Hz].
    modes_hz : (n, n_f) array
        Natural frequencies [Hz].

    Returns
    -------
    (n, 3) int array
        Column of ``modes_hz`` nearest each peak (the mode that carries it).

    References
    ----------
    Thesis section 6.2 (the dominant frequency of the emulator).
    """
    out: NDArray[np.int64] = np.argmin(
        np.abs(modes_hz[:, None, :] - peak_hz[:, :, None]), axis=2
    ).astype(np.int64)
    return out


@dataclass(frozen=True)
class EmulatorError:
    """Error of the emulator on held-out FE points.

    Attributes
    ----------
    n_test : int
        Held-out points.
    objective_median, objective_p90, objective_max : float
        Relative error ``|pred/FE - 1|`` of the objective (smallest k_min over the
        directions): median, 90th percentile, largest [-].
    k_median : (float, float, float)
        Median relative error of k_min per direction [-].
    dominant_hz_median, dominant_hz_p90 : float
        Relative error of the dominant frequency [-] (it jumps where the direction or mode
        that sets the objective changes, so its tail is large).
    argmin_agreement : float
        Share of held-out points where the emulator names the same softest direction.

    References
    ----------
    Rasmussen & Williams (2006) ch. 2 (held-out error of a regression).
    """

    n_test: int
    objective_median: float
    objective_p90: float
    objective_max: float
    k_median: tuple[float, float, float]
    dominant_hz_median: float
    dominant_hz_p90: float
    argmin_agreement: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "n_test": self.n_test,
            "objective_rel_error": {
                "median": self.objective_median,
                "p90": self.objective_p90,
                "max": self.objective_max,
            },
            "k_min_rel_error_median": dict(zip(_DIRS, self.k_median, strict=True)),
            "dominant_hz_rel_error": {
                "median": self.dominant_hz_median,
                "p90": self.dominant_hz_p90,
            },
            "softest_direction_agreement": self.argmin_agreement,
        }


@dataclass(frozen=True, eq=False)
class _Regression:
    """A fitted Gaussian process on standardised targets; :meth:`mean` is its posterior mean
    ``k(z, X) alpha`` from scikit-learn's fitted kernel (the same number as ``predict``,
    without its per-call checks)."""

    reg: Any
    y_mean: Array
    y_std: Array

    @property
    def X(self) -> Array:
        return np.asarray(self.reg.X_train_)

    @property
    def theta(self) -> Array:
        return np.asarray(self.reg.kernel_.theta)

    @property
    def kernel(self) -> str:
        return str(self.reg.kernel_)

    @property
    def length_scale(self) -> Array:
        return np.asarray(self.reg.kernel_.k1.k2.length_scale, dtype=float)

    def mean(self, Z: Array) -> Array:
        Ks = self.reg.kernel_.k1(Z, self.reg.X_train_)  # the white noise is not cross-covariance
        out: Array = (Ks @ self.reg.alpha_) * self.y_std + self.y_mean
        return out


@dataclass(frozen=True, eq=False)
class StiffnessEmulator:
    """Gaussian-process emulator of ``k_min`` per direction and the natural frequencies.

    Built by :func:`train_emulator` or :func:`load_emulator` (its regressions are fitted
    once and only queried).

    Attributes
    ----------
    data : TrainingSet
        The FE data (all of it; ``train_index`` says which rows were fitted).
    train_index : (n_train,) int array
        Rows of ``data`` used for fitting.
    gp_k, gp_m : _Regression
        The fitted regressions of ``log k_min`` (x, y, z) and of the natural frequencies.
    error : EmulatorError or None
        Error on the held-out rows.
    directions : tuple of str
        Directions of the objective.

    References
    ----------
    Thesis section 6.2; Rasmussen & Williams (2006).
    """

    data: TrainingSet
    train_index: NDArray[np.int64]
    gp_k: _Regression
    gp_m: _Regression
    error: EmulatorError | None
    directions: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "train_index", readonly(np.array(self.train_index)))

    @property
    def name(self) -> str:
        """``"gp-emulator(<model>)"``."""
        return f"gp-emulator({self.data.model})"

    def _features(self, X: ArrayLike) -> Array:
        A = np.array(X, dtype=float)
        if A.ndim != 2 or A.shape[1] != 6 or not np.all(np.isfinite(A)):
            raise InputError(f"X must be (n, 6) finite poses [m, rad], got shape {A.shape}")
        scale = np.where(self.data.half_ranges > 0, self.data.half_ranges, 1.0)
        out: Array = (A - self.data.centre) / scale
        return out

    def contains(self, X: ArrayLike) -> NDArray[np.bool_]:
        """Whether each pose of ``X`` (n, 6) lies in the box the emulator was trained on
        (outside it a Gaussian process reverts to its mean)."""
        A = np.asarray(X, dtype=float)
        if A.ndim != 2 or A.shape[1] != 6:
            raise InputError(f"X must be (n, 6) poses [m, rad], got shape {A.shape}")
        tol = 1e-9 * (1.0 + self.data.half_ranges)
        lo = self.data.centre - self.data.half_ranges - tol
        hi = self.data.centre + self.data.half_ranges + tol
        out: NDArray[np.bool_] = np.all((lo <= A) & (hi >= A), axis=1)
        return out

    def predict_stiffness(self, X: ArrayLike) -> tuple[Array, Array]:
        """Predicted ``k_min`` (n, 3) [N/m] and peak frequencies (n, 3) [Hz] at poses ``X``.

        ``X`` is ``(n, 6)``: ``(x, y, z [m], a, b, c [rad])`` per row.  A direction's peak
        frequency is the predicted natural frequency of the mode that carries that peak at
        the nearest training point, times that point's peak-to-natural-frequency ratio.
        """
        Z = self._features(X)
        k = np.exp(self.gp_k.mean(Z))
        modes = self.gp_m.mean(Z)
        ls = self.gp_k.length_scale
        d2 = (((Z / ls)[:, None, :] - (self.gp_k.X / ls)[None]) ** 2).sum(-1)
        nn = self.train_index[np.argmin(d2, axis=1)]
        idx = self.data.peak_mode[nn]  # (n, 3)
        ratio = self.data.peak_hz[nn] / np.take_along_axis(self.data.modes_hz[nn], idx, axis=1)
        f = np.take_along_axis(modes, idx, axis=1) * ratio
        return k, f

    def predict(self, X: ArrayLike) -> tuple[Array, Array]:
        """Predicted objective (n,) [N/m] and dominant frequency (n,) [Hz] at poses ``X``.

        The objective is the smallest predicted ``k_min`` over :attr:`directions`; the
        dominant frequency is that direction's predicted peak frequency (the interface
        :func:`~flexpkm.analysis.redundancy.roll_path` uses).
        """
        k, f = self.predict_stiffness(X)
        idx = np.array([_DIRS.index(d) for d in self.directions])
        j = idx[np.argmin(k[:, idx], axis=1)]
        rows = np.arange(k.shape[0])
        return k[rows, j], f[rows, j]

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the training data and fitted hyperparameters to ``path`` (``.npz``), atomically."""
        import io

        from flexpkm._io import write_bytes

        meta = {
            "model": self.data.model,
            "band": list(self.data.band),
            "seconds": self.data.seconds,
            "directions": list(self.directions),
            "error": None if self.error is None else self.error.to_dict(),
        }
        buf = io.BytesIO()
        np.savez(
            buf,
            centre=self.data.centre,
            half_ranges=self.data.half_ranges,
            poses=self.data.poses,
            k_min=self.data.k_min,
            peak_hz=self.data.peak_hz,
            modes_hz=self.data.modes_hz,
            train_index=self.train_index,
            theta_k=self.gp_k.theta,
            theta_f=self.gp_m.theta,
            meta=np.array(json.dumps(meta)),
        )
        write_bytes(path, buf.getvalue())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "name": self.name,
            "model": self.data.model,
            "n_train": int(self.train_index.size),
            "n_data": self.data.n,
            # None when the data came from a sweep (its FE time is not kept per point)
            "fe_time_per_point_s": self.data.seconds / max(self.data.n, 1)
            if math.isfinite(self.data.seconds)
            else None,
            "directions": list(self.directions),
            "kernel_k": self.gp_k.kernel,
            "kernel_modes": self.gp_m.kernel,
            "held_out_error": None if self.error is None else self.error.to_dict(),
        }


def _kernel() -> Any:
    gp = _sklearn()
    k = gp.kernels
    return k.ConstantKernel(1.0, (1e-3, 1e3)) * k.Matern(
        length_scale=np.ones(6), length_scale_bounds=(1e-2, 1e2), nu=2.5
    ) + k.WhiteKernel(1e-4, (1e-10, 1e-1))


def _fit(Z: Array, Y: Array, theta: Array | None, seed: int) -> _Regression:
    import warnings

    gp = _sklearn()
    mu, sd = Y.mean(axis=0), Y.std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    kern = _kernel()
    if theta is not None:
        kern = kern.clone_with_theta(theta)
    reg = gp.GaussianProcessRegressor(
        kernel=kern,
        normalize_y=False,
        optimizer=None if theta is not None else "fmin_l_bfgs_b",
        n_restarts_optimizer=0,
        random_state=np.random.RandomState(seed),
    )
    with warnings.catch_warnings():
        # hyperparameters on a bound are reported as a warning; the fit is still valid
        warnings.filterwarnings("ignore", module="sklearn")
        reg.fit(Z, (Y - mu) / sd)
    return _Regression(reg, mu, sd)


def _error(em: StiffnessEmulator, test: NDArray[np.int64]) -> EmulatorError:
    X = em.data.poses[test]
    k_fe = em.data.k_min[test]
    f_fe = em.data.peak_hz[test]
    k_pr, f_pr = em.predict_stiffness(X)
    idx = np.array([_DIRS.index(d) for d in em.directions])
    j_fe = idx[np.argmin(k_fe[:, idx], axis=1)]
    j_pr = idx[np.argmin(k_pr[:, idx], axis=1)]
    rows = np.arange(test.size)
    obj = np.abs(k_pr[rows, j_pr] / k_fe[rows, j_fe] - 1.0)
    dom = np.abs(f_pr[rows, j_pr] / f_fe[rows, j_fe] - 1.0)
    kd = np.median(np.abs(k_pr / k_fe - 1.0), axis=0)
    return EmulatorError(
        n_test=int(test.size),
        objective_median=float(np.median(obj)),
        objective_p90=float(np.percentile(obj, 90)),
        objective_max=float(np.max(obj)),
        k_median=(float(kd[0]), float(kd[1]), float(kd[2])),
        dominant_hz_median=float(np.median(dom)),
        dominant_hz_p90=float(np.percentile(dom, 90)),
        argmin_agreement=float(np.mean(j_fe == j_pr)),
    )


def train_emulator(
    data: TrainingSet,
    *,
    test_fraction: float = 0.25,
    seed: int = 0,
    directions: Sequence[str] = _DIRS,
) -> StiffnessEmulator:
    """Fit the emulator on part of ``data`` and measure its error on the held-out rest.

    Parameters
    ----------
    data : TrainingSet
        FE evaluations (:func:`sample_training_set`).
    test_fraction : float
        Share of the rows held out (0 <= fraction < 1; 0: no error estimate).
    seed : int
        Seed of the split and of the hyperparameter optimiser's restarts.
    directions : sequence of str
        Directions of the objective.

    Returns
    -------
    StiffnessEmulator

    Raises
    ------
    DependencyMissingError
        scikit-learn is not installed (``pip install 'flexpkm[ml]'``).

    References
    ----------
    Rasmussen & Williams (2006) ch. 2, 5; thesis section 6.2.
    """
    if not isinstance(data, TrainingSet):
        raise InputError(f"data must be a TrainingSet, got {type(data).__name__}")
    frac = check_real("test_fraction", test_fraction, lo=0.0, hi=1.0, hi_open=True)
    dirs = tuple(directions)
    if not dirs or any(d not in _DIRS for d in dirs) or isinstance(directions, str):
        raise InputError(f"directions must be a non-empty sequence of x, y, z, got {directions!r}")
    _sklearn()
    rng = np.random.default_rng(seed)
    perm = rng.permutation(data.n)
    n_test = round(frac * data.n)
    if data.n - n_test < 2:
        raise InputError(
            f"test_fraction {frac:g} leaves fewer than 2 of {data.n} points to train on"
        )
    test, train = np.sort(perm[:n_test]), np.sort(perm[n_test:])
    return _build(data, train, test, None, None, seed, dirs)


def _build(
    data: TrainingSet,
    train: NDArray[np.int64],
    test: NDArray[np.int64],
    theta_k: Array | None,
    theta_f: Array | None,
    seed: int,
    dirs: tuple[str, ...],
) -> StiffnessEmulator:
    scale = np.where(data.half_ranges > 0, data.half_ranges, 1.0)
    Z = (data.poses[train] - data.centre) / scale
    gp_k = _fit(Z, np.log(data.k_min[train]), theta_k, seed)
    gp_m = _fit(Z, data.modes_hz[train], theta_f, seed)
    em = StiffnessEmulator(data, train, gp_k, gp_m, None, dirs)
    if test.size:
        em = StiffnessEmulator(data, train, gp_k, gp_m, _error(em, test), dirs)
    return em


def load_emulator(path: str | os.PathLike[str]) -> StiffnessEmulator:
    """Read an emulator written by :meth:`StiffnessEmulator.save`.

    The regressions are refitted on the stored training rows with the stored kernel
    hyperparameters (no optimisation), which reproduces the saved emulator's predictions.

    Raises
    ------
    InputError
        Not an emulator file.
    DependencyMissingError
        scikit-learn is not installed.

    References
    ----------
    Rasmussen & Williams (2006) ch. 2 (the posterior mean is fixed by the data and the
    hyperparameters).
    """
    try:
        with np.load(os.fspath(path), allow_pickle=False) as z:
            arrays = {k: np.array(z[k]) for k in z.files}
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read an emulator from {os.fspath(path)!r}: {exc}") from None
    need = {
        "centre",
        "half_ranges",
        "poses",
        "k_min",
        "peak_hz",
        "train_index",
        "theta_k",
        "theta_f",
        "meta",
    }
    if not need <= set(arrays):
        missing = sorted(need - set(arrays))
        raise InputError(f"{os.fspath(path)!r} is not a flexpkm emulator file (missing {missing})")
    meta = json.loads(str(arrays["meta"]))
    data = TrainingSet(
        model=str(meta["model"]),
        centre=readonly(arrays["centre"]),
        half_ranges=readonly(arrays["half_ranges"]),
        poses=readonly(arrays["poses"]),
        k_min=readonly(arrays["k_min"]),
        peak_hz=readonly(arrays["peak_hz"]),
        modes_hz=readonly(arrays["modes_hz"]),
        peak_mode=readonly(nearest_mode(arrays["peak_hz"], arrays["modes_hz"])),
        band=(float(meta["band"][0]), float(meta["band"][1])),
        seconds=float(meta["seconds"]),
    )
    train = arrays["train_index"].astype(np.int64)
    test = np.setdiff1d(np.arange(data.n), train)
    return _build(
        data, train, test, arrays["theta_k"], arrays["theta_f"], 0, tuple(meta["directions"])
    )

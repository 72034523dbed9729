"""Families of collocated modal plants (QFT templates, tip-mass sweeps).

A family holds ``n_plants`` SISO plants of the collocated form of thesis eq. (5.2)

    G(s) = sum_r F_r / (s^2 + 2 zeta_r omega_r s + omega_r^2),

with natural frequencies ``omega (n_plants, n_modes)`` [rad/s], residues
``residues (n_plants, n_modes)`` and modal damping ``zeta (n_modes,)``.  All evaluations
broadcast over the family: :meth:`PlantFamily.frf` returns ``(n_plants, n_freq)``.

References
----------
Thesis section 5.1, eq. (5.2)-(5.3), Table 5.1.
"""

from __future__ import annotations

import itertools
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_choice, check_int, readonly
from flexpkm.errors import InputError, ModelFileError
from flexpkm.systems import modal_frf

__all__ = [
    "MAX_RANDOM_PLANTS",
    "MAX_RESIDUE",
    "PlantFamily",
    "family_from_ranges",
    "load_plant_ranges",
    "smartlink_family",
    "table51_family",
]


#: Largest |modal residue| a plant family accepts.  Residues enter squared (H2 norms, QFT
#: bounds, state-space balancing), so larger ones overflow: a smart-link model with
#: ``sensor.gain = 1e300`` gave residues of 1e305 and a LinAlgError in the tuning.
MAX_RESIDUE = 1.0e100


@dataclass(frozen=True, init=False)
class PlantFamily:
    """A set of collocated modal plants sharing the number of modes.

    Attributes
    ----------
    omega : ndarray, shape (n_plants, n_modes)
        Natural frequencies [rad/s], ascending along each row.
    residues : ndarray, shape (n_plants, n_modes)
        Modal residues F_r [output unit / input unit * (rad/s)^2]; > 0 for a collocated pair.
    zeta : ndarray, shape (n_modes,)
        Modal damping ratios [-].
    nominal : int
        Index of the nominal plant (the one a controller is designed on).
    tip_mass_scale : ndarray, shape (n_plants,)
        Tip mass relative to the nominal 13.2 g where known, NaN otherwise [-].
    name : str

    References
    ----------
    Thesis eq. (5.2); section 5.4.1 (nominal plant = 1x tip mass).
    """

    omega: NDArray[np.float64]
    residues: NDArray[np.float64]
    zeta: NDArray[np.float64]
    nominal: int
    tip_mass_scale: NDArray[np.float64]
    name: str

    def __init__(
        self,
        omega: ArrayLike,
        residues: ArrayLike,
        zeta: ArrayLike,
        *,
        nominal: int = 0,
        tip_mass_scale: ArrayLike | None = None,
        name: str = "",
    ) -> None:
        w = check_array("omega", omega, ndim=2, lo=0.0, lo_open=True)
        n_plants, n_modes = w.shape
        if n_plants < 1 or n_modes < 1:
            raise InputError(f"omega must have shape (n_plants >= 1, n_modes >= 1), got {w.shape}")
        f = check_array("residues", residues, shape=(n_plants, n_modes))
        if np.any(np.abs(f) > MAX_RESIDUE):
            raise InputError(
                f"residues must be within +-{MAX_RESIDUE:g} (squared in the tuning and the QFT "
                f"bounds; a realistic plant is many orders below), got {float(np.max(np.abs(f))):g}"
            )
        z = np.broadcast_to(np.asarray(zeta, dtype=float), (n_modes,)).copy()
        z = check_array("zeta", z, ndim=1, lo=0.0)
        if np.any(np.diff(w, axis=1) <= 0):
            raise InputError("omega must be strictly ascending along each plant (row)")
        nom = check_int("nominal", nominal, lo=0, hi=n_plants - 1)
        if tip_mass_scale is None:
            tms = readonly(np.full(n_plants, np.nan))
        else:
            tms = readonly(np.array(tip_mass_scale, dtype=float).reshape(n_plants).copy())
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "residues", f)
        object.__setattr__(self, "zeta", z)
        object.__setattr__(self, "nominal", nom)
        object.__setattr__(self, "tip_mass_scale", tms)
        object.__setattr__(self, "name", str(name))

    @property
    def n_plants(self) -> int:
        """Number of plants."""
        return int(self.omega.shape[0])

    @property
    def n_modes(self) -> int:
        """Number of modes per plant."""
        return int(self.omega.shape[1])

    def frf(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Frequency responses G_i(i w) of every plant, shape ``(n_plants, n_freq)``.

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Frequencies [rad/s].

        References
        ----------
        Thesis eq. (5.2).
        """
        return modal_frf(self.omega, self.zeta[None, :], self.residues, omega)

    def dc_gain(self) -> NDArray[np.float64]:
        """Static gains G_i(0) = sum_r F_r / omega_r^2, shape ``(n_plants,)``."""
        return readonly(np.sum(self.residues / self.omega**2, axis=1))

    def is_collocated(self) -> bool:
        """True when every residue is > 0 (alternating pole-zero pattern, thesis eq. 5.3)."""
        return bool(np.all(self.residues > 0))

    def require_collocated(self, what: str = "this design") -> None:
        """Raise :class:`InputError` unless the family is collocated and damped-stable.

        References
        ----------
        Thesis section 5.1: "for (nearly) collocated PZT actuators and sensors" the
        residues share one sign; IRC relies on it (section 5.2.1).
        """
        bad = np.argwhere(self.residues <= 0)
        if bad.size:
            i, r = (int(v) for v in bad[0])
            raise InputError(
                f"{what} needs a collocated plant (all residues > 0); plant {i} mode {r + 1} "
                f"has residue {self.residues[i, r]:g} (non-collocated sensor/actuator pair?)"
            )
        if np.any(self.zeta <= 0):
            raise InputError(
                f"{what} needs a damped (asymptotically stable) plant; zeta must be > 0, got "
                f"{self.zeta.tolist()}"
            )

    def state_space(self, i: int) -> tuple[NDArray[np.float64], ...]:
        """Modal state-space (A, B, C) of plant ``i`` with states ``[eta_r, eta_r']``.

        ``eta_r'' + 2 zeta_r omega_r eta_r' + omega_r^2 eta_r = F_r u``, ``y = sum_r eta_r``.
        Returns ``A (2m, 2m)``, ``B (2m, 1)``, ``C (1, 2m)``.
        """
        i = check_int("i", i, lo=0, hi=self.n_plants - 1)
        m = self.n_modes
        A = np.zeros((2 * m, 2 * m))
        B = np.zeros((2 * m, 1))
        C = np.zeros((1, 2 * m))
        for r in range(m):
            w, z = self.omega[i, r], self.zeta[r]
            A[2 * r, 2 * r + 1] = 1.0
            A[2 * r + 1, 2 * r] = -(w**2)
            A[2 * r + 1, 2 * r + 1] = -2.0 * z * w
            B[2 * r + 1, 0] = self.residues[i, r]
            C[0, 2 * r] = 1.0
        return A, B, C

    def subset(self, index: Sequence[int] | NDArray[np.int_]) -> PlantFamily:
        """A family of the plants ``index``; the nominal is kept (prepended if missing)."""
        idx = [int(i) for i in index]
        if self.nominal not in idx:
            idx = [self.nominal, *idx]
        return PlantFamily(
            self.omega[idx],
            self.residues[idx],
            self.zeta,
            nominal=idx.index(self.nominal),
            tip_mass_scale=self.tip_mass_scale[idx],
            name=self.name,
        )

    def corners(self) -> PlantFamily:
        """The nominal plant plus the plants at the extremes of the family's parameter box.

        For each plant parameter (omega_r, F_r) the family minimum and maximum are combined
        (2^(2 n_modes) corners, those with ascending frequencies), e.g. for worst-case checks.
        """
        lo_w, hi_w = self.omega.min(axis=0), self.omega.max(axis=0)
        lo_f, hi_f = self.residues.min(axis=0), self.residues.max(axis=0)
        rows_w, rows_f = [], []
        for choice in itertools.product((0, 1), repeat=2 * self.n_modes):
            cw = np.where(np.array(choice[: self.n_modes]) == 0, lo_w, hi_w)
            cf = np.where(np.array(choice[self.n_modes :]) == 0, lo_f, hi_f)
            if np.all(np.diff(cw) > 0):
                rows_w.append(cw)
                rows_f.append(cf)
        w = np.vstack([self.omega[self.nominal], *rows_w])
        f = np.vstack([self.residues[self.nominal], *rows_f])
        return PlantFamily(w, f, self.zeta, nominal=0, name=f"{self.name} corners")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "name": self.name,
            "n_plants": self.n_plants,
            "n_modes": self.n_modes,
            "nominal": self.nominal,
            "nominal_omega": self.omega[self.nominal].tolist(),
            "nominal_residues": self.residues[self.nominal].tolist(),
            "omega_min": self.omega.min(axis=0).tolist(),
            "omega_max": self.omega.max(axis=0).tolist(),
            "residues_min": self.residues.min(axis=0).tolist(),
            "residues_max": self.residues.max(axis=0).tolist(),
            "zeta": self.zeta.tolist(),
        }


#: Most plants ``--sampling random`` may draw: every design step (tuning, QFT bounds, the
#: sampled-loop stability test) loops over the plants, so 1e8 would run for days; the
#: thesis's template needs tens (Table 5.1 ranges).
MAX_RANDOM_PLANTS = 10_000


def family_from_ranges(
    nominal_omega: ArrayLike,
    nominal_residues: ArrayLike,
    omega_range: ArrayLike,
    residue_range: ArrayLike,
    zeta: ArrayLike = 0.01,
    *,
    n: int = 3,
    sampling: str = "grid",
    seed: int = 0,
    name: str = "ranges",
) -> PlantFamily:
    """Plant family with omega_r and F_r varying independently inside given ranges.

    Parameters
    ----------
    nominal_omega, nominal_residues : array_like, shape (n_modes,)
        The nominal plant [rad/s], [-]; stored as plant 0.
    omega_range, residue_range : array_like, shape (n_modes, 2)
        ``[min, max]`` of each natural frequency [rad/s] and residue.
    zeta : float or array_like, shape (n_modes,)
        Modal damping [-].
    n : int
        ``"grid"``: levels per parameter (``n ** (2 n_modes)`` plants before removing
        ones whose frequencies would not be ascending); ``"random"``: number of plants
        drawn uniformly (seeded ``np.random.default_rng(seed)``), at most
        :data:`MAX_RANDOM_PLANTS`.
    sampling : {"grid", "random"}

    References
    ----------
    Thesis Table 5.1 and section 5.3 (plant template from the parameter ranges).
    """
    check_choice("sampling", sampling, ("grid", "random"))
    w0 = check_array("nominal_omega", nominal_omega, ndim=1, lo=0.0, lo_open=True)
    m = w0.shape[0]
    f0 = check_array("nominal_residues", nominal_residues, shape=(m,))
    wr = check_array("omega_range", omega_range, shape=(m, 2), lo=0.0, lo_open=True)
    fr = check_array("residue_range", residue_range, shape=(m, 2))
    for label, rng_ in (("omega_range", wr), ("residue_range", fr)):
        if np.any(rng_[:, 1] < rng_[:, 0]):
            raise InputError(f"{label} rows must be [min, max] with min <= max, got {rng_}")
    if sampling == "grid":
        n = check_int("n", n, lo=1, hi=12)
        levels = [np.linspace(lo, hi, n) if n > 1 else np.array([lo]) for lo, hi in (*wr, *fr)]
        pts = np.array(list(itertools.product(*levels)))
    else:
        n = check_int("n", n, lo=1, hi=MAX_RANDOM_PLANTS)
        rng = np.random.default_rng(check_int("seed", seed, lo=0))
        lo = np.concatenate([wr[:, 0], fr[:, 0]])
        hi = np.concatenate([wr[:, 1], fr[:, 1]])
        pts = lo + (hi - lo) * rng.random((n, 2 * m))
    w, f = pts[:, :m], pts[:, m:]
    keep = np.all(np.diff(w, axis=1) > 0, axis=1)
    w = np.vstack([w0, w[keep]])
    f = np.vstack([f0, f[keep]])
    return PlantFamily(w, f, zeta, nominal=0, name=name)


def _table51_data(path: str | Path | None = None) -> dict[str, Any]:
    try:
        if path is None:
            text = resources.files("flexpkm.control.data").joinpath("table51.toml").read_text()
            data = tomllib.loads(text)
        else:
            p = Path(path)
            text = p.read_text(encoding="utf-8")
            data = _json_or_toml(p, text)
    except (OSError, tomllib.TOMLDecodeError, ValueError) as exc:
        raise ModelFileError(f"cannot read plant ranges {path}: {exc}") from exc
    return data


def _json_or_toml(path: Path, text: str) -> dict[str, Any]:
    import json

    if path.suffix.lower() == ".json":
        out: dict[str, Any] = json.loads(text)
        return out
    return tomllib.loads(text)


def load_plant_ranges(
    path: str | Path | None = None,
    *,
    n: int = 2,
    sampling: str = "grid",
    seed: int = 0,
    zeta: ArrayLike | None = None,
) -> PlantFamily:
    """Plant family from a ranges file (TOML or JSON), by default thesis Table 5.1.

    The file has tables ``[nominal]`` and ``[heavy]`` (or any second table) with arrays
    ``omega`` [rad/s] and ``residues``; optional ``tip_mass_scale``; optional
    ``[damping] zeta``.  Each omega_r and F_r ranges independently between the values of
    the two tables (thesis section 5.4.1: "the plant template is created given the
    parameter variation range in Table 5.1").

    References
    ----------
    Thesis Table 5.1.
    """
    data = _table51_data(path)
    try:
        nom = data["nominal"]
        others = [v for k, v in data.items() if k not in ("nominal", "damping")]
        if not others:
            raise KeyError("a second table (e.g. [heavy]) with the other end of the ranges")
        ends_w = np.array([nom["omega"], *(o["omega"] for o in others)], dtype=float)
        ends_f = np.array([nom["residues"], *(o["residues"] for o in others)], dtype=float)
        z = data.get("damping", {}).get("zeta", 0.01) if zeta is None else zeta
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelFileError(f"plant ranges file {path or 'table51.toml'} lacks {exc}") from exc
    wr = np.stack([ends_w.min(axis=0), ends_w.max(axis=0)], axis=1)
    fr = np.stack([ends_f.min(axis=0), ends_f.max(axis=0)], axis=1)
    return family_from_ranges(
        ends_w[0], ends_f[0], wr, fr, z, n=n, sampling=sampling, seed=seed, name="Table 5.1 ranges"
    )


def table51_family(zeta: ArrayLike | None = None) -> PlantFamily:
    """The two plants of thesis Table 5.1 (1x nominal and 4x tip mass), in that order.

    References
    ----------
    Thesis Table 5.1.
    """
    data = _table51_data(None)
    z = data["damping"]["zeta"] if zeta is None else zeta
    return PlantFamily(
        [data["nominal"]["omega"], data["heavy"]["omega"]],
        [data["nominal"]["residues"], data["heavy"]["residues"]],
        z,
        nominal=0,
        tip_mass_scale=[data["nominal"]["tip_mass_scale"], data["heavy"]["tip_mass_scale"]],
        name="Table 5.1 (1x, 4x)",
    )


def smartlink_family(
    model: Any = "smartlink",
    tip_mass_scales: Sequence[float] = (1.0, 4.0),
    *,
    pair: int = 1,
    n_modes: int = 3,
    overrides: Sequence[str] = (),
    nominal_scale: float = 1.0,
) -> PlantFamily:
    """Plant family from the smart-link model over a set of tip-mass scales.

    Calls :func:`flexpkm.piezo.collocated_plant_data`.

    Parameters
    ----------
    model : str, path or SmartLinkModel
        Model name/file (loaded with :func:`flexpkm.models.load_model`) or a model object.
    tip_mass_scales : sequence of float
        Tip masses relative to the model's nominal tip mass [-] (>= 0).
    pair : int
        PZT pair (1-based) used as collocated actuator/sensor.
    n_modes : int
        Modes kept in the plant.
    overrides : sequence of str
        ``--set`` style overrides applied to the model.
    nominal_scale : float
        Scale marked as nominal (the closest one in ``tip_mass_scales``).

    References
    ----------
    Thesis eq. (5.2)-(5.3), section 5.4.1 (tip mass 1x to 4x).
    """
    from flexpkm.models import load_model
    from flexpkm.piezo import collocated_plant_data

    scales = check_array("tip_mass_scales", tip_mass_scales, ndim=1, lo=0.0)
    if scales.size < 1:
        raise InputError("tip_mass_scales must hold at least one value")
    # load_model applies the overrides to a loaded model object too (they were ignored)
    mdl = load_model(model, list(overrides), kind="smartlink")
    data = collocated_plant_data(mdl, scales, pair=pair, n_modes=n_modes)
    nominal = int(np.argmin(np.abs(np.asarray(data.tip_mass_scale) - nominal_scale)))
    return PlantFamily(
        data.omega,
        data.residues,
        data.zeta,
        nominal=nominal,
        tip_mass_scale=data.tip_mass_scale,
        name=f"smart link pair {pair}",
    )

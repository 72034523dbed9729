"""Uncertainty sets of collocated plants: a box of modal parameters, the smart-link family.

A *plant set* is the continuum a robust design must hold on, not a list of vertices:

* :class:`BoxSet` -- every ``omega_r``, ``F_r`` and ``zeta_r`` (and an optional
  feed-through ``D``) independently anywhere in its interval; thesis Table 5.1's ranges are
  the embedded case :func:`table51_box` ("the plant template is created given the
  parameter variation range in Table 5.1", section 5.4.1);
* :class:`TipMassSet` -- the smart link of :mod:`flexpkm.piezo` for every tip mass in
  ``[lo, hi]`` times the nominal one (the thesis's 1x-4x) with every ``zeta_r`` in its
  range, optionally with the static correction of the truncated modes;
* :class:`ConfigurationSet` -- a finite family of plants, one per machine configuration
  (the smart link inside the PKM, :func:`flexpkm.piezo.machine_link.pkm_link_family`),
  each with its own damping or every ``zeta_r`` in a range.

Both give their members as :class:`flexpkm.systems.ModalFamily` objects (``nominal()``,
``vertices()``, ``sample(n)``, ``design_template()``) and the largest static gain over the
WHOLE set with its proof (:meth:`PlantSet.dc_gain_bound`), on which the guaranteed
continuous-time stability of collocated IRC rests
(:func:`flexpkm.control.robust.dc_stability`).

References
----------
Thesis section 5.1 (eq. 5.2), section 5.4.1 and Table 5.1.
"""

from __future__ import annotations

import itertools
import json
import math
import tomllib
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, check_real, describe, readonly
from flexpkm.errors import InputError, ModelFileError
from flexpkm.models.smartlink import SmartLinkModel
from flexpkm.systems import ModalFamily

__all__ = [
    "MAX_VERTICES",
    "BoxSet",
    "ConfigurationSet",
    "DCGainBound",
    "PlantSet",
    "TipMassSet",
    "load_plant_ranges",
    "smartlink_tip_mass_set",
    "table51_box",
    "table51_family",
]

#: Most vertices :meth:`BoxSet.vertices` enumerates (2^12: four modes with omega, F, zeta).
MAX_VERTICES = 4096

#: Default range of the modal damping ratios [-] (parameters.md: plausible 0.005-0.02).
DEFAULT_ZETA_RANGE = (0.005, 0.02)


@dataclass(frozen=True)
class DCGainBound:
    """The largest static gain ``G(0)`` over a plant set, with how it is known.

    Attributes
    ----------
    value : float
        ``sup G(0)`` over the set, or an upper bound of it [V/V].
    attained : bool
        True if a member attains ``value`` (then the bound is exact).
    method : str
        The argument (a proof sketch, see the set's docstring).
    """

    value: float
    attained: bool
    method: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"value": self.value, "attained": self.attained, "method": self.method}


class PlantSet(ABC):
    """A set of SISO collocated modal plants (the continuum a robust design must hold on)."""

    name: str

    @property
    @abstractmethod
    def n_modes(self) -> int:
        """Modes of each member."""

    @abstractmethod
    def nominal(self) -> ModalFamily:
        """The nominal member (the design point) as a one-plant family."""

    @abstractmethod
    def vertices(self) -> ModalFamily:
        """The set's extreme members (nominal first)."""

    @abstractmethod
    def sample(self, n: int, *, seed: int = 0) -> ModalFamily:
        """The nominal plus ``n`` members drawn at random (``np.random.default_rng(seed)``)."""

    @abstractmethod
    def design_template(self) -> ModalFamily:
        """A small deterministic set of members a design starts from (nominal first)."""

    @abstractmethod
    def dc_gain_bound(self) -> DCGainBound:
        """``sup G(0)`` over the whole set (or a proven upper bound)."""

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description of the set: what a member is, its bounds."""

    @abstractmethod
    def reference_members(self) -> tuple[tuple[str, ...], ModalFamily]:
        """The members the set was built from, labelled (thesis: the 1x and 4x plants)."""


def _ranges(name: str, value: ArrayLike, n: int, lo: float | None = None) -> NDArray[Any]:
    arr = check_array(name, value, shape=(n, 2))
    if np.any(arr[:, 1] < arr[:, 0]):
        raise InputError(f"{name} rows must be [min, max] with min <= max, got {arr.tolist()}")
    if lo is not None and np.any(arr <= lo):
        raise InputError(f"{name} must be > {lo:g}, got {arr.tolist()}")
    return arr


def _zeta_ranges(value: ArrayLike, n: int) -> NDArray[Any]:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (2,):
        arr = np.tile(arr, (n, 1))
    z = _ranges("zeta_range", arr, n, lo=0.0)
    if np.any(z >= 1.0):
        raise InputError(f"zeta_range must lie in (0, 1), got {z.tolist()}")
    return z


@dataclass(frozen=True, init=False)
class BoxSet(PlantSet):
    """Every plant ``sum_r F_r / (s^2 + 2 zeta_r omega_r s + omega_r^2) + D`` whose
    parameters each lie anywhere in their interval, independently.

    Attributes
    ----------
    omega_range, residue_range, zeta_range : ndarray, shape (n_modes, 2)
        ``[min, max]`` of each natural frequency [rad/s], residue [V/V (rad/s)^2] (> 0:
        collocated) and damping ratio [-] (in (0, 1)).  The frequency intervals must not
        overlap (every member has ascending frequencies).
    feedthrough_range : ndarray, shape (2,)
        ``[min, max]`` of ``D`` [V/V].
    nominal_omega, nominal_residues, nominal_zeta : ndarray, shape (n_modes,)
        The nominal member (inside the box).
    nominal_feedthrough : float
    name, source : str
        Name and where the ranges come from.

    Notes
    -----
    ``G(0) = sum_r F_r / omega_r^2 + D`` increases in every ``F_r`` and ``D`` and decreases
    in every ``omega_r`` (``zeta`` does not enter), so its supremum over the box is the
    vertex ``(F_max, omega_min, D_max)``, a member because the frequency intervals do not
    overlap: :meth:`dc_gain_bound` is exact.

    References
    ----------
    Thesis Table 5.1, section 5.4.1.
    """

    omega_range: NDArray[np.float64]
    residue_range: NDArray[np.float64]
    zeta_range: NDArray[np.float64]
    feedthrough_range: NDArray[np.float64]
    nominal_omega: NDArray[np.float64]
    nominal_residues: NDArray[np.float64]
    nominal_zeta: NDArray[np.float64]
    nominal_feedthrough: float
    name: str
    source: str
    references: tuple[tuple[str, NDArray[np.float64], NDArray[np.float64], float], ...]

    def __init__(
        self,
        omega_range: ArrayLike,
        residue_range: ArrayLike,
        zeta_range: ArrayLike = DEFAULT_ZETA_RANGE,
        *,
        nominal_omega: ArrayLike | None = None,
        nominal_residues: ArrayLike | None = None,
        nominal_zeta: ArrayLike | None = None,
        feedthrough_range: ArrayLike = (0.0, 0.0),
        nominal_feedthrough: float | None = None,
        name: str = "box",
        source: str = "",
        references: Sequence[tuple[str, ArrayLike, ArrayLike, float]] = (),
    ) -> None:
        w = np.asarray(omega_range, dtype=float)
        if w.ndim != 2 or w.shape[1] != 2 or w.shape[0] < 1:
            raise InputError(f"omega_range must have shape (n_modes, 2), got {w.shape}")
        n = w.shape[0]
        wr = _ranges("omega_range", w, n, lo=0.0)
        if np.any(wr[1:, 0] <= wr[:-1, 1]):
            r = int(np.argmax(wr[1:, 0] <= wr[:-1, 1])) + 1
            raise InputError(
                f"omega_range of modes {r} and {r + 1} overlap ({wr[r - 1].tolist()}, "
                f"{wr[r].tolist()}): every member must have ascending natural frequencies"
            )
        fr = _ranges("residue_range", residue_range, n, lo=0.0)
        zr = _zeta_ranges(zeta_range, n)
        dr = check_array("feedthrough_range", feedthrough_range, shape=(2,))
        if dr[1] < dr[0]:
            raise InputError(f"feedthrough_range must be [min, max], got {dr.tolist()}")

        def nominal_of(label: str, given: ArrayLike | None, rng: NDArray[Any]) -> NDArray[Any]:
            v = rng.mean(axis=1) if given is None else check_array(label, given, shape=(n,))
            if np.any(v < rng[:, 0]) or np.any(v > rng[:, 1]):
                raise InputError(f"{label} {v.tolist()} lies outside its range {rng.tolist()}")
            return readonly(np.array(v, dtype=float))

        d0 = float(dr.mean()) if nominal_feedthrough is None else float(nominal_feedthrough)
        if not dr[0] <= d0 <= dr[1]:
            raise InputError(f"nominal_feedthrough {d0:g} lies outside {dr.tolist()}")
        object.__setattr__(self, "omega_range", wr)
        object.__setattr__(self, "residue_range", fr)
        object.__setattr__(self, "zeta_range", zr)
        object.__setattr__(self, "feedthrough_range", dr)
        object.__setattr__(self, "nominal_omega", nominal_of("nominal_omega", nominal_omega, wr))
        object.__setattr__(
            self, "nominal_residues", nominal_of("nominal_residues", nominal_residues, fr)
        )
        object.__setattr__(self, "nominal_zeta", nominal_of("nominal_zeta", nominal_zeta, zr))
        object.__setattr__(self, "nominal_feedthrough", d0)
        object.__setattr__(self, "name", str(name))
        object.__setattr__(self, "source", str(source))
        refs = []
        for label, rw, rf, rd in references:
            w_ref = check_array("references omega", rw, shape=(n,))
            f_ref = check_array("references residues", rf, shape=(n,))
            refs.append((str(label), w_ref, f_ref, float(rd)))
        object.__setattr__(self, "references", tuple(refs))

    @property
    def n_modes(self) -> int:
        """Modes of each member."""
        return int(self.omega_range.shape[0])

    def reference_members(self) -> tuple[tuple[str, ...], ModalFamily]:
        """The plants of the ranges file's tables (nominal damping), else the nominal."""
        if not self.references:
            return ("nominal",), self.nominal()
        labels = tuple(r[0] for r in self.references)
        fam = ModalFamily(
            [r[1] for r in self.references],
            [r[2] for r in self.references],
            np.tile(self.nominal_zeta, (len(labels), 1)),
            feedthrough=[r[3] for r in self.references],
            name=f"{self.name} references",
        )
        return labels, fam

    def _family(
        self, w: NDArray[Any], f: NDArray[Any], z: NDArray[Any], d: NDArray[Any], label: str
    ) -> ModalFamily:
        return ModalFamily(
            np.vstack([self.nominal_omega, w]),
            np.vstack([self.nominal_residues, f]),
            np.vstack([self.nominal_zeta, z]),
            feedthrough=np.concatenate([[self.nominal_feedthrough], d]),
            nominal=0,
            name=f"{self.name} {label}",
        )

    def nominal(self) -> ModalFamily:
        """The nominal member."""
        e = np.zeros((0, self.n_modes))
        return self._family(e, e, e, np.zeros(0), "nominal")

    def _corner_params(self) -> list[NDArray[Any]]:
        ranges = [self.omega_range, self.residue_range, self.zeta_range]
        cols = [rng[r] for rng in ranges for r in range(self.n_modes)]
        if self.feedthrough_range[1] > self.feedthrough_range[0]:
            cols.append(self.feedthrough_range)
        return cols

    def vertices(self) -> ModalFamily:
        """Nominal plus every corner of the box (``2^(3 n_modes)``, twice that with a ``D``
        range); at most :data:`MAX_VERTICES`."""
        cols = self._corner_params()
        if 2 ** len(cols) > MAX_VERTICES:
            raise InputError(
                f"a box of {len(cols)} parameters has 2^{len(cols)} vertices, more than "
                f"{MAX_VERTICES}; use fewer modes"
            )
        pts = np.array(list(itertools.product(*cols)))
        m = self.n_modes
        d = pts[:, 3 * m] if pts.shape[1] > 3 * m else np.full(len(pts), self.feedthrough_range[0])
        return self._family(pts[:, :m], pts[:, m : 2 * m], pts[:, 2 * m : 3 * m], d, "vertices")

    def sample(self, n: int, *, seed: int = 0) -> ModalFamily:
        """The nominal plus ``n`` members uniform in the box."""
        k = check_int("n", n, lo=0, hi=10_000_000)
        rng = np.random.default_rng(check_int("seed", seed, lo=0))
        m = self.n_modes

        def draw(r: NDArray[Any]) -> NDArray[Any]:
            out: NDArray[Any] = r[:, 0] + (r[:, 1] - r[:, 0]) * rng.random((k, m))
            return out

        w, f, z = draw(self.omega_range), draw(self.residue_range), draw(self.zeta_range)
        dr = self.feedthrough_range
        d = dr[0] + (dr[1] - dr[0]) * rng.random(k)
        return self._family(w, f, z, d, f"random sample (seed {seed})")

    def design_template(self) -> ModalFamily:
        """Nominal plus the corners of (omega, F, D) with every zeta at its minimum and at
        its maximum (``2 x 2^(2 n_modes)``: 128 for three modes)."""
        m = self.n_modes
        cols = [rng[r] for rng in (self.omega_range, self.residue_range) for r in range(m)]
        if self.feedthrough_range[1] > self.feedthrough_range[0]:
            cols.append(self.feedthrough_range)
        if 2 ** (len(cols) + 1) > MAX_VERTICES:
            raise InputError(f"the design template of {len(cols)} parameters is too large")
        pts = np.array(list(itertools.product(*cols)))
        d = pts[:, 2 * m] if pts.shape[1] > 2 * m else np.full(len(pts), self.feedthrough_range[0])
        zs = [np.tile(self.zeta_range[:, j], (len(pts), 1)) for j in (0, 1)]
        return self._family(
            np.vstack([pts[:, :m]] * 2),
            np.vstack([pts[:, m : 2 * m]] * 2),
            np.vstack(zs),
            np.concatenate([d, d]),
            "design template",
        )

    def dc_gain_bound(self) -> DCGainBound:
        """``max G(0) = sum_r F_r,max / omega_r,min^2 + D_max`` (exact, see Notes)."""
        v = float(
            np.sum(self.residue_range[:, 1] / self.omega_range[:, 0] ** 2)
            + self.feedthrough_range[1]
        )
        return DCGainBound(
            v,
            True,
            "G(0) = sum F_r/omega_r^2 + D is monotone in every parameter: its maximum over "
            "the box is the vertex (F_max, omega_min, D_max), a member (the frequency ranges "
            "do not overlap)",
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the bounds of every parameter."""
        return {
            "type": "box",
            "name": self.name,
            "source": self.source,
            "member": "G(s) = sum_r F_r/(s^2 + 2 zeta_r omega_r s + omega_r^2) + D, each "
            "parameter anywhere in its range independently",
            "n_modes": self.n_modes,
            "omega_range_rad_s": self.omega_range.tolist(),
            "residue_range_rad2_per_s2": self.residue_range.tolist(),
            "zeta_range": self.zeta_range.tolist(),
            "feedthrough_range_v_per_v": self.feedthrough_range.tolist(),
            "nominal": {
                "omega_rad_s": self.nominal_omega.tolist(),
                "residues_rad2_per_s2": self.nominal_residues.tolist(),
                "zeta": self.nominal_zeta.tolist(),
                "feedthrough_v_per_v": self.nominal_feedthrough,
            },
        }


@dataclass(frozen=True, init=False)
class TipMassSet(PlantSet):
    """The collocated plant of one smart-link pair for every tip mass in an interval.

    A member is the ``n_modes``-mode model of :func:`flexpkm.piezo.collocated_family` at a
    tip mass ``s M_0`` with ``lo <= s <= hi`` (continuous) and damping ratios ``zeta_r``
    each anywhere in its range; with ``static_correction`` it carries the feed-through
    ``D(s) = G_static - sum_r F_r(s) / omega_r(s)^2`` of the modes above ``n_modes``.

    Attributes
    ----------
    model : SmartLinkModel
    pair : int
        PZT pair (1-based).
    scale_range : tuple of float
        ``(lo, hi)`` tip-mass scales [-].
    zeta_range : ndarray, shape (n_modes, 2)
    n_modes_kept : int
    static_correction : bool
    nominal_scale : float
    name : str

    Notes
    -----
    Largest static gain over the continuum of tip masses (:meth:`dc_gain_bound`), for a
    clamped link whose pair is truly collocated (sensor = actuator span; the embedded
    model):

    * The static gain of the link with ALL its modes, ``G_static = g C_s C_a int dx/EI``
      over the pair (:func:`flexpkm.piezo.static_gains`), does not depend on the tip mass:
      the cantilever is statically determinate, so the internal moment of the actuator's
      couples is the same whatever the masses, and masses do not enter statics.
    * Mode superposition over all modes gives ``G_static = sum_r F_r / omega_r^2``, and for
      a truly collocated pair every ``F_r = g C_a C_s (phi_r'(x2) - phi_r'(x1))^2 >= 0``.
    * Hence with the static correction every member has ``G(0) = G_static`` exactly
      (the bound is attained), and without it every truncation has ``G_n(0) = sum_{r <= n}
      F_r/omega_r^2 <= G_static`` for EVERY tip mass (a partial sum of non-negative terms):
      a bound that covers the continuum (not attained).

    References
    ----------
    Thesis sections 4.3, 5.4.1 (tip mass 1x-4x), Table 5.1.
    """

    model: SmartLinkModel
    pair: int
    scale_range: tuple[float, float]
    zeta_range: NDArray[np.float64]
    n_modes_kept: int
    static_correction: bool
    nominal_scale: float
    nominal_zeta: NDArray[np.float64]
    name: str
    _solved: dict[float, tuple[NDArray[Any], NDArray[Any], float]] = field(
        default_factory=dict, compare=False, repr=False
    )

    def __init__(
        self,
        model: SmartLinkModel,
        *,
        pair: int = 1,
        scale_range: tuple[float, float] = (1.0, 4.0),
        zeta_range: ArrayLike = DEFAULT_ZETA_RANGE,
        n_modes: int = 3,
        static_correction: bool = True,
        nominal_scale: float = 1.0,
        name: str = "",
    ) -> None:
        from flexpkm.piezo import check_tip_mass_scales, modal_zeta

        if not isinstance(model, SmartLinkModel):
            raise InputError(f"model must be a SmartLinkModel, got {type(model).__name__}")
        j = check_int("pair", pair, lo=1, hi=len(model.pzt))
        n = check_int("n_modes", n_modes, lo=1, hi=40)
        sc = check_tip_mass_scales(list(scale_range), "scale_range")
        if sc.size != 2 or sc[1] < sc[0]:
            raise InputError(
                f"scale_range must be (lo, hi) with lo <= hi, got {describe(scale_range)}"
            )
        zr = _zeta_ranges(zeta_range, n)
        s0 = check_real("nominal_scale", nominal_scale, lo=float(sc[0]), hi=float(sc[1]))
        z0 = np.clip(np.asarray(modal_zeta(model, n)), zr[:, 0], zr[:, 1])
        if not isinstance(static_correction, bool):
            raise InputError(f"static_correction must be True or False, got {static_correction!r}")
        if model.base.condition != "fixed":
            raise InputError(
                "a tip-mass plant set needs a clamped link (base.condition = 'fixed'): its "
                f"static-gain bound rests on it, got {model.base.condition!r}"
            )
        p = model.pzt[j - 1]
        if not static_correction and not (
            p.actuating_patches == 1 and math.isclose(p.sensor_length, p.length, rel_tol=1e-12)
        ):
            raise InputError(
                f"pair {j} is not truly collocated (its sensor does not cover its actuator): "
                "the static-gain bound of a truncated model needs it; use static_correction"
            )
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "pair", j)
        object.__setattr__(self, "scale_range", (float(sc[0]), float(sc[1])))
        object.__setattr__(self, "zeta_range", zr)
        object.__setattr__(self, "n_modes_kept", n)
        object.__setattr__(self, "static_correction", static_correction)
        object.__setattr__(self, "nominal_scale", s0)
        object.__setattr__(self, "nominal_zeta", readonly(np.array(z0)))
        object.__setattr__(self, "_solved", {})
        object.__setattr__(
            self,
            "name",
            name or f"smart link pair {j}, tip mass {sc[0]:g}x-{sc[1]:g}x",
        )

    @property
    def n_modes(self) -> int:
        """Modes of each member."""
        return self.n_modes_kept

    def members(self, scales: ArrayLike, zeta: ArrayLike) -> ModalFamily:
        """Members at the tip-mass ``scales (n,)`` with damping ``zeta (n, n_modes)``.

        Every distinct scale is one exact solve of :func:`flexpkm.piezo.collocated_family`.
        """
        from flexpkm.piezo import collocated_family

        s = check_array("scales", scales, ndim=1)
        z = check_array("zeta", zeta, shape=(s.size, self.n_modes))
        if s.size == 0:
            raise InputError("scales must hold at least one value")
        lo, hi = self.scale_range
        if np.any(s < lo * (1 - 1e-12)) or np.any(s > hi * (1 + 1e-12)):
            raise InputError(f"scales must lie in [{lo:g}, {hi:g}]")
        zr = self.zeta_range
        if np.any(z < zr[:, 0] - 1e-15) or np.any(z > zr[:, 1] + 1e-15):
            raise InputError("zeta must lie in the set's zeta_range")
        uniq, inv = np.unique(s, return_inverse=True)
        todo = [float(v) for v in uniq if float(v) not in self._solved]
        if todo:  # each tip mass is solved once per set (a pure function of it)
            fam = collocated_family(
                self.model,
                todo,
                pair=self.pair,
                n_modes=self.n_modes,
                static_correction=self.static_correction,
            )
            for k, v in enumerate(todo):
                self._solved[v] = (fam.omega[k], fam.residues[k], float(fam.feedthrough[k]))
        rows = [self._solved[float(v)] for v in uniq]
        w = np.array([r[0] for r in rows])
        f = np.array([r[1] for r in rows])
        d = np.array([r[2] for r in rows])
        return ModalFamily(
            w[inv],
            f[inv],
            z,
            feedthrough=d[inv],
            nominal=0,
            parameter=uniq[inv],
            parameter_name="tip_mass_scale",
            name=self.name,
        )

    def nominal(self) -> ModalFamily:
        """The member at ``nominal_scale`` with the model's damping (clipped to the range)."""
        return self.members([self.nominal_scale], self.nominal_zeta[None, :])

    def _with_nominal(self, scales: NDArray[Any], zeta: NDArray[Any]) -> ModalFamily:
        return self.members(
            np.concatenate([[self.nominal_scale], scales]), np.vstack([self.nominal_zeta, zeta])
        )

    def vertices(self) -> ModalFamily:
        """Nominal plus both ends of the tip-mass range with every corner of the zeta box."""
        corners = np.array(list(itertools.product(*[z for z in self.zeta_range])))
        s = np.repeat(np.array(self.scale_range), corners.shape[0])
        return self._with_nominal(s, np.vstack([corners, corners]))

    def sample(self, n: int, *, seed: int = 0, n_masses: int = 40) -> ModalFamily:
        """The nominal plus ``n`` members: ``min(n, n_masses)`` tip masses uniform in the
        range (each one exact solve), every member with its own uniform zeta."""
        k = check_int("n", n, lo=0, hi=1_000_000)
        m = check_int("n_masses", n_masses, lo=1, hi=10_000)
        rng = np.random.default_rng(check_int("seed", seed, lo=0))
        lo, hi = self.scale_range
        masses = lo + (hi - lo) * rng.random(min(k, m))
        s = masses[np.arange(k) % max(masses.size, 1)] if k else np.zeros(0)
        zr = self.zeta_range
        z = zr[:, 0] + (zr[:, 1] - zr[:, 0]) * rng.random((k, self.n_modes))
        return self._with_nominal(s, z)

    def design_template(self) -> ModalFamily:
        """Nominal plus 9 tip masses evenly over the range, each with every zeta at its
        minimum and at its maximum."""
        s = np.linspace(*self.scale_range, 9)
        zr = self.zeta_range
        z = np.vstack([np.tile(zr[:, 0], (s.size, 1)), np.tile(zr[:, 1], (s.size, 1))])
        return self._with_nominal(np.concatenate([s, s]), z)

    def reference_members(self) -> tuple[tuple[str, ...], ModalFamily]:
        """Both ends of the tip-mass range (the thesis's 1x and 4x) with nominal damping."""
        ends = sorted({*self.scale_range})
        labels = tuple(f"{v:g}x" for v in ends)
        return labels, self.members(ends, np.tile(self.nominal_zeta, (len(ends), 1)))

    def static_gain(self) -> float:
        """``G_static`` of the pair (all modes, any tip mass) [V/V]."""
        from flexpkm.piezo import build_smartlink

        link = build_smartlink(self.model, tip_mass_scale=self.nominal_scale, n_modes=1)
        if link.static_gain is None:  # pragma: no cover - the base is checked on construction
            raise InputError("the static gain needs a clamped base")
        return float(link.static_gain[self.pair - 1, self.pair - 1])

    def dc_gain_bound(self) -> DCGainBound:
        """``G_static``: every member's ``G(0)`` with the static correction (exact), an
        upper bound of every truncation's without it (see Notes)."""
        g = self.static_gain()
        if self.static_correction:
            how = (
                "exact for every member: with the static correction G(0) = G_static, the "
                "static gain of the clamped link, which does not depend on the tip mass "
                "(statically determinate cantilever; masses do not enter statics)"
            )
        else:
            how = (
                "upper bound for every tip mass: G_n(0) = sum_{r<=n} F_r/omega_r^2 is a partial "
                "sum of the non-negative series (truly collocated pair, F_r >= 0) whose total "
                "is the tip-mass independent static gain G_static"
            )
        return DCGainBound(g, self.static_correction, how)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "type": "tip-mass family",
            "name": self.name,
            "model": self.model.name,
            "pair": self.pair,
            "member": "collocated plant of the smart-link pair "
            "(flexpkm.piezo.collocated_family) at any tip mass scale in tip_mass_scale_range, "
            "each zeta_r anywhere in its range"
            + (
                ", with the static correction of the modes above n_modes"
                if self.static_correction
                else ""
            ),
            "n_modes": self.n_modes,
            "tip_mass_scale_range": list(self.scale_range),
            "nominal_tip_mass_scale": self.nominal_scale,
            "zeta_range": self.zeta_range.tolist(),
            "static_correction": self.static_correction,
        }


def smartlink_tip_mass_set(
    model: SmartLinkModel,
    *,
    pair: int = 1,
    scale_range: tuple[float, float] = (1.0, 4.0),
    zeta_range: ArrayLike = DEFAULT_ZETA_RANGE,
    n_modes: int = 3,
    static_correction: bool = True,
) -> TipMassSet:
    """The embedded smart-link case: pair ``pair``, tip mass 1x-4x, zeta 0.005-0.02.

    References
    ----------
    Thesis section 5.4.1 ("the tip mass was varied from its nominal value of 1X ... to 4X").
    """
    return TipMassSet(
        model,
        pair=pair,
        scale_range=scale_range,
        zeta_range=zeta_range,
        n_modes=n_modes,
        static_correction=static_correction,
    )


@dataclass(frozen=True, init=False)
class ConfigurationSet(PlantSet):
    """A finite set of collocated plants, e.g. one per machine configuration.

    A member is plant ``i`` of ``family`` (``i`` one of its ``n_plants``) with its own
    damping ratios, or -- with ``zeta_range`` -- with every ``zeta_r`` anywhere in its
    range.  The configurations are NOT interpolated: between two poses the modal
    parameters are not the interpolation of the ends (the machine's modes cross and move
    with the pose), so a continuous path is covered by listing its configurations (the
    FE at each pose).

    Attributes
    ----------
    family : ModalFamily
        The members (its ``nominal`` is the design point), collocated.
    labels : tuple of str
        One name per member (the configurations).
    zeta_range : ndarray, shape (n_modes, 2), or None
        Damping box of every member; None: each member's own ``zeta``.
    name, source : str

    Notes
    -----
    ``G(0) = sum_r F_r/omega_r^2 + D`` does not depend on ``zeta``, so its supremum over the
    set is the largest ``G(0)`` of the members: exact and attained
    (:meth:`dc_gain_bound`).  Without a damping range the set IS its vertices
    (:meth:`vertices` lists every member), so :func:`flexpkm.control.evaluate_design`'s
    closed-loop eigenvalues of every vertex prove the sampled loop's stability over the
    whole set; with a range the vertices are every member at every corner of the damping
    box, and the sampled-loop stability over the box is established as for the other sets
    (zero exclusion on the template, eigenvalues of vertices and random members).

    References
    ----------
    Thesis section 5.4.2 (one controller for the configurations of Table 5.2).
    """

    family: ModalFamily
    labels: tuple[str, ...]
    zeta_range: NDArray[np.float64] | None
    name: str
    source: str

    def __init__(
        self,
        family: ModalFamily,
        labels: Sequence[str] | None = None,
        *,
        zeta_range: ArrayLike | None = None,
        name: str = "",
        source: str = "",
    ) -> None:
        if not isinstance(family, ModalFamily):
            raise InputError(f"family must be a ModalFamily, got {type(family).__name__}")
        family.require_collocated("a configuration set")
        if np.any(family.feedthrough < 0):
            raise InputError("every member's feed-through D must be >= 0 (a collocated pair)")
        if np.any(family.zeta <= 0):
            raise InputError("every member's damping ratios must be > 0")
        labs = (
            tuple(f"plant {i}" for i in range(family.n_plants))
            if labels is None
            else tuple(str(v) for v in labels)
        )
        if len(labs) != family.n_plants:
            raise InputError(
                f"labels must name the {family.n_plants} members, got {len(labs)} labels"
            )
        zr = None if zeta_range is None else readonly(_zeta_ranges(zeta_range, family.n_modes))
        object.__setattr__(self, "family", family)
        object.__setattr__(self, "labels", labs)
        object.__setattr__(self, "zeta_range", zr)
        object.__setattr__(self, "name", str(name or family.name or "configurations"))
        object.__setattr__(self, "source", str(source))

    @property
    def n_modes(self) -> int:
        """Modes of each member."""
        return self.family.n_modes

    @property
    def finite(self) -> bool:
        """True without a damping range: the set is exactly its members."""
        return self.zeta_range is None

    def _order(self) -> list[int]:
        nom = self.family.nominal
        return [nom] + [i for i in range(self.family.n_plants) if i != nom]

    def _members(self, idx: Sequence[int], zeta: NDArray[Any] | None, label: str) -> ModalFamily:
        f = self.family
        i = list(idx)
        return ModalFamily(
            f.omega[i],
            f.residues[i],
            f.zeta[i] if zeta is None else zeta,
            feedthrough=f.feedthrough[i],
            nominal=0,
            parameter=np.asarray(i, dtype=float),
            parameter_name="configuration index",
            name=f"{self.name} {label}",
        )

    def _nominal_zeta(self, rows: Sequence[int]) -> NDArray[Any]:
        z = self.family.zeta[list(rows)]
        if self.zeta_range is not None:
            z = np.clip(z, self.zeta_range[:, 0], self.zeta_range[:, 1])
        return np.asarray(z)

    def nominal(self) -> ModalFamily:
        """The nominal member (its own damping, clipped to the range if one is given)."""
        nom = self.family.nominal
        return self._members([nom], self._nominal_zeta([nom]), "nominal")

    def member_labels(self, family: ModalFamily) -> tuple[str, ...]:
        """The configuration of every plant of a family drawn from this set."""
        return tuple(self.labels[int(v)] for v in family.parameter)

    def vertices(self) -> ModalFamily:
        """Every member, nominal first; with a damping range every member at every corner
        of the damping box (after the nominal)."""
        order = self._order()
        if self.zeta_range is None:
            return self._members(order, None, "members")
        corners = np.array(list(itertools.product(*[z for z in self.zeta_range])))
        if len(order) * corners.shape[0] + 1 > MAX_VERTICES:
            raise InputError(f"{len(order)} members x {corners.shape[0]} damping corners exceed "
                             f"{MAX_VERTICES} vertices; use fewer modes or members")  # fmt: skip
        rows = [self.family.nominal] + [i for i in order for _ in range(corners.shape[0])]
        z = np.vstack(
            [self._nominal_zeta([self.family.nominal]), np.tile(corners, (len(order), 1))]
        )
        return self._members(rows, z, "vertices")

    def sample(self, n: int, *, seed: int = 0) -> ModalFamily:
        """The nominal plus ``n`` members drawn uniformly (with replacement), each with a
        uniform damping in the range if one is given."""
        k = check_int("n", n, lo=0, hi=1_000_000)
        rng = np.random.default_rng(check_int("seed", seed, lo=0))
        rows = rng.integers(0, self.family.n_plants, size=k)
        z_rows = self.family.zeta[rows]
        if self.zeta_range is not None:
            zr = self.zeta_range
            z_rows = zr[:, 0] + (zr[:, 1] - zr[:, 0]) * rng.random((k, self.n_modes))
        nom = self.family.nominal
        return self._members(
            [nom, *rows.tolist()],
            np.vstack([self._nominal_zeta([nom]), z_rows]),
            f"random sample (seed {seed})",
        )

    def design_template(self) -> ModalFamily:
        """Every member (nominal first); with a damping range each at every zeta at its
        minimum and at its maximum."""
        order = self._order()
        if self.zeta_range is None:
            return self._members(order, None, "design template")
        zr = self.zeta_range
        rows = [order[0], *order, *order]
        z = np.vstack(
            [self._nominal_zeta(order[:1]), np.tile(zr[:, 0], (len(order), 1)),
             np.tile(zr[:, 1], (len(order), 1))]
        )  # fmt: skip
        return self._members(rows, z, "design template")

    def reference_members(self) -> tuple[tuple[str, ...], ModalFamily]:
        """Every member with its own (nominal) damping, in the family's order."""
        rows = list(range(self.family.n_plants))
        return self.labels, self._members(rows, self._nominal_zeta(rows), "references")

    def dc_gain_bound(self) -> DCGainBound:
        """``max_i G_i(0)`` over the members (exact: damping does not enter ``G(0)``)."""
        g = self.family.dc_gain()
        i = int(np.argmax(g))
        return DCGainBound(
            float(g[i]),
            True,
            f"finite set: the largest G(0) = sum F_r/omega_r^2 + D of its {g.size} members "
            f"(attained by {self.labels[i]!r}); zeta does not enter G(0)",
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every member's parameters."""
        f = self.family
        return {
            "type": "configuration set",
            "name": self.name,
            "source": self.source,
            "member": "one of the listed plants (one per configuration)"
            + (", each zeta_r anywhere in zeta_range" if self.zeta_range is not None else
               ", with its own damping (the set is finite: its vertices are all its members)"),
            "n_modes": self.n_modes,
            "nominal": self.labels[f.nominal],
            "members": [
                {
                    "configuration": lab,
                    "omega_rad_s": f.omega[i].tolist(),
                    "residues_rad2_per_s2": f.residues[i].tolist(),
                    "zeta": f.zeta[i].tolist(),
                    "feedthrough_v_per_v": float(f.feedthrough[i]),
                    "dc_gain_v_per_v": float(f.dc_gain()[i]),
                }
                for i, lab in enumerate(self.labels)
            ],
            "zeta_range": None if self.zeta_range is None else self.zeta_range.tolist(),
        }  # fmt: skip


# --------------------------------------------------------------------------- ranges files

_END_KEYS = {"omega", "residues", "tip_mass_scale", "feedthrough"}
_DAMPING_KEYS = {"zeta", "zeta_range"}


def _read_table(path: Path | None) -> tuple[dict[str, Any], str]:
    where = "table51.toml" if path is None else str(path)
    try:
        if path is None:
            text = resources.files("flexpkm.control.data").joinpath("table51.toml").read_text()
            return tomllib.loads(text), where
        text = Path(path).read_text(encoding="utf-8")
        data = json.loads(text) if Path(path).suffix.lower() == ".json" else tomllib.loads(text)
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"cannot read the plant ranges file {where}: {exc}") from None
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        msg = str(exc).splitlines()[0]
        raise ModelFileError(f"plant ranges file {where} is not valid: {msg}") from None
    if not isinstance(data, dict):
        raise ModelFileError(
            f"plant ranges file {where} must hold tables, got {type(data).__name__}"
        )
    return data, where


def _numbers(where: str, key: str, value: Any, n: int | None = None) -> NDArray[Any]:
    if isinstance(value, bool) or not isinstance(value, list) or not value:
        raise ModelFileError(f"{where}: {key} must be a non-empty list of numbers, got {value!r}")
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
        raise ModelFileError(f"{where}: {key} must be a list of numbers, got {value!r}")
    arr = np.array(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ModelFileError(f"{where}: {key} must be finite, got {value!r}")
    if n is not None and arr.size != n:
        raise ModelFileError(f"{where}: {key} has {arr.size} values, expected {n} (one per mode)")
    return arr


def _number(where: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}: {key} must be a finite number, got {value!r}")
    return float(value)


def load_plant_ranges(path: str | Path | None = None) -> BoxSet:
    """Box plant set from a ranges file (TOML or JSON), by default thesis Table 5.1.

    File layout (see ``examples/my_ranges.toml``)::

        [nominal]            # the nominal plant (the design point)
        omega = [...]        # natural frequencies [rad/s], ascending
        residues = [...]     # residues F_r > 0, one per mode
        # feedthrough = 0.0  # optional D [V/V]
        [heavy]              # one or more further tables: the other ends of the ranges
        omega = [...]
        residues = [...]
        [damping]            # optional
        zeta = 0.01          # nominal damping (number or one per mode)
        zeta_range = [0.005, 0.02]   # [min, max], or one [min, max] per mode

    Each ``omega_r``, ``F_r`` (and ``D``) ranges between the smallest and largest value the
    tables give it; ``tip_mass_scale`` may label a table and is not used otherwise.  Any
    other key is an error.

    Raises
    ------
    ModelFileError
        One line naming the table and key for any malformed, unknown, missing or
        inconsistent entry.

    References
    ----------
    Thesis Table 5.1 and section 5.4.1.
    """
    data, where = _read_table(None if path is None else Path(path))
    if "nominal" not in data or not isinstance(data["nominal"], dict):
        raise ModelFileError(f"plant ranges file {where} needs a [nominal] table")
    ends: list[tuple[str, dict[str, Any]]] = []
    damping: dict[str, Any] = {}
    for key, table in data.items():
        if not isinstance(table, dict):
            raise ModelFileError(f"{where}: top-level {key!r} must be a table, got {table!r}")
        if key == "damping":
            unknown = sorted(set(table) - _DAMPING_KEYS)
            if unknown:
                raise ModelFileError(
                    f"{where}: unknown key {unknown[0]!r} in [damping] (expected zeta, zeta_range)"
                )
            damping = table
            continue
        unknown = sorted(set(table) - _END_KEYS)
        if unknown:
            raise ModelFileError(
                f"{where}: unknown key {unknown[0]!r} in [{key}] (expected omega, residues, "
                "feedthrough, tip_mass_scale)"
            )
        for need in ("omega", "residues"):
            if need not in table:
                raise ModelFileError(f"{where}: [{key}] lacks {need}")
        ends.append((key, table))
    if len(ends) < 2:
        raise ModelFileError(
            f"plant ranges file {where} needs a second table (e.g. [heavy]) with the other "
            "end of the ranges"
        )
    ends.sort(key=lambda kv: kv[0] != "nominal")
    n = len(_numbers(f"{where} [nominal]", "omega", ends[0][1]["omega"]))
    ws, fs, ds = [], [], []
    labels: list[str] = []
    for key, table in ends:
        w = _numbers(f"{where} [{key}]", "omega", table["omega"], n)
        f = _numbers(f"{where} [{key}]", "residues", table["residues"], n)
        if np.any(w <= 0) or np.any(np.diff(w) <= 0):
            raise ModelFileError(
                f"{where} [{key}]: omega must be positive and ascending, got {w.tolist()}"
            )
        if np.any(f <= 0):
            raise ModelFileError(
                f"{where} [{key}]: residues must be > 0 (a collocated pair), got {f.tolist()}"
            )
        if "tip_mass_scale" in table:
            _number(f"{where} [{key}]", "tip_mass_scale", table["tip_mass_scale"])
        ds.append(_number(f"{where} [{key}]", "feedthrough", table.get("feedthrough", 0.0)))
        ws.append(w)
        fs.append(f)
        scale = table.get("tip_mass_scale")
        labels.append(key if scale is None else f"{key} ({float(scale):g}x)")
    w_all, f_all = np.array(ws), np.array(fs)
    z_nom: Any = damping.get("zeta", 0.01)
    if isinstance(z_nom, list):
        z0 = _numbers(f"{where} [damping]", "zeta", z_nom, n)
    else:
        z0 = np.full(n, _number(f"{where} [damping]", "zeta", z_nom))
    if np.any(z0 <= 0) or np.any(z0 >= 1):
        raise ModelFileError(f"{where} [damping]: zeta must lie in (0, 1), got {z0.tolist()}")
    zr_raw = damping.get("zeta_range")
    if zr_raw is None:
        zr = np.stack(
            [np.minimum(z0, DEFAULT_ZETA_RANGE[0]), np.maximum(z0, DEFAULT_ZETA_RANGE[1])], axis=1
        )
    else:
        if not isinstance(zr_raw, list) or not zr_raw:
            raise ModelFileError(
                f"{where} [damping]: zeta_range must be [min, max], got {zr_raw!r}"
            )
        if all(isinstance(v, list) for v in zr_raw):
            if len(zr_raw) != n:
                raise ModelFileError(
                    f"{where} [damping]: zeta_range has {len(zr_raw)} rows, expected {n} "
                    "(one per mode)"
                )
            zr = np.array([_numbers(f"{where} [damping]", "zeta_range", v, 2) for v in zr_raw])
        else:
            zr = np.tile(_numbers(f"{where} [damping]", "zeta_range", zr_raw, 2), (n, 1))
    try:
        return BoxSet(
            np.stack([w_all.min(axis=0), w_all.max(axis=0)], axis=1),
            np.stack([f_all.min(axis=0), f_all.max(axis=0)], axis=1),
            zr,
            nominal_omega=w_all[0],
            nominal_residues=f_all[0],
            nominal_zeta=z0,
            feedthrough_range=(min(ds), max(ds)),
            nominal_feedthrough=ds[0],
            name="Table 5.1 box" if path is None else Path(path).stem,
            source="thesis Table 5.1 (1x and 4x tip mass)" if path is None else str(path),
            references=[(lab, w, f, d) for lab, w, f, d in zip(labels, ws, fs, ds, strict=True)],
        )
    except InputError as exc:
        raise ModelFileError(f"plant ranges file {where}: {exc}") from None


def table51_box(zeta_range: ArrayLike = DEFAULT_ZETA_RANGE) -> BoxSet:
    """Thesis Table 5.1's box: each omega_r and F_r anywhere between its 1x and 4x values,
    each zeta_r in ``zeta_range`` (default 0.005-0.02 [E]); nominal the 1x plant, zeta 0.01.

    References
    ----------
    Thesis Table 5.1, section 5.4.1.
    """
    box = load_plant_ranges(None)
    return BoxSet(
        box.omega_range,
        box.residue_range,
        zeta_range,
        nominal_omega=box.nominal_omega,
        nominal_residues=box.nominal_residues,
        nominal_zeta=box.nominal_zeta,
        name=box.name,
        source=box.source,
        references=box.references,
    )


def table51_family(zeta: ArrayLike | None = None) -> ModalFamily:
    """The two plants of thesis Table 5.1 (1x nominal and 4x tip mass), in that order.

    References
    ----------
    Thesis Table 5.1.
    """
    data, _ = _read_table(None)
    z = data["damping"]["zeta"] if zeta is None else zeta
    return ModalFamily(
        [data["nominal"]["omega"], data["heavy"]["omega"]],
        [data["nominal"]["residues"], data["heavy"]["residues"]],
        z,
        nominal=0,
        parameter=[data["nominal"]["tip_mass_scale"], data["heavy"]["tip_mass_scale"]],
        parameter_name="tip_mass_scale",
        name="Table 5.1 (1x, 4x)",
    )

"""Whole-machine tool-tip FRFs over configurations (thesis section 3.3, Table 3.3).

Also the architecture comparison of section 3.3.2 (:func:`compare_architectures`, with the
common workspace :data:`ARCHITECTURE_WORKSPACE` of the sizing rule) and the two-fidelity
ranking of Fig. 3.16 (:func:`compare_fidelities`).

:func:`configuration_frfs` gives the 3×3 tool-tip receptance of a PKM in each of a set of
named configurations with the dominant peak of each (thesis Table 3.3, Figs 3.13–3.16);
:func:`redundancy_frfs` does the same for one tool pose of a redundant 6-dof machine and
several roll angles about the tool axis (thesis section 3.3.3, Figs 3.19–3.20).

References
----------
Thesis section 3.2.2 (harmonic analysis 0–1000 Hz), section 3.3.1, Table 3.3,
Figs 3.13–3.16; section 3.3.3, Figs 3.19–3.20.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_array, check_int, describe, readonly
from flexpkm.analysis.dynamic_stiffness import FRFResult, frf_modal
from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import InputError
from flexpkm.fem import assemble
from flexpkm.fem.pkm import MachineFrame, machine_frame
from flexpkm.models.pkm import PKMModel

Array = NDArray[np.float64]

__all__ = [
    "ARCHITECTURE_WORKSPACE",
    "ArchitectureComparison",
    "ConfigurationFRFs",
    "FidelityComparison",
    "compare_architectures",
    "compare_fidelities",
    "configuration_frfs",
    "joint_ranges",
    "redundancy_frfs",
    "workspace_poses",
]


@dataclass(frozen=True)
class ConfigurationFRFs:
    """Tool-tip FRFs of one PKM over several configurations (Table 3.3, Figs 3.13–3.16).

    Attributes
    ----------
    model : str
    configurations : tuple of str
    frfs : tuple of FRFResult
        3×3 receptance per configuration.
    first_mode_hz : (n_config,) array
        Lowest natural frequency [Hz].
    dominant_hz : (n_config,) array
        Frequency of the highest direct-receptance peak over x, y, z [Hz], located
        between the frequencies (:meth:`FRFResult.compliance_peaks`).
    dominant_direction : tuple of str
        Direction of that peak.
    peak_amplitude : (3, n_config) array
        Highest |H_xx|, |H_yy|, |H_zz| per configuration [m/N] (located peaks).
    """

    model: str
    configurations: tuple[str, ...]
    frfs: tuple[FRFResult, ...]
    first_mode_hz: Array
    dominant_hz: Array
    dominant_direction: tuple[str, ...]
    peak_amplitude: Array

    def distinct_modes_hz(self, k: int, *, rtol: float = 1e-4) -> Array:
        """Natural frequencies [Hz] of configuration ``k`` with repeated pairs merged.

        Symmetric configurations have exactly repeated pairs (e.g. the platform's x and y
        translations); a frequency within ``rtol`` (relative) of the previous one is dropped.
        """
        if not 0 <= k < len(self.frfs):
            raise InputError(f"k must be in 0..{len(self.frfs) - 1}, got {describe(k)}")
        f = np.asarray(self.frfs[k].modes_hz)
        keep = np.concatenate([[True], np.diff(f) > rtol * f[1:]])
        return readonly(f[keep].copy())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the FRF curves)."""
        return {
            "model": self.model,
            "configurations": list(self.configurations),
            "first_mode_freq_hz": self.first_mode_hz.tolist(),
            "dominant_freq_hz": self.dominant_hz.tolist(),
            "dominant_direction": list(self.dominant_direction),
            "peak_amplitude_m_per_N": self.peak_amplitude.tolist(),
        }


def _omega(omega: ArrayLike | None) -> Array:
    """``omega`` checked [rad/s], or the thesis's band: 1000 points over 1–1000 Hz."""
    if omega is None:
        return 2.0 * np.pi * np.linspace(1.0, 1000.0, 1000)
    return check_array("omega", omega, ndim=1, lo=0.0, lo_open=True)


def configuration_frfs(
    model: PKMModel,
    configurations: str | Sequence[str] | None = None,
    omega: ArrayLike | None = None,
    *,
    n_modes: int = 30,
) -> ConfigurationFRFs:
    """Tool-tip receptance of a PKM in each configuration and its dominant peak.

    Parameters
    ----------
    model : PKMModel
    configurations : str or sequence of str, optional
        Name(s) (default all of the model's, in file order).
    omega : (n_freq,) array_like, optional
        Angular frequencies [rad/s] (default 1000 points up to 2π·1000 rad/s, the thesis's
        0–1000 Hz band).
    n_modes : int
        Modes in the superposition (thesis eq. 3.2).

    Returns
    -------
    ConfigurationFRFs

    References
    ----------
    Thesis section 3.2.2 (harmonic analysis, 0–1000 Hz), Table 3.3, Figs 3.13–3.16.
    """
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    if configurations is None:
        names = tuple(c.name for c in model.configurations)
    elif isinstance(configurations, str):
        names = (configurations,)  # one name, not a sequence of one-letter names
    else:
        names = tuple(configurations)
        if not all(isinstance(n, str) for n in names):
            raise InputError(f"configurations must be names (str), got {configurations!r}")
    if not names:
        raise InputError(f"model {model.name!r} has no configurations")
    w = _omega(omega)
    nm = check_int("n_modes", n_modes, lo=1)
    return _frf_study(model, names, [machine_frame(model, n) for n in names], w, nm)


def redundancy_frfs(
    model: PKMModel,
    pose: ArrayLike,
    rolls: ArrayLike,
    omega: ArrayLike | None = None,
    *,
    n_modes: int = 30,
) -> ConfigurationFRFs:
    """Tool-tip FRFs of a redundant PKM for one tool pose and several roll angles.

    The tool position and axis stay fixed while the roll about the tool axis (the
    redundant coordinate ``c`` of a 6-dof machine used for 5-axis machining) changes the
    joint-space configuration, and with it the dynamic stiffness.

    Parameters
    ----------
    model : PKMModel
    pose : (6,) array_like
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])``; ``c`` is replaced by each roll.
    rolls : (n,) array_like
        Roll angles ``c`` [rad].
    omega : (n_freq,) array_like, optional
        Angular frequencies [rad/s] (default 0–1000 Hz, 1000 points).
    n_modes : int
        Modes in the superposition.

    Returns
    -------
    ConfigurationFRFs
        One entry per roll, named ``"c=<roll in degrees> deg"``.

    References
    ----------
    Thesis section 3.3.3, Figs 3.19–3.20 (three redundant configurations of one pose).
    """
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    p = check_array("pose", pose, shape=(6,))
    c = check_array("rolls", rolls, ndim=1)
    if c.size == 0:
        raise InputError("rolls must contain at least one angle")
    w = _omega(omega)
    nm = check_int("n_modes", n_modes, lo=1)
    frames = []
    for roll in c:
        q = np.array(p, dtype=float)
        q[5] = float(roll)
        frames.append(machine_frame(model, pose=q))
    names = tuple(f"c={math.degrees(float(roll)):g} deg" for roll in c)
    return _frf_study(model, names, frames, w, nm)


def _frf_study(
    model: PKMModel,
    names: tuple[str, ...],
    frames: list[MachineFrame],
    w: Array,
    nm: int,
) -> ConfigurationFRFs:
    frfs, first, dom, ddir, peaks = [], [], [], [], []
    for mf in frames:
        modal = modal_analysis(assemble(mf.frame), nm)
        frf = frf_modal(modal, w)
        # the highest peak of each direct receptance, located between the frequencies
        tops = [
            pk[0] if (pk := frf.compliance_peaks()[lab]) else (math.nan, 0.0) for lab in frf.labels
        ]
        height = np.array([t[1] for t in tops])
        kd = int(np.argmax(height))
        frfs.append(frf)
        first.append(float(modal.freq_hz[0]))
        dom.append(float(tops[kd][0]))
        ddir.append(frf.labels[kd])
        peaks.append(height)
    return ConfigurationFRFs(
        model=model.name,
        configurations=names,
        frfs=tuple(frfs),
        first_mode_hz=readonly(np.array(first)),
        dominant_hz=readonly(np.array(dom)),
        dominant_direction=tuple(ddir),
        peak_amplitude=readonly(np.array(peaks).T.copy()),
    )


#: Half-ranges of the common workspace W of the architecture comparison about Home:
#: x, y, z [m] and the tilts a, b and roll c [rad] (every architecture model must reach
#: every corner of W within its joint limits; thesis section 3.3.2 compares machines "capable
#: of" the same task).
ARCHITECTURE_WORKSPACE = (
    0.010,
    0.010,
    0.010,
    math.radians(10.0),
    math.radians(10.0),
    math.radians(10.0),
)


def workspace_poses(
    home: ArrayLike, half_ranges: ArrayLike = ARCHITECTURE_WORKSPACE, *, levels: int = 3
) -> Array:
    """The poses of a box grid about ``home``: ``levels`` values per coordinate.

    Parameters
    ----------
    home : (6,) array_like
        Centre pose ``(x, y, z [m], a, b, c [rad])``.
    half_ranges : (6,) array_like
        Half-width per coordinate [m, rad] (>= 0).
    levels : int
        Values per coordinate (>= 2; 3 gives the corners, face and edge centres).

    Returns
    -------
    (levels**6, 6) array

    References
    ----------
    Thesis section 3.3.2 (the compared machines share the task's workspace).
    """
    import itertools

    h = check_array("home", home, shape=(6,))
    r = check_array("half_ranges", half_ranges, shape=(6,), lo=0.0)
    n = check_int("levels", levels, lo=2)
    t = np.linspace(-1.0, 1.0, n)
    grid = np.array(list(itertools.product(t, repeat=6)))
    return readonly(h + grid * r)


def joint_ranges(model: PKMModel, poses: ArrayLike) -> Array:
    """Smallest and largest value of every actuated joint over ``poses`` (limits ignored).

    Parameters
    ----------
    model : PKMModel
    poses : (n, 6) array_like
        Tool poses [m, rad].

    Returns
    -------
    (n_actuated, 2) array
        ``[min, max]`` per actuated joint [rad or m], in ``actuated_names`` order.

    References
    ----------
    Thesis section 3.3.2 (strokes sized for the workspace).
    """
    from flexpkm.kinematics import inverse_kinematics, machine_from_model

    P = check_array("poses", poses, ndim=2)
    machine = machine_from_model(_pkm(model))
    A = np.array([inverse_kinematics(machine, x, check_limits=False).actuated for x in P])
    return readonly(np.column_stack([A.min(axis=0), A.max(axis=0)]))


def _pkm(model: Any) -> PKMModel:
    if not isinstance(model, PKMModel):
        raise InputError(f"model must be a PKMModel, got {type(model).__name__}")
    return model


@dataclass(frozen=True, eq=False)
class ArchitectureComparison:
    """Tool-tip FRFs of several architectures in one configuration (thesis Fig. 3.18).

    Attributes
    ----------
    names : tuple of str
        Model names.
    architectures : tuple of str
        Their ``architecture`` field.
    frfs : tuple of FRFResult
        3×3 receptance each (on the ``omega`` grid, for plotting).
    k_min : (n_arch, 3) array
        Minimum dynamic stiffness in x, y, z, located exactly
        (:func:`~flexpkm.analysis.dynamic_stiffness.min_dynamic_stiffness_exact`) [N/m].
    peak_hz : (n_arch, 3) array
        Frequency of each direction's compliance peak [Hz].
    first_mode_hz : (n_arch,) array
        Lowest natural frequency [Hz].
    total_mass : (n_arch,) array
        Mass of each FE model [kg].

    References
    ----------
    Thesis section 3.3.2, Figs 3.17–3.18.
    """

    names: tuple[str, ...]
    architectures: tuple[str, ...]
    frfs: tuple[FRFResult, ...]
    k_min: Array
    peak_hz: Array
    first_mode_hz: Array
    total_mass: Array

    def ranking(self, direction: str) -> tuple[str, ...]:
        """Architectures from the stiffest to the softest in ``direction`` (x, y or z)."""
        if direction not in ("x", "y", "z"):
            raise InputError(f"direction must be x, y or z, got {direction!r}")
        k = self.k_min[:, "xyz".index(direction)]
        return tuple(self.architectures[i] for i in np.argsort(-k, kind="stable"))

    def thesis_claims(self) -> dict[str, bool]:
        """Which statements of thesis section 3.3.2 hold in this comparison.

        ``3xPPRS stiffest in x`` / ``... in y``: the 3xPPRS has the highest minimum dynamic
        stiffness; ``Eclipse stiffer in z`` / ``Alizade stiffer in z``: higher than the
        3xPPRS.  Missing architectures give no entry.
        """
        arch = list(self.architectures)
        out: dict[str, bool] = {}
        if "3xPPRS" in arch:
            p = arch.index("3xPPRS")
            for i, d in enumerate("xy"):
                out[f"3xPPRS stiffest in {d}"] = bool(
                    np.all(self.k_min[p, i] >= np.delete(self.k_min[:, i], p))
                )
            for other in ("Eclipse", "Alizade"):
                if other in arch:
                    out[f"{other} stiffer in z"] = bool(
                        self.k_min[arch.index(other), 2] > self.k_min[p, 2]
                    )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the FRF curves)."""
        return {
            "names": list(self.names),
            "architectures": list(self.architectures),
            "min_dynamic_stiffness_N_per_m": {
                a: dict(zip("xyz", self.k_min[k].tolist(), strict=True))
                for k, a in enumerate(self.architectures)
            },
            "peak_freq_hz": {
                a: dict(zip("xyz", self.peak_hz[k].tolist(), strict=True))
                for k, a in enumerate(self.architectures)
            },
            "first_mode_hz": self.first_mode_hz.tolist(),
            "total_mass_kg": self.total_mass.tolist(),
            "ranking": {d: list(self.ranking(d)) for d in "xyz"},
            "thesis_claims": self.thesis_claims(),
        }

    def plot(self, ax: Any = None) -> Any:
        """|H_xx|, |H_yy|, |H_zz| per architecture (Fig. 3.18 style); see
        :func:`flexpkm.plotting.machine.plot_architectures`."""
        from flexpkm.plotting.machine import plot_architectures

        return plot_architectures(self, ax)


def compare_architectures(
    models: Sequence[PKMModel],
    configuration: str = "Home",
    omega: ArrayLike | None = None,
    *,
    n_modes: int = 30,
    band: tuple[float, float] | None = None,
) -> ArchitectureComparison:
    """Tool-tip FRFs and minimum dynamic stiffness of several architectures (Fig. 3.18).

    Parameters
    ----------
    models : sequence of PKMModel
        The architectures, e.g. the embedded ``arch_3pprs``, ``arch_eclipse``,
        ``arch_alizade``, ``arch_glozman`` (one sizing rule, see their files).
    configuration : str
        Named configuration present in every model (default ``"Home"``).
    omega : (n_freq,) array_like, optional
        Frequencies of the returned FRFs [rad/s] (default 1000 points over 1–1000 Hz).
    n_modes : int
        Modes in the superposition.
    band : (float, float), optional
        Band of the exact minimum [rad/s] (default the span of ``omega``).

    Returns
    -------
    ArchitectureComparison

    References
    ----------
    Thesis section 3.3.2, Figs 3.17–3.18.
    """
    from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact

    mdls = [_pkm(m) for m in models]
    if not mdls:
        raise InputError("models must list at least one PKM model")
    w = _omega(omega)
    nm = check_int("n_modes", n_modes, lo=1)
    bnd = (float(w.min()), float(w.max())) if band is None else band
    frfs, k, fpk, f1, mass = [], [], [], [], []
    for m in mdls:
        mf = machine_frame(m, configuration)
        modal = modal_analysis(assemble(mf.frame), nm)
        frfs.append(frf_modal(modal, w))
        ex = min_dynamic_stiffness_exact(modal, bnd)
        k.append(ex.k_min)
        fpk.append(ex.freq_hz)
        f1.append(float(modal.freq_hz[0]))
        mass.append(mf.frame.total_mass)
    return ArchitectureComparison(
        names=tuple(m.name for m in mdls),
        architectures=tuple(m.architecture for m in mdls),
        frfs=tuple(frfs),
        k_min=readonly(np.array(k)),
        peak_hz=readonly(np.array(fpk)),
        first_mode_hz=readonly(np.array(f1)),
        total_mass=readonly(np.array(mass)),
    )


@dataclass(frozen=True, eq=False)
class FidelityComparison:
    """Peak amplitudes of a detailed and a simplified model over configurations (Fig. 3.16).

    Attributes
    ----------
    configurations : tuple of str
    detailed, simplified : (3, n_config) arrays
        Highest |H_xx|, |H_yy|, |H_zz| per configuration [m/N] (located exactly).
    spearman : (3,) array
        Rank correlation of the two models' peaks per direction (1: same ranking).
    seconds_detailed, seconds_simplified : float
        Wall time of the two studies [s] (one run; ``make bench`` measures the ratio).
    n_dof_detailed, n_dof_simplified : int
        FE sizes at the first configuration.

    References
    ----------
    Thesis Fig. 3.16 and section 3.3.1 (the simplified model keeps the relative trend).
    """

    configurations: tuple[str, ...]
    detailed: Array
    simplified: Array
    spearman: Array
    seconds_detailed: float
    seconds_simplified: float
    n_dof_detailed: int
    n_dof_simplified: int

    @property
    def cost_ratio(self) -> float:
        """Wall-time ratio detailed / simplified."""
        return self.seconds_detailed / self.seconds_simplified

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "configurations": list(self.configurations),
            "peak_amplitude_detailed_m_per_N": self.detailed.tolist(),
            "peak_amplitude_simplified_m_per_N": self.simplified.tolist(),
            "spearman": dict(zip("xyz", self.spearman.tolist(), strict=True)),
            "cost_ratio": self.cost_ratio,
            "n_dof": [self.n_dof_detailed, self.n_dof_simplified],
        }

    def plot(self, ax: Any = None) -> Any:
        """Relative peak amplitudes of both models (Fig. 3.16 style); see
        :func:`flexpkm.plotting.machine.plot_fidelity`."""
        from flexpkm.plotting.machine import plot_fidelity

        return plot_fidelity(self, ax)


def compare_fidelities(
    detailed: PKMModel,
    simplified: PKMModel,
    configurations: Sequence[str] | None = None,
    *,
    n_modes: int = 30,
    band: tuple[float, float] = (2.0 * math.pi * 1.0, 2.0 * math.pi * 1000.0),
) -> FidelityComparison:
    """Do a detailed and a simplified model rank the configurations alike? (Fig. 3.16)

    Each model's highest direct-receptance peak per direction and configuration is located
    exactly; the rankings are compared by Spearman's rank correlation per direction, and
    each study is timed (FE assembly, modes and peaks).

    Parameters
    ----------
    detailed, simplified : PKMModel
        E.g. the embedded ``prototype3`` and ``prototype3_simplified``.
    configurations : sequence of str, optional
        Names present in both (default all of the detailed model's).
    n_modes : int
        Modes in the superposition.
    band : (float, float)
        Frequency band [rad/s].

    Returns
    -------
    FidelityComparison

    References
    ----------
    Thesis Fig. 3.16; C. Spearman, Am. J. Psychol. 15 (1904) 72–101 (rank correlation).
    """
    import time

    from scipy.stats import spearmanr

    from flexpkm.analysis.dynamic_stiffness import min_dynamic_stiffness_exact

    d_m, s_m = _pkm(detailed), _pkm(simplified)
    names = (
        tuple(c.name for c in d_m.configurations)
        if configurations is None
        else tuple(configurations)
    )
    if len(names) < 2:
        raise InputError("configurations must name at least two configurations to rank")
    nm = check_int("n_modes", n_modes, lo=1)

    def study(m: PKMModel) -> tuple[Array, float, int]:
        t0 = time.perf_counter()
        peaks, ndof = [], 0
        for k, name in enumerate(names):
            fe = assemble(machine_frame(m, name).frame)
            ndof = fe.n_dof if k == 0 else ndof
            peaks.append(min_dynamic_stiffness_exact(modal_analysis(fe, nm), band).peak)
        return np.array(peaks).T.copy(), time.perf_counter() - t0, ndof

    a, ta, na = study(d_m)
    b, tb, nb = study(s_m)
    rho = np.array([float(spearmanr(a[i], b[i])[0]) for i in range(3)])
    return FidelityComparison(
        configurations=names,
        detailed=readonly(a),
        simplified=readonly(b),
        spearman=readonly(rho),
        seconds_detailed=ta,
        seconds_simplified=tb,
        n_dof_detailed=na,
        n_dof_simplified=nb,
    )

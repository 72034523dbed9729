"""Per-configuration analyses a sweep runs at each point.

An analysis is a :class:`PointAnalysis`: it names the variables it produces (with their
extra dimensions and units) and computes them from one configuration's
:class:`~flexpkm.fem.pkm.MachineFrame`.  A later per-configuration analysis is one more
subclass; the sweep engine, the store and the engines need no change.

:class:`TCPResponse` is the default: the natural frequencies and the tool-tip FRF peaks of
``flexpkm frf`` — the same library calls (:func:`~flexpkm.fem.assemble`,
:func:`~flexpkm.analysis.modal.modal_analysis`,
:func:`~flexpkm.analysis.dynamic_stiffness.frf_modal`) with the same defaults, so that a
point of a sweep equals ``flexpkm frf`` for that configuration alone.

:class:`ChatterStability` is the milling stability of each configuration (the minimum
critical depth of cut over a speed range, :func:`flexpkm.analysis.chatter.configuration_stability`),
so that a chatter map of the workspace is a sweep like any other: resumable, on any engine.

References
----------
Thesis ch. 3.1, eq. (3.2) (modal superposition of the tool-tip FRF) and the minimum
dynamic stiffness ``1 / max |H_dd|``; Figs 3.12–3.16 (its configuration dependence).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_int, check_positive
from flexpkm.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.analysis.chatter import MillingProcess
    from flexpkm.fem.pkm import MachineFrame

__all__ = ["DIRECTIONS", "ChatterStability", "PointAnalysis", "TCPResponse", "Variable"]

Array = NDArray[np.float64]

#: Directions of the translational tool-tip receptance.
DIRECTIONS = ("x", "y", "z")


@dataclass(frozen=True)
class Variable:
    """A result variable of an analysis.

    Attributes
    ----------
    name : str
        Variable name in the results.
    dims : tuple of str
        Dimensions beyond the sweep's point dimensions (e.g. ``("direction",)``).
    units : str
        Unit (UDUNITS spelling: ``"N m-1"``, ``"Hz"``).
    long_name : str
        Description.
    """

    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str


class PointAnalysis(abc.ABC):
    """What a sweep computes at one configuration (subclass it for a new analysis).

    Subclasses are frozen dataclasses (picklable, so that workers receive them).
    """

    @abc.abstractmethod
    def variables(self) -> tuple[Variable, ...]:
        """The variables :meth:`evaluate` returns (float64)."""

    @abc.abstractmethod
    def extra_coordinates(self) -> dict[str, tuple[NDArray[Any], str]]:
        """Values and units of the extra dimensions of :meth:`variables`."""

    @abc.abstractmethod
    def evaluate(self, machine: MachineFrame) -> dict[str, Array]:
        """The variables at one configuration (arrays shaped by the extra dimensions).

        Raises a :class:`~flexpkm.errors.FlexpkmError` when the analysis fails there (the
        sweep records the point as failed and goes on).
        """

    @abc.abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (part of the sweep's identity)."""


@dataclass(frozen=True)
class TCPResponse(PointAnalysis):
    """Natural frequencies and tool-tip FRF peaks per direction (as ``flexpkm frf``).

    Parameters
    ----------
    n_modes : int
        Modes of the modal superposition (``flexpkm frf --modes``, default 30); the first
        ``n_modes`` natural frequencies are recorded.
    fmax_hz : float
        Highest frequency [Hz] (``--fmax-hz``).
    n_freq : int
        Number of frequencies ``fmax_hz / n_freq ... fmax_hz`` (``--n-freq``).
    point : str
        Output point of the frame (``--point``).

    Notes
    -----
    Variables: ``min_dynamic_stiffness`` (direction) [N/m] ``1 / max_w |H_dd(w)|``;
    ``dominant_frequency`` (direction) [Hz], the frequency of the highest peak of
    ``|H_dd|``; ``peak_compliance`` (direction) [m/N], that peak's height;
    ``natural_frequency`` (mode) [Hz].

    References
    ----------
    Thesis section 3.1, eq. (3.2); Figs 3.12–3.16.
    """

    n_modes: int = 30
    fmax_hz: float = 1000.0
    n_freq: int = 1000
    point: str = "tcp"

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=2000))
        object.__setattr__(self, "fmax_hz", check_positive("fmax_hz", self.fmax_hz))
        object.__setattr__(self, "n_freq", check_int("n_freq", self.n_freq, lo=2, hi=200000))
        if not isinstance(self.point, str) or not self.point:
            raise InputError(f"point must be an output-point name, got {self.point!r}")

    @property
    def omega(self) -> Array:
        """Angular frequencies [rad/s], as ``flexpkm frf`` builds them."""
        fmax, nf = self.fmax_hz, self.n_freq
        out: Array = 2.0 * np.pi * np.linspace(fmax / nf, fmax, nf)
        return out

    def variables(self) -> tuple[Variable, ...]:
        """The four variables (see the class notes)."""
        return (
            Variable(
                "min_dynamic_stiffness",
                ("direction",),
                "N m-1",
                "minimum dynamic stiffness 1/max|H_dd| at the tool tip",
            ),
            Variable(
                "dominant_frequency",
                ("direction",),
                "Hz",
                "frequency of the highest peak of |H_dd| at the tool tip",
            ),
            Variable(
                "peak_compliance", ("direction",), "m N-1", "highest peak of |H_dd| at the tool tip"
            ),
            Variable("natural_frequency", ("mode",), "Hz", "natural frequencies"),
        )

    def extra_coordinates(self) -> dict[str, tuple[NDArray[Any], str]]:
        """``direction`` (x, y, z) and ``mode`` (0 ... n_modes - 1)."""
        return {
            "direction": (np.array(DIRECTIONS), ""),
            "mode": (np.arange(self.n_modes, dtype=np.int64), "1"),
        }

    def evaluate(self, machine: MachineFrame) -> dict[str, Array]:
        """Assemble, solve ``n_modes`` modes, the FRF at :attr:`point`, its peaks.

        The calls and defaults of ``flexpkm frf --method modal``.
        """
        from flexpkm.analysis.dynamic_stiffness import frf_modal
        from flexpkm.analysis.modal import modal_analysis
        from flexpkm.fem import assemble

        fe = assemble(machine.frame)
        modes = modal_analysis(fe, self.n_modes)
        # the residual compliance of the truncated modes, as flexpkm frf (exact FRF)
        frf = frf_modal(modes, self.omega, point=self.point, residual=modes.rigid_modes == 0)
        kmin = frf.min_dynamic_stiffness()
        peaks = frf.compliance_peaks()
        top = [peaks[d][0] if peaks[d] else (np.nan, np.nan) for d in DIRECTIONS]
        f = np.full(self.n_modes, np.nan)
        m = min(self.n_modes, modes.n_modes)
        f[:m] = modes.freq_hz[:m]
        return {
            "min_dynamic_stiffness": np.array([kmin[d] for d in DIRECTIONS]),
            "dominant_frequency": np.array([t[0] for t in top], dtype=float),
            "peak_compliance": np.array([t[1] for t in top], dtype=float),
            "natural_frequency": f,
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "name": "tcp_response",
            "method": "modal",
            "n_modes": self.n_modes,
            "fmax_hz": self.fmax_hz,
            "n_freq": self.n_freq,
            "point": self.point,
        }


@dataclass(frozen=True)
class ChatterStability(PointAnalysis):
    """Milling stability per configuration: the minimum critical depth of cut over ``rpm``.

    Each point is :func:`flexpkm.analysis.chatter.configuration_stability` of the sweep's
    model at that point's configuration, with these settings (so a point equals that call
    alone).

    Parameters
    ----------
    process : MillingProcess
        The cut (teeth, cutting coefficients, immersion, direction).
    rpm : tuple of float
        Spindle speeds [rev/min], strictly increasing.
    method : {"zoa", "sdm"}
        Zero-order approximation or semi-discretisation.
    n_modes : int
        FE modes of the tool-tip model (the default of ``configuration_stability``).
    feed_angle : float
        Feed direction in the base x-y plane [rad].
    point : str
        Tool-tip output point.
    steps_per_cycle : float
        Density of the semi-discretisation (``"sdm"`` only).

    Notes
    -----
    Variables: ``min_critical_depth`` [m] (the minimum over ``rpm``), ``rpm_of_min``
    [rev/min], ``zoa_absolute_limit`` [m] (the speed-independent ZOA lower bound) and
    ``critical_depth`` (rpm) [m], the lobe diagram.

    References
    ----------
    Thesis sections 3.1 and 3.3; Altintas and Budak (1995); Insperger and Stépán (2004).
    """

    process: MillingProcess
    rpm: tuple[float, ...]
    method: str = "zoa"
    n_modes: int = 12  # analysis.chatter.DEFAULT_N_MODES
    feed_angle: float = 0.0
    point: str = "tcp"
    steps_per_cycle: float = 20.0  # analysis.chatter.DEFAULT_STEPS_PER_CYCLE

    def __post_init__(self) -> None:
        from flexpkm._validation import check_choice, check_real
        from flexpkm.analysis.chatter import METHODS, MillingProcess
        from flexpkm.analysis.chatter.zoa import check_rpm

        if not isinstance(self.process, MillingProcess):
            raise InputError(f"process must be a MillingProcess, got {type(self.process).__name__}")
        check_rpm(self.rpm)
        object.__setattr__(self, "rpm", tuple(float(v) for v in self.rpm))
        object.__setattr__(self, "method", check_choice("method", self.method, METHODS))
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=2000))
        object.__setattr__(self, "feed_angle", check_real("feed_angle", self.feed_angle))
        object.__setattr__(
            self, "steps_per_cycle", check_positive("steps_per_cycle", self.steps_per_cycle)
        )
        if not isinstance(self.point, str) or not self.point:
            raise InputError(f"point must be an output-point name, got {self.point!r}")

    def variables(self) -> tuple[Variable, ...]:
        """The four variables (see the class notes)."""
        return (
            Variable("min_critical_depth", (), "m", "minimum critical axial depth of cut"),
            Variable("rpm_of_min", (), "min-1", "spindle speed of the minimum critical depth"),
            Variable("zoa_absolute_limit", (), "m", "ZOA absolute stability limit"),
            Variable("critical_depth", ("rpm",), "m", "critical axial depth of cut per speed"),
        )

    def extra_coordinates(self) -> dict[str, tuple[NDArray[Any], str]]:
        """``rpm`` (the spindle speeds)."""
        return {"rpm": (np.asarray(self.rpm, dtype=float), "min-1")}

    def evaluate(self, machine: MachineFrame) -> dict[str, Array]:
        """:func:`~flexpkm.analysis.chatter.configuration_stability` at the configuration."""
        from flexpkm.analysis.chatter import configuration_stability

        res = configuration_stability(
            machine.model,
            machine.configuration,
            process=self.process,
            rpm=np.asarray(self.rpm),
            method=self.method,
            n_modes=self.n_modes,
            feed_angle=self.feed_angle,
            point=self.point,
            steps_per_cycle=self.steps_per_cycle,
        )
        return {
            "min_critical_depth": np.array(res.min_critical_depth),
            "rpm_of_min": np.array(res.rpm_of_min),
            "zoa_absolute_limit": np.array(res.zoa_absolute_limit),
            "critical_depth": np.array(res.lobes.critical_depth, dtype=float),
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "name": "chatter_stability",
            "process": self.process.to_dict(),
            "rpm": list(self.rpm),
            "method": self.method,
            "n_modes": self.n_modes,
            "feed_angle_rad": self.feed_angle,
            "point": self.point,
            "steps_per_cycle": self.steps_per_cycle,
        }

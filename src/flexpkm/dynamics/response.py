"""The time response of a PKM simulation (frozen result) and the output time grid.

References
----------
Thesis section 2.2.3 (tool-tip response, Figs 2.11–2.16).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_positive, describe, readonly
from flexpkm.errors import InputError

Array = NDArray[np.float64]

#: Most output samples of one simulation (a typo in --dt must not fill the memory).
MAX_SAMPLES = 2_000_000


def time_grid(t_end: float, dt: float) -> Array:
    """Output times ``0, dt, 2 dt, ..., t_end`` [s] (``t_end`` a multiple of ``dt`` up to
    1e-9 relative, else the grid stops below it)."""
    te = check_positive("t_end", t_end)
    h = check_positive("dt", dt)
    if h > te:
        raise InputError(f"dt must be <= t_end ({describe(te)} s), got {describe(dt)}")
    n = math.floor(te / h * (1.0 + 1e-9)) + 1
    if n > MAX_SAMPLES:
        raise InputError(f"t_end / dt gives {n} samples, more than {MAX_SAMPLES}")
    return readonly(np.arange(n) * h)


@dataclass(frozen=True, eq=False)
class PKMResponse:
    """Time response of the PKM (independent coordinates, DAE or linear fast path).

    Array contract: time histories are ``(n_signals, n_t)``.

    Attributes
    ----------
    t : (n_t,) array
        Output times [s].
    tcp : (3, n_t) array
        Tool-tip position [m].
    tcp_rigid : (3, n_t) array
        Tool tip of the rigid machine at the same actuated joints (``eta = 0``) [m].
    q, qdot : (n, n_t) arrays
        All coordinates and velocities (``coordinate_names``) [m, rad, m/s, rad/s].
    energy : (3, n_t) array
        Kinetic, gravitational and elastic energy [J].
    conservative : bool
        No damping and no input after the impulse (energy must then be conserved).
    linear_freq_hz : (n_modes,) array
        Natural frequencies of the linearised model at the start [Hz].
    formulation : str
        ``"independent"``, ``"dae"`` or ``"linear"``.
    coordinate_names : tuple of str
    n_evaluations : int
        Right-hand-side evaluations of the integration.
    actuator_forces : (n_actuated, n_t) array or None
        Forces that realise a prescribed trajectory (inverse dynamics) [N m, N].
    """

    t: Array
    tcp: Array
    tcp_rigid: Array
    q: Array
    qdot: Array
    energy: Array
    conservative: bool
    linear_freq_hz: Array
    formulation: str
    coordinate_names: tuple[str, ...]
    n_evaluations: int
    actuator_forces: Array | None = None

    @property
    def tcp_elastic(self) -> Array:
        """Elastic tool-tip deviation ``tcp - tcp_rigid`` [m], ``(3, n_t)``."""
        return readonly(self.tcp - self.tcp_rigid)

    @property
    def total_energy(self) -> Array:
        """Total energy [J], ``(n_t,)``."""
        return readonly(np.sum(self.energy, axis=0))

    @property
    def energy_drift_rel(self) -> float | None:
        """Largest ``|E(t) - E(0)|`` of a conservative run over its largest kinetic energy.

        The scale is the vibration's energy (the largest kinetic energy of the run), not
        ``E(0)``: the gravitational potential has no natural zero.  None when the run is
        not conservative (damping, or an input after the impulse).
        """
        if not self.conservative:
            return None
        e = self.total_energy
        scale = max(float(np.max(self.energy[0])), 1e-300)
        return float(np.max(np.abs(e - e[0])) / scale)

    def to_dict(self) -> dict[str, Any]:
        """What ``flexpkm simulate --json`` prints."""
        return {
            "t_s": self.t.tolist(),
            "tcp_elastic_displacement_m": self.tcp_elastic.tolist(),
            "linear_freq_hz": self.linear_freq_hz.tolist(),
            "energy_drift_rel": self.energy_drift_rel,
        }

    def plot(self, ax: Any = None, *, label: str | None = None) -> Any:
        """Elastic tool-tip deviation against time (``plotting.dynamics.plot_response``)."""
        from flexpkm.plotting.dynamics import plot_response

        return plot_response(self, ax, label=label)


__all__ = ["MAX_SAMPLES", "PKMResponse", "time_grid"]

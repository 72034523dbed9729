"""Thesis section 2.2.3: tool-tip impulse responses for pairs of shape functions.

Simulation set 1 (Table 2.4) varies the out-of-plane shape functions with the in-plane
ones unchanged; set 2 (Table 2.5) varies the in-plane ones; each at the mass ratios
r = 1/300, 2/3 and 150/3, each against a reference pair (Figs 2.11–2.16).

What the text lost, estimated here [E]:

* the in-plane functions of set 1 and the out-of-plane functions of set 2 ("unchanged"):
  the recommended first and second pinned-pinned and fixed-mass functions (Table 2.3);
* the initial state: the symmetric Home pose of the ``mmt`` model, links undeformed, at
  rest (the thesis prints an empty configuration vector);
* the impulse: 1e-3 N s along x at the tool tip, the size that gives the ±2 µm of
  Fig. 2.11 for the reference of set 1(a) (our model: 2.0 µm peak);
* gravity: off (our axially rigid links carry the platform's weight at Home without a
  horizontal tool-tip sag, so gravity changes these responses by < 1 %).

References
----------
Thesis section 2.2.3, Tables 2.4–2.5, Figs 2.11–2.16.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexpkm._validation import check_choice, readonly
from flexpkm.dynamics.inputs import ToolImpulse
from flexpkm.dynamics.linear import linear_response, linearize
from flexpkm.dynamics.pkm import pkm_dynamics
from flexpkm.dynamics.response import PKMResponse
from flexpkm.dynamics.simulate import IntegrationOptions, simulate
from flexpkm.errors import InputError

Array = NDArray[np.float64]

#: [E] tool-tip impulse of section 2.2.3 [N s] (see the module notes).
THESIS_IMPULSE = (1.0e-3, 0.0, 0.0)

_FM = (("fixed-mass", 1), ("fixed-mass", 2))
_PP = (("pinned-pinned", 1), ("pinned-pinned", 2))
_PM = (("pinned-mass", 1), ("pinned-mass", 2))
_FF = (("fixed-free", 1), ("fixed-mass", 2))
_FP = (("fixed-mass", 1), ("fixed-pinned", 1))


@dataclass(frozen=True)
class ThesisSet:
    """One simulation set of Tables 2.4–2.5: a pair of shape-function choices.

    Attributes
    ----------
    name : str
        ``"1a"`` … ``"2c"``.
    figure : str
        The thesis figure (``"2.11"`` … ``"2.16"``).
    mass_ratio : float
        r [-].
    out_of_plane, in_plane : tuple of (family, mode)
        The compared shape functions.
    ref_out_of_plane, ref_in_plane : tuple of (family, mode)
        The reference pair.
    """

    name: str
    figure: str
    mass_ratio: float
    out_of_plane: tuple[tuple[str, int], ...]
    in_plane: tuple[tuple[str, int], ...]
    ref_out_of_plane: tuple[tuple[str, int], ...]
    ref_in_plane: tuple[tuple[str, int], ...]

    def label(self, reference: bool) -> str:
        """Legend text of one curve."""
        o = self.ref_out_of_plane if reference else self.out_of_plane
        i = self.ref_in_plane if reference else self.in_plane
        shapes = o if self.name.startswith("1") else i
        return " + ".join(f"{_ordinal(m)} {f}" for f, m in shapes)


def _ordinal(m: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(m, f"{m}th")


#: Tables 2.4 (set 1) and 2.5 (set 2) [T]; the "unchanged" plane [E] (module notes).
THESIS_SETS: dict[str, ThesisSet] = {
    s.name: s
    for s in (
        ThesisSet("1a", "2.11", 1 / 300, _FF, _PP, _FM, _PP),
        ThesisSet("1b", "2.12", 2 / 3, _FF, _PP, _FM, _PP),
        ThesisSet("1c", "2.13", 150 / 3, _FP, _PP, _FM, _PP),
        ThesisSet("2a", "2.14", 1 / 300, _FM, _PM, _FM, _PP),
        ThesisSet("2b", "2.15", 2 / 3, _FM, _PM, _FM, _PP),
        ThesisSet("2c", "2.16", 150 / 3, _FM, _PM, _FM, _PP),
    )
}


def dominant_frequency(t: Array, x: Array) -> float:
    """Frequency [Hz] of the largest peak of the spectrum of ``x(t)``, located exactly.

    The spectrum is the discrete-time Fourier transform of the Hann-windowed record (mean
    removed), ``|X(f)| = |sum_n w_n x_n exp(-2 pi i f n dt)|``.  Its largest peak is found
    on the 16x zero-padded FFT (bins ``1 / (16 N dt)`` apart) and then located between
    the neighbouring bins by a bounded Brent search on ``|X(f)|`` itself, so the result
    does not depend on the padding.

    References
    ----------
    F. J. Harris, "On the use of windows for harmonic analysis with the discrete Fourier
    transform", Proc. IEEE 66 (1978) 51-83; Brent (1973) ch. 5.
    """
    from scipy.optimize import minimize_scalar

    xa = np.asarray(x, dtype=float) - float(np.mean(x))
    dt = float(t[1] - t[0])
    n = 16 * xa.size
    xw = xa * np.hanning(xa.size)
    spec = np.abs(np.fft.rfft(xw, n))
    k = int(np.argmax(spec[1:])) + 1
    df = 1.0 / (n * dt)
    if not 1 <= k < spec.size - 1:
        return float(k * df)
    phase = -2j * np.pi * dt * np.arange(xa.size)

    def neg_mag(f: float) -> float:
        return -float(np.abs(np.dot(xw, np.exp(phase * f))))

    res = minimize_scalar(
        neg_mag,
        bounds=((k - 1) * df, (k + 1) * df),
        method="bounded",
        options={"xatol": 1e-9 * (k + 1) * df},
    )
    return float(res.x) if -res.fun >= spec[k] else float(k * df)


@dataclass(frozen=True, eq=False)
class ThesisSetResult:
    """Tool-tip responses of one simulation set (the set's pair and its reference).

    Attributes
    ----------
    set : ThesisSet
    response, reference : PKMResponse
    direction : int
        Component of the elastic tool-tip deviation shown (0 = x, the impulse direction).
    """

    set: ThesisSet
    response: PKMResponse
    reference: PKMResponse
    direction: int = 0

    @property
    def t(self) -> Array:
        """Times [s]."""
        return self.response.t

    @property
    def signals(self) -> Array:
        """Tool-tip deviation of the set and of the reference [m], ``(2, n_t)``."""
        k = self.direction
        return readonly(np.vstack((self.response.tcp_elastic[k], self.reference.tcp_elastic[k])))

    @property
    def amplitude(self) -> Array:
        """Peak |deviation| of the set and of the reference [m], (2,)."""
        return readonly(np.max(np.abs(self.signals), axis=1))

    @property
    def frequency_hz(self) -> Array:
        """Dominant frequency of the set and of the reference [Hz], (2,)."""
        return readonly(np.array([dominant_frequency(self.t, s) for s in self.signals]))

    @property
    def difference(self) -> float:
        """Largest |set - reference| over the reference's peak [-]."""
        s = self.signals
        return float(np.max(np.abs(s[0] - s[1])) / np.max(np.abs(s[1])))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no time histories)."""
        return {
            "set": self.set.name,
            "figure": self.set.figure,
            "mass_ratio": self.set.mass_ratio,
            "labels": [self.set.label(False), self.set.label(True)],
            "amplitude_m": self.amplitude.tolist(),
            "frequency_hz": self.frequency_hz.tolist(),
            "difference_rel": self.difference,
        }

    def plot(self, ax: Any = None) -> Any:
        """The two responses (thesis Figs 2.11–2.16 style, ``plotting.dynamics``)."""
        from flexpkm.plotting.dynamics import plot_thesis_set

        return plot_thesis_set(self, ax)


def thesis_set(
    model: Any,
    name: str,
    *,
    method: str = "linear",
    impulse: tuple[float, float, float] = THESIS_IMPULSE,
    gravity: bool = False,
    t_end: float = 0.1,
    dt: float = 1e-5,
    config: str | None = "Home",
    options: IntegrationOptions | None = None,
) -> ThesisSetResult:
    """Simulate one set of thesis section 2.2.3 (its pair and its reference).

    Parameters
    ----------
    model : PKMModel
        The machine (``mmt`` in the thesis).
    name : str
        ``"1a"`` … ``"2c"`` (:data:`THESIS_SETS`).
    method : {"linear", "nonlinear"}
        The exact small-motion fast path, or the nonlinear independent-coordinate
        integration (the same to ~1e-4 of the peak at these amplitudes; a test checks it).
    impulse : (3,) tuple
        Tool-tip impulse [N s] ([E] :data:`THESIS_IMPULSE`).
    gravity : bool
        Gravity on (from the undeformed start).
    t_end, dt : float
        Duration and output step [s] (thesis: 0.1 s).
    config : str, optional
        Start configuration (default Home).
    options : IntegrationOptions, optional
        For ``method="nonlinear"``.

    Returns
    -------
    ThesisSetResult

    References
    ----------
    Thesis section 2.2.3, Tables 2.4–2.5, Figs 2.11–2.16.
    """
    if name not in THESIS_SETS:
        raise InputError(f"set must be one of {', '.join(THESIS_SETS)}, got {name!r}")
    method = check_choice("method", method, ("linear", "nonlinear"))
    s = THESIS_SETS[name]
    imp = ToolImpulse(np.asarray(impulse, dtype=float))
    out = []
    for o, i in ((s.out_of_plane, s.in_plane), (s.ref_out_of_plane, s.ref_in_plane)):
        dyn = pkm_dynamics(
            model, config, mass_ratio=s.mass_ratio, out_of_plane=o, in_plane=i, gravity=gravity
        )
        if method == "linear":
            lin = linearize(dyn)
            out.append(linear_response(lin, t_end=t_end, dt=dt, impulse=imp, start="undeformed"))
        else:
            out.append(simulate(dyn, t_end=t_end, dt=dt, impulse=imp, options=options))
    if not all(math.isfinite(float(np.max(np.abs(r.tcp_elastic)))) for r in out):
        raise InputError(f"set {name}: non-finite response")  # pragma: no cover
    return ThesisSetResult(s, out[0], out[1])


__all__ = [
    "THESIS_IMPULSE",
    "THESIS_SETS",
    "ThesisSet",
    "ThesisSetResult",
    "dominant_frequency",
    "thesis_set",
]

"""Measurement data types of the experiments layer: channels, time records and FRFs.

Every type is a frozen dataclass whose arrays are read-only copies; change one with
:func:`dataclasses.replace` (the constructor validates again).

Array contract
--------------
* time records ``data``: ``(n_signals, n_t)`` — one record set (one hit) per object;
* frequency responses ``H``: ``(n_out, n_in, n_freq)``;
* coherence: ``(n_out, n_in, n_freq)`` (ordinary coherence of each pair when the
  reference was excited alone; the multiple coherence of the output, repeated over the
  inputs, when several inputs acted at once).

Channel directions follow the universal file format (UFF 58 record 6): ``0`` scalar,
``±1 … ±3`` translation along ±X/±Y/±Z, ``±4 … ±6`` rotation about them.

References
----------
Universal File Format dataset 58, records 6 and 8 (function type, direction and specific
data type codes), as documented by pyuff (``pyuff.datasets.dataset_58``).  D. J. Ewins,
*Modal Testing*, 2nd ed., Research Studies Press 2000, section 3.2 (FRF forms).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_choice, describe, readonly
from flexpkm.errors import InputError

__all__ = [
    "FRF_FORMS",
    "QUANTITIES",
    "Channel",
    "FRFData",
    "ModalTable",
    "TimeRecords",
    "convert_frf",
]

#: Physical quantity of a channel and its derivative order with respect to displacement.
QUANTITIES: dict[str, int] = {"displacement": 0, "velocity": 1, "acceleration": 2, "force": -1}
#: FRF forms and the derivative order of their output.
FRF_FORMS: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}
#: SI unit of each quantity (the library's data are SI).
SI_UNITS: dict[str, str] = {
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s^2",
    "force": "N",
}
_FORM_OF_QUANTITY = {
    "displacement": "receptance",
    "velocity": "mobility",
    "acceleration": "accelerance",
}


@dataclass(frozen=True)
class Channel:
    """One measured channel: where it is, what it measures and how it was scaled.

    Attributes
    ----------
    node : int
        Node (point) number of the test geometry (>= 0).
    direction : int
        UFF direction code: 0 scalar, ±1…±3 translation ±X/±Y/±Z, ±4…±6 rotation.
    quantity : str
        ``"force"``, ``"displacement"``, ``"velocity"`` or ``"acceleration"``.
    unit : str
        Unit of the stored data; the library stores SI (N, m, m/s, m/s^2).
    calibration : float
        Sensitivity factor that was applied to the raw samples to get ``unit``
        (``1.0`` if the file already held engineering units) [unit per raw unit].
    name : str
        Free label (the file's channel name).
    """

    node: int
    direction: int
    quantity: str
    unit: str = ""
    calibration: float = 1.0
    name: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.node, bool) or not isinstance(self.node, (int, np.integer)):
            raise InputError(f"channel node must be an integer, got {self.node!r}")
        if int(self.node) < 0:
            raise InputError(f"channel node must be >= 0, got {self.node}")
        if isinstance(self.direction, bool) or not isinstance(self.direction, (int, np.integer)):
            raise InputError(f"channel direction must be an integer, got {self.direction!r}")
        if not -6 <= int(self.direction) <= 6:
            raise InputError(f"channel direction must be a UFF code in -6..6, got {self.direction}")
        check_choice("channel quantity", self.quantity, QUANTITIES)
        cal = self.calibration
        if (
            isinstance(cal, bool)
            or not isinstance(cal, (int, float, np.floating, np.integer))
            or not math.isfinite(float(cal))
            or float(cal) == 0.0
        ):
            raise InputError(
                f"channel calibration must be a finite non-zero number, got {describe(cal)}"
            )
        object.__setattr__(self, "node", int(self.node))
        object.__setattr__(self, "direction", int(self.direction))
        object.__setattr__(self, "calibration", float(cal))
        object.__setattr__(self, "unit", str(self.unit) or SI_UNITS[self.quantity])
        object.__setattr__(self, "name", str(self.name))

    @property
    def is_force(self) -> bool:
        """True for an excitation-force channel."""
        return self.quantity == "force"

    @property
    def dof(self) -> tuple[int, int]:
        """``(node, |direction|)``: the degree of freedom, sign removed."""
        return (self.node, abs(self.direction))

    @property
    def label(self) -> str:
        """Short label such as ``"3+Z"`` (node, sign, axis)."""
        axes = "XYZXYZ"
        if self.direction == 0:
            return f"{self.node}"
        d = abs(self.direction)
        kind = "" if d <= 3 else "r"
        return f"{self.node}{'+' if self.direction > 0 else '-'}{kind}{axes[d - 1]}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "node": self.node,
            "direction": self.direction,
            "quantity": self.quantity,
            "unit": self.unit,
            "calibration": self.calibration,
            "name": self.name,
        }


def _channels(name: str, value: Sequence[Channel], n: int, where: str) -> tuple[Channel, ...]:
    chans = tuple(value)
    if any(not isinstance(c, Channel) for c in chans):
        raise InputError(f"{where}{name} must be a sequence of Channel objects")
    if len(chans) != n:
        raise InputError(f"{where}{name} must have {n} entries (one per signal), got {len(chans)}")
    return chans


def _where(source: str) -> str:
    return f"{source}: " if source else ""


def _finite_or_raise(
    arr: NDArray[Any], what: str, source: str, labels: Sequence[str], axis0_name: str
) -> None:
    bad = ~np.isfinite(arr)
    if np.any(bad):
        idx = np.argwhere(bad)[0]
        row = int(idx[0])
        lab = labels[row] if row < len(labels) else str(row)
        raise InputError(
            f"{_where(source)}{what} {axis0_name} {row} ({lab}) has a non-finite sample "
            f"(NaN or inf) at index {int(idx[-1])}"
        )


@dataclass(frozen=True, eq=False)
class TimeRecords:
    """Sampled time histories of one measurement (one hit), channel metadata attached.

    Attributes
    ----------
    data : ndarray, shape (n_signals, n_t)
        Samples in the units of each channel (SI) — read-only.
    dt : float
        Sampling interval [s].
    channels : tuple of Channel, length n_signals
        What each row is; force channels are the excitation.
    t0 : float
        Time of the first sample [s].
    source : str
        Where the data came from (file name and record), used in error messages.
    """

    data: NDArray[np.float64]
    dt: float
    channels: tuple[Channel, ...]
    t0: float = 0.0
    source: str = ""

    def __init__(
        self,
        data: ArrayLike,
        dt: float,
        channels: Sequence[Channel],
        *,
        t0: float = 0.0,
        source: str = "",
    ) -> None:
        where = _where(source)
        try:
            arr = np.array(data, dtype=float, copy=True)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{where}time data must be an array of numbers") from exc
        if arr.ndim != 2:
            raise InputError(f"{where}time data must have shape (n_signals, n_t), got {arr.shape}")
        if arr.shape[1] < 2:
            raise InputError(f"{where}time data must have at least 2 samples, got {arr.shape[1]}")
        chans = _channels("channels", channels, arr.shape[0], where)
        _finite_or_raise(arr, "time data", source, [c.label for c in chans], "channel")
        if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)):
            raise InputError(f"{where}dt must be a number, got {describe(dt)}")
        if not (math.isfinite(float(dt)) and float(dt) > 0):
            raise InputError(f"{where}dt must be a finite number > 0 [s], got {describe(dt)}")
        if not math.isfinite(float(t0)):
            raise InputError(f"{where}t0 must be finite, got {describe(t0)}")
        object.__setattr__(self, "data", readonly(arr))
        object.__setattr__(self, "dt", float(dt))
        object.__setattr__(self, "channels", chans)
        object.__setattr__(self, "t0", float(t0))
        object.__setattr__(self, "source", str(source))

    @property
    def n_signals(self) -> int:
        """Number of channels."""
        return int(self.data.shape[0])

    @property
    def n_t(self) -> int:
        """Number of samples per channel."""
        return int(self.data.shape[1])

    @property
    def fs(self) -> float:
        """Sampling frequency [Hz]."""
        return 1.0 / self.dt

    @property
    def duration(self) -> float:
        """Record length ``n_t * dt`` [s] (the DFT period)."""
        return self.n_t * self.dt

    @property
    def time(self) -> NDArray[np.float64]:
        """Sample times, shape (n_t,) [s]."""
        return readonly(self.t0 + self.dt * np.arange(self.n_t))

    @property
    def force_index(self) -> tuple[int, ...]:
        """Row indices of the force channels."""
        return tuple(i for i, c in enumerate(self.channels) if c.is_force)

    @property
    def response_index(self) -> tuple[int, ...]:
        """Row indices of the response channels."""
        return tuple(i for i, c in enumerate(self.channels) if not c.is_force)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (metadata, no samples)."""
        return {
            "n_signals": self.n_signals,
            "n_t": self.n_t,
            "dt_s": self.dt,
            "t0_s": self.t0,
            "channels": [c.to_dict() for c in self.channels],
            "source": self.source,
        }


def convert_frf(
    H: ArrayLike, omega: ArrayLike, from_form: str, to_form: str
) -> NDArray[np.complex128]:
    """Convert between receptance, mobility and accelerance.

    Each step multiplies by ``i omega`` (receptance -> mobility -> accelerance) or divides by
    it.  Where a division meets ``omega = 0`` (the DC line of an FFT), the value is set to 0:
    the quantity is undefined there and every fit excludes it.

    Parameters
    ----------
    H : array_like, shape (..., n_freq)
        Frequency responses in the form ``from_form``.
    omega : array_like, shape (n_freq,)
        Angular frequencies [rad/s].
    from_form, to_form : str
        ``"receptance"`` [m/N], ``"mobility"`` [m/(N s)] or ``"accelerance"`` [m/(N s^2)].

    Returns
    -------
    ndarray, same shape as ``H``, complex

    References
    ----------
    D. J. Ewins, *Modal Testing*, 2nd ed., 2000, section 2.4 (table 2.1).
    """
    a = FRF_FORMS[check_choice("from_form", from_form, FRF_FORMS)]
    b = FRF_FORMS[check_choice("to_form", to_form, FRF_FORMS)]
    h = np.asarray(H, dtype=complex)
    w = np.asarray(omega, dtype=float)
    if w.ndim != 1 or h.shape[-1:] != w.shape:
        raise InputError(f"omega must have shape ({h.shape[-1]},) to match H, got {w.shape}")
    k = b - a
    if k == 0:
        return np.array(h, copy=True)
    iw = 1j * w
    if k > 0:
        return np.asarray(h * iw**k, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = h / iw ** (-k)
    out[..., w == 0] = 0.0
    return np.asarray(out, dtype=complex)


@dataclass(frozen=True, eq=False)
class FRFData:
    """Frequency response functions with their channels, coherence and provenance.

    Attributes
    ----------
    H : ndarray, shape (n_out, n_in, n_freq), complex
        FRFs in ``form`` (SI units) — read-only.
    omega : ndarray, shape (n_freq,)
        Angular frequencies [rad/s], strictly increasing.
    outputs : tuple of Channel, length n_out
        Response channels.
    inputs : tuple of Channel, length n_in
        Reference (force) channels.
    form : str
        ``"receptance"``, ``"mobility"`` or ``"accelerance"``.
    coherence : ndarray, shape (n_out, n_in, n_freq), or None
        Coherence [-]: ordinary coherence of each pair when its reference was excited
        alone (a hammer), the multiple coherence of the output (repeated over the inputs)
        when several inputs acted together.
    n_averages : int or None
        Number of averaged measurements (hits) per reference, None if unknown (read from a
        file of FRFs).
    window_decay : float
        Decay rate ``sigma`` [1/s] of an exponential window applied to force and responses
        (``w(t) = exp(-sigma t)``; 0 if none).  Such an FRF is exactly ``H(i omega + sigma)``:
        every pole is shifted by ``-sigma`` and the residues are unchanged, so the modal fit
        adds ``sigma`` back (the damping correction ``dzeta = sigma / omega_r``).
    rejected : tuple of str
        One line per measurement that was left out of the average, with the reason.
    source : str
        Where the data came from (file names), used in messages.

    References
    ----------
    J. S. Bendat, A. G. Piersol, *Random Data*, 4th ed., Wiley 2010, sections 6.1 and 7.3
    (H1, coherence, multiple coherence); Ewins 2000, section 3.11 (windows).
    """

    H: NDArray[np.complex128]
    omega: NDArray[np.float64]
    outputs: tuple[Channel, ...]
    inputs: tuple[Channel, ...]
    form: str
    coherence: NDArray[np.float64] | None = None
    n_averages: int | None = None
    window_decay: float = 0.0
    rejected: tuple[str, ...] = field(default=())
    source: str = ""

    def __init__(
        self,
        H: ArrayLike,
        omega: ArrayLike,
        outputs: Sequence[Channel],
        inputs: Sequence[Channel],
        form: str,
        *,
        coherence: ArrayLike | None = None,
        n_averages: int | None = None,
        window_decay: float = 0.0,
        rejected: Sequence[str] = (),
        source: str = "",
    ) -> None:
        where = _where(source)
        try:
            h = np.array(H, dtype=complex, copy=True)
            w = np.array(omega, dtype=float, copy=True)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{where}H and omega must be arrays of numbers") from exc
        if h.ndim != 3:
            raise InputError(f"{where}H must have shape (n_out, n_in, n_freq), got {h.shape}")
        if w.ndim != 1 or w.size != h.shape[2]:
            raise InputError(f"{where}omega must have shape ({h.shape[2]},), got {w.shape}")
        if w.size < 2 or not np.all(np.isfinite(w)) or np.any(np.diff(w) <= 0) or w[0] < 0:
            raise InputError(f"{where}omega must be >= 0, finite and strictly increasing [rad/s]")
        outs = _channels("outputs", outputs, h.shape[0], where)
        ins = _channels("inputs", inputs, h.shape[1], where)
        if not all(c.is_force for c in ins):
            raise InputError(f"{where}every input channel must be a force channel")
        if any(c.is_force for c in outs):
            raise InputError(f"{where}output channels must be responses, not forces")
        _finite_or_raise(
            h.reshape(h.shape[0], -1), "FRF", source, [c.label for c in outs], "output"
        )
        check_choice("form", form, FRF_FORMS)
        coh = None
        if coherence is not None:
            coh = np.array(coherence, dtype=float, copy=True)
            if coh.shape != h.shape:
                raise InputError(f"{where}coherence must have shape {h.shape}, got {coh.shape}")
            if not np.all(np.isfinite(coh)):
                raise InputError(f"{where}coherence must contain only finite numbers")
            readonly(coh)
        if n_averages is not None and (
            isinstance(n_averages, bool)
            or not isinstance(n_averages, (int, np.integer))
            or n_averages < 1
        ):
            raise InputError(f"{where}n_averages must be a positive integer or None")
        if not (math.isfinite(float(window_decay)) and float(window_decay) >= 0):
            raise InputError(f"{where}window_decay must be finite and >= 0 [1/s]")
        object.__setattr__(self, "H", readonly(h))
        object.__setattr__(self, "omega", readonly(w))
        object.__setattr__(self, "outputs", outs)
        object.__setattr__(self, "inputs", ins)
        object.__setattr__(self, "form", form)
        object.__setattr__(self, "coherence", coh)
        object.__setattr__(self, "n_averages", None if n_averages is None else int(n_averages))
        object.__setattr__(self, "window_decay", float(window_decay))
        object.__setattr__(self, "rejected", tuple(str(r) for r in rejected))
        object.__setattr__(self, "source", str(source))

    @property
    def n_out(self) -> int:
        """Number of response channels."""
        return int(self.H.shape[0])

    @property
    def n_in(self) -> int:
        """Number of references (inputs)."""
        return int(self.H.shape[1])

    @property
    def n_freq(self) -> int:
        """Number of frequency lines."""
        return int(self.H.shape[2])

    @property
    def freq_hz(self) -> NDArray[np.float64]:
        """Frequencies [Hz]."""
        return readonly(self.omega / (2 * np.pi))

    def to_form(self, form: str) -> FRFData:
        """The same FRFs as receptance, mobility or accelerance (see :func:`convert_frf`).

        With an exponential window (``window_decay = sigma > 0``) the data are
        ``H(i omega + sigma)``, whose exact form factor would be ``(i omega + sigma)^k``; the
        conversion uses ``(i omega)^k`` like any FRF, an error of order ``sigma / omega``.
        The form of the sensors (the default of :func:`~flexpkm.ema.estimate_frf`, e.g.
        accelerance for accelerometers) is exact.
        """
        if form == self.form:
            return self
        h = convert_frf(self.H, self.omega, self.form, form)
        return dataclasses.replace(self, H=h, form=form)

    def band(self, omega_min: float, omega_max: float) -> FRFData:
        """The lines with ``omega_min <= omega <= omega_max`` [rad/s].

        Raises
        ------
        InputError
            If the band lies outside the data or holds fewer than 8 lines.
        """
        lo, hi = float(omega_min), float(omega_max)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
            raise InputError(f"band must satisfy 0 <= min < max, got ({lo:g}, {hi:g}) rad/s")
        if lo < self.omega[0] * (1 - 1e-12) or hi > self.omega[-1] * (1 + 1e-12):
            raise InputError(
                f"{_where(self.source)}band {lo / (2 * np.pi):g}..{hi / (2 * np.pi):g} Hz lies "
                f"outside the data ({self.omega[0] / (2 * np.pi):g}.."
                f"{self.omega[-1] / (2 * np.pi):g} Hz)"
            )
        keep = (self.omega >= lo) & (self.omega <= hi)
        if np.count_nonzero(keep) < 8:
            raise InputError(
                f"{_where(self.source)}band {lo / (2 * np.pi):g}..{hi / (2 * np.pi):g} Hz holds "
                f"{np.count_nonzero(keep)} frequency lines; at least 8 are needed"
            )
        coh = None if self.coherence is None else self.coherence[:, :, keep]
        return dataclasses.replace(
            self, H=self.H[:, :, keep], omega=self.omega[keep], coherence=coh
        )

    def plot(self, ax: Any = None) -> Any:
        """Magnitude of the FRFs (see :func:`flexpkm.plotting.ema.plot_frf`)."""
        from flexpkm.plotting.ema import plot_frf

        return plot_frf(self, ax)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (metadata, no spectra)."""
        return {
            "n_out": self.n_out,
            "n_in": self.n_in,
            "n_freq": self.n_freq,
            "freq_range_hz": [float(self.freq_hz[0]), float(self.freq_hz[-1])],
            "form": self.form,
            "n_averages": self.n_averages,
            "window_decay_1_s": self.window_decay,
            "rejected": list(self.rejected),
            "outputs": [c.to_dict() for c in self.outputs],
            "inputs": [c.to_dict() for c in self.inputs],
            "source": self.source,
        }


def natural_form(quantities: Sequence[str]) -> str:
    """The FRF form that matches response quantities (receptance when they differ)."""
    forms = {_FORM_OF_QUANTITY.get(q, "receptance") for q in quantities}
    return forms.pop() if len(forms) == 1 else "receptance"


def _opt_array(
    name: str, value: ArrayLike | None, shape: tuple[int, ...], dtype: type, where: str
) -> NDArray[Any] | None:
    if value is None:
        return None
    arr: NDArray[Any] = np.array(value, dtype=dtype, copy=True)
    if arr.shape != shape:
        raise InputError(f"{where}{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}{name} must contain only finite numbers")
    return readonly(arr)


@dataclass(frozen=True, eq=False)
class ModalTable:
    """Identified (or read) modes: frequencies, damping, shapes and quality figures.

    The pole of mode ``r`` is ``lambda_r = -zeta_r omega_r + i omega_r sqrt(1 - zeta_r^2)``;
    the receptance it contributes is ``R_r / (i w - lambda_r) + conj(R_r) / (i w -
    conj(lambda_r))`` with residues ``R_r = A_r / (2 i omega_d,r)`` and modal constants
    ``A_r`` (``= phi_o phi_i`` for a mass-normalised real mode ``phi``).

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Undamped natural frequencies ``|lambda_r|`` [rad/s], ascending.
    zeta : ndarray, shape (n_modes,)
        Viscous damping ratios [-].
    shapes : ndarray, shape (n_dof, n_modes), complex
        Mode shapes at ``dofs``; unit modal mass when ``scaled`` (a driving point was
        measured), else normalised to a largest component of 1.
    dofs : tuple of Channel, length n_dof
        Where the shapes are known (node, direction).
    scaled : bool
        Whether ``shapes`` are mass-normalised.
    modal_constants : ndarray, shape (n_dof, n_in, n_modes), complex, or None
        ``A_r = 2 i omega_d,r R_r`` of every output/reference pair [1/kg].
    references : tuple of Channel, length n_in
        The references (inputs) of ``modal_constants``.
    lower_residual, upper_residual : ndarray, shape (n_dof, n_in), complex, or None
        Out-of-band residual terms in ``form``: ``lower / (i w)^2`` and ``upper`` (in
        receptance; multiplied by ``(i w)^k`` for mobility ``k = 1``/accelerance ``k = 2``).
    form : str
        FRF form of the residuals and the default form of :meth:`frf`.
    quality : ndarray, shape (n_modes,), or None
        One figure in ``[0, 1]`` per mode (1 best): ``(1 - e)(1 - c)(1 - m) s`` of the
        ``reconstruction_error`` e, ``complexity`` c, ``mac_neighbour`` m and ``stability`` s
        (each clipped to [0, 1]).
    reconstruction_error : ndarray, shape (n_modes,), or None
        Relative 2-norm error of the synthesised FRF around the mode (half-power band
        widened 3x, all output/reference pairs) [-].
    mac_neighbour : ndarray, shape (n_modes,), or None
        Largest MAC of the shape with any other mode of the table [-].
    complexity : ndarray, shape (n_modes,), or None
        ``1 - MPC`` (mode phase collinearity): 0 for a real (normal) mode [-].
    stability : ndarray, shape (n_modes,), or None
        Fraction of the model orders at which the pole was stable [-].
    n_averages : int or None
        Averages of the FRFs the modes came from.
    source : str
        Provenance.

    References
    ----------
    Ewins 2000, sections 2.7 and 4.3 (modal constants, residuals); R. S. Pappa, K. B. Elliott,
    A. Schenk, "Consistent-mode indicator for the eigensystem realization algorithm", J.
    Guidance 16(5) 1993 (MPC); Allemang 2003 (MAC).
    """

    omega: NDArray[np.float64]
    zeta: NDArray[np.float64]
    shapes: NDArray[np.complex128]
    dofs: tuple[Channel, ...]
    scaled: bool = False
    modal_constants: NDArray[np.complex128] | None = None
    references: tuple[Channel, ...] = ()
    lower_residual: NDArray[np.complex128] | None = None
    upper_residual: NDArray[np.complex128] | None = None
    form: str = "receptance"
    quality: NDArray[np.float64] | None = None
    reconstruction_error: NDArray[np.float64] | None = None
    mac_neighbour: NDArray[np.float64] | None = None
    complexity: NDArray[np.float64] | None = None
    stability: NDArray[np.float64] | None = None
    n_averages: int | None = None
    source: str = ""

    def __init__(
        self,
        omega: ArrayLike,
        zeta: ArrayLike,
        shapes: ArrayLike,
        dofs: Sequence[Channel],
        *,
        scaled: bool = False,
        modal_constants: ArrayLike | None = None,
        references: Sequence[Channel] = (),
        lower_residual: ArrayLike | None = None,
        upper_residual: ArrayLike | None = None,
        form: str = "receptance",
        quality: ArrayLike | None = None,
        reconstruction_error: ArrayLike | None = None,
        mac_neighbour: ArrayLike | None = None,
        complexity: ArrayLike | None = None,
        stability: ArrayLike | None = None,
        n_averages: int | None = None,
        source: str = "",
    ) -> None:
        where = _where(source)
        w = np.array(omega, dtype=float, copy=True)
        if w.ndim != 1:
            raise InputError(f"{where}omega must have shape (n_modes,), got {w.shape}")
        n = w.size
        if not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise InputError(f"{where}omega must be finite and > 0 [rad/s]")
        if np.any(np.diff(w) < 0):
            raise InputError(f"{where}omega must be sorted ascending")
        z = np.array(zeta, dtype=float, copy=True)
        if z.shape != (n,) or not np.all(np.isfinite(z)) or np.any(z < 0) or np.any(z >= 1):
            raise InputError(f"{where}zeta must have shape ({n},) with values in [0, 1)")
        phi = np.array(shapes, dtype=complex, copy=True)
        if phi.ndim != 2 or phi.shape[1] != n:
            raise InputError(f"{where}shapes must have shape (n_dof, {n}), got {phi.shape}")
        if not np.all(np.isfinite(phi)):
            raise InputError(f"{where}shapes must contain only finite numbers")
        chans = _channels("dofs", dofs, phi.shape[0], where)
        refs = tuple(references)
        if any(not isinstance(c, Channel) for c in refs):
            raise InputError(f"{where}references must be Channel objects")
        n_dof, n_in = phi.shape[0], len(refs)
        check_choice("form", form, FRF_FORMS)
        if (modal_constants is not None or lower_residual is not None) and n_in == 0:
            raise InputError(f"{where}modal constants and residuals need the references")
        if n_averages is not None and (
            isinstance(n_averages, bool)
            or not isinstance(n_averages, (int, np.integer))
            or n_averages < 1
        ):
            raise InputError(f"{where}n_averages must be a positive integer or None")
        set_ = object.__setattr__
        set_(self, "omega", readonly(w))
        set_(self, "zeta", readonly(z))
        set_(self, "shapes", readonly(phi))
        set_(self, "dofs", chans)
        set_(self, "scaled", bool(scaled))
        set_(
            self,
            "modal_constants",
            _opt_array("modal_constants", modal_constants, (n_dof, n_in, n), complex, where),
        )
        set_(self, "references", refs)
        set_(
            self,
            "lower_residual",
            _opt_array("lower_residual", lower_residual, (n_dof, n_in), complex, where),
        )
        set_(
            self,
            "upper_residual",
            _opt_array("upper_residual", upper_residual, (n_dof, n_in), complex, where),
        )
        set_(self, "form", form)
        for name, value in (
            ("quality", quality),
            ("reconstruction_error", reconstruction_error),
            ("mac_neighbour", mac_neighbour),
            ("complexity", complexity),
            ("stability", stability),
        ):
            set_(self, name, _opt_array(name, value, (n,), float, where))
        set_(self, "n_averages", None if n_averages is None else int(n_averages))
        set_(self, "source", str(source))

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return int(self.omega.size)

    @property
    def freq_hz(self) -> NDArray[np.float64]:
        """Undamped natural frequencies [Hz]."""
        return readonly(self.omega / (2 * np.pi))

    @property
    def poles(self) -> NDArray[np.complex128]:
        """Poles ``lambda_r`` (upper half plane), shape (n_modes,) [rad/s]."""
        wd = self.omega * np.sqrt(1.0 - self.zeta**2)
        return readonly(-self.zeta * self.omega + 1j * wd)

    @property
    def residues(self) -> NDArray[np.complex128] | None:
        """Receptance residues ``R_r = A_r / (2 i omega_d,r)``, shape (n_dof, n_in, n_modes)."""
        if self.modal_constants is None:
            return None
        wd = self.omega * np.sqrt(1.0 - self.zeta**2)
        return readonly(self.modal_constants / (2j * wd))

    def frf(self, omega: ArrayLike, form: str | None = None) -> NDArray[np.complex128]:
        """Synthesised FRFs of the modal model (modes + residuals).

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Angular frequencies [rad/s].
        form : str, optional
            Output form; defaults to :attr:`form`.

        Returns
        -------
        ndarray, shape (n_dof, n_in, n_freq), complex

        Raises
        ------
        InputError
            If the table holds no modal constants (e.g. read from UFF 55 shapes only).
        """
        res = self.residues
        if res is None:
            raise InputError("this modal table has no modal constants to synthesise FRFs from")
        w = np.asarray(omega, dtype=float)
        if w.ndim != 1 or not np.all(np.isfinite(w)):
            raise InputError(f"omega must be a finite 1-D array [rad/s], got shape {w.shape}")
        out_form = self.form if form is None else check_choice("form", form, FRF_FORMS)
        iw = 1j * w
        lam = self.poles
        h = np.einsum("oir,rf->oif", res, 1.0 / (iw[None, :] - lam[:, None]))
        h = h + np.einsum("oir,rf->oif", res.conj(), 1.0 / (iw[None, :] - lam.conj()[:, None]))
        h = convert_frf(h, w, "receptance", self.form)
        k = FRF_FORMS[self.form]
        if self.lower_residual is not None:
            with np.errstate(divide="ignore", invalid="ignore"):
                basis = iw ** (k - 2)
            basis[~np.isfinite(basis)] = 0.0
            h = h + self.lower_residual[:, :, None] * basis
        if self.upper_residual is not None:
            h = h + self.upper_residual[:, :, None] * iw**k
        return convert_frf(h, w, self.form, out_form)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: ``{"modes": [...], "n_averages": ...}``, modes by frequency."""
        modes = []
        for r in range(self.n_modes):
            entry: dict[str, Any] = {
                "mode": r + 1,
                "natural_freq_hz": float(self.freq_hz[r]),
                "zeta": float(self.zeta[r]),
                "quality": None if self.quality is None else float(self.quality[r]),
            }
            for name in ("reconstruction_error", "mac_neighbour", "complexity", "stability"):
                arr = getattr(self, name)
                entry[name] = None if arr is None else float(arr[r])
            entry["shape"] = [[float(v.real), float(v.imag)] for v in self.shapes[:, r]]
            modes.append(entry)
        return {
            "modes": modes,
            "n_averages": self.n_averages,
            "scaled": self.scaled,
            "dofs": [c.label for c in self.dofs],
            "dof_channels": [c.to_dict() for c in self.dofs],
            "references": [c.label for c in self.references],
            "source": self.source,
        }

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "") -> ModalTable:
        """The table of :meth:`to_dict` (the JSON of ``flexpkm ema fit``), without modal
        constants and residuals.

        Raises
        ------
        InputError
            Missing or malformed entries, naming them.
        """
        where = _where(source)
        if not isinstance(data, dict) or not isinstance(data.get("modes"), list):
            raise InputError(f"{where}a modal table needs a list 'modes'")
        chans = data.get("dof_channels")
        if not isinstance(chans, list) or not chans:
            raise InputError(f"{where}a modal table needs 'dof_channels' (node, direction, ...)")
        try:
            dofs = [Channel(**{k: c[k] for k in c if k != "unit" or c[k]}) for c in chans]
        except (TypeError, KeyError) as exc:
            raise InputError(f"{where}'dof_channels' entries are malformed ({exc})") from None
        omega, zeta, shapes = [], [], []
        extra: dict[str, list[float]] = {
            k: [] for k in ("quality", "reconstruction_error", "mac_neighbour", "complexity")
        }
        extra["stability"] = []
        for i, m in enumerate(data["modes"]):
            label = f"{where}mode {i + 1}"
            if not isinstance(m, dict):
                raise InputError(f"{label} must be a table of values")
            try:
                # "freq_hz": the name in tables written before flexpkm's JSON conventions
                f_hz = m["natural_freq_hz"] if "natural_freq_hz" in m else m["freq_hz"]
                omega.append(2 * math.pi * float(f_hz))
                zeta.append(float(m["zeta"]))
                sh = np.asarray(m["shape"], dtype=float)
            except (KeyError, TypeError, ValueError) as exc:
                raise InputError(
                    f"{label}: needs numbers natural_freq_hz, zeta and shape ({exc})"
                ) from None
            if sh.shape != (len(dofs), 2):
                raise InputError(
                    f"{label}: shape must hold [re, im] for each of the {len(dofs)} dofs"
                )
            shapes.append(sh[:, 0] + 1j * sh[:, 1])
            for k, values in extra.items():
                values.append(float("nan") if m.get(k) is None else float(m[k]))
        opt = {
            k: (None if any(math.isnan(v) for v in vals) or not vals else vals)
            for k, vals in extra.items()
        }
        n_av = data.get("n_averages")
        return cls(
            omega,
            zeta,
            np.stack(shapes, axis=1) if shapes else np.zeros((len(dofs), 0), complex),
            dofs,
            scaled=bool(data.get("scaled", False)),
            n_averages=None if n_av is None else int(n_av),
            source=source or str(data.get("source", "")),
            quality=opt["quality"],
            reconstruction_error=opt["reconstruction_error"],
            mac_neighbour=opt["mac_neighbour"],
            complexity=opt["complexity"],
            stability=opt["stability"],
        )

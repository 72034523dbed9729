"""Virtual tests of flexpkm models: where a test measures a model, and what it would record.

A *setup* says how a test sees a model: :class:`MachineSetup` — a PKM in one
configuration (its FE model, :func:`flexpkm.fem.pkm.machine_frame`), measured at named
points of the frame in three directions each; :class:`SmartLinkSetup` — the smart link
(:func:`flexpkm.piezo.build_smartlink`), its PZT sensors measured while a PZT actuator
is driven.  ``setup.predict(model)`` gives the model's modes at the test's degrees of
freedom (a :class:`ModalPrediction`); the virtual tests simulate what the test would record
from that truth, as time records that :func:`~flexpkm.ema.write_uff_time` writes as UFF 58:

* :func:`simulate_machine_test` — hammer hits (half-sine contacts, random amplitude,
  sensor noise, optional double hits) at chosen points and directions, the closed-form
  responses of :func:`~flexpkm.ema.simulate_hammer_test`;
* :func:`simulate_smartlink_test` — a periodic linear chirp (pyExSi's ``sine_sweep``) on
  one PZT actuator, the sensor voltages of all pairs in steady state.

Test geometry
-------------
The UFF node of a measured point is its position in ``points`` plus one (``points =
("tcp", "C")``: node 1 is the tool tip, node 2 the platform centre); directions are the
global axes (UFF 1, 2, 3 = +X, +Y, +Z).  For the smart link, node ``j`` is PZT pair ``j``
(direction +Z, the bending direction): its actuator voltage is written as the excitation
channel (UFF type 13) and its sensor voltage as a displacement-type response (type 8),
both with unit ``V`` — the sensor voltage is proportional to the modal displacements
(thesis eq. 4.15), so the FRF is fitted as a receptance.

Periodic chirp
--------------
The sampled chirp ``u[n]`` is played as the periodic band-limited signal with the same
DFT lines ``U_k``; its steady-state response has the lines ``H(i omega_k) U_k``, sampled
exactly by ``irfft``.  Every record (average) is one period with fresh noise: there is no
leakage and no transient, as in a periodic-chirp test after the settling periods.

References
----------
Thesis section 3.2.3 (hammer test of the prototypes: impulse hammer on the platform,
accelerometer, 10 kHz, 8 s, 5 averages), section 4.3.1 (chirp 0-1000 Hz on a PZT
actuator, sensor voltage of the same pair); Ewins 2000, sections 3.6-3.7 (impact and
periodic-chirp excitation).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import (
    check_int,
    check_nonnegative,
    check_positive,
    check_real,
    describe,
    readonly,
)
from flexpkm.ema._adapters import (
    ModalSystem,
    OutputPoint,
    PKMModel,
    SmartLinkModel,
    assemble,
    build_smartlink,
    machine_frame,
    modal_analysis,
)
from flexpkm.ema.records import QUANTITIES, Channel, ModalTable, TimeRecords
from flexpkm.ema.virtual import record_length, simulate_hammer_test
from flexpkm.errors import InputError

__all__ = [
    "MachineSetup",
    "ModalPrediction",
    "SmartLinkSetup",
    "VirtualTest",
    "parse_direction",
    "simulate_machine_test",
    "simulate_smartlink_test",
]

_AXES = "xyz"


def parse_direction(direction: str) -> int:
    """UFF direction code of ``"x"``, ``"-y"``, ``"+z"`` ... (±1, ±2, ±3).

    Raises
    ------
    InputError
        Anything else.
    """
    text = str(direction).strip().lower()
    sign = -1 if text.startswith("-") else 1
    axis = text.lstrip("+-")
    if len(axis) != 1 or axis not in _AXES or len(text) - len(axis) > 1:
        raise InputError(f"direction must be x, y, z, -x, -y or -z, got {direction!r}")
    return sign * (_AXES.index(axis) + 1)


def _axis_label(code: int) -> str:
    return f"{'+' if code > 0 else '-'}{_AXES[abs(code) - 1].upper()}"


@dataclass(frozen=True, eq=False)
class ModalPrediction:
    """A model's modes at the degrees of freedom of a test.

    Attributes
    ----------
    modes : ModalTable
        Frequencies, damping ratios and shapes ``(n_dof, n_modes)`` at the test's dofs
        (displacement channels), with the modal constants ``(n_dof, n_dof, n_modes)`` of a
        force at each dof (``references``); ``scaled`` when the shapes are mass
        normalised (the FE model), receptance form.
    system : ModalSystem
        The same modes as a system: inputs the references, outputs the dofs (the truth a
        virtual test simulates).
    zeta_discrete : ndarray, shape (n_modes,)
        Part of ``modes.zeta`` that comes from the model's discrete dashpots (the FE
        model's joints and supports), not from its ``damping.zeta`` [-].
    points : tuple of str
        What UFF node ``k + 1`` is (a frame point, or ``"PZT<j>"`` for the smart link).
    model_name : str
        The model's name.
    """

    modes: ModalTable
    system: ModalSystem
    zeta_discrete: NDArray[np.float64]
    points: tuple[str, ...]
    model_name: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data: the modes and the test geometry."""
        d = self.modes.to_dict()
        d["zeta_discrete"] = self.zeta_discrete.tolist()
        d["nodes"] = {str(k + 1): p for k, p in enumerate(self.points)}
        d["model"] = self.model_name
        return d


def _prediction(
    system: ModalSystem,
    dofs: Sequence[Channel],
    refs: Sequence[Channel],
    zeta_discrete: NDArray[np.float64],
    points: tuple[str, ...],
    scaled: bool,
    name: str,
) -> ModalPrediction:
    table = ModalTable(
        system.omega,
        system.zeta,
        system.C_modal,
        dofs,
        scaled=scaled,
        modal_constants=np.einsum("or,ri->oir", system.C_modal, system.B_modal),
        references=refs,
        form="receptance",
        source=name,
    )
    return ModalPrediction(table, system, readonly(np.asarray(zeta_discrete, float)), points, name)


def _tuple_or_none(name: str, value: ArrayLike | None) -> tuple[float, ...] | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be a non-empty sequence of finite numbers")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class MachineSetup:
    """A test of a PKM's FE model in one configuration, measured at named frame points.

    Attributes
    ----------
    config : str, optional
        Named configuration (thesis Tables 3.1, 3.2); with none of ``config``, ``joints``,
        ``pose``: the model's first configuration.
    joints : tuple of float, optional
        Actuated joints ``(theta_1 [rad], q_1 [m], ...)`` instead of ``config``.
    pose : tuple of float, optional
        Tool-tip pose ``(x, y, z [m], a, b, c [rad])`` (or ``(x, y, z)``) instead.
    points : tuple of str
        Measured points: output points or named nodes of the frame (``"tcp"`` tool tip,
        ``"C"`` platform centre, ``"H1"`` housing 1, ...; see
        :class:`flexpkm.fem.pkm.MachineFrame`), each in X, Y and Z.  UFF node ``k + 1`` is
        ``points[k]``.
    n_modes : int
        Flexible modes of the model (more than the test band holds, so that the truth
        has its out-of-band modes).

    References
    ----------
    Thesis section 3.2.3 (the FE model of each configuration against its hammer test).
    """

    config: str | None = None
    joints: tuple[float, ...] | None = None
    pose: tuple[float, ...] | None = None
    points: tuple[str, ...] = ("tcp",)
    n_modes: int = 30

    def __post_init__(self) -> None:
        if sum(v is not None for v in (self.config, self.joints, self.pose)) > 1:
            raise InputError("give at most one of config, joints, pose")
        if self.config is not None and not isinstance(self.config, str):
            raise InputError(f"config must be a configuration name, got {self.config!r}")
        object.__setattr__(self, "joints", _tuple_or_none("joints", self.joints))
        object.__setattr__(self, "pose", _tuple_or_none("pose", self.pose))
        pts = (self.points,) if isinstance(self.points, str) else tuple(self.points)
        if not pts or any(not isinstance(p, str) or not p.strip() for p in pts):
            raise InputError(f"points must be non-empty point names, got {self.points!r}")
        pts = tuple(p.strip() for p in pts)
        if len(set(pts)) != len(pts):
            raise InputError(f"points must be distinct, got {', '.join(pts)}")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=500))

    @property
    def dofs(self) -> tuple[Channel, ...]:
        """The measured dofs: displacement channels, node ``k + 1`` = ``points[k]``, X Y Z."""
        return tuple(
            Channel(k + 1, d, "displacement", name=f"{p}{_axis_label(d)}")
            for k, p in enumerate(self.points)
            for d in (1, 2, 3)
        )

    def node(self, point: str) -> int:
        """UFF node number of a measured point."""
        if point not in self.points:
            raise InputError(
                f"point {point!r} is not measured; the measured points are {', '.join(self.points)}"
            )
        return self.points.index(point) + 1

    def predict(self, model: PKMModel) -> ModalPrediction:
        """The model's modes at the measured dofs (frame, assembly, modal analysis).

        Parameters
        ----------
        model : PKMModel
            A PKM model with a ``[structure]`` table.

        Raises
        ------
        InputError
            A point the frame does not have, or a bad configuration.

        References
        ----------
        Thesis eq. (3.2), section 3.2.3.
        """
        if not isinstance(model, PKMModel):
            raise InputError(f"model must be a PKM model, got {type(model).__name__}")
        mf = machine_frame(model, self.config, joints=self.joints, pose=self.pose)
        frame = mf.frame
        outputs = {o.name for o in frame.outputs}
        names = set(frame.node_names or ())
        extra = []
        for p in self.points:
            if p in outputs:
                continue
            if p not in names:
                known = sorted(outputs | names)
                raise InputError(
                    f"points: the frame of {model.name!r} has no point {p!r}; its points are "
                    f"{', '.join(known)}"
                )
            extra.append(OutputPoint(p, p, 3))
        if extra:
            frame = replace(frame, outputs=(*frame.outputs, *extra))
        res = modal_analysis(assemble(frame), self.n_modes)
        system = res.to_system(list(self.points), list(self.points))
        dofs = self.dofs
        refs = tuple(Channel(c.node, c.direction, "force", name=c.name) for c in dofs)
        z_disc = (
            np.zeros(res.n_modes) if res.zeta_discrete is None else np.asarray(res.zeta_discrete)
        )
        return _prediction(system, dofs, refs, z_disc, self.points, True, frame.name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {
            "kind": "machine",
            "config": self.config,
            "joints": None if self.joints is None else list(self.joints),
            "pose": None if self.pose is None else list(self.pose),
            "points": list(self.points),
            "nodes": {str(k + 1): p for k, p in enumerate(self.points)},
            "n_modes": self.n_modes,
        }


@dataclass(frozen=True)
class SmartLinkSetup:
    """A test of the smart link: PZT actuator voltages in, PZT sensor voltages out.

    Attributes
    ----------
    tip_mass_scale : float
        Tip mass as a multiple of the model's [-].
    n_modes : int
        Flexible modes of the model.

    References
    ----------
    Thesis section 4.3.1 (chirp on a PZT actuator, the sensor voltages).
    """

    tip_mass_scale: float = 1.0
    n_modes: int = 6

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "tip_mass_scale", check_nonnegative("tip_mass_scale", self.tip_mass_scale)
        )
        object.__setattr__(self, "n_modes", check_int("n_modes", self.n_modes, lo=1, hi=100))

    def predict(self, model: SmartLinkModel) -> ModalPrediction:
        """The smart link's modes at its sensors (actuators as references).

        The "shapes" are the sensor rows of the modal output matrix (voltage per unit modal
        coordinate, eq. 4.15), not mass normalised displacements: compare them by MAC.

        References
        ----------
        Thesis eqs. (4.14)-(4.17).
        """
        if not isinstance(model, SmartLinkModel):
            raise InputError(f"model must be a smart-link model, got {type(model).__name__}")
        link = build_smartlink(model, tip_mass_scale=self.tip_mass_scale, n_modes=self.n_modes)
        n = link.system.n_in
        dofs = tuple(
            Channel(j + 1, 3, "displacement", unit="V", name=f"PZT{j + 1} sensor") for j in range(n)
        )
        refs = tuple(
            Channel(j + 1, 3, "force", unit="V", name=f"PZT{j + 1} actuator") for j in range(n)
        )
        points = tuple(f"PZT{j + 1}" for j in range(n))
        return _prediction(
            link.system, dofs, refs, np.zeros(link.system.n_modes), points, False, model.name
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {"kind": "smartlink", "tip_mass_scale": self.tip_mass_scale, "n_modes": self.n_modes}


@dataclass(frozen=True, eq=False)
class VirtualTest:
    """Result of :func:`simulate_machine_test` or :func:`simulate_smartlink_test`.

    Attributes
    ----------
    records : tuple of TimeRecords
        Every measurement (hit or chirp average), each ``(1 + n_dof, n_t)``: the excitation,
        then the responses at the test's dofs — what :func:`~flexpkm.ema.write_uff_time`
        writes and :func:`~flexpkm.ema.estimate_frf` averages.
    truth : ModalPrediction
        The model's modes at the dofs (what an identification must find).
    setup : MachineSetup or SmartLinkSetup
        Where the test measured.
    excitation : str
        ``"hammer"`` or ``"chirp"``.
    references : tuple of Channel
        The excitation channels (one per hit point and direction, or the driven PZT).
    """

    records: tuple[TimeRecords, ...]
    truth: ModalPrediction
    setup: MachineSetup | SmartLinkSetup
    excitation: str
    references: tuple[Channel, ...] = field(default=())

    def plot(self, ax: Any = None) -> Any:
        """The first record (see :func:`flexpkm.plotting.ema.plot_records`)."""
        from flexpkm.plotting.ema import plot_records

        return plot_records(self.records[0], ax)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: the test, its channels and the truth's modes."""
        first = self.records[0]
        return {
            "model": self.truth.model_name,
            "excitation": self.excitation,
            "setup": self.setup.to_dict(),
            "n_records": len(self.records),
            "n_t": first.n_t,
            "fs_hz": first.fs,
            "duration_s": first.duration,
            "references": [c.to_dict() for c in self.references],
            "channels": [c.to_dict() for c in first.channels],
            "nodes": {str(k + 1): p for k, p in enumerate(self.truth.points)},
            "truth": {
                "natural_freq_hz": self.truth.modes.freq_hz.tolist(),
                "zeta": self.truth.modes.zeta.tolist(),
            },
        }


def _seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence(check_int("seed", seed, lo=0))
    return [int(s.generate_state(1)[0]) for s in ss.spawn(n)]


def _check_quantity(quantity: str) -> None:
    if quantity not in QUANTITIES or quantity == "force":
        raise InputError(
            f"quantity must be displacement, velocity or acceleration, got {quantity!r}"
        )


def simulate_machine_test(
    model: PKMModel,
    setup: MachineSetup,
    *,
    hits: Sequence[tuple[str, str]] | None = None,
    quantity: str = "acceleration",
    n_hits: int = 5,
    fs: float = 10_000.0,
    duration: float = 8.0,
    noise: float = 0.02,
    noise_floor: float = 1e-3,
    force_noise: float = 0.0,
    double_hits: Sequence[int] = (),
    pulse_width: float = 1e-3,
    amplitude: float = 100.0,
    seed: int = 0,
) -> VirtualTest:
    """A virtual hammer test of a PKM configuration (roving hammer, fixed sensors).

    Every hit point and direction gets ``n_hits`` hits; each hit records the hammer force
    and the responses at all measured points in X, Y and Z (triaxial accelerometers).

    Parameters
    ----------
    model : PKMModel
        The machine (the truth of the test).
    setup : MachineSetup
        Configuration and measured points.
    hits : sequence of (point, direction), optional
        Where the hammer hits, e.g. ``[("tcp", "x"), ("tcp", "-z")]``; every point must be
        measured (a driving point scales the shapes).  Default: the first point along +X.
    quantity : str
        What the response sensors measure: ``"acceleration"``, ``"velocity"`` or
        ``"displacement"``.
    n_hits : int
        Hits per hit point and direction (the averages).
    fs : float
        Sampling frequency [Hz].
    duration : float
        Record length [s].
    noise, force_noise : float
        Gaussian sensor noise relative to each channel's RMS [-] (see
        :func:`~flexpkm.ema.simulate_hammer_test`).
    noise_floor : float
        Noise floor of the response channels relative to the largest channel's RMS [-].
    double_hits : sequence of int
        Hits (0-based, counted per hit point and direction) that bounce.
    pulse_width : float
        Contact duration of the half-sine pulse [s].
    amplitude : float
        Mean peak force [N] (spread 20 %).
    seed : int
        Seed of the test (each hit position gets an independent stream).

    Returns
    -------
    VirtualTest

    References
    ----------
    Thesis section 3.2.3; Ewins 2000, section 3.6.
    """
    if not isinstance(setup, MachineSetup):
        raise InputError(f"setup must be a MachineSetup, got {type(setup).__name__}")
    _check_quantity(quantity)
    spec = [(setup.points[0], "x")] if hits is None else list(hits)
    if not spec:
        raise InputError("hits must name at least one (point, direction)")
    parsed: list[tuple[str, int]] = []
    for item in spec:
        if not (isinstance(item, (tuple, list)) and len(item) == 2):
            raise InputError(f"hits entries must be (point, direction) pairs, got {item!r}")
        point, direction = str(item[0]), parse_direction(str(item[1]))
        setup.node(point)
        if (point, direction) in parsed:
            raise InputError(f"hits: {point} {_axis_label(direction)} is given twice")
        parsed.append((point, direction))
    truth = setup.predict(model)
    sysm = truth.system
    outputs = [Channel(c.node, c.direction, quantity, name=c.name) for c in truth.modes.dofs]
    records: list[TimeRecords] = []
    refs = []
    for (point, direction), s in zip(parsed, _seeds(seed, len(parsed)), strict=True):
        node = setup.node(point)
        j = 3 * (node - 1) + abs(direction) - 1
        sign = float(np.sign(direction))
        one = ModalSystem(sysm.omega, sysm.zeta, sign * sysm.B_modal[:, [j]], sysm.C_modal)
        fch = Channel(node, direction, "force", name=f"hammer {point}{_axis_label(direction)}")
        refs.append(fch)
        group = simulate_hammer_test(
            one,
            quantity=quantity,
            n_hits=n_hits,
            fs=fs,
            duration=duration,
            noise=noise,
            noise_floor=noise_floor,
            force_noise=force_noise,
            double_hits=double_hits,
            pulse_width=pulse_width,
            amplitude=amplitude,
            outputs=outputs,
            force_channel=fch,
            seed=s,
        )
        label = f"{point}{_axis_label(direction)}"
        records.extend(
            replace(r, source=f"virtual hit {k + 1} at {label}") for k, r in enumerate(group)
        )
    return VirtualTest(tuple(records), truth, setup, "hammer", tuple(refs))


def simulate_smartlink_test(
    model: SmartLinkModel,
    setup: SmartLinkSetup | None = None,
    *,
    actuator: int = 1,
    n_averages: int = 5,
    fs: float = 10_000.0,
    duration: float = 8.0,
    band: tuple[float, float] = (0.0, 2 * np.pi * 1000.0),
    amplitude: float = 10.0,
    noise: float = 0.02,
    noise_floor: float = 1e-3,
    force_noise: float = 0.0,
    seed: int = 0,
) -> VirtualTest:
    """A virtual chirp test of the smart link: one PZT actuator driven, all sensors read.

    Parameters
    ----------
    model : SmartLinkModel
        The smart link (the truth of the test).
    setup : SmartLinkSetup, optional
        Tip mass and number of modes (default 1x, 6 modes).
    actuator : int
        The driven PZT pair (1-based, as the thesis numbers them).
    n_averages : int
        Number of chirp periods recorded (each with its own noise).
    fs : float
        Sampling frequency [Hz].
    duration : float
        Chirp period and record length [s] (frequency resolution ``1 / duration``).
    band : tuple of float
        ``(omega_start, omega_stop)`` of the linear sweep [rad/s]; default 0-1000 Hz
        (thesis 4.3.1); must lie below the Nyquist frequency.
    amplitude : float
        Actuator voltage amplitude [V].
    noise, force_noise : float
        Gaussian noise on the sensor / actuator channels, relative to each channel's RMS [-].
    noise_floor : float
        Noise floor of the sensor channels relative to the largest sensor's RMS [-].
    seed : int
        Seed of the noise.

    Returns
    -------
    VirtualTest
        Records ``[actuator voltage, sensor voltages...]``.

    References
    ----------
    Thesis section 4.3.1; pyExSi ``sine_sweep``; Ewins 2000, section 3.7 (periodic chirp).
    """
    import pyExSi

    setup = SmartLinkSetup() if setup is None else setup
    if not isinstance(setup, SmartLinkSetup):
        raise InputError(f"setup must be a SmartLinkSetup, got {type(setup).__name__}")
    fs, n_t = record_length(fs, duration)
    n_av = check_int("n_averages", n_averages, lo=1, hi=10_000)
    amp = check_positive("amplitude", amplitude)
    noise = check_nonnegative("noise", noise)
    floor = check_nonnegative("noise_floor", noise_floor)
    force_noise = check_nonnegative("force_noise", force_noise)
    if not (isinstance(band, (tuple, list)) and len(band) == 2):
        raise InputError(f"band must be (omega_start, omega_stop) [rad/s], got {describe(band)}")
    w0 = check_real("band[0]", band[0], lo=0.0)
    w1 = check_real("band[1]", band[1], lo=w0, lo_open=True, hi=np.pi * fs, hi_open=True)
    truth = setup.predict(model)
    sysm = truth.system
    j = check_int("actuator", actuator, lo=1, hi=sysm.n_in) - 1
    t = np.arange(n_t) / fs
    u = amp * np.asarray(
        pyExSi.sine_sweep(time=t, freq_start=w0 / (2 * np.pi), freq_stop=w1 / (2 * np.pi)),
        dtype=float,
    )
    omega = 2 * np.pi * np.fft.rfftfreq(n_t, 1.0 / fs)
    U = np.fft.rfft(u)
    Y = sysm.frf(omega)[:, j, :] * U[None, :]
    y = np.fft.irfft(Y, n=n_t, axis=1)
    dofs = truth.modes.dofs
    fch = truth.modes.references[j]
    rng = np.random.default_rng(check_int("seed", seed, lo=0))
    y_rms = np.sqrt(np.mean(y**2, axis=1, keepdims=True))
    y_std = np.maximum(noise * y_rms, floor * float(np.max(y_rms)))
    u_rms = float(np.sqrt(np.mean(u**2)))
    records = []
    for k in range(n_av):
        yk = y + y_std * rng.standard_normal(y.shape) if noise or floor else y
        uk = u + force_noise * u_rms * rng.standard_normal(n_t) if force_noise else u
        records.append(
            TimeRecords(
                np.vstack([uk, yk]),
                1.0 / fs,
                [fch, *dofs],
                source=f"virtual chirp {k + 1} on PZT{j + 1}",
            )
        )
    return VirtualTest(tuple(records), truth, setup, "chirp", (fch,))

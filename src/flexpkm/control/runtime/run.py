"""Run the real-time program, read its log, and judge the run.

:func:`run_program` runs a built program once (deterministic ``free`` mode, or on the
absolute-deadline schedule with ``sleep`` or ``busy`` waits); :func:`run_rt` is the whole
procedure of ``flexpkm rt``: build, deterministic open- and closed-loop runs compared with
the Python loop, the timed run, its latency statistics and deadline misses, and the
attenuation of each target band measured from the logged output against the one predicted
by the loop's exact frequency response.

Attenuation from a run: the disturbance is a periodic chirp (``period_s``); once the
transients have died out, the last period of the logged output is the periodic steady
state, whose DFT divided by the disturbance's gives the loop's frequency response exactly at
the excited bins.  The attenuation of a band is the ratio of the largest open-loop to the
largest closed-loop response over the excited bins in it, in dB; the prediction evaluates
:meth:`~flexpkm.control.runtime.LoopRealisation.frf` on the same bins.

References
----------
Thesis section 5.4.2 (4 kHz real-time loop, 3 V peak-to-peak chirp on actuator 1);
R. Pintelon, J. Schoukens, *System Identification: A Frequency Domain Approach*, 2nd ed.,
Wiley-IEEE 2012, section 2.4 (periodic excitation: no leakage in steady state).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._io import write_bytes
from flexpkm._validation import check_array, check_choice, check_int, check_positive, readonly
from flexpkm.control.closed_loop import chirp
from flexpkm.control.runtime.build import RTBuild, build_program
from flexpkm.control.runtime.loop import LoopRealisation, simulate
from flexpkm.errors import InputError

__all__ = [
    "MODES",
    "RTReport",
    "RTRun",
    "measured_attenuation",
    "periodic_chirp",
    "run_program",
    "run_rt",
]

#: Run modes of the program: no waiting, ``clock_nanosleep`` to each release, busy wait.
MODES = ("free", "sleep", "busy")
_MAGIC = 0x54525046
_HEAD = 7


@dataclass(frozen=True, eq=False)
class RTRun:
    """The log of one run of the program.

    Attributes
    ----------
    mode : {"free", "sleep", "busy"}
    closed : bool
    y, u : ndarray, shape (n_steps,)
        Plant output and controller output [V].
    latency_ns : ndarray of int64, shape (n_steps,)
        Wake-up latency: start of step k minus its release time [ns] (0 in ``free``).
    compute_ns : ndarray of int64, shape (n_steps,)
        Time of the controller + plant computation of step k [ns].
    sched_fifo, mlockall : bool
        Whether the program got ``SCHED_FIFO`` and locked its memory.
    period_ns : int
        Sample period [ns].
    """

    mode: str
    closed: bool
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    latency_ns: NDArray[np.int64]
    compute_ns: NDArray[np.int64]
    sched_fifo: bool
    mlockall: bool
    period_ns: int

    @property
    def steps(self) -> int:
        """Number of samples."""
        return int(self.y.size)

    @property
    def deadline_misses(self) -> int:
        """Steps that finished after their deadline (release + one period); 0 in ``free``."""
        if self.mode == "free":
            return 0
        return int(np.count_nonzero(self.latency_ns + self.compute_ns > self.period_ns))

    def latency_us(self) -> dict[str, float]:
        """Wake-up latency p50, p99 and max [us]."""
        lat = self.latency_ns.astype(float) / 1e3
        return {
            "p50": float(np.percentile(lat, 50)),
            "p99": float(np.percentile(lat, 99)),
            "max": float(np.max(lat)),
        }

    def compute_ns_per_step(self) -> float:
        """Median computation time of one step [ns]."""
        return float(np.median(self.compute_ns))


def _read_log(path: Path, mode: str, closed: bool) -> RTRun:
    raw = path.read_bytes()
    head = np.frombuffer(raw[: 8 * _HEAD], dtype=np.int64)
    if head.size != _HEAD or int(head[0]) != _MAGIC or int(head[1]) != 1:
        raise InputError(f"{path}: not a log of the flexpkm_rt program")
    n = int(head[2])
    body = raw[8 * _HEAD :]
    if len(body) != 32 * n:
        raise InputError(f"{path}: truncated log ({len(body)} bytes for {n} steps)")
    y = np.frombuffer(body, dtype=np.float64, count=n)
    u = np.frombuffer(body, dtype=np.float64, count=n, offset=8 * n)
    lat = np.frombuffer(body, dtype=np.int64, count=n, offset=16 * n)
    comp = np.frombuffer(body, dtype=np.int64, count=n, offset=24 * n)
    return RTRun(
        mode=mode,
        closed=closed,
        y=readonly(y.copy()),
        u=readonly(u.copy()),
        latency_ns=readonly(lat.copy()),
        compute_ns=readonly(comp.copy()),
        sched_fifo=bool(head[4]),
        mlockall=bool(head[5]),
        period_ns=int(head[6]),
    )


def run_program(
    build: RTBuild,
    d: ArrayLike,
    *,
    mode: str = "sleep",
    closed: bool = True,
    fifo_priority: int = 80,
    lock_memory: bool = True,
    timeout_s: float | None = None,
) -> RTRun:
    """Run the built program once on the disturbance ``d``.

    Parameters
    ----------
    build : RTBuild
        From :func:`~flexpkm.control.runtime.build_program`.
    d : array_like, shape (n_steps,)
        Disturbance at the actuator, one sample per period [V].
    mode : {"free", "sleep", "busy"}
        ``free``: no waiting (deterministic, as fast as the machine runs);
        ``sleep``: ``clock_nanosleep`` to each absolute release time; ``busy``: spin.
    closed : bool
        Closed loop (False: the controller is not called).
    fifo_priority : int
        ``SCHED_FIFO`` priority to ask for (0: do not ask).
    lock_memory : bool
        Ask for ``mlockall``.
    timeout_s : float, optional
        Kill the program after this long (default: 10 s plus twice the run's duration).

    Raises
    ------
    InputError
        Program failed, or its log is unreadable.
    """
    if not isinstance(build, RTBuild) or build.program is None:
        raise InputError("build must be an RTBuild with a program (build_program)")
    check_choice("mode", mode, MODES)
    prio = check_int("fifo_priority", fifo_priority, lo=0, hi=99)
    dist = check_array("d", d, ndim=1)
    if dist.size == 0:
        raise InputError("d must hold at least one sample")
    directory = build.directory
    inp = write_bytes(
        directory / "disturbance.bin",
        np.int64(dist.size).tobytes() + np.ascontiguousarray(dist, dtype=np.float64).tobytes(),
    )
    out = directory / f"log_{mode}_{'closed' if closed else 'open'}.bin"
    if out.exists():
        out.unlink()
    with tempfile.NamedTemporaryFile(dir=directory, suffix=".bin", delete=False) as fh:
        tmp = Path(fh.name)
    # The program releases one sample per period 1/fs (mode "free" runs faster): twice the
    # run's real duration plus a start-up allowance bounds any healthy run.
    limit = (
        10.0 + 2.0 * dist.size / build.fs_hz
        if timeout_s is None
        else check_positive("timeout_s", timeout_s)
    )
    cmd = [
        str(build.program),
        str(inp),
        str(tmp),
        mode,
        "1" if closed else "0",
        str(prio),
        "1" if lock_memory else "0",
    ]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=limit)
        if proc.returncode != 0:
            raise InputError(
                f"the real-time program failed (exit {proc.returncode}): "
                + " ".join(proc.stderr.split())[:300]
            )
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return _read_log(out, mode, closed)


def periodic_chirp(
    fs_hz: float,
    n_steps: int,
    *,
    f0_hz: float = 0.0,
    f1_hz: float = 1000.0,
    amplitude: float = 1.5,
    period_s: float = 0.25,
) -> NDArray[np.float64]:
    """A linear chirp ``f0_hz -> f1_hz`` of ``period_s``, repeated to ``n_steps`` samples.

    The thesis disturbance is a 3 V peak-to-peak chirp, 0-1000 Hz (``amplitude = 1.5`` V)
    [T]; repeating it makes the excitation periodic, so that the steady-state response
    gives the frequency response without leakage.

    References
    ----------
    Thesis section 5.4.2; Pintelon & Schoukens (2012) section 2.4.
    """
    fs = check_positive("fs_hz", fs_hz)
    n = check_int("n_steps", n_steps, lo=1)
    per = check_int("period samples", round(check_positive("period_s", period_s) * fs), lo=2)
    if not 0.0 <= f0_hz < f1_hz <= fs / 2:
        raise InputError(
            f"the chirp band must satisfy 0 <= f0 < f1 <= fs/2 = {fs / 2:g} Hz, got "
            f"{f0_hz:g}..{f1_hz:g}"
        )
    t = np.arange(per) / fs
    one = chirp(np.append(t, per / fs), f0_hz=f0_hz, f1_hz=f1_hz, amplitude=amplitude)[:-1]
    reps = -(-n // per)
    return readonly(np.tile(one, reps)[:n].copy())


def measured_attenuation(
    loop: LoopRealisation,
    d: ArrayLike,
    y_open: ArrayLike,
    y_closed: ArrayLike,
    period_steps: int,
    bands_hz: Mapping[str, tuple[float, float]],
) -> dict[str, dict[str, Any]]:
    """Attenuation of each band from a periodic run, and the loop's prediction [dB].

    Parameters
    ----------
    loop : LoopRealisation
    d, y_open, y_closed : array_like, shape (n_steps,)
        Disturbance and the open- and closed-loop outputs of the same run length.
    period_steps : int
        Period of the disturbance [samples]; the last period is analysed.
    bands_hz : mapping of name to (lo, hi)
        Bands [Hz] (e.g. around a target mode).

    Returns
    -------
    dict
        Per band: ``measured`` and ``predicted`` attenuation [dB] (None when the
        disturbance does not excite the band), the ``bins`` used, and the
        ``steady_state_residual`` (largest relative change of the output between the last
        two periods: the part of the transient left).

    References
    ----------
    Pintelon & Schoukens (2012) section 2.4.
    """
    dd = check_array("d", d, ndim=1)
    yo = check_array("y_open", y_open, shape=dd.shape)
    yc = check_array("y_closed", y_closed, shape=dd.shape)
    p = check_int("period_steps", period_steps, lo=2, hi=dd.size)
    seg = slice(dd.size - p, dd.size)
    fd = np.fft.rfft(dd[seg])
    fo, fc = np.fft.rfft(yo[seg]), np.fft.rfft(yc[seg])
    freq = np.fft.rfftfreq(p, 1.0 / loop.fs_hz)
    excited = np.abs(fd) > 1e-3 * np.max(np.abs(fd))
    residual = 0.0
    if dd.size >= 2 * p:
        prev = slice(dd.size - 2 * p, dd.size - p)
        for y in (yo, yc):
            scale = max(float(np.max(np.abs(y[seg]))), 1e-300)
            residual = max(residual, float(np.max(np.abs(y[seg] - y[prev]))) / scale)
    else:
        residual = float("nan")
    out: dict[str, dict[str, Any]] = {}
    for name, (lo, hi) in bands_hz.items():
        sel = excited & (freq >= lo) & (freq <= hi)
        if not np.any(sel):
            out[name] = {
                "measured": None,
                "predicted": None,
                "band_hz": [float(lo), float(hi)],
                "bins": 0,
                "note": "the disturbance does not excite this band",
            }
            continue
        h_o, h_c = fo[sel] / fd[sel], fc[sel] / fd[sel]
        w = 2 * np.pi * freq[sel]
        p_o, p_c = loop.frf(w, closed=False), loop.frf(w, closed=True)
        out[name] = {
            "measured": float(20 * np.log10(np.max(np.abs(h_o)) / np.max(np.abs(h_c)))),
            "predicted": float(20 * np.log10(np.max(np.abs(p_o)) / np.max(np.abs(p_c)))),
            "band_hz": [float(lo), float(hi)],
            "bins": int(np.count_nonzero(sel)),
        }
    for rec in out.values():
        rec["steady_state_residual"] = residual
    return out


@dataclass(frozen=True, eq=False)
class RTReport:
    """Everything ``flexpkm rt`` measured.

    Attributes
    ----------
    loop : LoopRealisation
    disturbance : ndarray, shape (n_steps,)
        [V].
    deterministic : RTRun
        Closed loop, ``free`` mode (no waiting).
    open_loop : RTRun
        Open loop, ``free`` mode (the reference of the attenuation).
    timed : RTRun or None
        Closed loop on the real-time schedule (None when not run).
    python_y : ndarray, shape (n_steps,)
        The Python loop's output (:func:`~flexpkm.control.runtime.simulate`).
    max_abs_diff_vs_python : float
        ``max |y_C - y_Python|`` over the closed and open deterministic runs [V].
    timed_diff : float
        ``max |y_timed - y_deterministic|`` [V] (timing does not touch the arithmetic: 0).
    attenuation : dict
        :func:`measured_attenuation` of the timed run (or the deterministic one).
    period_steps : int
        Disturbance period [samples].
    build : RTBuild
    warnings : tuple of str
        Said from the run's own measurements: missed deadlines, no real-time scheduling.
    """

    loop: LoopRealisation
    disturbance: NDArray[np.float64]
    deterministic: RTRun
    open_loop: RTRun
    timed: RTRun | None
    python_y: NDArray[np.float64]
    max_abs_diff_vs_python: float
    timed_diff: float
    attenuation: dict[str, dict[str, Any]]
    period_steps: int
    build: RTBuild
    warnings: tuple[str, ...] = field(default=())

    @property
    def realtime_ok(self) -> bool | None:
        """True if the timed run met every deadline (None if there was none)."""
        return None if self.timed is None else self.timed.deadline_misses == 0

    def to_dict(self) -> dict[str, Any]:
        """The ``--json`` record of issue 13 item 5 (plus context)."""
        run = self.timed if self.timed is not None else self.deterministic
        return {
            "fs_hz": self.loop.fs_hz,
            "steps": run.steps,
            "mode": run.mode,
            "deadline_misses": run.deadline_misses,
            "latency_us": run.latency_us() if self.timed is not None else None,
            "compute_ns_per_step": run.compute_ns_per_step(),
            "compute_ns_per_step_free": self.deterministic.compute_ns_per_step(),
            "budget_ns": run.period_ns,
            "max_abs_diff_vs_python": self.max_abs_diff_vs_python,
            "timed_vs_deterministic_max_diff": self.timed_diff,
            "attenuation_db": {
                name: {k: v for k, v in rec.items() if k in ("measured", "predicted", "band_hz")}
                for name, rec in self.attenuation.items()
            },
            "steady_state_residual": next(
                (rec["steady_state_residual"] for rec in self.attenuation.values()), None
            ),
            "sched_fifo": run.sched_fifo,
            "mlockall": run.mlockall,
            "realtime_ok": self.realtime_ok,
            "closed_loop_output": {
                "max_abs_y_v": float(np.max(np.abs(run.y))),
                "max_abs_y_open_v": float(np.max(np.abs(self.open_loop.y))),
                "max_abs_u_v": float(np.max(np.abs(run.u))),
            },
            "loop": self.loop.to_dict(),
            "compiler": self.build.compiler,
            "c_flags": list(self.build.flags),
            "warnings": list(self.warnings),
        }

    def plot(self, fig: Any = None) -> Any:
        """Latency histogram and the closed- vs open-loop output of the run."""
        from flexpkm.plotting.pkm_link import plot_rt

        return plot_rt(self, fig)


def _judge(run: RTRun) -> list[str]:
    out = []
    lat = run.latency_us()
    period_us = run.period_ns / 1e3
    if run.deadline_misses:
        out.append(
            f"this machine did not keep real time: {run.deadline_misses} of {run.steps} "
            f"deadlines missed (wake-up latency p99 {lat['p99']:.0f} us, max {lat['max']:.0f} us "
            f"for a {period_us:.0f} us period)"
        )
    elif lat["max"] > 0.5 * period_us:
        out.append(
            f"every deadline was met, but the worst wake-up latency ({lat['max']:.0f} us) is "
            f"over half the {period_us:.0f} us period: little margin on this machine"
        )
    if not run.sched_fifo:
        out.append(
            "SCHED_FIFO was not permitted (no CAP_SYS_NICE or rtprio limit): the loop ran "
            "under the normal time-sharing scheduler"
        )
    if not run.mlockall:
        out.append("mlockall was not permitted: the program's pages could be swapped")
    return out


def run_rt(
    loop: LoopRealisation,
    *,
    duration_s: float = 2.0,
    mode: str = "sleep",
    chirp_hz: tuple[float, float] | None = None,
    amplitude: float = 1.5,
    period_s: float = 0.25,
    bands_hz: Mapping[str, tuple[float, float]] | None = None,
    fifo_priority: int = 80,
    lock_memory: bool = True,
    timed: bool = True,
    directory: str | os.PathLike[str] | None = None,
    cc: str | None = None,
) -> RTReport:
    """Build and run the loop's real-time program and judge the run.

    Parameters
    ----------
    loop : LoopRealisation
        From :func:`~flexpkm.control.runtime.sampled_loop`.
    duration_s : float
        Length of each run [s].
    mode : {"sleep", "busy"}
        Wait of the timed run.
    chirp_hz : (f0, f1), optional
        Band of the periodic chirp disturbance [Hz]; default ``(0, 0.475 fs)``.  The
        thesis's was 0-1000 Hz [T], below its bending set.
    amplitude : float
        Chirp amplitude [V] (thesis: 3 V peak-to-peak, 1.5 V).
    period_s : float
        Chirp period [s]; the last period of a run is analysed.
    bands_hz : mapping of name to (lo, hi), optional
        Bands whose attenuation is measured [Hz].
    fifo_priority, lock_memory : int, bool
        Real-time scheduling and memory locking to ask for (see :func:`run_program`).
    timed : bool
        Run the timed (real-time) run; False: the deterministic runs only.
    directory : path, optional
        Build directory (default: a temporary one, removed afterwards).
    cc : str, optional
        C compiler (default ``$CC`` or ``cc``).

    Raises
    ------
    DependencyMissingError
        No C compiler.
    InputError
        Bad durations or bands, a failed build or run.

    References
    ----------
    Thesis section 5.4.2.
    """
    if not isinstance(loop, LoopRealisation):
        raise InputError(f"loop must be a LoopRealisation, got {type(loop).__name__}")
    check_choice("mode", mode, ("sleep", "busy"))
    dur = check_positive("duration_s", duration_s)
    n = round(dur * loop.fs_hz)
    per = round(check_positive("period_s", period_s) * loop.fs_hz)
    if n < 2 * per:
        raise InputError(
            f"duration_s must hold at least two chirp periods ({2 * period_s:g} s), got {dur:g}"
        )
    f0, f1 = (0.0, 0.475 * loop.fs_hz) if chirp_hz is None else chirp_hz
    d = periodic_chirp(loop.fs_hz, n, f0_hz=f0, f1_hz=f1, amplitude=amplitude, period_s=period_s)
    bands = dict(bands_hz or {})
    if directory is None:
        with tempfile.TemporaryDirectory(prefix="flexpkm_rt_") as tmp:
            return _session(loop, d, per, bands, mode, fifo_priority, lock_memory, timed, tmp, cc)
    return _session(loop, d, per, bands, mode, fifo_priority, lock_memory, timed, directory, cc)


def _session(
    loop: LoopRealisation,
    d: NDArray[np.float64],
    per: int,
    bands: dict[str, tuple[float, float]],
    mode: str,
    fifo_priority: int,
    lock_memory: bool,
    timed: bool,
    directory: str | os.PathLike[str],
    cc: str | None,
) -> RTReport:
    build = build_program(loop, directory, cc=cc)
    det = run_program(build, d, mode="free", closed=True, fifo_priority=0, lock_memory=False)
    ol = run_program(build, d, mode="free", closed=False, fifo_priority=0, lock_memory=False)
    py_c, _ = simulate(loop, d, closed=True)
    py_o, _ = simulate(loop, d, closed=False)
    diff = float(max(np.max(np.abs(det.y - py_c)), np.max(np.abs(ol.y - py_o))))
    run = None
    timed_diff = 0.0
    warnings: list[str] = []
    if timed:
        run = run_program(
            build, d, mode=mode, closed=True, fifo_priority=fifo_priority, lock_memory=lock_memory
        )
        timed_diff = float(np.max(np.abs(run.y - det.y)))
        warnings.extend(_judge(run))
    ref = run if run is not None else det
    att = measured_attenuation(loop, d, ol.y, ref.y, per, bands)
    res = next((rec["steady_state_residual"] for rec in att.values()), 0.0)
    if res is not None and np.isfinite(res) and res > 1e-6:
        warnings.append(
            f"the transient has not died out in the last chirp period (relative change "
            f"{res:.1e}): the measured attenuation is not the steady-state one; run longer"
        )
    return RTReport(
        loop=loop,
        disturbance=d,
        deterministic=det,
        open_loop=ol,
        timed=run,
        python_y=py_c,
        max_abs_diff_vs_python=diff,
        timed_diff=timed_diff,
        attenuation=att,
        period_steps=per,
        build=build,
        warnings=tuple(warnings),
    )

"""The real-time runtime: C build, deterministic equality with Python, attenuation, errors."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from flexpkm.control import IRCController, discrete_loop, discretise, table51_family
from flexpkm.control.runtime import (
    C_FLAGS,
    build_library,
    build_program,
    find_compiler,
    measured_attenuation,
    periodic_chirp,
    run_program,
    run_rt,
    sampled_loop,
    simulate,
)
from flexpkm.errors import DependencyMissingError, InputError
from flexpkm.systems import ModalFamily

HAVE_CC = shutil.which("cc") is not None
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no system C compiler")

#: A modified IRC on Table 5.1 [T] with the (k, p, delta) of shared/parameters.md [D]
#: (delta = -0.15 -> k ~ 1290, p ~ 193 rad/s) and K = 0.5.
TABLE51 = table51_family()
CTRL = IRCController("modified-irc", k=1290.0, p=193.0, delta=-0.15, shift_gain=0.5)


@pytest.fixture(scope="module")
def loop() -> object:
    return sampled_loop(discretise(CTRL, 4000.0, "tustin"), TABLE51, 0)


def _discrete_loop_output(dl: object, d: np.ndarray) -> np.ndarray:
    """Independent: iterate control.discrete_loop's closed-loop state space."""
    x = np.zeros(dl.A.shape[0])
    y = np.empty(d.size)
    for k, dk in enumerate(d):
        y[k] = (dl.C @ x)[0]
        x = dl.A @ x + dl.B[:, 0] * dk
    return y


def test_python_loop_equals_control_discrete_loop(loop: object) -> None:
    """The runtime's loop (control.sampled's partial-fraction ZOH in real modal form, SOS
    controller) is control's independent ``discrete_loop`` (cont2discrete of the modal
    state space, tf2ss controller): outputs and FRF to 1e-9."""
    d = periodic_chirp(4000.0, 4000, f1_hz=1900.0, period_s=0.25)
    y, _ = simulate(loop, d)
    dl = discrete_loop(loop.controller, TABLE51, 0)
    assert np.max(np.abs(y - _discrete_loop_output(dl, d))) < 1e-9
    w = 2 * np.pi * np.linspace(10.0, 1990.0, 300)
    np.testing.assert_allclose(loop.frf(w), dl.frf(w), rtol=1e-9)


#: Table 5.1 with a static-correction feed-through D = 2e-3 V/V [E] on both plants.
TABLE51_D = ModalFamily(
    TABLE51.omega, TABLE51.residues, TABLE51.zeta, feedthrough=[2e-3, 2e-3], name="with D"
)


@pytest.mark.parametrize("aa", [2500.0, None])
def test_feedthrough_loop_equals_discrete_loop_and_the_sampled_frf(aa: float | None) -> None:
    """A plant with a feed-through D (the static correction): the runtime loop's output
    equals the independent ``discrete_loop``'s (which filters D through the Bessel
    state space), and its open-loop FRF is control.sampled's P_y exactly."""
    from flexpkm.control.sampled import SampledLoop as Cfg
    from flexpkm.control.sampled import sample_plants

    dctrl = discretise(CTRL, 4000.0, "tustin")
    lp = sampled_loop(dctrl, TABLE51_D, 1, aa_cutoff_hz=aa)
    assert lp.Dy == 2e-3 and lp.Dm == (0.0 if aa else 2e-3)
    d = periodic_chirp(4000.0, 3000, f1_hz=1900.0, period_s=0.25)
    y, _ = simulate(lp, d)
    dl = discrete_loop(dctrl, TABLE51_D, 1, aa_cutoff_hz=aa)
    assert np.max(np.abs(y - _discrete_loop_output(dl, d) - dl.D * d)) < 1e-9
    w = 2 * np.pi * np.linspace(10.0, 1990.0, 200)
    sp = sample_plants(TABLE51_D, Cfg(aa_cutoff_hz=aa))
    np.testing.assert_allclose(lp.frf(w, closed=False), sp.frf(w, [1])[1][0], rtol=1e-10)


def test_sampled_loop_bad_input() -> None:
    dctrl = discretise(CTRL, 4000.0, "tustin")
    # a mode at exactly the Nyquist frequency (damped): pathological sampling
    w = 2 * np.pi * 2000.0 / np.sqrt(1 - 0.01**2)
    fam = ModalFamily([[200.0, w]], [[1e3, 1e5]], [0.01, 0.01])
    with pytest.raises(InputError, match="pathological sampling"):
        sampled_loop(dctrl, fam, 0)
    with pytest.raises(InputError, match="controller must be a DiscreteController"):
        sampled_loop(CTRL, TABLE51)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="i must be <= 1"):
        sampled_loop(dctrl, TABLE51, 2)


def test_missing_compiler_is_one_clear_error(tmp_path: Path, loop: object) -> None:
    with pytest.raises(DependencyMissingError, match="no C compiler"):
        find_compiler("no-such-compiler-flexpkm")
    with pytest.raises(DependencyMissingError, match="install gcc or clang"):
        build_program(loop, tmp_path, cc="no-such-compiler-flexpkm")


@needs_cc
def test_c_sources_compile_strict_and_the_library_calls_nothing(
    tmp_path: Path, loop: object
) -> None:
    """-std=c99 -Wall -Wextra -Werror; the controller + plant object references no library
    or operating-system symbol (nm -u is empty): it links on a bare target."""
    assert {"-std=c99", "-Wall", "-Wextra", "-Werror"} <= set(C_FLAGS)
    prog = build_program(loop, tmp_path / "prog")
    assert prog.program is not None and prog.program.exists()
    lib = build_library(loop, tmp_path / "lib")
    obj = lib.directory / "flexpkm_rt.o"
    assert obj.exists()
    nm = shutil.which("nm")
    if nm is not None:
        undefined = subprocess.run([nm, "-u", str(obj)], capture_output=True, text=True, check=True)
        assert undefined.stdout.strip() == ""
    # the host program is the only part with OS calls
    main = (lib.directory / "flexpkm_rt_main.c").read_text()
    core = (lib.directory / "flexpkm_rt.c").read_text()
    assert "clock_nanosleep" in main and "#include <" not in core


@needs_cc
def test_deterministic_c_run_equals_the_python_loop(tmp_path: Path, loop: object) -> None:
    """Deterministic mode (no sleeping): the C program's output is the Python loop's and
    control.discrete_loop's to 1e-9, open and closed loop."""
    build = build_program(loop, tmp_path)
    d = periodic_chirp(4000.0, 6000, f1_hz=1900.0, period_s=0.25)
    for closed in (True, False):
        run = run_program(build, d, mode="free", closed=closed, fifo_priority=0)
        y, u = simulate(loop, d, closed=closed)
        assert run.steps == d.size and run.deadline_misses == 0
        assert np.max(np.abs(run.y - y)) < 1e-9
        assert np.max(np.abs(run.u - u)) < 1e-9
    dl = discrete_loop(loop.controller, TABLE51, 0)
    closed_run = run_program(build, d, mode="free", closed=True, fifo_priority=0)
    assert np.max(np.abs(closed_run.y - _discrete_loop_output(dl, d))) < 1e-9


@needs_cc
def test_attenuation_measured_from_the_run_equals_the_prediction(tmp_path: Path) -> None:
    """A periodic chirp in steady state: the DFT of the logged output over one period is the
    loop's frequency response at the excited bins, so the measured attenuation of a band
    is the one LoopRealisation.frf predicts.  The Table 5.1 1x plant with 5 % damping, so that
    its slowest transient (tau = 1/(zeta w1) = 0.09 s) dies within the run."""
    damped = ModalFamily(TABLE51.omega[:1], TABLE51.residues[:1], 0.05)
    lp = sampled_loop(discretise(CTRL, 4000.0, "tustin"), damped, 0)
    rep = run_rt(
        lp,
        duration_s=3.0,
        period_s=0.25,
        bands_hz={"mode1": (25.0, 45.0), "mode2": (250.0, 320.0)},
        timed=False,
        directory=tmp_path,
    )
    for name in ("mode1", "mode2"):
        rec = rep.attenuation[name]
        assert rec["bins"] >= 5
        assert rec["measured"] == pytest.approx(rec["predicted"], abs=1e-6)
    assert rep.attenuation["mode1"]["steady_state_residual"] < 1e-8
    assert rep.max_abs_diff_vs_python < 1e-9
    out = rep.to_dict()
    assert out["latency_us"] is None and out["realtime_ok"] is None


@needs_cc
def test_timed_run_reports_its_own_timing(tmp_path: Path, loop: object) -> None:
    """The timed run computes exactly what the free run does; its statistics are reported
    (not asserted: a shared machine cannot promise real time) with the issue's keys."""
    rep = run_rt(loop, duration_s=0.5, period_s=0.1, directory=tmp_path, fifo_priority=0)
    d = rep.to_dict()
    assert {
        "fs_hz",
        "steps",
        "deadline_misses",
        "latency_us",
        "compute_ns_per_step",
        "max_abs_diff_vs_python",
        "attenuation_db",
    } <= set(d)
    assert set(d["latency_us"]) == {"p50", "p99", "max"}
    assert d["steps"] == 2000 and d["timed_vs_deterministic_max_diff"] == 0.0
    assert rep.timed is not None and rep.timed.compute_ns.min() > 0
    assert (d["deadline_misses"] > 0) == any("did not keep real time" in w for w in d["warnings"])
    assert not rep.timed.sched_fifo  # not asked for
    assert rep.plot() is not None


def test_a_band_the_disturbance_does_not_excite_has_no_attenuation(loop: object) -> None:
    n, per = 2000, 400
    d = np.sin(2 * np.pi * 100.0 * np.arange(n) / 4000.0)  # one bin: 100 Hz
    y_o, _ = simulate(loop, d, closed=False)
    y_c, _ = simulate(loop, d)
    att = measured_attenuation(loop, d, y_o, y_c, per, {"at": (90.0, 110.0), "off": (500, 600)})
    assert att["off"]["measured"] is None and att["off"]["bins"] == 0
    assert att["at"]["bins"] == 1


def test_run_bad_input(tmp_path: Path, loop: object) -> None:
    with pytest.raises(InputError, match="duration_s must hold at least two chirp periods"):
        run_rt(loop, duration_s=0.1, period_s=0.25, directory=tmp_path)
    with pytest.raises(InputError, match="mode must be one of"):
        run_rt(loop, mode="fast", directory=tmp_path)
    with pytest.raises(InputError, match="chirp band"):
        periodic_chirp(4000.0, 100, f0_hz=0.0, f1_hz=3000.0)
    with pytest.raises(InputError, match="y_open"):
        measured_attenuation(loop, np.ones(10), np.ones(9), np.ones(10), 5, {})

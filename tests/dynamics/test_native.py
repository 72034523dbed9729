"""The compiled kernel: the same numbers as the numpy reference, built at first use, and the
fallback without a compiler.

Reference: the numpy implementation (``PKMDynamics._geometry``/``_inertia``/``_closure``,
``Reduced.evaluate``), itself checked against Lagrange's equations (test_pkm.py), the DAE
and energy conservation (test_simulate.py).  Agreement is to rounding (1e-12 relative).
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from flexpkm.dynamics import (
    ActuatorForces,
    ActuatorTrajectory,
    IntegrationOptions,
    ToolForce,
    ToolImpulse,
    pkm_dynamics,
    simulate,
)
from flexpkm.dynamics._reduced import Reduced
from flexpkm.errors import InputError
from flexpkm.models import load_model

HAS_CC = shutil.which(shlex.split(os.environ.get("CC") or "cc")[0]) is not None
needs_cc = pytest.mark.skipif(not HAS_CC, reason="no C compiler on PATH")


@pytest.fixture(scope="module")
def mmt():  # type: ignore[no-untyped-def]
    return load_model("mmt", kind="pkm")


def _setups(mmt):  # type: ignore[no-untyped-def]
    rich = pkm_dynamics(
        mmt,
        "Offset",
        out_of_plane=[("fixed-mass", 1), ("fixed-free", 2)],
        in_plane=[("pinned-mass", 1), ("pinned-pinned", 2)],
        zeta=0.01,
        actuator_damping=3.0,
        revolute_damping=0.2,
    )
    qa = np.array(rich.q0()[rich.index_actuated])
    traj = ActuatorTrajectory(
        [0.0, 0.01, 0.02], qa[:, None] + np.outer([0.01, 0.002, 0, 0, 0, -0.001], [0, 1, 0.5])
    )
    ragged = pkm_dynamics(
        mmt,
        out_of_plane=[[("fixed-mass", 1)], [("fixed-mass", 1), ("fixed-mass", 2)], []],
        in_plane=[("pinned-pinned", 1)],
        mass_ratio=2 / 3,
    )
    proto = pkm_dynamics(load_model("prototype3", kind="pkm"), "BB", gravity=True)
    forces = ActuatorForces([0.0, 1.0], np.ones((6, 2)))
    return {
        "locked": (rich, "locked", {}),
        "free + forces": (
            rich,
            "free",
            {"actuator_forces": forces, "tool_force": ToolForce.step([1.0, 2.0, 3.0])},
        ),
        "prescribed": (rich, "prescribed", {"trajectory": traj}),
        "ragged links": (ragged, "free", {}),
        "prototype3": (proto, "locked", {"tool_force": ToolForce.step([0.0, 0.0, 5.0])}),
    }


@needs_cc
@pytest.mark.parametrize(
    "name", ["locked", "free + forces", "prescribed", "ragged links", "prototype3"]
)
def test_compiled_evaluation_equals_numpy(mmt, name: str) -> None:  # type: ignore[no-untyped-def]
    dyn, actuators, kw = _setups(mmt)[name]
    ref = Reduced(dyn, actuators=actuators, kernel="numpy", **kw)
    fast = Reduced(dyn, actuators=actuators, kernel="compiled", **kw)
    assert fast.compiled and not ref.compiled
    rng = np.random.default_rng(5)
    z0 = ref.q_ref[ref.zi[ref.free]]
    n_joint = ref.n_free - dyn.n_elastic
    for _ in range(4):  # consecutive calls: the warm start and tangent predictor too
        zf = z0 + np.concatenate(
            (1e-3 * rng.standard_normal(n_joint), 1e-5 * rng.standard_normal(dyn.n_elastic))
        )
        zfd = rng.standard_normal(ref.n_free)
        for accel in (True, False):
            a = ref.evaluate(0.004, zf, zfd, accel=accel)
            b = fast.evaluate(0.004, zf, zfd, accel=accel)
            pairs = {"q": (a.q, b.q), "qd": (a.qd, b.qd), "G": (a.G, b.G)}
            pairs["accel"] = (a.accel, b.accel)
            for f in ("M", "h", "Q", "phi_q", "gamma", "tcp", "energy"):
                pairs[f] = (getattr(a.terms, f), getattr(b.terms, f))
            for f, (x, y) in pairs.items():
                scale = max(float(np.max(np.abs(x), initial=0.0)), 1e-300)
                assert np.abs(np.asarray(x) - y).max(initial=0.0) <= 1e-12 * scale, f
            # the closures hold in both (the residual itself is rounding: no ratio)
            assert np.abs(b.terms.phi).max() < 1e-13
    assert fast.n_eval == ref.n_eval == 8


@needs_cc
def test_simulations_agree(mmt) -> None:  # type: ignore[no-untyped-def]
    for name in ("locked", "prescribed", "free + forces"):
        dyn, _, kw = _setups(mmt)[name]
        kw = {k: v for k, v in kw.items() if k != "tool_force"}
        runs = [
            simulate(
                dyn,
                t_end=0.005,
                dt=5e-4,
                impulse=ToolImpulse([1e-3, 5e-4, 0.0]),
                options=IntegrationOptions(kernel=k),
                **kw,
            )
            for k in ("numpy", "compiled")
        ]
        a, b = runs
        assert a.n_evaluations == b.n_evaluations  # the same steps
        np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-12 * np.abs(a.q).max())
        np.testing.assert_allclose(
            b.tcp_elastic, a.tcp_elastic, atol=1e-9 * np.abs(a.tcp_elastic).max()
        )
        np.testing.assert_allclose(b.energy, a.energy, atol=1e-9 * np.abs(a.energy).max())
        if a.actuator_forces is not None:
            assert b.actuator_forces is not None
            np.testing.assert_allclose(b.actuator_forces, a.actuator_forces, rtol=1e-9)


def test_kernel_option_is_checked() -> None:
    with pytest.raises(InputError, match="kernel must be one of"):
        IntegrationOptions(kernel="fortran")


def _python(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    src = str(Path(__file__).parents[2] / "src")
    full = {**os.environ, **env, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=full,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


PROBE = """
    from flexpkm.dynamics import pkm_dynamics
    from flexpkm.dynamics._reduced import Reduced
    from flexpkm.errors import DependencyMissingError
    from flexpkm.models import load_model
    dyn = pkm_dynamics(load_model("mmt", kind="pkm"), out_of_plane=[], in_plane=[])
    print("auto", Reduced(dyn, actuators="locked", kernel="auto").compiled)
    try:
        Reduced(dyn, actuators="locked", kernel="compiled")
        print("compiled ok")
    except DependencyMissingError as exc:
        print("missing", exc)
"""


@needs_cc
@pytest.mark.slow
def test_builds_into_an_empty_cache(tmp_path: Path) -> None:
    # a clean machine: nothing cached, the compiler builds the kernel at first use
    res = _python(PROBE, {"FLEXPKM_CACHE_DIR": str(tmp_path), "FLEXPKM_KERNEL": ""})
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == ["auto True", "compiled ok"]
    assert len(list(tmp_path.glob("pkm_kernel_*.so"))) == 1
    assert not list(tmp_path.glob(".*"))  # no temporary left behind


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env", "why"),
    [
        ({"CC": "/nonexistent/cc", "FLEXPKM_KERNEL": ""}, "no C compiler: '/nonexistent/cc'"),
        ({"FLEXPKM_KERNEL": "numpy"}, "FLEXPKM_KERNEL=numpy is set"),
    ],
)
def test_falls_back_to_numpy(tmp_path: Path, env: dict[str, str], why: str) -> None:
    res = _python(PROBE, {"FLEXPKM_CACHE_DIR": str(tmp_path), **env})
    assert res.returncode == 0, res.stderr
    out = res.stdout.splitlines()
    assert out[0] == "auto False"
    assert out[1].startswith("missing kernel='compiled' is unavailable (" + why)
    assert "install a C compiler (cc) or use kernel='numpy'" in out[1]

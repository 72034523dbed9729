"""Prototype III in one configuration: build + 20 modes + 3x3 tool-tip FRF at 1000 frequencies.

flexpkm's pipeline — kinematics (forward kinematics of the Table 3.2 joint values), frame
build, sparse assembly, Sturm-checked modal analysis (20 modes) and the vectorised modal
FRF (eq. 3.2) — against a dense baseline on the same model: the same build and assembly,
``scipy.linalg.eigh`` of the full dense (K, M) pencil (no Sturm check) and the same modal
superposition.  Goal (issue 3):
the whole flexpkm pipeline in < 100 ms; the ratio to the dense eigen-solution is printed.
The assembly alone is timed too (a sweep rebuilds the same topology per configuration).

Peer check (issue 12), when the optional ``[bench]`` extra (OpenSeesPy; never a flexpkm
dependency, non-commercial licence) is installed: space frames of 288-6048 dof built
identically in both (Euler-Bernoulli tubes, a point mass with rotary inertia at every
node, clamped feet), each rebuilt for a sequence of configurations of the same topology
(the nodes moved) as a sweep does, then 20 modes: OpenSeesPy rebuilds its model (nodes,
masses, fixities, elements) and runs ``eigen`` (ARPACK on its banded solver); flexpkm
builds the ``Frame`` at the new nodes from the members, masses and supports of the
topology (made once: they do not change with the configuration), assembles it and runs the
Sturm-checked ``modal_analysis``.  The frequencies agree to ~1e-9 (flexpkm's
members need a density > 0: 1e-6 kg/m^3 adds ~1e-10 of the nodal masses).  Goal >= 2x.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _timing import best_time, report

from flexpkm.analysis.dynamic_stiffness import frf_modal
from flexpkm.analysis.modal import modal_analysis
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import load_model

N_MODES, N_FREQ, CONFIG = 20, 1000, "BB"


def _single_thread_blas() -> int:
    """Limit numpy's and scipy's OpenBLAS to one thread; return how many libraries were set.

    On a small shared machine, multi-threaded BLAS on 200x200 problems oversubscribes the
    cores and is several times slower than one thread; both routes below run with the same
    setting, so the ratio stays fair.
    """
    import ctypes
    import glob
    import os

    import scipy

    done = 0
    for pkg in (np, scipy):
        libdir = os.path.join(os.path.dirname(pkg.__file__), "..", f"{pkg.__name__}.libs")
        for path in glob.glob(os.path.join(libdir, "*openblas*")):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for name in (
                "scipy_openblas_set_num_threads64_",
                "scipy_openblas_set_num_threads",
                "openblas_set_num_threads64_",
                "openblas_set_num_threads",
            ):
                if hasattr(lib, name):
                    getattr(lib, name)(1)
                    done += 1
                    break
    return done


# ---- OpenSeesPy peer -------------------------------------------------------------------

#: Space frames (bays in x, bays in y, storeys): 288, 1500, 3240 and 6048 free dof.
OPENSEES_FRAMES = ((1, 3, 6), (4, 4, 10), (5, 5, 15), (5, 5, 28))
_E, _NU, _MASS, _ROT = 2.0e11, 0.3, 10.0, 0.1  # Pa, -, kg, kg m^2


def _space_frame(nx: int, ny: int, nz: int, shift: float) -> tuple[Any, list[Any], list[int]]:
    """Node coordinates (3, n), members (i, j) and clamped feet of a frame; ``shift``
    moves every node above the ground (another configuration of the same topology)."""
    ids = {}
    for k in range(nz + 1):
        for j in range(ny + 1):
            for i in range(nx + 1):
                ids[(i, j, k)] = len(ids)
    X = np.zeros((3, len(ids)))
    for (i, j, k), n in ids.items():
        X[:, n] = (i + shift * k * 0.01 * j, j + shift * k * 0.01 * i, k * (1.0 + 0.02 * shift))
    members = []
    for (i, j, k), n in ids.items():
        if k < nz:
            members.append((n, ids[(i, j, k + 1)]))
        if k > 0 and i < nx:
            members.append((n, ids[(i + 1, j, k)]))
        if k > 0 and j < ny:
            members.append((n, ids[(i, j + 1, k)]))
    feet = [n for (i, j, k), n in ids.items() if k == 0]
    return X, members, feet


def _flexpkm_parts(X: Any, members: list[Any], feet: list[int]) -> tuple[Any, ...]:
    """The parts of a frame that a configuration does not change (members, masses,
    supports, output): built once per topology, as a sweep of one machine does."""
    from flexpkm.fem import Element, Material, OutputPoint, PointMass, Support, circular_tube

    mat = Material(_E, 1e-6, _NU)
    sec = circular_tube(0.1, 0.08)
    els = tuple(Element((a, b), sec, mat, n_sub=1, theory="euler-bernoulli") for a, b in members)
    fixed = set(feet)
    pm = tuple(PointMass(n, _MASS, np.full(3, _ROT)) for n in range(X.shape[1]) if n not in fixed)
    return els, pm, tuple(Support(n) for n in feet), (OutputPoint("top", X.shape[1] - 1),)


def _flexpkm_modes(X: Any, parts: tuple[Any, ...]) -> Any:
    """One configuration: the frame at nodes ``X``, its assembly and 20 checked modes."""
    from flexpkm.fem import Frame

    els, pm, supports, outputs = parts
    frame = Frame(X, els, pm, supports=supports, outputs=outputs)
    return modal_analysis(assemble(frame), N_MODES)


def _opensees_modes(ops: Any, X: Any, members: list[Any], feet: list[int]) -> Any:
    from flexpkm.fem import circular_tube

    sec = circular_tube(0.1, 0.08)
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    fixed = set(feet)
    for n in range(X.shape[1]):
        ops.node(n + 1, *X[:, n])
        if n in fixed:
            ops.fix(n + 1, 1, 1, 1, 1, 1, 1)
        else:
            ops.mass(n + 1, _MASS, _MASS, _MASS, _ROT, _ROT, _ROT)
    ops.geomTransf("Linear", 1, 0.0, 1.0, 0.0)  # tubes: Iy = Iz, any orientation
    ops.geomTransf("Linear", 2, 0.0, 0.0, 1.0)
    G = _E / (2.0 * (1.0 + _NU))
    for tag, (a, b) in enumerate(members, start=1):
        d = X[:, b] - X[:, a]
        transf = 1 if abs(d[2]) > 0.9 * np.linalg.norm(d) else 2
        ops.element(
            "elasticBeamColumn", tag, a + 1, b + 1, sec.area, _E, G, sec.j, sec.iy, sec.iz, transf
        )
    lam = np.array(ops.eigen("-genBandArpack", N_MODES))
    return np.sqrt(lam)


def opensees_comparison() -> bool | None:
    """flexpkm vs OpenSeesPy per configuration (None when OpenSeesPy is not installed)."""
    try:
        import openseespy.opensees as ops
    except (ImportError, RuntimeError) as exc:
        print(f"   OpenSeesPy peer skipped ({type(exc).__name__}: {exc}); pip install '.[bench]'")
        return None
    ok = True
    for dims in OPENSEES_FRAMES:
        shifts = (0.0, 1.0, 2.0)  # three configurations of one topology, as in a sweep
        frames = [_space_frame(*dims, s) for s in shifts]
        parts = _flexpkm_parts(*frames[0])
        w_f = _flexpkm_modes(frames[0][0], parts).omega[:N_MODES]
        w_o = _opensees_modes(ops, *frames[0])
        err = float(np.max(np.abs(w_f - w_o) / w_o))
        n_dof = 6 * (frames[0][0].shape[1] - len(frames[0][2]))

        def run_f(frames: list[Any] = frames, parts: tuple[Any, ...] = parts) -> None:
            for fr in frames:
                _flexpkm_modes(fr[0], parts)

        def run_o(frames: list[Any] = frames) -> None:
            for fr in frames:
                _opensees_modes(ops, *fr)

        repeat = 3 if n_dof < 2000 else 1
        t_f = best_time(run_f, repeat=repeat) / len(shifts)
        t_o = best_time(run_o, repeat=repeat) / len(shifts)
        ok &= report(
            f"{n_dof} dof frame, build + {N_MODES} modes per configuration (freq. diff. {err:.0e})",
            t_f,
            t_o,
            "OpenSeesPy",
            goal_ratio=2.0,
        )
    ops.wipe()
    return ok


def main() -> bool:
    n_lib = _single_thread_blas()
    model = load_model("prototype3")
    omega = 2.0 * np.pi * np.linspace(1.0, 1000.0, N_FREQ)

    def pipeline() -> object:
        mf = machine_frame(model, CONFIG)
        fe = assemble(mf.frame)
        modes = modal_analysis(fe, N_MODES)
        return frf_modal(modes, omega)

    fe = assemble(machine_frame(model, CONFIG).frame)
    K, M = fe.K.toarray(), fe.M.toarray()

    def dense() -> object:
        """Same build and assembly, then a dense eigh of the full pencil and the FRF."""
        import scipy.linalg as sla

        fe_d = assemble(machine_frame(model, CONFIG).frame)
        K, M = fe_d.K.toarray(), fe_d.M.toarray()
        P = fe_d.point_matrix("tcp").toarray()
        lam, phi = sla.eigh(K, M)
        w = np.sqrt(np.clip(lam[:N_MODES], 0, None))
        C = P @ phi[:, :N_MODES]
        den = w[:, None] ** 2 - omega[None, :] ** 2 + 2j * 0.03 * w[:, None] * omega[None, :]
        return np.einsum("ir,jr,rf->ijf", C, C, 1.0 / den)

    # same frequencies from both routes
    import scipy.linalg as sla

    ref = np.sqrt(np.clip(sla.eigh(K, M, eigvals_only=True), 0, None))
    got = modal_analysis(fe, N_MODES).omega
    err = float(np.max(np.abs(np.sort(ref)[:N_MODES] - got) / got))
    t = best_time(pipeline, repeat=7)
    t_dense = best_time(dense, repeat=7)
    print(
        f"   prototype III {CONFIG}: {fe.n_dof} dof; max rel. frequency difference to dense "
        f"eigh {err:.1e}; BLAS limited to 1 thread in {n_lib} libraries"
    )
    t_modal = best_time(lambda: modal_analysis(fe, N_MODES), repeat=7)
    t_eig = best_time(lambda: sla.eigh(K, M), repeat=7)
    report("modal_analysis alone (20 modes, Sturm-checked)", t_modal, t_eig, "dense eigh")
    # a configuration sweep re-assembles the same topology many times: the assembly
    # (mesh, element stack, joints, constraint transform, reduction) on its own, with the
    # dense eigen-solution of the same pencil as the yardstick of the same run
    frame = machine_frame(model, CONFIG).frame
    t_asm = best_time(lambda: assemble(frame), repeat=15)
    report("assemble alone (mesh + elements + constraints + T^T A T)", t_asm, t_eig, "dense eigh")
    ok = report(
        "build + 20 modes + 3x3 FRF (1000 freq)",
        t,
        t_dense,
        "same build + dense scipy.linalg.eigh + FRF",
        goal_s=0.1,
    )
    peer = opensees_comparison()
    return ok and peer is not False


if __name__ == "__main__":
    sys.exit(0 if main() else 1)

"""Milling stability lobes: a 200-speed diagram of the 1-DOF benchmark by both methods.

The embedded ``milling_1dof`` model (Insperger and Stépán 2004; Ding et al. 2010: 2 teeth,
922 Hz, down-milling), 5000-25000 rpm, in slotting (a/D = 1, the most expensive case for the
time-domain method: the whole tooth period is in the cut) and at a/D = 0.05.

* Zero-order approximation: ``zoa_lobes`` (closed-form eigenvalues on a frequency grid,
  every lobe crossing of every speed bracketed and refined at once) against a
  straightforward per-point implementation of the same method in the same run: for each
  speed and each lobe, ``scipy.optimize.brentq`` on ``omega tau - theta(omega) - 2 pi k``
  in each bracket of the same frequency grid, ``numpy.linalg.eigvals`` of the 2 x 2 matrix
  at every evaluation.  Goal (issue 14): < 0.1 s.
* Semi-discretisation: ``sdm_lobes`` (every step exponential of all speeds in one batched
  Padé evaluation, all monodromy matrices of an iteration in one ``eigvals`` call, the
  depth scan and the Illinois refinement vectorised over the speeds) against the same
  method point by point: for each speed the same depth scan, one ``scipy.linalg.expm`` per
  step, ``numpy.linalg.eigvals`` per monodromy matrix and ``scipy.optimize.brentq`` on
  ``log |mu|`` in ``log a``, with the same discretisation number per speed.  Goal:
  < 10 s.  Both paths must give the same critical depths (to the root tolerance).

And one configuration of prototype III (:func:`machine`): the per-configuration analysis a
workspace sweep runs, against the untruncated modal path in the same run.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _timing import best_time, report

N_SPEED = 200


def zoa_per_point(system, process, rpm: np.ndarray) -> np.ndarray:
    import scipy.optimize

    from flexpkm.analysis.chatter import mean_directional_matrix
    from flexpkm.analysis.chatter._dynamics import frequency_grid

    k0 = mean_directional_matrix(process)
    grid = frequency_grid(system, 3000)

    def branches(w: float) -> np.ndarray:
        nu = np.linalg.eigvals(system.frf(np.array([w]))[:, :, 0] @ k0)
        return nu[np.argsort(-np.abs(nu))]

    nu_grid = np.array([branches(w) for w in grid]).T  # (2, n_freq), |nu| ordered
    out = np.full(rpm.size, np.inf)
    scale = np.max(np.abs(nu_grid))
    for j in range(2):
        nu = nu_grid[j]
        ok = nu.real < -1e-9 * scale
        z = -1 / np.where(ok, nu, -1.0)
        theta = np.where(ok, 2 * np.arctan2(z.real, z.imag), np.nan)
        for r, n in enumerate(rpm):
            tau = 60.0 / (process.teeth * n)
            g0 = grid * tau - theta
            for i in range(grid.size - 1):
                if not (ok[i] and ok[i + 1]):
                    continue
                qa, qb = math.floor(g0[i] / (2 * math.pi)), math.floor(g0[i + 1] / (2 * math.pi))
                for k in range(min(qa, qb) + 1, max(qa, qb) + 1):

                    def g(w: float, k: int = k, tau: float = tau, j: int = j) -> float:
                        v = branches(w)[j]
                        z = -1 / v
                        return w * tau - 2 * math.atan2(z.real, z.imag) - 2 * math.pi * k

                    w = scipy.optimize.brentq(g, grid[i], grid[i + 1], xtol=1e-12 * grid[i])
                    v = branches(w)[j]
                    if v.real < 0:
                        out[r] = min(out[r], -0.5 / v.real)
    return out


def sdm_per_point(
    system, process, rpm: np.ndarray, steps: np.ndarray, start: float, top: float, ratio: float
) -> np.ndarray:
    import scipy.linalg
    import scipy.optimize

    from flexpkm.analysis.chatter._process import step_matrices

    ss = system.to_state_space()
    t = np.concatenate([system.omega, np.ones(system.n_modes)])
    a0 = ss.A * t[:, None] / t[None, :]
    b = ss.B * t[:, None]
    c_all = ss.C / t[None, :]
    act = np.flatnonzero(np.any(c_all != 0, axis=1))
    c = c_all[act]
    n, p = a0.shape[0], act.size

    def log_rho(speed: float, depth: float, m: int) -> float:
        omega = speed * 2 * math.pi / 60
        tau = process.pitch_angle / omega
        cut = min(process.exit_angle - process.entry_angle, process.pitch_angle)
        dphi = cut / m
        h = dphi / omega
        w = step_matrices(
            process, np.array([process.entry_angle]), np.array([dphi]), m, np.array([depth])
        )[0][..., act]
        dim = n + p * (m + 1)
        x = np.zeros((n, dim))
        x[:, :n] = np.eye(n)
        phi = np.zeros((dim, dim))
        for i in range(m):
            g = b @ w[i]
            big = np.zeros((n + 2 * p, n + 2 * p))
            big[:n, :n] = (a0 - g @ c) * h
            big[:n, n : n + p] = g * h
            big[n : n + p, n + p :] = np.eye(p)
            e = scipy.linalg.expm(big)
            phi[n + p * i : n + p * (i + 1)] = c @ x
            x = e[:n, :n] @ x
            x[:, n + p * i : n + p * (i + 1)] += e[:n, n : n + p] - e[:n, n + p :]
            x[:, n + p * (i + 1) : n + p * (i + 2)] += e[:n, n + p :]
        phi[n + p * m :] = c @ x
        phi[:n] = scipy.linalg.expm(a0 * (tau - cut / omega)) @ x
        return float(np.log(np.max(np.abs(np.linalg.eigvals(phi)))))

    out = np.full(rpm.size, np.inf)
    for r, (speed, m) in enumerate(zip(rpm, steps, strict=True)):
        lo = start
        while log_rho(speed, lo, m) >= 0:
            lo /= ratio
        hi = lo
        while hi < top:
            hi = min(hi * ratio, top)
            if log_rho(speed, hi, m) >= 0:
                break
            lo = hi
        else:
            continue
        x = scipy.optimize.brentq(
            lambda s, v=speed, m=m: log_rho(v, math.exp(s), m),
            math.log(lo),
            math.log(hi),
            xtol=1e-6,
        )
        out[r] = math.exp(x)
    return out


def main() -> bool:
    from flexpkm.analysis.chatter import (
        discretisation_steps,
        milling_from_model,
        sdm_lobes,
        zoa_absolute_limit,
        zoa_lobes,
    )
    from flexpkm.models import load_model

    rpm = np.linspace(5000.0, 25000.0, N_SPEED)
    ok = True
    for immersion in (1.0, 0.05):
        model = load_model("milling_1dof", [f"cutting.radial_immersion={immersion}"])
        process, system = milling_from_model(model)
        print(f"   a/D = {immersion:g}, {N_SPEED} speeds 5000-25000 rpm")

        lib = zoa_lobes(system, process, rpm)
        t0 = time.perf_counter()
        base = zoa_per_point(system, process, rpm)
        t_base = time.perf_counter() - t0
        t_lib = best_time(lambda p=process, s=system: zoa_lobes(s, p, rpm), repeat=5)
        err = float(np.max(np.abs(lib.critical_depth / base - 1)))
        print(
            f"   ZOA: lowest critical depth of the {N_SPEED} speeds "
            f"{lib.min_critical_depth * 1e3:.4f} mm; "
            f"max relative difference to the per-point path {err:.1e}"
        )
        ok &= report("ZOA lobes", t_lib, t_base, "per-point brentq", goal_s=0.1)
        ok &= err < 1e-8

        a_abs = zoa_absolute_limit(system, process).depth
        steps = discretisation_steps(system, process, rpm)
        t0 = time.perf_counter()
        lib = sdm_lobes(system, process, rpm)
        t_lib = time.perf_counter() - t0
        t_lib = min(t_lib, best_time(lambda p=process, s=system: sdm_lobes(s, p, rpm), repeat=1))
        t0 = time.perf_counter()
        base = sdm_per_point(system, process, rpm, steps, 0.25 * a_abs, 40 * a_abs, 1.25)
        t_base = time.perf_counter() - t0
        err = float(np.max(np.abs(lib.critical_depth / base - 1)))
        flips = sum(k == "flip" for k in lib.kind)
        print(
            f"   SDM ({steps.min()}-{steps.max()} steps): lowest critical depth of the speeds "
            f"{lib.min_critical_depth * 1e3:.4f} mm, {flips} of {N_SPEED} speeds lose "
            f"stability by a flip; max relative difference to the per-point path "
            f"{err:.1e}"
        )
        ok &= report("SDM lobes", t_lib, t_base, "per-point expm/eigvals/brentq", goal_s=10.0)
        ok &= err < 1e-5
    ok &= machine()
    return ok


def machine() -> bool:
    """One configuration of prototype III, the per-point analysis of a workspace sweep.

    ``configuration_stability`` (FE assembly, 12 modes, the tool-tip model with the
    residual compliance of the truncated modes, ZOA on 200 speeds) against the same
    diagram from 60 modes without a residual (the untruncated path); the minimum depths
    must agree, the residual standing in for the missing modes.
    """
    from flexpkm.analysis.chatter import (
        configuration_stability,
        cutting_axes,
        process_from_model,
        stability_lobes,
        tool_tip_system_from_fe,
    )
    from flexpkm.analysis.modal import modal_analysis
    from flexpkm.fem import assemble
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    p3 = load_model("prototype3", kind="pkm")
    cut = process_from_model(load_model("milling_pkm", kind="milling"))
    rpm = np.linspace(2000.0, 20000.0, N_SPEED)

    def many() -> float:
        mf = machine_frame(p3, "AA")
        modal = modal_analysis(assemble(mf.frame), 60)
        system = tool_tip_system_from_fe(modal, axes=cutting_axes(mf.configuration.state.pose))
        # located between the speeds, as configuration_stability's
        return stability_lobes(system, cut, rpm, method="zoa").min_critical_depth

    t_lib = best_time(lambda: configuration_stability(p3, "AA", process=cut, rpm=rpm), repeat=3)
    t_base = best_time(many, repeat=3)
    lib = configuration_stability(p3, "AA", process=cut, rpm=rpm).min_critical_depth
    base = many()
    err = abs(lib / base - 1)
    print(
        f"   prototype III AA, {N_SPEED} speeds: ZOA minimum critical depth (located between "
        f"the speeds) {lib * 1e3:.4f} mm "
        f"(12 modes + residual) vs {base * 1e3:.4f} mm (60 modes), difference {err:.1e}; "
        f"{1 / t_lib:.1f} configurations/s"
    )
    ok = report("configuration_stability (ZOA)", t_lib, t_base, "60 modes, no residual")
    return ok and err < 1e-3


if __name__ == "__main__":
    sys.exit(0 if main() else 1)

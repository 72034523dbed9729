"""Control benchmarks.

1. QFT templates + robust-stability and disturbance bounds: 1000 plants x 200 freqs x 361
   phases; goal (issue 5): < 2 s, with the ratio to a per-plant evaluation (python-control
   frequency response of each plant, then that plant's forbidden intervals merged into the
   running hull) measured on the first 100 plants and scaled by 10.
2. Robust tuning on the SAMPLED loop over a 1000-plant set (issue 10): the standard IRC
   tuned on 1000 members of Table 5.1's box (its 512 vertices and 488 random members) with
   the 4 kHz loop (ZOH, one-sample delay, Bessel filter); goal < 10 s.  Baseline: the same
   number of controller evaluations done per plant with python-control (c2d of plant and
   filter, feedback with the delayed discrete controller, frequency response on the same
   number of points, closed-loop poles), measured on 20 plants and scaled.
"""

from __future__ import annotations

import time

import numpy as np
from _timing import best_time, report


def bench_qft() -> bool:
    import control
    from flexpkm.control import IRCController, table51_box
    from flexpkm.control.qft import disturbance_bounds, robust_stability_bounds, template

    fam = table51_box().sample(999, seed=0)  # + nominal = 1000 plants
    assert fam.n_plants == 1000
    ctrl = IRCController("modified-irc", 2100.0, 22.0, -0.25, 0.25)
    w = np.geomspace(50.0, 2 * np.pi * 1000.0, 200)
    phases = np.linspace(-360.0, 0.0, 361)
    mu, dd = 1.2, 0.05

    def flexpkm_run() -> None:
        tpl = template(ctrl.qft_plant_frf(fam, w), w, 0)
        robust_stability_bounds(tpl, mu, phases)
        disturbance_bounds(tpl, dd, phases)

    n_base = 100

    def per_plant() -> None:
        P = np.empty((n_base, w.size), dtype=complex)
        for i in range(n_base):
            s = control.tf("s")
            G = sum(
                fam.residues[i, r]
                / (s**2 + 2 * fam.zeta[i, r] * fam.omega[i, r] * s + fam.omega[i, r] ** 2)
                for r in range(fam.n_modes)
            )
            K = ctrl.shift_gain
            sys = control.feedback(G, K) + ctrl.delta
            P[i] = np.asarray(sys(1j * w)).reshape(-1)
        r = P / P[0]
        phi = np.radians(phases)[None, :]
        m2 = mu * mu
        lo_rs = np.full((w.size, phases.size), np.inf)
        hi_rs = np.full((w.size, phases.size), -np.inf)
        lo_d = np.full((w.size, phases.size), np.inf)
        hi_d = np.full((w.size, phases.size), -np.inf)
        for i in range(n_base):
            a = np.abs(r[i])[:, None]
            c = np.cos(phi + np.angle(r[i])[:, None])
            disc = m2 * c * c - (m2 - 1)
            ok = (disc > 0) & (c < 0)
            sq = np.sqrt(np.where(ok, disc, 0))
            x_hi = mu * (-mu * c + sq) / (m2 - 1)
            x_lo = mu * (-mu * c - sq) / (m2 - 1)
            lo_rs = np.where(ok, np.minimum(lo_rs, x_lo / a), lo_rs)
            hi_rs = np.where(ok, np.maximum(hi_rs, x_hi / a), hi_rs)
            rho2 = (np.abs(P[i]) / dd)[:, None] ** 2
            dsc = c * c - 1 + rho2
            s2 = np.sqrt(np.maximum(dsc, 0))
            x2 = -c + s2
            ok2 = (dsc > 0) & (x2 > 0)
            lo_d = np.where(ok2, np.minimum(lo_d, np.maximum(-c - s2, 0) / a), lo_d)
            hi_d = np.where(ok2, np.maximum(hi_d, x2 / a), hi_d)

    t = best_time(flexpkm_run, repeat=3)
    t_base = best_time(per_plant, repeat=1) * fam.n_plants / n_base
    return report(
        "QFT templates + RS + disturbance bounds, 1000 plants x 200 freqs x 361 phases",
        t,
        t_base,
        "per-plant python-control + per-plant bounds (100 plants x 10)",
        goal_s=2.0,
    )


def bench_robust_tuning() -> bool:
    import control
    from flexpkm.control import (
        IRCController,
        SampledLoop,
        TuningOptions,
        bessel_filter,
        discretise,
        table51_box,
        tune_robust,
    )
    from flexpkm.systems import ModalFamily

    box = table51_box()
    v = box.vertices()
    r = box.sample(1000 - v.n_plants, seed=0)  # nominal + 487 random members
    extra = ModalFamily(r.omega[1:], r.residues[1:], r.zeta[1:], feedthrough=r.feedthrough[1:])
    tpl = v.concatenate(extra)
    assert tpl.n_plants == 1000
    loop = SampledLoop()
    opts = TuningOptions(n_check=0, max_rounds=0)
    t0 = time.perf_counter()
    design = tune_robust(box, "standard-irc", (1, 3), loop=loop, options=opts, template=tpl)
    t = time.perf_counter() - t0
    n_eval = design.n_evaluations
    # the optimiser evaluates each candidate on ~2 x 49 band points, ~230 margin points
    # and ~150 low-frequency points per plant
    n_points = 430
    w = np.geomspace(10.0, 0.99 * loop.nyquist, n_points)
    c = IRCController("standard-irc", 200.0, 0.0, -0.25)
    d = discretise(c, loop.fs_hz)
    bf, af = bessel_filter(4, 2500.0)
    aa = control.ss(control.tf(bf, af))
    kz = control.ss(control.tf(np.asarray(d.b), np.asarray(d.a), loop.T)
                    * control.tf([1.0], [1.0, 0.0], loop.T))  # fmt: skip
    n_base = 20

    def per_plant() -> None:
        z = np.exp(1j * w * loop.T)
        for i in range(n_base):
            ss = tpl.state_space(i).to_control()
            pm = control.c2d(control.series(ss, aa), loop.T, "zoh")
            cl = control.feedback(pm, kz, sign=+1)
            np.asarray(cl(z))
            control.poles(cl)

    t_one = best_time(per_plant, repeat=1) / n_base
    t_base = t_one * tpl.n_plants * n_eval
    ok = report(
        f"robust tuning, sampled 4 kHz loop, 1000-plant set ({n_eval} controller evaluations)",
        t,
        t_base,
        "per-plant python-control loop evaluation x the same evaluations (20 plants, scaled)",
        goal_s=10.0,
    )
    ev = design.evaluation
    print(
        f"   design: lambda {ev.dc.loop_gain:.3f}, worst-case sampled attenuation mode 1 "
        f"{ev.worst(1)[0]:.2f} dB, stable for the {ev.family.n_plants} members checked: "
        f"{ev.sampled_stable}"
    )
    return ok


def main() -> bool:
    a = bench_qft()
    b = bench_robust_tuning()
    return a and b


if __name__ == "__main__":
    main()

"""QFT templates + robust-stability and disturbance bounds: 1000 plants x 200 freqs x 361 phases.

Goal (issue 5): < 2 s for templates and both bounds, printed with the ratio to a per-plant
evaluation (python-control frequency response of each plant, then that plant's forbidden
intervals merged into the running hull) measured in the same run on the first 100 plants
and scaled by 10 (the per-plant cost is linear in the number of plants).
"""

from __future__ import annotations

import numpy as np
from _timing import best_time, report


def main() -> bool:
    import control
    from flexpkm.control import IRCController, load_plant_ranges
    from flexpkm.control.qft import disturbance_bounds, robust_stability_bounds, template

    fam = load_plant_ranges(n=999, sampling="random", seed=0)  # + nominal = 1000 plants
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
                / (s**2 + 2 * fam.zeta[r] * fam.omega[i, r] * s + fam.omega[i, r] ** 2)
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


if __name__ == "__main__":
    main()

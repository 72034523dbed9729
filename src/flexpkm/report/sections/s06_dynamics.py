"""Report section: coupled rigid–flexible dynamics of the mMT by the assumed-mode method.

References
----------
Thesis chapter 2: section 2.1 (model), section 2.2.3 (Tables 2.4–2.5, Figs 2.11–2.16);
Kane, Ryan & Banerjee (1987) (spin-up beam).
"""

from __future__ import annotations

import math

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 60
TITLE = "Coupled rigid-flexible dynamics of the mMT (assumed modes, thesis ch. 2)"


def build(ctx: ReportContext) -> Section:
    """Figs 2.11–2.16 (six panels), the FE convergence table and the spin-up curve."""
    from flexpkm.dynamics.fe_check import fe_convergence
    from flexpkm.dynamics.spinup import SpinupBeam, simulate_spinup
    from flexpkm.dynamics.thesis import THESIS_IMPULSE, THESIS_SETS, thesis_set
    from flexpkm.models import load_model
    from flexpkm.plotting import new_figure, save_figure

    model = load_model("mmt", kind="pkm")
    dt = 1e-4 if ctx.quick else 1e-5
    sets = {name: thesis_set(model, name, dt=dt) for name in THESIS_SETS}
    fig, axes = new_figure(3, 2, size=(11.0, 11.0))
    for ax, name in zip(axes.T.ravel(), THESIS_SETS, strict=True):
        sets[name].plot(ax)
    f_sets = "s06_thesis_sets.png"
    save_figure(fig, ctx.figure_path(f_sets))
    rows = []
    for name, res in sets.items():
        a, f = res.amplitude * 1e6, res.frequency_hz
        rows.append(
            [
                f"{name} (Fig. {res.set.figure})",
                f"{res.set.mass_ratio:.4g}",
                res.set.label(False),
                res.set.label(True),
                float(f[0]),
                float(f[1]),
                float(a[0]),
                float(a[1]),
                float(100 * res.difference),
            ]
        )
    head = [
        "set",
        "r",
        "shape functions",
        "reference",
        "f [Hz]",
        "f ref [Hz]",
        "peak [µm]",
        "peak ref [µm]",
        "max |difference| [% of ref peak]",
    ]
    ref_f = [float(sets[n].frequency_hz[1]) for n in ("1a", "1b", "1c")]
    ref_a = [float(sets[n].amplitude[1]) for n in ("1a", "1b", "1c")]
    falls = ref_f[0] > ref_f[1] > ref_f[2]
    rises = ref_a[0] < ref_a[1] < ref_a[2]
    a1 = sets["1a"].amplitude
    trends = [
        [
            "1(a): fixed-free and fixed-mass share the frequency, fixed-mass the larger amplitude",
            "yes"
            if abs(sets["1a"].frequency_hz[0] / sets["1a"].frequency_hz[1] - 1) < 0.01
            and a1[1] > a1[0]
            else "no",
        ],
        [
            "1(b): they differ markedly at r = 2/3",
            "yes" if sets["1b"].difference > 0.1 else "no",
        ],
        [
            "1(c): 2nd fixed-mass vs 1st fixed-pinned: no noticeable difference",
            "yes" if sets["1c"].difference < 0.02 else "no",
        ],
        ["frequency falls with r (references of set 1)", "yes" if falls else "no"],
        ["amplitude rises with r (same impulse)", "yes" if rises else "no"],
        [
            "set 2: the in-plane choice changes the peak and the frequency negligibly (< 1 %)",
            "yes"
            if all(
                abs(sets[n].amplitude[0] / sets[n].amplitude[1] - 1) < 0.01
                and abs(sets[n].frequency_hz[0] / sets[n].frequency_hz[1] - 1) < 0.01
                for n in ("2a", "2b", "2c")
            )
            else "no",
        ],
    ]
    ns = (1, 2) if ctx.quick else (1, 2, 3, 4, 5, 6)
    conv = fe_convergence(model, n_shapes=ns, n_compare=3 if ctx.quick else 6)
    conv_rows = [
        [r[0], r[1], r[2], *(("—" if math.isnan(v) else f"{v:+.3f}") for v in r[3:])]
        for r in conv.rows()
    ]
    f_conv = "s06_fe_convergence.png"
    ax = conv.plot()
    save_figure(ax.figure, ctx.figure_path(f_conv))
    spin = SpinupBeam.from_model(load_model("spinup", kind="link"))
    stiff = simulate_spinup(spin, dt=0.05 if ctx.quick else 0.01)
    linear = simulate_spinup(spin, dt=0.05 if ctx.quick else 0.01, stiffening=False)
    fig2, ax2 = new_figure()
    stiff.plot(ax2, label="with geometric stiffening")
    lin_t = linear.t[np.isfinite(linear.tip_deflection[0])]
    ax2.plot(lin_t, linear.tip_deflection[0, : lin_t.size], "--", label="linear (no stiffening)")
    ax2.set_ylim(-1.5, 1.0)
    ax2.legend(fontsize="small")
    ax2.set_title("spin-up beam (Kane, Ryan & Banerjee 1987)", fontsize="medium")
    f_spin = "s06_spinup.png"
    save_figure(fig2, ctx.figure_path(f_spin))
    diverge_t = float(lin_t[-1])
    imp = THESIS_IMPULSE[0]
    body = f"""
<p>The links of the mMT (model <code>mmt</code>) are Euler–Bernoulli beams expanded in the
thesis's admissible shape functions (<code>flexpkm.dynamics.pkm_dynamics</code>); the
carriages, columns, housings and the platform + spindle are rigid bodies; the loop closures
are solved for the passive joints and the pose at every evaluation (independent coordinates,
eq. 2.33).  The responses below are the exact small-motion fast path
(<code>linear_response</code>; the nonlinear integration agrees with it to ~1e-4 of the peak at
these amplitudes, a test checks it), after an impulse of {imp:g} N·s along x at the tool tip
at the Home pose, links undeformed and at rest, gravity off. These three inputs are
estimates [E]: the thesis lost them (the impulse was sized so that the reference of set 1(a)
peaks at the ±2 µm of Fig. 2.11). Set 1 keeps the first two pinned-pinned in-plane
functions, set 2 the first two fixed-mass out-of-plane functions [E: "unchanged"].</p>
<img src="{f_sets}" alt="thesis Figs 2.11-2.16">
{table_html(head, rows)}
<h3>The trends the thesis states</h3>
{table_html(["trend (thesis section 2.2.3)", "holds here"], trends)}
<p><b>Why two do not hold.</b> The platform is a rigid body of its own and a
"-mass" shape function carries the platform only in its <i>shape</i>: the end mass is counted
once.  The shape then only changes the Ritz basis of the link, and with the platform inertia
in the model both bases give almost the same first system mode, so at r = 2/3 fixed-free and
fixed-mass differ by a fraction of a percent, not markedly (the thesis's large difference
suggests the end mass was also in the shape function's modal mass, i.e. counted twice).  With
the same impulse a heavier platform moves less (peak ∝ I / √(k m)), so the amplitude falls
with r; the thesis's growth (±2, −8…16, 0…400 µm) needs an input that grows with the
platform mass, e.g. its weight acting from the undeformed start at a configuration where the
links carry it in bending — at our Home pose the axially rigid links carry it without a
tool-tip sag.</p>
<h3>Convergence to the FE model</h3>
<p>Linearised assumed-mode model (actuators held) against the FE machine model idealised
the same way (<code>machine_frame(..., rigid_columns=True, theory="euler-bernoulli")</code>,
{24} elements per link), link-bending modes per plane; the entries are the frequency error
[%] (eq. 2.45, signed) with {conv.families[0]} / {conv.families[1]} modes 1…p per plane
(<code>flexpkm.dynamics.fe_convergence</code>). What stays at convergence is the FE link's
axial and torsional flexibility and rotary inertia, which the assumed-mode link lacks.</p>
{table_html(["plane", "mode", "FE [Hz]", *(f"p = {p}" for p in ns)], conv_rows, fmt="{:.2f}")}
<img src="{f_conv}" alt="FE convergence">
<h3>Spin-up beam</h3>
<p>A 10 m cantilever spun up to 6 rad/s in 15 s (Kane, Ryan & Banerjee 1987; model
<code>spinup</code>, {spin.n_modes} clamped–free modes).  With the geometric stiffening of
the axial foreshortening the tip deflection stays bounded (largest
{stiff.max_abs_deflection:.3f} m) and agrees with a geometrically exact Exudyn ANCF
reference within 2 % (a test, <code>tests/reference/dynamics_spinup_reference.json</code>);
the "linear" model without it loses its stiffness once the spin rate passes the first
bending frequency (3.8 rad/s) and diverges (beyond {10 * spin.length:g} m at
t = {diverge_t:.2f} s).</p>
<img src="{f_spin}" alt="spin-up beam">
"""
    return Section(TITLE, body, (f_sets, f_conv, f_spin))


__all__ = ["ORDER", "TITLE", "build"]

"""Report section: coupled rigid–flexible dynamics of the mMT by the assumed-mode method.

References
----------
Thesis chapter 2: section 2.1 (model), section 2.2.3 (Tables 2.4–2.5, Figs 2.11–2.16);
Kane, Ryan & Banerjee (1987) (spin-up beam).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html

if TYPE_CHECKING:  # pragma: no cover
    from flexpkm.dynamics.thesis import ThesisSetResult

ORDER = 60
TITLE = "Coupled rigid-flexible dynamics of the mMT (assumed modes, thesis ch. 2)"

#: Time step of the thesis sets' responses [s].
DT = Reduction("time step of the thesis sets [s]", full=1e-5, quick=1e-4)
#: Shape functions per plane in the FE convergence table.
N_SHAPES = Reduction(
    "shape functions per plane in the FE convergence", full=(1, 2, 3, 4, 5, 6), quick=(1, 2)
)
#: FE link modes compared per plane.
N_COMPARE = Reduction("FE link modes compared per plane", full=6, quick=3)
#: Time step of the spin-up beam [s].
SPIN_DT = Reduction("time step of the spin-up beam [s]", full=0.01, quick=0.05)
#: The thresholds of the thesis's words, the same as tests/dynamics/test_thesis.py:
#: "approximately the same frequency", "negligible difference" (1 %); "more significant"
#: (5 % in frequency or 10 % in amplitude); "no noticeable difference" (1 % of the peak).
SAME = 0.01
MARKED_F, MARKED_A = 0.05, 0.10
#: Tolerance on the Fig. 2.11 amplitude the impulse was sized on [relative].
AMP_TOL = 0.05


def _claims(sets: dict[str, ThesisSetResult]) -> list[Claim]:
    """The statements of thesis section 2.2.3 on the six sets, as computed booleans."""
    s1a, s1b, s1c = sets["1a"], sets["1b"], sets["1c"]
    f1a, a1a = s1a.frequency_hz, s1a.amplitude * 1e6
    f1b, a1b = s1b.frequency_hz, s1b.amplitude * 1e6
    df_b, da_b = abs(f1b[0] / f1b[1] - 1), abs(a1b[0] / a1b[1] - 1)
    ref_f = [float(sets[n].frequency_hz[1]) for n in ("1a", "1b", "1c")]
    ref_a = [float(sets[n].amplitude[1]) * 1e6 for n in ("1a", "1b", "1c")]
    amp2 = {n: abs(sets[n].amplitude[0] / sets[n].amplitude[1] - 1) for n in ("2a", "2b", "2c")}
    impulse = "with the same impulse a heavier platform moves less (peak ∝ I/√(k m))"
    return [
        Claim(
            ref="section 2.2.3, Fig. 2.11 (set 1a): tool-tip amplitude",
            thesis=2.0,
            ours=float(a1a[1]),
            unit="µm",
            tolerance=AMP_TOL,
            relative=True,
            fitted=True,
            note="the [E] impulse was sized on this amplitude (the thesis's input was lost)",
        ),
        Claim(
            ref="section 2.2.3, Fig. 2.11 (set 1a): the same frequency",
            thesis="fixed-free and fixed-mass give approximately the same frequency at r = 1/300",
            ours=abs(f1a[0] / f1a[1] - 1) < SAME,
            kind="trend",
            detail=f"{f1a[0]:.2f} vs {f1a[1]:.2f} Hz; threshold {100 * SAME:g} %",
        ),
        Claim(
            ref="section 2.2.3, Fig. 2.11 (set 1a): fixed-mass the larger amplitude",
            thesis="the end-mass inertia makes the fixed-mass response larger than fixed-free",
            ours=bool(a1a[1] > a1a[0]),
            kind="trend",
            detail=f"{a1a[1]:.4f} vs {a1a[0]:.4f} µm",
        ),
        Claim(
            ref="section 2.2.3, Fig. 2.12 (set 1b): the difference grows at r = 2/3",
            thesis="fixed-free and fixed-mass differ more significantly in amplitude and "
            "frequency at r = 2/3",
            ours=bool(df_b > MARKED_F or da_b > MARKED_A),
            kind="trend",
            detail=f"frequency {100 * df_b:.2f} %, amplitude {100 * da_b:.2f} % apart; "
            f"threshold {100 * MARKED_F:g} % or {100 * MARKED_A:g} %",
            note="the end mass is counted once (the platform is a rigid body of its own): "
            "the shape function only changes the link's Ritz basis; the thesis's difference "
            "suggests the end mass was also in the shape function's modal mass",
        ),
        Claim(
            ref="section 2.2.3, Fig. 2.13 (set 1c): no noticeable difference",
            thesis="1st fixed-pinned instead of 2nd fixed-mass makes no noticeable difference",
            ours=bool(s1c.difference < SAME),
            kind="trend",
            detail=f"max |difference| {100 * s1c.difference:.2g} % of the peak; "
            f"threshold {100 * SAME:g} %",
        ),
        Claim(
            ref="section 2.2.3, Figs 2.11–2.13: frequency falls with r",
            thesis="the natural frequency decreases as the mass ratio increases",
            ours=bool(ref_f[0] > ref_f[1] > ref_f[2]),
            kind="trend",
            detail=" > ".join(f"{v:.2f}" for v in ref_f) + " Hz at r = 1/300, 2/3, 50",
        ),
        Claim(
            ref="section 2.2.3, Figs 2.11–2.13: amplitude rises with r",
            thesis="a corresponding increase in the response amplitude as r increases",
            ours=bool(ref_a[0] < ref_a[1] < ref_a[2]),
            kind="trend",
            detail=", ".join(f"{v:.3g}" for v in ref_a) + " µm at r = 1/300, 2/3, 50",
            note=f"{impulse}; the thesis's growth (±2, −8…16, 0…400 µm) needs an input "
            "growing with the platform mass, e.g. its weight from an undeformed start",
        ),
        Claim(
            ref="section 2.2.3, Figs 2.14–2.16 (set 2): in-plane choice, amplitude",
            thesis="pinned-pinned and pinned-mass give a negligible difference in amplitude",
            ours=all(v < SAME for v in amp2.values()),
            kind="trend",
            detail=", ".join(f"{n}: {100 * v:.2g} %" for n, v in amp2.items())
            + f"; threshold {100 * SAME:g} %",
        ),
    ]


def build(ctx: ReportContext) -> Section:
    """Figs 2.11–2.16 (six panels), the FE convergence table and the spin-up curve."""
    from flexpkm.dynamics.fe_check import fe_convergence
    from flexpkm.dynamics.spinup import SpinupBeam, simulate_spinup
    from flexpkm.dynamics.thesis import THESIS_IMPULSE, THESIS_SETS, thesis_set
    from flexpkm.models import load_model
    from flexpkm.plotting import new_figure, save_figure

    model = load_model("mmt", kind="pkm")
    dt = ctx.pick(DT)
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
    claims = _claims(sets)
    failing = [c.ref.split(": ", 1)[-1] for c in claims if c.status == "differs"]
    ns = ctx.pick(N_SHAPES)
    conv = fe_convergence(model, n_shapes=ns, n_compare=ctx.pick(N_COMPARE))
    conv_rows = [
        [r[0], r[1], r[2], *(("—" if math.isnan(v) else f"{v:+.3f}") for v in r[3:])]
        for r in conv.rows()
    ]
    f_conv = "s06_fe_convergence.png"
    ax = conv.plot()
    save_figure(ax.figure, ctx.figure_path(f_conv))
    spin = SpinupBeam.from_model(load_model("spinup", kind="link"))
    stiff = simulate_spinup(spin, dt=ctx.pick(SPIN_DT))
    linear = simulate_spinup(spin, dt=ctx.pick(SPIN_DT), stiffening=False)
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
<p>The trends the thesis states in section 2.2.3 are tested in the table at the end of this
section (and in <code>tests/dynamics/test_thesis.py</code>, with the same thresholds);
{len(failing)} of them do not hold here{": " if failing else ""}{"; ".join(failing)}.</p>
<p><b>Why.</b> The platform is a rigid body of its own and a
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
    return Section(
        TITLE,
        body,
        (f_sets, f_conv, f_spin),
        claims=tuple(claims),
        reductions=(DT, N_SHAPES, N_COMPARE, SPIN_DT),
    )


__all__ = ["ORDER", "TITLE", "build"]

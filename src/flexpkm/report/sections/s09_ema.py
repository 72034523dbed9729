"""Report section: a virtual hammer test of prototype III at Home and the model updated from it.

The "machine on the shop floor" is the prototype III model with two things the model file
does not know: servo-controlled radial slides of finite stiffness (the file locks them)
and joint-dominated modal damping that differs from the file's 3 %.  Its virtual hammer
test (hammer at the tool tip along x, y and z, triaxial accelerometers at the tool tip and
the platform centre) is identified without a human, compared with the model, and the
model is updated: the slide stiffness by least squares on the frequencies (thesis 6.2),
then the modal damping of every paired mode (thesis 3.2.3).  Last, the smart link's
chirp test of thesis 4.3.1, identified the same way.  Every number comes from
:mod:`flexpkm.ema`.

References
----------
Thesis section 3.2.3 (hammer tests: 10 kHz, 8 s, 5 averages, 0-800 Hz; the FE model takes
the modal damping of the tests), section 6.2 (joint stiffness and damping from
experiments), Fig. 3.15 (prototype III at Home: 85 Hz, 157 Hz), section 4.3.1 (chirp
0-1000 Hz on a PZT actuator; damping from the peaks), Table 5.1 (the smart link's
frequencies).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexpkm.report import Claim, Reduction, ReportContext, Section, table_html
from flexpkm.report.sections.s03_prototypes import FREQ_TOL, THESIS_P3_HOME

ORDER = 90
TITLE = (
    "Experimental modal analysis: a virtual hammer test of prototype III, the model update "
    "and a chirp test of the smart link"
)

#: The machine the virtual test measures [E]: slide stiffness [N/m] and modal damping
#: (joint-dominated, 2-4.5 % by mode; thesis 3.2.3: ~90 % of machine-tool damping is
#: interfacial slip at the joints).
TRUE_SERVO_STIFFNESS = 2.0e7
TRUE_ZETA = [0.02, 0.02, 0.025, 0.035, 0.04, 0.04, 0.045]
#: Where the updating starts for the slide stiffness (the file has rigid slides) [N/m].
START_SERVO_STIFFNESS = 1.0e8
BAND_HZ = (20.0, 800.0)
#: The band the smart link's chirp test is identified over [Hz] (thesis 4.3.1: 0-1000 Hz).
CHIRP_BAND_HZ = (10.0, 1000.0)
DURATION = Reduction("record length of each hammer hit [s]", full=8.0, quick=2.0)
N_HITS = Reduction("averaged hammer hits per direction", full=5, quick=3)
#: What "identifies" and "matches" mean in the claims, set before the numbers were seen:
#: frequencies within 1 % of the machine's, modal damping within 20 % (a hammer test's
#: damping is the least certain modal parameter), the slide stiffness within 5 %.
FREQ_OK, ZETA_OK, STIFFNESS_OK = 0.01, 0.20, 0.05
CHIRP_DURATION = Reduction("chirp period of the smart-link test [s]", full=8.0, quick=2.0)
CHIRP_AVERAGES = Reduction("averaged chirp periods", full=5, quick=2)
#: Thesis Table 5.1 [T]: the smart link's frequencies at the nominal (1x) tip mass [rad/s].
TABLE_5_1_OMEGA = (222.63, 1787.1, 5188.0)
#: Tolerance on Table 5.1 [relative]: the [E] link is fitted to its frequencies (within
#: 0.72 %, parameters.md); 1 % leaves room for the identification.
TABLE_5_1_TOL = 0.01
#: Modes closer than this [relative] are one repeated pair (Home is three-fold symmetric).
REPEATED = 0.01


def distinct_hz(freq_hz: Sequence[float]) -> list[float]:
    """The distinct frequencies [Hz] of a sorted modal table (repeated pairs counted once)."""
    out: list[float] = []
    for f in sorted(float(v) for v in freq_hz):
        if not out or f > out[-1] * (1.0 + REPEATED):
            out.append(f)
    return out


def _identification_claims(
    ref: str, test: str, thesis_f: str, thesis_z: str, pairs: list[dict[str, Any]], note: str
) -> list[Claim]:
    """Whether a virtual ``test`` found its truth's frequencies and damping (two trends)."""
    f_err = [abs(e["freq_error"]) for e in pairs]
    z_err = [abs(e["test_zeta"] / e["model_zeta"] - 1.0) for e in pairs]
    return [
        Claim(
            ref=f"{ref}: the {test} identifies the natural frequencies",
            thesis=thesis_f,
            ours=bool(pairs) and max(f_err) <= FREQ_OK,
            kind="trend",
            detail=f"{len(pairs)} test modes paired with the truth's, largest frequency error "
            f"{100 * max(f_err, default=np.nan):.3f} %; threshold {100 * FREQ_OK:g} %",
        ),
        Claim(
            ref=f"{ref}: the {test} identifies the modal damping",
            thesis=thesis_z,
            ours=bool(pairs) and max(z_err) <= ZETA_OK,
            kind="trend",
            detail=f"largest damping error against the truth's "
            f"{100 * max(z_err, default=np.nan):.1f} %; threshold {100 * ZETA_OK:g} %",
            note=note,
        ),
    ]


def _claims(
    modes: Any, vs_truth: dict[int, dict[str, Any]], after: Any, identified: float
) -> list[Claim]:
    """The method of thesis 3.2.3/6.2 checked on the virtual machine, and Fig. 3.15."""
    pairs = list(vs_truth.values())
    a_err = [abs(e["freq_error"]) for e in after.to_dict()["pairs"]]
    k_err = identified / TRUE_SERVO_STIFFNESS - 1.0
    f_test = distinct_hz(modes.freq_hz)
    machine = (
        "the virtual machine is the [E] model with 2e7 N/m servo slides, not the prototype, "
        "whose measured frequencies are lost (85 and 157 Hz are its FE model's)"
    )
    claims = [
        *_identification_claims(
            "section 3.2.3",
            "hammer test",
            "hammer tests over 0–800 Hz give the machine's natural frequencies",
            "the FE model takes the modal damping identified from the tests",
            pairs,
            "the virtual machine's damping is [E] (2–4.5 % by mode); the thesis's identified "
            "values are lost",
        ),
        Claim(
            ref="section 6.2: joint stiffness updated from the experiments",
            thesis="the joint stiffness follows from the experiments",
            ours=bool(abs(k_err) <= STIFFNESS_OK and max(a_err, default=np.inf) <= FREQ_OK),
            kind="trend",
            detail=f"slide stiffness {100 * k_err:+.2f} % from the machine's (threshold "
            f"{100 * STIFFNESS_OK:g} %), updated frequencies within "
            f"{100 * max(a_err, default=np.nan):.3f} % (threshold {100 * FREQ_OK:g} %)",
        ),
    ]
    for k, name in enumerate(("1st", "2nd")):
        target = THESIS_P3_HOME[k]
        near = [f for f in f_test if abs(f / target - 1.0) <= FREQ_TOL]
        claims.append(
            Claim(
                ref=f"Fig. 3.15, prototype III Home: {name} mode, from the hammer test",
                thesis=target,
                ours=min(near, key=lambda f: abs(f - target)) if near else None,
                unit="Hz",
                tolerance=FREQ_TOL,
                relative=True,
                fitted=k == 0,
                note=machine
                + (
                    "; the model file's platform mass was fitted to 85 Hz"
                    if k == 0
                    else f"; no identified mode within {100 * FREQ_TOL:g} % ("
                    + ", ".join(f"{f:.0f}" for f in f_test)
                    + " Hz): the platform yaw moves neither the tool tip nor the platform "
                    "centre, so this test cannot see it"
                    if not near
                    else ""
                ),
            )
        )
    return claims


def _chirp_claims(pairs: list[dict[str, Any]], zeta: float) -> list[Claim]:
    """Thesis 4.3.1's chirp test of the smart link on the [E] link, and Table 5.1 (1x)."""
    claims = _identification_claims(
        "section 4.3.1",
        "chirp test",
        "a 0–1000 Hz chirp on a PZT actuator gives the link's natural frequencies",
        "the damping ratio is identified by matching the peaks of the measured FRF",
        pairs,
        f"the [E] link's damping ({100 * zeta:g} %) is the truth; the thesis's values are lost",
    )
    by_mode = sorted(pairs, key=lambda e: e["test_freq_hz"])
    for r, target in enumerate(TABLE_5_1_OMEGA):
        claims.append(
            Claim(
                ref=f"Table 5.1, tip mass 1x: omega_{r + 1}, from the chirp test",
                thesis=target,
                ours=2 * np.pi * by_mode[r]["test_freq_hz"] if r < len(by_mode) else None,
                unit="rad/s",
                tolerance=TABLE_5_1_TOL,
                relative=True,
                fitted=True,
                note="the [E] link dimensions were fitted to Table 5.1; identified from the "
                "virtual chirp of that link",
            )
        )
    return claims


def _img(name: str, alt: str) -> str:
    return f'<img src="{html.escape(name)}" alt="{html.escape(alt)}">'


def build(ctx: ReportContext) -> Section:
    """Build the section (``ctx.quick``: 2 s records and 3 hits instead of 8 s and 5)."""
    from flexpkm.ema import (
        MachineSetup,
        compare_modes,
        estimate_frf,
        identify_modes,
        simulate_machine_test,
        simulate_smartlink_test,
        update_damping,
        update_parameters,
    )
    from flexpkm.models import load_model, with_overrides
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.ema import fit_figure, plot_mac, plot_records

    model = load_model("prototype3", kind="pkm")
    truth = with_overrides(
        model,
        {"structure.servo_stiffness": TRUE_SERVO_STIFFNESS, "damping.zeta": TRUE_ZETA},
    )
    setup = MachineSetup("Home", points=("tcp", "C"))
    duration, n_hits = ctx.pick(DURATION), ctx.pick(N_HITS)
    test = simulate_machine_test(
        truth,
        setup,
        hits=[("tcp", "x"), ("tcp", "y"), ("tcp", "z")],
        n_hits=n_hits,
        duration=duration,
        noise=0.02,
        seed=1,
    )
    frf = estimate_frf(test.records)
    band = (2 * np.pi * BAND_HZ[0], 2 * np.pi * BAND_HZ[1])
    fit = identify_modes(frf, band)
    modes = fit.modes
    figures: list[str] = []
    parts: list[str] = []

    parts.append(
        "<p>A virtual hammer test as in thesis 3.2.3: hammer hits at the tool tip along x, "
        "y and z (a half-sine contact of 1 ms, peak force 100 N &plusmn; 20 %), triaxial "
        "accelerometers at the tool tip (node 1) and the platform centre (node 2), "
        f"{frf.n_averages} averaged hits per direction of {duration:g} s at 10 kHz"
        f"{' (quick report; the thesis used 8 s and 5 hits)' if ctx.quick else ''}, "
        "2 % sensor noise, H1 with a force window. The measured machine is prototype III "
        f"at Home with servo slides of {TRUE_SERVO_STIFFNESS:.3g} N/m and joint-dominated "
        f"modal damping {', '.join(f'{100 * z:g}' for z in TRUE_ZETA)} % by mode "
        "([E] stand-ins for a real machine); the model file locks the slides and has 3 % "
        "damping. The modal table comes from poly-reference LSCF over model orders 2-21 "
        "with the automatic stabilisation chart and LSFD, with no input but the band "
        f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz. At Home the machine is three-fold symmetric: its "
        "modes come in exactly repeated pairs, which the three hammer directions separate "
        "(two modes at one frequency in the table).</p>"
    )
    save_figure(fit_figure(fit), ctx.figure_path("ema_fit.png"))
    figures.append("ema_fit.png")
    parts.append(_img("ema_fit.png", "FRFs with the fit, coherence and stabilisation chart"))

    start = with_overrides(model, {"structure.servo_stiffness": START_SERVO_STIFFNESS})
    before = compare_modes(modes, setup.predict(model))
    up = update_parameters(start, modes, setup, {"structure.servo_stiffness": None})
    du = update_damping(up.model, modes, setup)
    after = du.after
    rows = []
    vs_truth = {e["test_mode"]: e for e in compare_modes(modes, test.truth).to_dict()["pairs"]}
    for e_b in before.to_dict()["pairs"]:
        t = e_b["test_mode"] - 1
        e_a = next((e for e in after.to_dict()["pairs"] if e["test_mode"] == t + 1), None)
        e_t = vs_truth.get(t + 1)
        rows.append(
            [
                t + 1,
                float(modes.freq_hz[t]),
                f"{100 * modes.zeta[t]:.2f}",
                "-"
                if e_t is None
                else f"{e_t['model_freq_hz']:.3f} / {100 * e_t['model_zeta']:.2f}",
                f"{e_b['model_freq_hz']:.2f} ({100 * e_b['freq_error']:+.2f} %)",
                f"{e_b['mac']:.3f}",
                "-"
                if e_a is None
                else f"{e_a['model_freq_hz']:.2f} ({100 * e_a['freq_error']:+.3f} %)",
                "-" if e_a is None else f"{100 * e_a['model_zeta']:.2f}",
            ]
        )
    parts.append("<h3>Identified modes against the model</h3>")
    parts.append(
        table_html(
            [
                "test mode",
                "f [Hz]",
                "zeta [%]",
                "machine f [Hz] / zeta [%]",
                "model file f [Hz] (error)",
                "MAC",
                "updated model f [Hz] (error)",
                "updated zeta [%]",
            ],
            rows,
            fmt="{:.3f}",
        )
    )
    unseen = before.to_dict()["unobserved_model_modes"]
    p = up.to_dict()["parameters"][0]
    parts.append(
        "<p>Pairs by MAC (a repeated model pair is compared as the subspace it spans) and "
        "frequency; 'machine' is the truth the virtual test was made from (paired the same "
        "way). Model modes in "
        "the band that no test mode paired with: "
        + (", ".join(f"{u['model_freq_hz']:.1f} Hz" for u in unseen) or "none")
        + " (the platform twist about the tool axis moves neither the tool tip nor the "
        "platform centre; modes of the columns hide in the 600 Hz cluster).</p>"
    )
    parts.append("<h3>Model update</h3>")
    parts.append(
        table_html(
            ["quantity", "start", "identified", "machine", "1 sigma", "identifiability"],
            [
                [
                    "structure.servo_stiffness [N/m]",
                    f"{p['start']:.4g}",
                    f"{p['value']:.5g}",
                    f"{TRUE_SERVO_STIFFNESS:.4g}",
                    f"{100 * p['std_rel']:.2f} %",
                    p["statement"],
                ]
            ],
        )
    )
    parts.append(
        f"<p>Least squares on the {up.after.n_pairs} paired frequencies (0.1 % a-priori "
        f"sigma, forward-difference sensitivities, {up.n_evaluations} FE solutions): the "
        f"identified slide stiffness is {100 * (p['value'] / TRUE_SERVO_STIFFNESS - 1):+.3f} % "
        "from the machine's. Then every paired mode takes the identified modal damping "
        f"(model modes {', '.join(str(m) for m in du.to_dict()['updated_modes'])}; a "
        "repeated pair's members both take it, unseen modes keep the file's 3 %): "
        "<code>damping.zeta</code> = ["
        + ", ".join(f"{z:.4f}" for z in du.zeta[:12])
        + ", ...]. <code>flexpkm ema update</code> writes the updated model file.</p>"
    )
    ax = plot_mac(after)
    save_figure(ax.figure, ctx.figure_path("ema_mac.png"))
    figures.append("ema_mac.png")
    parts.append(_img("ema_mac.png", "MAC of the test modes against the updated model"))
    claims = _claims(modes, vs_truth, after, float(p["value"]))

    # --- the smart link's chirp test (thesis 4.3.1) -----------------------------------
    link = load_model("smartlink", kind="smartlink")
    chirp = simulate_smartlink_test(
        link,
        n_averages=ctx.pick(CHIRP_AVERAGES),
        duration=ctx.pick(CHIRP_DURATION),
        noise=0.02,
        seed=3,
    )
    cfrf = estimate_frf(chirp.records, force_window_on=False, reject_double_hits=False)
    cfit = identify_modes(cfrf, (2 * np.pi * CHIRP_BAND_HZ[0], 2 * np.pi * CHIRP_BAND_HZ[1]))
    cpairs = compare_modes(cfit.modes, chirp.truth).to_dict()["pairs"]
    zeta = float(np.ravel(link.damping.zeta)[0])
    parts.append("<h3>The smart link's chirp test (section 4.3.1)</h3>")
    parts.append(
        "<p>A virtual periodic chirp of 0-1000 Hz on PZT actuator 1 of the smart link (model "
        f"<code>smartlink</code>, tip mass 1x, {100 * zeta:g} % modal damping), the three "
        f"sensor voltages recorded over {len(chirp.records)} periods of "
        f"{ctx.pick(CHIRP_DURATION):g} s with 2 % sensor noise, H1 without a force window, "
        f"identified over {CHIRP_BAND_HZ[0]:g}-{CHIRP_BAND_HZ[1]:g} Hz as above.</p>"
    )
    save_figure(plot_records(chirp.records[0]).figure, ctx.figure_path("ema_chirp.png"))
    figures.append("ema_chirp.png")
    parts.append(_img("ema_chirp.png", "chirp excitation and sensor voltages"))
    parts.append(
        table_html(
            ["test mode", "f [Hz]", "omega [rad/s]", "zeta [%]", "link f [Hz] / zeta [%]"],
            [
                [
                    e["test_mode"],
                    e["test_freq_hz"],
                    2 * np.pi * e["test_freq_hz"],
                    f"{100 * e['test_zeta']:.3f}",
                    f"{e['model_freq_hz']:.3f} / {100 * e['model_zeta']:.2f}",
                ]
                for e in cpairs
            ],
            fmt="{:.2f}",
        )
    )
    claims += _chirp_claims(cpairs, zeta)
    return Section(
        TITLE,
        "\n".join(parts),
        tuple(figures),
        claims=tuple(claims),
        reductions=(DURATION, N_HITS, CHIRP_DURATION, CHIRP_AVERAGES),
    )


__all__ = ["ORDER", "TITLE", "TRUE_SERVO_STIFFNESS", "TRUE_ZETA", "build", "distinct_hz"]

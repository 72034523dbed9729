"""Report section: a virtual hammer test of prototype III at Home and the model updated from it.

The "machine on the shop floor" is the prototype III model with two things the model file
does not know: servo-controlled radial slides of finite stiffness (the file locks them)
and joint-dominated modal damping that differs from the file's 3 %.  Its virtual hammer
test (hammer at the tool tip along x, y and z, triaxial accelerometers at the tool tip and
the platform centre) is identified without a human, compared with the model, and the
model is updated: the slide stiffness by least squares on the frequencies (thesis 6.2),
then the modal damping of every paired mode (thesis 3.2.3).  Every number comes from
:mod:`flexpkm.ema`.

References
----------
Thesis section 3.2.3 (hammer tests: 10 kHz, 8 s, 5 averages, 0-800 Hz; the FE model takes
the modal damping of the tests), section 6.2 (joint stiffness and damping from
experiments), Fig. 3.15 (prototype III at Home: 85 Hz, 157 Hz).
"""

from __future__ import annotations

import html

import numpy as np

from flexpkm.report import ReportContext, Section, table_html

ORDER = 90
TITLE = "Experimental modal analysis: a virtual hammer test of prototype III and the model update"

#: The machine the virtual test measures [E]: slide stiffness [N/m] and modal damping
#: (joint-dominated, 2-4.5 % by mode; thesis 3.2.3: ~90 % of machine-tool damping is
#: interfacial slip at the joints).
TRUE_SERVO_STIFFNESS = 2.0e7
TRUE_ZETA = [0.02, 0.02, 0.025, 0.035, 0.04, 0.04, 0.045]
#: Where the updating starts for the slide stiffness (the file has rigid slides) [N/m].
START_SERVO_STIFFNESS = 1.0e8
BAND_HZ = (20.0, 800.0)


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
        update_damping,
        update_parameters,
    )
    from flexpkm.models import load_model, with_overrides
    from flexpkm.plotting import save_figure
    from flexpkm.plotting.ema import fit_figure, plot_mac

    model = load_model("prototype3", kind="pkm")
    truth = with_overrides(
        model,
        {"structure.servo_stiffness": TRUE_SERVO_STIFFNESS, "damping.zeta": TRUE_ZETA},
    )
    setup = MachineSetup("Home", points=("tcp", "C"))
    duration, n_hits = (2.0, 3) if ctx.quick else (8.0, 5)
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
    return Section(TITLE, "\n".join(parts), tuple(figures))


__all__ = ["ORDER", "TITLE", "TRUE_SERVO_STIFFNESS", "TRUE_ZETA", "build"]

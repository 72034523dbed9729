"""The sped-up tuning chooses what the implementation before the speed-up chose (issue 10's
benchmark goal): the same design, the same certificate, the same reported attenuations.

The "before" numbers are ``tests/reference/robust_tuning_reference.json``, computed at main
25811d4 (the command is in ``tests/reference/robust_tuning_reference.py``).  The fast
estimates are the same arithmetic in the same order (real parts instead of complex
numbers, block by block), a controller asked for twice is served from a memo, so the
search takes the same path: the design agrees to rounding (1e-9 relative in the gains,
far inside the compass search's 1e-3 step), not only to the refinement tolerance.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.reference.robust_tuning_reference import cases, summary

REF = json.loads(
    (Path(__file__).parents[1] / "reference" / "robust_tuning_reference.json").read_text()
)


def _same(now: dict[str, Any], ref: dict[str, Any]) -> None:
    np.testing.assert_allclose(now["feedback_gains"], ref["feedback_gains"], rtol=1e-9, atol=1e-12)
    for key in ("objective_db", "joint_db", "template_margin", "dc_loop_gain"):
        assert now[key] == pytest.approx(ref[key], rel=1e-9, abs=1e-9), key
    assert now["best_alone_db"] == pytest.approx(ref["best_alone_db"], rel=1e-9, abs=1e-9)
    for key in ("rounds", "n_evaluations", "template_size", "gains"):
        assert now[key] == pytest.approx(ref[key], rel=1e-9), key
    # the certificate: the same verdicts on the same members, from the same eigenvalues
    assert now["stable_for_all_plants"] is ref["stable_for_all_plants"]
    assert now["sampled_stable"] is ref["sampled_stable"]
    np.testing.assert_allclose(now["spectral_radius"], ref["spectral_radius"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(now["modulus_margin"], ref["modulus_margin"], rtol=0, atol=1e-9)
    # every reported attenuation (refined peaks), sampled and continuous
    np.testing.assert_allclose(now["attenuation_db"], ref["attenuation_db"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        now["attenuation_cont_db"], ref["attenuation_cont_db"], rtol=0, atol=1e-9
    )


@pytest.mark.slow
@pytest.mark.parametrize("name", ["box_standard", "smartlink_modified"])
def test_tuned_design_is_the_one_before_the_speed_up(name: str) -> None:
    """Box/standard IRC with two template rounds and the smart-link set/modified IRC."""
    design = cases()[name]()
    _same(summary(design), REF[name])
    # the memo serves repeated controllers: fewer computed than asked for, never more
    assert 0 < design.n_computed <= design.n_evaluations


def test_fast_estimates_are_the_complex_loop() -> None:
    """The optimiser's real-arithmetic block kernel gives the closed-loop |P_y S|^2 and
    |1 + L|^2 of the complex loop ``L = -z^-1 C(z) P_m(z)`` (the plants' own ZOH
    frequency responses and the controller's), on every grid, for several controllers
    (the parabolic estimate of a margin below zero is clipped to zero)."""
    from flexpkm.control import IRCController, SampledLoop, TuningOptions, discretise, table51_box
    from flexpkm.control import robust as r
    from flexpkm.control.sampled import controller_frf

    loop, o = SampledLoop(), TuningOptions()
    gr = r._grids(table51_box().design_template(), loop, (1, 3), o)
    ctrls = [IRCController("standard-irc", k, p, -0.25) for k, p in ((200.0, 5.0), (900.0, 60.0))]
    ctrls.append(IRCController("modified-irc", 2100.0, 22.0, -0.25, 0.25))
    ds = [discretise(c, loop.fs_hz, o.method) for c in ctrls]
    b0 = np.array([float(d.b[0]) for d in ds])
    b1 = np.array([float(d.b[1]) for d in ds])
    a1 = np.array([float(d.a[1]) for d in ds])
    att, mm, ml = r._fast_coeffs(gr, b0, b1, a1)
    for fg, got in ((gr.fast_band, gr.ol_db[None] - att), (gr.fast_m, mm), (gr.fast_low, ml)):
        n, n_r, m = fg.w.shape
        w = fg.w.reshape(n, -1)
        pm, py = gr.sp.frf(w)
        for i, d in enumerate(ds):
            ret = 1.0 - controller_frf(d, w, loop.delay_samples) * pm
            if fg.py2 is not None:
                q = (np.abs(py / ret) ** 2).reshape(1, n * n_r, m)
                j = np.argmax(q, -1)
                want = r._parabola(fg.w.reshape(-1, m), r._gather(q, j), j, "max", r._db_power)
                np.testing.assert_allclose(got[i].ravel(), want.ravel(), rtol=0, atol=1e-9)
            else:
                q = (np.abs(ret) ** 2).reshape(1, n, m)
                j = np.argmin(q, -1)
                want = r._parabola(fg.w.reshape(-1, m), r._gather(q, j), j, "min")
                np.testing.assert_allclose(got[i] ** 2, np.maximum(want.ravel(), 0.0), rtol=1e-9)

"""Discretisation (section 5.4.2), sampled loop, SOS/C export (gcc vs scipy sosfilt)."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest
import scipy.signal as sig

from flexpkm.control import (
    IRCController,
    bessel_filter,
    closed_loop_frf,
    discrete_loop,
    discretise,
    export_c_header,
    export_json,
    sample_rate_warnings,
    table51_family,
)
from flexpkm.errors import InputError

CTRL = [
    IRCController("standard-irc", 2100.0, 22.0, -0.089),
    IRCController("resonance-shifted-irc", 2100.0, 22.0, -0.089, 0.26),
    IRCController("modified-irc", 2100.0, 22.0, -0.089, 0.26),
]


@pytest.mark.parametrize("method", ["tustin", "prewarp"])
@pytest.mark.parametrize("ctrl", CTRL, ids=[c.scheme for c in CTRL])
def test_discrete_matches_continuous_below_fs_over_10(ctrl: IRCController, method: str) -> None:
    fs = 4000.0
    d = discretise(ctrl, fs, method, prewarp_hz=300.0)
    w = 2 * np.pi * np.linspace(1.0, fs / 10, 300)
    hc = -ctrl.feedback_frf(w)
    hd = d.frf(w)
    # issue 5 acceptance: within 1 dB and 5 degrees below fs/10
    assert np.max(np.abs(20 * np.log10(np.abs(hd / hc)))) < 1.0
    assert np.max(np.abs(np.degrees(np.angle(hd / hc)))) < 5.0


def test_zoh_is_step_invariant() -> None:
    # ZOH lags by about half a sample (18 deg at fs/10), so it is checked by its defining
    # property instead: identical step response at the samples (Franklin et al. sec. 6.3)
    c = CTRL[1]
    d = discretise(c, 4000.0, "zoh")
    num, den = c.feedback_tf()
    t = np.arange(60) / 4000.0
    _, y = sig.step((-num, den), T=t)
    np.testing.assert_allclose(sig.lfilter(d.b, d.a, np.ones(60)), y, rtol=1e-9, atol=1e-9)


def test_zoh_lag_is_the_holds_half_sample() -> None:
    # The ZOH equivalent misses the 1 dB / 5 deg goal only by the hold's half-sample lag
    # e^{-i w T/2} (18 deg at fs/10; Franklin et al. sec. 6.3.1): with that lag put on the
    # continuous standard-IRC controller (strictly proper) it is within 1 dB and 5 deg
    # below fs/10.  For the shifted schemes (direct feed-through K) ZOH is further off,
    # which is why prewarped Tustin is the default.
    fs = 4000.0
    c = CTRL[0]
    w = 2 * np.pi * np.linspace(1.0, fs / 10, 300)
    ratio = discretise(c, fs, "zoh").frf(w) / (-c.feedback_frf(w) * np.exp(-0.5j * w / fs))
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 1.0
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 5.0
    raw = discretise(c, fs, "zoh").frf(w[-1:]) / -c.feedback_frf(w[-1:])
    assert np.degrees(np.angle(raw[0])) == pytest.approx(-18.0, abs=0.5)


def test_prewarp_is_exact_at_its_frequency() -> None:
    c = CTRL[0]
    d = discretise(c, 4000.0, "prewarp", prewarp_hz=800.0)
    w = np.array([2 * np.pi * 800.0])
    np.testing.assert_allclose(d.frf(w), -c.feedback_frf(w), rtol=1e-10)


@pytest.mark.parametrize("ctrl", CTRL, ids=[c.scheme for c in CTRL])
def test_default_prewarp_is_the_controllers_corner(ctrl: IRCController) -> None:
    """Issue 10 item 6: without prewarp_hz the prewarp frequency is the corner p_eq of
    K_fb (exact response there, the discrete pole within (p_eq T)^2 of exp(-p_eq T)); a
    prewarp at mode 3 (826 Hz) instead moves the pole (tan(w T/2)/(w T/2) = 1.17)."""
    fs = 4000.0
    d = discretise(ctrl, fs, "prewarp")
    corner = ctrl.p_eq / (2 * np.pi)
    assert d.prewarp_hz == pytest.approx(corner, rel=1e-12)
    w = np.array([ctrl.p_eq])
    np.testing.assert_allclose(d.frf(w), -ctrl.feedback_frf(w), rtol=1e-10)
    pole = float(np.roots(np.asarray(d.a))[0].real)
    exact = float(np.exp(-ctrl.p_eq / fs))
    assert abs(pole - exact) < (ctrl.p_eq / fs) ** 2
    far = discretise(ctrl, fs, "prewarp", prewarp_hz=826.0)
    pole_far = float(np.roots(np.asarray(far.a))[0].real)
    assert abs(pole_far - exact) > 10 * abs(pole - exact)


def test_bessel_filter_cutoff() -> None:
    b, a = bessel_filter(4, 2500.0)
    _, h = sig.freqs(b, a, worN=[2 * np.pi * 2500.0])
    assert 20 * np.log10(abs(h[0])) == pytest.approx(-3.0103, abs=1e-3)
    assert len(a) == 5


def test_discrete_loop_close_to_continuous_at_low_frequency() -> None:
    fam = table51_family()
    c = CTRL[0]
    d = discretise(c, 20000.0, "prewarp", prewarp_hz=826.0)
    loop = discrete_loop(d, fam, 0, delay_samples=0, aa_cutoff_hz=None)
    assert loop.stable
    w = 2 * np.pi * np.linspace(5, 400, 100)
    cont = closed_loop_frf(c, fam, w).closed_loop[0]
    np.testing.assert_allclose(np.abs(loop.frf(w)), np.abs(cont), rtol=0.05)


def test_delay_and_aa_filter_can_destabilise() -> None:
    fam = table51_family()
    hot = IRCController("standard-irc", 25000.0, 1e-3, -0.0873)
    assert np.all(closed_loop_frf(hot, fam).attenuation_db > -np.inf)
    d = discretise(hot, 4000.0, "prewarp", prewarp_hz=826.0)
    assert not all(discrete_loop(d, fam, i).stable for i in range(2))
    assert discrete_loop(d, fam, 0, delay_samples=0, aa_cutoff_hz=None).spectral_radius < (
        discrete_loop(d, fam, 0).spectral_radius
    )


def test_sample_rate_checks() -> None:
    fam = table51_family()
    with pytest.raises(InputError, match="2 x the highest targeted mode"):
        sample_rate_warnings(1500.0, fam, (1, 3))
    assert sample_rate_warnings(1500.0, fam, (1,)) == []
    assert sample_rate_warnings(4000.0, fam, (1, 3))  # warning: below 10 x 826 Hz
    with pytest.raises(InputError, match="method"):
        discretise(CTRL[0], 4000.0, "matched")


def test_json_export_roundtrip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    d = discretise(CTRL[2], 4000.0, "tustin")
    p = export_json(d, tmp_path / "ctrl.json")
    data = json.loads(p.read_text())
    x = np.random.default_rng(0).standard_normal(200)
    np.testing.assert_allclose(
        sig.sosfilt(np.array(data["sos"]), x), sig.lfilter(d.b, d.a, x), rtol=1e-9, atol=1e-12
    )
    assert data["fs_hz"] == 4000.0


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not available")
def test_c_header_compiles_and_matches_sosfilt(tmp_path) -> None:  # type: ignore[no-untyped-def]
    d = discretise(CTRL[1], 4000.0, "prewarp", prewarp_hz=826.0)
    export_c_header(d, tmp_path / "irc.h", name="irc")
    n = 400
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "irc.h"\n'
        "int main(void) { irc_state s; int k; irc_reset(&s);\n"
        f'  for (k = 0; k < {n}; ++k) printf("%.17g\\n", irc_step(&s, k == 0 ? 0.0 : 1.0));\n'
        "  return 0; }\n"
    )
    exe = tmp_path / "a.out"
    subprocess.run(
        ["gcc", "-std=c99", "-Wall", "-Werror", "-O2", "-o", str(exe), str(tmp_path / "main.c")],
        check=True,
        capture_output=True,
    )
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    y_c = np.array([float(v) for v in out.split()])
    x = np.ones(n)
    x[0] = 0.0
    np.testing.assert_allclose(y_c, sig.sosfilt(d.sos(), x), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("fs", [1e300, 1.0000001e7, float("inf"), float("nan"), 0.0, -4000.0])
def test_sample_rate_outside_0_to_1e7_hz_is_an_input_error(fs: float) -> None:
    # 1e300 Hz made scipy's bilinear fail with AttributeError (overflowed prewarping)
    from flexpkm.control import MAX_FS_HZ, SampledLoop, check_fs_hz
    from flexpkm.control.discrete import zoh_plant

    assert MAX_FS_HZ == 1e7
    fam = table51_family()
    with pytest.raises(InputError, match="fs_hz"):
        check_fs_hz(fs)
    with pytest.raises(InputError, match="fs_hz"):
        discretise(CTRL[0], fs, "prewarp", prewarp_hz=300.0)
    with pytest.raises(InputError, match="fs_hz"):
        sample_rate_warnings(fs, fam, [1, 3])
    with pytest.raises(InputError, match="fs_hz"):
        zoh_plant(fam, 0, fs)
    with pytest.raises(InputError, match="fs_hz"):
        SampledLoop(fs_hz=fs)


def test_sample_rate_at_the_bound_is_stable_and_close_to_continuous() -> None:
    # at 1e7 Hz the prewarped-Tustin controller equals the continuous one to round-off
    # far below fs (the bound keeps the discretisation meaningful, not merely finite)
    from flexpkm.control import MAX_FS_HZ

    d = discretise(CTRL[0], MAX_FS_HZ, "prewarp", prewarp_hz=300.0)
    w = 2 * np.pi * np.linspace(1.0, 1000.0, 50)
    np.testing.assert_allclose(d.frf(w), -CTRL[0].feedback_frf(w), rtol=1e-6)


@pytest.mark.parametrize("method", ["zoh", "tustin", "prewarp"])
def test_controller_off_discretises_to_zero(method: str) -> None:
    # k = 0 (the loop opened) crashed scipy's bilinear on the all-zero numerator
    d = discretise(CTRL[0].with_(k=0.0), 4000.0, method, prewarp_hz=300.0)
    assert not np.any(d.b)
    assert d.a[0] == 1.0
    assert np.all(np.abs(np.roots(d.a)) < 1.0)

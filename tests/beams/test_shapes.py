"""Tests of the named shape-function families and the vectorised mass-ratio sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from flexpkm.beams import SHAPES, LinkProperties, get_shape, shape_modes, shape_sweep
from flexpkm.errors import InputError
from flexpkm.models import load_model
from tests.reference.beams_loop_solver import plain_characteristic

UNIT = LinkProperties(1.0, 1.0, 1.0)
# Closed-form roots (Blevins 1979, Table 8-1, p. 108); pinned-free / pinned-mass carry one
# rigid rotation about the pin.
CLASSICAL = {
    "fixed-free": [1.875104069, 4.694091133, 7.854757438],
    "fixed-pinned": [3.926602312, 7.068582746],
    "fixed-fixed": [4.730040745, 7.853204624],
    "pinned-pinned": [math.pi, 2 * math.pi],
    "pinned-free": [3.926602312, 7.068582746],
    "pinned-fixed": [3.926602312, 7.068582746],
}


def test_registry() -> None:
    assert list(SHAPES) == [
        "pinned-free",
        "pinned-pinned",
        "pinned-fixed",
        "pinned-mass",
        "fixed-free",
        "fixed-pinned",
        "fixed-fixed",
        "fixed-mass",
    ]
    assert get_shape("pinned-mass").plane == "in-plane"
    assert get_shape("fixed-mass").plane == "out-of-plane"
    assert get_shape("fixed-mass").mass_dependent
    assert not get_shape("fixed-pinned").mass_dependent
    with pytest.raises(InputError, match="shape must be one of"):
        get_shape("fixed-banana")


@pytest.mark.parametrize("name", list(CLASSICAL))
def test_classical_families(name: str) -> None:
    ref = np.array(CLASSICAL[name])
    sw = shape_sweep(name, [0.0, 1.0, 50.0], n_modes=ref.size)
    np.testing.assert_allclose(sw.beta_l, np.tile(ref, (3, 1)), rtol=1e-9)
    assert sw.rigid_modes == (1 if name == "pinned-free" else 0)


def test_fixed_mass_ratio_one() -> None:
    # Cantilever with a tip mass equal to the beam mass: 1.247917 (Blevins Table 8-1 /
    # 1 + cos cosh + r lam (cos sinh - sin cosh) = 0).
    sw = shape_sweep("fixed-mass", [1.0], 3)
    assert sw.beta_l[0, 0] == pytest.approx(1.247917, abs=1e-6)
    m = shape_modes("fixed-mass", UNIT, 1.0, 0.0, 3)
    np.testing.assert_allclose(np.sqrt(m.omega), sw.beta_l[0], rtol=1e-12)


def test_limits() -> None:
    fixed_free = shape_sweep("fixed-free", [0.0], 4).beta_l[0]
    fixed_pinned = shape_sweep("fixed-pinned", [0.0], 4).beta_l[0]
    pinned_free = shape_sweep("pinned-free", [0.0], 4).beta_l[0]
    pinned_pinned = shape_sweep("pinned-pinned", [0.0], 4).beta_l[0]
    # r -> 0: the mass end becomes a free end
    fm = shape_sweep("fixed-mass", [0.0, 1e-10], 4).beta_l
    np.testing.assert_allclose(fm, np.tile(fixed_free, (2, 1)), rtol=1e-9)
    pm = shape_sweep("pinned-mass", [0.0, 1e-10], 4)
    np.testing.assert_allclose(pm.beta_l, np.tile(pinned_free, (2, 1)), rtol=1e-9)
    assert pm.rigid_modes == 1
    # r -> inf: the translation is locked; mode k tends to mode k-1 of the locked end and
    # the first fixed-mass mode to the static spring-mass value (3 / r)^(1/4)
    r = 1e10
    fm = shape_sweep("fixed-mass", [r], 4).beta_l[0]
    np.testing.assert_allclose(fm[1:], fixed_pinned[:3], rtol=1e-8)
    assert fm[0] == pytest.approx((3 / r) ** 0.25, rel=1e-6)
    pm = shape_sweep("pinned-mass", [r], 4).beta_l[0]
    np.testing.assert_allclose(pm, pinned_pinned, rtol=1e-8)


def test_monotone_in_mass_ratio() -> None:
    r = np.logspace(-3, 3, 300)
    for name in ("fixed-mass", "pinned-mass"):
        b = shape_sweep(name, r, 4).beta_l
        assert np.all(np.diff(b, axis=0) < 0)
        assert np.all(np.diff(b, axis=1) > 0)


@settings(max_examples=30)
@given(
    st.sampled_from(["fixed-mass", "pinned-mass"]),
    st.floats(1e-4, 1e4),
    st.sampled_from([0.0, 0.01, 0.3]),
)
def test_sweep_equals_general_solver(name: str, r: float, j: float) -> None:
    sw = shape_sweep(name, [r], 4, rotary_inertia_ratio=j)
    m = shape_modes(name, UNIT, r, j, 4)
    np.testing.assert_allclose(sw.beta_l[0], np.sqrt(m.omega), rtol=1e-11)
    assert sw.rigid_modes == m.rigid_modes


def test_sweep_equals_naive_brentq() -> None:
    r = np.logspace(-3, 2, 23)
    for name in ("fixed-mass", "pinned-mass"):
        sw = shape_sweep(name, r, 4)
        for i, ri in enumerate(r):
            for k in range(4):
                lam = sw.beta_l[i, k]

                def f(x: float, ri: float = float(ri), name: str = name) -> float:
                    return plain_characteristic(name, x, ri)

                ref = brentq(f, lam * 0.9999, lam * 1.0001, xtol=1e-14, rtol=1e-15)
                assert lam == pytest.approx(ref, rel=1e-11)


def test_rotary_inertia_lowers_frequencies() -> None:
    r = [0.1, 1.0, 10.0]
    for name in ("fixed-mass", "pinned-mass"):
        b0 = shape_sweep(name, r, 3).beta_l
        b1 = shape_sweep(name, r, 3, rotary_inertia_ratio=0.05).beta_l
        assert np.all(b1 < b0)


def test_mmt_link_against_thesis() -> None:
    # Thesis section 2.2.2: first fixed-pinned / fixed-fixed link modes 1170.3 / 1698.8 Hz.
    link = LinkProperties.from_model(load_model("mmt"))
    fp = shape_modes("fixed-pinned", link, n_modes=1).freq_hz[0]
    ff = shape_modes("fixed-fixed", link, n_modes=1).freq_hz[0]
    assert fp == pytest.approx(1170.3, rel=0.02)
    assert ff == pytest.approx(1698.8, rel=0.02)
    # Table 2.2's 205 GPa gives ~1.3 % more; 200 GPa (parameters.md note) reproduces them
    link200 = LinkProperties.from_model(load_model("mmt", ["materials.steel.youngs_modulus=200e9"]))
    fp = shape_modes("fixed-pinned", link200, n_modes=1).freq_hz[0]
    ff = shape_modes("fixed-fixed", link200, n_modes=1).freq_hz[0]
    assert fp == pytest.approx(1170.3, rel=1e-3)
    assert ff == pytest.approx(1698.8, rel=1e-3)


def test_link_properties_from_model() -> None:
    model = load_model("mmt")
    link = LinkProperties.from_model(model)
    assert link.mass == pytest.approx(model.link_mass, rel=1e-12)
    # tube 16/12 mm: I = pi/64 (D^4 - d^4)
    assert pytest.approx(205e9 * math.pi / 64 * (0.016**4 - 0.012**4), rel=1e-12) == link.EI
    sw = shape_sweep("fixed-mass", [model.mass_ratio], 2)
    rec = sw.records(link)[0]
    assert rec["shape"] == "fixed-mass"
    assert 2 * math.pi * rec["natural_freq_hz"][0] == pytest.approx(
        rec["beta_L"][0] ** 2 * math.sqrt(link.EI / (link.mass_per_length * 0.23**4))
    )


@pytest.mark.parametrize(
    "bad",
    [[-0.3], [float("nan")], [math.inf], [[1.0, 2.0]], "abc"],
)
def test_bad_mass_ratios(bad: object) -> None:
    with pytest.raises(InputError, match="mass_ratios"):
        shape_sweep("fixed-mass", bad)  # type: ignore[arg-type]


def test_bad_inputs() -> None:
    with pytest.raises(InputError, match="rotary_inertia_ratio"):
        shape_sweep("fixed-mass", [1.0], 2, rotary_inertia_ratio=-1.0)
    with pytest.raises(InputError, match="n_modes"):
        shape_sweep("fixed-mass", [1.0], 0)
    with pytest.raises(InputError, match="mass_ratio"):
        shape_modes("fixed-mass", UNIT, -1.0)
    with pytest.raises(InputError, match="shape"):
        shape_modes("nope", UNIT, 1.0)
    with pytest.raises(InputError, match="EI"):
        LinkProperties(1.0, float("nan"), 1.0)


@settings(max_examples=40)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=4))
def test_mass_ratio_validation_fuzz(values: list[float]) -> None:
    if all(math.isfinite(v) and 0 <= v <= 1e12 for v in values):
        sw = shape_sweep("fixed-mass", values, 1)
        assert sw.beta_l.shape == (len(values), 1)
        assert np.all(sw.beta_l > 0)
    else:
        with pytest.raises(InputError, match="mass_ratios"):
            shape_sweep("fixed-mass", values, 1)


def test_mass_families_satisfy_closed_form_frequency_equations() -> None:
    # Derived by hand from w = A sin bx + B sinh bx (pinned: w(0) = w''(0) = 0) with
    # w''(L) = 0 and EI w'''(L) = -omega^2 M w(L):
    #   sin(l) coth(l) - cos(l) + 2 r l sin(l) = 0          (pinned-mass)
    # and the cantilever with a tip mass (Blevins 1979, Table 8-1):
    #   1 + cos(l) cosh(l) + r l (cos(l) sinh(l) - sin(l) cosh(l)) = 0   (fixed-mass)
    r = np.array([0.01, 0.1, 1.0, 10.0, 100.0])
    pm = shape_sweep("pinned-mass", r, 4).beta_l
    fm = shape_sweep("fixed-mass", r, 4).beta_l

    def g_pm(lam: np.ndarray, rr: np.ndarray) -> np.ndarray:
        return np.sin(lam) / np.tanh(lam) - np.cos(lam) + 2 * rr * lam * np.sin(lam)

    def g_fm(lam: np.ndarray, rr: np.ndarray) -> np.ndarray:
        c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
        return (1 + c * ch + rr * lam * (c * sh - s * ch)) / (ch * (1 + rr * lam))

    rr = r[:, None]
    for g, lam in ((g_pm, pm), (g_fm, fm)):
        scale = 1 + 2 * rr * lam
        assert np.all(np.abs(g(lam, rr)) / scale < 1e-11)
        # and each is a simple root: the equation changes sign across it
        assert np.all(g(lam * (1 - 1e-6), rr) * g(lam * (1 + 1e-6), rr) < 0)


def test_sweep_methods_check_their_arguments() -> None:
    sw = shape_sweep("fixed-mass", [1.0], 2)
    with pytest.raises(InputError, match="link"):
        sw.freq_hz("mmt")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="mode"):
        sw.plot(UNIT, mode=2)
    ax = sw.plot(UNIT, mode=1, color="k")
    (line,) = ax.get_lines()
    np.testing.assert_array_equal(line.get_ydata(), sw.freq_hz(UNIT)[:, 1])
    assert line.get_label() == "fixed-mass" and line.get_color() == "k"
    with pytest.raises(InputError, match="beta_l"):
        UNIT.omega("x")

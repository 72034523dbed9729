"""Tests of the multi-segment Euler–Bernoulli solver against closed forms and invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexpkm.beams import Beam, EndCondition, Segment, solve_modes

E = EndCondition

# Roots beta L of the classical frequency equations (Blevins, Formulas for Natural
# Frequency and Mode Shape, 1979, Table 8-1, p. 108); fixed-free: 1 + cos cosh = 0,
# fixed-pinned: tan = tanh, fixed-fixed/free-free: cos cosh = 1, pinned-pinned: n pi,
# sliding-free: tan = -tanh, sliding-pinned: cos = 0 (values to 10 digits, checked by brentq).
CLASSICAL = {
    ("fixed", "free"): [1.875104069, 4.694091133, 7.854757438, 10.99554073],
    ("fixed", "pinned"): [3.926602312, 7.068582745, 10.21017612],
    ("fixed", "fixed"): [4.730040745, 7.853204624, 10.99560784],
    ("pinned", "pinned"): [math.pi, 2 * math.pi, 3 * math.pi],
    ("pinned", "free"): [3.926602312, 7.068582745, 10.21017612],
    ("free", "free"): [4.730040745, 7.853204624, 10.99560784],
    ("sliding", "free"): [2.365020372, 5.497803919, 8.639379829],
    ("sliding", "pinned"): [math.pi / 2, 3 * math.pi / 2, 5 * math.pi / 2],
}
RIGID = {("pinned", "free"): 1, ("free", "free"): 2, ("sliding", "free"): 1}


def uniform(left: EndCondition, right: EndCondition, L: float = 1.0) -> Beam:
    return Beam((Segment(L, 2.0, 3.0),), left, right)


def beta_l(beam: Beam, omega: np.ndarray) -> np.ndarray:
    s = beam.segments[0]
    return np.sqrt(omega) * (s.mass_per_length / s.EI) ** 0.25 * beam.length


@pytest.mark.parametrize(("left", "right"), list(CLASSICAL))
def test_classical_roots(left: str, right: str) -> None:
    ref = np.array(CLASSICAL[(left, right)])
    beam = uniform(getattr(E, left)(), getattr(E, right)(), L=0.7)
    modes = solve_modes(beam, ref.size)
    np.testing.assert_allclose(beta_l(beam, modes.omega), ref, rtol=2e-9)
    assert modes.rigid_modes == RIGID.get((left, right), 0)


def test_cantilever_twenty_modes() -> None:
    # exact roots of 1 + cos x cosh x = 0 approach (2n - 1) pi / 2 like 2 (-1)^(n+1) e^-x;
    # refine the asymptote by Newton on the scaled form sech x + cos x = 0 independently.
    beam = uniform(E.fixed(), E.free())
    modes = solve_modes(beam, 20)
    lam = beta_l(beam, modes.omega)
    ref = []
    for n in range(1, 21):
        x = (2 * n - 1) * math.pi / 2
        for _ in range(50):
            f = 1.0 / math.cosh(x) + math.cos(x)
            df = -math.tanh(x) / math.cosh(x) - math.sin(x)
            x -= f / df
        ref.append(x)
    np.testing.assert_allclose(lam, ref, rtol=1e-10)
    np.testing.assert_allclose(lam[:3], CLASSICAL[("fixed", "free")][:3], rtol=1e-9)


def test_tip_mass_ratio_one() -> None:
    # 1 + cos cosh + r lam (cos sinh - sin cosh) = 0 with r = M / (m L) = 1
    # (Blevins Table 8-1 case with tip mass): first root 1.247917.
    beam = Beam((Segment(1.0, 1.0, 1.0),), E.fixed(), E.with_mass(1.0))
    modes = solve_modes(beam, 3)
    lam = beta_l(beam, modes.omega)
    assert lam[0] == pytest.approx(1.247917, abs=1e-6)
    c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
    resid = (1 + c * ch + lam * (c * sh - s * ch)) / ch
    np.testing.assert_allclose(resid, 0.0, atol=1e-12)

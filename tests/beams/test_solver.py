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


# ---------------------------------------------------------------------------------------
# Invariants on random multi-segment beams with random end conditions
# ---------------------------------------------------------------------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from flexpkm.beams import assumed_mode_matrices, count_below  # noqa: E402
from tests.reference.beams_fe import fe_frequencies  # noqa: E402

_pos = st.floats(0.3, 3.0)
_segment = st.builds(Segment, _pos, _pos, _pos)
_spring = st.sampled_from([0.0, 5.0, 200.0, math.inf])
_inertia = st.sampled_from([0.0, 0.05, 0.7])
_end = st.builds(EndCondition, _spring, _spring, _inertia, _inertia)


def _end_spec(e: EndCondition) -> tuple[float, float, float, float]:
    return (e.translational_stiffness, e.rotational_stiffness, e.mass, e.rotary_inertia)


@settings(max_examples=30)
@given(st.lists(_segment, min_size=1, max_size=4), _end, _end)
def test_orthonormal_and_counted(
    segs: list[Segment], left: EndCondition, right: EndCondition
) -> None:
    beam = Beam(tuple(segs), left, right)
    modes = solve_modes(beam, 4)
    # orthonormality with end masses and inertias, K = diag(omega^2) with end springs
    mats = assumed_mode_matrices(modes, include_rigid=True)
    n = modes.rigid_modes + 4
    np.testing.assert_allclose(mats.mass, np.eye(n), atol=1e-9)
    w2 = np.concatenate((np.zeros(modes.rigid_modes), modes.omega**2))
    np.testing.assert_allclose(mats.stiffness, np.diag(w2), atol=1e-8 * w2.max())
    # every root sits where the Wittrick-Williams count steps
    for k, w in enumerate(modes.omega, start=modes.rigid_modes + 1):
        assert count_below(beam, w * (1 - 1e-7)) == k - 1
        assert count_below(beam, w * (1 + 1e-7)) == k
    assert np.all(np.diff(modes.omega) > 0)


@settings(max_examples=30)
@given(st.lists(_segment, min_size=1, max_size=3), _end, _end)
def test_boundary_and_interface_conditions(
    segs: list[Segment], left: EndCondition, right: EndCondition
) -> None:
    beam = Beam(tuple(segs), left, right)
    modes = solve_modes(beam, 3)
    L = beam.length
    D = modes.derivatives(np.array([0.0, L]))  # (4, 2, n)
    w2 = modes.omega**2
    scale = np.max(np.abs(modes.evaluate(np.linspace(0, L, 101))), axis=0)
    for j, (end, seg, sgn) in enumerate(((left, segs[0], 1.0), (right, segs[-1], -1.0))):
        w, dw, ddw, dddw = D[0, j], D[1, j], D[2, j], D[3, j]
        lam = np.sqrt(modes.omega) * (seg.mass_per_length / seg.EI) ** 0.25
        if end.w_locked:
            assert np.all(np.abs(w) <= 1e-9 * scale)
        else:
            # shear balance: +-EI w''' + (k_t - omega^2 M) w = 0
            res = sgn * seg.EI * dddw + (end.translational_stiffness - w2 * end.mass) * w
            assert np.all(np.abs(res) <= 1e-8 * seg.EI * lam**3 * scale)
        if end.theta_locked:
            assert np.all(np.abs(dw) <= 1e-9 * lam * scale)
        else:
            res = -sgn * seg.EI * ddw + (end.rotational_stiffness - w2 * end.rotary_inertia) * dw
            assert np.all(np.abs(res) <= 1e-8 * seg.EI * lam**2 * scale)
    # continuity of w, w', EI w'', EI w''' across interior boundaries
    xn = beam.x_nodes
    for i in range(1, beam.n_segments):
        a = modes.derivatives(np.array([xn[i] - 1e-13 * L]))[:, 0, :]
        b = modes.derivatives(np.array([xn[i]]))[:, 0, :]
        ei_l, ei_r = segs[i - 1].EI, segs[i].EI
        for d in range(4):
            fl = ei_l if d >= 2 else 1.0
            fr = ei_r if d >= 2 else 1.0
            ref = np.max(np.abs(fr * b[d])) + 1e-300
            np.testing.assert_allclose(fl * a[d], fr * b[d], atol=1e-7 * ref)


@pytest.mark.parametrize(
    ("segs", "left", "right", "n_rigid"),
    [
        # stepped cantilever with tip mass and inertia (smart-link-like)
        (
            [(0.2, 1.0, 1.0), (0.1, 3.0, 1.8), (0.3, 0.7, 0.9)],
            (math.inf, math.inf, 0.0, 0.0),
            (0.0, 0.0, 0.4, 0.02),
            0,
        ),
        # springs at both ends
        ([(0.5, 2.0, 1.0), (0.5, 1.0, 2.0)], (40.0, 3.0, 0.1, 0.0), (math.inf, 0.0, 0.0, 0.1), 0),
        # free-free stepped beam (two rigid modes)
        ([(0.4, 1.0, 1.0), (0.2, 5.0, 2.0), (0.4, 1.0, 1.0)], (0, 0, 0, 0), (0, 0, 0.3, 0), 2),
    ],
)
def test_stepped_beams_against_fe(
    segs: list[tuple[float, float, float]],
    left: tuple[float, float, float, float],
    right: tuple[float, float, float, float],
    n_rigid: int,
) -> None:
    beam = Beam(tuple(Segment(*s) for s in segs), EndCondition(*left), EndCondition(*right))
    modes = solve_modes(beam, 4)
    assert modes.rigid_modes == n_rigid
    err = {
        ne: fe_frequencies(segs, left, right, 4, n_rigid=n_rigid, elements_per_segment=ne)
        / modes.omega
        - 1.0
        for ne in (15, 30, 60)
    }
    # the FE model converges to the exact frequencies from above, like h^4
    assert np.all(np.abs(err[60]) < 1e-6)
    assert np.all(err[15] > 0)
    big = err[15] > 1e-6
    assert np.any(big)
    rate = err[15][big] / err[30][big]
    assert np.all((rate > 12) & (rate < 20)), rate


def test_rigid_shapes_normalised() -> None:
    beam = Beam((Segment(1.0, 1.0, 2.0),), E.free(), E.with_mass(0.5, 0.1))
    modes = solve_modes(beam, 2)
    assert modes.rigid_modes == 2
    x = np.array([0.0, 1.0])
    R = modes.rigid_shapes(x)
    # translation: constant; 1/sqrt(total mass)
    np.testing.assert_allclose(R[:, 0], 1 / math.sqrt(2.5))
    assert modes.rigid_shapes(x, 1)[0, 1] > 0


def test_sign_convention_and_shapes_api() -> None:
    beam = uniform(E.fixed(), E.free())
    modes = solve_modes(beam, 4)
    tip = modes.evaluate([beam.length])
    assert np.all(tip > 0)
    D = modes.derivatives(np.linspace(0, beam.length, 7))
    assert D.shape == (4, 7, 4)
    assert not D.flags.writeable
    np.testing.assert_array_equal(modes.evaluate(np.linspace(0, beam.length, 7), 2), D[2])
    d = modes.to_dict()
    assert d["rigid_modes"] == 0
    assert len(d["omega_rad_s"]) == 4
    # count_below on the result
    assert modes.count_below(modes.omega[2] * 1.000001) == 3
    assert modes.count_below(0.0) == 0
    # the figure: one curve per mode, phi along the beam, labelled with its frequency
    ax = modes.plot(n_points=11)
    lines = ax.get_lines()
    assert len(lines) == 4
    x = np.linspace(0, beam.length, 11)
    np.testing.assert_array_equal(lines[1].get_ydata(), modes.evaluate(x)[:, 1])
    assert f"{modes.freq_hz[1]:.4g} Hz" in lines[1].get_label()


def test_no_overflow_many_modes_long_stepped_beam() -> None:
    # 40 modes of a 3-segment beam: beta L per segment well above 100
    beam = Beam(
        (Segment(1.0, 1.0, 1.0), Segment(2.0, 1.5, 1.0), Segment(1.0, 1.0, 1.0)),
        E.fixed(),
        E.pinned(),
    )
    modes = solve_modes(beam, 40)
    assert np.all(np.isfinite(modes.omega))
    phi = modes.evaluate(np.linspace(0, beam.length, 301))
    assert np.all(np.isfinite(phi))
    mats = assumed_mode_matrices(modes)
    np.testing.assert_allclose(mats.mass, np.eye(40), atol=1e-8)


# ---------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [
        {"length": -1.0, "EI": 1.0, "mass_per_length": 1.0},
        {"length": float("nan"), "EI": 1.0, "mass_per_length": 1.0},
        {"length": 1.0, "EI": 0.0, "mass_per_length": 1.0},
        {"length": 1.0, "EI": 1.0, "mass_per_length": -2.0},
        {"length": 1.0, "EI": 1.0, "mass_per_length": math.inf},
        {"length": "1", "EI": 1.0, "mass_per_length": 1.0},
    ],
)
def test_bad_segment(kwargs: dict[str, object]) -> None:
    from flexpkm.errors import InputError

    with pytest.raises(InputError, match=next(k for k, v in kwargs.items() if v != 1.0)):
        Segment(**kwargs)  # type: ignore[arg-type]


def test_bad_end_and_beam() -> None:
    from flexpkm.errors import InputError

    with pytest.raises(InputError, match="mass"):
        EndCondition(mass=-1.0)
    with pytest.raises(InputError, match="mass"):
        EndCondition(mass=math.inf)
    with pytest.raises(InputError, match="rotary_inertia"):
        EndCondition.with_mass(1.0, float("nan"))
    with pytest.raises(InputError, match="translational_stiffness"):
        EndCondition(translational_stiffness=-math.inf)
    with pytest.raises(InputError, match="segments"):
        Beam((), E.free(), E.free())
    with pytest.raises(InputError, match="left"):
        Beam((Segment(1, 1, 1),), "fixed", E.free())  # type: ignore[arg-type]
    beam = uniform(E.fixed(), E.free())
    with pytest.raises(InputError, match="n_modes"):
        solve_modes(beam, 0)
    with pytest.raises(TypeError):
        solve_modes(beam, 2, tol=1)  # type: ignore[call-arg]
    modes = solve_modes(beam, 2)
    with pytest.raises(InputError, match="x must lie"):
        modes.evaluate([2.0])
    with pytest.raises(InputError, match="derivative"):
        modes.evaluate([0.5], 4)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_segment_validation_fuzz(v: float) -> None:
    from flexpkm.errors import InputError

    if math.isfinite(v) and v > 0:
        assert Segment(v, v, v).length == v
    else:
        with pytest.raises(InputError):
            Segment(v, 1.0, 1.0)


@pytest.mark.parametrize(
    ("segs", "left", "right"),
    [
        (
            [(0.2, 1.0, 1.0), (0.1, 3.0, 1.8), (0.3, 0.7, 0.9)],
            (math.inf,) * 2 + (0.0,) * 2,
            (0.0, 0.0, 0.4, 0.02),
        ),
        ([(0.5, 2.0, 1.0), (0.5, 1.0, 2.0)], (40.0, 3.0, 0.1, 0.0), (math.inf, 0.0, 0.0, 0.1)),
    ],
)
def test_count_matches_independent_fe_count(
    segs: list[tuple[float, float, float]],
    left: tuple[float, float, float, float],
    right: tuple[float, float, float, float],
) -> None:
    # The Wittrick-Williams count at trial frequencies equals the number of FE
    # eigenvalues below them (FE converged to 1e-6; trial points kept 1e-3 from roots).
    beam = Beam(tuple(Segment(*s) for s in segs), EndCondition(*left), EndCondition(*right))
    fe = fe_frequencies(segs, left, right, 8, elements_per_segment=40)
    trial = np.geomspace(fe[0] * 0.2, fe[-1] * 0.999, 60)
    trial = trial[np.min(np.abs(trial[:, None] / fe[None, :] - 1), axis=1) > 1e-3]
    for w in trial:
        assert count_below(beam, float(w)) == int(np.sum(fe < w))


def test_very_short_segments() -> None:
    # Smart-link-like layout with 0.5 mm gaps (lengths in mm): splitting a uniform beam
    # into such pieces must not change anything, and a stepped one must stay orthonormal
    # with every root passing the count check.
    mm = [20.5, 40.0, 0.5, 40.0, 0.5, 40.0, 20.5]
    tip = E.with_mass(0.0132, 7.6e-7)
    split = Beam(tuple(Segment(v * 1e-3, 2.0, 0.5) for v in mm), E.fixed(), tip)
    whole = Beam((Segment(sum(mm) * 1e-3, 2.0, 0.5),), E.fixed(), tip)
    np.testing.assert_allclose(solve_modes(split, 6).omega, solve_modes(whole, 6).omega, rtol=1e-12)
    stepped = Beam(
        tuple(Segment(v * 1e-3, 2.0 if i % 2 == 0 else 3.1, 0.5 if i % 2 == 0 else 0.8)
              for i, v in enumerate(mm)),
        E.fixed(),
        tip,
    )  # fmt: skip
    modes = solve_modes(stepped, 6)
    mats = assumed_mode_matrices(modes)
    np.testing.assert_allclose(mats.mass, np.eye(6), atol=1e-9)


def test_extended_precision_count_agrees_and_rescues_tiny_segments() -> None:
    from tests.reference.beams_loop_solver import count_below_mp

    # on ordinary beams (counted in double precision) the count equals the independent
    # extended-precision reference count
    rng = np.random.default_rng(7)
    for _ in range(10):
        segs = tuple(Segment(*rng.uniform(0.3, 3.0, 3)) for _ in range(int(rng.integers(1, 4))))
        beam = Beam(segs, E(5.0, math.inf, 0.3, 0.0), E(0.0, 0.0, 0.2, 0.05))
        for w in rng.uniform(0.1, 300.0, 10):
            assert count_below(beam, float(w)) == count_below_mp(beam, float(w))
    # a 0.6 um segment in a 0.16 m beam (double-precision count hopeless: (L/L_s)^3 ~ 1e16,
    # so the library counts in extended precision): the counts agree with the reference,
    # the beam solves with every root counted, and the frequencies approach those without it
    tip = E.with_mass(0.0132, 7.6e-7)
    for ls in (6e-7, 6e-8):
        segs = (Segment(0.05, 20.0, 0.5), Segment(0.06, 40.0, 1.2), Segment(ls, 20.0, 0.5),
                Segment(0.05, 40.0, 1.2))  # fmt: skip
        beam = Beam(segs, E.fixed(), tip)
        modes = solve_modes(beam, 4)
        ref = solve_modes(
            Beam((segs[0], segs[1], Segment(0.05 + ls, 40.0, 1.2)), E.fixed(), tip), 4
        )
        np.testing.assert_allclose(modes.omega, ref.omega, rtol=30 * ls / 0.16)
        for w in np.concatenate((modes.omega * (1 - 1e-6), modes.omega * (1 + 1e-6))):
            assert count_below(beam, float(w)) == count_below_mp(beam, float(w))


@pytest.mark.parametrize("k", [1e-20, 1e-40])
def test_near_rigid_modes_on_tiny_springs(k: float) -> None:
    # Translational springs k at both ends of a free-free beam: as k -> 0 the two lowest
    # modes are the rigid motions a + b x on the springs, omega^2 = eig(K_r, M_r) with
    # K_r = k [[2, L], [L, L^2]] and M_r the mass matrix of span{1, x} (relative error
    # O(k)).  Their omega^2 ~ 1e-20 of the static stiffness, far below double rounding of
    # the DSM: the count must still find them (and nothing else) below the first bending
    # mode.
    import scipy.linalg

    segs = (Segment(1.0, 1.0, 1.0), Segment(0.5, 2.0, 1.0))
    beam = Beam(segs, E(k, 0.0), E(k, 0.0))
    modes = solve_modes(beam, 3)
    assert modes.rigid_modes == 0
    L = beam.length
    m0 = 1.0 * 1.0 + 1.0 * 0.5
    m1 = (1.0**2 - 0.0) / 2 + (1.5**2 - 1.0**2) / 2
    m2 = (1.0**3) / 3 + (1.5**3 - 1.0**3) / 3
    w2 = scipy.linalg.eigh(
        k * np.array([[2.0, L], [L, L * L]]), np.array([[m0, m1], [m1, m2]]), eigvals_only=True
    )
    np.testing.assert_allclose(modes.omega[:2], np.sqrt(w2), rtol=1e-9)
    free_free = solve_modes(Beam(segs, E.free(), E.free()), 1)
    assert modes.omega[2] == pytest.approx(free_free.omega[0], rel=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"rtol": -1.0}, "rtol"),
        ({"rtol": "x"}, "rtol"),
        ({"rtol": 1e-2}, "rtol"),
        ({"max_bisections": 0}, "max_bisections"),
        ({"max_bisections": 2.5}, "max_bisections"),
        ({"check_count": "no"}, "check_count"),
    ],
)
def test_bad_solver_options(kwargs: dict[str, object], needle: str) -> None:
    from flexpkm.errors import InputError

    beam = uniform(E.fixed(), E.free())
    with pytest.raises(InputError, match=needle):
        solve_modes(beam, 2, **kwargs)  # type: ignore[arg-type]


def test_solver_options_keep_the_roots() -> None:
    # a looser final bracket moves the roots by at most that width; skipping the count
    # check changes nothing on an ordinary beam
    beam = Beam((Segment(0.4, 1.0, 1.0), Segment(0.6, 2.0, 1.5)), E.fixed(), E.with_mass(0.3))
    ref = solve_modes(beam, 5).omega
    np.testing.assert_array_equal(solve_modes(beam, 5, check_count=False).omega, ref)
    loose = solve_modes(beam, 5, rtol=1e-6, max_bisections=50).omega
    np.testing.assert_allclose(loose, ref, rtol=1e-6)


def test_bad_count_and_dsm_arguments() -> None:
    from flexpkm.beams import dynamic_stiffness
    from flexpkm.errors import InputError

    beam = uniform(E.fixed(), E.free())
    for bad in (float("nan"), math.inf, "1"):
        with pytest.raises(InputError, match="omega"):
            count_below(beam, bad)  # type: ignore[arg-type]
        with pytest.raises(InputError, match="omega"):
            dynamic_stiffness(beam, bad)  # type: ignore[arg-type]
    assert count_below(beam, -1.0) == 0
    with pytest.raises(InputError, match="omega"):
        dynamic_stiffness(beam, -1.0)
    with pytest.raises(InputError, match="subdivide"):
        dynamic_stiffness(beam, 1.0, subdivide=0)
    with pytest.raises(InputError, match="beam"):
        count_below("beam", 1.0)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="include_rigid"):
        assumed_mode_matrices(solve_modes(beam, 1), include_rigid="yes")  # type: ignore[arg-type]


@pytest.mark.parametrize("L", [1e-9, 1e-3, 1e4, 1e13, 1e30])
def test_frequency_parameters_are_unit_free(L: float) -> None:
    # beta L depends only on the non-dimensional end data (k_t L^3 / EI, k_r L / EI,
    # M / (m L), J / (m L^3)), not on the units: the same beams at very different lengths
    # give the same beta L and the same rigid-mode count.  Pins the scale-free rank test of
    # the rigid-body constraints: with rows [1, x_end] and a rank tolerance ~ 1e-12 L, the
    # clamped end of a 1e13 m beam counted as free (two rigid modes too many).
    EI, m = 3.0 * L**2, 2.0

    def ends(kt: float, kr: float, M: float, J: float, Lb: float, EIb: float, mb: float) -> E:
        # end with non-dimensional data (kt, kr, M, J) on a beam (Lb, EIb, mb)
        return E(kt * EIb / Lb**3, kr * EIb / Lb, M * mb * Lb, J * mb * Lb**3)

    cases = [
        ((math.inf, math.inf, 0, 0), (0, 0, 0, 0), 0),
        ((math.inf, 0, 0, 0), (0, 0, 0.5, 0.01), 1),
        ((0, 0, 0, 0), (0, 0, 0, 0), 2),
        ((40.0, 3.0, 0, 0), (0, 0, 0.2, 0), 0),
    ]
    for left, right, n_rigid in cases:
        lams = []
        for Lb, EIb, mb in ((1.0, 3.0, 2.0), (L, EI, m)):
            beam = Beam.uniform(Lb, EIb, mb, ends(*left, Lb, EIb, mb), ends(*right, Lb, EIb, mb))
            modes = solve_modes(beam, 3)
            assert modes.rigid_modes == n_rigid
            lams.append(np.sqrt(modes.omega * Lb**2 / math.sqrt(EIb / mb)))
        np.testing.assert_allclose(lams[1], lams[0], rtol=1e-10)


def test_absurd_scales_are_rejected() -> None:
    from flexpkm.errors import InputError

    for seg in (Segment(1e-100, 1.0, 1.0), Segment(1e300, 1.0, 1.0), Segment(1e25, 1e-30, 1.0)):
        with pytest.raises(InputError, match="rescale the units"):
            solve_modes(Beam((seg,), E.fixed(), E.free()), 2)


@pytest.mark.parametrize("soft", [1e-7, 1e-10, 1e-13])
def test_near_coincident_pairs_against_transfer_matrix(soft: float) -> None:
    # Two clamped halves joined by a short, very soft and light segment: the modes come in
    # pairs (in phase / out of phase) split by ~soft, down to ~1e-9 relative.  Every root
    # must be found once: each agrees with an independent extended-precision
    # transfer-matrix root, and that determinant changes sign across each root with the
    # same sign just above a root as just below the next (no member of a pair skipped).
    import mpmath

    from tests.reference.beams_fe import transfer_matrix_characteristic as tm

    segs = [(1.0, 1.0, 1.0), (0.01, soft, 1e-9), (1.0, 1.0, 1.0)]
    fixed = (math.inf, math.inf, 0.0, 0.0)
    beam = Beam(tuple(Segment(*s) for s in segs), E.fixed(), E.fixed())
    modes = solve_modes(beam, 6)
    w = modes.omega
    split = (w[1::2] - w[::2]) / w[::2]
    assert np.all(split > 0) and split.min() < 1e5 * soft  # really near-coincident

    def f(x: float) -> object:
        return tm(segs, fixed, fixed, x)

    delta = 0.01 * split.min()
    signs = [
        (mpmath.sign(f(v * (1 - delta))), mpmath.sign(f(v * (1 + delta)))) for v in w
    ]  # fmt: skip
    for k, (below, above) in enumerate(signs):
        assert below * above < 0, k
        if k + 1 < len(signs):
            assert above == signs[k + 1][0], k
    for v, (below, _) in zip(w, signs, strict=True):
        a, b = v * (1 - delta), v * (1 + delta)  # bisection of the reference's sign change
        for _ in range(60):
            mid = 0.5 * (a + b)
            if mpmath.sign(f(mid)) == below:
                a = mid
            else:
                b = mid
        assert 0.5 * (a + b) == pytest.approx(v, rel=1e-12)
    # the two shapes of each pair are distinct and mass-orthonormal (an unequilibrated
    # null vector mixed them: |M - I| ~ 1 at a 1e-9 split)
    mats = assumed_mode_matrices(modes)
    np.testing.assert_allclose(mats.mass, np.eye(6), atol=1e-5)
    np.testing.assert_allclose(mats.stiffness, np.diag(w**2), atol=1e-5 * w[-1] ** 2)


@pytest.mark.parametrize(
    ("segs", "left", "right"),
    [
        # very short, very stiff segment in a pinned-free beam (one rigid rotation)
        ([(0.5, 1.0, 1.0), (1e-6, 1e12, 1.0), (0.5, 1.0, 1.0)], (math.inf, 0, 0, 0), (0, 0, 0, 0)),
        # huge end masses at both ends of a free-free stepped beam (two rigid modes)
        ([(1.0, 1.0, 1.0), (0.3, 2.0, 3.0)], (0, 0, 1e8, 0), (0, 0, 1e8, 1.0)),
        # stiff and soft rotational springs at pinned ends
        ([(1.0, 1.0, 1.0), (0.5, 3.0, 2.0)], (math.inf, 1e8, 0, 0), (math.inf, 1e-3, 0, 0)),
    ],
)
def test_hard_cases_against_transfer_matrix(
    segs: list[tuple[float, float, float]],
    left: tuple[float, float, float, float],
    right: tuple[float, float, float, float],
) -> None:
    # Ten flexible modes of beams where a double-precision FE reference is itself
    # ill-conditioned: each root brackets a sign change of the independent
    # extended-precision transfer-matrix determinant (to 1e-10 relative), and the sign
    # just above a root equals the sign just below the next one (no single root skipped
    # in between; the solver's own Wittrick-Williams check guards against the rest).
    import mpmath

    from tests.reference.beams_fe import transfer_matrix_characteristic as tm

    beam = Beam(tuple(Segment(*s) for s in segs), EndCondition(*left), EndCondition(*right))
    modes = solve_modes(beam, 10)
    signs = [
        tuple(mpmath.sign(tm(segs, left, right, v * (1 + d))) for d in (-1e-10, 1e-10))
        for v in modes.omega
    ]
    for k, (below, above) in enumerate(signs):
        assert below * above < 0, k
        if k + 1 < len(signs):
            assert above == signs[k + 1][0], k
    # and nothing between 0 and the first root (rigid modes sit at 0 exactly)
    lowest = modes.omega[0]
    grid = lowest * np.geomspace(1e-3, 1 - 1e-10, 40)
    assert all(mpmath.sign(tm(segs, left, right, g)) == signs[0][0] for g in grid)
    # rigid and flexible shapes orthonormal with the end masses, K = diag(omega^2)
    mats = assumed_mode_matrices(modes, include_rigid=True)
    n = modes.rigid_modes + 10
    w2 = np.concatenate((np.zeros(modes.rigid_modes), modes.omega**2))
    np.testing.assert_allclose(mats.mass, np.eye(n), atol=1e-9)
    np.testing.assert_allclose(mats.stiffness, np.diag(w2), atol=1e-11 * w2.max())

"""Modal analysis of FE models: invariants, Sturm counts, damping, energies, MAC.

References: generalised symmetric eigenproblem identities (Phiᵀ M Phi = I, Phiᵀ K Phi =
diag(omega^2)); Sylvester's law of inertia (Sturm count, Bathe 1996 section 11.4.3);
dimensional analysis (omega ~ sqrt(E)); Rayleigh damping ratios
zeta_r = alpha/(2 omega_r) + beta omega_r / 2 (Chopra, Dynamics of Structures, 4th ed.,
eq. 11.4.4); MAC (Allemang 2003).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from hypothesis import given, settings
from hypothesis import strategies as st

from flexpkm.analysis.modal import mac, modal_analysis, sturm_count
from flexpkm.beams import Beam, EndCondition, Segment, solve_modes
from flexpkm.errors import InputError, RootCountError
from flexpkm.fem import (
    Element,
    Frame,
    Material,
    PointMass,
    Support,
    assemble,
    circular_tube,
    rectangle,
)
from tests.fem._helpers import FLAT, STEEL, member, random_frame

SEEDS = st.integers(0, 10_000)
EIGSH: dict[str, Any] = {"dense_below": 0}  # the sparse shift-invert path on small models


@settings(max_examples=25)
@given(SEEDS, st.booleans())
def test_orthonormality_and_sturm_count_on_random_frames(seed: int, sparse: bool) -> None:
    fe = assemble(random_frame(seed))
    modes = modal_analysis(fe, 8, **(EIGSH if sparse else {}))
    Phi = modes.shapes
    assert Phi.shape == (fe.n_dof, modes.n_modes)
    np.testing.assert_allclose(Phi.T @ (fe.M @ Phi), np.eye(modes.n_modes), atol=1e-9)
    kk = Phi.T @ (fe.K @ Phi)
    np.testing.assert_allclose(kk, np.diag(modes.omega**2), atol=1e-8 * modes.omega[-1] ** 2)
    assert modes.sturm_checked
    # the count below a shift in the gap after the last mode equals the modes found
    lam = np.concatenate([np.zeros(modes.rigid_modes), modes.omega**2])
    full = sla.eigh(fe.K.toarray(), fe.M.toarray(), eigvals_only=True)
    k = lam.size
    shift = 0.5 * (full[k - 1] + full[k])
    # complete_clusters never cuts a repeated eigenvalue: the cut is always in a gap
    assert full[k] - full[k - 1] > 1e-6 * full[k]
    assert sturm_count(fe.K, fe.M, shift) == k
    assert sturm_count(fe.K, fe.M, shift, method="dense") == k
    # rigid-body/mechanism count agrees with the dense spectrum
    # (round-off leaves zero modes near 1e-16 of the largest eigenvalue)
    assert modes.rigid_modes == int(np.sum(full < 1e-12 * full[-1]))
    np.testing.assert_allclose(
        modes.omega**2, full[modes.rigid_modes : k], rtol=1e-8, atol=1e-8 * full[k - 1]
    )


def _dropping(solver: Any, j: int, *, ascending: bool) -> Any:
    """Wrap a scipy eigensolver so that it silently loses the ``j``-th lowest mode.

    ``scipy.linalg.eigh`` (dense path, shift-invert: the largest ``mu`` is the lowest mode)
    returns ascending ``mu``; ``eigsh`` in shift-invert mode the pairs in any order."""

    def wrapped(*args: Any, **kwargs: Any) -> tuple[np.ndarray, np.ndarray]:
        lam, vec = solver(*args, **kwargs)
        order = np.argsort(lam)
        drop = order[j] if ascending else order[::-1][j]
        keep = np.delete(np.arange(lam.size), drop)
        return lam[keep], vec[:, keep]

    return wrapped


@pytest.mark.parametrize("dense", [False, True])
def test_sturm_check_catches_a_missed_mode(monkeypatch: pytest.MonkeyPatch, dense: bool) -> None:
    """An eigensolver that skips a mode must be caught by the Sturm count (the 'no mode
    missed' guarantee), on the sparse Lanczos path and on the dense path."""
    fe = assemble(random_frame(5))
    dense_below = 10_000 if dense else 0
    good = modal_analysis(fe, 6, dense_below=dense_below)
    assert good.sturm_checked
    module, name = (sla, "eigh") if dense else (spla, "eigsh")
    faulty = _dropping(getattr(module, name), 2, ascending=not dense)
    monkeypatch.setattr(module, name, faulty)
    with pytest.raises(RootCountError, match="Sturm count"):
        modal_analysis(fe, 6, dense_below=dense_below)
    # with the check switched off the hole goes unnoticed (so the check is what caught it)
    holed = modal_analysis(fe, 6, dense_below=dense_below, check=False)
    assert not holed.sturm_checked
    assert holed.omega[2] > 1.01 * good.omega[2]


def test_lanczos_modes_do_not_depend_on_what_ran_before() -> None:
    """The same model gives bit-identical modes whatever ran before it in the process.

    Pins the start vector of the Lanczos (``eigsh``) path: ARPACK's own default start
    draws from a process-wide generator, and the converged pairs (and every FRF built on
    them) then moved at the ~1e-11 level from one call to the next."""
    fe = assemble(random_frame(7))
    first = modal_analysis(fe, 8, dense_below=0)
    # advance ARPACK's internal generator (an eigsh call without a start vector)
    spla.eigsh(fe.K, k=3, M=fe.M, sigma=-1.0, which="LM")
    second = modal_analysis(fe, 8, dense_below=0)
    np.testing.assert_array_equal(second.omega, first.omega)
    np.testing.assert_array_equal(second.shapes, first.shapes)


@settings(max_examples=15)
@given(SEEDS, st.sampled_from([0.3, 3.0, 100.0]))
def test_scaling_youngs_modulus_scales_frequencies_by_sqrt(seed: int, s: float) -> None:
    """omega ~ sqrt(E): every stiffness (members and joint springs) scaled by s (no power
    of two: those scale every floating-point operation exactly and prove little)."""
    w1 = modal_analysis(assemble(random_frame(seed)), 6).omega
    w2 = modal_analysis(assemble(random_frame(seed, e_scale=s)), 6).omega
    np.testing.assert_allclose(w2, np.sqrt(s) * w1, rtol=1e-8)


def test_free_free_and_mechanisms_by_shift_invert() -> None:
    fe = assemble(member(0.5, left="free", right="free"))
    modes = modal_analysis(fe, 6, **EIGSH)
    assert modes.rigid_modes == 6 and modes.sturm_checked
    ref = modal_analysis(fe, 6, dense_below=10_000)
    np.testing.assert_allclose(modes.omega, ref.omega, rtol=1e-9)


def test_repeated_frequencies_of_a_round_member_pass_the_check() -> None:
    """y/z bending pairs of a round tube are exactly degenerate; the Sturm shift must not
    fall between the two members of a pair, and by default a pair is never cut."""
    tube = circular_tube(0.02, 0.015)
    fe = assemble(member(0.5, section=tube))
    for n in (1, 2, 3, 4, 5, 6, 7):  # cut the spectrum at every position of a pair
        for dense_below in (0, 10_000):
            modes = modal_analysis(fe, n, dense_below=dense_below)
            assert modes.sturm_checked
            w = modes.omega
            assert modes.n_modes in (n, n + 1)
            if modes.n_modes == n + 1:  # completed a pair cut at n
                assert w[-1] - w[-2] <= 1e-6 * w[-1]
            exact_n = modal_analysis(fe, n, dense_below=dense_below, complete_clusters=False)
            assert exact_n.n_modes == n
            np.testing.assert_allclose(exact_n.omega, w[:n], rtol=1e-10)


def test_mode_shapes_match_exact_beam_shapes_by_mac() -> None:
    L = 0.5
    frame = member(L, theory="euler-bernoulli")
    fe = assemble(frame)
    modes = modal_analysis(fe, 12)
    _, _, direction = fe.energies(modes.shapes)
    sel = np.flatnonzero(direction[1] > 0.99 * direction.sum(axis=0))[:3]
    # transverse displacement uy of every mesh node, ordered along x
    x = fe.coordinates[0]
    order = np.argsort(x)
    rows = 6 * order + 1
    fe_shapes = fe.expand(modes.shapes[:, sel])[rows]
    beam = Beam(
        (Segment(L, STEEL.youngs_modulus * FLAT.iz, STEEL.density * FLAT.area),),
        EndCondition.fixed(),
        EndCondition.free(),
    )
    exact = solve_modes(beam, 3).evaluate(x[order])
    m = mac(fe_shapes, exact)
    assert np.all(np.diag(m) > 0.9999), np.diag(m)
    # unweighted MACs of distinct modes are not zero (nodal sampling is not M-orthogonal),
    # but they must equal those of the exact shapes sampled at the same points
    np.testing.assert_allclose(m, mac(exact, exact), atol=1e-3)
    # self-MAC with the mass matrix is the identity
    np.testing.assert_allclose(
        mac(modes.shapes, modes.shapes, fe.M), np.eye(modes.n_modes), atol=1e-9
    )


def test_energy_fractions_identify_the_flexible_part() -> None:
    """A slender column carrying a heavy, stiff block: mode 1 strains the column and moves
    the block."""
    X = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 1.2]])
    frame = Frame(
        X,
        elements=(
            Element((0, 1), circular_tube(0.02, 0.0), STEEL, group="column"),
            Element((1, 2), rectangle(0.2, 0.2), STEEL, group="block"),
        ),
        point_masses=(PointMass(2, 5.0, group="tool"),),
        supports=(Support(0),),
    )
    fe = assemble(frame)
    modes = modal_analysis(fe, 4)
    np.testing.assert_allclose(modes.strain_energy.sum(axis=0), 1.0)
    np.testing.assert_allclose(modes.kinetic_energy.sum(axis=0), 1.0)
    np.testing.assert_allclose(modes.direction.sum(axis=0), 1.0)
    assert modes.dominant_group[0] == "column"
    assert modes.strain_energy[modes.groups.index("column"), 0] > 0.99
    ke = dict(zip(modes.groups, modes.kinetic_energy[:, 0], strict=True))
    assert ke["block"] + ke["tool"] > 0.8
    assert modes.dominant_direction[0] in ("x", "y")
    assert modes.dominant_direction[:2] != ("x", "x")  # the sway pair is x and y
    json.dumps(modes.to_dict())


def test_damping_options() -> None:
    fe = assemble(member(0.5))
    modes = modal_analysis(fe, 5)
    np.testing.assert_allclose(modes.zeta, 0.02)  # the frame default
    z = modal_analysis(fe, 5, zeta=[0.01, 0.02]).zeta
    np.testing.assert_allclose(z, [0.01, 0.02, 0.02, 0.02, 0.02])  # last value repeats
    a, b = 5.0, 2e-6
    r = modal_analysis(fe, 5, rayleigh=(a, b))
    np.testing.assert_allclose(r.zeta, a / (2 * r.omega) + b * r.omega / 2)
    np.testing.assert_allclose(modes.with_damping(rayleigh=(a, b)).zeta, r.zeta)
    with pytest.raises(InputError, match="zeta must be < 1"):
        modal_analysis(fe, 3, zeta=1.5)
    with pytest.raises(InputError, match="either zeta or rayleigh"):
        modal_analysis(fe, 3, zeta=0.1, rayleigh=(1.0, 0.0))
    with pytest.raises(InputError, match="zeta"):
        modal_analysis(fe, 3, zeta=-0.1)


def test_results_are_read_only_and_arguments_untouched() -> None:
    fe = assemble(member(0.5))
    K0 = fe.K.toarray().copy()
    modes = modal_analysis(fe, 3)
    with pytest.raises(ValueError, match="read-only"):
        modes.omega[0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        modes.shapes[0, 0] = 0.0
    np.testing.assert_array_equal(fe.K.toarray(), K0)


def test_n_modes_capped_at_available() -> None:
    frame = Frame(
        np.array([[0.0, 0.3], [0.0, 0.0], [0.0, 0.0]]),
        elements=(Element((0, 1), circular_tube(0.02, 0.0), Material(200e9, 7850.0), n_sub=1),),
        supports=(Support(0),),
    )
    modes = modal_analysis(assemble(frame), 50)
    assert modes.n_modes == 6  # one element, one free node


@settings(max_examples=10)
@given(SEEDS)
def test_group_energies_add_up_to_modal_energies(seed: int) -> None:
    """Sum over groups of phiᵀ K_g phi is omega^2 and of phiᵀ M_g phi is 1 (nothing lost
    between element stacks, point masses, joint and support springs)."""
    fe = assemble(random_frame(seed))
    modes = modal_analysis(fe, 6)
    strain, kinetic, direction = fe.energies(modes.shapes)
    np.testing.assert_allclose(strain.sum(axis=0), modes.omega**2, rtol=1e-9)
    np.testing.assert_allclose(kinetic.sum(axis=0), 1.0, rtol=1e-9)
    # translational blocks are principal submatrices of M: non-negative forms (their sum is
    # not bounded by 1, the translation-rotation coupling of M is left out)
    assert np.all(direction >= -1e-12)


def test_mode_plot_and_nodal_displacements(tmp_path: Path) -> None:
    from flexpkm.fem import frame_from_model
    from flexpkm.models import load_model
    from flexpkm.plotting import save_figure

    fe = assemble(frame_from_model(load_model("portal_frame", kind="frame")))
    modes = modal_analysis(fe, 3)
    U = modes.nodal_displacements(0)
    assert U.shape == (3, fe.n_mesh_nodes)
    np.testing.assert_allclose(U[:, :5][:, [0, 4]], 0.0)  # clamped feet A and E
    ax = modes.plot(0)
    save_figure(ax.figure, tmp_path / "mode.png")
    assert (tmp_path / "mode.png").stat().st_size > 0
    with pytest.raises(InputError, match="mode must be in 0..2"):
        modes.nodal_displacements(3)


@pytest.mark.parametrize("name", ["mmt", "prototype2", "prototype3"])
def test_machine_frequencies_scale_with_sqrt_of_every_stiffness(name: str) -> None:
    """Every Young's modulus and every spring of a machine model file times s = 3 (not a
    power of two, which would scale bit-exactly): every frequency times sqrt(3).  Catches a
    stiffness hidden in the machine builder that the model file does not control."""
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model, with_overrides

    s = 3.0
    model = load_model(name, kind="pkm")
    st_ = model.structure
    assert st_ is not None
    keys = {
        f"materials.{k}.youngs_modulus": v.youngs_modulus * s for k, v in model.materials.items()
    }
    for f in (
        "rail_stiffness",
        "rail_rotational_stiffness",
        "servo_stiffness",
        "revolute_stiffness",
    ):
        v = getattr(st_, f)
        if v is not None:
            keys[f"structure.{f}"] = v * s
    scaled = with_overrides(model, keys)
    for config in (model.configurations[0].name, model.configurations[-1].name):
        w1 = modal_analysis(assemble(machine_frame(model, config).frame), 20).omega
        w2 = modal_analysis(assemble(machine_frame(scaled, config).frame), w1.size).omega
        np.testing.assert_allclose(w2, np.sqrt(s) * w1, rtol=1e-9)


@pytest.mark.parametrize("config", ["Home", "CC"])
def test_machine_sparse_shift_invert_equals_dense(config: str) -> None:
    """The machine models are small enough for the dense path by default; the sparse
    Lanczos path (used above ``dense_below`` dofs) must give the same Sturm-checked modes,
    including the exact symmetric pairs of the Home configuration."""
    from flexpkm.fem.pkm import machine_frame
    from flexpkm.models import load_model

    fe = assemble(machine_frame(load_model("prototype3", kind="pkm"), config).frame)
    dense = modal_analysis(fe, 20)
    sparse = modal_analysis(fe, 20, **EIGSH)
    assert dense.sturm_checked and sparse.sturm_checked
    assert sparse.n_modes == dense.n_modes
    np.testing.assert_allclose(sparse.omega, dense.omega, rtol=1e-9)
    # same invariant subspaces: the projector onto the modes agrees (pairs may rotate)
    Pd = dense.shapes @ dense.shapes.T @ fe.M
    Ps = sparse.shapes @ sparse.shapes.T @ fe.M
    np.testing.assert_allclose(
        Ps @ dense.shapes, dense.shapes, atol=1e-6 * np.abs(dense.shapes).max()
    )
    np.testing.assert_allclose(
        Pd @ sparse.shapes, sparse.shapes, atol=1e-6 * np.abs(sparse.shapes).max()
    )


@pytest.mark.parametrize("seed", [3, 11])
def test_lean_operators_identical(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """The Lanczos path applies ``(K - sigma M)^-1`` and ``M`` by the bare kernels
    (``dpbtrs``, ``csr_matvec``) instead of scipy's wrappers: the same arithmetic, so the
    modes must be identical bit for bit to those of the wrapped operators."""
    import functools

    from flexpkm.analysis import modal as modal_module

    fe = assemble(random_frame(seed))
    lean = modal_analysis(fe, 8, **EIGSH)
    monkeypatch.setattr(modal_module, "_eigsh", functools.partial(modal_module._eigsh, lean=False))
    ref = modal_analysis(fe, 8, **EIGSH)
    np.testing.assert_array_equal(lean.omega, ref.omega)
    np.testing.assert_array_equal(lean.shapes, ref.shapes)


def test_a_torsion_mode_is_a_rotation_not_an_axis() -> None:
    """A straight cantilever's torsion mode moves no mass along x, y or z (its section's
    centroid stays on the axis): its translational kinetic-energy share is ~0 and it is
    labelled "rotation", while its bending modes are (almost) purely translational along
    their own axis (issue 15 item 8)."""
    from flexpkm.analysis.modal import ROTATION_SHARE

    frame = Frame(
        np.array([[0.0, 0.3], [0.0, 0.0], [0.0, 0.0]]),
        elements=(Element(("root", "tip"), rectangle(0.02, 0.01), STEEL, n_sub=12),),
        supports=(Support(0),),
        node_names=("root", "tip"),
    )
    res = modal_analysis(assemble(frame), 8)
    share = res.translational_share
    assert share is not None
    torsion = [k for k in range(res.n_modes) if share[k] < 1e-6]
    assert torsion, share  # the first torsion mode is among the 8 lowest
    assert all(res.dominant_direction[k] == "rotation" for k in torsion)
    bending = [k for k in range(res.n_modes) if share[k] > ROTATION_SHARE]
    assert bending and all(res.dominant_direction[k] in ("y", "z") for k in bending)
    assert all(share[k] > 0.9 for k in bending)
    assert res.to_dict()["translational_energy_fraction"] == share.tolist()

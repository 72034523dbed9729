"""Invariants of the topology reuse of :meth:`Frame.with_nodes` and :func:`assemble`.

A sweep rebuilds one topology at many configurations; ``with_nodes`` keeps the validated
parts and :func:`assemble` reuses the mesh indices, the element dofs and (for frames
whose only constraints are fixed dofs) ``T`` and the reduced sparsity pattern.  The
reference of every comparison is a fresh ``Frame`` at the same nodes, assembled with
nothing reused: the matrices must agree to round-off in the order of summation.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.typing import NDArray

from flexpkm.analysis.modal import modal_analysis
from flexpkm.errors import InputError
from flexpkm.fem import FEModel, Frame, Support, assemble
from tests.fem._helpers import random_frame

#: Round-off of summing the same entries in another order, relative to the largest entry.
ROUND_OFF = 1e-14


def _moved(frame: Frame, seed: int) -> NDArray[np.float64]:
    """The frame's nodes moved by a few percent (same topology, other geometry)."""
    rng = np.random.default_rng(seed)
    return frame.nodes + rng.normal(scale=0.02, size=frame.nodes.shape)


def _fresh(frame: Frame, nodes: NDArray[np.float64]) -> Frame:
    """A new Frame (its own validation and an empty topology cache) at ``nodes``."""
    return replace(frame, nodes=nodes)


def _assert_same(a: FEModel, b: FEModel) -> None:
    for A, B in ((a.K, b.K), (a.M, b.M), (a.E, b.E)):
        assert A.shape == B.shape
        diff = abs(A - B)
        scale = abs(B).max() if B.nnz else 0.0
        assert (diff.max() if diff.nnz else 0.0) <= ROUND_OFF * scale
    assert (a.T != b.T).nnz == 0


@pytest.mark.parametrize("joints", [False, True])
@pytest.mark.parametrize("seed", [1, 7, 23])
def test_reused_assembly_equals_fresh_assembly(seed: int, joints: bool) -> None:
    """Three configurations of one topology: each reused assembly equals the fresh one
    (with joints the constraint transform changes with the nodes and is rebuilt; without,
    the reduced pattern of the first reuse serves the later ones)."""
    base = random_frame(seed, n_nodes=7, joints=joints)
    if not joints:  # springs and dashpots to ground too: K and E from the support
        base = replace(
            base,
            supports=(
                *base.supports,
                Support(base.n_nodes - 1, "uz", stiffness=1e4, damping=3.0),
            ),
        )
    for k in range(3):
        nodes = _moved(base, 100 + k)
        reused = assemble(base.with_nodes(nodes))
        fresh = assemble(_fresh(base, nodes))
        _assert_same(reused, fresh)
        np.testing.assert_array_equal(reused.coordinates, fresh.coordinates)
        assert reused.groups == fresh.groups
        m_r, m_f = modal_analysis(reused, 6), modal_analysis(fresh, 6)
        np.testing.assert_allclose(m_r.omega, m_f.omega, rtol=1e-12)
    if not joints:  # the reduced pattern was made and used
        assert any(isinstance(key, tuple) and key[0] == "reduction" for key in base._topology)


def test_with_nodes_shares_the_topology_but_not_a_fresh_frames() -> None:
    base = random_frame(3, joints=False)
    moved = base.with_nodes(_moved(base, 1))
    assert moved._topology is base._topology
    assert moved.elements is base.elements and moved.supports is base.supports
    assert _fresh(base, moved.nodes)._topology is not base._topology
    assert not moved.nodes.flags.writeable
    np.testing.assert_array_equal(base.nodes, random_frame(3, joints=False).nodes)


def test_with_nodes_validates_the_coordinates() -> None:
    base = random_frame(5, joints=False)
    with pytest.raises(InputError, match="shape"):
        base.with_nodes(base.nodes[:, :-1])
    bad = base.nodes.copy()
    bad[0, 1] = np.nan
    with pytest.raises(InputError, match="finite"):
        base.with_nodes(bad)
    i, j = base._member_ends[0]
    bad = base.nodes.copy()
    bad[:, j] = bad[:, i]
    with pytest.raises(InputError, match="zero length"):
        base.with_nodes(bad)


@pytest.mark.parametrize("seed", [2, 9])
def test_sturm_count_in_a_kept_ordering_equals_a_fresh_count(seed: int) -> None:
    """The Sturm count of a later configuration, factorised in the ordering kept from the
    first, equals the count without it and the dense LDLᵀ count, at shifts between
    consecutive eigenvalues (reference: the dense spectrum)."""
    import scipy.linalg as sla

    from flexpkm.analysis.modal import sturm_count

    base = random_frame(seed, n_nodes=8, joints=False)
    kept: dict[object, object] = {}
    for k in range(3):
        fe = assemble(base.with_nodes(_moved(base, 200 + k)))
        lam = sla.eigh(fe.K.toarray(), fe.M.toarray(), eigvals_only=True)
        for j in (0, 3, 7, 12):
            shift = 0.5 * (lam[j] + lam[j + 1])
            counted = sturm_count(fe.K, fe.M, shift, orderings=kept)
            assert counted == sturm_count(fe.K, fe.M, shift) == j + 1
            assert counted == sturm_count(fe.K, fe.M, shift, method="dense")
        assert "sturm_ordering" in kept

"""Assembly of a :class:`~flexpkm.fem.frame.Frame` into sparse mass, stiffness and damping.

:func:`assemble` runs in named phases: the **mesh** (members subdivided into
sub-elements), the **element matrices** (one vectorised ``(n_el, 12, 12)`` stack), the
**discrete parts** (rigid bodies, joint and support springs and dashpots), the
**constraints** (joints, rigid links and fixed supports as an exact master-slave transform
``u = T q``, :mod:`flexpkm.fem.constraints`) and the **reduction** ``Tᵀ A T``.  Matrix
entries are gathered as COO triplets (:mod:`flexpkm.fem.triplets`) and summed once.  No
penalty numbers: mechanisms and rigid-body motions give eigenvalues that are zero to
round-off.

References
----------
R. D. Cook, D. S. Malkus, M. E. Plesha, R. J. Witt, Concepts and Applications of Finite
Element Analysis, 4th ed., Wiley 2002, section 9.2 (constraints by transformation,
master-slave elimination).  T. Gustafsson, G. D. McBain, scikit-fem, JOSS 5(52) (2020)
2369 (COO assembly and ``condense``).  Thesis ch. 3.2.2 (whole-machine FE model of the
prototypes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import describe, readonly
from flexpkm.errors import InputError
from flexpkm.fem.constraints import Constraints, reduce, skew
from flexpkm.fem.elements import (
    default_reference,
    element_matrices,
    rotation_matrices,
    transform_to_global,
)
from flexpkm.fem.frame import DOF_NAMES, Frame
from flexpkm.fem.triplets import TripletAccumulator, Triplets
from flexpkm.systems import SecondOrderSystem

__all__ = ["THEORIES", "ElementStack", "FEModel", "assemble"]

Array = NDArray[np.float64]
Index = NDArray[np.int64]
#: scipy.sparse.csr_matrix (scipy ships no type information).
Sparse: TypeAlias = Any

#: Beam theories :func:`assemble` can impose on every element.
THEORIES = ("timoshenko", "euler-bernoulli")


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class ElementStack:
    """Global-axis matrices of every sub-element, kept whole for the energy bookkeeping.

    Attributes
    ----------
    dofs : ndarray (n_el, 12), int64
        Full-vector dofs of each sub-element (six per end node).
    K, M : ndarray (n_el, 12, 12)
        Stiffness [N/m, N, N m] and consistent mass [kg, kg m, kg m^2] in global axes.
    group : ndarray (n_el,), int64
        Index of each sub-element's group in :attr:`FEModel.groups`.
    """

    dofs: Index
    K: Array
    M: Array
    group: Index


def _group_sum(group: Index, values: Array, n_groups: int) -> Array:
    """Sum the rows of ``values`` (n, m) by ``group`` (n,): ``(n_groups, m)``."""
    S = sp.csr_matrix(
        (np.ones(group.size), (group, np.arange(group.size))), shape=(n_groups, group.size)
    )
    out: Array = np.asarray(S @ values)
    return out


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled, constrained frame model (frozen).

    Attributes
    ----------
    M, K, E : scipy.sparse.csr_matrix (n_dof, n_dof)
        Mass [kg...], stiffness [N/m...] and discrete damping (joint and support dashpots)
        [N s/m...] in the reduced (free, independent) coordinates ``q``.
    T : scipy.sparse.csr_matrix (n_full, n_dof)
        Constraint transform ``u_full = T q``; the full vector holds six dofs per mesh node
        (``6 * node + DOF_NAMES.index(dof)``) followed by the released joint coordinates.
    coordinates : ndarray (3, n_mesh_nodes)
        Mesh node coordinates (user nodes first, then interior nodes of the members) [m].
    element_nodes : ndarray (n_el, 2)
        Mesh node pairs of the sub-elements (for plotting).
    element_group : tuple of str
        Group of each sub-element.
    groups : tuple of str
        All energy groups (element groups, point-mass groups, ``"joints"``, ``"supports"``);
        see :meth:`energies`.
    frame : Frame
        The description it came from.
    n_mesh_nodes : int
        Number of mesh nodes.
    zeta : float or tuple
        Default modal damping of the frame [-].
    n_node_dof : int
        Number of nodal dofs in the full vector (``6 * n_mesh_nodes``).
    element_stack : ElementStack or None
        The sub-element matrices (None for a frame without members).
    discrete_stiffness, discrete_mass : Triplets or None
        Full-coordinate entries of the joint and support springs, and of the rigid bodies.
    """

    M: Sparse
    K: Sparse
    E: Sparse
    T: Sparse
    coordinates: Array
    element_nodes: NDArray[np.int64]
    element_group: tuple[str, ...]
    groups: tuple[str, ...]
    frame: Frame
    n_mesh_nodes: int
    zeta: float | tuple[float, ...] = 0.02
    n_node_dof: int = 0
    element_stack: ElementStack | None = field(default=None, repr=False)
    discrete_stiffness: Triplets | None = field(default=None, repr=False)
    discrete_mass: Triplets | None = field(default=None, repr=False)
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_dof(self) -> int:
        """Number of independent (free) coordinates."""
        return int(self.K.shape[0])

    @property
    def n_full(self) -> int:
        """Number of full coordinates (6 per mesh node + released joint coordinates)."""
        return int(self.T.shape[0])

    @property
    def has_damping(self) -> bool:
        """True when discrete dashpots (joints/supports) are present."""
        return bool(self.E.nnz)

    def energies(self, q: ArrayLike) -> tuple[Array, Array, Array]:
        """Strain and kinetic energy shares per group and translational kinetic shares per axis.

        Parameters
        ----------
        q : array_like (n_dof, n_modes)
            Shapes in reduced coordinates (e.g. mass-normalised modes).

        Returns
        -------
        strain, kinetic : ndarray (n_groups, n_modes)
            ``qᵀ K_g q`` and ``qᵀ M_g q`` per group of :attr:`groups` (not normalised).
        direction : ndarray (3, n_modes)
            ``q_aᵀ M_aa q_a`` of the translational dofs along global x, y, z.
        """
        u = self.expand(q)
        if u.ndim == 1:
            u = u[:, None]
        ng = len(self.groups)
        m = u.shape[1]
        strain = np.zeros((ng, m))
        kinetic = np.zeros((ng, m))
        direction = np.zeros((3, m))
        st = self.element_stack
        if st is not None:
            ue = u[st.dofs]  # (n_el, 12, m)
            strain += _group_sum(st.group, np.einsum("eim,eim->em", ue, np.matmul(st.K, ue)), ng)
            kinetic += _group_sum(st.group, np.einsum("eim,eim->em", ue, np.matmul(st.M, ue)), ng)
            for a in range(3):
                idx = np.array([a, a + 6])
                ua = ue[:, idx]
                direction[a] += np.einsum(
                    "eim,eij,ejm->m", ua, st.M[:, idx[:, None], idx[None, :]], ua
                )
        for t, out in ((self.discrete_stiffness, strain), (self.discrete_mass, kinetic)):
            if t is not None and t.size:
                out += _group_sum(t.groups, t.vals[:, None] * u[t.rows] * u[t.cols], ng)
        t = self.discrete_mass
        if t is not None and t.size:
            r, c, nd = t.rows, t.cols, self.n_node_dof
            for a in range(3):
                sel = (r < nd) & (c < nd) & (r % 6 == a) & (c % 6 == a)
                direction[a] += np.einsum("e,ej,ej->j", t.vals[sel], u[r[sel]], u[c[sel]])
        return strain, kinetic, direction

    def dof_index(self, node: int | str, dof: str) -> int:
        """Full-vector index of ``dof`` (``ux``..``rz``) of user node ``node``."""
        if dof not in DOF_NAMES:
            raise InputError(f"dof must be one of {', '.join(DOF_NAMES)}, got {dof!r}")
        return 6 * self.frame.node_index(node) + DOF_NAMES.index(dof)

    def expand(self, q: ArrayLike) -> Array:
        """Full displacement vectors ``T q``: ``(n_dof, k) -> (n_full, k)``."""
        arr = np.asarray(q)
        if arr.shape[0] != self.n_dof:
            raise InputError(f"q must have {self.n_dof} rows, got shape {arr.shape}")
        out: Array = np.asarray(self.T @ arr)
        return out

    def point_matrix(self, name: str, *, dofs: int | None = None) -> Sparse:
        """Selection matrix ``(n_out, n_dof)`` reading output point ``name``.

        Rows are ``ux, uy, uz`` (and ``rx, ry, rz`` when ``dofs = 6``, default the point's
        own setting) in global axes.  Its transpose maps forces (moments) applied at the
        point to generalised forces.
        """
        pt = self.frame.output(name)
        nd = pt.dofs if dofs is None else dofs
        if nd not in (3, 6):
            raise InputError(f"dofs must be 3 or 6, got {describe(nd)}")
        rows = [self.dof_index(pt.node, d) for d in DOF_NAMES[:nd]]
        out: Sparse = sp.csr_matrix(self.T[rows, :])
        return out

    def node_matrix(self, node: int | str, dofs: Sequence[str] = DOF_NAMES[:3]) -> Sparse:
        """Selection matrix ``(len(dofs), n_dof)`` of the given dofs of user node ``node``."""
        rows = [self.dof_index(node, d) for d in dofs]
        out: Sparse = sp.csr_matrix(self.T[rows, :])
        return out

    def static_solve(self, f: ArrayLike) -> Array:
        """Solve ``K q = f`` [m] for generalised loads ``f`` ``(n_dof,)`` or ``(n_dof, k)``.

        Raises
        ------
        InputError
            When K is singular: the frame is not supported against every rigid-body or
            mechanism motion.
        """
        rhs = np.asarray(f, dtype=float)
        if rhs.shape[0] != self.n_dof:
            raise InputError(f"f must have {self.n_dof} rows, got shape {rhs.shape}")
        lu = self._cache.get("K_lu")
        if lu is None:
            try:
                lu = spla.splu(self.K.tocsc())
            except RuntimeError as exc:
                raise InputError(
                    f"stiffness of frame {self.frame.name!r} is singular ({exc}): the frame is "
                    "not supported against every rigid-body/mechanism motion"
                ) from None
            d = np.abs(lu.U.diagonal())
            if d.min() <= 1e-11 * d.max():
                raise InputError(
                    f"stiffness of frame {self.frame.name!r} is singular: the frame is not "
                    "supported against every rigid-body/mechanism motion (add supports or "
                    "joint stiffness)"
                )
            self._cache["K_lu"] = lu
        out: Array = lu.solve(rhs)
        return out

    def system(
        self, inputs: Sequence[str] | str = "tcp", outputs: Sequence[str] | str | None = None
    ) -> SecondOrderSystem:
        """The :class:`~flexpkm.systems.SecondOrderSystem` of this model.

        Forces act at the output points named in ``inputs`` and displacements are read at
        ``outputs`` (default: collocated with the inputs); each point contributes its 3
        (or 6) dofs.  The discrete damping ``E`` of joints and supports is included; modal
        damping is not (use :func:`flexpkm.analysis.modal.modal_analysis` and its
        ``to_system``).

        Parameters
        ----------
        inputs, outputs : str or sequence of str
            Output-point names of the frame.

        References
        ----------
        Thesis eq. (3.3).
        """
        ins = [inputs] if isinstance(inputs, str) else list(inputs)
        outs = (
            ins if outputs is None else ([outputs] if isinstance(outputs, str) else list(outputs))
        )
        if not ins or not outs:
            raise InputError("inputs and outputs must name at least one output point")
        b = sp.vstack([self.point_matrix(n) for n in ins]).T.toarray()
        cp = sp.vstack([self.point_matrix(n) for n in outs]).toarray()
        return SecondOrderSystem(
            self.M, self.K, b, cp, E=self.E if self.has_damping else None, name=self.frame.name
        )

    def static_compliance(self, name: str = "tcp", *, dofs: int | None = None) -> Array:
        """Static compliance matrix ``Cp K^-1 Cpᵀ`` at output point ``name`` [m/N, ...]."""
        P = self.point_matrix(name, dofs=dofs)
        X = self.static_solve(P.T.toarray())
        out: Array = np.asarray(P @ X)
        return readonly(0.5 * (out + out.T))


def assemble(frame: Frame, *, theory: str | None = None) -> FEModel:
    """Mesh, assemble and constrain a frame.

    Parameters
    ----------
    frame : Frame
        The structure.
    theory : str, optional
        ``"timoshenko"`` or ``"euler-bernoulli"`` for every element; default (None) each
        element's own :attr:`~flexpkm.fem.Element.theory`.

    Returns
    -------
    FEModel
        Sparse reduced M, K, E, the constraint transform and bookkeeping.

    Raises
    ------
    InputError
        For a reference vector parallel to its member, a dof with neither mass nor
        stiffness, a cycle of slaved nodes, or conflicting constraints.

    References
    ----------
    Cook et al. (2002) section 9.2; Przemieniecki (1968) ch. 5 and 11.
    """
    if not isinstance(frame, Frame):
        raise InputError(f"frame must be a Frame, got {type(frame).__name__}")
    if theory is not None and theory not in THEORIES:
        raise InputError(f"theory must be timoshenko or euler-bernoulli, got {theory!r}")
    mesh = _mesh(frame, theory)
    n_node_dof = 6 * mesh.n_nodes
    joint_start = n_node_dof + np.concatenate(
        [[0], np.cumsum([len(jt.released or ()) for jt in frame.joints])]
    ).astype(int)
    n_full = int(joint_start[-1])

    groups: dict[str, int] = {}
    K, M, E = TripletAccumulator(), TripletAccumulator(), TripletAccumulator()
    stack = _element_stack(mesh, groups)
    if stack is not None:
        K.add_blocks(stack.dofs, stack.dofs, stack.K, stack.group)
        M.add_blocks(stack.dofs, stack.dofs, stack.M, stack.group)
    n_stack = K.n_blocks  # the element stack is one block of K and one of M
    _rigid_bodies(frame, M, groups)
    constraints = Constraints(mesh.coordinates, n_full)
    for rl in frame.rigid_links:
        constraints.slave(frame.node_index(rl.master), frame.node_index(rl.slave))
    _joints(frame, joint_start, constraints, K, E, groups)
    _supports(frame, constraints, K, E, groups)

    if frame.joints or frame.rigid_links:  # T depends on the coordinates (slave offsets)
        T = constraints.transform()
        Kr, Mr, Er = (reduce(T, A.tocsr(n_full)) for A in (K, M, E))
    else:  # T depends on the fixed dofs alone: the topology's, with its patterns
        T, Kr, Mr, Er = _reduce_fixed(frame._topology, theory, constraints, (K, M, E))
    _check_every_coordinate_moves(frame, Kr, Mr, T, n_node_dof)

    discrete_k, discrete_m = K.triplets(n_stack), M.triplets(n_stack)
    return FEModel(
        M=Mr,
        K=Kr,
        E=Er,
        T=T,
        coordinates=readonly(mesh.coordinates.copy()),
        element_nodes=readonly(mesh.pairs.astype(np.int64)),
        element_group=mesh.groups,
        groups=tuple(groups),
        frame=frame,
        n_mesh_nodes=mesh.n_nodes,
        zeta=frame.zeta,
        n_node_dof=n_node_dof,
        element_stack=stack,
        discrete_stiffness=discrete_k,
        discrete_mass=discrete_m,
    )


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class _SelectionReduction:
    """``Tᵀ A T`` for a selection ``T`` (each column one unit entry), straight from COO
    triplets of one sparsity pattern: the triplets whose row and column are both kept
    are summed (in entry order, ``np.bincount``) into the CSR data of the reduced
    pattern, then symmetrised as :func:`~flexpkm.fem.constraints.reduce` does."""

    rows: Index  # the full-coordinate triplet pattern this was made for
    cols: Index
    keep: Index  # triplets with both row and column kept
    target: Index  # their index in the reduced CSR data
    indptr: Index
    indices: Index
    transpose: Index  # data index of the transposed entry
    n: int

    @classmethod
    def of(cls, T: Sparse, rows: Index, cols: Index) -> _SelectionReduction | None:
        """The reduction of triplets ``rows, cols`` by ``T``; None when ``T`` is not a
        selection or the reduced pattern is not symmetric."""
        Tc = sp.csc_matrix(T)
        n_full, n = Tc.shape
        if Tc.nnz != n or np.any(Tc.data != 1.0) or np.any(np.diff(Tc.indptr) != 1):
            return None
        col_of = np.full(n_full, -1, dtype=np.int64)
        col_of[Tc.indices] = np.arange(n)
        r, c = col_of[rows], col_of[cols]
        keep = np.flatnonzero((r >= 0) & (c >= 0))
        lin = r[keep] * n + c[keep]
        uniq, target = np.unique(lin, return_inverse=True)
        ur, uc = np.divmod(uniq, n)
        lin_t = uc * n + ur
        transpose = np.minimum(np.searchsorted(uniq, lin_t), max(uniq.size - 1, 0))
        if transpose.size and np.any(uniq[transpose] != lin_t):
            return None
        indptr = np.concatenate([[0], np.cumsum(np.bincount(ur, minlength=n))])
        return cls(
            readonly(rows.copy()),
            readonly(cols.copy()),
            readonly(keep),
            readonly(target.ravel().astype(np.int64)),
            readonly(indptr.astype(np.int64)),
            readonly(uc.astype(np.int64)),
            readonly(transpose.astype(np.int64)),
            int(n),
        )

    def matches(self, t: Triplets) -> bool:
        """Whether triplets ``t`` have the pattern this reduction was made for."""
        return np.array_equal(t.rows, self.rows) and np.array_equal(t.cols, self.cols)

    def apply(self, vals: Array) -> Sparse:
        """``Tᵀ A T`` (CSR, symmetrised, no stored zeros) of the triplet values ``vals``."""
        summed = np.bincount(self.target, weights=vals[self.keep], minlength=self.indices.size)
        data = 0.5 * (summed + summed[self.transpose])
        out = sp.csr_matrix((data, self.indices.copy(), self.indptr.copy()), shape=(self.n, self.n))
        out.eliminate_zeros()
        return out


def _reduce_fixed(
    topology: dict[Any, Any],
    theory: str | None,
    constraints: Constraints,
    parts: tuple[TripletAccumulator, ...],
) -> tuple[Sparse, ...]:
    """``T`` and the reduced matrices of a frame whose only constraints are fixed dofs.

    ``T`` then depends on the supports alone and the triplet patterns on the members,
    rigid bodies and springs alone: both are kept in the frame's topology cache, and each
    matrix is summed straight into its reduced pattern (:class:`_SelectionReduction`,
    made at the topology's second frame, used while the triplet pattern is the one it was
    made for).  The result equals
    ``reduce(T, A.tocsr(n_full))`` to round-off in the order of summation.
    """
    T = topology.get(("T", theory))
    if T is None:  # the topology's first frame: the reductions pay off from the second
        T = constraints.transform()
        topology[("T", theory)] = T
        return (T, *(reduce(T, acc.tocsr(constraints.n_full)) for acc in parts))
    out = [T]
    for k, acc in enumerate(parts):
        t = acc.triplets()
        key = ("reduction", theory, k)
        red = topology.get(key)
        if red is None or not red.matches(t):
            red = _SelectionReduction.of(T, t.rows, t.cols) if t.size else None
            if red is None:
                out.append(reduce(T, t.tocsr(constraints.n_full)))
                continue
            topology[key] = red
        out.append(red.apply(t.vals))
    return tuple(out)


def _group_id(groups: dict[str, int], name: str) -> int:
    """Index of energy group ``name``, registered in order of first use."""
    return groups.setdefault(name, len(groups))


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class _Mesh:
    """Members subdivided into sub-elements (phase 1 of :func:`assemble`)."""

    coordinates: Array  # (3, n_nodes): user nodes, then interior nodes member by member
    pairs: Index  # (n_el, 2) mesh nodes of each sub-element
    properties: Array  # (n_el, 9): E, G, rho, A, Iy, Iz, J, kappa_y A, kappa_z A
    references: Array  # (n_el, 3) orientation vectors
    timoshenko: NDArray[np.bool_]  # (n_el,)
    groups: tuple[str, ...]  # (n_el,)
    topology: _MeshTopology | None = None  # what does not depend on the coordinates

    @property
    def n_nodes(self) -> int:
        return int(self.coordinates.shape[1])


def _mesh(frame: Frame, theory: str | None) -> _Mesh:
    """Subdivide every member into ``n_sub`` equal sub-elements (interior nodes appended).

    Vectorised over the members: interior node ``s`` of a member from ``x_i`` to ``x_j``
    lies at ``x_i + (x_j - x_i) s / n`` (appended member by member), sub-element ``s``
    joins the member's nodes ``s`` and ``s + 1``.
    """
    X0 = frame.nodes
    els = frame.elements
    if not els:
        return _Mesh(
            X0,
            np.zeros((0, 2), np.int64),
            np.zeros((0, 9)),
            np.zeros((0, 3)),
            np.zeros(0, bool),
            (),
        )
    key = ("mesh", theory)
    top = frame._topology.get(key)
    if top is None:
        top = _MeshTopology.of(frame, theory)
        frame._topology[key] = top
    i, j = top.ends[:, 0], top.ends[:, 1]
    axis = (X0[:, j] - X0[:, i]).T
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    refs = default_reference(axis)
    given = top.given
    if given.size:
        gref = top.given_refs
        refs[given] = gref
        bad = np.linalg.norm(np.cross(axis[given], gref), axis=1) / np.linalg.norm(gref, axis=1)
        if np.any(bad < 1e-6):
            e = els[int(given[int(np.flatnonzero(bad < 1e-6)[0])])]
            raise InputError(
                f"element {e.name or e.nodes!r}: reference vector is parallel to the member axis"
            )
    # interior nodes, member by member: member m's node s (1..n-1) at x_i + (x_j - x_i) s/n
    Xi, Xj = X0[:, top.interior_i], X0[:, top.interior_j]
    coords = np.concatenate([X0, Xi + (Xj - Xi) * top.interior_t[None, :]], axis=1)
    return _Mesh(
        coords, top.pairs, top.properties, refs[top.el_member], top.timoshenko, top.groups, top
    )


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class _MeshTopology:
    """What :func:`_mesh` computes from the members alone (not from the coordinates):
    made once per frame topology and kept in ``Frame._topology``."""

    ends: Index  # (n_members, 2) end nodes
    given: Index  # members with their own reference vector
    given_refs: Array  # (n_given, 3)
    interior_i: Index  # for interior node s of member m: the member's end nodes i and j
    interior_j: Index
    interior_t: Array  #   and its position s / n along the member
    el_member: Index  # (n_el,) member of each sub-element
    pairs: Index  # (n_el, 2)
    properties: Array  # (n_el, 9)
    timoshenko: NDArray[np.bool_]
    groups: tuple[str, ...]
    dofs: Index  # (n_el, 12) full-vector dofs of each sub-element
    group_names: tuple[str, ...]  # element groups in order of first use
    group_ids: Index  # (n_el,) index of each sub-element's group in group_names

    @classmethod
    def of(cls, frame: Frame, theory: str | None) -> _MeshTopology:
        els = frame.elements
        ij = frame._member_ends
        nsub = np.array([e.n_sub for e in els], dtype=np.int64)
        rows: dict[tuple[int, int], list[float]] = {}
        props = np.empty((len(els), 9))
        for k, e in enumerate(els):
            key = (id(e.section), id(e.material))
            row = rows.get(key)
            if row is None:
                mat, sec = e.material, e.section
                asy, asz = sec.shear_areas(mat.poisson_ratio)
                row = [mat.youngs_modulus, mat.G, mat.density, sec.area, sec.iy, sec.iz, sec.j]
                row += [asy, asz]
                rows[key] = row
            props[k] = row
        i, j = ij[:, 0], ij[:, 1]
        given = np.array([k for k, e in enumerate(els) if e.reference is not None], np.int64)
        gref = np.array([np.asarray(els[k].reference, float) for k in given]).reshape(-1, 3)
        n_int = nsub - 1
        member = np.repeat(np.arange(len(els)), n_int)
        first = np.concatenate([[0], np.cumsum(n_int)[:-1]])  # first interior node of each
        s_int = np.arange(member.size) - first[member] + 1
        # sub-element s of member m joins its nodes s and s + 1 (node 0 = i, node n = j)
        el_member = np.repeat(np.arange(len(els)), nsub)
        el_first = np.concatenate([[0], np.cumsum(nsub)[:-1]])
        s_el = np.arange(el_member.size) - el_first[el_member]
        base = frame.n_nodes + first[el_member] - 1  # global index of interior node s: base + s
        start = np.where(s_el == 0, i[el_member], base + s_el)
        end = np.where(s_el == nsub[el_member] - 1, j[el_member], base + s_el + 1)
        timo = np.array([(theory or e.theory) == "timoshenko" for e in els])
        pairs = np.stack([start, end], axis=1)
        groups = tuple(e.group for e, n in zip(els, nsub.tolist(), strict=True) for _ in range(n))
        names = tuple(dict.fromkeys(groups))
        ids = {name: k for k, name in enumerate(names)}
        return cls(
            ends=readonly(ij),
            given=readonly(given),
            given_refs=readonly(gref),
            interior_i=readonly(i[member]),
            interior_j=readonly(j[member]),
            interior_t=readonly(s_int / nsub[member]),
            el_member=readonly(el_member),
            pairs=readonly(pairs),
            properties=readonly(props[el_member]),
            timoshenko=readonly(timo[el_member]),
            groups=groups,
            dofs=readonly((6 * pairs[:, :, None] + np.arange(6)[None, None, :]).reshape(-1, 12)),
            group_names=names,
            group_ids=readonly(np.array([ids[g] for g in groups], dtype=np.int64)),
        )


def _element_stack(mesh: _Mesh, groups: dict[str, int]) -> ElementStack | None:
    """Phase 2: every sub-element's matrices in global axes, in one vectorised stack."""
    P = mesh.pairs
    if P.shape[0] == 0:
        return None
    X = mesh.coordinates
    ax = X[:, P[:, 1]] - X[:, P[:, 0]]
    L = np.linalg.norm(ax, axis=0)
    R = rotation_matrices((ax / L).T, mesh.references)
    pr = mesh.properties
    Kl, Ml = element_matrices(L, *(pr[:, c] for c in range(9)), timoshenko=mesh.timoshenko)
    dofs, g = _stack_indices(mesh, groups)
    return ElementStack(
        dofs=readonly(dofs),
        K=readonly(transform_to_global(Kl, R)),
        M=readonly(transform_to_global(Ml, R)),
        group=readonly(g),
    )


def _stack_indices(mesh: _Mesh, groups: dict[str, int]) -> tuple[Index, Index]:
    """Dofs ``(n_el, 12)`` and group ids of the sub-elements (registering the groups in
    order of first use), from the mesh topology when the groups start empty (as in
    :func:`assemble`, where the elements come first)."""
    top = mesh.topology
    if top is not None and not groups:
        for name in top.group_names:
            _group_id(groups, name)
        return top.dofs, top.group_ids
    P = mesh.pairs
    dofs = (6 * P[:, :, None] + np.arange(6)[None, None, :]).reshape(-1, 12)
    g = np.array([_group_id(groups, s) for s in mesh.groups], dtype=np.int64)
    return readonly(dofs), readonly(g)


def _rigid_bodies(frame: Frame, M: TripletAccumulator, groups: dict[str, int]) -> None:
    """Phase 3a: the 6×6 mass of each rigid body about its node (centre offset ``c``).

    ``[[m I, -m S(c)], [m S(c), J_c + m S(c)ᵀ S(c)]]`` (parallel-axis theorem).
    """
    if not frame.point_masses:
        return
    cached = frame._topology.get("rigid_bodies")
    if cached is not None:  # the masses do not move with the nodes: the topology's blocks
        dofs, blocks, names, group = cached
        for name in names:
            _group_id(groups, name)
        if all(groups[name] == k for name, k in names.items()):
            M.add_blocks(dofs, dofs, blocks, group)
            return
    pms = frame.point_masses
    n = len(pms)
    m = np.array([pm.mass for pm in pms], dtype=float)[:, None, None]
    S = skew(np.array([np.asarray(pm.offset, float) for pm in pms]))
    blocks = np.zeros((n, 6, 6))
    blocks[:, :3, :3] = m * np.eye(3)
    blocks[:, :3, 3:] = -m * S
    blocks[:, 3:, :3] = m * S
    blocks[:, 3:, 3:] = np.array([np.asarray(pm.inertia, float) for pm in pms])
    for b in np.flatnonzero(np.any(S != 0.0, axis=(1, 2))):  # the parallel-axis term
        blocks[b, 3:, 3:] += m[b] * S[b].T @ S[b]
    nodes = np.array([frame.node_index(pm.node) for pm in pms], dtype=np.int64)
    dofs = 6 * nodes[:, None] + np.arange(6)[None, :]
    group = np.array([_group_id(groups, pm.group) for pm in pms], dtype=np.int64)
    M.add_blocks(dofs, dofs, blocks, group)
    names = {pm.group: groups[pm.group] for pm in pms}
    frame._topology["rigid_bodies"] = (readonly(dofs), readonly(blocks), names, readonly(group))


def _joints(
    frame: Frame,
    joint_start: Index,
    constraints: Constraints,
    K: TripletAccumulator,
    E: TripletAccumulator,
    groups: dict[str, int],
) -> None:
    """Phase 3b: joint node ``b`` slaved to ``a`` but for the released coordinates, which
    carry the joint springs and dashpots (joint frame: x = axis)."""
    if not frame.joints:
        return
    axes = np.array([np.asarray(jt.axis, float) for jt in frame.joints])
    refs = default_reference(axes)
    for k, jt in enumerate(frame.joints):
        if jt.reference is not None:
            refs[k] = np.asarray(jt.reference, float)
    R = rotation_matrices(axes, refs)
    for k, jt in enumerate(frame.joints):
        rel = jt.released or ()
        released = np.zeros((6, len(rel)))
        for col, name in enumerate(rel):
            idx = DOF_NAMES.index(name)
            if idx < 3:
                released[:3, col] = R[k, idx]
            else:
                released[3:, col] = R[k, idx - 3]
        q0 = int(joint_start[k])
        constraints.slave(frame.node_index(jt.a), frame.node_index(jt.b), released, q0)
        qd = q0 + np.arange(len(rel))
        if jt.stiffness is not None:
            K.add_diagonal(qd, np.asarray(jt.stiffness, float), _group_id(groups, "joints"))
        if jt.damping is not None:
            E.add_diagonal(qd, np.asarray(jt.damping, float))


def _supports(
    frame: Frame,
    constraints: Constraints,
    K: TripletAccumulator,
    E: TripletAccumulator,
    groups: dict[str, int],
) -> None:
    """Phase 3c: fixed dofs, or springs and dashpots to ground."""
    for su in frame.supports:
        node = frame.node_index(su.node)
        d = np.array([6 * node + DOF_NAMES.index(x) for x in su.dofs], dtype=np.int64)
        if su.stiffness is None:
            constraints.fix(d)
            continue
        K.add_diagonal(d, np.asarray(su.stiffness, float), _group_id(groups, "supports"))
        if su.damping is not None:
            E.add_diagonal(d, np.asarray(su.damping, float))


def _check_every_coordinate_moves(
    frame: Frame, K: Sparse, M: Sparse, T: Sparse, n_node_dof: int
) -> None:
    """Every independent coordinate has mass or stiffness, and there is at least one."""
    dk, dm = np.abs(K.diagonal()), np.abs(M.diagonal())
    scale_k = dk.max() if dk.size else 0.0
    scale_m = dm.max() if dm.size else 0.0
    dead = np.flatnonzero(
        (dk <= 1e-14 * max(scale_k, 1e-300)) & (dm <= 1e-14 * max(scale_m, 1e-300))
    )
    if dead.size:
        raise InputError(
            f"frame {frame.name!r}: {dead.size} coordinate(s) have neither mass nor stiffness "
            f"(first: {_describe_coordinate(T, int(dead[0]), frame.n_nodes, n_node_dof)}); "
            "is a node unconnected, or a rotation without inertia?"
        )
    if M.shape[0] == 0:
        raise InputError(f"frame {frame.name!r} has no free dofs")


def _describe_coordinate(T: Sparse, col: int, n_user: int, n_node_dof: int) -> str:
    rows = T[:, col].nonzero()[0]
    if rows.size == 0:
        return f"coordinate {col}"
    r = int(rows[0])
    if r >= n_node_dof:
        return f"released joint coordinate {r - n_node_dof}"
    node, d = divmod(r, 6)
    where = f"node {node}" if node < n_user else f"interior mesh node {node}"
    return f"{where} {DOF_NAMES[d]}"

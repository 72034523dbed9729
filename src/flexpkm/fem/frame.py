"""Frozen description of a 3D frame: nodes, beam elements, masses, joints, supports.

A :class:`Frame` is a value: build it once (e.g. per PKM configuration), then hand it to
:func:`flexpkm.fem.assemble`.  Nodes are referred to by their column index in ``nodes``
(shape ``(3, n_nodes)``) or, when ``node_names`` is given, by name.

Dofs per node are ``ux, uy, uz, rx, ry, rz`` in global axes (translations [m], small
rotations [rad]).

References
----------
Thesis ch. 3.2.2 (ANSYS models of prototypes II/III: beams, lumped masses, joints) and
ch. 6.2 (joint compliance as future work: joints here carry optional stiffness/damping).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import (
    check_array,
    check_choice,
    check_int,
    check_nonnegative,
    describe,
    readonly,
)
from flexpkm.errors import InputError
from flexpkm.fem.sections import Material, Section

__all__ = [
    "DEFAULT_N_SUB",
    "DOF_NAMES",
    "JOINT_KINDS",
    "Element",
    "Frame",
    "Joint",
    "OutputPoint",
    "PointMass",
    "RigidLink",
    "Support",
]

#: Names of the six dofs of a node, in order.
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
#: Default number of sub-elements per member.  With it the first three bending modes of an
#: Euler-Bernoulli member (clamped-free, pinned-pinned, clamped with tip mass and rotary
#: inertia) are within 0.1 % of the exact solution, and the first two of a Timoshenko
#: member with L/d >= 14 (tests/fem/test_convergence.py).  Frequencies converge as h^4,
#: except the shear part of Timoshenko members (constant shear strain per element), which
#: converges as h^2: stubby members (L/d < 10) need a finer mesh for higher modes.
DEFAULT_N_SUB = 10

#: Joint kind -> dofs released in the joint frame (local x = ``axis``).
JOINT_KINDS: dict[str, tuple[str, ...]] = {
    "fixed": (),
    "bolted": (),
    "revolute": ("rx",),
    "spherical": ("rx", "ry", "rz"),
    "prismatic": ("ux",),
    "cylindrical": ("ux", "rx"),
    "universal": ("rx", "ry"),
    "bushing": DOF_NAMES,
}

NodeRef = int | str


def _dof_list(name: str, value: str | Sequence[str]) -> tuple[str, ...]:
    if isinstance(value, str):
        items = DOF_NAMES if value == "all" else tuple(v.strip() for v in value.split(","))
    else:
        items = tuple(value)
    for item in items:
        check_choice(f"{name} dof", item, DOF_NAMES)
    if len(set(items)) != len(items):
        raise InputError(f"{name} lists a dof twice: {', '.join(items)}")
    if not items:
        raise InputError(f"{name} must name at least one dof of {', '.join(DOF_NAMES)}")
    return tuple(sorted(items, key=DOF_NAMES.index))


def _per_dof(
    name: str, value: float | Mapping[Any, float] | Sequence[float] | None, dofs: tuple[str, ...]
) -> tuple[float, ...] | None:
    """Stiffness/damping per dof: scalar for all, mapping by dof name, a sequence with one
    value per dof (the normalised form, so ``dataclasses.replace`` works), or None."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        unknown = set(value) - set(dofs)
        if unknown:
            raise InputError(
                f"{name} names dof(s) {', '.join(sorted(unknown))} that are not released "
                f"(released: {', '.join(dofs) or 'none'})"
            )
        return tuple(check_nonnegative(f"{name}[{d}]", value.get(d, 0.0)) for d in dofs)
    if isinstance(value, (tuple, list, np.ndarray)):
        vals = list(value)
        if len(vals) != len(dofs):
            raise InputError(
                f"{name} must have one value per released dof ({', '.join(dofs) or 'none'}), "
                f"got {len(vals)}"
            )
        return tuple(check_nonnegative(f"{name}[{d}]", v) for d, v in zip(dofs, vals, strict=True))
    v = check_nonnegative(name, value)
    return tuple(v for _ in dofs)


def _vec3(name: str, value: ArrayLike | None, default: tuple[float, float, float]) -> NDArray[Any]:
    return check_array(name, default if value is None else value, shape=(3,))


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class Element:
    """A straight prismatic member between two nodes, meshed into ``n_sub`` elements.

    Parameters
    ----------
    nodes : (node, node)
        End nodes (index or name).
    section : Section
        Cross-section in the member's local axes.
    material : Material
        Its material.
    reference : array_like (3,), optional
        Orientation vector: local y is its component normal to the member axis.  Default
        global z, or global x for a member (nearly) parallel to z.
    n_sub : int, optional
        Number of sub-elements (default :data:`DEFAULT_N_SUB`).
    group : str
        Label for modal energy bookkeeping ("link", "column", ...).
    theory : str
        ``"timoshenko"`` (default) or ``"euler-bernoulli"``.
    name : str
        Label used in messages.
    """

    nodes: tuple[NodeRef, NodeRef]
    section: Section
    material: Material
    reference: NDArray[Any] | None = None
    n_sub: int = DEFAULT_N_SUB
    group: str = "frame"
    theory: str = "timoshenko"
    name: str = ""

    def __post_init__(self) -> None:
        label = f"element {self.name!r}" if self.name else f"element {self.nodes!r}"
        if not isinstance(self.nodes, (tuple, list)) or len(self.nodes) != 2:
            raise InputError(f"{label}: nodes must be a pair of node ids, got {self.nodes!r}")
        object.__setattr__(self, "nodes", tuple(self.nodes))
        if not isinstance(self.section, Section):
            raise InputError(f"{label}: section must be a Section, got {self.section!r}")
        if not isinstance(self.material, Material):
            raise InputError(f"{label}: material must be a Material, got {self.material!r}")
        if self.reference is not None:
            ref = check_array(f"{label} reference", self.reference, shape=(3,))
            if not np.linalg.norm(ref) > 0:
                raise InputError(f"{label}: reference vector must be non-zero")
            object.__setattr__(self, "reference", ref)
        object.__setattr__(self, "n_sub", check_int(f"{label} n_sub", self.n_sub, lo=1))
        check_choice(f"{label} theory", self.theory, ("timoshenko", "euler-bernoulli"))


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class PointMass:
    """A rigid body attached to a node: mass, inertia about its centre, centre offset.

    Parameters
    ----------
    node : node id
        Node carrying the body.
    mass : float
        Mass m [kg].
    inertia : array_like (3, 3), optional
        Inertia tensor about the body's centre of mass in global axes [kg m^2]
        (symmetric, positive semi-definite).  A 3-vector is read as its diagonal.
    offset : array_like (3,), optional
        Centre of mass relative to the node [m].
    group : str
        Energy bookkeeping label (e.g. "platform").
    """

    node: NodeRef
    mass: float
    inertia: NDArray[Any] | None = None
    offset: NDArray[Any] | None = None
    group: str = "mass"
    name: str = ""

    def __post_init__(self) -> None:
        label = f"point mass {self.name!r}" if self.name else f"point mass at node {self.node!r}"
        object.__setattr__(self, "mass", check_nonnegative(f"{label} mass", self.mass))
        inertia = np.zeros((3, 3)) if self.inertia is None else np.asarray(self.inertia, float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        J = check_array(f"{label} inertia", inertia, shape=(3, 3))
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-15 * max(1.0, float(np.abs(J).max()))):
            raise InputError(f"{label}: inertia must be symmetric")
        if np.linalg.eigvalsh(J).min() < -1e-12 * max(float(np.abs(J).max()), 1e-300):
            raise InputError(f"{label}: inertia must be positive semi-definite")
        object.__setattr__(self, "inertia", J)
        object.__setattr__(self, "offset", _vec3(f"{label} offset", self.offset, (0.0, 0.0, 0.0)))


@dataclass(frozen=True)
class RigidLink:
    """Slave node moves rigidly with the master node (all six dofs, exact constraint)."""

    master: NodeRef
    slave: NodeRef
    name: str = ""


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class Joint:
    """A joint between node ``a`` and node ``b`` (coincident or offset).

    Node ``b`` follows node ``a`` rigidly except for the dofs the joint releases in its
    local frame (x = ``axis``, y = component of ``reference`` normal to x).  A released dof
    is free unless ``stiffness`` gives it a spring (and ``damping`` a dashpot) acting on the
    relative motion.  Constraints are exact (master-slave elimination), so released
    mechanisms give exactly zero-frequency modes.

    Parameters
    ----------
    a, b : node id
        Master and slave node.
    kind : str
        One of :data:`JOINT_KINDS`: ``revolute`` (rotation about axis), ``spherical`` (three
        rotations), ``prismatic`` (translation along axis), ``cylindrical``, ``universal``
        (rotations about local x and y), ``fixed``/``bolted`` (rigid), ``bushing`` (all six
        released, normally each with a stiffness).
    axis : array_like (3,)
        Joint axis (local x) in global coordinates.
    reference : array_like (3,), optional
        Second axis hint (local y); default as for elements.
    stiffness, damping : float or mapping dof -> float, optional
        Spring [N/m or N m/rad] and dashpot [N s/m or N m s/rad] on released dofs
        (``ux``...``rz`` in the joint frame); a scalar applies to every released dof.
    released : sequence of str, optional
        Override the released dofs of ``kind`` (joint frame names).
    """

    a: NodeRef
    b: NodeRef
    kind: str = "revolute"
    axis: NDArray[Any] | None = None
    reference: NDArray[Any] | None = None
    stiffness: float | Mapping[Any, float] | Sequence[float] | None = None
    damping: float | Mapping[Any, float] | Sequence[float] | None = None
    released: tuple[str, ...] | None = None
    name: str = ""

    def __post_init__(self) -> None:
        label = self.label
        check_choice(f"{label} kind", self.kind, JOINT_KINDS)
        axis = _vec3(f"{label} axis", self.axis, (1.0, 0.0, 0.0))
        if not np.linalg.norm(axis) > 0:
            raise InputError(f"{label}: axis must be non-zero")
        object.__setattr__(self, "axis", readonly(axis / np.linalg.norm(axis)))
        if self.reference is not None:
            object.__setattr__(
                self, "reference", check_array(f"{label} reference", self.reference, shape=(3,))
            )
        rel = (
            JOINT_KINDS[self.kind]
            if self.released is None
            else (() if len(self.released) == 0 else _dof_list(f"{label} released", self.released))
        )
        object.__setattr__(self, "released", tuple(rel))
        object.__setattr__(self, "stiffness", _per_dof(f"{label} stiffness", self.stiffness, rel))
        object.__setattr__(self, "damping", _per_dof(f"{label} damping", self.damping, rel))

    @property
    def label(self) -> str:
        """Name for messages."""
        return f"joint {self.name!r}" if self.name else f"joint {self.a!r}-{self.b!r}"


@dataclass(frozen=True)
class Support:
    """A support of node ``node`` to ground: fixed dofs, or springs (and dashpots).

    Parameters
    ----------
    node : node id
    dofs : str or sequence of str
        Global dofs (``"all"``, ``"ux,uy,uz"``, ...).
    stiffness : float or mapping, optional
        ``None`` = rigidly fixed (exact elimination); otherwise springs to ground
        [N/m, N m/rad] per dof (scalar for all).
    damping : float or mapping, optional
        Dashpots to ground [N s/m, N m s/rad] (only with springs).
    """

    node: NodeRef
    dofs: tuple[str, ...] | str = "all"
    stiffness: float | Mapping[Any, float] | Sequence[float] | None = None
    damping: float | Mapping[Any, float] | Sequence[float] | None = None

    def __post_init__(self) -> None:
        label = f"support at node {self.node!r}"
        dofs = _dof_list(label, self.dofs)
        object.__setattr__(self, "dofs", dofs)
        object.__setattr__(self, "stiffness", _per_dof(f"{label} stiffness", self.stiffness, dofs))
        if self.damping is not None and self.stiffness is None:
            raise InputError(f"{label}: damping needs springs (give stiffness too)")
        object.__setattr__(self, "damping", _per_dof(f"{label} damping", self.damping, dofs))


@dataclass(frozen=True)
class OutputPoint:
    """A named output (and collocated input) point: a node and the dofs read there.

    ``dofs = 3`` reads the three translations, ``6`` also the rotations (global axes).
    """

    name: str
    node: NodeRef
    dofs: int = 3

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"output point name must be a non-empty string, got {self.name!r}")
        if self.dofs not in (3, 6):
            raise InputError(f"output point {self.name!r}: dofs must be 3 or 6, got {self.dofs!r}")


def _tuple_of(name: str, items: Any, cls: type) -> tuple[Any, ...]:
    out = tuple(items)
    for item in out:
        if not isinstance(item, cls):
            raise InputError(f"{name} must contain {cls.__name__} objects, got {item!r}")
    return out


# eq=False: identity equality and hashing (fields hold numpy arrays)
@dataclass(frozen=True, eq=False)
class Frame:
    """A 3D frame structure (frozen).

    Parameters
    ----------
    nodes : array_like (3, n_nodes)
        Node coordinates [m].
    elements : sequence of Element
    point_masses : sequence of PointMass
    rigid_links : sequence of RigidLink
    joints : sequence of Joint
    supports : sequence of Support
    outputs : sequence of OutputPoint
    node_names : sequence of str, optional
        Names so that nodes can be referred to by name.
    zeta : float or sequence of float
        Default modal damping ratio(s) [-] of the structure (model value; thesis EMA practice).
    name : str

    Raises
    ------
    InputError
        For unknown node ids, zero-length members, duplicate names, a node slaved twice.
    """

    nodes: NDArray[Any]
    elements: tuple[Element, ...] = ()
    point_masses: tuple[PointMass, ...] = ()
    rigid_links: tuple[RigidLink, ...] = ()
    joints: tuple[Joint, ...] = ()
    supports: tuple[Support, ...] = ()
    outputs: tuple[OutputPoint, ...] = ()
    node_names: tuple[str, ...] | None = None
    zeta: float | tuple[float, ...] = 0.02
    name: str = ""
    _index: dict[str, int] = field(default_factory=dict, init=False, repr=False, compare=False)
    #: (n_elements, 2) node indices of the members' ends (resolved once, validated).
    _member_ends: NDArray[np.int64] = field(
        default_factory=lambda: np.zeros((0, 2), np.int64), init=False, repr=False, compare=False
    )
    #: What :func:`~flexpkm.fem.assemble` may reuse between frames of one topology
    #: (shared by the frames :meth:`with_nodes` derives; a new one per validated frame).
    _topology: dict[Any, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        nodes = check_array("nodes", self.nodes, ndim=2)
        if nodes.shape[0] != 3 or nodes.shape[1] < 1:
            raise InputError(
                f"nodes must have shape (3, n_nodes) with n_nodes >= 1, got {nodes.shape}"
            )
        object.__setattr__(self, "nodes", nodes)
        n = nodes.shape[1]
        if self.node_names is not None:
            names = tuple(str(s) for s in self.node_names)
            if len(names) != n:
                raise InputError(f"node_names must have {n} entries, got {len(names)}")
            if len(set(names)) != n:
                dup = sorted({s for s in names if names.count(s) > 1})
                raise InputError(f"node_names must be unique, repeated: {', '.join(dup)}")
            object.__setattr__(self, "node_names", names)
            self._index.update({s: i for i, s in enumerate(names)})
        for attr, cls in (
            ("elements", Element),
            ("point_masses", PointMass),
            ("rigid_links", RigidLink),
            ("joints", Joint),
            ("supports", Support),
            ("outputs", OutputPoint),
        ):
            object.__setattr__(self, attr, _tuple_of(attr, getattr(self, attr), cls))
        # node references
        ends = np.array(
            [
                [self.node_index(p, f"element {e.name or e.nodes!r}") for p in e.nodes]
                for e in self.elements
            ],
            dtype=np.int64,
        ).reshape(-1, 2)
        object.__setattr__(self, "_member_ends", readonly(ends))
        self._check_member_lengths(nodes)
        for p in self.point_masses:
            self.node_index(p.node, p.name or "point mass")
        slaves: dict[int, str] = {}
        for rl in self.rigid_links:
            lab = f"rigid link {rl.name!r}" if rl.name else f"rigid link {rl.master!r}-{rl.slave!r}"
            m, s = self.node_index(rl.master, lab), self.node_index(rl.slave, lab)
            self._claim(slaves, m, s, lab)
        for jt in self.joints:
            a, b = self.node_index(jt.a, jt.label), self.node_index(jt.b, jt.label)
            self._claim(slaves, a, b, jt.label)
        for sp in self.supports:
            self.node_index(sp.node, "support")
        outs = [o.name for o in self.outputs]
        if len(set(outs)) != len(outs):
            raise InputError(f"output point names must be unique, got {', '.join(outs)}")
        for o in self.outputs:
            self.node_index(o.node, f"output point {o.name!r}")
        if isinstance(self.zeta, (int, float)):
            z = float(self.zeta)
            if not 0.0 <= z < 1.0:
                raise InputError(f"zeta must be in [0, 1), got {describe(z)}")
            object.__setattr__(self, "zeta", z)
        else:
            zz = check_array("zeta", self.zeta, ndim=1, lo=0.0)
            if zz.size == 0 or np.any(zz >= 1.0):
                raise InputError("zeta must be a non-empty list of ratios in [0, 1)")
            object.__setattr__(self, "zeta", tuple(float(v) for v in zz))

    def _check_member_lengths(self, nodes: NDArray[Any]) -> None:
        """InputError naming the first member whose end nodes coincide at ``nodes``."""
        ends = self._member_ends
        if not ends.size:
            return
        length = np.linalg.norm(nodes[:, ends[:, 1]] - nodes[:, ends[:, 0]], axis=0)
        scale = max(1.0, float(np.abs(nodes).max()))
        short = np.flatnonzero(length <= 1e-12 * scale)
        if short.size:
            e = self.elements[int(short[0])]
            raise InputError(
                f"element {e.name or e.nodes!r} has zero length (nodes {e.nodes[0]!r} and "
                f"{e.nodes[1]!r} coincide)"
            )

    def with_nodes(self, nodes: ArrayLike) -> Frame:
        """The same frame with its nodes at ``nodes`` (another configuration).

        Everything but the coordinates is this frame's (already validated): only the
        new coordinates are checked (shape, finite, no member of zero length).  The new
        frame shares this one's topology cache, so :func:`~flexpkm.fem.assemble` reuses
        the mesh indices, the element dofs and, for frames without joints and rigid
        links, the constraint transform and the sparsity pattern of the reduced matrices
        (the result equals a fresh assembly to round-off; tests/fem/test_reuse.py).

        Parameters
        ----------
        nodes : array_like (3, n_nodes)
            New node coordinates [m], in the order of :attr:`nodes`.

        Returns
        -------
        Frame

        Raises
        ------
        InputError
            For another shape, non-finite values or a member of zero length.

        References
        ----------
        Thesis ch. 3.3 (one machine FE model evaluated over many configurations).
        """
        x = check_array("nodes", nodes, shape=self.nodes.shape)
        new = object.__new__(Frame)
        for f in fields(self):
            object.__setattr__(new, f.name, getattr(self, f.name))
        object.__setattr__(new, "nodes", x)
        new._check_member_lengths(x)
        return new

    @staticmethod
    def _claim(slaves: dict[int, str], master: int, slave: int, label: str) -> None:
        if master == slave:
            raise InputError(f"{label}: master and slave must be different nodes")
        if slave in slaves:
            raise InputError(
                f"{label}: node {slave} is already the slave of {slaves[slave]}; "
                "swap the nodes or add an intermediate node"
            )
        slaves[slave] = label

    @property
    def n_nodes(self) -> int:
        """Number of user nodes."""
        return int(self.nodes.shape[1])

    def node_index(self, ref: NodeRef, where: str = "node") -> int:
        """Column index of node ``ref`` (index or name); InputError naming ``where``."""
        if isinstance(ref, str):
            if ref not in self._index:
                known = ", ".join(self.node_names or ()) or "none (nodes have no names)"
                raise InputError(f"{where}: unknown node {ref!r}; known names: {known}")
            return self._index[ref]
        if isinstance(ref, bool) or not isinstance(ref, (int, np.integer)):
            raise InputError(f"{where}: node id must be an index or a name, got {ref!r}")
        if not 0 <= int(ref) < self.n_nodes:
            raise InputError(f"{where}: unknown node {int(ref)} (nodes are 0..{self.n_nodes - 1})")
        return int(ref)

    def output(self, name: str) -> OutputPoint:
        """The output point called ``name``."""
        for o in self.outputs:
            if o.name == name:
                return o
        known = ", ".join(o.name for o in self.outputs) or "none defined"
        raise InputError(f"unknown output point {name!r}; known: {known}")

    @property
    def total_mass(self) -> float:
        """Mass of all members and point masses [kg]."""
        m = sum(p.mass for p in self.point_masses)
        for e in self.elements:
            i, j = (self.node_index(p) for p in e.nodes)
            length = float(np.linalg.norm(self.nodes[:, j] - self.nodes[:, i]))
            m += e.material.density * e.section.area * length
        return float(m)

"""Editing a frame's members and joints: stepped members, joint springs.

Two small, general transformations of a :class:`~flexpkm.fem.Frame` (which is frozen;
both return a new one):

* :func:`split_member` replaces one member by a chain of prismatic segments between
  stations along it, each with its own section and material, and names the station nodes
  (a stepped beam: a link carrying bonded PZT patches, a tapered arm);
* :func:`with_joint_stiffness` puts a spring on a released coordinate of named joints
  (e.g. the pre-sliding stiffness of a revolute bearing about its axis).

References
----------
Thesis section 4.1.1 (stepped beam with N jump discontinuities, Fig. 4.2), ch. 6.2 (joint
compliance); Cook, Malkus, Plesha, Witt (2002) section 2.3 (assembling members of several
sections).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from flexpkm._validation import check_array, check_nonnegative, check_positive
from flexpkm.errors import InputError
from flexpkm.fem.frame import Element, Frame
from flexpkm.fem.sections import Material, Section

__all__ = ["SplitMember", "member_index", "member_length", "split_member", "with_joint_stiffness"]


@dataclass(frozen=True, eq=False)
class SplitMember:
    """The result of :func:`split_member`.

    Attributes
    ----------
    frame : Frame
        The frame with the member replaced by its segments.
    nodes : tuple of str or int
        The station nodes from the member's first node to its last (names of the new
        interior nodes, the member's own node ids at its ends).
    element_indices : tuple of int
        Indices of the segments in ``frame.elements``, in order along the member.
    """

    frame: Frame
    nodes: tuple[str | int, ...]
    element_indices: tuple[int, ...]


def split_member(
    frame: Frame,
    element: int | str,
    stations: ArrayLike,
    parts: Sequence[tuple[Section, Material]],
    *,
    element_length: float | None = None,
    node_prefix: str | None = None,
) -> SplitMember:
    """Replace a member by prismatic segments between ``stations``.

    Parameters
    ----------
    frame : Frame
        A frame with named nodes (``node_names``).
    element : int or str
        Index of the member in ``frame.elements``, or its ``name``.
    stations : array_like, shape (n_parts + 1,)
        Distances along the member from its first node [m], strictly ascending, from 0 to
        the member's length (to 1e-9 of it).
    parts : sequence of (Section, Material), length n_parts
        Section and material of each segment.
    element_length : float, optional
        Largest sub-element length [m]: segment k gets ``ceil(length_k / element_length)``
        sub-elements (default: the member's own ``n_sub`` spread over the segments by
        length, at least one each).
    node_prefix : str, optional
        Prefix of the new station nodes' names (default ``"<member name>:"``); the names
        are ``prefix + "1"``, ``prefix + "2"``, ...

    Returns
    -------
    SplitMember

    Raises
    ------
    InputError
        Unknown member, stations that do not span it, a name already used.

    References
    ----------
    Thesis section 4.1.1, Fig. 4.2 (the stepped beam).
    """
    if not isinstance(frame, Frame):
        raise InputError(f"frame must be a Frame, got {type(frame).__name__}")
    if frame.node_names is None:
        raise InputError("frame must have node_names (the station nodes are named)")
    k = member_index(frame, element)
    el = frame.elements[k]
    i, j = (frame.node_index(p) for p in el.nodes)
    xa, xb = frame.nodes[:, i], frame.nodes[:, j]
    length = float(np.linalg.norm(xb - xa))
    s = check_array("stations", stations, ndim=1)
    if s.size < 2 or np.any(np.diff(s) <= 0):
        raise InputError("stations must hold at least two strictly ascending distances")
    if abs(s[0]) > 1e-9 * length or abs(s[-1] - length) > 1e-9 * length:
        raise InputError(
            f"stations must run from 0 to the member's length {length:.9g} m, got "
            f"{s[0]:.9g} .. {s[-1]:.9g}"
        )
    if len(parts) != s.size - 1:
        raise InputError(f"parts must have one entry per segment ({s.size - 1}), got {len(parts)}")
    for n, part in enumerate(parts):
        if len(part) != 2 or not isinstance(part[0], Section) or not isinstance(part[1], Material):
            raise InputError(f"parts[{n}] must be a (Section, Material) pair, got {part!r}")
    seg = np.diff(s)
    if element_length is None:
        n_sub = [max(1, round(el.n_sub * float(d) / length)) for d in seg]
    else:
        h = check_positive("element_length", element_length)
        n_sub = [max(1, math.ceil(float(d) / h - 1e-9)) for d in seg]
    prefix = f"{el.name or f'member {k}'}:" if node_prefix is None else str(node_prefix)
    new_names = tuple(f"{prefix}{m}" for m in range(1, s.size - 1))
    clash = set(new_names) & set(frame.node_names)
    if clash:
        raise InputError(f"node_prefix {prefix!r} gives names already used: {sorted(clash)}")
    axis = (xb - xa) / length
    coords = xa[:, None] + axis[:, None] * s[None, 1:-1]
    ids: tuple[str | int, ...] = (el.nodes[0], *new_names, el.nodes[1])
    segments = tuple(
        Element(
            (ids[m], ids[m + 1]),
            sec,
            mat,
            el.reference,
            n_sub[m],
            el.group,
            el.theory,
            f"{el.name or f'member {k}'} segment {m + 1}",
        )
        for m, (sec, mat) in enumerate(parts)
    )
    elements = frame.elements[:k] + segments + frame.elements[k + 1 :]
    out = dataclasses.replace(
        frame,
        nodes=np.hstack([frame.nodes, coords]),
        node_names=(*frame.node_names, *new_names),
        elements=elements,
    )
    return SplitMember(out, ids, tuple(range(k, k + len(segments))))


def with_joint_stiffness(frame: Frame, joints: Sequence[str], dof: str, stiffness: float) -> Frame:
    """A copy of ``frame`` whose named joints carry a spring on the released ``dof``.

    Parameters
    ----------
    frame : Frame
    joints : sequence of str
        Names of the joints (each must exist and release ``dof``).
    dof : str
        A released coordinate in the joint frame (``"rx"``: rotation about the joint axis).
    stiffness : float
        Spring [N m/rad or N/m], >= 0 (replaces the joint's value for that coordinate).

    References
    ----------
    Thesis ch. 6.2 (joint compliance); the joint model of :class:`flexpkm.fem.Joint`.
    """
    k = check_nonnegative("stiffness", stiffness)
    names = [jt.name for jt in frame.joints]
    missing = [n for n in joints if n not in names]
    if missing:
        raise InputError(f"unknown joint(s) {missing}; the frame has {names}")
    out = []
    for jt in frame.joints:
        if jt.name in joints:
            rel = tuple(jt.released or ())
            if dof not in rel:
                raise InputError(f"{jt.label} does not release {dof!r} (released: {rel})")
            # Joint normalises stiffness to one float per released dof (or None)
            vals = [float(v) for v in jt.stiffness] if isinstance(jt.stiffness, tuple) else []
            vals = vals or [0.0] * len(rel)
            vals[rel.index(dof)] = k
            jt = dataclasses.replace(jt, stiffness=tuple(vals))
        out.append(jt)
    return dataclasses.replace(frame, joints=tuple(out))


def member_index(frame: Frame, element: int | str) -> int:
    """Index in ``frame.elements`` of a member given by index or by its unique ``name``."""
    if isinstance(element, str):
        hits = [k for k, e in enumerate(frame.elements) if e.name == element]
        if len(hits) != 1:
            known = ", ".join(repr(e.name) for e in frame.elements if e.name) or "none"
            raise InputError(
                f"element must name exactly one member, {element!r} matches {len(hits)}; "
                f"named members: {known}"
            )
        return hits[0]
    if isinstance(element, bool) or not isinstance(element, (int, np.integer)):
        raise InputError(f"element must be an index or a member name, got {element!r}")
    if not 0 <= int(element) < len(frame.elements):
        raise InputError(
            f"element must be an index in 0..{len(frame.elements) - 1}, got {int(element)}"
        )
    return int(element)


def member_length(frame: Frame, element: int | str) -> float:
    """Length [m] of a member (index or name) between its end nodes."""
    el = frame.elements[member_index(frame, element)]
    i, j = (frame.node_index(p) for p in el.nodes)
    return float(np.linalg.norm(frame.nodes[:, j] - frame.nodes[:, i]))

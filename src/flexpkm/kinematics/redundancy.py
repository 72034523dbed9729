"""Kinematic redundancy: inverse-kinematics branches and the feasible range of the roll angle.

A 6-dof machine used for 5-axis machining has one redundant coordinate, the roll ``c``
about the tool axis (thesis section 3.3.3): for a tool position and axis every roll in a
feasible set gives a joint-space configuration.  Each chain of a closed-form pattern also
has two working modes (:attr:`~flexpkm.kinematics.ParallelMachine.branch`, the ``±`` of the
square root of the PPRS closed form), so one pose has up to ``2**n_chains`` IK branches.
:func:`ik_branches` solves all of them and says why the others fail;
:func:`feasible_roll_intervals` finds the roll intervals in which a branch exists within
the joint limits (boundaries located by bisection, not read off a grid).

References
----------
Thesis section 3.3.3 (redundancy of the 6-dof PKM for 5-axis machining, Fig. 3.19);
Merlet, *Parallel Robots*, 2nd ed. (2006), ch. 4 (working modes of the inverse kinematics).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import check_int, check_positive, describe
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics.inverse import inverse_kinematics
from flexpkm.kinematics.machine import JointState, ParallelMachine
from flexpkm.kinematics.pose import as_pose

Array = NDArray[np.float64]

__all__ = [
    "BranchSolution",
    "all_branches",
    "feasible_roll_intervals",
    "ik_branches",
    "with_branch",
]


def all_branches(machine: ParallelMachine) -> tuple[tuple[int, ...], ...]:
    """Every working-mode combination ``(±1, ..., ±1)`` of ``machine``, the machine's own first.

    References
    ----------
    Merlet (2006) ch. 4 (``2**n`` working modes of an n-chain machine with a two-valued
    chain inverse kinematics).
    """
    combos = [tuple(b) for b in itertools.product((1, -1), repeat=machine.n_chains)]
    combos.remove(tuple(machine.branch))
    return (tuple(machine.branch), *combos)


def with_branch(machine: ParallelMachine, branch: Sequence[int]) -> ParallelMachine:
    """A copy of ``machine`` on the working modes ``branch`` (one ±1 per chain).

    Raises
    ------
    InputError
        Not one value of +1/-1 per chain.
    """
    b = tuple(int(v) for v in branch)
    if len(b) != machine.n_chains or any(v not in (1, -1) for v in b):
        raise InputError(
            f"branch must be {machine.n_chains} values of +1/-1, got {describe(branch)}"
        )
    return replace(machine, branch=b)


@dataclass(frozen=True)
class BranchSolution:
    """The inverse kinematics of one working-mode combination at one pose.

    Attributes
    ----------
    branch : tuple of int
        Working mode per chain (+1/-1).
    state : JointState or None
        The solution, or ``None`` if this branch has none.
    reason : str
        Why there is no solution (empty when ``state`` is given).
    """

    branch: tuple[int, ...]
    state: JointState | None
    reason: str = ""

    @property
    def feasible(self) -> bool:
        """Whether the branch has a solution within the joint limits."""
        return self.state is not None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (SI)."""
        return {
            "branch": list(self.branch),
            "feasible": self.feasible,
            "reason": self.reason,
            "actuated": None if self.state is None else self.state.actuated.tolist(),
        }


def ik_branches(
    machine: ParallelMachine, pose: ArrayLike, *, check_limits: bool = True
) -> tuple[BranchSolution, ...]:
    """Solve every working-mode combination of ``machine`` at ``pose``.

    Parameters
    ----------
    machine : ParallelMachine
        A machine whose chains have a registered closed form (the branch sign selects the
        working mode; a Newton chain has no branch choice and gives the same solution for
        both signs).
    pose : (6,) array_like
        ``(x, y, z [m], a, b, c [rad])``.
    check_limits : bool
        Count a solution outside the joint limits as infeasible.

    Returns
    -------
    tuple of BranchSolution
        In :func:`all_branches` order (the machine's own branch first).

    References
    ----------
    Thesis section 3.3.3; Merlet (2006) ch. 4.
    """
    x = as_pose("pose", pose)
    out = []
    for b in all_branches(machine):
        try:
            st = inverse_kinematics(with_branch(machine, b), x, check_limits=check_limits)
            out.append(BranchSolution(b, st))
        except (ConfigurationError, ConvergenceError) as exc:
            out.append(BranchSolution(b, None, str(exc)))
    return tuple(out)


def _feasible(machine: ParallelMachine, pose: Array, roll: float) -> bool:
    p = pose.copy()
    p[5] = roll
    try:
        inverse_kinematics(machine, p)
    except (ConfigurationError, ConvergenceError):
        return False
    return True


def feasible_roll_intervals(
    machine: ParallelMachine,
    pose: ArrayLike,
    *,
    roll_range: tuple[float, float] = (-math.pi, math.pi),
    n_scan: int = 361,
    tol: float = 1e-9,
) -> tuple[tuple[float, float], ...]:
    """Intervals of the roll ``c`` [rad] in which ``machine`` (its own branch) reaches the pose.

    The tool position and axis of ``pose`` are kept and the roll ``c`` is scanned over
    ``roll_range`` at ``n_scan`` points; every change between feasible and infeasible
    (unreachable, a joint limit, a singularity) is then located by bisection to ``tol``.

    Parameters
    ----------
    machine : ParallelMachine
        Use :func:`with_branch` for another working mode.
    pose : (6,) array_like
        ``(x, y, z [m], a, b, c [rad])``; ``c`` is ignored.
    roll_range : (float, float)
        Rolls scanned [rad], ``lo < hi``.
    n_scan : int
        Scan points (>= 2); an interval narrower than the scan step may be missed.
    tol : float
        Width to which each boundary is bisected [rad].

    Returns
    -------
    tuple of (lo, hi)
        Disjoint feasible intervals [rad], ascending; empty if none.

    References
    ----------
    Thesis section 3.3.3 (the roll is bounded by the joint limits).
    """
    x = np.array(as_pose("pose", pose))
    lo, hi = (float(v) for v in roll_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(
            f"roll_range must be (lo, hi) with lo < hi [rad], got {describe(roll_range)}"
        )
    n = check_int("n_scan", n_scan, lo=2)
    eps = check_positive("tol", tol)
    c = np.linspace(lo, hi, n)
    ok = np.array([_feasible(machine, x, float(v)) for v in c])

    def edge(a: float, b: float, ok_a: bool) -> float:
        """Boundary between a (feasibility ok_a) and b (the other); the feasible end."""
        while b - a > eps:
            m = 0.5 * (a + b)
            if _feasible(machine, x, m) == ok_a:
                a = m
            else:
                b = m
        return a if ok_a else b

    out: list[tuple[float, float]] = []
    start: float | None = float(c[0]) if ok[0] else None
    for i in range(1, n):
        if ok[i] and not ok[i - 1]:
            start = edge(float(c[i - 1]), float(c[i]), False)
        elif ok[i - 1] and not ok[i]:
            assert start is not None  # a feasible run began earlier
            out.append((start, edge(float(c[i - 1]), float(c[i]), True)))
            start = None
    if start is not None:
        out.append((start, float(c[-1])))
    return tuple(out)

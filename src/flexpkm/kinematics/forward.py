"""Forward kinematics of a parallel machine: the pose for given actuated joint values.

Newton on all loop closures ``tip_i(q_i) = t + R s_i``: the unknowns are the six pose
coordinates and the passive joints, the equations the three closure components of every
chain; a result is accepted only on the machine's working mode and away from
singularities.

References
----------
Merlet, *Parallel Robots*, 2nd ed. (2006), ch. 4.3 (direct kinematics by
Newton–Raphson); thesis ch. 3.2.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexpkm._validation import describe
from flexpkm.errors import ConfigurationError, ConvergenceError, InputError
from flexpkm.kinematics._numerics import check_limits as _check_limits
from flexpkm.kinematics._numerics import singular_values
from flexpkm.kinematics.inverse import inverse_kinematics
from flexpkm.kinematics.machine import JointState, ParallelMachine
from flexpkm.kinematics.pose import as_pose, float_array, point_jacobian, rotation, wrap_angle

Array = NDArray[np.float64]


def _per_chain(machine: ParallelMachine, qa: Array, seeds: list[Array]) -> list[Array]:
    """Chain joint vectors: the actuated values ``qa`` over copies of ``seeds``."""
    out = []
    pos = 0
    for i in range(machine.n_chains):
        q = seeds[i].copy()
        for k in machine.actuated_index[i]:
            q[k] = qa[pos]
            pos += 1
        out.append(q)
    return out


def forward_kinematics(
    machine: ParallelMachine,
    actuated: ArrayLike,
    *,
    guess: ArrayLike | None = None,
    tol: float = 1e-13,
    max_iter: int = 60,
    singular_cond: float = 1e9,
    check_limits: bool = True,
    continuation_steps: Sequence[int] = (1, 8, 32),
) -> JointState:
    """Pose for given actuated joint values, by Newton on the loop closures.

    Unknowns are the six pose coordinates and the passive joints; equations are the
    three loop-closure components of every chain.  The iteration starts from ``guess``
    (default ``machine.home``), stops when the closure residual is below ``tol`` and
    checks that the result lies on the machine's working mode (the inverse kinematics of
    the result reproduces ``actuated``) and is not singular.  When Newton from the guess
    fails or lands on another assembly branch, the joints are moved from those of the
    guess to ``actuated`` in ``n`` steps (continuation), for each ``n`` of
    ``continuation_steps``.

    Parameters
    ----------
    machine : ParallelMachine
    actuated : (n_actuated,) array_like
        Actuated joint values [rad or m] in ``machine.actuated_names`` order.
    guess : (6,) array_like, optional
        Start pose ``(x, y, z [m], a, b, c [rad])``.
    tol : float
        Largest closure residual of a solution [m].
    max_iter : int
        Most Newton iterations per solve.
    singular_cond : float
        Condition number of the loop-closure Jacobian above which the configuration is
        singular.
    check_limits : bool
        Raise for joints outside their range.
    continuation_steps : sequence of int
        Step counts tried in turn (1: Newton straight from the guess).

    Returns
    -------
    JointState

    Raises
    ------
    ConvergenceError
        Newton did not converge (no assembly near the guess).
    ConfigurationError
        Joint values out of range, a singular configuration, or a solution on another
        working mode / assembly branch.

    References
    ----------
    Merlet (2006) ch. 4.3 (direct kinematics by Newton–Raphson); thesis ch. 3.2.
    """
    qa = float_array("actuated", actuated, f"{machine.n_actuated} finite joint values")
    if qa.shape != (machine.n_actuated,) or not np.all(np.isfinite(qa)):
        raise InputError(
            f"actuated must be {machine.n_actuated} finite joint values "
            f"({', '.join(machine.actuated_names)}), got {describe(actuated)}"
        )
    x0 = as_pose("guess", machine.home if guess is None else guess)
    steps = tuple(int(n) for n in continuation_steps)
    if not steps:
        raise InputError("continuation_steps must list at least one step count")
    if check_limits:  # an actuated value out of range has no assembly to look for
        zeros = [np.zeros(ch.n_joints) for ch in machine.chains]
        for ch, q in zip(machine.chains, _per_chain(machine, qa, zeros), strict=True):
            _check_limits(ch, q, "forward kinematics", actuated_only=True)

    def solve(q: Array, start: Array, limits: bool) -> JointState:
        return _newton(
            machine,
            q,
            start,
            tol=tol,
            max_iter=max_iter,
            singular_cond=singular_cond,
            check_limits=limits,
        )

    last: ConvergenceError | ConfigurationError | None = None
    for n_steps in steps:
        try:
            if n_steps <= 1:
                return solve(qa, x0, check_limits)
            q0 = inverse_kinematics(machine, x0, check_limits=False).actuated
            x = x0
            for t in np.linspace(0.0, 1.0, n_steps + 1)[1:]:
                x = solve((1.0 - t) * q0 + t * qa, x, check_limits and t == 1.0).pose
            return solve(qa, x, check_limits)
        except (ConvergenceError, ConfigurationError) as exc:
            last = exc
    assert last is not None  # steps is not empty: every pass ends in return or except
    raise last


def _newton(
    machine: ParallelMachine,
    qa: Array,
    guess: Array,
    *,
    tol: float,
    max_iter: int,
    singular_cond: float,
    check_limits: bool,
) -> JointState:
    """One Newton solve of the loop closures from ``guess`` (see forward_kinematics)."""
    x = np.array(guess, dtype=float)
    # the passive joints start from the inverse kinematics of the guess
    try:
        seed = inverse_kinematics(machine, x, check_limits=False)
        seeds = [np.array(q) for q in seed.joints]
    except ConfigurationError:
        seeds = [np.zeros(ch.n_joints) for ch in machine.chains]
    per_chain = _per_chain(machine, qa, seeds)
    passive_idx = [
        [k for k in range(ch.n_joints) if k not in machine.actuated_index[i]]
        for i, ch in enumerate(machine.chains)
    ]
    n_pas = sum(len(p) for p in passive_idx)
    n_eq = 3 * machine.n_chains
    if 6 + n_pas != n_eq:
        raise InputError(
            f"forward kinematics needs a square loop-closure system: 6 + {n_pas} passive "
            f"unknowns vs {n_eq} equations"
        )
    converged = False
    for _ in range(max_iter):
        res = np.empty(n_eq)
        Jm = np.zeros((n_eq, 6 + n_pas))
        R = rotation(x[3], x[4], x[5])
        col = 6
        for i, ch in enumerate(machine.chains):
            tip, Jc = ch.tip_jacobian(per_chain[i])
            s = machine.platform_points[:, i]
            res[3 * i : 3 * i + 3] = tip - (x[:3] + R @ s)
            Jm[3 * i : 3 * i + 3, :6] = -point_jacobian(x, s)
            for k in passive_idx[i]:
                Jm[3 * i : 3 * i + 3, col] = Jc[:, k]
                col += 1
        if float(np.max(np.abs(res))) < tol:
            converged = True
            break
        if not (np.all(np.isfinite(Jm)) and np.all(np.isfinite(res))):
            raise ConfigurationError(
                "forward kinematics: the loop-closure equations are not finite (degenerate "
                "or unreachable geometry: check the model's lengths and positions)"
            )
        try:
            step = np.linalg.solve(Jm, -res)
        except np.linalg.LinAlgError:
            raise ConfigurationError(
                "forward kinematics: singular loop-closure Jacobian (parallel singularity)"
            ) from None
        if not np.all(np.isfinite(step)):
            raise ConfigurationError("forward kinematics: singular loop-closure Jacobian")
        x = x + step[:6]
        col = 6
        for i in range(machine.n_chains):
            for k in passive_idx[i]:
                per_chain[i][k] += step[col]
                col += 1
    if not converged:
        raise ConvergenceError(
            f"forward kinematics did not converge in {max_iter} Newton steps "
            "(no assembly near the start pose?)"
        )
    x[3:] = [wrap_angle(float(v)) for v in x[3:]]
    sv = singular_values(Jm, "forward kinematics")
    if sv[-1] <= sv[0] / singular_cond:
        raise ConfigurationError(
            f"forward kinematics: singular configuration (loop-closure condition number "
            f"{sv[0] / max(sv[-1], 1e-300):.3g})"
        )
    try:
        check = inverse_kinematics(machine, x, check_limits=check_limits)
    except ConfigurationError as exc:
        raise ConfigurationError(f"forward kinematics: solution is not valid: {exc}") from None
    if not np.allclose(check.actuated, qa, rtol=0.0, atol=1e-8):
        raise ConfigurationError(
            "forward kinematics converged to another working mode/assembly branch "
            "(try a start pose closer to the configuration)"
        )
    return check


__all__ = ["forward_kinematics"]

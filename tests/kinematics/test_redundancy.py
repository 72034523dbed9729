"""IK branches and the feasible roll range of a redundant 6-dof machine (thesis section 3.3.3).

References: every branch solution closes the loops (chain tips on the platform joints,
an invariant); at the centred, level pose of prototype III the roll is a rigid rotation of
the machine about its axis, so the rail offsets equal the roll and the feasible range is the
rail range [-30, 30] deg of the model file.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexpkm.errors import InputError
from flexpkm.kinematics import (
    all_branches,
    feasible_roll_intervals,
    ik_branches,
    machine_from_model,
    resolve_configuration,
    with_branch,
)
from flexpkm.models import load_model


def test_every_branch_closes_the_loops_and_only_one_is_within_limits() -> None:
    machine = machine_from_model(load_model("prototype3"))
    pose = np.array([0.005, 0.0, 0.30, math.radians(5.0), 0.0, math.radians(10.0)])
    combos = all_branches(machine)
    assert len(combos) == 8 and len(set(combos)) == 8 and combos[0] == machine.branch
    free = ik_branches(machine, pose, check_limits=False)
    S = machine.platform_joint_positions(pose)
    for sol in free:
        assert sol.state is not None
        for i, (ch, q) in enumerate(zip(machine.chains, sol.state.joints, strict=True)):
            np.testing.assert_allclose(ch.tip_position(q), S[:, i], atol=1e-12)
    # the slide values of the two working modes differ: a real alternative configuration
    assert not np.allclose(free[0].state.actuated, free[-1].state.actuated)  # type: ignore[union-attr]
    limited = ik_branches(machine, pose)
    assert [s.feasible for s in limited] == [True] + [False] * 7
    assert all("joint 'q'" in s.reason for s in limited[1:])
    assert limited[0].to_dict()["feasible"] is True and limited[1].to_dict()["actuated"] is None
    with pytest.raises(InputError, match="branch must be 3 values"):
        with_branch(machine, (1, 1))


def test_resolve_configuration_on_another_branch() -> None:
    model = load_model("prototype3")
    pose = [0.0, 0.0, 0.30, 0.0, 0.0, 0.0]
    a = resolve_configuration(model, pose=pose)
    b = resolve_configuration(model, pose=pose, branch=(1, 1, 1))
    np.testing.assert_array_equal(a.state.actuated, b.state.actuated)
    with pytest.raises(InputError, match="branch applies to a pose only"):
        resolve_configuration(model, "Home", branch=(1, 1, 1))
    with pytest.raises(Exception, match="joint 'q'"):
        resolve_configuration(model, pose=pose, branch=(-1, 1, 1))


def test_feasible_roll_interval_is_bisected_to_the_rail_limits() -> None:
    model = load_model("prototype3")
    machine = machine_from_model(model)
    lim = math.radians(model.kinematics.theta_range_deg[1])  # type: ignore[union-attr]
    (iv,) = feasible_roll_intervals(machine, [0.0, 0.0, 0.30, 0.0, 0.0, 0.0], n_scan=37)
    assert iv[0] == pytest.approx(-lim, abs=2e-9) and iv[1] == pytest.approx(lim, abs=2e-9)
    # a tilted, offset pose: narrower, still one interval, both ends feasible
    pose = [0.005, 0.0, 0.30, math.radians(5.0), 0.0, 0.0]
    ((lo, hi),) = feasible_roll_intervals(machine, pose)
    assert -lim < lo < hi < lim
    for c in (lo, hi):
        resolve_configuration(model, pose=[*pose[:5], c])
    with pytest.raises(Exception, match="theta"):
        resolve_configuration(model, pose=[*pose[:5], hi + 1e-6])
    assert feasible_roll_intervals(with_branch(machine, (-1, -1, -1)), pose) == ()
    with pytest.raises(InputError, match="roll_range"):
        feasible_roll_intervals(machine, pose, roll_range=(1.0, 0.0))

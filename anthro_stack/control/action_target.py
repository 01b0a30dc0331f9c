"""The command layer's action -> joint target in one compiled call (steps 1-3 of
:mod:`anthro_stack.command`).

:func:`bound_action` is step 1 and the envelope of step 2: the action's clip scaling and the
hand target's box, on both of the layer's paths. :func:`action_target` runs the whole of
:meth:`CommandLayer.act <anthro_stack.command.CommandLayer.act>` between reading the joints
and handing the target to the trajectory, where the layer's setting allows it (the pinocchio
IK, the whole-arm clearance, the compiled Ruckig): the hand's forward kinematics at the
measured joints, :func:`bound_action`, the IK's compiled solve
(:func:`~anthro_stack.control.ik.solve_seeded`), the joint target bounds, the clearance
step's start floors (:func:`~anthro_stack.control.clearance.start_floors`), its QP where the
target is below a floor, and the plan check with its pull-back
(:func:`~anthro_stack.control.path_check.pull_back`). These are the kernels the step-by-step
path calls from Python, with the same arguments in the same order, so the joint targets, the
flags and the keep-out are that path's bit for bit (``tests/test_command.py``); what the one
call saves is the Python between them: an action 259 against 205 µs in a live env
(``docs/results/diagnostics/act_parts.py``, ``docs/benchmarks.md``).

Units: m, rad, as the layer's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from anthro_stack.bundle import Bundle
from anthro_stack.control.chain import forward_kinematics
from anthro_stack.control.clearance import (
    check_args,
    project_clear,
    start_floors,
    violation_depth,
)
from anthro_stack.control.ik import invalid_input, solve_seeded
from anthro_stack.control.path_check import pull_back

#: :func:`action_target`'s first result: the targets are made
MADE = 0
#: ... the IK's input is not finite or its rotation not one: nothing was made (the
#: step-by-step path raises the IK's error for it)
INVALID_INPUT = 1


@njit(cache=True)
def bound_action(  # pragma: no cover - compiled
    action: np.ndarray,
    scale: bool,
    limit: float,
    gripper_blocked: bool,
    hand: np.ndarray,
    grip: float,
    lower: np.ndarray,
    upper: np.ndarray,
    grip_lower: float,
    grip_upper: float,
    hand_target: np.ndarray,
) -> tuple[bool, bool, float]:
    """Action clip scaling and the Cartesian envelope (the command layer's steps 1 and 2).

    Args:
        action: the finite ``[dx, dy, dz, dgrip]``; ``scale``: in [-1, 1] (clipped there), times
            ``limit``; otherwise metres, clipped to ``limit`` [m per step].
        gripper_blocked: the pads are commanded closed (Push).
        hand: the measured hand position (3) [m]; grip: the measured opening [m].
        lower, upper: the workspace box (3) [m]; grip_lower, grip_upper: the hand's range [m].
        hand_target: out (3): the hand's target, in the box [m].

    Returns:
        (whether the action saturated, whether the box clamped the target, the grip target [m]).
    """
    clipped = False
    delta = np.empty(4)
    for i in range(4):
        wish = action[i]
        if scale:
            bounded = min(max(wish, -1.0), 1.0)
            delta[i] = bounded * limit
        else:
            bounded = min(max(wish, -limit), limit)
            delta[i] = bounded
        if bounded != wish and (i < 3 or not gripper_blocked):
            clipped = True
    if gripper_blocked:
        delta[3] = -limit  # pads stay closed
    clamped = False
    for i in range(3):
        wish = hand[i] + delta[i]
        hand_target[i] = min(max(wish, lower[i]), upper[i])
        if hand_target[i] != wish:
            clamped = True
    return clipped, clamped, min(max(grip + delta[3], grip_lower), grip_upper)


#: where :func:`action_target`'s model holds the clearance start's model (whose last item is
#: the keep-out of no object)
_START_MODEL = 14


@njit(cache=True)
def not_made(  # pragma: no cover - compiled
    code: int, model: Bundle, clipped: bool, clamped: bool, grip: float
) -> tuple[
    int, bool, bool, bool, float, bool, int, bool, np.ndarray, np.ndarray, np.ndarray, float
]:
    """:func:`action_target`'s result where it made no targets: ``code`` (why), the action's
    flags and grip target as far as they were made, no plan, the keep-out of no object."""
    none = model.values[_START_MODEL][-1]
    return (code, clipped, clamped, False, 0.0, False, -1, False, none[0], none[1], none[2],
            grip)  # fmt: skip


@njit(cache=True)
def action_target(  # pragma: no cover - compiled
    action: np.ndarray,
    scale: bool,
    limit: float,
    gripper_blocked: bool,
    measured: np.ndarray,
    previous: np.ndarray,
    obj: tuple[Any, ...],
    known: bool,
    last: tuple[np.ndarray, np.ndarray, np.ndarray],
    planner: np.uint64,
    state: np.ndarray,
    plans: np.ndarray,
    model: Bundle,
    q_target: np.ndarray,
    hand_target: np.ndarray,
) -> tuple[
    int, bool, bool, bool, float, bool, int, bool, np.ndarray, np.ndarray, np.ndarray, float
]:
    """One action's joint target (see the module docstring).

    Args:
        action: the finite action; scale, limit, gripper_blocked: :func:`bound_action`'s.
        measured: the measured joints (8, the hand last) [rad, m].
        previous: the last joint target (8): the IK's warm start and the pull-back's fallback.
        obj, known, last: the clearance start's object and last keep-out
            (:func:`~anthro_stack.control.clearance.start_floors`).
        planner, state, plans: the trajectory's scratch plans
            (:meth:`~anthro_stack.control.trajectory.OnlineTrajectory.scratch_plans`).
        model: the layer's constants, one :class:`~anthro_stack.bundle.Bundle`
            (``CommandLayer`` builds it once: as 17 arguments their dispatch cost 6.7-7.6 µs a
            call, ``docs/results/diagnostics/dispatch_cost.py``).
        q_target: out (8): the joint target; hand_target: out (3): the hand's target [m].

    Returns:
        (:data:`MADE` or :data:`INVALID_INPUT`, whether the action saturated, whether the box
        clamped the hand target, whether the IK converged, its position error [m], whether
        the clearance step changed the target, the index of the scratch plan to the target
        (-1: none), whether the object is kept off, the keep-out's box, points and boxes, the
        grip target [m]).
    """
    (R_joint, p_joint, axis, R_tool, p_tool, ws_lower, ws_upper, grip_lower, grip_upper,
     joint_lower, joint_upper, R_hand, ik, task_weights, start_model, points,
     path_model) = model.values  # fmt: skip
    n = previous.size - 1
    R = np.empty((3, 3))
    p = np.empty(3)
    J = np.empty((6, n))
    forward_kinematics(R_joint, p_joint, axis, R_tool, p_tool, measured[:n], R, p, J, False)
    clipped, clamped, grip = bound_action(
        action, scale, limit, gripper_blocked, p, measured[n], ws_lower, ws_upper, grip_lower,
        grip_upper, hand_target,
    )  # fmt: skip
    q0 = previous[:n]
    if invalid_input(q0, hand_target, R_hand, 1e-6):
        return not_made(INVALID_INPUT, model, clipped, clamped, grip)

    # the IK (warm start from the last target), then the joint target bounds
    q, ep, _, _, converged = solve_seeded(
        R_joint, p_joint, axis, R_tool, p_tool, q0, R_hand, hand_target, *ik
    )
    for j in range(n):
        q_target[j] = q[j]
    q_target[n] = grip
    for j in range(n + 1):
        q_target[j] = min(max(q_target[j], joint_lower[j]), joint_upper[j])

    # the clearance step: the start's floors, the QP where the target is below one
    start = state[0]
    lowest, kept_off, box, above, boxes_above = start_floors(
        start[:n], start[n], obj, known, last, start_model
    )
    (joint, local, hand_direction, h, xy, Jz, floors, floor, object_min_height, tolerance,
     regularization, band, qp_iterations) = points  # fmt: skip
    arm = q_target[:n]
    hand = q_target[n]
    changed = False
    deepest = violation_depth(
        R_joint, p_joint, axis, arm, hand, joint, local, hand_direction, h, xy, Jz, above, floor,
        box, object_min_height, floors,
    )  # fmt: skip
    if deepest > tolerance:
        forward_kinematics(R_joint, p_joint, axis, R_tool, p_tool, arm, R, p, J, True)
        for r in range(6):
            for c in range(n):
                J[r, c] = J[r, c] * task_weights[r]
        moved_arm, _ = project_clear(
            R_joint, p_joint, axis, joint, local, hand_direction, arm, hand, J, regularization,
            joint_lower[:n], joint_upper[:n], floor, above, box, object_min_height, tolerance,
            band, qp_iterations,
        )  # fmt: skip
        for j in range(n):
            q_target[j] = moved_arm[j]
        changed = True

    # the plan check: pulled back towards the previous target where the plan crosses a floor
    checked, path_step, stride, bisections = path_model
    moved, kept = pull_back(
        planner, state, plans, q_target, previous, path_step, stride, bisections,
        check_args(checked, lowest, box, boxes_above),
    )  # fmt: skip
    return (MADE, clipped, clamped, converged, ep, changed or moved, kept, kept_off, box, above,
            boxes_above, grip)  # fmt: skip

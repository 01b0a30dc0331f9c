"""The clearance step's plan check and its pull-back in one compiled call.

The command layer keeps a joint target only if the jerk-limited plan to it from the current
state is clear of the table and the object at every ``path_step`` and at its end; otherwise it
bisects between the previous target (whose plan was checked to its end) and this one,
``path_bisections`` times, and keeps the farthest fraction whose plan is clear
(``CommandLayer._keep_clear``). :func:`pull_back` does all of it in compiled code: Ruckig's
plans (the compiled Ruckig, :mod:`anthro_stack.control.ruckig_c`), their samples in the check's
two passes (every ``stride``-th time and the end first, then the rest: a plan that crosses a
floor mostly shows it in the first), and each sample's clearance test
(:func:`~anthro_stack.control.clearance.configuration_clear`). The times are the Python
path's (:func:`~anthro_stack.control.trajectory.check_times`), the fractions its bisection's,
so the decisions and the kept targets are the same bit for bit
(``tests/control/test_path_check.py``, ``tests/test_command.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from anthro_stack.control.clearance import configuration_clear, path_buffers
from anthro_stack.control.ruckig_c import POSITION, calculate, duration, position_at
from anthro_stack.control.trajectory import check_times


@njit(cache=True)
def _plan_clear(  # pragma: no cover - compiled
    planner: np.uint64,
    plan: np.uint64,
    state: np.ndarray,
    target: np.ndarray,
    step: float,
    stride: int,
    sample: np.ndarray,
    buffers: tuple[np.ndarray, ...],
    clearance: tuple[Any, ...],
) -> bool:
    """Whether Ruckig plans from ``state`` to ``target`` (into ``plan``) and every sample of
    the plan is clear (sampled as they are checked: a failure samples no further)."""
    if calculate(planner, plan, POSITION, state, target) != 0:
        return False
    for t in check_times(duration(plan), step, stride)[0]:
        position_at(planner, plan, t, sample)
        if not configuration_clear(sample, *clearance, buffers):  # type: ignore[call-arg]
            return False
    return True


@njit(cache=True)
def pull_back(  # pragma: no cover - compiled
    planner: np.uint64,
    state: np.ndarray,
    plans: np.ndarray,
    target: np.ndarray,
    previous: np.ndarray,
    step: float,
    stride: int,
    bisections: int,
    clearance: tuple[Any, ...],
) -> tuple[bool, int]:
    """Check the plan from ``state`` (3 x n) to ``target`` (n, the hand last) and, if it is
    not clear, move ``target`` (in place) back towards ``previous`` to the farthest of
    ``bisections`` bisection fractions whose plan is clear (``previous`` itself if none).

    Args:
        planner: a :class:`~anthro_stack.control.ruckig_c.Planner`'s handle; plans: two of
            its plans (uint64) to plan into.
        step: the check's sampling period [s]; stride: its first pass's stride.
        clearance: :meth:`Clearance.path_args` (the floors and the object's keepout).

    Returns:
        (whether ``target`` moved, the index in ``plans`` of the plan to the final target; -1
        when none was made: the pull-back went back to ``previous``).
    """
    n = target.size
    sample = np.empty(n)
    buffers = path_buffers(n - 1)
    if _plan_clear(planner, plans[0], state, target, step, stride, sample, buffers, clearance):
        return False, 0
    lo, hi = 0.0, 1.0
    kept, free = -1, 0
    candidate = np.empty(n)
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        for j in range(n):
            candidate[j] = previous[j] + mid * (target[j] - previous[j])
        if _plan_clear(
            planner, plans[free], state, candidate, step, stride, sample, buffers, clearance
        ):
            lo = mid
            kept, free = free, 1 - free
        else:
            hi = mid
    for j in range(n):
        target[j] = previous[j] + lo * (target[j] - previous[j])
    return True, kept

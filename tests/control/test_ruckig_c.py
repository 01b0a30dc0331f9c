"""The compiled Ruckig plans what Ruckig's Python binding plans, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ruckig import ControlInterface, InputParameter, Ruckig, RuckigError, Trajectory

from anthro_stack.control import ruckig_c

pytestmark = pytest.mark.skipif(
    ruckig_c.load() is None, reason=f"no compiled Ruckig: {ruckig_c.unavailable()}"
)

N = 8
LIMITS = [np.linspace(1.0, 2.5, N), np.linspace(5.0, 12.0, N), np.linspace(40.0, 200.0, N)]


def _binding(interface: int, state: np.ndarray, target: np.ndarray) -> tuple[int | str, Trajectory]:
    otg, inp, plan = Ruckig(N), InputParameter(N), Trajectory(N)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (x.tolist() for x in LIMITS)
    inp.control_interface = (
        ControlInterface.Velocity if interface == ruckig_c.VELOCITY else ControlInterface.Position
    )
    inp.current_position, inp.current_velocity, inp.current_acceleration = state.tolist()
    inp.target_position = target.tolist()
    try:
        return int(otg.calculate(inp, plan).value), plan
    except RuckigError as exc:
        return str(exc), plan


_unit = st.floats(-1.0, 1.0)
_row = st.lists(_unit, min_size=N, max_size=N)


@settings(max_examples=200, deadline=None)
@given(
    p=_row, v=_row, a=_row, move=_row,
    scale=st.sampled_from([1e-4, 0.02, 0.5, 2.0]),
    at_rest=st.booleans(), velocity_interface=st.booleans(),
)  # fmt: skip
def test_plans_and_samples_are_the_bindings(p, v, a, move, scale, at_rest, velocity_interface):
    state = np.array([p, v, a]) * np.stack([np.full(N, 2.0), *LIMITS[:2]])
    if at_rest:
        state[1:] = 0.0
    target = state[0] + scale * np.array(move)
    interface = ruckig_c.VELOCITY if velocity_interface else ruckig_c.POSITION
    want, ref = _binding(interface, state, target)
    planner = ruckig_c.Planner(*LIMITS)
    plan = planner.new_plan()
    got = ruckig_c.calculate(planner.handle, plan, interface, state, target)
    if isinstance(want, str):
        assert got == ruckig_c.RUCKIG_ERROR and ruckig_c.last_error() == want
        return
    assert got == want
    if got != 0:
        return
    assert ruckig_c.duration(plan) == ref.duration
    out = np.empty((3, N))
    for t in np.linspace(0.0, 1.2 * ref.duration, 9).tolist():
        ruckig_c.state_at(planner.handle, plan, t, out)
        assert out.tolist() == [list(x) for x in ref.at_time(t)], t
    rows = np.empty((5, N))
    last = ruckig_c.positions_every(planner.handle, plan, 0.01, 1.0 / 240.0, rows)
    times = np.cumsum([0.01] + [1.0 / 240.0] * 5).tolist()[1:]  # (accumulated, as Ruckig)
    assert rows.tolist() == [ref.at_time(t)[0] for t in times] and last == times[-1]


def test_a_refused_input_reports_the_bindings_error():
    state = np.zeros((3, N))
    state[0, 3] = np.nan
    want, _ = _binding(ruckig_c.POSITION, state, np.zeros(N))
    planner = ruckig_c.Planner(*LIMITS)
    got = ruckig_c.calculate(
        planner.handle, planner.new_plan(), ruckig_c.POSITION, state, np.zeros(N)
    )
    assert isinstance(want, str) and got == ruckig_c.RUCKIG_ERROR
    assert ruckig_c.last_error() == want and "position" in want

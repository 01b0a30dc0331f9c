"""Ruckig wrapper: reaches targets within limits; stop is jerk-limited; bad input raises."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.control import ruckig_c
from anthro_stack.control.trajectory import OnlineTrajectory, TrajectoryError

DT = 1.0 / 240.0
V, A, J = np.array([2.0, 0.1]), np.array([8.0, 0.4]), np.array([80.0, 4.0])

#: both planners: Ruckig's binding, and the compiled Ruckig where this machine builds it
BACKENDS = pytest.mark.parametrize(
    "compiled",
    [
        False,
        pytest.param(
            True,
            marks=pytest.mark.skipif(
                ruckig_c.load() is None, reason=f"no compiled Ruckig: {ruckig_c.unavailable()}"
            ),
        ),
    ],
    ids=["binding", "compiled"],
)


@BACKENDS
def test_reaches_target_within_limits(compiled):
    traj = OnlineTrajectory(DT, V, A, J, compiled=compiled)
    traj.reset(np.array([0.0, 0.02]))
    traj.set_target(np.array([1.0, 0.07]))
    samples = [traj.step() for _ in range(480)]
    q = np.array([s[0] for s in samples])
    v = np.array([s[1] for s in samples])
    a = np.array([s[2] for s in samples])
    np.testing.assert_allclose(q[-1], [1.0, 0.07], atol=1e-9)
    assert np.all(np.abs(v) <= V + 1e-9) and np.all(np.abs(a) <= A + 1e-9)


@BACKENDS
def test_stop_decelerates_to_rest(compiled):
    traj = OnlineTrajectory(DT, V, A, J, compiled=compiled)
    traj.reset(np.zeros(2))
    traj.set_target(np.array([2.0, 0.08]))
    for _ in range(60):
        traj.step()
    traj.stop()
    for _ in range(240):
        _, v, a = traj.step()
    assert np.abs(v).max() < 1e-9 and np.abs(a).max() < 1e-9


@BACKENDS
def test_invalid_input_raises_trajectory_error(compiled):
    traj = OnlineTrajectory(DT, V, A, J, compiled=compiled)
    traj.reset(np.array([0.0, np.nan]))
    traj.set_target(np.array([1.0, 0.0]))
    with pytest.raises(TrajectoryError):
        traj.step()


class _RuckigOnline:
    """The reference: Ruckig's own online update (``Ruckig(n, dt).update``)."""

    def __init__(self, n: int) -> None:
        from ruckig import ControlInterface, InputParameter, OutputParameter, Ruckig

        self.iface = ControlInterface
        self.otg, self.inp, self.out = Ruckig(n, DT), InputParameter(n), OutputParameter(n)
        self.inp.max_velocity, self.inp.max_acceleration, self.inp.max_jerk = (
            V.tolist(), A.tolist(), J.tolist()
        )  # fmt: skip

    def reset(self, p: list[float], v: list[float], a: list[float]) -> None:
        self.inp.current_position, self.inp.current_velocity = p, v
        self.inp.current_acceleration = a
        self.inp.control_interface = self.iface.Position
        self.inp.target_position = p

    def set_target(self, q: list[float]) -> None:
        self.inp.control_interface = self.iface.Position
        self.inp.target_position = q

    def stop(self) -> None:
        self.inp.control_interface = self.iface.Velocity

    def step(self) -> tuple[list[float], list[float], list[float]]:
        self.otg.update(self.inp, self.out)
        self.out.pass_to_input(self.inp)
        return self.out.new_position, self.out.new_velocity, self.out.new_acceleration


_joint = st.floats(-1.5, 1.5)
_q = st.tuples(_joint, st.floats(0.0, 0.08)).map(list)
_operations = st.lists(
    st.one_of(
        st.tuples(st.just("target"), _q),
        st.tuples(st.just("target again"), st.none()),
        st.tuples(st.just("preview"), _q),
        st.tuples(st.just("preview and target"), _q),
        st.tuples(st.just("stop"), st.none()),
        st.tuples(st.just("reset"), st.tuples(_q, st.floats(-1.5, 1.5), st.floats(-6, 6))),
        st.tuples(st.just("steps"), st.integers(1, 30)),
        st.tuples(st.just("stream"), st.integers(1, 30)),
    ),
    min_size=1,
    max_size=25,
)


@settings(max_examples=150, deadline=None)
@given(operations=_operations)
@BACKENDS
def test_the_online_update_is_ruckigs_bit_for_bit(operations, compiled):
    """Whatever the order of targets, previews (whose plans become the online plan when the
    target is set to them), stops, resets, steps and sampled-then-advanced ticks: every state
    is the one ``Ruckig.update`` gives for the same input, exactly."""
    traj, ref = OnlineTrajectory(DT, V, A, J, compiled=compiled), _RuckigOnline(2)
    ref.reset([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    last = [0.0, 0.0]
    for op, arg in operations:
        if op in ("target", "preview and target", "target again"):
            q = last if op == "target again" else arg
            if op == "preview and target":
                try:
                    traj.preview(np.array(q), 0.025)
                except TrajectoryError:
                    pass
            traj.set_target(np.array(q))
            ref.set_target(q)
            last = q
        elif op == "preview":
            try:
                plan = traj.preview(np.array(arg), 0.025)
            except TrajectoryError:
                continue
            np.testing.assert_allclose(plan[-1], arg, atol=1e-7)  # (Ruckig: 1e-8)
        elif op == "stop":
            traj.stop()
            ref.stop()
        elif op == "reset":
            q, v0, a0 = arg
            v, a = [v0, 0.0], [a0, 0.0]
            traj.reset(np.array(q), np.array(v), np.array(a))
            ref.reset(q, v, a)
        else:
            expected = [ref.step() for _ in range(arg)]
            if op == "steps":
                got = [tuple(x.tolist() for x in traj.step()) for _ in range(arg)]
                assert got == [tuple(e) for e in expected]
            else:
                positions = traj.samples(arg)
                assert positions is not None
                traj.advance(arg)
                assert positions.tolist() == [e[0] for e in expected]
                assert traj.position.tolist() == expected[-1][0]


@settings(max_examples=40, deadline=None)
@given(q=_q, start=_q, stride=st.integers(1, 12))
@BACKENDS
def test_the_plan_check_passes_hold_every_preview_sample_once(q, start, stride, compiled):
    """The two passes of a plan check sample exactly the preview's positions, each once: every
    ``stride``-th and the end first."""
    traj = OnlineTrajectory(DT, V, A, J, compiled=compiled)
    traj.reset(np.array(start), np.array([0.5, 0.0]))
    whole = traj.preview(np.array(q), 0.025)
    passes = list(traj.preview_passes(np.array(q), 0.025, stride))
    first = [*range(stride - 1, len(whole) - 1, stride), len(whole) - 1]
    assert passes[0].tolist() == whole[first].tolist()
    rest = [i for i in range(len(whole)) if i not in first]
    assert (passes[1].tolist() if len(passes) > 1 else []) == whole[rest].tolist()


def test_without_the_compiled_ruckig_the_binding_plans(monkeypatch):
    """Where the compiled Ruckig cannot be built (no compiler, a failed build or a plan that
    differs from the binding's), trajectories plan with the binding; asking for the compiled
    one then names the reason."""
    monkeypatch.setattr(ruckig_c, "_library", lambda: (None, "no c++ compiler (test)"))
    traj = OnlineTrajectory(DT, V, A, J)
    assert not traj.compiled
    traj.set_target(np.array([0.5, 0.05]))
    assert traj.step()[0].shape == (2,)
    with pytest.raises(RuntimeError, match=r"unavailable: no c\+\+ compiler \(test\)"):
        OnlineTrajectory(DT, V, A, J, compiled=True)

"""The camera model's frames and its promise to a caller (a tick before ``next_due()`` takes no
frame)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.envs.object_sensor import CameraModel, ObjectSensor
from anthro_stack.targets.base import TICK_TOLERANCE

DT = 1.0 / 240.0


def _truth(t_of: list[float]):
    """A cube moving on a circle, at the time the caller sets in ``t_of[0]``."""

    def read():
        t = t_of[0]
        pos = np.array([0.4 + 0.05 * np.cos(3 * t), 0.05 * np.sin(3 * t), 0.025])
        return pos, np.array([0.0, 0.0, 3 * t]), np.zeros(3), np.zeros(3)

    return read


@settings(max_examples=60, deadline=None)
@given(
    rate=st.sampled_from([0.0, 15.0, 30.0, 60.0, 97.0]),
    delay=st.floats(0.0, 0.1),
    noise=st.floats(0.0, 0.01),
    seed=st.integers(0, 2**16),
)
def test_a_sensor_called_only_when_due_sees_what_one_called_every_tick_sees(
    rate, delay, noise, seed
):
    model = CameraModel(rate, delay, noise, noise)
    clocks = [[0.0], [0.0]]
    every = ObjectSensor(model, _truth(clocks[0]), np.random.default_rng(seed))
    due_only = ObjectSensor(model, _truth(clocks[1]), np.random.default_rng(seed))
    t = 0.0
    for _ in range(200):
        t += DT
        clocks[0][0] = clocks[1][0] = t
        every.record(t)
        if t + TICK_TOLERANCE >= due_only.next_due():
            due_only(t)
        a, b = every.estimate(t), due_only.estimate(t)
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert len(every.frames) == len(due_only.frames)


def test_next_due_is_never_for_an_exact_camera_and_every_tick_without_a_rate():
    read = _truth([0.0])
    assert ObjectSensor(CameraModel(), read, np.random.default_rng(0)).next_due() == np.inf
    every_tick = ObjectSensor(CameraModel(delay=0.02), read, np.random.default_rng(0))
    assert every_tick.next_due() == -np.inf
    framed = ObjectSensor(CameraModel(rate=30.0), read, np.random.default_rng(0))
    assert 0.0 < framed.next_due() <= 1 / 30

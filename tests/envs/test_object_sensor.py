"""The camera model's frames, its promise to the compiled stream (a tick before
``next_due()`` takes no frame) and its frames taken in compiled code."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from anthro_stack.envs.object_sensor import CameraModel, ObjectSensor
from anthro_stack.targets.base import TICK_TOLERANCE, tick_hook, tick_hook_ready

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
    every = ObjectSensor(model, _truth(clocks[0]), np.random.default_rng(seed), DT)
    due_only = ObjectSensor(model, _truth(clocks[1]), np.random.default_rng(seed), DT)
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
    assert ObjectSensor(CameraModel(), read, np.random.default_rng(0), DT).next_due() == np.inf
    every_tick = ObjectSensor(CameraModel(delay=0.02), read, np.random.default_rng(0), DT)
    assert every_tick.next_due() == -np.inf
    framed = ObjectSensor(CameraModel(rate=30.0), read, np.random.default_rng(0), DT)
    assert 0.0 < framed.next_due() <= 1 / 30


@njit
def _compiled_record(hook, t):
    return tick_hook(hook, t)


@njit
def _compiled_ready(hook):
    return tick_hook_ready(hook)


@settings(max_examples=12, deadline=None)
@given(
    rate=st.sampled_from([0.0, 30.0, 97.0]),
    delay=st.floats(0.005, 0.08),  # (not the exact camera, which takes no frames)
    noise=st.sampled_from([0.0, 0.003]),
    seed=st.integers(0, 2**16),
)
def test_compiled_frames_are_the_python_ones_bit_for_bit(rate, delay, noise, seed):
    """The stream's frames (``tick_hook`` on ``stream_hook()``'s bundle: the scene's cube by
    the C API, the noise from the generator in compiled code) are :meth:`record`'s, the
    generator left where it leaves it, the estimates the same: on a cube that slides and spins
    on the table, with the two paths taking turns on one sensor and a twin on Python alone."""
    from anthro_stack.sim import Scene, capi

    if capi.unavailable():
        pytest.skip(capi.unavailable())
    model = CameraModel(rate, delay, noise, 10 * noise)
    with Scene(with_cube=True) as scene:
        scene.reset_cube(np.array([0.4, 0.0, 0.03]))

        def truth():
            pos, quat, lin, ang = scene.cube_state()
            return pos, scene.euler(quat), lin, ang

        rng = np.random.default_rng(seed)
        both = ObjectSensor(model, truth, np.random.default_rng(seed), DT, scene.cube_reader())
        python = ObjectSensor(model, truth, rng, DT)
        hook = both.stream_hook()
        assert hook is not None and python.stream_hook() is None
        scene.client.resetBaseVelocity(scene.cube, [0.3, -0.2, 0.0], [0.0, 0.0, 4.0])
        t = 0.0
        for k in range(120):
            scene.step()
            t += DT
            python.record(t)
            if k % 3 == 0:
                both.record(t)
            else:
                assert _compiled_ready(hook)
                assert _compiled_record(hook, t)
            a, b = python.estimate(t), both.estimate(t)
            assert all(x.tolist() == y.tolist() for x, y in zip(a, b, strict=True))
        assert [f[0] for f in python.frames] == [f[0] for f in both.frames]
        assert rng.standard_normal() == both.rng.standard_normal()


def test_a_full_ring_sends_the_next_tick_to_python_which_grows_it():
    """The ring holds what the PyBullet target's ticks can take; faster ticks (a host's) fill
    it: the compiled hook then says it is not ready, and the Python call grows the ring (a new
    bundle for the stream) and loses no frame."""
    from anthro_stack.sim import Scene, capi

    if capi.unavailable():
        pytest.skip(capi.unavailable())
    with Scene(with_cube=True) as scene:
        read = _truth([0.0])
        sensor = ObjectSensor(CameraModel(delay=0.01), read, np.random.default_rng(0), DT,
                              scene.cube_reader())  # fmt: skip
        hook = sensor.stream_hook()
        capacity = len(sensor._frames)
        t = 0.0
        while len(sensor.frames) < capacity:
            t += DT / 10  # (ten ticks a period: more than the ring is made for)
            assert _compiled_ready(hook)
            assert _compiled_record(hook, t)
        assert not _compiled_ready(hook)
        sensor.record(t + DT / 10)
        assert len(sensor.frames) == capacity + 1 and sensor.stream_hook() is not hook
        assert [f[0] for f in sensor.frames] == sorted(f[0] for f in sensor.frames)


def test_a_built_sensor_compiles_nothing_when_it_takes_frames_and_estimates(
    compiled_specializations,
):
    """What a host loop calls every tick (the CAN deployment's camera: ``record`` and
    ``estimate`` from Python) is compiled, or loaded from numba's cache, when the sensor is
    built, not on a tick (a compilation stalls the loop past the motors' timeout)."""
    model = CameraModel(30.0, 0.04, 0.003, 0.03)
    sensor = ObjectSensor(model, _truth([0.0]), np.random.default_rng(1), DT)
    before = compiled_specializations()
    t = 0.0
    for _ in range(100):
        t += DT
        sensor.record(t)
        sensor.estimate(t)
    assert compiled_specializations() == before

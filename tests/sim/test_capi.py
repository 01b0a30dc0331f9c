"""The compiled C-API path reads and drives the scene exactly as the Python calls do, and a
machine without it keeps the Python path."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.robot import HOME_ARM
from anthro_stack.sim import Scene, capi
from anthro_stack.sim.scene import (
    POSITION_GAIN,
    VELOCITY_GAIN,
    stream_drive,
    stream_read,
    stream_step,
)
from anthro_stack.targets.pybullet import Actuation, PyBulletTarget

needs_capi = pytest.mark.skipif(bool(capi.unavailable()), reason=capi.unavailable())


@needs_capi
def test_compiled_reads_and_writes_are_pybullets_bit_for_bit():
    """Two scenes, the same commands (arm and hand, through every state of the lead screw):
    one through the Python calls, one through the C API; the states match exactly (and so
    do the C-API scene's ``joint_states``, which read through it)."""
    rng = np.random.default_rng(7)
    with Scene(with_cube=True) as python, Scene(with_cube=True) as compiled:
        assert compiled.capi is not None
        python.capi = None  # every call through the pybullet module
        q0 = np.array([*HOME_ARM, 0.04])
        for scene in (python, compiled):
            scene.reset_joints(q0)
            scene.engage_position_motors(q0)
        stream = compiled.position_stream(POSITION_GAIN, VELOCITY_GAIN)
        assert stream is not None
        q, qd = np.empty(8), np.empty(8)
        dt = python.config.time_step
        for k in range(400):
            command = q0 + rng.normal(0.0, 0.05, 8) * np.r_[np.ones(7), 0.2]
            command[7] = 0.0 if (k // 100) % 2 else 0.04  # close onto nothing, open again
            velocity = rng.normal(0.0, 0.2, 8)
            python.joint_states()
            python.set_position_targets(command, POSITION_GAIN, VELOCITY_GAIN, qd=velocity, dt=dt)
            python.step()
            assert stream_read(stream, q, qd)
            assert stream_drive(stream, command, velocity, dt)
            assert stream_step(stream)
            expected_q, expected_qd = python.joint_states()
            got_q, got_qd = compiled.joint_states()
            assert got_q.tolist() == expected_q.tolist(), k
            assert got_qd.tolist() == expected_qd.tolist(), k
        assert stream_read(stream, q, qd)
        assert q.tolist() == got_q.tolist() and qd.tolist() == got_qd.tolist()


@needs_capi
def test_the_stream_follows_a_rebuilt_world():
    with Scene(with_cube=True) as scene:
        target = PyBulletTarget(scene)
        target.enable()
        first = target.stream()
        assert first is not None
        scene.rebuild()
        assert scene.capi is not None
        target.reset()
        target.enable()
        second = target.stream()
        assert second is not None and second is not first
        assert second.values.scene.screw is scene._screw  # (a Bundle of the stream data)


class _Hook:
    """A TickHook that acts at ``due`` and after."""

    def __init__(self, due: float) -> None:
        self.due, self.calls = due, []

    def __call__(self, t: float) -> None:
        self.calls.append(t)

    def next_due(self) -> float:
        return self.due


@needs_capi
def test_the_target_offers_the_stream_where_its_python_path_allows():
    with Scene() as scene:
        target = PyBulletTarget(scene)
        assert target.stream() is None  # disabled
        target.enable()
        assert target.stream() is not None
        target.log = []
        assert target.stream() is None  # every write is to be logged
        target.log = None
        target.after_tick.append(lambda t: None)
        assert target.stream() is None  # a hook that does not say when it acts
        target.after_tick[0] = _Hook(np.inf)
        assert target.stream() is not None  # one that does (the perturbed episode's stream)
        target.after_tick.clear()
        target.disable()
        target.configure(Actuation(motor="mit_pd", kp=(1.0,) * 8, kd=(0.1,) * 8,
                                   max_torque=(1.0,) * 8), np.random.default_rng(0))  # fmt: skip
        target.enable()
        assert target.stream() is not None  # the MIT law's (its feed-forward: before_stream)
        assert target.wants_commands_ahead()


@needs_capi
def test_the_compiled_time_step_is_pybullets():
    """A jittered tick's physics step through the C API: the same server state as through the
    pybullet module, bit for bit."""
    with Scene(with_cube=True) as python, Scene(with_cube=True) as compiled:
        python.capi = None
        q0 = np.array([*HOME_ARM, 0.02])
        states = []
        for scene in (python, compiled):
            scene.reset_joints(q0)
            scene.engage_position_motors(q0 + 0.1)
            for k in range(30):
                step = scene.config.time_step * (1.0 + 0.01 * np.sin(k))
                if scene is python:
                    scene.set_time_step(step)
                else:
                    assert capi.set_time_step(np.uint64(scene.capi), step)
                scene.step()
            states.append(scene.joint_states())
            assert scene.client.getPhysicsEngineParameters()["fixedTimeStep"] == step
        for a, b in zip(states[0], states[1], strict=True):
            assert np.array_equal(a, b)


@needs_capi
def test_a_closed_scene_offers_no_stream():
    """No compiled call may reach a server that is gone: the Python path raises instead."""
    scene = Scene()
    target = PyBulletTarget(scene)
    target.enable()
    assert target.stream() is not None
    scene.close()
    assert scene.capi is None and target.stream() is None


@pytest.fixture
def fresh_plugin_cache(monkeypatch, tmp_path):
    """A machine whose plugin is not built yet (its own cache folder)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    capi._plugin.cache_clear()
    yield tmp_path
    capi._plugin.cache_clear()


def test_without_a_compiler_the_scene_keeps_the_python_path(monkeypatch, fresh_plugin_cache):
    monkeypatch.setenv("CC", "no-such-compiler-here")
    assert "no-such-compiler-here" in capi.unavailable()
    with Scene() as scene:
        assert scene.capi is None
        assert scene.position_stream(POSITION_GAIN, VELOCITY_GAIN) is None
        target = PyBulletTarget(scene)
        target.enable()
        assert target.stream() is None
        target.disable()


def test_a_corrupt_plugin_file_is_refused_not_loaded(fresh_plugin_cache):
    path, _ = capi._plugin()
    if path is None:
        pytest.skip(capi.unavailable())
    path.write_bytes(b"not a shared library")
    with Scene() as scene:
        assert scene.capi is None


@needs_capi
def test_the_cube_state_through_the_c_api_is_pybullets():
    """A cube dropped tumbling onto the table: at every step ``Scene.cube_state`` (one C-API
    state reply) gives exactly what getBasePositionAndOrientation and getBaseVelocity give."""
    import pybullet as p

    with Scene(with_cube=True) as scene:
        assert scene.capi is not None and scene.cube is not None
        scene.reset_cube(np.array([0.3, 0.05, 0.2]), (0.1, 0.2, 0.3, 0.927))
        p.resetBaseVelocity(scene.cube, [0.2, -0.1, 0.0], [3.0, -2.0, 1.0],
                            physicsClientId=scene._cid)  # fmt: skip
        for _ in range(240):
            scene.step()
            pos, quat, lin, ang = scene.cube_state()
            want_pos, want_quat = p.getBasePositionAndOrientation(
                scene.cube, physicsClientId=scene._cid
            )
            want_lin, want_ang = p.getBaseVelocity(scene.cube, physicsClientId=scene._cid)
            assert pos.tolist() == list(want_pos) and quat.tolist() == list(want_quat)
            assert lin.tolist() == list(want_lin) and ang.tolist() == list(want_ang)

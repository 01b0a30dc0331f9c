"""HIL: the whole stack against mock MIT motors on python-can's virtual bus, with faults."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from anthro_stack.command import stream_limits
from anthro_stack.config import load_controller_config
from anthro_stack.hil.runner import run_scenario
from anthro_stack.hil.scenario import load_scenario, scenario_paths
from anthro_stack.targets.can.config import load_can_config
from anthro_stack.types import Status
from tests.robots import ROBOTS

CTRL = load_controller_config()
CAN = load_can_config()


def unique_channel(name: str):  # type: ignore[no-untyped-def]
    """A channel of its own per test, so rigs of different tests never meet."""
    bus = dataclasses.replace(CAN.bus, channel=f"hil_{name}")
    return dataclasses.replace(CAN, bus=bus)


#: every scenario on the anthro_arm; on the other robots two in the default suite, all of them
#: with ``-m slow``
_OTHER_FAST = ("nominal", "motor_silent", "pushed_joint")
_CASES = [
    pytest.param(robot, path, id=f"{robot}-{path.stem}", marks=(
        () if robot == "anthro_arm" or path.stem in _OTHER_FAST else (pytest.mark.slow,)
    ))
    for robot in ROBOTS
    for path in scenario_paths()
]  # fmt: skip


@pytest.mark.hil
@pytest.mark.parametrize(("robot", "path"), _CASES)
def test_scenario_reaches_safe_state(robot, path):
    """Each scenario (its motors moved to the same place in the robot's chain) over the
    robot's own motor map."""
    from anthro_stack.control.ik import ArmKinematics
    from anthro_stack.hil.scenario import on_robot

    ctrl = load_controller_config(robot=robot)
    can = load_can_config(robot=robot)
    can = dataclasses.replace(
        can, bus=dataclasses.replace(can.bus, channel=f"hil_{robot}_{path.stem}")
    )
    sc = on_robot(load_scenario(path), ctrl.robot)
    kin = ArmKinematics(robot=ctrl.robot)
    log = run_scenario(ctrl, can, sc, duration=0.7, kin=kin)
    assert len(log.t) > 100
    Q = np.array(log.q)
    lim = stream_limits(ctrl)
    dt = log.dt
    assert np.all(Q >= lim.lower) and np.all(Q <= lim.upper)
    V = np.diff(Q, axis=0) / dt
    A = np.diff(V, axis=0) / dt
    assert np.all(np.abs(V) <= lim.max_velocity * (1 + 1e-5))
    assert np.all(np.abs(A) <= lim.max_acceleration * (1 + 1e-5))
    if sc.expected_status == "OK":
        faults = [s for s in log.status if s >= Status.FAULT_FEEDBACK]
        assert not faults, (log.fault, log.events)
        return
    t_fault = log.first(Status.FAULT_FEEDBACK)
    assert t_fault is not None, log.events
    immediate = sc.bus_off or sc.hot_motor or sc.lying_motor or sc.foreign_commander
    detectable = sc.fault_at + (0.0 if immediate else CAN.bus.reply_timeout)
    if sc.latency:
        detectable = sc.fault_at + CAN.bus.reply_timeout
    if sc.pushed_motor:  # the following error passes the reflex's threshold
        detectable = sc.fault_at + ctrl.guard.max_tracking_error[0] / sc.push_speed
    delay_periods = (t_fault - detectable) / dt
    assert delay_periods <= sc.detect_periods, (t_fault, detectable, log.events)
    assert log.fault  # reported
    # after the fault: stopped and held (the stream comes to rest)
    after = Q[int(len(Q) * 0.9) :]
    assert np.abs(np.diff(after, axis=0)).max() / dt < 0.05
    assert any("fault" in e for _, e in log.events)  # logged
    if sc.pushed_motor:
        assert f"tracking error: {sc.pushed_motor}" in log.fault


@pytest.mark.hil
def test_enable_fails_cleanly_without_motors(kin):
    from anthro_stack.targets.base import TargetError
    from anthro_stack.targets.can.target import CanTarget

    with (
        CanTarget(unique_channel("empty")) as target,
        pytest.raises(TargetError, match="no answer"),
    ):
        target.enable()


def _hold(can_cfg, seconds: float, scene=None, actuation=None):  # type: ignore[no-untyped-def]
    """Enable, then stream the home pose for ``seconds`` in real time; (sent, read) states."""
    import time

    from anthro_stack.hil.rig import MockRig
    from anthro_stack.runtime import realtime
    from anthro_stack.targets.can.target import CanTarget
    from anthro_stack.types import JointCommand
    from tests.robots import HOME_ARM

    q0 = np.array([*HOME_ARM, 0.04])
    if scene is not None:
        scene.reset_joints(q0)
    reads = []
    with (
        realtime(),
        MockRig(can_cfg, q0, scene=scene, actuation=actuation),
        CanTarget(can_cfg) as target,
    ):
        target.enable()
        hold = JointCommand(q0, np.zeros(8), np.zeros(8), 0.0)
        next_tick = time.perf_counter()
        for _ in range(round(seconds / target.dt)):
            next_tick += target.dt
            time.sleep(max(0.0, next_tick - time.perf_counter()))
            target.write(hold)
            reads.append(target.read_state())
        target.disable()
    return q0, reads


@pytest.mark.hil
def test_torque_feed_forward_holds_the_arm_up():
    # the cheap plant carries the URDF's weight: without the feed-forward the PD alone holds it
    # (and sags by g / kp), with it the motors only correct errors
    sag = []
    for ff in (False, True):
        cfg = unique_channel(f"ff_{ff}")
        cfg = dataclasses.replace(cfg, bus=dataclasses.replace(cfg.bus, torque_feed_forward=ff))
        q0, reads = _hold(cfg, 0.6)
        sag.append(np.abs(reads[-1].position - q0)[:7].max())
    assert sag[0] > 0.02  # shoulder: ~10 N m of weight on kp = 80 N m/rad
    assert sag[1] < 0.25 * sag[0]


@pytest.mark.hil
def test_rig_encoders_under_an_actuation_are_noisy_at_the_motor():
    from anthro_stack.envs import perturb
    from anthro_stack.randomization import NOMINAL
    from anthro_stack.sim import Scene

    p = NOMINAL.with_factor("encoder.position_noise_std", 0.003).sample(np.random.default_rng(0))
    cfg = unique_channel("encoder_noise")
    with Scene(with_cube=False) as scene:
        _, reads = _hold(
            cfg, 0.5, scene=scene, actuation=perturb.actuation(p, 1 / 240, "anthro_arm")
        )
    q = np.array([r.position for r in reads[20:]])
    wiggle = np.std(np.diff(q, axis=0), axis=0) / np.sqrt(2)  # reply-to-reply noise
    assert wiggle[:7] == pytest.approx(np.full(7, 0.003), rel=0.3)
    assert wiggle[7] == pytest.approx(0.003 / 50, rel=0.3)  # through the hand's lead screw


@pytest.mark.hil
def test_deploy_over_can_runs_a_profile_and_keeps_the_seeds_task():
    from anthro_stack import deploy

    run = dict(max_steps=6, capture=deploy.Capture(progress=False))
    nominal = deploy.run_can("push", "expert", 1, 11, channel="hil_dn", **run)
    realistic = deploy.run_can(
        "push", "expert", 1, 11, channel="hil_dr", randomization="realistic", **run
    )
    assert not realistic.faults, realistic.faults
    # every tick went to the bus and came back judged plain or shaped, never refused or stale
    assert set(realistic.statuses) <= {"OK", "CLAMPED"}, realistic.statuses
    assert nominal.seeds == realistic.seeds == [11]

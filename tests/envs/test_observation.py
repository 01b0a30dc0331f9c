"""The compiled observation is the layout's fields, with the numbers of their reference
computations bit for bit."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from anthro_stack.control.ik import ArmKinematics
from anthro_stack.envs.layout import observation_fields, slices
from anthro_stack.envs.observation import ObservationBuilder
from anthro_stack.types import JointCommand
from tests.robots import ROBOT


@pytest.fixture(scope="module")
def kin() -> ArmKinematics:
    return ArmKinematics(robot=ROBOT)


@pytest.mark.parametrize("task", ["push", "pick_and_place"])
@pytest.mark.parametrize("command_state", [False, True])
def test_the_observation_is_its_fields_reference_numbers(kin, rng, task, command_state):
    builder = ObservationBuilder(task, kin, command_state=command_state)
    sl = slices(observation_fields(task, command_state))
    for _ in range(300):
        q = np.append(kin.lower + (kin.upper - kin.lower) * rng.random(7), 0.04 * rng.random())
        qd = rng.standard_normal(8)
        pos, rpy, lin, ang = (rng.standard_normal(3) for _ in range(4))
        command = JointCommand(*(rng.standard_normal(8) for _ in range(3)), 0.0)
        o = builder.build(q, qd, pos, rpy, lin, ang, command=command)
        assert o.shape == (builder.size,)
        # the references: the chain's kinematics, numpy's J @ qd, Pinocchio's matrixToRpy
        R, p, J = kin.chain.forward_jacobian(q[:7])
        twist = J @ qd[:7]
        expected = {
            "ee_position": p,
            "ee_euler": np.asarray(pin.rpy.matrixToRpy(R)),
            "ee_linear_velocity": twist[:3],
            "ee_angular_velocity": twist[3:],
            "object_position": pos,
            "object_euler": rpy,
            "object_relative_position": pos - p,
            "object_linear_velocity": lin,
            "object_angular_velocity": ang,
        }
        if task == "pick_and_place":
            expected["hand_opening"] = q[7:]
        if command_state:
            expected["command_position_error"] = command.position - q
            expected["command_velocity_error"] = command.velocity - qd
            expected["command_acceleration"] = command.acceleration
        assert set(expected) == set(sl)
        for name, value in expected.items():
            assert np.array_equal(o[sl[name]], value), name


def test_a_command_state_observation_without_the_command_is_refused(kin):
    builder = ObservationBuilder("push", kin, command_state=True)
    q = np.zeros(8)
    with pytest.raises(ValueError, match="command_state observations need"):
        builder.build(q, q, *(np.zeros(3) for _ in range(4)))


def test_a_built_builder_compiles_nothing_whatever_arrays_it_is_given(
    kin, rng, compiled_specializations
):
    """The builder's call is compiled (or loaded) when it is built: a host loop's first
    observation (the CAN deployment's) does not stall on it, and read-only, non-contiguous or
    list inputs take the same compiled call, with the same numbers."""
    builder = ObservationBuilder("pick_and_place", kin)
    before = compiled_specializations()
    q, qd = rng.standard_normal(8), rng.standard_normal(8)
    cube = [rng.standard_normal(3) for _ in range(4)]
    plain = builder.build(q, qd, *cube)
    frozen = [x.copy() for x in (q, qd, *cube)]
    for x in frozen:
        x.setflags(write=False)
    strided = np.repeat(q, 2)[::2]
    assert builder.build(*frozen).tolist() == plain.tolist()
    assert builder.build(strided, qd.tolist(), *cube).tolist() == plain.tolist()
    assert compiled_specializations() == before

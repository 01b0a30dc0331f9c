"""PyBullet's C API on a scene's own physics server, for compiled per-tick loops.

The Python module keeps its client handles to itself, and each call through it costs a few
microseconds of argument parsing and list building: a control tick that reads the joints, writes
their targets and steps the physics spends more time there than in the physics. PyBullet's wheel
exports its C API, and its plugin interface hands every plugin an in-process client of the
server that loaded it. :func:`attach` loads a plugin of a few lines (``capi_plugin.c``, built
once per machine with the system's C compiler into the user's cache) that passes that client on;
the functions below call the C API with it from numba-compiled code, bit for bit what the Python
calls do (``tests/sim/test_capi.py``).

Where there is no C compiler, or the plugin does not load (a PyBullet with another plugin ABI),
:func:`attach` returns None and callers keep the Python path; :func:`unavailable` says why.
Handles are passed as ``uint64`` (a C pointer).
"""

from __future__ import annotations

import ctypes
import functools
from importlib import metadata
from pathlib import Path
from typing import Any

import llvmlite.binding as llvm
import numpy as np
import pybullet as p
from numba import njit, types
from numba.extending import intrinsic

import anthro_stack.native as native

#: the plugin's entry points are ``initPlugin`` + this suffix (PyBullet's plugin naming)
PLUGIN_SUFFIX = "_anthroCapi"

# Status types of the server's replies and the control mode, from PyBullet 3.2.x's
# SharedMemoryPublic.h (enum EnumSharedMemoryServerStatus, EnumControlMode). Every call below
# checks its reply's type and reports a failure on another one; :func:`attach` refuses a
# client whose sync reply is not of its type, and the scene one whose joint read differs from
# the Python module's (``Scene._check_capi``).
CMD_CLIENT_COMMAND_COMPLETED = 2
CMD_ACTUAL_STATE_UPDATE_COMPLETED = 21
CMD_DESIRED_STATE_RECEIVED_COMPLETED = 25
CMD_STEP_FORWARD_SIMULATION_COMPLETED = 26
CMD_SYNC_BODY_INFO_COMPLETED = 66
CONTROL_MODE_POSITION_VELOCITY_PD = p.POSITION_CONTROL
CONTROL_MODE_TORQUE = p.TORQUE_CONTROL

# The C API's functions that the compiled code below calls, by their C signatures (handles and
# pointers as uint64: one integer register either way). numba links them by name: registering
# their addresses before anything compiles or loads from numba's cache is what lets that cache
# hold the code.
_pybullet = ctypes.CDLL(p.__file__)


def _external(name: str, signature: Any) -> Any:
    llvm.add_symbol(name, ctypes.cast(getattr(_pybullet, name), ctypes.c_void_p).value)
    return types.ExternalFunction(name, signature)


u64, i32, f64 = types.uint64, types.intc, types.double
_sync_command = _external("b3InitSyncBodyInfoCommand", u64(u64))
_submit = _external("b3SubmitClientCommandAndWaitStatus", u64(u64, u64))
_status_type = _external("b3GetStatusType", i32(u64))
_state_command = _external("b3RequestActualStateCommandInit", u64(u64, i32))
# (status, then out-pointers for: body id, sizes of q and u, root frame, q, qdot, reactions;
# 0 for the ones not asked for)
_actual_state = _external("b3GetStatusActualState", i32(u64, u64, u64, u64, u64, u64, u64, u64))
_step_command = _external("b3InitStepSimulationCommand", u64(u64))
_control_command = _external("b3JointControlCommandInit2", u64(u64, i32, i32))
_set_position = _external("b3JointControlSetDesiredPosition", i32(u64, i32, f64))
_set_kp = _external("b3JointControlSetKp", i32(u64, i32, f64))
_set_velocity = _external("b3JointControlSetDesiredVelocity", i32(u64, i32, f64))
_set_kd = _external("b3JointControlSetKd", i32(u64, i32, f64))
_set_force = _external("b3JointControlSetMaximumForce", i32(u64, i32, f64))
_set_torque = _external("b3JointControlSetDesiredForceTorque", i32(u64, i32, f64))
_set_max_velocity = _external("b3JointControlSetMaximumVelocity", i32(u64, i32, f64))
_physics_command = _external("b3InitPhysicsParamCommand", u64(u64))
_set_time_step = _external("b3PhysicsParamSetTimeStep", i32(u64, f64))
del u64, i32, f64


@functools.cache
def _plugin() -> tuple[Path | None, str]:
    """The built plugin (built now if this machine has none yet) and, if None, why."""
    source = Path(__file__).with_name("capi_plugin.c")
    return native.build(
        "capi-plugin", [source], "c", ["-O2"], key=metadata.version("pybullet").encode()
    )


def unavailable() -> str:
    """Why :func:`attach` returns None on this machine ("" when it does not)."""
    return _plugin()[1]


def attach(client_id: int) -> int | None:
    """A C-API client of the physics server behind PyBullet client ``client_id``, or None.

    Loads the plugin into that server (once per server) and checks the client on a real
    reply."""
    path, _ = _plugin()
    if path is None:
        return None
    uid = p.loadPlugin(str(path), PLUGIN_SUFFIX, physicsClientId=client_id)
    if uid < 0:
        return None
    # (executing the plugin makes it note this server's client, also if it was loaded before)
    p.executePluginCommand(uid, physicsClientId=client_id)
    lib = ctypes.CDLL(str(path))
    lib.anthro_capi_client.restype = ctypes.c_uint64
    handle = int(lib.anthro_capi_client())
    if handle == 0 or not sync(handle):
        return None
    return handle


@njit(cache=True)
def _sync(handle: np.uint64) -> int:  # pragma: no cover - compiled
    return int(_status_type(_submit(handle, _sync_command(handle))))


def sync(handle: int) -> bool:
    """Let the client learn the server's bodies (for C-API calls that look them up; the
    functions below do not)."""
    return bool(_sync(np.uint64(handle)) == CMD_SYNC_BODY_INFO_COMPLETED)


@intrinsic
def _doubles_at(typingctx, address):
    """The C array of doubles at ``address`` (a uint64), as numba's pointer type."""
    pointer = types.CPointer(types.float64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(pointer))

    return pointer(types.uint64), codegen


@njit(cache=True)
def _request_state(  # pragma: no cover - compiled
    handle: np.uint64, body: int, slots: np.ndarray
) -> bool:
    """Ask the server for ``body``'s state: the reply's position and velocity arrays' addresses
    land in ``slots`` (valid until the client's next command). False if the server did not
    answer with a state."""
    status = _submit(handle, _state_command(handle, body))
    if _status_type(status) != CMD_ACTUAL_STATE_UPDATE_COMPLETED:
        return False
    out = slots.ctypes.data
    return _actual_state(status, 0, 0, 0, 0, out, out + 8, 0) != 0


@njit(cache=True)
def read_joint_states(  # pragma: no cover - compiled
    handle: np.uint64,
    body: int,
    q_index: np.ndarray,
    u_index: np.ndarray,
    slots: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
) -> bool:
    """Positions and velocities of ``body``'s joints whose position and velocity indices are
    ``q_index`` and ``u_index`` (int32, PyBullet's ``getJointInfo`` fields 3 and 4) into ``q``,
    ``qd``: the numbers ``getJointStates`` returns, read from the server's state reply;
    ``slots``: 2 uint64 (where the reply's array pointers land). False if the server did not
    answer with a state (then nothing is written)."""
    if not _request_state(handle, body, slots):
        return False
    positions: Any = _doubles_at(slots[0])  # type: ignore[call-arg]
    velocities: Any = _doubles_at(slots[1])
    for k in range(q_index.size):
        q[k] = positions[q_index[k]]
        qd[k] = velocities[u_index[k]]
    return True


@njit(cache=True)
def read_base_state(  # pragma: no cover - compiled
    handle: np.uint64,
    body: int,
    slots: np.ndarray,
    position: np.ndarray,
    orientation: np.ndarray,
    linear: np.ndarray,
    angular: np.ndarray,
) -> bool:
    """The base position (3), orientation (quaternion x, y, z, w), linear and angular velocity
    (3 each) of free-floating ``body``: the numbers ``getBasePositionAndOrientation`` and
    ``getBaseVelocity`` return (the state reply's first 7 positions and 6 velocities), from one
    reply; ``slots`` as in :func:`read_joint_states`. False if the server did not answer with
    a state (then nothing is written)."""
    if not _request_state(handle, body, slots):
        return False
    q: Any = _doubles_at(slots[0])  # type: ignore[call-arg]
    u: Any = _doubles_at(slots[1])
    for k in range(3):
        position[k] = q[k]
        linear[k] = u[k]
        angular[k] = u[3 + k]
    for k in range(4):
        orientation[k] = q[3 + k]
    return True


@njit(cache=True)
def set_position_targets(  # pragma: no cover - compiled
    handle: np.uint64,
    body: int,
    q_index: np.ndarray,
    u_index: np.ndarray,
    position: np.ndarray,
    velocity: np.ndarray,
    force: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
) -> bool:
    """``setJointMotorControlArray(POSITION_CONTROL, ...)`` on the joints whose position and
    velocity indices are ``q_index`` and ``u_index`` (int32), in PyBullet's order of calls;
    False if the server did not take the targets."""
    command = _control_command(handle, body, CONTROL_MODE_POSITION_VELOCITY_PD)
    for k in range(q_index.size):
        _set_position(command, q_index[k], position[k])
        _set_kp(command, u_index[k], kp[k])
        _set_velocity(command, u_index[k], velocity[k])
        _set_kd(command, u_index[k], kd[k])
        _set_force(command, u_index[k], force[k])
    return bool(_status_type(_submit(handle, command)) == CMD_DESIRED_STATE_RECEIVED_COMPLETED)


@njit(cache=True)
def set_position_target(  # pragma: no cover - compiled
    handle: np.uint64,
    body: int,
    q_index: int,
    u_index: int,
    position: float,
    velocity: float,
    force: float,
    kp: float,
    kd: float,
    max_velocity: float,
) -> bool:
    """``setJointMotorControl2(POSITION_CONTROL, ...)`` on one joint (position index
    ``q_index``, velocity index ``u_index``), with its speed capped at ``max_velocity`` (> 0),
    in PyBullet's order of calls; False if the server did not take it."""
    command = _control_command(handle, body, CONTROL_MODE_POSITION_VELOCITY_PD)
    if max_velocity > 0:
        _set_max_velocity(command, u_index, max_velocity)
    _set_position(command, q_index, position)
    _set_kp(command, u_index, kp)
    _set_velocity(command, u_index, velocity)
    _set_kd(command, u_index, kd)
    _set_force(command, u_index, force)
    return bool(_status_type(_submit(handle, command)) == CMD_DESIRED_STATE_RECEIVED_COMPLETED)


@njit(cache=True)
def set_torques(  # pragma: no cover - compiled
    handle: np.uint64, body: int, u_index: np.ndarray, torque: np.ndarray
) -> bool:
    """``setJointMotorControlArray(TORQUE_CONTROL, forces=torque)`` on the joints whose
    velocity indices are the first ``torque.size`` of ``u_index`` (int32) [N m; N], for the
    next physics step; False if the server did not take them."""
    command = _control_command(handle, body, CONTROL_MODE_TORQUE)
    for k in range(torque.size):
        _set_torque(command, u_index[k], torque[k])
    return bool(_status_type(_submit(handle, command)) == CMD_DESIRED_STATE_RECEIVED_COMPLETED)


@njit(cache=True)
def step_simulation(handle: np.uint64) -> bool:  # pragma: no cover - compiled
    """One physics step (``stepSimulation``); False if the server did not complete it."""
    status = _submit(handle, _step_command(handle))
    return bool(_status_type(status) == CMD_STEP_FORWARD_SIMULATION_COMPLETED)


@njit(cache=True)
def set_time_step(handle: np.uint64, time_step: float) -> bool:  # pragma: no cover - compiled
    """``setTimeStep(time_step)`` [s]: the length of the following physics steps; False if the
    server did not take it."""
    command = _physics_command(handle)
    _set_time_step(command, time_step)
    return bool(_status_type(_submit(handle, command)) == CMD_CLIENT_COMMAND_COMPLETED)

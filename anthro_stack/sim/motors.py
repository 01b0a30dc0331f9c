"""Torque-level motor models on a :class:`~anthro_stack.sim.scene.Scene`'s joints: the MIT PD law
of the CAN motors' firmware and Coulomb joint friction. The PyBullet target and the HIL rig's
PyBullet plant both step the physics through :class:`MitMotors`.

PyBullet integrates an applied torque explicitly, so a stiff PD on a light link diverges: the
law runs ``substeps`` physics steps per nominal step and each joint's gains are capped at
``kd <= KD_STABILITY M / h`` and ``kp <= KP_STABILITY M / h^2`` (h the substep, M the inertia
the joint drives at the start pose, :meth:`Scene.joint_inertia`; the wrist drives ~1e-3 kg m^2,
the hand's pads 0.06 kg). :attr:`MitMotors.capped` says where the caps bite.

Each motor also has a **torque-speed envelope** (back-EMF): the torque it can drive *in the
direction it is turning* falls linearly from ``max_torque`` at rest to zero at its no-load speed,
``NO_LOAD_SPEED`` times the joint's URDF velocity limit (the rated speed); braking torque stays
available in full. So the law cannot drive a joint faster than a real motor could, even with a
large position error (external forces, e.g. contact, still can).

Units: rad, rad/s, N m (the hand: m, m/s, N), s.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from anthro_stack.sim.scene import Scene

KD_STABILITY = 0.5
KP_STABILITY = 0.25
#: physics substeps per nominal step under the MIT law
MIT_SUBSTEPS = 4
#: explicit Coulomb friction: per substep h at most the torque that stops FRICTION_STOP of the
#: joint's speed, tau_f = -clip(FRICTION_STOP M v / h, -f, f) (a bare -f sign(v) chatters)
FRICTION_STOP = 0.5
#: no-load speed / the URDF velocity limit: geared BLDC joint motors are rated at ~80 % of their
#: no-load speed
NO_LOAD_SPEED = 1.25


@njit(cache=True)
def _envelope(tau: float, v: float, max_torque: float, no_load_speed: float) -> float:
    """``tau`` limited by the torque-speed line: where it drives the joint the way it turns
    (tau v > 0), |tau| <= max_torque (1 - |v| / no_load_speed), and 0 beyond the no-load
    speed; braking torque (tau v <= 0) is kept."""
    if tau * v > 0.0:
        available = max_torque * min(max(1.0 - abs(v) / no_load_speed, 0.0), 1.0)
        tau = min(max(tau, -available), available)
    return tau


@njit(cache=True)
def _friction(v: float, friction: float, inertia: float, h: float) -> float:
    """Coulomb friction ``friction`` [N m] opposing joint velocity ``v``, at most what stops
    ``FRICTION_STOP`` of it within one step of ``h`` seconds."""
    return -min(max(FRICTION_STOP * inertia * v / h, -friction), friction)


class MitCommand(NamedTuple):
    """One MIT command per joint (C-contiguous float64 arrays): the target ``position``
    q* [rad; m for the hand], ``velocity`` v* [rad/s; m/s] and feed-forward ``torque`` tau_ff
    [N m; N]."""

    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray


class MitModel(NamedTuple):
    """The per-joint motor constants of :func:`mit_torque` (C-contiguous float64 arrays but
    ``friction``): the gains ``kp`` [N m/rad], ``kd`` [N m s/rad], the torque limit
    ``max_torque`` [N m], the ``no_load_speed`` [rad/s], the Coulomb ``friction`` [N m] (one for
    all joints) and the ``inertia`` each joint drives [kg m^2] (the hand: N/m, N s/m, N, m/s, N,
    kg)."""

    kp: np.ndarray
    kd: np.ndarray
    max_torque: np.ndarray
    no_load_speed: np.ndarray
    friction: float
    inertia: np.ndarray


@njit(cache=True)
def mit_torque(  # pragma: no cover - compiled
    command: MitCommand,
    qm: np.ndarray,
    vm: np.ndarray,
    model: MitModel,
    h: float,
) -> np.ndarray:
    """One substep's joint torques at the measured joint positions ``qm`` and velocities
    ``vm`` in one compiled pass: the MIT law of ``command`` under ``model``'s gains, clipped to
    its ``max_torque``, then the torque-speed envelope, then Coulomb friction over a substep of
    ``h`` seconds."""
    q, v, tau_ff = command.position, command.velocity, command.torque
    kp, kd, max_torque = model.kp, model.kd, model.max_torque
    no_load_speed, friction, inertia = model.no_load_speed, model.friction, model.inertia
    n = q.size
    tau = np.empty(n)
    for i in range(n):
        t = kp[i] * (q[i] - qm[i]) + kd[i] * (v[i] - vm[i]) + tau_ff[i]
        t = _envelope(min(max(t, -max_torque[i]), max_torque[i]), vm[i], max_torque[i],
                      no_load_speed[i])  # fmt: skip
        if friction > 0.0:
            t += _friction(vm[i], friction, inertia[i], h)
        tau[i] = t
    return tau


class MitMotors:
    """The MIT law ``tau = kp (q* - q) + kd (v* - v) + tau_ff``, clipped to ``max_torque`` per
    joint and to the torque-speed envelope (module docstring), plus ``friction``, on the arm
    joints of ``scene`` (whose motors must be released).

    The hand is a lead-screw slider: its motor turns the screw, and the pad rides on the nut,
    which a load cannot backdrive. So its MIT command moves the nut (the scene's screw,
    :meth:`Scene.drive_hand`: at up to the hand's URDF speed, the pad held there by the
    screw's forces), not a torque on the pad; a hand motor without gains (kp = kd = 0: limp
    firmware) leaves the nut where it is. A PD force on the pad itself, capped in stiffness
    for explicit integration (~14 kN/m), let contact push the pad millimetres off and spring it
    back at several times its speed limit (``docs/results/diagnostics/mit_hand.py``). The
    hand's entries of ``max_torque``, ``kp`` and ``kd`` (beyond on/off) and :attr:`capped`
    therefore do not apply.
    """

    def __init__(
        self,
        scene: Scene,
        max_torque: np.ndarray,
        friction: float = 0.0,
        substeps: int = MIT_SUBSTEPS,
    ) -> None:
        if substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {substeps}")
        self.scene = scene
        self.max_torque = np.ascontiguousarray(max_torque, dtype=np.float64)
        self.friction, self.substeps = friction, substeps
        self.inertia = scene.joint_inertia()
        h = scene.config.time_step / substeps
        self.kp_cap = KP_STABILITY * self.inertia / h**2
        self.kd_cap = KD_STABILITY * self.inertia / h
        self.capped = np.zeros(len(self.inertia), dtype=bool)
        #: speed at which a motor's driving torque reaches zero [rad/s; m/s for the hand]
        self.no_load_speed = NO_LOAD_SPEED * np.ascontiguousarray(scene.max_velocity, dtype=float)
        self.inertia = np.ascontiguousarray(self.inertia, dtype=np.float64)
        # compile (or load) the torque kernel now: a first call inside a real-time loop stalls it
        zero = np.zeros(len(self.inertia))
        mit_torque(
            MitCommand(zero, zero, zero), zero, zero,
            MitModel(zero, zero, self.max_torque, self.no_load_speed, 0.0, self.inertia), 1.0,
        )  # fmt: skip

    def caps(self, kp: np.ndarray, kd: np.ndarray) -> np.ndarray:
        """Per joint: whether gains ``kp``, ``kd`` are capped for stability (never the hand,
        which runs through its screw: class docstring)."""
        capped = (np.asarray(kp) > self.kp_cap) | (np.asarray(kd) > self.kd_cap)
        capped[-1] = False
        return capped

    def advance(
        self,
        q: np.ndarray,
        v: np.ndarray,
        kp: np.ndarray,
        kd: np.ndarray,
        tau_ff: np.ndarray,
        duration: float,
    ) -> None:
        """Hold the command (q*, v*, kp, kd, tau_ff) for ``duration`` seconds of physics: the
        hand's screw drive, then the substeps (each: the joints read, :func:`mit_torque`, the
        arm's torques applied, one physics step) at their time step, and the nominal time step
        back."""
        self.capped = self.caps(kp, kd)
        q, v, tau_ff = (np.ascontiguousarray(x, dtype=np.float64) for x in (q, v, tau_ff))
        hand = len(q) - 1
        hand_on = bool(kp[hand] > 0.0 or kd[hand] > 0.0)
        kp_, kd_ = np.minimum(kp, self.kp_cap), np.minimum(kd, self.kd_cap)
        s = self.scene
        nominal = float(s.config.time_step)
        s.drive_hand(float(q[hand]) if hand_on else None, float(v[hand]), duration)
        n, h = substep_count(self.substeps, nominal, duration)
        s.set_time_step(h)
        command = MitCommand(q, v, tau_ff)
        model = MitModel(
            kp_, kd_, self.max_torque, self.no_load_speed, float(self.friction), self.inertia
        )
        for _ in range(n):
            qm, vm = s.joint_states()
            tau = mit_torque(command, qm, vm, model, h)
            s.apply_torques(tau[:hand])
            s.step()
        s.set_time_step(nominal)


def substep_count(substeps: int, nominal: float, duration: float) -> tuple[int, float]:
    """The MIT law's physics substeps for a tick of ``duration`` [s] (``substeps`` per nominal
    step of ``nominal`` [s]) and their length [s]."""
    n = substeps * max(1, round(float(duration) / nominal))
    return n, duration / n

"""The scene: a table, a robot (:class:`~anthro_stack.robot.RobotSpec`) at its edge, and
(optionally) a cube.

Thin typed getters and setters keyed by joint/link name, in the style of panda-gym's
``pybullet.py``; everything else in the stack talks to PyBullet through this class. The world
frame is the arm's base frame: origin at the foot of the pedestal on the table top (z = 0 is the
table surface), x forward over the table, z up. Units: m, rad, s, kg, N.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from anthro_stack.robot import RobotSpec, load_robot
from anthro_stack.sim.pybullet_hooks import c_stdout_silenced
from anthro_stack.sim.scene_config import SceneConfig

#: The hand's lead screw (:meth:`Scene.set_position_targets`): the pad is "at the nut" while it
#: lags the nut by at most NUT_AT [m] in the way the nut drives it, "stalled" (on the cube) up to
#: NUT_STALL [m], "backdriven" beyond.
NUT_AT = 0.0005
NUT_STALL = 0.002
#: PyBullet's position-motor gains (its defaults) for the drives this module sets itself [1]
POSITION_GAIN, VELOCITY_GAIN = 0.1, 1.0


class Scene:
    """A PyBullet DIRECT client holding the table, the arm and (optionally) the cube.

    ``visuals=False`` loads the arm without its visual shapes: the same bodies, shapes and
    physics bit for bit, a cheaper rebuild, and :meth:`render`
    refused (an env without ``render_mode`` takes it). ``robot``: default ``anthro_arm``.

    Joint vectors are the robot's commanded joints (``robot.commanded``: the arm's, then the
    gripper's); a mimic finger is driven to its leader's target with it. The gripper's drive is
    the robot file's ``gripper.drive``: a position motor, or the anthro hand's lead screw
    (:meth:`_hand_screw`).
    """

    def __init__(
        self,
        config: SceneConfig = SceneConfig(),
        with_cube: bool = False,
        visuals: bool = True,
        robot: RobotSpec | None = None,
    ) -> None:
        self.robot_spec = load_robot() if robot is None else robot
        if self.robot_spec.gripper.kind == "none":
            raise ValueError(f"robot {self.robot_spec.name!r} has no gripper; the scene needs one")
        self.config = config
        self.with_cube = with_cube
        self.visuals = visuals
        with c_stdout_silenced():  # PyBullet prints argv[0] and its build time on connect
            self.client = BulletClient(connection_mode=p.DIRECT)
        #: how many times the world was built (a reset in place counts as a build)
        self.builds = 0
        self._build()

    def rebuild(self, config: SceneConfig | None = None, full: bool = False) -> None:
        """A bit-exact fresh start of the physics world, with ``config`` from now on if given
        (a randomized episode's cube and table).

        PyBullet's saveState/restoreState does not bring back the contact and solver caches,
        so an episode after a different history would diverge. Where the episode changed
        nothing but the motion (the same config, the arm's dynamics as built), the world is
        reset in place: the cube removed and made anew (its contacts and their solver caches
        go with it; it gets its id back), goal markers removed, one physics step of the arm
        alone with its motors off (for its solver state, see :meth:`_reset_in_place`), the
        arm's motors and joints and the time step back to the build's - the episodes of a
        full rebuild bit for bit (``tests/sim/test_scene.py``) for a fraction of its cost.
        Otherwise (or ``full``) the world is reset and every body loaded again (3-6 ms, mostly
        ``loadURDF``).
        """
        same = config is None or config == self.config
        if same and not full and self._pristine and self.cube is not None:
            self._reset_in_place()
            return
        if config is not None:
            self.config = config
        self.client.resetSimulation()
        self._build()

    def _reset_in_place(self) -> None:
        c, config = self.client, self.config
        for marker in reversed(self._markers):
            c.removeBody(marker)
        self._markers.clear()
        c.removeBody(self.cube)  # (last: PyBullet hands the last freed id out first)
        c.setTimeStep(config.time_step)
        # One physics step of the arm alone with its motors off, before it goes home: some
        # solver state of the arm (which one is not shown) survives a reset of its joints and
        # changes where the solver stops early, so a cube's first contacts after some
        # histories came out differently from a fresh build's; this step removes it
        # (docs/results/diagnostics/reset_history.py; tests/sim/test_scene.py).
        self._motors_off()
        c.stepSimulation()
        self._add_cube()
        self._start_motion()

    def _motors_off(self) -> None:
        """PyBullet's default velocity motors off on every joint (joint damping comes from the
        URDF)."""
        c = self.client
        for i in range(c.getNumJoints(self.robot)):
            c.setJointMotorControl2(self.robot, i, p.VELOCITY_CONTROL, force=0.0)

    def _start_motion(self) -> None:
        """The motion as a build leaves it: the motors off (:meth:`_motors_off`), the lead
        screw unset, the arm at home at rest; one more build."""
        self._motors_off()
        # the lead screw's state (:meth:`_hand_screw`): the nut [m] (NaN: none yet), the way it
        # last moved (+1 opening, -1 closing, 0 not yet) and the pad's position at the last
        # joint read [m] (NaN: none yet)
        self._nut, self._nut_dir, self._pad = math.nan, 0.0, math.nan
        self.builds += 1
        self.reset_joints(np.array([*self.robot_spec.home, self._gripper_closed]))

    def _build(self) -> None:
        config, with_cube, spec = self.config, self.with_cube, self.robot_spec
        c = self.client
        c.setGravity(0.0, 0.0, -9.81)
        c.setTimeStep(config.time_step)
        c.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        sx, sy = config.table_size
        table_shape = c.createCollisionShape(p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, 0.02])
        table_visual = c.createVisualShape(
            p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, 0.02], rgbaColor=[0.55, 0.45, 0.35, 1]
        )
        self.table = c.createMultiBody(
            0.0,
            table_shape,
            table_visual,
            [config.table_x_min + sx / 2, 0.0, config.table_height - 0.02],
        )
        c.changeDynamics(self.table, -1, lateralFriction=config.table_friction)
        flags = p.URDF_USE_INERTIA_FROM_FILE
        if config.merge_fixed_links:
            flags |= p.URDF_MERGE_FIXED_LINKS
        if not self.visuals:
            flags |= p.URDF_IGNORE_VISUAL_SHAPES
        # PyBullet prints a line per merged link on every load (every env reset).
        with c_stdout_silenced(config.merge_fixed_links):
            self.robot = c.loadURDF(
                str(spec.urdf_path), basePosition=[0.0, 0.0, 0.0], useFixedBase=True, flags=flags
            )
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for i in range(c.getNumJoints(self.robot)):
            info = c.getJointInfo(self.robot, i)
            self.link_index[info[12].decode()] = i
            if info[2] != p.JOINT_FIXED:
                self.joint_index[info[1].decode()] = i
        missing = [n for n in spec.joints if n not in self.joint_index]
        if missing:
            raise RuntimeError(f"{spec.urdf_path}: PyBullet has no movable joints {missing}")
        self.indices = [self.joint_index[n] for n in spec.commanded]
        self.arm_indices = [self.joint_index[n] for n in spec.arm_joints]
        self.hand_index = self.indices[-1]
        #: the mimic finger's joint (driven to the gripper's target), or None
        self.mimic_index = (
            self.joint_index[spec.gripper.joints[1]] if len(spec.gripper.joints) > 1 else None
        )
        self._lead_screw = spec.gripper.drive == "lead_screw"
        lower = 8  # (getJointInfo's field: the joint's lower limit)
        self._gripper_closed = float(c.getJointInfo(self.robot, self.hand_index)[lower])
        #: every movable joint in PyBullet's order (its mass matrix's)
        self.movable = sorted(self.joint_index.values())
        self.effort = np.array([c.getJointInfo(self.robot, i)[10] for i in self.indices])
        #: the position motors' force caps while the hand holds [N m; N for the hand]: the URDF
        #: efforts, the hand's raised to its holding force (``SceneConfig.hand_holding_force``);
        #: while it drives, the hand's cap is its URDF effort
        self.motor_force = self.effort.copy()
        hand = self.indices.index(self.hand_index)
        if self._lead_screw:
            self.motor_force[hand] = max(self.effort[hand], config.hand_holding_force)
        self._hold_force = float(self.motor_force[hand])
        self._drive_force = float(self.effort[hand])
        #: the URDF's velocity limits [rad/s, m/s]: the position motors' speed cap (see
        #: :meth:`engage_position_motors`)
        self.max_velocity = np.array([c.getJointInfo(self.robot, i)[11] for i in self.indices])
        self._hand_speed = float(self.max_velocity[hand])  # the nut's speed limit [m/s]
        self._motor_force_list = self.motor_force.tolist()
        #: the per-tick drive: the commanded joints, then the mimic finger (its URDF effort)
        self._drive_indices = list(self.indices)
        if self.mimic_index is not None:
            self._drive_indices.append(self.mimic_index)
            self._motor_force_list.append(float(c.getJointInfo(self.robot, self.mimic_index)[10]))
        self._cid = c._client
        # per-joint gain lists by (position_gain, velocity_gain), built once
        self._gains: dict[tuple[float, float], tuple[list[float], list[float]]] = {}
        self.cube: int | None = None
        #: goal markers of this build (removed by a reset in place)
        self._markers: list[int] = []
        #: whether the world differs from its build by the motion alone (see :meth:`rebuild`)
        self._pristine = True
        if with_cube:
            half = config.cube_size / 2
            self._cube_shapes = (
                c.createCollisionShape(p.GEOM_BOX, halfExtents=[half] * 3),
                c.createVisualShape(
                    p.GEOM_BOX, halfExtents=[half] * 3, rgbaColor=[0.1, 0.5, 0.9, 1]
                ),
            )
            self._add_cube()
        self._start_motion()

    def _add_cube(self) -> None:
        c, config = self.client, self.config
        shape, visual = self._cube_shapes
        self.cube = c.createMultiBody(
            config.cube_mass, shape, visual, [0.3, 0.0, config.table_height + config.cube_size / 2]
        )
        c.changeDynamics(
            self.cube,
            -1,
            lateralFriction=config.cube_friction,
            spinningFriction=config.cube_spinning_friction,
            rollingFriction=config.cube_rolling_friction,
        )

    # --- joints -------------------------------------------------------------------------
    def reset_joints(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Teleport the commanded joints (a mimic with its leader) to ``q`` (rad, m) with
        velocity ``qd`` (default 0)."""
        qd = np.zeros(len(self.indices)) if qd is None else qd
        for i, qi, vi in zip(self.indices, q, qd, strict=True):
            self.client.resetJointState(self.robot, i, float(qi), float(vi))
        if self.mimic_index is not None:
            self.client.resetJointState(self.robot, self.mimic_index, float(q[-1]), float(qd[-1]))

    def positions(self) -> np.ndarray:
        """Positions of the commanded joints, read without touching anything (:meth:`joint_states`
        also keeps the hand's opening for the hand motor's model)."""
        states = p.getJointStates(self.robot, self.indices, physicsClientId=self._cid)
        return np.array([st[0] for st in states])

    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of the commanded joints (arm, then gripper)."""
        # The per-tick calls go to the pybullet module directly: BulletClient builds a
        # functools.partial on every attribute access.
        states = p.getJointStates(self.robot, self.indices, physicsClientId=self._cid)
        q, qd, _, _ = zip(*states, strict=True)
        self._pad = q[-1]
        return np.array(q), np.array(qd)

    def set_position_targets(
        self,
        q: np.ndarray,
        position_gain: float,
        velocity_gain: float,
        qd: np.ndarray | None = None,
        dt: float | None = None,
    ) -> None:
        """Position-control targets for the commanded joints, forces limited to the URDF
        efforts; a lead-screw hand through its screw (:meth:`_hand_screw`) over a tick of ``dt``
        seconds (default: one physics step); a mimic finger to the gripper's target."""
        targets = np.asarray(q, dtype=float).tolist()
        velocities = [0.0] * len(targets) if qd is None else np.asarray(qd, dtype=float).tolist()
        forces = self._motor_force_list
        if self._lead_screw:
            hand = len(self.indices) - 1
            targets[-1], velocities[-1], hand_force = self.hand_drive(
                targets[-1], velocities[-1], self.config.time_step if dt is None else dt
            )
            if hand_force != forces[hand]:
                forces = [*forces[:hand], hand_force, *forces[hand + 1 :]]
        if self.mimic_index is not None:
            targets.append(targets[-1])
            velocities.append(velocities[-1])
        n = len(targets)
        gains = self._gains.get((position_gain, velocity_gain))
        if gains is None:
            gains = self._gains[(position_gain, velocity_gain)] = (
                [float(position_gain)] * n,
                [float(velocity_gain)] * n,
            )
        p.setJointMotorControlArray(
            self.robot,
            self._drive_indices,
            p.POSITION_CONTROL,
            targetPositions=targets,
            targetVelocities=velocities,
            forces=forces,
            positionGains=gains[0],
            velocityGains=gains[1],
            physicsClientId=self._cid,
        )

    def hand_drive(
        self, command: float | None, velocity: float, dt: float
    ) -> tuple[float, float, float]:
        """The hand's position motor for one tick of ``dt`` seconds through its lead screw
        (:meth:`_hand_screw`): (target [m], feed-forward velocity [m/s], force cap [N]) for the
        hand command ``command`` [m] at ``velocity`` [m/s]. The command's velocity is fed
        forward only while the nut is at the command. ``command`` None: the screw's motor gets
        no commands (limp firmware), and the nut, which cannot be backdriven, holds. A gripper
        with a position drive gets its command as it is (None: it holds where it is) and its
        URDF effort."""
        if not self._lead_screw:
            if command is None:
                state = p.getJointState(self.robot, self.hand_index, physicsClientId=self._cid)
                return float(state[0]), 0.0, self._drive_force
            return command, velocity, self._drive_force
        if command is None:
            if math.isnan(self._nut):  # no nut yet: it holds where the pad is
                state = p.getJointState(self.robot, self.hand_index, physicsClientId=self._cid)
                self._nut, self._nut_dir = float(state[0]), 0.0
            return self._nut, 0.0, self._hold_force
        target, force = self._hand_screw(command, dt)
        return target, (velocity if target == command else 0.0), force

    def drive_hand(
        self,
        command: float | None,
        velocity: float,
        dt: float,
        position_gain: float = POSITION_GAIN,
        velocity_gain: float = VELOCITY_GAIN,
    ) -> None:
        """The hand alone through its lead screw (:meth:`hand_drive`), for plants whose arm
        joints are torque-driven (the MIT law) or driven one by one; the other joints' motors
        are left as they are. The motor's speed cap is the URDF's."""
        target, qd, force = self.hand_drive(command, velocity, dt)
        for index in (self.hand_index, self.mimic_index):
            if index is None:
                continue
            p.setJointMotorControl2(
                self.robot,
                index,
                p.POSITION_CONTROL,
                targetPosition=target,
                targetVelocity=qd,
                force=force,
                positionGain=position_gain,
                velocityGain=velocity_gain,
                maxVelocity=self._hand_speed,
                physicsClientId=self._cid,
            )

    def _hand_screw(self, command: float, dt: float) -> tuple[float, float]:
        """The hand's lead screw for one tick of ``dt`` seconds: (the motor's target [m], its
        force cap [N]) for the hand command ``command`` [m].

        The nut moves towards the command at up to the hand's URDF speed; the pad rides on it.
        Where the pad was last measured (:meth:`joint_states`) says what the screw is doing, by
        how far the pad lags the nut in the way the nut drives it: up to ``NUT_AT`` it is at the
        nut (the nut moves on; the cap is the holding force, so a load cannot backdrive it); up
        to ``NUT_STALL`` the nut presses it onto something (the nut stays; the cap is the
        drive's force: the grasp's squeeze); beyond that a load has pushed it back (the nut
        stays; the holding force pulls the pad back to it). A command that turns back moves the
        nut whatever the lag (releasing). Before the first read the nut is where the pad was
        engaged (:meth:`engage_position_motors`), or the first command."""
        nut, way = self._nut, self._nut_dir
        if math.isnan(nut):
            nut, way = command, 0.0
        reach = self._hand_speed * dt
        step = min(max(command - nut, -reach), reach)
        lag = 0.0 if math.isnan(self._pad) else (nut - self._pad) * way
        if lag <= NUT_AT or step * way < 0.0:
            if step != 0.0:
                # within reach the nut is the command itself (exactly: its feed-forward applies)
                nut = command if abs(command - nut) <= reach else nut + step
                way = 1.0 if step > 0.0 else -1.0
            force = self._hold_force
        elif lag <= NUT_STALL:
            force = self._drive_force
        else:
            force = self._hold_force
        self._nut, self._nut_dir = nut, way
        return nut, force

    def engage_position_motors(self, q: np.ndarray) -> None:
        """Switch the commanded joints (and a mimic) to position motors holding ``q``, each
        capped at its URDF velocity limit and :attr:`motor_force`, as a real drive is.

        PyBullet's position motor otherwise has no speed cap: after contact it catches up with
        its target at many times the joint's limit. The cap (PyBullet's ``maxVelocity``, only
        settable per joint) persists across later ``setJointMotorControlArray`` calls in the
        same mode, so the per-tick :meth:`set_position_targets` keeps it; a mode change (e.g.
        :meth:`release_motors`) drops it, so call this again after one."""
        self._nut, self._nut_dir = float(q[-1]), 0.0
        joints = list(enumerate(self.indices))
        if self.mimic_index is not None:
            joints.append((len(self.indices) - 1, self.mimic_index))
        for j, idx in joints:
            p.setJointMotorControl2(
                self.robot,
                idx,
                p.POSITION_CONTROL,
                targetPosition=float(q[j]),
                force=float(self.motor_force[j]),
                maxVelocity=float(self.max_velocity[j]),
                physicsClientId=self._cid,
            )

    def drive_motors(
        self, q: np.ndarray, qd: np.ndarray, max_force: np.ndarray, active: np.ndarray
    ) -> None:
        """Motor-side tracking for the HIL plant, one physics step: active arm joints follow
        (q, qd) with PyBullet's position motor limited to ``max_force``, inactive ones go limp;
        the hand through its lead screw (:meth:`drive_hand`: ``max_force`` does not apply,
        the screw's forces do; an inactive hand's nut holds)."""
        hand = len(self.indices) - 1
        self.drive_hand(float(q[hand]) if active[hand] else None, float(qd[hand]),
                        self.config.time_step)  # fmt: skip
        for i, idx in enumerate(self.indices[:hand]):
            if active[i]:
                self.client.setJointMotorControl2(
                    self.robot,
                    idx,
                    p.POSITION_CONTROL,
                    targetPosition=float(q[i]),
                    targetVelocity=float(qd[i]),
                    force=float(max_force[i]),
                    positionGain=POSITION_GAIN,
                    velocityGain=VELOCITY_GAIN,
                    maxVelocity=float(self.max_velocity[i]),
                )
            else:
                self.client.setJointMotorControl2(self.robot, idx, p.VELOCITY_CONTROL, force=0.0)

    def release_motors(self) -> None:
        """Zero-force velocity motors on every joint: the arm goes limp (the hand too: a
        torque-driven plant that keeps its screw calls :meth:`drive_hand` every tick)."""
        self._nut, self._nut_dir = math.nan, 0.0
        for i in self._drive_indices:
            self.client.setJointMotorControl2(self.robot, i, p.VELOCITY_CONTROL, force=0.0)

    def apply_torques(self, tau: np.ndarray) -> None:
        """Joint torques [N m; N for the hand] on the first ``len(tau)`` joints (7: the arm,
        8: with the hand) for the next physics step only (PyBullet clears applied torques
        after each step); added to whatever motor is active."""
        p.setJointMotorControlArray(
            self.robot,
            self.indices[: len(tau)],
            p.TORQUE_CONTROL,
            forces=np.asarray(tau, dtype=float).tolist(),
            physicsClientId=self._cid,
        )

    def scale_arm_dynamics(
        self, mass_scale: float = 1.0, inertia_scale: float = 1.0, damping_scale: float = 1.0
    ) -> None:
        """Scale every moving link's mass and inertia and every joint's damping against the
        URDF's values (call after a (re)build; the next build starts from the URDF again)."""
        if mass_scale == inertia_scale == damping_scale == 1.0:
            return
        self._pristine = False  # (the next rebuild loads the URDF again)
        c = self.client
        for i in range(c.getNumJoints(self.robot)):
            mass, _, inertia = c.getDynamicsInfo(self.robot, i)[:3]
            damping = c.getJointInfo(self.robot, i)[6]
            c.changeDynamics(
                self.robot,
                i,
                mass=mass * mass_scale,
                localInertiaDiagonal=[x * inertia_scale for x in inertia],
                jointDamping=damping * damping_scale,
            )

    def joint_inertia(self) -> np.ndarray:
        """The inertia each joint's motor drives at the current pose with the other joints free,
        ``1 / (M^-1)_ii`` of the joint-space mass matrix M [kg m^2; kg for the hand] (smaller
        than ``M_ii`` where joints couple, as the three wrist joints do)."""
        states = p.getJointStates(self.robot, self.movable, physicsClientId=self._cid)
        q = [float(st[0]) for st in states]
        m = np.asarray(p.calculateMassMatrix(self.robot, q, physicsClientId=self._cid))
        dof = [self.movable.index(i) for i in self.indices]
        return 1.0 / np.diag(np.linalg.inv(m))[dof]

    def set_time_step(self, dt: float) -> None:
        """The length of the following physics steps [s] (a jittering control tick)."""
        p.setTimeStep(dt, physicsClientId=self._cid)

    def step(self) -> None:
        p.stepSimulation(physicsClientId=self._cid)

    # --- frames and bodies --------------------------------------------------------------
    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (x, y, z, w) of a link's URDF frame."""
        if name not in self.link_index:
            merged = " (fixed links are merged: SceneConfig.merge_fixed_links)"
            raise KeyError(
                f"no link {name!r}; valid: {', '.join(sorted(self.link_index))}"
                + (merged if self.config.merge_fixed_links else "")
            )
        s = self.client.getLinkState(
            self.robot, self.link_index[name], computeForwardKinematics=True
        )
        return np.array(s[4]), np.array(s[5])

    def link_state(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """World position, quaternion (x, y, z, w), linear and angular velocity of a link frame."""
        if name not in self.link_index:
            self.link_pose(name)  # raises the KeyError that lists the valid names
        s = self.client.getLinkState(
            self.robot,
            self.link_index[name],
            computeLinkVelocity=True,
            computeForwardKinematics=True,
        )
        return np.array(s[4]), np.array(s[5]), np.array(s[6]), np.array(s[7])

    def cube_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Cube position, quaternion (x, y, z, w), linear and angular velocity."""
        assert self.cube is not None, "scene created without a cube"
        pos, quat = self.client.getBasePositionAndOrientation(self.cube)
        lin, ang = self.client.getBaseVelocity(self.cube)
        return np.array(pos), np.array(quat), np.array(lin), np.array(ang)

    def reset_cube(
        self, position: np.ndarray, quaternion: tuple[float, ...] = (0, 0, 0, 1)
    ) -> None:
        assert self.cube is not None, "scene created without a cube"
        self.client.resetBasePositionAndOrientation(
            self.cube, list(map(float, position)), quaternion
        )
        self.client.resetBaseVelocity(self.cube, [0, 0, 0], [0, 0, 0])

    def euler(self, quaternion: np.ndarray) -> np.ndarray:
        """Roll, pitch, yaw [rad] of a quaternion (x, y, z, w): PyBullet's
        ``getEulerFromQuaternion``."""
        q = np.asarray(quaternion, dtype=np.float64)
        if q.shape != (4,):
            raise ValueError(f"quaternion must have shape (4,), got {q.shape}")
        return np.array(p.getEulerFromQuaternion(q.tolist()))

    def add_goal_marker(self, position: np.ndarray, radius: float) -> int:
        """A ghost sphere (no collision) marking a goal."""
        visual = self.client.createVisualShape(
            p.GEOM_SPHERE, radius=radius, rgbaColor=[0.1, 0.9, 0.1, 0.4]
        )
        marker = self.client.createMultiBody(0.0, -1, visual, list(map(float, position)))
        self._markers.append(marker)
        return marker

    # --- IK of PyBullet itself (for comparison only) -------------------------------------
    # --- rendering ----------------------------------------------------------------------
    def render(
        self,
        width: int = 480,
        height: int = 360,
        target: tuple[float, float, float] = (0.32, -0.08, 0.08),
        distance: float = 0.95,
        yaw: float = 50.0,
        pitch: float = -30.0,
    ) -> np.ndarray:
        """An RGB image (H, W, 3, uint8) from PyBullet's TinyRenderer (no display needed)."""
        if not self.visuals:
            raise RuntimeError(
                "Scene(visuals=False) has no visual shapes of the arm to render; create it with "
                "visuals=True (an env: render_mode='rgb_array')"
            )
        view = self.client.computeViewMatrixFromYawPitchRoll(
            list(target), distance, yaw, pitch, 0, 2
        )
        proj = self.client.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0)
        img = self.client.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[:, :, :3]

    def close(self) -> None:
        try:
            self.client.disconnect()
        except p.error:
            pass

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

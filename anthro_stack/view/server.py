"""The 3D view: a viser scene served on localhost, drawn from :class:`ViewStep` s.

viser is the viewer: a pip wheel with its web client inside (no download at run time, no
notebook), a scene graph the Python side moves by name, and GUI controls (buttons, a slider,
markdown) in the same page - what play/pause, stepping and the status panel need. MeshCat has
no GUI controls of its own.

The page shows the table, the workspace box every hand target is clamped into, the cube and the
goal; the arm where the target measures it (solid) and where the guard last commanded it
(ghost); the action's hand target (green); the clearance points of the commanded configuration
(red where they are within ``[clearance] band`` of their floor, the table's or the cube's top,
the points the clearance QP constrains; grey elsewhere); and a status panel (episode, seed,
step, status, clip limit, success, fault). Every step that arrives is kept: pause freezes the
view, the step buttons and the slider move through what has arrived, play follows the newest
step live (a recording plays in real time, its ghost following every tick's command).

:func:`serve_live` runs in its own process (:class:`~anthro_stack.view.live.LiveView`), so
neither the page nor the drawing can hold up the control loop; :func:`serve_recording` is
``anthro-stack view FILE``.
"""

from __future__ import annotations

import os
import queue as queue_mod
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from anthro_stack.control.visuals import ArmVisuals
from anthro_stack.robot import load_robot
from anthro_stack.view.geometry import rgb, shape_mesh
from anthro_stack.view.recording import Recording, ViewStep, unpack

GHOST_RGB = (90, 160, 255)
ACTIVE_RGB = np.array([230, 40, 40], dtype=np.uint8)
IDLE_RGB = np.array([150, 150, 160], dtype=np.uint8)


@dataclass(frozen=True)
class SceneSpec:
    """The fixed part of the scene (picklable: it crosses to the viewer process).

    Attributes:
        task: ``"push"`` or ``"pick_and_place"`` (the hand may open: its clearance margins).
        title: the page's heading (what runs: policy, target, profile).
        workspace: ((3,), (3,)) the workspace box [m]; table: (x min, size x, size y, height)
            [m]; cube_size: edge [m].
        policy_hz: the policy rate [Hz] (replay speed).
    """

    task: str
    title: str
    workspace: tuple[tuple[float, ...], tuple[float, ...]]
    table: tuple[float, float, float, float]
    cube_size: float
    policy_hz: float
    robot: str


def scene_spec(task: str, title: str, robot: str) -> SceneSpec:
    """The spec of the nominal scene of ``robot`` (a name in ``controllers/robots``) under the
    shipped controller configuration."""
    from anthro_stack.config import load_controller_config
    from anthro_stack.sim.scene_config import SceneConfig

    ctrl, sc = load_controller_config(robot=robot), SceneConfig()
    ws = (tuple(ctrl.workspace.lower), tuple(ctrl.workspace.upper))
    table = (sc.table_x_min, sc.table_size[0], sc.table_size[1], sc.table_height)
    return SceneSpec(task, title, ws, table, sc.cube_size, ctrl.rates.policy, robot)


class ClearanceProbe:
    """The command layer's clearance points at a configuration, and which of them are within
    ``[clearance] band`` of their floor: the table's, or for a point that keeps off the cube
    from above (its link is an object link, it starts above the cube's top, it is over its
    footprint) the cube's top plus ``object_min_height`` (the command layer's floors of one
    command from this configuration, without the previous command's)."""

    def __init__(self, task: str, cube_size: float, robot: str) -> None:
        from anthro_stack.config import load_controller_config
        from anthro_stack.control.clearance import Clearance
        from anthro_stack.control.ik import ArmKinematics

        ctrl = load_controller_config(robot=robot)
        cfg = ctrl.clearance
        kin = ArmKinematics(robot=ctrl.robot)
        self.clearance = Clearance(kin, cfg, hand_free=task != "push")
        self.n = len(ctrl.robot.commanded)
        self.band = float(cfg.band)
        self.half = (cube_size / 2,) * 3

    def points(
        self, q: np.ndarray, cube: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """((m, 3) positions [m], (m,) active) at the commanded joints ``q``, with the cube at
        ``cube`` (position and quaternion xyzw; None: no cube)."""
        from anthro_stack.control.clearance import ObjectBox, point_floors

        c = self.clearance
        arm, hand = np.ascontiguousarray(q[:-1], dtype=np.float64), float(q[-1])
        obj = None
        if cube is not None:
            x, y, z, w = cube[3:]
            yaw = float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
            obj = ObjectBox(np.asarray(cube[:3], dtype=np.float64), yaw, self.half)
        keepout = c.keepout(arm, hand, obj)
        h = c.heights(arm, hand).copy()
        xy = c.work.points.xy.reshape(-1, 2).copy()
        floors = np.empty(h.size)
        point_floors(xy, keepout.above, c.floor, keepout.box, c.model.object_min_height, floors)
        return np.column_stack([xy, h]), h < floors + self.band


class ArmView:
    """One viser server's scene, timeline and controls (module docstring)."""

    def __init__(self, spec: SceneSpec, port: int, live: bool) -> None:
        self.spec, self.live = spec, live
        self.server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
        self.port = self.server.get_port()
        self.visuals = ArmVisuals(load_robot(spec.robot))
        self.probe = ClearanceProbe(spec.task, spec.cube_size, spec.robot)
        self.steps: list[ViewStep] = []
        self.cursor = -1
        self.shown = -2
        self.playing = True
        self.lock = threading.Lock()
        self._build_scene()
        self._build_gui()

    # --- the scene ---------------------------------------------------------------------------
    def _build_scene(self) -> None:
        s, spec = self.server.scene, self.spec
        cam = self.server.initial_camera
        # from the front right, at the middle of the robot's workspace
        lo, hi = (np.array(v) for v in spec.workspace)
        mid = (lo + hi) / 2
        cam.look_at = (float(mid[0]), float(mid[1]), 0.1)
        cam.position = (float(mid[0]) + 0.67, float(mid[1]) - 0.72, 0.55)
        x0, sx, sy, height = spec.table
        s.add_box(
            "/table", color=(196, 180, 150), dimensions=(sx, sy, 0.04),
            position=(x0 + sx / 2, 0.0, height - 0.02),
        )  # fmt: skip
        lo, hi = (np.array(v) for v in spec.workspace)
        s.add_box(
            "/workspace", color=(60, 120, 60), dimensions=tuple(hi - lo), wireframe=True,
            position=tuple((lo + hi) / 2),
        )  # fmt: skip
        meshes = [(v.name, shape_mesh(v), rgb(v)) for v in self.visuals.shapes]
        self.arm = [
            s.add_mesh_simple(f"/arm/{n}", m.vertices, m.faces, color=c, flat_shading=True)
            for n, m, c in meshes
        ]
        self.ghost = [
            s.add_mesh_simple(f"/ghost/{n}", m.vertices, m.faces, color=GHOST_RGB, opacity=0.35)
            for n, m, _ in meshes
        ]
        c = spec.cube_size
        self.cube = s.add_box("/cube", color=(40, 90, 220), dimensions=(c, c, c))
        self.goal = s.add_icosphere("/goal", radius=c / 2, color=(230, 60, 60), opacity=0.45)
        self.hand_target = s.add_icosphere("/hand_target", radius=0.012, color=(40, 200, 60))
        pts, _ = self.probe.points(np.zeros(self.probe.n))
        self.points = s.add_point_cloud(
            "/clearance_points", pts.astype(np.float32), np.tile(IDLE_RGB, (len(pts), 1)),
            point_size=0.007, point_shape="circle",
        )  # fmt: skip

    def _build_gui(self) -> None:
        g = self.server.gui
        g.add_markdown(f"**{self.spec.title}**")
        self.status = g.add_markdown("waiting for the first step")
        self.play = g.add_button("pause")
        back, forward = g.add_button("◀ step"), g.add_button("step ▶")
        self.slider = g.add_slider("timeline", min=0, max=1, step=1, initial_value=0)
        self.show_arm = g.add_checkbox("arm (measured)", True)
        self.show_ghost = g.add_checkbox("ghost (commanded)", True)
        g.add_markdown(
            "solid: measured · blue ghost: commanded · green: hand target · red points: "
            "within the clearance band of their floor (the table, or the cube's top)"
        )

        @self.play.on_click
        def _(_: Any) -> None:
            self.playing = not self.playing
            self.play.label = "pause" if self.playing else "play"

        def move(delta: int) -> None:
            with self.lock:
                self.playing = False
                self.play.label = "play"
                self.cursor = int(np.clip(self.cursor + delta, 0, max(len(self.steps) - 1, 0)))

        back.on_click(lambda _: move(-1))
        forward.on_click(lambda _: move(+1))

        @self.slider.on_update
        def _(event: Any) -> None:
            if event.client is None:  # the view moved the slider itself (draw)
                return
            with self.lock:
                if int(self.slider.value) != self.cursor and self.steps:
                    self.playing = False
                    self.play.label = "play"
                    self.cursor = int(np.clip(self.slider.value, 0, len(self.steps) - 1))

        self.show_arm.on_update(lambda _: self._visible(self.arm, self.show_arm.value))
        self.show_ghost.on_update(lambda _: self._visible(self.ghost, self.show_ghost.value))

    @staticmethod
    def _visible(handles: list[Any], on: bool) -> None:
        for h in handles:
            h.visible = on

    # --- drawing -----------------------------------------------------------------------------
    def pose(self, handles: list[Any], q: np.ndarray) -> None:
        """Move the arm's shapes ``handles`` (solid or ghost) to joints ``q`` (if finite)."""
        if np.all(np.isfinite(q)):
            for h, (p, wxyz) in zip(handles, self.visuals.poses(q), strict=True):
                h.position, h.wxyz = p, wxyz

    def draw(self, step: ViewStep) -> None:
        """Move everything to ``step``."""
        with self.server.atomic():
            self.pose(self.arm, step.measured)
            self.pose(self.ghost, step.commanded)
            cube = step.cube
            self.cube.position = cube[:3]
            self.cube.wxyz = (cube[6], cube[3], cube[4], cube[5])
            self.goal.position = step.goal
            shown = bool(np.all(np.isfinite(step.hand_target)))  # NaN: a refused action
            self.hand_target.visible = shown
            if shown:
                self.hand_target.position = step.hand_target
            if np.all(np.isfinite(step.commanded)):
                pts, active = self.probe.points(step.commanded, step.cube)
                self.points.points = pts.astype(np.float32)
                self.points.colors = np.where(active[:, None], ACTIVE_RGB, IDLE_RGB)
            self.status.content = status_text(step, self.spec.policy_hz)
            self.slider.max = max(len(self.steps) - 1, 1)
            self.slider.value = self.cursor  # type: ignore[misc]

    def add(self, step: ViewStep) -> None:
        with self.lock:
            self.steps.append(step)
            if self.playing and self.live:
                self.cursor = len(self.steps) - 1

    def refresh(self) -> None:
        """Draw the step under the cursor if it changed."""
        with self.lock:
            if self.cursor < 0 or self.cursor == self.shown:
                return
            step, self.shown = self.steps[self.cursor], self.cursor
        self.draw(step)


def status_text(step: ViewStep, policy_hz: float) -> str:
    """The status panel's markdown."""
    lines = [
        f"episode **{step.episode}** (seed {step.seed}) · step **{step.step}** "
        f"(t = {(step.step + 1) / policy_hz:.2f} s)",
        f"status **{step.status.name}** · clip limit {step.clip_limit * 1000:.0f} mm",
        f"success: **{'yes' if step.success else 'no'}**",
    ]
    if step.fault:
        lines.append(f"fault: `{step.fault}`")
    return "\n\n".join(lines)


def serve_live(spec: SceneSpec, port: int, channel: Any) -> None:
    """The viewer process: serve ``spec`` on ``port``, draw the steps that arrive on
    ``channel`` (:class:`~anthro_stack.view.live.Channel`) until it says stop. The view is
    best effort and the control loop is not: the process runs at nice + 10 and, on a machine
    with more than one core, on the last core only (the scheduler keeps the control process
    on the others)."""
    os.nice(10)
    cores = sorted(os.sched_getaffinity(0))
    if len(cores) > 1:
        os.sched_setaffinity(0, {cores[-1]})
    view = ArmView(spec, port, live=True)
    channel.ready(view.port)
    while not channel.stopped():
        try:
            packed = channel.queue.get(timeout=0.05)
            while True:  # drain: draw only the newest when steps come faster than drawing
                if packed is not None:  # (None: the handle's first put, which starts its feeder)
                    view.add(unpack(packed))
                packed = channel.queue.get_nowait()
        except queue_mod.Empty:
            pass
        view.refresh()
    view.server.stop()


#: frames per second of a recording's replay
REPLAY_FPS = 30.0


def serve_recording(rec: Recording, spec: SceneSpec, port: int, stop: threading.Event) -> None:
    """``anthro-stack view FILE``: the recording on a timeline, playing in real time from the
    start, until ``stop`` is set. While it plays, the ghost follows every tick's written
    command between the policy steps (the recording's ticks, sampled at :data:`REPLAY_FPS`);
    paused, a step shows its end."""
    view = ArmView(spec, port, live=False)
    for step in rec:
        view.add(step)
    view.cursor = 0
    print(f"view of {len(rec)} steps at http://127.0.0.1:{view.port} (Ctrl-C to stop)", flush=True)
    control_hz = float(rec.meta.get("control_hz", spec.policy_hz))
    frame = 1.0 / REPLAY_FPS
    tick = 0.0  # ticks played into the step under the cursor
    while not stop.is_set():
        t0 = time.monotonic()
        view.refresh()
        with view.lock:
            if view.playing and view.cursor < len(view.steps) - 1:
                # the next step's ticks lead from this step's end to the next one's
                ahead = view.steps[view.cursor + 1].ticks
                tick += control_hz * frame
                if tick >= max(len(ahead), 1):
                    view.cursor, tick = view.cursor + 1, 0.0
                elif len(ahead):
                    view.pose(view.ghost, ahead[int(tick)])
            else:
                tick = 0.0
        stop.wait(max(0.0, frame - (time.monotonic() - t0)))
    view.server.stop()

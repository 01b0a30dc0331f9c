"""Runtime latency: the exported policy in onnxruntime beside torch eager and TorchScript, and a
whole runtime step (observation from joint states + policy + command layer), batch 1.

Run: ``anthro-stack bench runtime-latency [--policy policies/push] [--view]``. With ``--view``
a live 3D view's process serves the page and the bench adds what the view costs the control
process per policy step, in the same run as the step: building the
:class:`~anthro_stack.view.recording.ViewStep` (control thread), and packing and pickling it for
the queue (packing on the control thread, pickling on the queue's feeder thread, which shares
the interpreter lock), timed back to back; then 5 s of steps handed to the viewer at the policy
rate, to see whether it keeps up (dropped steps).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def stats(samples: list[float]) -> str:
    a = np.array(samples) * 1e6
    return f"median {np.median(a):7.1f} us   p99 {np.percentile(a, 99):7.1f} us"


def timed(fn: Callable[[], object], n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="anthro-stack bench runtime-latency", description=__doc__)
    parser.add_argument("--policy", default="policies/push", help="exported policy folder")
    parser.add_argument("--n", type=int, default=5000)
    parser.add_argument("--view", action="store_true", help="also time what a live view costs")
    args = parser.parse_args(argv)
    import torch

    from anthro_stack.command import CommandLayer, start_pose
    from anthro_stack.config import load_controller_config
    from anthro_stack.export.policy import load_policy, sample_inputs
    from anthro_stack.runtime import ObservationBuilder, OnnxPolicy
    from anthro_stack.targets.kinematic import KinematicTarget

    torch.set_num_threads(1)
    folder = Path(args.policy)
    onnx_policy = OnnxPolicy(folder)
    eager, _ = load_policy(folder)
    scripted = torch.jit.load(str(folder / "policy.pt"))
    x = sample_inputs(eager, 1)[0]
    xt = torch.as_tensor(x[None])
    n_obs = onnx_policy.n_obs
    with torch.no_grad():
        t_eager = timed(lambda: eager(xt), args.n)
        t_script = timed(lambda: scripted(xt), args.n)
    t_onnx = timed(lambda: onnx_policy.act(x[:n_obs], x[n_obs:]), args.n)
    print(f"policy call, batch 1 ({x.size} inputs):")
    print(f"  torch eager  {stats(t_eager)}")
    print(f"  TorchScript  {stats(t_script)}")
    print(
        f"  onnxruntime  {stats(t_onnx)}   ({np.median(t_eager) / np.median(t_onnx):.1f}x "
        "faster than eager; target <= 45 us)"
    )
    ctrl = load_controller_config(robot=onnx_policy.robot.name)
    target = KinematicTarget(start_pose(ctrl, hand_closed=False), 1.0 / ctrl.rates.control)
    layer = CommandLayer(
        target,
        ctrl,
        clip_limit=onnx_policy.clip_limit,
        action_mode=onnx_policy.action_mode,
        gripper_blocked=onnx_policy.task == "push",
    )
    layer.start()
    builder = ObservationBuilder(onnx_policy.task, layer.kin)
    cube = (np.array([0.35, -0.1, 0.025]), np.zeros(3), np.zeros(3), np.zeros(3))
    goal = np.array([0.3, -0.15, 0.025])
    t_obs, t_pol, t_act, t_tick, t_step = [], [], [], [], []
    for _ in range(min(args.n, 1000)):
        t0 = time.perf_counter()
        st = target.read_state()
        o = builder.build(st.position, st.velocity, *cube)
        t1 = time.perf_counter()
        a = onnx_policy.act(o, goal)
        t2 = time.perf_counter()
        layer.act(a)
        t3 = time.perf_counter()
        layer.tick()
        t4 = time.perf_counter()
        t_obs.append(t1 - t0)
        t_pol.append(t2 - t1)
        t_act.append(t3 - t2)
        t_tick.append(t4 - t3)
        t_step.append(t4 - t0)
    print("whole runtime step (kinematic target, no physics):")
    print(f"  observation  {stats(t_obs)}")
    print(f"  policy       {stats(t_pol)}")
    print(f"  act (IK)     {stats(t_act)}")
    print(f"  tick         {stats(t_tick)}")
    print(f"  step total   {stats(t_step)}   (target <= 300 us)")
    if args.view:
        medians = {
            name: float(np.median(t))
            for name, t in (("observation", t_obs), ("policy", t_pol), ("act", t_act),
                            ("tick", t_tick))
        }  # fmt: skip
        view_cost(layer, target, ctrl.rates, medians)
    return 0


def view_cost(layer: object, target: object, rates: object, steps: dict[str, float]) -> None:
    """What a live view costs per policy step (module docstring), against the compute of a
    policy step: observation + policy + act + ``ticks_per_action`` ticks (``steps``: medians)."""
    import pickle

    from anthro_stack.types import Status
    from anthro_stack.view.capture import Where, World, view_step
    from anthro_stack.view.live import LiveView
    from anthro_stack.view.recording import ViewStep, pack
    from anthro_stack.view.server import scene_spec

    hz, k = rates.policy, rates.ticks_per_action  # type: ignore[attr-defined]
    robot = layer.config.robot.name  # type: ignore[attr-defined]
    live = LiveView(scene_spec("push", "bench runtime-latency", robot), port=0)
    cube, goal = np.array([0.35, -0.1, 0.025, 0.0, 0.0, 0.0, 1.0]), np.array([0.3, -0.15, 0.025])
    n = len(layer.config.robot.commanded)  # type: ignore[attr-defined]
    world, ticks = World(cube, goal, False, goal, -1.0), np.zeros((k, n))

    def build(i: int) -> ViewStep:
        q = target.read_state().position  # type: ignore[attr-defined]
        return view_step(layer, q, Where(0, 0, i), world, Status.OK, ticks)

    # back to back: building the step and pickling it (the feeder thread's work, done inline)
    t_build = timed(lambda: build(0), 2000)
    step = build(0)
    t_pickle = timed(lambda: pickle.dumps(pack(step), protocol=pickle.HIGHEST_PROTOCOL), 2000)
    for i in range(round(5 * hz)):  # 5 s at the policy rate: does the viewer keep up?
        t0 = time.perf_counter()
        live.publish(build(i))
        time.sleep(max(0.0, 1.0 / hz - (time.perf_counter() - t0)))
    live.close()
    period = steps["observation"] + steps["policy"] + steps["act"] + k * steps["tick"]
    cost = np.median(t_build) + np.median(t_pickle)
    print(f"a live 3D view, per policy step (a policy step's compute: {period * 1e6:.0f} us):")
    print(f"  build        {stats(t_build)}   (control thread)")
    print(f"  pack+pickle  {stats(t_pickle)}   (pack: control thread; pickle: the queue's feeder)")
    print(
        f"  together {cost * 1e6:.1f} us = {cost / period:.1%} of a policy step (target <= 5 %); "
        f"at {hz:g} Hz for 5 s the viewer dropped {live.dropped} of {live.sent + live.dropped}"
    )

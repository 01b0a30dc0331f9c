"""Runtime latency: the exported policy in onnxruntime beside torch eager and TorchScript, and a
whole runtime step (observation from joint states + policy + command layer), batch 1.

Run: ``anthro-stack bench runtime-latency [--policy policies/push] [--view]``. With ``--view``
the whole step is timed twice in the same run, on alternate iterations: as is, and with its
:class:`~anthro_stack.view.recording.ViewStep` built and handed to a live 3D view (a viewer
process serving the page), so the view's cost is a ratio against the step without it.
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
    parser.add_argument("--view", action="store_true", help="also time the step with a live view")
    args = parser.parse_args(argv)
    import torch

    from anthro_stack.command import CommandLayer
    from anthro_stack.config import load_controller_config
    from anthro_stack.export.policy import load_policy, sample_inputs
    from anthro_stack.robot import HOME_ARM
    from anthro_stack.runtime import ObservationBuilder, OnnxPolicy
    from anthro_stack.targets.kinematic import KinematicTarget
    from anthro_stack.types import Status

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
    ctrl = load_controller_config()
    target = KinematicTarget(np.array([*HOME_ARM, 0.04]), 1.0 / ctrl.rates.control)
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
    t_obs, t_pol, t_act, t_tick, t_step, t_viewed = [], [], [], [], [], []
    live = publish = None
    if args.view:
        from anthro_stack.view.capture import Where, World, view_step
        from anthro_stack.view.live import LiveView
        from anthro_stack.view.server import scene_spec

        live = LiveView(scene_spec(onnx_policy.task, "bench runtime-latency"), port=0)
        world = World(np.array([*cube[0], 0.0, 0.0, 0.0, 1.0]), goal, False, goal)
        no_ticks = np.zeros((0, 8))

        def publish(i: int, status: Status) -> None:
            st = target.read_state()
            step = view_step(layer, st.position, Where(0, 0, i), world, status, no_ticks)
            live.publish(step)

    for i in range(min(args.n, 1000) * (2 if args.view else 1)):
        viewed = publish is not None and i % 2 == 1
        t0 = time.perf_counter()
        st = target.read_state()
        o = builder.build(st.position, st.velocity, *cube)
        t1 = time.perf_counter()
        a = onnx_policy.act(o, goal)
        t2 = time.perf_counter()
        layer.act(a)
        t3 = time.perf_counter()
        status = layer.tick()
        if viewed:
            publish(i, status)
        t4 = time.perf_counter()
        if viewed:
            t_viewed.append(t4 - t0)
            continue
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
    if live is not None:
        live.close()
        off, on = np.array(t_step), np.array(t_viewed)
        print(f"  with --view  {stats(t_viewed)}   (a live view's process serving the page)")
        print(
            f"  the view's cost: median {np.median(on) / np.median(off) - 1:+.1%}, p99 "
            f"{np.percentile(on, 99) / np.percentile(off, 99) - 1:+.1%} of the step "
            f"(target <= 5 %); {live.dropped} of {live.sent + live.dropped} steps dropped"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

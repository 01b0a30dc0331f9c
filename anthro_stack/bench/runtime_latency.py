"""Runtime latency: the exported policy in onnxruntime beside torch eager and TorchScript, and a
whole runtime step (observation from joint states + policy + command layer), batch 1.

Run: ``anthro-stack bench runtime-latency [--policy policies/push]``.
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
    args = parser.parse_args(argv)
    import torch

    from anthro_stack.command import CommandLayer
    from anthro_stack.config import load_controller_config
    from anthro_stack.export.policy import load_policy, sample_inputs
    from anthro_stack.robot import HOME_ARM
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

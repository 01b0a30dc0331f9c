"""One-off diagnostic (#13): where PyBullet's step spends its time, per physics sub-step, in
AnthroPush-v0 (every tick in Python, so each sub-step is a pybullet stepSimulation) and in
PandaPush-v3: 300 uniform random steps (seed 0) after 50 warm-up steps under PyBullet's own
profiler (STATE_LOGGING_PROFILE_TIMINGS, a Chrome trace per env), its timers summed by name
(the profiler's overhead included: compare the rows, not the totals with the bench). Also
prints the contact points per sub-step by pair of bodies in our env. SPIN ROLL: the cube's
spinning and rolling friction instead of the SceneConfig defaults (changeDynamics right after
every cube is made).
Usage: python physics_profile.py [OUT_FOLDER [SPIN ROLL]] (default: a temporary folder)."""

import collections
import json
import re
import sys
import tempfile
from pathlib import Path

import gymnasium as gym
import pybullet as p

import anthro_stack.envs  # noqa: F401

ROWS = 18


def profile(env_id: str, out: Path) -> dict[str, tuple[float, float]]:
    kwargs = {"compiled_ticks": False} if env_id.startswith("Anthro") else {}
    if env_id.startswith("Panda"):
        import panda_gym  # noqa: F401
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(50):
        env.step(env.action_space.sample())
    u = env.unwrapped
    client = u.sim.physics_client if hasattr(u, "sim") else u.scene.client
    log = client.startStateLogging(p.STATE_LOGGING_PROFILE_TIMINGS, str(out))
    for _ in range(300):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    client.stopStateLogging(log)
    env.close()
    # (PyBullet numbers the file by the logging session of the process: one file per name)
    (trace,) = out.parent.glob(f"{out.name}_*.json")
    events = json.loads(trace.read_text())["traceEvents"]
    total, count, open_ = collections.Counter(), collections.Counter(), []
    for e in events:  # (each timer's name carries a running number)
        name = re.sub(r"\d+$", "", e["name"])
        if e["ph"] == "B":
            open_.append((name, e["ts"]))
            continue
        for i in range(len(open_) - 1, -1, -1):
            if open_[i][0] == name:
                total[name] += e["ts"] - open_.pop(i)[1]
                count[name] += 1
                break
    steps = count["internalSingleStepSimulation"]
    return {n: (t / steps, count[n] / steps) for n, t in total.items()}


def contacts() -> None:
    from anthro_stack.sim import scene as scene_module

    env = gym.make("AnthroPush-v0", compiled_ticks=False)
    env.reset(seed=0)
    env.action_space.seed(0)
    s = env.unwrapped.scene
    pairs: collections.Counter = collections.Counter()
    steps = [0]
    step = scene_module.Scene.step

    def counted(self):  # (every sub-step of the env goes through Scene.step here)
        step(self)
        steps[0] += 1
        names = {s.table: "table", s.robot: "robot", s.cube: "cube"}
        links = {v: k for k, v in s.link_index.items()} | {-1: "base"}
        for c in s.client.getContactPoints():
            a = f"{names.get(c[1], c[1])}:{links.get(c[3]) if c[1] == s.robot else ''}"
            b = f"{names.get(c[2], c[2])}:{links.get(c[4]) if c[2] == s.robot else ''}"
            pairs[tuple(sorted((a, b)))] += 1

    scene_module.Scene.step = counted
    try:
        for _ in range(300):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                env.reset()
    finally:
        scene_module.Scene.step = step
    env.close()
    print(f"contact points per sub-step in AnthroPush-v0 ({steps[0]} sub-steps):")
    for pair, n in pairs.most_common():
        print(f"  {n / steps[0]:6.2f}  {' - '.join(pair)}")


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    folder.mkdir(parents=True, exist_ok=True)
    if len(sys.argv) > 3:
        from anthro_stack.sim import scene as scene_module

        spin, roll, add_cube = float(sys.argv[2]), float(sys.argv[3]), scene_module.Scene._add_cube

        def with_friction(self):
            add_cube(self)
            self.client.changeDynamics(self.cube, -1, spinningFriction=spin, rollingFriction=roll)

        scene_module.Scene._add_cube = with_friction
        print(f"the cube's spinning friction {spin}, rolling {roll}")
    ours = profile("AnthroPush-v0", folder / "ours")
    panda = profile("PandaPush-v3", folder / "panda")
    names = sorted(ours, key=lambda n: -ours[n][0])[:ROWS]
    head = "PyBullet timer (us per sub-step; calls per sub-step)"
    print(f"{head:<58}{'ours':>14}{'panda-gym':>16}")
    for n in names:
        o, q = ours[n], panda.get(n, (0.0, 0.0))
        print(f"{n[:56]:<58}{o[0]:7.1f} ({o[1]:4.1f}){q[0]:9.1f} ({q[1]:4.1f})")
    contacts()


if __name__ == "__main__":
    main()

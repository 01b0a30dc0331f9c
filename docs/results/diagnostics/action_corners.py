"""One-off diagnostic (#15): where a run's deterministic actor sends the hand. For EPISODES
evaluation episodes (seeds 1 000 000 on) of RUN's checkpoint at its schedule's clip limit: per
action component (dx, dy, dz, dgrip), the share of steps at or beyond +limit and -limit, and
the hand's mean position and the share of steps with the hand within 1 cm of each face of the
workspace box ([workspace] of controllers/anthro_arm.toml). Usage:
python action_corners.py RUN [EPISODES (default 10)]"""

import sys
from pathlib import Path

import numpy as np

from anthro_stack.analysis import _load
from anthro_stack.config import load_controller_config

NEAR_M = 0.01


def main() -> None:
    run = Path(sys.argv[1])
    episodes = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    env, agent, _, limit, mode = _load(run, None)
    ws = load_controller_config().workspace
    lower, upper = np.array(ws.lower), np.array(ws.upper)
    bound = 1.0 if mode == "scale" else limit
    steps = env.spec.max_episode_steps  # the registered time limit (analysis._load checks it)
    actions, hands = [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=1_000_000 + i, options={"clip_limit": limit, "action_mode": mode})
        for _ in range(steps):
            a = agent.act(obs["observation"], obs["desired_goal"])
            actions.append(a)
            obs, *_ = env.step(a.astype(np.float32))
            hands.append(obs["observation"][:3])
    a, h = np.array(actions), np.array(hands)
    print(f"{run}: {episodes} episodes, {len(a)} steps, clip limit {limit} m ({mode})")
    for k, name in enumerate(("dx", "dy", "dz", "dgrip")):
        print(
            f"{name}: >= +limit {np.mean(a[:, k] >= bound):.3f}, <= -limit "
            f"{np.mean(a[:, k] <= -bound):.3f}, mean {a[:, k].mean():+.3f}"
        )
    for k, name in enumerate("xyz"):
        print(
            f"hand {name}: mean {h[:, k].mean():.3f} m, within {NEAR_M} m of the box's lower face "
            f"{np.mean(h[:, k] < lower[k] + NEAR_M):.3f}, upper face "
            f"{np.mean(h[:, k] > upper[k] - NEAR_M):.3f} (box {lower[k]:.2f}..{upper[k]:.2f})"
        )


if __name__ == "__main__":
    main()

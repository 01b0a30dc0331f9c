"""The scripted expert and constant actions on the raw action path against the command layer."""
import numpy as np, gymnasium as gym
import anthro_stack  # noqa
from anthro_stack.envs.expert import ScriptedExpert
for raw in (False, True):
    env = gym.make("AnthroPush-v0", raw=raw)
    ex = ScriptedExpert("push", clip_limit=env.unwrapped.clip_limit)
    ok = 0
    for s in range(10):
        obs, _ = env.reset(seed=1_000_000 + s); ex.reset()
        for _ in range(150):
            obs, r, term, trunc, info = env.step(ex.act(obs).astype(np.float32))
        ok += info["is_success"]
    obs, _ = env.reset(seed=1_000_005)
    h0 = obs["observation"][:3].copy()
    path = []
    for k in range(12):
        obs, *_ = env.step(np.array([-0.0, -0.5, -0.3, 0.0], np.float32))
        path.append(obs["observation"][:3].copy())
    print(f"raw={raw}: expert {ok}/10; constant action (0, -0.5, -0.3): hand {h0.round(3)} -> " + " ".join(str(p.round(3)) for p in path[::3]))

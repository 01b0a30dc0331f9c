"""One raw-path episode of a run's policy, step by step: action, hand target, hand, status, contacts."""
import sys
import numpy as np
from pathlib import Path
from anthro_stack.analysis import _load
env, agent, gamma, limit, mode = _load(Path(sys.argv[1]), None)
u = env.unwrapped
obs, info = env.reset(seed=int(sys.argv[2]), options={"clip_limit": limit, "action_mode": mode})
print(sorted(info))
for k in range(40):
    a = agent.act(obs["observation"], obs["desired_goal"])
    obs, r, term, trunc, info = env.step(a.astype(np.float32))
    rep = u.layer_report if hasattr(u, "layer_report") else None
    sc = u.scene
    contacts = sc.client.getContactPoints(bodyA=sc.robot, bodyB=sc.table)
    links = sorted({c[3] for c in contacts})
    if k % 3 == 0:
        print(k, "a", a[:3].round(2), "hand", obs["observation"][:3].round(3), "status", info.get("status"), "table contacts links", links)
print(sorted(info))
print("fault:", u.layer.guard.fault)

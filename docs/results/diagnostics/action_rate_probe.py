"""One-off diagnostic (#14 jerk): continue a finished run's RL updates offline on its own
buffers for N gradient steps with ddpg.action_rate = each given weight (from the same
checkpoint every time; no new episodes), then measure success, return and RMS commanded jerk
over the same eval seeds as `anthro-stack eval`. Says whether the term moves jerk and what it
costs, before a full run. Usage: run_folder datasets n_steps episodes seed R,L2 [R,L2 ...]
(each pair: ddpg.action_rate, ddpg.action_l2). Needs a finished run folder with its buffer."""
import dataclasses, json, sys
from functools import partial
from pathlib import Path
import numpy as np
from anthro_stack import deploy
from anthro_stack.robot import load_robot
from anthro_stack.config import from_dict
from anthro_stack.envs import ENV_IDS, make
from anthro_stack.envs.dataset import DatasetKey, load_expert_episodes
from anthro_stack.rl.config import TrainConfig, migrate_config
from anthro_stack.rl.train import Demonstrations, Trainer, load_checkpoint

run, data, n_steps, episodes, seed = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
pairs = [tuple(float(x) for x in w.split(",")) for w in sys.argv[6:]]  # action_rate,action_l2
state = load_checkpoint(run / "checkpoint.pt")
cfg = from_dict(TrainConfig, migrate_config(json.loads(state["config"])))
e = load_expert_episodes(DatasetKey(cfg.task, cfg.command_state), data)
demos = Demonstrations(e.observation, e.achieved_goal, e.desired_goal, e.action)
mk = partial(make, ENV_IDS[cfg.task], command_state=cfg.command_state, randomization=cfg.randomization.profile)

class Wrapped:
    def __init__(self, gp, limit, mode, cs):
        self.gp, self.clip_limit, self.action_mode, self.command_state = gp, limit, mode, cs
        self.robot = load_robot()
    def reset(self): pass
    def act_obs(self, obs): return self.gp.act(obs["observation"], obs["desired_goal"])

for w, l2 in pairs:
    tr = Trainer(cfg, mk, run, 0, demos)  # the seed only seeds new episodes: none here
    tr.load()
    new = dataclasses.replace(cfg, ddpg=dataclasses.replace(cfg.ddpg, action_rate=w, action_l2=l2))
    tr.cfg = new; tr.agent.cfg = new.ddpg
    losses = []
    for _ in range(n_steps // cfg.loop.gradient_steps):
        tr._update(losses)
    tr.close()
    ag = Wrapped(tr.agent.acting_policy(), cfg.schedule.limit(tr.epoch), cfg.schedule.mode, cfg.command_state)
    r = deploy.run(cfg.task, ag, episodes, seed, capture=deploy.Capture(progress=False))
    s = r.summary()
    print(f"action_rate {w} action_l2 {l2}: {n_steps} steps, success {s['success_rate']:.3f} return {s['mean_return']:.2f} "
          f"rms_jerk {s['rms_jerk']:.2f} rms_acc {s['rms_acceleration']:.3f} actor_loss {np.mean([x['actor_loss'] for x in losses]):.4f}", flush=True)

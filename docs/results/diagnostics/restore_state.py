"""One-off diagnostic (#13): does PyBullet's saveState/restoreState make an episode after another
history repeat a fresh one? Usage: python restore_state.py rebuild|restore. Prints the largest
difference of the observations over 60 random steps (seed 5) after two other episodes, against
the same episode in a fresh env ("restore" patches Scene.rebuild to restore a snapshot taken
after the first build)."""
import numpy as np, gymnasium as gym, sys
import anthro_stack  # noqa
from anthro_stack.sim.scene import Scene
mode = sys.argv[1]
if mode == "restore":
    orig_build = Scene._build
    def _build(self):
        orig_build(self)
        self._snap = self.client.saveState()
    def rebuild(self, config=None):
        if config is None or config == self.config:
            self.client.restoreState(self._snap)
        else:
            self.config = config; self.client.resetSimulation(); orig_build(self)
    Scene._build = _build; Scene.rebuild = rebuild
def run(env, seed, acts):
    obs, _ = env.reset(seed=seed)
    out = [obs["observation"]]
    for a in acts:
        o, *_ = env.step(a); out.append(o["observation"])
    return np.array(out)
rng = np.random.default_rng(0)
acts = rng.uniform(-1, 1, (60, 4))
hist = rng.uniform(-1, 1, (80, 4))
e1 = gym.make("AnthroPush-v0", disable_env_checker=True)
A = run(e1, 5, acts)
e2 = gym.make("AnthroPush-v0", disable_env_checker=True)
run(e2, 3, hist)
run(e2, 9, hist[::-1])
B = run(e2, 5, acts)
C = run(e1, 5, acts)
print(mode, "after other history max diff", np.abs(A-B).max(), "same env again", np.abs(A-C).max())

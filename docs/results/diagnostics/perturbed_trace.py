"""One-off diagnostic (#13): a trace of randomized episodes to compare commits (and the compiled
stream against every tick in Python) bit for bit: for each of five profiles - `realistic`
with position motors, `harsh` with position motors, `realistic` as it is (the MIT law), and
`realistic` with position motors and an exact camera, and the same with only the encoders
noisy - 400 uniform random AnthroPush-v0 steps (seed 5), a reset every 150 steps (seeds 5, 6,
...), each step's observation, goals, reward, the target's clock and the hand's true joint
position concatenated into OUT.npy. Usage: python perturbed_trace.py REPO OUT.npy [python]
(``python``: every tick in Python, ``compiled_ticks=False``)."""

import sys

sys.path.insert(0, sys.argv[1])
import gymnasium as gym
import numpy as np

import anthro_stack
from anthro_stack.randomization import load_profile

assert anthro_stack.__file__.startswith(sys.argv[1]), anthro_stack.__file__
compiled = len(sys.argv) < 4 or sys.argv[3] != "python"
realistic, harsh = load_profile("realistic"), load_profile("harsh")
position = realistic.with_factor("motor.model", "position")
exact_camera = position
for name in ("object.position_noise_std", "object.orientation_noise_std", "object.rate"):
    exact_camera = exact_camera.with_factor(name, 0.0)
exact_camera = exact_camera.with_factor("object.delay", 0.0)
encoders = exact_camera
for name in ("command.latency", "command.tick_jitter_std"):
    encoders = encoders.with_factor(name, 0.0)
profiles = (position, harsh.with_factor("motor.model", "position"), realistic, exact_camera,
            encoders)  # fmt: skip
rows = []
for profile in profiles:
    env = gym.make("AnthroPush-v0", randomization=profile, compiled_ticks=compiled)
    u = env.unwrapped
    seed = 5
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(5)
    for i in range(400):
        obs, r, _, _, _ = env.step(rng.uniform(-1, 1, 4))
        q = u.scene.joint_states()[0]
        rows.append(np.concatenate([
            obs["observation"], obs["achieved_goal"], obs["desired_goal"], [r, u.target.now()], q
        ]))  # fmt: skip
        if i % 150 == 149:
            seed += 1
            obs, _ = env.reset(seed=seed)
    env.close()
out = np.concatenate(rows)
np.save(sys.argv[2], out)
print(out.shape)

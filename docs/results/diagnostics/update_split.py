"""One-off diagnostic (#13): what one DDPG gradient step of the paper's networks costs, and
how much of it is matrix products (the train-throughput target's limit).

On synthetic data shaped like AnthroPush-v0's (its observation, goal and action sizes and
episode length; 200 random episodes in the HER buffer, the env's own sparse reward), its
discount (``rl.config.discount``), one torch thread, batch 256, 3 x 256 networks
(DDPGConfig's defaults): per precision, the time of ``EpisodeBuffer.sample`` (with HER
relabelling) and of ``DDPG.update`` (critic and actor steps, best of 5 blocks of 100 after a
warm-up); the share of the update in matrix products (torch.profiler's ``aten::addmm`` +
``aten::mm``, self time); and the same products' floor, each one of the update's shapes timed
alone in that dtype. Usage: python update_split.py"""

import time

import gymnasium as gym
import numpy as np
import torch
from torch.profiler import ProfilerActivity, profile

import anthro_stack.envs  # noqa: F401  (registers the env ids)
from anthro_stack.rl.config import DDPGConfig, DemoConfig, discount
from anthro_stack.rl.ddpg import DDPG, cpu_bf16_flags
from anthro_stack.rl.her import EpisodeBuffer

ENV = gym.make("AnthroPush-v0", disable_env_checker=True)
OBS = ENV.observation_space["observation"].shape[0]
GOAL = ENV.observation_space["desired_goal"].shape[0]
ACT = ENV.action_space.shape[0]
T = ENV.spec.max_episode_steps
reward = ENV.unwrapped.compute_reward
BATCH, EPISODES = 256, 200


def best_ms(fn: object, number: int = 100, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()  # type: ignore[operator]
        times.append((time.perf_counter() - t) / number)
    return min(times) * 1e3


def matmul_floor_ms(dtype: torch.dtype) -> float:
    """The update's matrix products timed alone: per network pass the layers (in, 256),
    (256, 256) x 2, (256, out); a forward pass is one product per layer, a backward two (input
    and weight gradients) or one (input gradient only, through the frozen critic and into the
    first layer's input, which needs none: counted as one)."""
    h = 256
    actor = [(OBS + GOAL, h), (h, h), (h, h), (h, ACT)]
    critic = [(OBS + GOAL + ACT, h), (h, h), (h, h), (h, 1)]

    def one(k: int, n: int) -> float:
        x = torch.randn(BATCH, k, dtype=dtype)
        w = torch.randn(k, n, dtype=dtype)
        return best_ms(lambda: x @ w, number=200)

    fwd_a = sum(one(k, n) for k, n in actor)
    fwd_c = sum(one(k, n) for k, n in critic)
    # target pass (actor + critic forward), critic step (forward + 2 backward), actor step
    # (actor forward, critic forward, critic backward for the input only, actor backward x 2)
    return fwd_a + fwd_c + 3 * fwd_c + fwd_a + fwd_c + fwd_c + 2 * fwd_a


def main() -> None:
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    buf = EpisodeBuffer(EPISODES, T, OBS, GOAL, ACT)
    buf.add(
        rng.standard_normal((EPISODES, T + 1, OBS)).astype(np.float32),
        rng.standard_normal((EPISODES, T + 1, GOAL)).astype(np.float32),
        rng.standard_normal((EPISODES, T, GOAL)).astype(np.float32),
        rng.uniform(-1, 1, (EPISODES, T, ACT)).astype(np.float32),
    )
    print(f"torch {torch.__version__}, 1 thread, CPU bf16 flags: {cpu_bf16_flags() or 'none'}")
    for precision, dtype in (("fp32", torch.float32), ("bf16", torch.bfloat16)):
        measure(precision, dtype, buf, rng)


def measure(
    precision: str, dtype: torch.dtype, buf: EpisodeBuffer, rng: np.random.Generator
) -> None:
    cfg = DDPGConfig(precision=precision)
    agent = DDPG(OBS, GOAL, ACT, cfg, DemoConfig(), discount(cfg, T))
    agent.o_norm.update(buf.o.reshape(-1, OBS))
    agent.g_norm.update(buf.g.reshape(-1, GOAL))
    batch = buf.sample(BATCH, rng, reward, 0.8)
    for _ in range(50):
        agent.update(batch)
    sample = best_ms(lambda: buf.sample(BATCH, rng, reward, 0.8))
    update = best_ms(lambda: agent.update(batch))
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        for _ in range(50):
            agent.update(batch)
    events = prof.key_averages()
    total = sum(e.self_cpu_time_total for e in events)
    products = sum(e.self_cpu_time_total for e in events if e.key in ("aten::addmm", "aten::mm"))
    floor = matmul_floor_ms(dtype)
    print(
        f"{precision}: sample {sample:.2f} ms, update {update:.2f} ms "
        f"(matrix products {100 * products / total:.0f} % of its profiled time); "
        f"the same products alone {floor:.2f} ms"
    )


if __name__ == "__main__":
    main()

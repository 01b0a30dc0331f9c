"""The bench's arithmetic bound counts what a DDPG update really multiplies."""

from __future__ import annotations

import numpy as np
from torch.utils.flop_counter import FlopCounterMode

from anthro_stack.bench.train_throughput import update_multiply_adds
from anthro_stack.rl.config import DDPGConfig, DemoConfig
from anthro_stack.rl.ddpg import DDPG
from anthro_stack.rl.her import Batch


def test_counted_multiply_adds_match_torch_flop_counter():
    obs, goal, act, batch = 27, 3, 4, 256
    agent = DDPG(obs, goal, act, DDPGConfig(), DemoConfig(), gamma=0.98)
    rng = np.random.default_rng(0)
    b = Batch(
        rng.normal(size=(batch, obs)).astype(np.float32),
        rng.normal(size=(batch, goal)).astype(np.float32),
        rng.uniform(-1, 1, (batch, act)).astype(np.float32),
        -np.ones((batch, 1), np.float32),
        rng.normal(size=(batch, obs)).astype(np.float32),
    )
    with FlopCounterMode(display=False) as counter:
        agent.update(b)
    counted = update_multiply_adds(obs, goal, act, 256, 3, batch)
    # torch counts 2 FLOPs per multiply-add of its matrix products; the count leaves out the
    # first layers' input gradients, which autograd does not compute (inputs need no grad).
    measured = counter.get_total_flops() / 2
    assert 0.95 * counted <= measured <= counted, (measured, counted)

"""The DDPG agent: acting without a discount, the discount's one home."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.rl.config import DemoConfig
from anthro_stack.rl.ddpg import DDPG


def test_an_agent_built_to_act_refuses_to_learn_and_the_discount_has_one_home():
    from anthro_stack.rl.config import DDPGConfig as Cfg
    from anthro_stack.rl.config import discount

    actor_only = DDPG(3, 3, 4, Cfg(), DemoConfig())
    actor_only.act(np.zeros(3), np.zeros(3))  # acting needs no discount
    with pytest.raises(RuntimeError, match="act only"):
        _ = actor_only.gamma
    assert discount(Cfg(gamma=0.0), 150) == pytest.approx(1 - 1 / 150)
    assert discount(Cfg(gamma=0.98), 150) == 0.98

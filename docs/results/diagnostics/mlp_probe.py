"""One-off probe (#13, not kept): the fp32 DDPG update with each network's forward and backward
written out (one autograd node per network, the ReLUs in place) against the autograd one, on
update_split.py's synthetic AnthroPush-v0 data (batch 256, 3 x 256, one torch thread): the
weights after 20 updates of each (equal bit for bit: 0.0), then the time of an update, three
interleaved blocks (best of 5 x 100 each), and a 256^3 product's rate alone.
Usage: python mlp_probe.py (from docs/results/diagnostics)"""

import copy
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import torch  # noqa: E402

import update_split as U  # noqa: E402
from anthro_stack.rl import ddpg as D  # noqa: E402
from anthro_stack.rl.config import DDPGConfig, DemoConfig, discount  # noqa: E402
from anthro_stack.rl.her import EpisodeBuffer  # noqa: E402

torch.set_num_threads(1)


class FusedMLP(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, *params):
        n = len(params) // 2
        hs = [x]
        h = x
        for i in range(n):
            W, b = params[2 * i], params[2 * i + 1]
            h = torch.addmm(b, h, W.t())
            if i < n - 1:
                h.clamp_min_(0.0)
                hs.append(h)
        ctx.save_for_backward(*hs, *params)
        ctx.n = n
        return h
    @staticmethod
    def backward(ctx, g):
        n = ctx.n
        saved = ctx.saved_tensors
        hs, params = saved[:n], saved[n:]
        need = ctx.needs_input_grad
        grads = [None] * (2 * n)
        gin = None
        for i in reversed(range(n)):
            W = params[2 * i]
            h = hs[i]
            if need[1 + 2 * i]:
                grads[2 * i] = g.t().mm(h)
                grads[2 * i + 1] = g.sum(0)
            if i > 0 or need[0]:
                g = g.mm(W)
                if i > 0:
                    g = torch.ops.aten.threshold_backward(g, h, 0.0)
        return (g if need[0] else None, *grads)

def fused_forward(seq):
    params = [p for m in seq if isinstance(m, torch.nn.Linear) for p in (m.weight, m.bias)]
    def f(x):
        if torch.is_grad_enabled():
            return FusedMLP.apply(x, *params)
        return torch.nn.Sequential.forward(seq, x)
    return f

rng = np.random.default_rng(0)
E,T,OBS,GOAL,ACT = U.EPISODES,U.T,U.OBS,U.GOAL,U.ACT
buf = EpisodeBuffer(E, T, OBS, GOAL, ACT)
buf.add(rng.standard_normal((E, T + 1, OBS)).astype(np.float32), rng.standard_normal((E, T + 1, GOAL)).astype(np.float32), rng.standard_normal((E, T, GOAL)).astype(np.float32), rng.uniform(-1, 1, (E, T, ACT)).astype(np.float32))
cfg = DDPGConfig(precision="fp32")
torch.manual_seed(0)
a1 = D.DDPG(OBS, GOAL, ACT, cfg, DemoConfig(), discount(cfg, T))
a1.o_norm.update(buf.o.reshape(-1, OBS)); a1.g_norm.update(buf.g.reshape(-1, GOAL))
a2 = copy.deepcopy(a1)
a2.actor_opt = torch.optim.Adam(a2.actor.parameters(), lr=cfg.lr_actor, fused=True); a2.actor_opt.load_state_dict(a1.actor_opt.state_dict())
a2.critic_opt = torch.optim.Adam(a2.critic.parameters(), lr=cfg.lr_critic, fused=True)
for net in (a2.actor, a2.critic, a2.actor_target, a2.critic_target):
    net.net.forward = fused_forward(net.net)
batch = buf.sample(U.BATCH, rng, U.reward, 0.8)
for k in range(20):
    r1 = a1.update(batch); r2 = a2.update(batch)
d = max((p1 - p2).abs().max().item() for p1, p2 in zip(a1.actor.parameters(), a2.actor.parameters()))
print("largest actor weight difference after 20 updates:", d)
for _ in range(3):  # interleaved blocks
    print(f"autograd {U.best_ms(lambda: a1.update(batch)):.2f} ms, "
          f"explicit {U.best_ms(lambda: a2.update(batch)):.2f} ms an update")
x, w = torch.randn(256, 256), torch.randn(256, 256)
print(f"a 256^3 fp32 product alone: {2 * 256**3 / U.best_ms(lambda: x @ w, 500) / 1e6:.1f} GFLOP/s")

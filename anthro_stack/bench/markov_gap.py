"""Markov gap: how well (observation, action) predicts the next hand motion, with and without
the command layer's state in the observation.

Random actions (uniform in [-1, 1], seeded) on ``AnthroPush-v0`` with ``command_state=True``
at the tuned presets' clip limit (0.1 m per step);
for each step the target is the hand's displacement over that step [m]. A small MLP (2 x 128,
Adam) is fitted on the episodes of a training split and scored on the others (RMS error over
the 3 components), once on the base observation + action and once with the command-state
fields added, for 3 splits by episode. A plain observation that were Markov would leave the
same error either way; the command layer's trajectory state (what the guard wrote, its
velocity and acceleration) is what the base observation lacks.

Run: ``anthro-stack bench markov-gap [--episodes 24] [--steps 1500]``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MarkovGap:
    rms_without_mm: list[float]  # per split
    rms_with_mm: list[float]
    target_rms_mm: float  # RMS of the displacement itself (a predictor of zero)
    samples: int


def collect(
    task: str, episodes: int, seed: int, clip_limit: float = 0.1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(observations (E, T, n), actions (E, T, 4), hand displacements (E, T, 3))."""
    import gymnasium as gym

    import anthro_stack  # noqa: F401  (registers the env ids)
    from anthro_stack.envs import ENV_IDS

    env = gym.make(ENV_IDS[task], command_state=True)
    rng = np.random.default_rng(seed)
    O, A, D = [], [], []
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e, options={"clip_limit": clip_limit})
        o_ep, a_ep, d_ep = [], [], []
        for _ in range(150):
            a = rng.uniform(-1.0, 1.0, 4)
            nxt, *_ = env.step(a)
            o_ep.append(obs["observation"])
            a_ep.append(a)
            d_ep.append(nxt["observation"][:3] - obs["observation"][:3])
            obs = nxt
        O.append(o_ep)
        A.append(a_ep)
        D.append(d_ep)
    env.close()
    return np.array(O), np.array(A), np.array(D)


def fit_and_score(
    x_train: np.ndarray, y_train: np.ndarray, x_test: np.ndarray, y_test: np.ndarray,
    steps: int, seed: int,
) -> float:  # fmt: skip
    """RMS test error of a 2 x 128 MLP fitted by Adam on standardized inputs, clipped to +-5
    like the policy's normalizer (a rare large value must not make the fit extrapolate)."""
    import torch

    torch.manual_seed(seed)
    mu, sd = x_train.mean(0), x_train.std(0) + 1e-8
    xt = torch.as_tensor(np.clip((x_train - mu) / sd, -5, 5), dtype=torch.float32)
    yt = torch.as_tensor(y_train, dtype=torch.float32)
    xs = torch.as_tensor(np.clip((x_test - mu) / sd, -5, 5), dtype=torch.float32)
    net = torch.nn.Sequential(
        torch.nn.Linear(xt.shape[1], 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, yt.shape[1]),
    )
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    g = torch.Generator().manual_seed(seed)
    for _ in range(steps):
        idx = torch.randint(0, len(xt), (256,), generator=g)
        loss = (net(xt[idx]) - yt[idx]).pow(2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        err = net(xs).numpy() - y_test
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def measure(episodes: int = 24, steps: int = 1500, seed: int = 8_000_000) -> MarkovGap:
    from anthro_stack.envs.layout import observation_size

    O, A, D = collect("push", episodes, seed)
    n_base = observation_size("push")
    without: list[float] = []
    with_cmd: list[float] = []
    folds = np.array_split(np.random.default_rng(0).permutation(episodes), 3)
    for k, test in enumerate(folds):
        train = np.setdiff1d(np.arange(episodes), test)

        def rows(idx: np.ndarray, cols: int) -> tuple[np.ndarray, np.ndarray]:
            x = np.concatenate([O[idx][..., :cols], A[idx]], axis=-1)
            return x.reshape(-1, x.shape[-1]), D[idx].reshape(-1, 3)

        for cols, out in ((n_base, without), (O.shape[-1], with_cmd)):
            xa, ya = rows(train, cols)
            xb, yb = rows(test, cols)
            out.append(1e3 * fit_and_score(xa, ya, xb, yb, steps, seed=k))
    target = 1e3 * float(np.sqrt(np.mean(np.sum(D.reshape(-1, 3) ** 2, axis=1))))
    return MarkovGap(without, with_cmd, target, int(O.shape[0] * O.shape[1]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="anthro-stack bench markov-gap", description=__doc__)
    ap.add_argument("--episodes", type=int, default=24, help="random-action episodes")
    ap.add_argument("--steps", type=int, default=1500, help="Adam steps per fit")
    args = ap.parse_args(argv)
    if args.episodes < 3:
        raise SystemExit(f"--episodes must be >= 3 (3 splits), got {args.episodes}")
    r = measure(args.episodes, args.steps)
    print(f"{r.samples} random-action steps, 3 splits by episode; next hand displacement RMS "
          f"{r.target_rms_mm:.1f} mm")  # fmt: skip
    print("split   obs+action [mm]   obs+command state+action [mm]")
    for k, (a, b) in enumerate(zip(r.rms_without_mm, r.rms_with_mm, strict=True)):
        print(f"{k:5d}   {a:15.2f}   {b:29.2f}")
    ratio = np.mean(r.rms_with_mm) / np.mean(r.rms_without_mm)
    print(f"mean    {np.mean(r.rms_without_mm):15.2f}   {np.mean(r.rms_with_mm):29.2f}   "
          f"(with / without = {ratio:.2f})")  # fmt: skip
    return 0

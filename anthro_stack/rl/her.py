"""Episode-structured replay buffer with HER ``future`` relabelling at sample time.

Each slot holds one whole episode of T transitions: observations ``o[0..T]``, achieved goals
``ag[0..T]`` (``ag[t+1]`` is the cube position after action t), desired goals ``g[0..T-1]`` and
actions ``a[0..T-1]``. A sample draws an episode and a step t uniformly; with probability p
its goal is replaced by ``ag[f]`` with f drawn uniformly from t+1 .. T - strictly later
steps of the same episode, the paper's j in [i+1, T]. At the boundary t = T-1 the only future
goal is the final one, ``ag[T]``. Rewards are recomputed for every sample from the *next*
achieved goal ``ag[t+1]`` (the reward of action t depends on where it left the cube) with
the env's pure ``compute_reward``, never through a live env.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

RewardFn = Callable[[np.ndarray, np.ndarray, object], np.ndarray]


@dataclass
class Batch:
    """Transitions (o, g, a, r, o2). With n-step returns, ``r`` is the discounted reward sum
    over the n steps and ``discount`` the per-row gamma^n that bootstraps from ``o2``;
    ``o_next`` is always the observation one step after ``o`` (None unless asked for)."""

    o: np.ndarray
    g: np.ndarray
    a: np.ndarray
    r: np.ndarray
    o2: np.ndarray
    discount: np.ndarray | None = None
    #: per row, the discounted return of the rest of the stored episode under the batch's goal
    #: where that episode ends at the goal (a lower bound on the value of reaching it), NaN
    #: elsewhere; None unless asked for
    mc_return: np.ndarray | None = None
    o_next: np.ndarray | None = None

    def concat(self, other: Batch) -> Batch:
        """This batch's rows followed by ``other``'s, every field included (both batches must
        carry the same optional fields)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if (a is None) != (b is None):
                raise ValueError(f"cannot concatenate batches: only one has {f.name}")
            out[f.name] = None if a is None else np.concatenate([a, b])
        return Batch(**out)


class EpisodeBuffer:
    """Ring buffer of ``capacity`` episodes of ``T`` steps (float32 storage)."""

    def __init__(
        self, capacity: int, T: int, obs_size: int, goal_size: int = 3, action_size: int = 4
    ) -> None:
        self.capacity, self.T = capacity, T
        self.o = np.zeros((capacity, T + 1, obs_size), np.float32)
        self.ag = np.zeros((capacity, T + 1, goal_size), np.float32)
        self.g = np.zeros((capacity, T, goal_size), np.float32)
        self.a = np.zeros((capacity, T, action_size), np.float32)
        self.size = 0
        self.next = 0

    def add(self, o: np.ndarray, ag: np.ndarray, g: np.ndarray, a: np.ndarray) -> None:
        """Store episodes: o (E, T+1, n), ag (E, T+1, 3), g (E, T, 3), a (E, T, 4)."""
        o, ag, g, a = (np.asarray(x) for x in (o, ag, g, a))
        if o.ndim == 2:
            o, ag, g, a = o[None], ag[None], g[None], a[None]
        E = o.shape[0]
        if o.shape[1] != self.T + 1 or a.shape[1] != self.T:
            raise ValueError(f"episodes must have T = {self.T} steps, got {a.shape[1]}")
        idx = (self.next + np.arange(E)) % self.capacity
        self.o[idx], self.ag[idx], self.g[idx], self.a[idx] = o, ag, g, a
        self.next = int((self.next + E) % self.capacity)
        self.size = int(min(self.size + E, self.capacity))

    def sample(
        self,
        n: int,
        rng: np.random.Generator,
        compute_reward: RewardFn,
        relabel_probability: float,
        n_step: int = 1,
        gamma: float = 1.0,
        mc_return: bool = False,
        next_obs: bool = False,
    ) -> Batch:
        """``n`` transitions (module docstring); ``n_step`` > 1 gives n-step returns,
        ``mc_return`` the rows' Monte-Carlo lower bounds, ``next_obs`` the one-step next
        observation ``o_next`` (for a smoothness term; ``o2`` is n steps on)."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty buffer")
        e = rng.integers(0, self.size, n)
        t = rng.integers(0, self.T, n)
        g = self.g[e, t].copy()
        relabel = rng.random(n) < relabel_probability
        # f uniform on t+1 .. T (inclusive): strictly later achieved goals of the same episode
        f = t + 1 + (rng.random(n) * (self.T - t)).astype(np.int64)
        g[relabel] = self.ag[e[relabel], f[relabel]]
        mc = self._mc_return(e, t, g, compute_reward, gamma) if mc_return else None
        if n_step == 1:
            ag_next = self.ag[e, t + 1]
            r = np.asarray(compute_reward(ag_next, g, None), dtype=np.float32)
            disc1 = None if mc is None else np.full(n, gamma, np.float32)
            o2 = self.o[e, t + 1]
            return Batch(self.o[e, t], g, self.a[e, t], r, o2, disc1, mc, o2 if next_obs else None)
        # n-step: rewards of steps t .. t+k-1 under the (relabelled) goal, k = min(n, T - t);
        # the episode is truncated, not terminated, so the last row bootstraps too
        k = np.minimum(n_step, self.T - t)
        steps = np.arange(n_step)
        valid = steps[None, :] < k[:, None]
        idx = np.minimum(t[:, None] + 1 + steps[None, :], self.T)  # achieved goal after step
        ag_seq = self.ag[e[:, None], idx]  # (n, n_step, 3)
        rew = np.asarray(
            compute_reward(ag_seq.reshape(-1, ag_seq.shape[-1]), np.repeat(g, n_step, 0), None),
            dtype=np.float32,
        ).reshape(n, n_step)
        r = (rew * valid * gamma ** steps[None, :]).sum(1).astype(np.float32)
        disc = (gamma**k).astype(np.float32)
        o_next = self.o[e, t + 1] if next_obs else None
        return Batch(self.o[e, t], g, self.a[e, t], r, self.o[e, t + k], disc, mc, o_next)

    def _mc_return(
        self, e: np.ndarray, t: np.ndarray, g: np.ndarray, compute_reward: RewardFn, gamma: float
    ) -> np.ndarray:
        """sum_{j >= t} gamma^(j-t) r_j over the rest of each stored episode under goal g, for
        episodes whose last step is at the goal (the cube stays: the value after T is ~0);
        NaN for the others, whose truncated sum would overstate the value."""
        n, T = len(e), self.T
        ag = self.ag[e, 1:]  # achieved goal after each step, (n, T, 3)
        rew = np.asarray(
            compute_reward(ag.reshape(-1, ag.shape[-1]), np.repeat(g, T, 0), None), dtype=float
        ).reshape(n, T)
        j = np.arange(T)[None, :]
        w = np.where(j >= t[:, None], gamma ** np.maximum(j - t[:, None], 0), 0.0)
        mc = (rew * w).sum(1)
        return np.where(rew[:, -1] == 0.0, mc, np.nan).astype(np.float32)

    def state_dict(self) -> dict[str, np.ndarray]:
        n = self.size
        return {
            "o": self.o[:n],
            "ag": self.ag[:n],
            "g": self.g[:n],
            "a": self.a[:n],
            "next": np.array(self.next),
            "size": np.array(self.size),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        n = int(state["size"])
        if state["o"].shape[1:] != self.o.shape[1:]:
            raise ValueError("replay buffer file does not match this run's episode shape")
        self.o[:n], self.ag[:n], self.g[:n], self.a[:n] = (
            state["o"],
            state["ag"],
            state["g"],
            state["a"],
        )
        self.size, self.next = n, int(state["next"])

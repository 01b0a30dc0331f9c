"""HER relabelling: rewards equal compute_reward; future goals come from later steps."""

from __future__ import annotations

import numpy as np

from anthro_stack.rl.her import EpisodeBuffer


def reward(ag: np.ndarray, g: np.ndarray, info: object) -> np.ndarray:
    return -(np.linalg.norm(ag - g, axis=-1) >= 0.05).astype(np.float32)


def make_buffer(rng: np.random.Generator, episodes: int = 5, T: int = 10) -> EpisodeBuffer:
    buf = EpisodeBuffer(episodes, T, obs_size=2)
    for e in range(episodes):
        # achieved goal encodes (episode, step) so relabels can be traced back
        ag = np.stack([np.full(T + 1, e), np.arange(T + 1), np.zeros(T + 1)], axis=1) * 1.0
        o = np.stack([np.full(T + 1, e), np.arange(T + 1)], axis=1) * 1.0
        buf.add(o, ag, np.full((T, 3), 99.0), rng.uniform(-1, 1, (T, 4)))
    return buf


def test_relabelled_goals_are_strictly_later_in_the_same_episode(rng):
    buf = make_buffer(rng)
    b = buf.sample(5000, rng, reward, relabel_probability=0.8)
    relabelled = b.g[:, 0] != 99.0
    assert 0.75 < relabelled.mean() < 0.85
    episode, step = b.o[:, 0], b.o[:, 1]
    assert np.all(b.g[relabelled, 0] == episode[relabelled])  # same episode
    assert np.all(b.g[relabelled, 1] >= step[relabelled] + 1)  # strictly later
    assert np.all(b.g[relabelled, 1] <= buf.T)
    # the boundary t = T-1 gets the final achieved goal
    last = relabelled & (step == buf.T - 1)
    assert last.any() and np.all(b.g[last, 1] == buf.T)


def test_rewards_equal_compute_reward_on_next_achieved_goal(rng):
    buf = make_buffer(rng)
    b = buf.sample(2000, rng, reward, relabel_probability=0.8)
    e, t = b.o[:, 0].astype(int), b.o[:, 1].astype(int)
    expected = reward(buf.ag[e, t + 1], b.g, None)
    np.testing.assert_array_equal(b.r, expected)
    np.testing.assert_array_equal(b.o2[:, 1], t + 1)
    assert (b.r == 0).any()  # the next achieved goal itself is sometimes chosen


def test_ring_buffer_overwrites_oldest(rng):
    buf = make_buffer(rng, episodes=3)
    o = np.zeros((11, 2)) + 7
    buf.add(o, np.zeros((11, 3)), np.zeros((10, 3)), np.zeros((10, 4)))
    assert buf.size == 3 and buf.o[0, 0, 0] == 7


def test_n_step_returns_sum_the_relabelled_rewards_and_bootstrap_after_k_steps(rng):
    """r = sum_{i<k} gamma^i r_{t+i} under the batch's goal, o2 = o_{t+k}, discount = gamma^k,
    k = min(n, T - t): checked against a step-by-step recomputation."""
    T, n, gamma = 10, 3, 0.9
    buf = make_buffer(rng, T=T)
    b = buf.sample(3000, rng, reward, relabel_probability=0.8, n_step=n, gamma=gamma)
    assert b.discount is not None
    episode, t = b.o[:, 0].astype(int), b.o[:, 1].astype(int)
    k = np.minimum(n, T - t)
    np.testing.assert_array_equal(b.o2[:, 1], t + k)
    np.testing.assert_allclose(b.discount, gamma**k, rtol=1e-6)
    for i in range(0, 3000, 97):
        e, ti = episode[i], t[i]
        ref = sum(
            gamma**j * reward(buf.ag[e, ti + 1 + j][None], b.g[i][None], None)[0]
            for j in range(k[i])
        )
        assert abs(b.r[i] - ref) < 1e-5
    one = buf.sample(10, rng, reward, 0.8)  # n = 1 keeps the one-step form, no discount column
    assert one.discount is None


def test_next_obs_is_one_step_on_whatever_the_td_horizon(rng):
    """``o_next`` (for the smoothness term) is o_{t+1} also when o2 is n steps on; it is only
    there when asked for."""
    buf = make_buffer(rng)
    for n in (1, 3):
        b = buf.sample(500, rng, reward, 0.8, n_step=n, gamma=0.9, next_obs=True)
        assert b.o_next is not None
        np.testing.assert_array_equal(b.o_next[:, 0], b.o[:, 0])  # same episode
        np.testing.assert_array_equal(b.o_next[:, 1], b.o[:, 1] + 1)
        assert buf.sample(5, rng, reward, 0.8, n_step=n, gamma=0.9).o_next is None


def test_mc_return_is_the_discounted_rest_of_a_successful_episode(rng):
    """Episodes that end at the batch's goal get sum_{j>=t} gamma^(j-t) r_j; others NaN."""
    T, gamma = 10, 0.9
    buf = make_buffer(rng, T=T)
    b = buf.sample(2000, rng, reward, relabel_probability=0.8, gamma=gamma, mc_return=True)
    assert b.mc_return is not None
    episode, t = b.o[:, 0].astype(int), b.o[:, 1].astype(int)
    for i in range(0, 2000, 37):
        r = reward(buf.ag[episode[i], 1:], np.repeat(b.g[i][None], T, 0), None)
        if r[-1] != 0:
            assert np.isnan(b.mc_return[i])
        else:
            ref = sum(gamma ** (j - t[i]) * r[j] for j in range(t[i], T))
            assert abs(b.mc_return[i] - ref) < 1e-5
    # the final achieved goal relabels to a success: some rows carry a bound
    assert np.isfinite(b.mc_return).any() and np.isnan(b.mc_return).any()

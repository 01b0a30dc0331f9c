"""The worst episode of an evaluation: failures before successes, then the lowest return (the
deploy's own return), and its plot."""

from __future__ import annotations

import numpy as np

from anthro_stack import deploy
from anthro_stack.types import Status
from anthro_stack.view.recording import ViewStep
from anthro_stack.view.worst import WorstEpisode, plot_episode


def _episode(sink: WorstEpisode, seed: int, solved_from: int | None, n: int = 10) -> None:
    for t in range(n):
        q = np.zeros(8)
        solved = solved_from is not None and t >= solved_from
        step = ViewStep(
            episode=seed, seed=seed, step=t, measured=q, commanded=q, joint_target=q,
            hand_target=np.zeros(3), cube=np.array([0, 0, 0, 0, 0, 0, 1.0]),
            goal=np.zeros(3), status=Status.OK, clip_limit=0.1,
            success=solved, reward=0.0 if solved else -1.0,
        )  # fmt: skip
        sink.publish(step)


def test_a_failure_is_worse_than_any_success_and_then_the_return_decides():
    sink = WorstEpisode()
    assert sink.worst() is None
    _episode(sink, 1, solved_from=8)  # return -8
    _episode(sink, 2, solved_from=2)  # return -2
    assert sink.worst().seed == 1 and sink.worst().episode_return == -8
    _episode(sink, 3, solved_from=None)  # a failure: return -10
    _episode(sink, 4, solved_from=9)  # solved late, still better than a failure
    worst = sink.worst()
    assert (worst.seed, worst.success, worst.episode_return) == (3, False, -10)


def test_the_kept_return_is_the_deploys_and_the_plot_is_written(tmp_path):
    sink = WorstEpisode("nominal")
    r = deploy.run("push", "expert", 2, 4_000_000, deploy.Capture(progress=False, sinks=(sink,)))
    worst = sink.worst()
    returns = [m.episode_return for m in r.metrics]
    assert worst.episode_return == min(returns) and worst.seed == r.seeds[int(np.argmin(returns))]
    path = tmp_path / "worst.png"
    plot_episode(worst, np.full(7, 2.0), tuple(f"j{i}" for i in range(7)), 1 / 240, path)
    assert path.stat().st_size > 20_000

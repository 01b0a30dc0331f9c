"""The worst episode of an evaluation, kept from its view steps, and its plot.

:class:`WorstEpisode` is a view sink (:class:`~anthro_stack.view.capture.StepSink`): it keeps the
steps of the episode in progress and, when the next one starts, keeps whichever of the two is
worse: a failure before a success, then the lower return (the sum of the steps' rewards, as
the run counted them). :func:`plot_episode` draws it where people look next to a success table:
each arm joint's commanded speed as a share of its limit (every tick, from the stream the guard
wrote) and the tracking error, commanded minus measured, at the end of every policy step.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from anthro_stack.view.recording import ViewStep


@dataclass(frozen=True)
class Episode:
    """One episode's view steps, its return, whether it ended solved, and its ``label`` (the
    condition it ran under)."""

    steps: tuple[ViewStep, ...]
    episode_return: float
    success: bool
    label: str

    @property
    def seed(self) -> int:
        return self.steps[0].seed

    def worse_than(self, other: Episode | None) -> bool:
        return other is None or (self.success, self.episode_return) < (
            other.success,
            other.episode_return,
        )


class WorstEpisode:
    """A view sink keeping the worst episode it was sent (module docstring); ``label`` is
    stored with each episode (set it before a run under another condition)."""

    def __init__(self, label: str = "") -> None:
        self.label = label
        self._current: list[ViewStep] = []
        self._label = label
        self._worst: Episode | None = None

    def publish(self, step: ViewStep) -> None:
        if step.step == 0:
            self._close()
            self._label = self.label
        self._current.append(step)

    def _close(self) -> None:
        if not self._current:
            return
        steps = tuple(self._current)
        ret = float(sum(s.reward for s in steps))
        ep = Episode(steps, ret, steps[-1].success, self._label)
        if ep.worse_than(self._worst):
            self._worst = ep
        self._current = []

    def worst(self) -> Episode | None:
        """The worst episode sent so far (the one in progress included)."""
        self._close()
        return self._worst


def plot_episode(
    ep: Episode, max_velocity: np.ndarray, names: tuple[str, ...], dt: float, path: Path
) -> None:
    """Commanded joint speed / limit and tracking error of ``ep`` (the arm joints ``names``;
    ``max_velocity`` [rad/s] per joint, ``dt`` the control period [s]) to the PNG ``path``."""
    from anthro_stack.plots import pyplot, save_figure

    plt = pyplot()

    n = len(names)
    ticks = np.concatenate([s.ticks[:, :n] for s in ep.steps])
    speed = np.abs(np.diff(ticks, axis=0)) / dt / np.asarray(max_velocity)[:n]
    t_tick = np.arange(1, len(ticks)) * dt
    per_step = len(ep.steps[0].ticks) or 1
    t_step = (np.arange(len(ep.steps)) + 1) * per_step * dt
    err = np.array([s.commanded[:n] - s.measured[:n] for s in ep.steps]) * 1e3
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for j, name in enumerate(names):
        ax1.plot(t_tick, speed[:, j], color=f"C{j}", lw=0.9, label=name)
        ax2.plot(t_step, err[:, j], color=f"C{j}", lw=0.9)
    ax1.axhline(1.0, color="k", ls=":", lw=0.8)
    ax1.set_ylabel("|commanded velocity| / limit")
    ax1.legend(fontsize=7, ncol=4)
    ax2.set_ylabel("commanded − measured [mrad]")
    ax2.set_xlabel("time [s]")
    where = f" ({ep.label})" if ep.label else ""
    verdict = "success" if ep.success else "failure"
    ax1.set_title(
        f"worst episode{where}: seed {ep.seed}, {verdict}, return {ep.episode_return:.0f}"
    )
    save_figure(fig, path, dpi=100)

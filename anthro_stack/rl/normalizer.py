"""Running mean/std normalizer, clipped (reference: +-5), saved with every checkpoint."""

from __future__ import annotations

import numpy as np


class Normalizer:
    """Tracks sum and sum of squares of the inputs it sees; ``normalize`` standardizes.

    Args:
        size: input dimension. clip: clip of the standardized value. eps: std floor.
    """

    def __init__(self, size: int, clip: float = 5.0, eps: float = 1e-2) -> None:
        self.size = size
        self.clip = clip
        self.eps = eps
        self.total = np.zeros(size)
        self.total_sq = np.zeros(size)
        self.count = 0
        self.mean = np.zeros(size)
        self.std = np.ones(size)

    def update(self, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=np.float64).reshape(-1, self.size)
        self.total += x.sum(axis=0)
        self.total_sq += (x * x).sum(axis=0)
        self.count += x.shape[0]
        self.mean = self.total / self.count
        var = np.maximum(self.total_sq / self.count - self.mean**2, 0.0)
        self.std = np.sqrt(np.maximum(var, self.eps**2))

    def normalize(self, x: np.ndarray) -> np.ndarray:
        return np.clip((x - self.mean) / self.std, -self.clip, self.clip)

    def state_dict(self) -> dict[str, np.ndarray]:
        return {
            "total": self.total.copy(),
            "total_sq": self.total_sq.copy(),
            "count": np.array(self.count),
            "mean": self.mean.copy(),
            "std": self.std.copy(),
            "clip": np.array(self.clip),
            "eps": np.array(self.eps),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        if np.asarray(state["mean"]).shape != (self.size,):
            raise ValueError(
                f"normalizer state has size {np.asarray(state['mean']).shape}, "
                f"expected ({self.size},)"
            )
        self.total = np.asarray(state["total"], dtype=np.float64).copy()
        self.total_sq = np.asarray(state["total_sq"], dtype=np.float64).copy()
        self.count = int(state["count"])
        self.mean = np.asarray(state["mean"], dtype=np.float64).copy()
        self.std = np.asarray(state["std"], dtype=np.float64).copy()
        self.clip = float(state["clip"])
        self.eps = float(state["eps"])

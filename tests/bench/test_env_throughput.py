"""The env-throughput bench's randomization ratio (what the bench prints; no timing asserted)."""

import numpy as np

from anthro_stack.bench.env_throughput import randomization_ratio
from anthro_stack.randomization import load_profile


def test_randomization_ratio_is_one_finite_ratio_per_repeat() -> None:
    import anthro_stack.envs  # noqa: F401  (registers the ids)

    profile = load_profile("realistic").with_factor("motor.model", "position", "position motors")
    ratios = randomization_ratio(profile, steps=5, repeats=2)
    assert len(ratios) == 2
    assert all(np.isfinite(r) and r > 0 for r in ratios)


def test_stream_ratio_is_one_finite_ratio_per_repeat() -> None:
    import anthro_stack.envs  # noqa: F401  (registers the ids)
    from anthro_stack.bench.env_throughput import stream_ratio

    ratios = stream_ratio(steps=5, repeats=2)
    assert len(ratios) == 2
    assert all(np.isfinite(r) and r > 0 for r in ratios)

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


def test_paired_ratios_alternate_the_two_sides() -> None:
    """Each ratio comes from a back-to-back pair: ours, peer, ours, peer, ..."""
    from anthro_stack.bench.env_throughput import paired_ratios

    calls: list[str] = []

    def side(name: str, value: float):
        def run() -> float:
            calls.append(name)
            return value

        return run

    ratios = paired_ratios(side("ours", 6.0), side("peer", 4.0), repeats=3)
    assert ratios == [1.5, 1.5, 1.5]
    assert calls == ["ours", "peer"] * 3

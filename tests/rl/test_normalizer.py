from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.rl.normalizer import Normalizer


def test_running_stats_match_numpy(rng):
    x = rng.normal(3.0, 2.0, (1000, 4))
    n = Normalizer(4)
    for chunk in np.split(x, 10):
        n.update(chunk)
    np.testing.assert_allclose(n.mean, x.mean(0), atol=1e-9)
    np.testing.assert_allclose(n.std, x.std(0), rtol=1e-6)


def test_normalize_clips():
    n = Normalizer(1, clip=5.0)
    n.update(np.array([[0.0], [1.0]]))
    assert n.normalize(np.array([1e6]))[0] == 5.0


def test_state_round_trip_and_shape_check(rng):
    n = Normalizer(3)
    n.update(rng.normal(size=(50, 3)))
    m = Normalizer(3)
    m.load_state_dict(n.state_dict())
    np.testing.assert_array_equal(m.normalize(np.ones(3)), n.normalize(np.ones(3)))
    with pytest.raises(ValueError, match="size"):
        Normalizer(2).load_state_dict(n.state_dict())

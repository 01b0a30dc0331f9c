"""Minari expert datasets: written and read back intact; mismatches are refused."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.envs.dataset import DatasetError, DatasetKey, collect_expert, load_expert_episodes


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    root = tmp_path_factory.mktemp("datasets")
    kept, attempted = collect_expert(DatasetKey("push"), 2, root, seed=1000)
    assert kept == 2 and attempted >= 2
    return root


def test_round_trip(root):
    e = load_expert_episodes(DatasetKey("push"), root)
    assert e.observation.shape == (2, 151, 27)
    assert e.action.shape == (2, 150, 4) and e.desired_goal.shape == (2, 150, 3)
    assert np.all(np.abs(e.action) <= 1.0)
    # the recorded goal is where the cube ended up (successful episodes only)
    d = np.linalg.norm(e.achieved_goal[:, -1] - e.desired_goal[:, -1], axis=-1)
    assert np.all(d < 0.05)


def test_missing_or_wrong_task_is_refused(root, tmp_path):
    with pytest.raises(DatasetError, match="cannot load"):
        load_expert_episodes(DatasetKey("pick_and_place"), root)
    with pytest.raises(DatasetError, match="collect-expert"):
        load_expert_episodes(DatasetKey("push"), tmp_path)


def test_corrupt_dataset_is_refused(root, tmp_path):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(root, bad)
    for f in bad.rglob("*.hdf5"):
        f.write_bytes(b"not hdf5")
    with pytest.raises(DatasetError):
        load_expert_episodes(DatasetKey("push"), bad)


def test_parallel_collection_writes_the_serial_dataset(tmp_path):
    """Episodes are a function of their seed: two worker processes keep the same episodes, in
    the same order, as one process."""
    from anthro_stack.envs.dataset import DatasetKey, collect_expert, load_expert_episodes

    kept1, att1 = collect_expert(DatasetKey("push"), 3, tmp_path / "serial", seed=40, workers=1)
    kept2, att2 = collect_expert(DatasetKey("push"), 3, tmp_path / "parallel", seed=40, workers=2)
    assert (kept1, att1) == (kept2, att2)
    a = load_expert_episodes(DatasetKey("push"), tmp_path / "serial")
    b = load_expert_episodes(DatasetKey("push"), tmp_path / "parallel")
    np.testing.assert_array_equal(a.seeds, b.seeds)
    np.testing.assert_array_equal(a.observation, b.observation)
    np.testing.assert_array_equal(a.action, b.action)


def test_a_profile_records_a_dataset_of_its_own(root, tmp_path):
    """Episodes recorded under a perturbation profile: their own dataset id (the nominal one
    stays), observations that differ from the nominal episodes of the same seeds (noise,
    camera), a preset loads them by ``demo.recorded_profile``, and a profile path is refused
    (a dataset is named by its profile)."""
    import shutil

    from anthro_stack.envs.dataset import DatasetKey
    from anthro_stack.envs.layout import LAYOUT_VERSION

    assert DatasetKey("push").id == f"anthro/push/expert-v{LAYOUT_VERSION}"
    assert (
        DatasetKey("push", profile="realistic").id
        == f"anthro/push-realistic/expert-v{LAYOUT_VERSION}"
    )
    assert DatasetKey("push", robot="panda").id == f"anthro/panda-push/expert-v{LAYOUT_VERSION}"
    both = tmp_path / "both"
    shutil.copytree(root, both)
    kept, _ = collect_expert(DatasetKey("push", profile="realistic"), 2, both, seed=1000)
    assert kept == 2
    nominal = load_expert_episodes(DatasetKey("push"), both)
    realistic = load_expert_episodes(DatasetKey("push", profile="realistic"), both)
    assert realistic.observation.shape == nominal.observation.shape
    assert not np.array_equal(realistic.observation[:, 0], nominal.observation[:, 0])
    with pytest.raises(DatasetError, match="--randomize harsh"):
        load_expert_episodes(DatasetKey("push", profile="harsh"), both)
    with pytest.raises(ValueError, match="a name in controllers/randomization"):
        collect_expert(
            DatasetKey("push", profile="controllers/randomization/harsh.toml"), 1, tmp_path / "x"
        )

"""The TOML loader: the shipped file loads, unknown keys and bad ranges are named errors."""

from __future__ import annotations

import pytest

from anthro_stack.config import (
    ClipSchedule,
    ConfigError,
    ControllerConfig,
    from_dict,
    load_controller_config,
    load_toml,
)
from anthro_stack.control.ik import IKOptions
from anthro_stack.envs.tasks.base import TaskConfig
from anthro_stack.paths import controller_config_path
from anthro_stack.sim.scene import SceneConfig
from anthro_stack.targets.can.protocol import MotorRanges


def test_shipped_config_loads():
    cfg = load_controller_config()
    assert cfg.rates.ticks_per_action == 20


def test_the_paper_schedule_lives_in_the_paper_presets_alone():
    from anthro_stack.config import DEFAULT_CLIP_LIMIT
    from anthro_stack.paths import data_dir
    from anthro_stack.rl.config import load_train_config

    training = data_dir("controllers") / "training"
    push = load_train_config(training / "push_paper.toml").schedule
    pnp = load_train_config(training / "pick_and_place_paper.toml").schedule
    assert push.limit(0) == pnp.limit(0) == DEFAULT_CLIP_LIMIT  # the paper's +-0.5 m first
    assert (push.limit(100), pnp.limit(250)) == (0.1, 0.15)  # then narrowed at epoch 100
    assert "schedules" not in load_toml(controller_config_path())


def test_unknown_key_is_named():
    table = load_toml(controller_config_path())
    table["guard"]["comand_timeout"] = 1.0
    with pytest.raises(ConfigError, match=r"guard\.comand_timeout"):
        from_dict(ControllerConfig, table)


def test_out_of_range_value_names_field_and_range():
    table = load_toml(controller_config_path())
    table["guard"]["feedback_timeout"] = -1.0
    with pytest.raises(ConfigError, match=r"guard\.feedback_timeout=-1\.0 is out of range; valid"):
        from_dict(ControllerConfig, table)


def test_wrong_type_is_named():
    table = load_toml(controller_config_path())
    table["rates"]["control"] = "fast"
    with pytest.raises(ConfigError, match=r"rates\.control must be a number"):
        from_dict(ControllerConfig, table)


def test_corrupt_file_names_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[rates\ncontrol = 1")
    with pytest.raises(ConfigError, match=r"bad\.toml"):
        load_controller_config(bad)


def test_schedule_validation():
    with pytest.raises(ConfigError):
        ClipSchedule(limits=(0.5, 0.1), starts=(5, 100))
    with pytest.raises(ConfigError):
        ClipSchedule(limits=(0.5, 2.0), starts=(0, 100))
    s = ClipSchedule(limits=(0.5, 0.1), starts=(0, 100))
    assert [s.limit(e) for e in (0, 99, 100, 1000)] == [0.5, 0.5, 0.1, 0.1]


def test_a_toml_syntax_error_names_the_file_once(tmp_path):
    from anthro_stack.rl.config import load_train_config

    bad = tmp_path / "dup.toml"
    bad.write_text('task = "push"\n[ddpg]\nhidden = 64\nhidden = 32\n')
    with pytest.raises(ConfigError) as info:
        load_train_config(bad)
    assert str(info.value).count(str(bad)) == 1


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: SceneConfig(cube_mass=0.0),
         r"SceneConfig.cube_mass=0.0 is out of range; valid: \(0.0, 10.0\]"),
        (lambda: TaskConfig(distance_threshold=0.6),
         r"TaskConfig.distance_threshold=0.6 is out of range"),
        (lambda: MotorRanges(v_max=-1.0), r"MotorRanges.v_max=-1.0 is out of range"),
        (lambda: IKOptions(max_iterations=0),
         r"IKOptions.max_iterations=0 is out of range; valid: \[1, 100000\]"),
    ],
)  # fmt: skip
def test_component_settings_declare_their_ranges_and_name_the_field(make, message):
    """Settings outside the TOML loader (scene, task, motor encoding, IK solver) check their
    ranges the same way as the loaded configs: one declared range per field, one message."""
    with pytest.raises(ConfigError, match=message):
        make()

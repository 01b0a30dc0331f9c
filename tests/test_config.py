"""The TOML loader: the shipped file loads, unknown keys and bad ranges are named errors."""

from __future__ import annotations

import pytest

from anthro_stack.config import (
    ClipSchedule,
    ConfigError,
    ControllerConfig,
    IKConfig,
    controller_table,
    from_dict,
    load_controller_config,
    load_toml,
)
from anthro_stack.envs.tasks.base import TaskConfig
from anthro_stack.paths import controller_config_path
from anthro_stack.sim.scene_config import SceneConfig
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


def test_every_preset_loads_and_the_top_level_holds_the_paper_and_shipped_ones():
    """``controllers/training/`` holds the paper's presets and those the shipped policies were
    trained with (their ``training.command``); every other preset is under ``experiments/``."""
    import json
    import re

    from anthro_stack.paths import data_dir
    from anthro_stack.rl.config import load_train_config

    training = data_dir("controllers") / "training"
    for path in training.rglob("*.toml"):
        load_train_config(path)
    shipped = {
        m
        for meta in data_dir("policies").rglob("policy.json")
        for m in re.findall(
            r"controllers/training/(\w+)\.toml",
            json.loads(meta.read_text())["training"].get("command", ""),
        )
    }
    paper = {f"{t}_paper{s}" for t in ("push", "pick_and_place") for s in ("", "_no_expert")}
    assert {p.stem for p in training.glob("*.toml")} == paper | shipped
    assert (training / "experiments" / "push_tuned.toml").is_file()


def test_unknown_key_is_named():
    table = controller_table()
    table["guard"]["comand_timeout"] = 1.0
    with pytest.raises(ConfigError, match=r"guard\.comand_timeout"):
        from_dict(ControllerConfig, table)


def test_out_of_range_value_names_field_and_range():
    table = controller_table()
    table["guard"]["feedback_timeout"] = -1.0
    with pytest.raises(ConfigError, match=r"guard\.feedback_timeout=-1\.0 is out of range; valid"):
        from_dict(ControllerConfig, table)


def test_the_ik_section_sets_the_solver_settings_within_their_ranges():
    """``[ik]`` holds every solver setting (:class:`IKConfig`): one it sets is the solve's, one
    out of its range is refused by name, and one it leaves out has the default."""
    table = controller_table()
    table["ik"]["damping"] = 0.002
    assert from_dict(ControllerConfig, table).ik.damping == 0.002
    assert load_controller_config().ik.seed_distance == IKConfig().seed_distance
    table["ik"]["seed_distance"] = -1.0
    with pytest.raises(ConfigError, match=r"ik\.seed_distance=-1\.0 is out of range; valid"):
        from_dict(ControllerConfig, table)


def test_wrong_type_is_named():
    table = controller_table()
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
        (lambda: IKConfig(max_iterations=0),
         r"ik.max_iterations=0 is out of range; valid: \[1, 1000\]"),
        (lambda: IKConfig(position_tolerance=0.0),
         r"ik.position_tolerance=0.0 is out of range; valid: \(0.0, 1.0\]"),
    ],
)  # fmt: skip
def test_component_settings_declare_their_ranges_and_name_the_field(make, message):
    """Settings outside the TOML loader (scene, task, motor encoding, IK solver) check their
    ranges the same way as the loaded configs: one declared range per field, one message."""
    with pytest.raises(ConfigError, match=message):
        make()


def test_a_controller_variant_states_only_what_differs(tmp_path):
    """``base = "controller"`` takes the shipped controller and the file's own keys replace
    its keys; a training preset names such a variant for its episodes."""
    from anthro_stack.config import ConfigError, load_controller_config
    from anthro_stack.paths import controller_config_path
    from anthro_stack.rl.config import TrainConfig

    shipped = load_controller_config()
    variant = load_controller_config(controller_config_path("experiments/no_clearance"))
    assert shipped.clearance.enabled and not variant.clearance.enabled
    assert variant.limits == shipped.limits and variant.ik == shipped.ik
    assert variant.clearance.links == shipped.clearance.links  # the rest of the table kept
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "controller"\n[clearance]\nnot_a_key = 1\n')
    with pytest.raises(ConfigError, match="not_a_key") as info:
        load_controller_config(bad)
    assert str(bad) in str(info.value) and "\n" not in str(info.value)
    cfg = TrainConfig(controller="experiments/no_clearance")
    assert cfg.env_kwargs()["config_path"].endswith("controllers/experiments/no_clearance.toml")
    assert "config_path" not in TrainConfig().env_kwargs()
    with pytest.raises(ConfigError, match="controller='no_such'"):
        TrainConfig(controller="no_such")

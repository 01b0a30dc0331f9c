"""Export round trip: ONNX/TorchScript parity, metadata, and the runtime's refusals."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from anthro_stack.envs.layout import LAYOUT_VERSION, layout_dict
from anthro_stack.export.policy import ExportError, export_policy, load_policy, save_policy
from anthro_stack.rl.networks import Actor
from anthro_stack.robot import robot_identity
from tests.robots import ROBOT


def make_policy_folder(folder: Path, task: str = "push") -> Path:
    torch.manual_seed(0)
    n = int(layout_dict(task)["policy_input_size"])
    actor = Actor(n, 4, 64, 3)
    rng = np.random.default_rng(0)
    meta = {
        "task": task,
        "layout_version": LAYOUT_VERSION,
        "layout": layout_dict(task),
        "network": {
            "input_size": n,
            "action_size": 4,
            "hidden": 64,
            "layers": 3,
            "clip_obs": 200.0,
            "clip_norm": 5.0,
        },
        "action": {"names": ["dx", "dy", "dz", "dgrip"], "clip_limit": 0.5},
        "rates": {"policy_hz": 12.0, "control_hz": 240.0, "physics_hz": 240.0},
        "robot": robot_identity(ROBOT),
    }
    save_policy(
        folder,
        actor,
        rng.normal(size=n - 3),
        rng.uniform(0.5, 2, n - 3),
        rng.normal(size=3),
        rng.uniform(0.5, 2, 3),
        meta,
    )
    return folder


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    folder = make_policy_folder(tmp_path_factory.mktemp("pol") / "push")
    diffs = export_policy(folder)
    assert diffs["onnx"] <= 1e-5 and diffs["torchscript"] <= 1e-5
    return folder


def test_onnx_carries_metadata(exported):
    import onnx

    model = onnx.load(str(exported / "policy.onnx"))
    props = {p.key: p.value for p in model.metadata_props}
    assert json.loads(props["layout"])["policy_input_size"] == 30
    assert "versions" in props and props["task"] == "push"


def test_runtime_matches_eager_and_never_imports_torch(exported):
    code = (
        "import sys, numpy as np\n"
        "from anthro_stack.runtime import OnnxPolicy\n"
        f"p = OnnxPolicy({str(exported)!r})\n"
        "a = p.act(np.ones(27), np.zeros(3))\n"
        "b = p.act(np.linspace(-2, 2, 27), np.ones(3))\n"  # the bound buffers are refilled
        "assert 'torch' not in sys.modules, 'torch imported'\n"
        "print(' '.join(map(repr, [*a.tolist(), *b.tolist()])))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    got = np.array([float(x) for x in out.stdout.split()])
    policy, _ = load_policy(exported)
    x = np.array([np.r_[np.ones(27), np.zeros(3)], np.r_[np.linspace(-2, 2, 27), np.ones(3)]])
    with torch.no_grad():
        ref = policy(torch.as_tensor(x, dtype=torch.float32))
    np.testing.assert_allclose(got, ref.numpy().ravel(), atol=1e-5)
    assert np.abs(ref.numpy()[0] - ref.numpy()[1]).max() > 1e-3  # the two inputs differ


def test_runtime_refuses_bad_models(exported, tmp_path):
    from anthro_stack.runtime import OnnxPolicy, PolicyLoadError

    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "policy.onnx").write_bytes(b"\x00garbage")
    with pytest.raises(PolicyLoadError, match="corrupt"):
        OnnxPolicy(corrupt)
    with pytest.raises(PolicyLoadError, match=r"no policy\.onnx"):
        OnnxPolicy(tmp_path)

    import onnx

    model = onnx.load(str(exported / "policy.onnx"))
    for key, value, match in (("layout_version", "0", r"layout v0"), ("task", "push", None)):
        m = onnx.ModelProto()
        m.CopyFrom(model)
        for p in m.metadata_props:
            if p.key == key:
                p.value = value
        d = tmp_path / f"bad_{key}"
        d.mkdir()
        onnx.save(m, str(d / "policy.onnx"))
        if match:
            with pytest.raises(PolicyLoadError, match=match):
                OnnxPolicy(d)
    m = onnx.ModelProto()
    m.CopyFrom(model)
    keep = [p for p in m.metadata_props if p.key != "rates"]
    del m.metadata_props[:]
    m.metadata_props.extend(keep)
    d = tmp_path / "no_rates"
    d.mkdir()
    onnx.save(m, str(d / "policy.onnx"))
    with pytest.raises(PolicyLoadError, match="metadata lacks rates"):
        OnnxPolicy(d)
    p = OnnxPolicy(exported)
    with pytest.raises(ValueError, match="shape"):
        p.act(np.ones(26), np.zeros(3))


def test_wrong_input_size_is_refused(tmp_path):
    from anthro_stack.runtime import OnnxPolicy, PolicyLoadError

    folder = make_policy_folder(tmp_path / "pp", task="push")
    meta = json.loads((folder / "policy.json").read_text())
    meta["task"] = "pick_and_place"  # claims 31 inputs, graph has 30
    meta["layout"] = layout_dict("pick_and_place")
    (folder / "policy.json").write_text(json.dumps(meta))
    export_policy(folder, ("onnx",), n_parity=100)
    with pytest.raises(PolicyLoadError, match="input shape"):
        OnnxPolicy(folder)


def test_corrupt_weights_are_refused(tmp_path):
    folder = make_policy_folder(tmp_path / "w")
    (folder / "policy.safetensors").write_bytes(b"junk")
    with pytest.raises(ExportError, match="corrupt"):
        export_policy(folder)


@pytest.mark.parametrize("task", ["push", "pick_and_place"])
def test_observation_hand_state_equals_pybullet_link_state(task):
    """The env and the runtime compute the hand's state by kinematics from the joint state;
    for the same joint state, PyBullet's own ``ee`` link (in a scene that keeps it as a link)
    has the same pose and velocity."""
    import gymnasium as gym

    from anthro_stack.envs import ENV_IDS
    from anthro_stack.envs.layout import observation_fields, slices
    from anthro_stack.sim import Scene, SceneConfig

    sl = slices(observation_fields(task))
    env = gym.make(ENV_IDS[task])
    env.reset(seed=4)
    scene = env.unwrapped.scene
    with Scene(SceneConfig(merge_fixed_links=False)) as reference:
        for a in np.random.default_rng(0).uniform(-0.5, 0.5, (8, 4)).astype(np.float32):
            obs, *_ = env.step(a)
            q, qd = scene.joint_states()
            reference.reset_joints(q, qd)
            pos, quat, lin, ang = reference.link_state("ee")
            o = obs["observation"]
            np.testing.assert_allclose(o[sl["ee_position"]], pos, atol=1e-7)
            np.testing.assert_allclose(o[sl["ee_euler"]], reference.euler(quat), atol=1e-6)
            np.testing.assert_allclose(o[sl["ee_linear_velocity"]], lin, atol=1e-6)
            np.testing.assert_allclose(o[sl["ee_angular_velocity"]], ang, atol=1e-6)
    env.close()


@pytest.mark.parametrize("kind", ["residual", "ibrl"])
def test_fine_tuned_policies_export_with_parity(tmp_path: Path, kind: str):
    """Both fine-tuned kinds become one graph (the IBRL choice included) that onnxruntime and
    TorchScript run like the eager module, and that the runtime loads without torch."""
    from anthro_stack.rl.policy import build_policy_module

    folder = make_policy_folder(tmp_path / "push")
    meta = json.loads((folder / "policy.json").read_text())
    meta.pop("format"), meta.pop("versions")
    extra = {"residual_bound": 0.2} if kind == "residual" else {"critics": 2, "layer_norm": True}
    meta["network"] = {**meta["network"], "kind": kind, **extra}
    torch.manual_seed(1)
    module = build_policy_module(meta["network"])
    with torch.no_grad():  # non-trivial residual / RL actor
        for w in module.parameters():
            w.add_(0.05 * torch.randn_like(w))
    rng = np.random.default_rng(0)
    n = meta["network"]["input_size"]
    save_policy(folder, module, rng.normal(size=n - 3), rng.uniform(0.5, 2, n - 3),
                rng.normal(size=3), rng.uniform(0.5, 2, 3), meta)  # fmt: skip
    diffs = export_policy(folder)
    assert diffs["onnx"] <= 1e-5 and diffs["torchscript"] <= 1e-5
    policy, _ = load_policy(folder)
    assert type(policy.actor).__name__ == {"residual": "ResidualPolicy", "ibrl": "IBRLPolicy"}[kind]


def test_runtime_refuses_a_policy_json_that_disagrees_with_the_onnx_metadata(exported, tmp_path):
    """One source of truth: deploy must not run a folder whose policy.json says layout v99
    while the ONNX file says otherwise."""
    import shutil

    from anthro_stack.runtime import OnnxPolicy, PolicyLoadError

    d = tmp_path / "mixed"
    shutil.copytree(exported, d)
    OnnxPolicy(d)  # the exported folder itself is consistent
    meta = json.loads((d / "policy.json").read_text())
    meta["layout_version"] = 99
    (d / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyLoadError, match="disagree on layout_version"):
        OnnxPolicy(d)


POLICIES = Path(__file__).parents[2] / "policies"
SHIPPED = sorted(POLICIES.rglob("policy.json"))


@pytest.mark.parametrize(
    "meta_path",
    SHIPPED,
    ids=[p.parent.relative_to(POLICIES).as_posix() for p in SHIPPED],
)
def test_shipped_policies_name_their_run_without_a_machine_path(meta_path: Path):
    """``training.run`` is the run folder's name alone, in policy.json, the ONNX metadata
    (the runtime loads the folder: the two agree) and the model card."""
    from anthro_stack.runtime import OnnxPolicy

    run = json.loads(meta_path.read_text())["training"]["run"]
    assert run == Path(run).name, run
    card = (meta_path.parent / "MODEL_CARD.md").read_text()
    assert f"- training run: `{run}`," in card
    OnnxPolicy(meta_path.parent)


def test_a_policy_for_another_robot_is_refused_in_one_line(tmp_path):
    import shutil

    from anthro_stack.paths import data_dir
    from anthro_stack.robot import load_robot
    from anthro_stack.runtime import OnnxPolicy, PolicyLoadError

    folder = tmp_path / "push"
    shutil.copytree(data_dir("policies") / "push", folder)
    OnnxPolicy(folder)  # the shipped policy records the shipped arm
    meta = json.loads((folder / "policy.json").read_text())
    with pytest.raises(PolicyLoadError, match="trained for robot 'anthro_arm'") as err:
        OnnxPolicy(folder, load_robot("panda"))  # the arm's policy on the Panda
    assert "\n" not in str(err.value) and "drives 'panda'" in str(err.value)
    meta["robot"] = {"name": "panda", "joints_sha256": "193f82e703d9"}
    (folder / "policy.json").write_text(json.dumps(meta))
    export_policy(folder, ("onnx",))
    # the name of a robot here with another joint table (an edited URDF) is refused too
    with pytest.raises(PolicyLoadError, match="trained for robot 'panda'") as err:
        OnnxPolicy(folder)
    assert "\n" not in str(err.value) and "drives 'panda'" in str(err.value)
    meta["robot"] = {"name": "ur5", "joints_sha256": "193f82e703d9"}
    (folder / "policy.json").write_text(json.dumps(meta))
    export_policy(folder, ("onnx",))
    with pytest.raises(PolicyLoadError, match="no robot 'ur5'") as err:
        OnnxPolicy(folder)  # a robot this installation does not have
    assert "\n" not in str(err.value)

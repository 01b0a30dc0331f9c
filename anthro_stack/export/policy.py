"""A trained actor as a self-contained policy: normalizer folded in, metadata beside it.

Files in a policy folder (``policies/push/``):

- ``policy.safetensors`` - actor weights and the observation/goal normalizer statistics
  (safetensors: no pickle, nothing executes on load);
- ``policy.json`` - the metadata: observation layout (names, slices, units, frames), action
  semantics and scale, clip limits, rates, training config and its SHA-256, versions;
- ``policy.onnx`` and ``policy.pt`` (TorchScript) after :func:`export_policy`; the ONNX file
  repeats the metadata in ``metadata_props``;
- ``MODEL_CARD.md``.

The exported graph takes the policy input ``concat(observation, desired_goal)`` (float32,
shape (batch, n)) and returns the action in [-1, 1] (shape (batch, 4)): the normalizer is
folded into the graph, so a robot integrator feeds raw SI values.
"""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.torch import load_file, save_file
from torch import nn

from anthro_stack.fileio import atomic_path, write_bytes_atomic
from anthro_stack.rl.policy import build_policy_module

METADATA_FILE = "policy.json"
WEIGHTS_FILE = "policy.safetensors"
FORMAT = "anthro_stack.policy/1"


class ExportError(RuntimeError):
    """Export failed (checker, parity) or a policy folder is malformed."""


class NormalizedPolicy(nn.Module):
    """x (raw policy input) -> clip -> standardize -> clip -> actor -> action.

    ``actor`` is any module from normalized input to action: the DDPG actor, or a fine-tuned
    policy (:class:`~anthro_stack.rl.networks.ResidualPolicy`,
    :class:`~anthro_stack.rl.networks.IBRLPolicy`)."""

    def __init__(
        self, actor: nn.Module, mean: np.ndarray, std: np.ndarray, clip_obs: float, clip_norm: float
    ) -> None:
        super().__init__()
        self.actor = actor
        self.mean: torch.Tensor
        self.std: torch.Tensor
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))
        self.clip_obs = float(clip_obs)
        self.clip_norm = float(clip_norm)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = torch.clamp(x, -self.clip_obs, self.clip_obs)
        z = torch.clamp((x - self.mean) / self.std, -self.clip_norm, self.clip_norm)
        return self.actor(z)


def versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in (
        "anthro_stack",
        "torch",
        "numpy",
        "onnx",
        "onnxruntime",
        "pybullet",
        "pin",
        "placo",
        "ruckig",
    ):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def save_policy(
    folder: Path,
    actor: nn.Module,
    o_mean: np.ndarray,
    o_std: np.ndarray,
    g_mean: np.ndarray,
    g_std: np.ndarray,
    metadata: dict[str, Any],
) -> None:
    """Write ``policy.safetensors`` and ``policy.json`` into ``folder`` (atomically each)."""
    folder.mkdir(parents=True, exist_ok=True)
    tensors = {f"actor.{k}": v.detach().clone().contiguous() for k, v in actor.state_dict().items()}
    tensors["norm.mean"] = torch.as_tensor(np.concatenate([o_mean, g_mean]), dtype=torch.float32)
    tensors["norm.std"] = torch.as_tensor(np.concatenate([o_std, g_std]), dtype=torch.float32)
    with atomic_path(folder / WEIGHTS_FILE) as tmp:
        save_file(tensors, str(tmp))
    meta = {"format": FORMAT, **metadata, "versions": versions()}
    write_bytes_atomic(folder / METADATA_FILE, json.dumps(meta, indent=2).encode())


def read_metadata(folder: Path) -> dict[str, Any]:
    path = Path(folder) / METADATA_FILE
    if not path.is_file():
        raise ExportError(f"{folder} is not a policy folder: no {METADATA_FILE}")
    try:
        meta = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ExportError(f"{path} is corrupt: {exc}") from exc
    if meta.get("format") != FORMAT:
        raise ExportError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
    return meta


def load_policy(folder: Path) -> tuple[NormalizedPolicy, dict[str, Any]]:
    """The eager torch policy and its metadata from a policy folder."""
    meta = read_metadata(folder)
    try:
        tensors = load_file(str(Path(folder) / WEIGHTS_FILE))
    except Exception as exc:  # safetensors raises several types on damaged files
        raise ExportError(f"{folder / WEIGHTS_FILE} is corrupt or missing: {exc}") from exc
    net = meta["network"]
    try:
        actor = build_policy_module(net)
    except ValueError as exc:
        raise ExportError(f"{folder / METADATA_FILE}: {exc}") from exc
    actor.load_state_dict(
        {k[len("actor.") :]: v for k, v in tensors.items() if k.startswith("actor.")}
    )
    policy = NormalizedPolicy(
        actor,
        tensors["norm.mean"].numpy(),
        tensors["norm.std"].numpy(),
        net["clip_obs"],
        net["clip_norm"],
    )
    policy.eval()
    return policy, meta


def sample_inputs(policy: NormalizedPolicy, n: int, seed: int = 0) -> np.ndarray:
    """Inputs drawn from the normalizer's statistics (mean +- 2 std, Gaussian)."""
    rng = np.random.default_rng(seed)
    mean, std = policy.mean.numpy(), policy.std.numpy()
    return (mean + std * rng.standard_normal((n, mean.size))).astype(np.float32)


def export_policy(
    folder: Path,
    formats: tuple[str, ...] = ("onnx", "torchscript"),
    tolerance: float = 1e-5,
    n_parity: int = 10_000,
) -> dict[str, float]:
    """Write ``policy.onnx`` / ``policy.pt``, check them; returns max |diff| per format.

    ONNX goes through torch's TorchScript-based exporter (``dynamo=False``): the graph is a
    plain MLP, and this exporter needs no ``onnxscript``. ``onnx.checker`` runs on the file;
    onnxruntime and TorchScript must match the eager policy within ``tolerance`` on
    ``n_parity`` inputs, or the export fails and nothing is left behind.
    """
    folder = Path(folder)
    policy, meta = load_policy(folder)
    n_in = meta["network"]["input_size"]
    x = sample_inputs(policy, n_parity)
    with torch.no_grad():
        ref = policy(torch.as_tensor(x)).numpy()
    diffs: dict[str, float] = {}
    unknown = set(formats) - {"onnx", "torchscript"}
    if unknown:
        raise ExportError(f"unknown format(s) {sorted(unknown)}; valid: onnx, torchscript")
    if "torchscript" in formats:
        # traced, not scripted: every policy kind is a fixed graph (no data-dependent
        # control flow; IBRL's choice is a torch.where), and parity is checked below
        scripted = torch.jit.trace(policy, (torch.as_tensor(x[:2]),))
        with atomic_path(folder / "policy.pt") as tmp:  # renamed only if parity holds
            torch.jit.save(scripted, str(tmp))
            loaded: torch.jit.ScriptModule = torch.jit.load(str(tmp))
            with torch.no_grad():
                out = loaded(torch.as_tensor(x)).numpy()
            diffs["torchscript"] = float(np.abs(out - ref).max())
            if diffs["torchscript"] > tolerance:
                raise ExportError(f"TorchScript parity {diffs['torchscript']:.2e} > {tolerance}")
    if "onnx" in formats:
        import onnx
        import onnxruntime as ort

        with atomic_path(folder / "policy.onnx") as tmp:
            torch.onnx.export(
                policy,
                (torch.zeros(1, n_in),),
                str(tmp),
                dynamo=False,
                input_names=["policy_input"],
                output_names=["action"],
                dynamic_axes={"policy_input": {0: "batch"}, "action": {0: "batch"}},
                opset_version=17,
            )
            model = onnx.load(str(tmp))
            for k, v in meta.items():
                entry = model.metadata_props.add()
                entry.key, entry.value = k, (v if isinstance(v, str) else json.dumps(v))
            onnx.checker.check_model(model)
            onnx.save(model, str(tmp))
            sess = ort.InferenceSession(str(tmp), providers=["CPUExecutionProvider"])
            diffs["onnx"] = float(np.abs(sess.run(["action"], {"policy_input": x})[0] - ref).max())
            if diffs["onnx"] > tolerance:
                raise ExportError(f"ONNX parity {diffs['onnx']:.2e} > {tolerance}")
    return diffs

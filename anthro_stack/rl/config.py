"""Training configuration: one frozen dataclass per component, loaded from a TOML preset."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from anthro_stack.config import (
    DEFAULT_CLIP_LIMIT,
    ClipSchedule,
    ConfigError,
    check_ranges,
    load_dataclass,
    ranged,
)
from anthro_stack.paths import controller_config_path
from anthro_stack.robot import DEFAULT_ROBOT, robot_file

#: where a run's episodes run (:attr:`LoopConfig.collector`)
COLLECTORS = ("serial", "process", "ray")
#: how a run's actions reach the motors (:attr:`TrainConfig.action_path`)
ACTION_PATHS = ("command_layer", "raw")


@dataclass(frozen=True)
class DDPGConfig:
    """Actor-critic settings.

    Attributes:
        hidden: width of each hidden layer (ReLU) of actor and critic.
        layers: number of hidden layers.
        lr_actor, lr_critic: Adam learning rates.
        gamma: discount; 0 means ``1 - 1/T`` (the reference implementations' choice).
        polyak: target-network averaging, target <- polyak * target + (1 - polyak) * main,
            applied after each update (HER reference: 0.95).
        action_l2: weight of the squared-action penalty in the actor loss of the RL updates
            (every method; not in cloning or the BC-only epochs).
        action_rate: weight of the temporal smoothness term in every actor loss (cloning,
            BC-only and RL updates): ``mean |pi(o_{t+1}, g) - pi(o_t, g)|^2`` over the batch's
            transitions, the temporal term of CAPS (Mysore et al. 2021), so the action a
            policy takes changes little from one step to the next where the state does. The
            commanded jerk follows the step-to-step change of the hand target (0: off).
        batch_size: transitions per gradient step.
        clip_obs: observations are clipped to +-this before normalization.
        clip_norm: normalized inputs are clipped to +-this (reference: 5).
        precision: numerics of the gradient steps: ``"fp32"``; ``"bf16"`` - matrix products
            under ``torch.autocast("cpu", bfloat16)``, losses and weights in fp32; ``"auto"``
            - bf16 where the CPU has bf16 matrix units (AMX-BF16 or AVX512-BF16), else fp32.
            Acting and evaluation always run in fp32. The resolved choice and the CPU flags
            are recorded in the run's ``config.json``.
    """

    hidden: int = ranged(256, 8, 4096)
    layers: int = ranged(3, 1, 8)
    lr_actor: float = ranged(1e-3, 0.0, 1.0, lo_open=True)
    lr_critic: float = ranged(1e-3, 0.0, 1.0, lo_open=True)
    gamma: float = ranged(0.0, 0.0, 0.9999)
    polyak: float = ranged(0.95, 0.0, 1.0)
    action_l2: float = ranged(1.0, 0.0, 100.0)
    action_rate: float = ranged(0.0, 0.0, 1000.0)
    batch_size: int = ranged(256, 1, 65536)
    clip_obs: float = 200.0
    clip_norm: float = 5.0
    precision: str = "fp32"

    def __post_init__(self) -> None:
        if self.precision not in ("fp32", "bf16", "auto"):
            raise ConfigError(f"ddpg.precision={self.precision!r}; valid: fp32, bf16, auto")
        check_ranges(self, "ddpg")


@dataclass(frozen=True)
class ExplorationConfig:
    """Behaviour policy during collection (evaluation is deterministic).

    Attributes:
        noise_std: std of Gaussian noise added to the actor's action [action units].
        random_prob: probability of a uniformly random action instead.
    """

    noise_std: float = ranged(0.2, 0.0, 2.0)
    random_prob: float = ranged(0.3, 0.0, 1.0)

    def __post_init__(self) -> None:
        check_ranges(self, "exploration")


@dataclass(frozen=True)
class HERConfig:
    """Hindsight relabelling, ``future`` strategy (paper eq. 7).

    Attributes:
        k: relabelled-to-original ratio; a sampled transition is relabelled with probability
            ``1 - 1/(1 + k)`` (k = 4 -> 0.8).
        buffer_episodes: replay capacity in episodes (oldest overwritten).
    """

    k: int = ranged(4, 0, 64)
    buffer_episodes: int = ranged(7000, 1, 10_000_000)

    def __post_init__(self) -> None:
        check_ranges(self, "her")

    @property
    def relabel_probability(self) -> float:
        return 1.0 - 1.0 / (1.0 + self.k)


@dataclass(frozen=True)
class BCConfig:
    """Mode "bc" of the demonstrations (Nair et al.): a separate demonstration buffer, a
    behaviour-cloning loss on it, optional pre-training and a late start of the RL term.

    Attributes:
        bc_weight: weight of the BC loss relative to the Q loss.
        demo_batch_size: demo transitions added to each batch.
        q_filter: the Q-filter: BC only where the critic rates the demo action above the
            actor's.
        relabel: HER-relabel the demonstration batches too; False keeps the expert's own
            goals, the only goals its actions were chosen for.
        q_normalize: divide the actor's Q term by the batch's mean |Q| (TD3+BC, Fujimoto and
            Gu 2021) so that ``bc_weight`` is a scale-free balance between following the critic
            and staying near the demonstrations.
        rl_start_epoch: before this epoch the actor learns from the BC loss only (the critic
            learns from the start), so a pre-trained actor is first evaluated by a critic that
            has seen its own episodes.
        rl_lr_actor: the actor's Adam learning rate from ``rl_start_epoch`` on (0: keep
            ``ddpg.lr_actor``), so the RL term can move a pre-trained actor slowly while the
            pre-training itself runs at the full rate.
        pretrain_bc_steps: plain behaviour-cloning steps of the actor on the demonstrations
            (their own goals, batches of ``ddpg.batch_size``) before epoch 0.
        pretrain_critic_steps: critic-only steps after that (policy evaluation of the
            pre-trained actor on HER-relabelled demonstration batches, target networks
            updated as in training), so the actor's first updates follow a fitted critic.
    """

    bc_weight: float = ranged(1.0, 0.0, 1000.0)
    demo_batch_size: int = ranged(128, 1, 65536)
    q_filter: bool = True
    relabel: bool = True
    q_normalize: bool = False
    rl_start_epoch: int = ranged(0, 0, 100_000)
    rl_lr_actor: float = ranged(0.0, 0.0, 1.0)
    pretrain_bc_steps: int = ranged(0, 0, 10_000_000)
    pretrain_critic_steps: int = ranged(0, 0, 10_000_000)

    def __post_init__(self) -> None:
        check_ranges(self, "demo.bc")


@dataclass(frozen=True)
class DemoConfig:
    """Use of the expert dataset.

    Attributes:
        mode: ``"none"``; ``"init"`` - the paper's Expert Data Initialization: the episodes are
            put into the replay buffer before training; ``"bc"`` - a demonstration buffer and a
            behaviour-cloning loss, set in ``bc`` (:class:`BCConfig`).
        episodes: how many expert episodes to use (0: all).
        recorded_clip_limit: clip limit the expert data were recorded with [m per step];
            demo actions are rescaled to the run's clip limit at epoch 0 (``a * recorded /
            limit``, clipped to [-1, 1]), so they keep their meaning in metres.
        recorded_profile: the perturbation profile the expert data were recorded under (a
            name in ``controllers/randomization``; ``anthro-stack collect-expert --randomize``):
            which dataset the run loads.
        bc: the settings of mode "bc" (a preset's ``[demo.bc]`` table).
    """

    mode: str = "none"
    episodes: int = ranged(0, 0, 10_000_000)
    recorded_clip_limit: float = DEFAULT_CLIP_LIMIT
    recorded_profile: str = "nominal"
    bc: BCConfig = field(default_factory=BCConfig)

    def __post_init__(self) -> None:
        if self.mode not in ("none", "init", "bc"):
            raise ConfigError(f"demo.mode={self.mode!r}; valid: none, init, bc")
        check_ranges(self, "demo")
        if self.mode != "bc" and self.bc != BCConfig():
            raise ConfigError('the [demo.bc] settings need demo.mode = "bc"')


#: the fields that moved from [demo] into [demo.bc] (stored configs of older runs)
_BC_KEYS = tuple(f.name for f in dataclasses.fields(BCConfig))


def migrate_config(table: dict[str, Any]) -> dict[str, Any]:
    """A stored training config (a checkpoint's, a policy's metadata) in today's layout: the
    mode-"bc" settings that older runs kept flat in ``demo`` move into ``demo.bc``; a config
    without ``robot`` trained the anthro_arm, whose controller file was named after it."""
    if "robot" not in table:
        controller = table.get("controller", "controller")
        named = "controller" if controller == DEFAULT_ROBOT else controller
        table = {**table, "robot": DEFAULT_ROBOT, "controller": named}
    demo = dict(table.get("demo", {}))
    moved = {k: demo.pop(k) for k in _BC_KEYS if k in demo}
    if moved:
        demo["bc"] = {**demo.get("bc", {}), **moved}
        table = {**table, "demo": demo}
    return table


@dataclass(frozen=True)
class RandomizationConfig:
    """Training under a perturbation profile (:mod:`anthro_stack.randomization`).

    Attributes:
        profile: a profile name in ``controllers/randomization`` or a TOML path; every
            training and evaluation episode of the run draws its perturbation from it (so the
            run's eval success is success under the profile). "nominal": none.
    """

    profile: str = "nominal"

    def __post_init__(self) -> None:
        if not self.profile:
            raise ConfigError('randomization.profile must name a profile, e.g. "realistic"')


@dataclass(frozen=True)
class FinetuneConfig:
    """RL fine-tuning that keeps the behaviour-cloned actor (:mod:`anthro_stack.rl.finetune`).

    Attributes:
        method: ``"none"`` - plain DDPG (the paper's and the earlier presets); ``"ibrl"`` - the
            cloned actor stays a frozen proposal, acting and the TD target take whichever of
            its action and the RL actor's the critics rate higher; ``"residual"`` - a bounded,
            zero-initialised residual on the frozen cloned actor; ``"awr"`` - the actor
            regresses onto buffer actions weighted by their advantage. All switch on at
            ``demo.bc.rl_start_epoch`` (the actor is cloned until then).
        critics: size of the critic ensemble; the TD target takes the minimum (TD3: 2).
        layer_norm: LayerNorm after every hidden layer of the critics.
        target_noise: std of the Gaussian noise on the target action [action units] (TD3).
        target_noise_clip: that noise is clipped to +-this [action units].
        policy_delay: the actor steps once every this many critic steps (TD3: 2).
        residual_bound: the residual's bound [action units] (method "residual").
        awr_temperature: advantages are divided by this times their batch standard deviation
            before the exponential (method "awr"; smaller: greedier).
        awr_max_weight: exponential weights are capped here before normalization ("awr").
        tau, n_step and mc_lower_bound set the critic's targets for every method, plain DDPG
        (``"none"``) included:

        tau: 0 - target networks follow ``ddpg.polyak`` once per update (every
            ``loop.gradient_steps`` steps, the HER reference); > 0 - after every gradient step,
            target <- (1 - tau) target + tau main (TD3: 0.005), so values propagate per step.
        n_step: TD targets over this many steps of (HER-relabelled) rewards (IBRL: 3).
        mc_lower_bound: the TD target is raised to at least the discounted return that the
            stored episode got under the batch's goal, where that episode ends at the goal
            (Cal-QL's calibration, Nakamoto et al. 2023), so the critic cannot rate a state far
            below what the data already achieved from it.
    """

    method: str = "none"
    critics: int = ranged(2, 1, 64)
    layer_norm: bool = True
    target_noise: float = ranged(0.2, 0.0, 2.0)
    target_noise_clip: float = ranged(0.5, 0.0, 2.0)
    policy_delay: int = ranged(2, 1, 100)
    residual_bound: float = ranged(0.2, 0.0, 2.0, lo_open=True)
    awr_temperature: float = ranged(1.0, 0.0, 100.0, lo_open=True)
    awr_max_weight: float = ranged(20.0, 1.0, 1e6)
    tau: float = ranged(0.0, 0.0, 1.0)
    n_step: int = ranged(1, 1, 50)
    mc_lower_bound: bool = False

    def __post_init__(self) -> None:
        if self.method not in ("none", "ibrl", "residual", "awr"):
            raise ConfigError(f"finetune.method={self.method!r}; valid: none, ibrl, residual, awr")
        check_ranges(self, "finetune")


@dataclass(frozen=True)
class LoopConfig:
    """The training loop (paper 5.2).

    Attributes:
        epochs: training epochs (0: pre-training only, when the demo config has any).
        episodes_per_epoch: collected episodes per epoch (paper: 100).
        episodes_per_update: an update after every this many episodes (paper: 2).
        gradient_steps: gradient steps per update (HER reference: 40).
        eval_episodes: deterministic evaluation episodes after each epoch (paper: 50).
        eval_seed: first reset seed of the evaluation episodes (the same every epoch).
        threads: torch threads (1: one core per run; run seeds side by side).
        collector: ``"serial"`` - episodes run in this process between updates; ``"process"``
            - a second process runs the next update's episodes (and half of the evaluation)
            while this one updates: the second core works, at one update of policy lag;
            ``"ray"`` - each cycle's episodes run on ``rollout_workers`` Ray actors with the
            current actor, then the update (the serial run's episodes, wherever they run).
        rollout_workers: HER's parallel workers (baselines' MPI ranks): every cycle collects
            ``episodes_per_update`` episodes per rollout worker, and every gradient step
            averages as many mini-batches (one batch of ``ddpg.batch_size`` x this); an epoch
            holds ``episodes_per_epoch`` x this episodes. The same arithmetic runs on any
            collector; ``"ray"`` gives each rollout worker an actor (one logical CPU).
        ray_address: the Ray cluster of the ``"ray"`` collector (``ray start --head``'s
            address, or ``"auto"``); empty: a private local instance with one logical CPU per
            rollout worker.
        worker_timeout: the longest wait for the worker's episodes before the run fails [s].
        workers: the ``"process"`` collector's worker processes: each runs its contiguous
            share of a batch, so the episodes, their order and the run are the same for any
            count (an episode is a function of its job and the actor); 2 keeps both cores
            stepping while this one updates.
    """

    epochs: int = ranged(20, 0, 100_000)
    episodes_per_epoch: int = ranged(100, 1, 100_000)
    episodes_per_update: int = ranged(2, 1, 100_000)
    gradient_steps: int = ranged(40, 0, 100_000)
    eval_episodes: int = ranged(50, 0, 100_000)
    eval_seed: int = 1_000_000
    threads: int = ranged(1, 1, 64)
    collector: str = "serial"
    worker_timeout: float = ranged(600.0, 1.0, 86_400.0)
    workers: int = ranged(1, 1, 64)
    rollout_workers: int = ranged(1, 1, 1024)
    ray_address: str = ""

    def __post_init__(self) -> None:
        if self.collector not in COLLECTORS:
            raise ConfigError(f"loop.collector={self.collector!r}; valid: {', '.join(COLLECTORS)}")
        check_ranges(self, "loop")
        if self.ray_address and self.collector != "ray":
            raise ConfigError(
                f"loop.ray_address={self.ray_address!r} with loop.collector="
                f'{self.collector!r}; valid: collector "ray" (or no address)'
            )
        if self.episodes_per_epoch % self.episodes_per_update:
            raise ConfigError("loop.episodes_per_epoch must be a multiple of episodes_per_update")


@dataclass(frozen=True)
class TrainConfig:
    """A whole training run (what a preset TOML holds).

    Attributes:
        task: ``"push"`` or ``"pick_and_place"``.
        command_state: observe the command layer's state too (the layout's ``COMMAND_STATE``
            fields; needs an expert dataset collected with ``--command-state``).
        schedule: Action Clip Scaling: clip limit [m per step] per epoch.
        randomization: the perturbation profile the run trains and evaluates under.
        controller: the controller TOML the run's episodes (training and evaluation) use, a
            name in ``controllers/`` (e.g. ``"experiments/no_clearance"`` for an ablation;
            evaluate such a policy afterwards with ``anthro-stack eval``, which runs the
            shipped controller).
        robot: the robot the run trains (a name in ``controllers/robots``).
        action_path: ``"command_layer"`` (every action through the motor-safe command layer,
            as deployed) or ``"raw"``: the paper's path, the IK solution straight to the
            position motors every tick (an experiment on the action path; a policy trained
            raw is not packaged, since deployment runs the command layer).
    """

    task: str = "push"
    command_state: bool = False
    controller: str = "controller"
    robot: str = DEFAULT_ROBOT
    action_path: str = "command_layer"
    ddpg: DDPGConfig = field(default_factory=DDPGConfig)
    exploration: ExplorationConfig = field(default_factory=ExplorationConfig)
    her: HERConfig = field(default_factory=HERConfig)
    demo: DemoConfig = field(default_factory=DemoConfig)
    loop: LoopConfig = field(default_factory=LoopConfig)
    schedule: ClipSchedule = field(default_factory=ClipSchedule)
    finetune: FinetuneConfig = field(default_factory=FinetuneConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)

    def __post_init__(self) -> None:
        if self.task not in ("push", "pick_and_place"):
            raise ConfigError(f"task={self.task!r}; valid: push, pick_and_place")
        try:
            controller_config_path(self.controller)
        except FileNotFoundError as exc:
            raise ConfigError(f"controller={self.controller!r}: {exc}") from None
        robot_file(self.robot)  # (a one-line error naming the robots)
        if self.action_path not in ACTION_PATHS:
            raise ConfigError(f"action_path={self.action_path!r}; valid: {', '.join(ACTION_PATHS)}")
        if self.finetune.method != "none" and self.demo.mode != "bc":
            raise ConfigError(
                f"finetune.method={self.finetune.method!r} fine-tunes a cloned actor and needs "
                'demo.mode = "bc"'
            )
        if self.finetune.method != "none" and self.schedule.mode == "clip":
            raise ConfigError(
                f'finetune.method={self.finetune.method!r} with schedule.mode = "clip"; '
                'valid: schedule.mode = "scale" (only the plain actor is bounded by the limit)'
            )

    def env_kwargs(self) -> dict[str, Any]:
        """The keyword arguments of the run's env (``gym.make(ENV_IDS[task], **these)``): its
        observation option, perturbation profile and action path, for training, evaluation and
        analysis alike."""
        kwargs: dict[str, Any] = {
            "command_state": self.command_state,
            "randomization": self.randomization.profile,
            "raw": self.action_path == "raw",
        }
        if self.controller != "controller":
            kwargs["config_path"] = str(controller_config_path(self.controller))
        if self.robot != DEFAULT_ROBOT:
            kwargs["robot"] = self.robot
        return kwargs

    def to_dict(self) -> dict[str, object]:
        return asdict(self)

    def digest(self) -> str:
        """SHA-256 of the canonical JSON of the config (goes into exported policies)."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()


def discount(cfg: DDPGConfig, horizon: int) -> float:
    """The run's discount: ``ddpg.gamma``, or ``1 - 1/horizon`` when it is 0 (the reference
    implementations' choice; ``horizon`` = the env's episode length in steps)."""
    if horizon < 1:
        raise ValueError(f"horizon must be >= 1 step, got {horizon}")
    return cfg.gamma if cfg.gamma > 0 else 1.0 - 1.0 / horizon


def load_train_config(path: Path) -> TrainConfig:
    return load_dataclass(TrainConfig, path)

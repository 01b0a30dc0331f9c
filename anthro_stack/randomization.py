"""Perturbation profiles: what differs between the training simulator and a real arm, as data.

A profile (``controllers/randomization/<name>.toml``) gives each factor a distribution; every
episode draws one concrete :class:`Perturbation` from the episode's seed, so an episode under a
profile is as reproducible as a nominal one. The factors, their units, valid ranges, nominal
values and the magnitudes ``anthro-stack robustness`` sweeps are declared once, on the fields
of :class:`Perturbation`; the file format::

    name = "realistic"
    [encoder]
    position_noise_std = 0.001               # a fixed value
    [object]
    delay = { low = 0.03, high = 0.06 }      # uniform per episode
    [dynamics]
    cube_mass = { mean = 0.1, std = 0.02 }   # normal per episode, clipped to the valid range
    [motor]
    model = "mit_pd"                         # or a choice: { choice = ["position", "mit_pd"] }

The file is read by the one TOML loader (:func:`~anthro_stack.tomlio.from_dict`) into a
dataclass made from the factors' declarations (a table per section, a fixed value or a
:class:`Uniform`, :class:`Normal` or :class:`Choice` per factor), so an unknown section or
factor gets the loader's one-line error; the factors' ranges are checked after.

Where each factor acts (nothing is special-cased for evaluation; training, ``eval`` and
``deploy`` go through the same code):

- ``encoder.*``: every joint state the target returns (the guard's feedback and the
  observation alike) - :class:`anthro_stack.targets.pybullet.PyBulletTarget`.
- ``object.*``: the cube estimate in the observation (a camera at ``rate`` frames per second,
  each ``delay`` late) - :class:`anthro_stack.envs.object_sensor.ObjectSensor`. Reward and
  success stay on the true cube pose.
- ``command.*``, ``motor.*``, ``dynamics.joint_*``: how the target turns written commands into
  motion (late commands, a jittering tick, an MIT PD motor instead of PyBullet's position
  motor, joint friction and damping).
- ``dynamics.*`` (links, cube, table): the scene built for the episode.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from anthro_stack.sim.scene_config import SceneConfig
from anthro_stack.tomlio import ConfigError, from_dict, load_toml

#: the motor models a profile can choose (see :mod:`anthro_stack.targets.pybullet`)
MOTOR_MODELS = ("position", "mit_pd")
_NOMINAL_SCENE = SceneConfig()


def _factor(
    default: Any,
    unit: str,
    valid: tuple[float, float] | tuple[str, ...],
    sweep: tuple[Any, ...],
    doc: str,
    mit_only: bool = False,
) -> Any:
    """A factor: its nominal value, unit, valid range (or choices), sweep magnitudes, meaning;
    ``mit_only``: it acts only under ``motor.model = "mit_pd"``."""
    meta = {"unit": unit, "valid": valid, "sweep": sweep, "doc": doc, "mit_only": mit_only}
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class Perturbation:
    """One episode's concrete perturbation; the defaults are the nominal simulator.

    Field ``<section>_<key>`` is the profile's ``[section] key``. See each field's ``doc``
    metadata (``anthro-stack robustness`` prints them) for its meaning.
    """

    encoder_position_noise_std: float = _factor(
        0.0, "rad", (0.0, 0.05), (0.001, 0.003, 0.01, 0.03),
        "Gaussian noise of every motor's encoder (at the motor shaft: a joint sees it divided "
        "by its transmission, the robot file's motor map; the anthro hand's 50 rad/m makes "
        "1 mrad 20 um)",
    )  # fmt: skip
    encoder_velocity_noise_std: float = _factor(
        0.0, "rad/s", (0.0, 1.0), (0.01, 0.03, 0.1, 0.3),
        "Gaussian noise on every motor's velocity (at the motor shaft, as position_noise_std)",
    )  # fmt: skip
    encoder_quantization: float = _factor(
        0.0, "x CAN resolution", (0.0, 100.0), (1.0, 4.0, 16.0, 64.0),
        "joint states rounded to this multiple of the MIT protocol's resolution "
        "(the motor map's ranges: 16-bit position, 12-bit velocity); 0 = exact",
    )  # fmt: skip
    object_position_noise_std: float = _factor(
        0.0, "m", (0.0, 0.05), (0.002, 0.005, 0.01, 0.02),
        "Gaussian noise on each camera frame's cube position",
    )  # fmt: skip
    object_orientation_noise_std: float = _factor(
        0.0, "rad", (0.0, 0.5), (0.02, 0.05, 0.1, 0.2),
        "Gaussian noise on each camera frame's cube roll, pitch, yaw",
    )  # fmt: skip
    object_rate: float = _factor(
        0.0, "Hz", (0.0, 240.0), (60.0, 30.0, 15.0, 7.5),
        "camera frame rate (cube velocities become frame differences); 0 = every tick, exact",
    )  # fmt: skip
    object_delay: float = _factor(
        0.0, "s", (0.0, 1.0), (0.02, 0.05, 0.1, 0.2),
        "age of a camera frame when the policy gets it",
    )  # fmt: skip
    command_latency: float = _factor(
        0.0, "s", (0.0, 1.0), (0.01, 0.02, 0.05, 0.1),
        "time from the guard's write to the motor acting on it (whole control ticks)",
    )  # fmt: skip
    command_tick_jitter_std: float = _factor(
        0.0, "s", (0.0, 0.002), (0.0002, 0.0005, 0.001, 0.002),
        "std of each control tick's real duration around the nominal period (clipped to "
        "+-50 %); the command layer still plans with the nominal period",
    )  # fmt: skip
    motor_model: str = _factor(
        "position", "", MOTOR_MODELS, ("mit_pd",),
        "position: PyBullet's position motors at the URDF effort and velocity caps; mit_pd: "
        "the MIT law tau = kp (q* - q) + kd (v* - v) of the robot's motor map, torque-limited",
    )  # fmt: skip
    motor_kp_scale: float = _factor(
        1.0, "1", (0.1, 10.0), (0.5, 0.75, 1.5, 2.0),
        "mit_pd: factor on every arm motor's kp of the motor map (the hand's motor "
        "turns its lead screw: anthro_stack.sim.motors.MitMotors)",
        mit_only=True,
    )  # fmt: skip
    motor_kd_scale: float = _factor(
        1.0, "1", (0.1, 10.0), (0.5, 0.75, 1.5, 2.0),
        "mit_pd: factor on every arm motor's kd of the motor map (the hand's motor "
        "turns its lead screw: anthro_stack.sim.motors.MitMotors)",
        mit_only=True,
    )  # fmt: skip
    dynamics_joint_friction: float = _factor(
        0.0, "N m", (0.0, 5.0), (0.05, 0.2, 0.5, 1.0),
        "Coulomb friction torque on every joint (N for the hand) under the MIT motor model (a "
        "position motor, stiff up to the joint's effort, absorbs it)",
        mit_only=True,
    )  # fmt: skip
    dynamics_joint_damping_scale: float = _factor(
        1.0, "1", (0.0, 10.0), (0.5, 2.0, 4.0, 8.0),
        "factor on the URDF's joint damping",
    )  # fmt: skip
    dynamics_link_mass_scale: float = _factor(
        1.0, "1", (0.5, 2.0), (0.8, 0.9, 1.1, 1.25),
        "factor on every arm link's mass",
    )  # fmt: skip
    dynamics_link_inertia_scale: float = _factor(
        1.0, "1", (0.5, 2.0), (0.8, 0.9, 1.1, 1.25),
        "factor on every arm link's inertia",
    )  # fmt: skip
    dynamics_cube_mass: float = _factor(
        _NOMINAL_SCENE.cube_mass, "kg", (0.01, 1.0), (0.05, 0.2, 0.3, 0.5),
        "the cube's mass",
    )  # fmt: skip
    dynamics_cube_size: float = _factor(
        _NOMINAL_SCENE.cube_size, "m", (0.03, 0.07), (0.04, 0.045, 0.055, 0.06),
        "the cube's edge",
    )  # fmt: skip
    dynamics_cube_friction: float = _factor(
        _NOMINAL_SCENE.cube_friction, "1", (0.1, 2.0), (0.3, 0.45, 0.8, 1.0),
        "the cube's lateral friction coefficient",
    )  # fmt: skip
    dynamics_table_height_offset: float = _factor(
        0.0, "m", (-0.05, 0.05), (-0.02, -0.01, 0.01, 0.02),
        "the table top (and what stands on it) this far above where the robot believes it is",
    )  # fmt: skip

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check_value(f.name, getattr(self, f.name), f.metadata["valid"])

    def scene_config(self, base: SceneConfig = _NOMINAL_SCENE) -> SceneConfig:
        """``base`` with this episode's cube and table."""
        return dataclasses.replace(
            base,
            cube_mass=self.dynamics_cube_mass,
            cube_size=self.dynamics_cube_size,
            cube_friction=self.dynamics_cube_friction,
            table_height=base.table_height + self.dynamics_table_height_offset,
        )

    def changed(self) -> dict[str, Any]:
        """The factors that differ from nominal, by profile name (``section.key``)."""
        nominal = Perturbation()
        return {
            factor_key(f.name): getattr(self, f.name)
            for f in dataclasses.fields(self)
            if getattr(self, f.name) != getattr(nominal, f.name)
        }


FACTORS: dict[str, dataclasses.Field[Any]] = {f.name: f for f in dataclasses.fields(Perturbation)}


def factor_key(name: str) -> str:
    """``encoder_position_noise_std`` -> ``encoder.position_noise_std``."""
    section, _, key = name.partition("_")
    return f"{section}.{key}"


def _check_value(where: str, value: Any, valid: tuple[Any, ...]) -> None:
    if valid and isinstance(valid[0], str):
        if value not in valid:
            raise ConfigError(f"{factor_key(where)}={value!r}; valid: {', '.join(valid)}")
        return
    lo, hi = valid
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{factor_key(where)} must be a number, got {value!r}")
    if not (math.isfinite(value) and lo <= value <= hi):
        unit = FACTORS[where].metadata["unit"] if where in FACTORS else ""
        raise ConfigError(
            f"{factor_key(where)}={value!r} is out of range; valid: [{lo}, {hi}] {unit}".rstrip()
        )


@dataclass(frozen=True)
class Distribution:
    """How one factor is drawn per episode: ``fixed``; ``uniform`` (low, high); ``normal``
    (mean, std, clipped to the factor's valid range); ``choice`` (uniform over values)."""

    kind: str
    args: tuple[Any, ...]

    def sample(self, rng: np.random.Generator, valid: tuple[Any, ...]) -> Any:
        if self.kind == "fixed":
            return self.args[0]
        if self.kind == "choice":
            return self.args[int(rng.integers(len(self.args)))]
        if self.kind == "uniform":
            return float(rng.uniform(*self.args))
        mean, std = self.args
        return float(np.clip(rng.normal(mean, std), *valid))


@dataclass(frozen=True)
class Uniform:
    """A factor drawn uniformly in [low, high] per episode."""

    low: float
    high: float


@dataclass(frozen=True)
class Normal:
    """A factor drawn from N(mean, std) per episode, clipped to its valid range."""

    mean: float
    std: float


@dataclass(frozen=True)
class Choice:
    """A factor drawn uniformly from ``choice`` per episode."""

    choice: tuple[float | str, ...]


#: what a profile may give a factor: a fixed value or one of the distributions
FactorValue = float | str | Uniform | Normal | Choice | None


def _distribution(name: str, spec: FactorValue, key: str) -> Distribution:
    """The parsed value of factor ``name`` as a :class:`Distribution`, its values checked
    against the factor's valid range (``key`` names it in errors)."""
    valid = FACTORS[name].metadata["valid"]
    if isinstance(spec, Choice):
        if not spec.choice:
            raise ConfigError(f"{key}.choice must be a non-empty array")
        for v in spec.choice:
            _check_in(key, name, v, valid)
        return Distribution("choice", spec.choice)
    if isinstance(spec, Uniform | Normal) and isinstance(valid[0], str):
        raise ConfigError(f"{key} is a choice of {', '.join(valid)}, not a number range")
    if isinstance(spec, Uniform):
        _check_in(key + ".low", name, spec.low, valid)
        _check_in(key + ".high", name, spec.high, valid)
        if spec.low > spec.high:
            raise ConfigError(f"{key}: low={spec.low} is above high={spec.high}")
        return Distribution("uniform", (spec.low, spec.high))
    if isinstance(spec, Normal):
        _check_in(key + ".mean", name, spec.mean, valid)
        if not spec.std >= 0:
            raise ConfigError(f"{key}.std={spec.std!r} must be a number >= 0")
        return Distribution("normal", (spec.mean, spec.std))
    _check_in(key, name, spec, valid)
    return Distribution("fixed", (spec if isinstance(spec, str) else float(spec),))  # type: ignore[arg-type]


def _profile_file() -> type:
    """The profile file's dataclass, made from :data:`FACTORS` (their one declaration): a
    table per section, a :data:`FactorValue` per factor, name and description."""
    sections: dict[str, list[str]] = {}
    for n in FACTORS:
        section, key = factor_key(n).split(".", 1)
        sections.setdefault(section, []).append(key)
    tables = {
        section: dataclasses.make_dataclass(
            f"{section.title()}Factors",
            [(key, FactorValue, field(default=None)) for key in keys],
            frozen=True,
        )
        for section, keys in sections.items()
    }
    return dataclasses.make_dataclass(
        "ProfileFile",
        [
            ("name", str, field(default="")),
            ("description", str, field(default="")),
            *((section, cls, field(default_factory=cls)) for section, cls in tables.items()),
        ],
        frozen=True,
    )


def _check_in(key: str, name: str, value: Any, valid: tuple[Any, ...]) -> None:
    try:
        _check_value(name, value, valid)
    except ConfigError as exc:
        raise ConfigError(f"{key}: {exc}") from None


@dataclass(frozen=True)
class Profile:
    """A named set of factor distributions; factors it does not name stay nominal."""

    name: str
    factors: Mapping[str, Distribution] = field(default_factory=dict)
    description: str = ""

    def sample(self, rng: np.random.Generator) -> Perturbation:
        """One episode's perturbation (factors drawn in declaration order)."""
        values = {
            n: self.factors[n].sample(rng, FACTORS[n].metadata["valid"])
            for n in FACTORS
            if n in self.factors
        }
        return Perturbation(**values)

    @property
    def is_nominal(self) -> bool:
        nominal = Perturbation()
        return all(
            d.kind == "fixed" and d.args[0] == getattr(nominal, n) for n, d in self.factors.items()
        )

    def with_factor(self, name: str, value: Any, label: str | None = None) -> Profile:
        """This profile with one factor fixed at ``value`` (``name``: ``section.key``)."""
        field_name = name.replace(".", "_", 1)
        if field_name not in FACTORS:
            raise ConfigError(f"unknown factor {name!r}; valid: {', '.join(factor_names())}")
        _check_in(name, field_name, value, FACTORS[field_name].metadata["valid"])
        factors = dict(self.factors)
        factors[field_name] = Distribution("fixed", (value,))
        return Profile(label or f"{name}={value}", factors, self.description)


def factor_names() -> list[str]:
    return [factor_key(n) for n in FACTORS]


NOMINAL = Profile("nominal")


_PROFILE_FILE = _profile_file()


def profile_from_dict(data: dict[str, Any], where: str) -> Profile:
    """Build a profile from a parsed TOML table (the one loader, :func:`~anthro_stack.tomlio.
    from_dict`, on the dataclass :func:`_profile_file` makes); every error names ``where``."""
    try:
        parsed: Any = from_dict(_PROFILE_FILE, data)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    if not parsed.name:
        raise ConfigError(f'{where}: needs name = "..."')
    factors: dict[str, Distribution] = {}
    for fname in FACTORS:
        section, key = factor_key(fname).split(".", 1)
        spec = getattr(getattr(parsed, section), key)
        if spec is not None:
            factors[fname] = _distribution(fname, spec, f"{where}: {factor_key(fname)}")
    motor = factors.get("motor_model")
    for fname in factors:
        needs_mit = FACTORS[fname].metadata["mit_only"]
        if needs_mit and (motor is None or "mit_pd" not in motor.args):
            raise ConfigError(
                f'{where}: {factor_key(fname)} acts only under motor.model = "mit_pd"; set it'
            )
    return Profile(parsed.name, factors, parsed.description)


def profile_dir() -> Path:
    from anthro_stack.paths import data_dir

    return data_dir("controllers") / "randomization"


def load_profile(name_or_path: str | Path) -> Profile:
    """A shipped profile by name (``realistic``) or a TOML file by path."""
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = profile_dir() / f"{name_or_path}.toml"
        if not path.is_file():
            valid = sorted(p.stem for p in profile_dir().glob("*.toml"))
            raise ConfigError(
                f"no randomization profile {str(name_or_path)!r}; valid: {', '.join(valid)} "
                "or a path to a .toml file"
            )
    elif not path.is_file():
        raise ConfigError(f"{path}: no such randomization profile file")
    return profile_from_dict(load_toml(path), str(path))


def resolve_profile(profile: str | Path | Profile | None) -> Profile:
    """A profile as the envs and deployment take it: none (nominal), a :class:`Profile`, or a
    name or file for :func:`load_profile`."""
    if profile is None:
        return NOMINAL
    return profile if isinstance(profile, Profile) else load_profile(profile)


def episode_rng(seed: int) -> np.random.Generator:
    """The perturbation's generator of the episode with reset seed ``seed``: independent of
    the task's own draws (the cube and goal of a seed stay what they are nominally)."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 0x5EED_0F_5EED]))

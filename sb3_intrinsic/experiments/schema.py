"""The config schema: five sections, each a dataclass whose attribute docstrings are the documentation, and
:class:`ConfigError`, the one error a config mistake raises.

The checks (``config_checks.py``) and the loader (``config.py``) both import this module; it imports neither.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Union

import yaml

_DEFAULT_PPO_KWARGS = {"n_steps": 128, "batch_size": 256, "n_epochs": 4, "learning_rate": 2.5e-4, "gamma": 0.99,
                       "gae_lambda": 0.95, "ent_coef": 0.01, "clip_range": 0.2}  # fmt: skip


class ConfigError(ValueError):
    """A mistake in a config: ``source: key.path: what is wrong, got VALUE`` (one line)."""

    def __init__(self, key: str, message: str, source: str = "config"):
        self.key, self.message, self.source = key, " ".join(str(message).split()), source
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.source}: {self.key}: {self.message}" if self.key else f"{self.source}: {self.message}"

    def with_source(self, source: str) -> ConfigError:
        return ConfigError(self.key, self.message, source)


# The defaults of every key are the built-in default config, ``sb3_intrinsic/configs/default.yaml`` (PPO + a
# count bonus on deep sea 20): a test checks that the file and these dataclasses agree. A mapping of keyword
# arguments belongs to what it configures: a config that names another env, algorithm or bonus and leaves its
# kwargs out gets ``{}``, never the default one's (``metadata={"follows": ...}``, applied in :func:`build`); so do the
# bonus's coefficient and normaliser, which then become the named bonus's reference settings (``null``). Naming a
# ``bonus.preset`` does the same: the preset, not the default count's 0.5, fills what the config leaves out.
@dataclass
class EnvConfig:
    id: str = "sb3_intrinsic/DeepSea-v0"
    """Gymnasium id (``module:Id-v0`` imports ``module`` first). MiniGrid ids are registered automatically."""
    n_envs: int = 8
    """Number of parallel environments; each step of the VecEnv is ``n_envs`` environment steps."""
    vec_env_class: str = "dummy"
    """``dummy`` (one process: fastest for cheap envs like MiniGrid) or ``subproc`` (one process per env)."""
    env_kwargs: dict[str, Any] = field(default_factory=lambda: {"size": 20, "observation": "one_hot"}, metadata={"follows": "id"})
    """Keyword arguments of ``gymnasium.make`` (for example ``max_steps`` of a MiniGrid env); ``{}`` when ``env.id``
    is not the default's."""
    wrappers: list[Any] = field(default_factory=list)
    """Gymnasium wrappers above ``Monitor``, innermost first: each a dotted path or ``{dotted.path: {kwargs}}``."""
    minigrid_obs: str = "image"
    """MiniGrid only: ``image`` (ImgObsWrapper: the 7x7x3 grid of codes, read by MiniGridExtractor), ``flat``
    (FlatObsWrapper, for an MLP) or ``none`` (keep the dict; add your own wrappers)."""
    normalize: bool = False
    """Wrap the training VecEnv in SB3's ``VecNormalize`` (running mean/std of observations, rewards scaled by the
    std of the discounted return with the algorithm's ``gamma``), as rl-zoo3's ``normalize: true``. Evaluation envs use
    the training statistics, frozen, and the raw reward; the statistics are saved with each checkpoint and the final
    model (``vecnormalize.pkl``). The bonus then sees normalised observations and adds to the scaled reward."""
    normalize_kwargs: dict[str, Any] = field(default_factory=dict)
    """Keyword arguments of ``VecNormalize`` (``norm_obs``, ``norm_reward``, ``clip_obs``, ...); ``gamma`` defaults to
    the algorithm's."""


@dataclass
class AlgoConfig:
    name: str = "PPO"
    """PPO, A2C, DQN (discrete actions), SAC, TD3, DDPG (continuous); sb3-contrib ones when installed; or a dotted path."""
    policy: str = "auto"
    """SB3 policy name (``MlpPolicy``, ``CnnPolicy``, ...) or ``auto``: CnnPolicy with MiniGridExtractor for MiniGrid
    images, MultiInputPolicy for dict observations, MlpPolicy otherwise."""
    kwargs: dict[str, Any] = field(default_factory=lambda: dict(_DEFAULT_PPO_KWARGS), metadata={"follows": "name"})
    """Keyword arguments of the algorithm's constructor, checked against its signature (``n_steps``, ...); SB3's
    defaults where absent; ``{}`` when ``algo.name`` is not the default's."""
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    """Policy keyword arguments as data: ``net_arch: [64, 64]``; ``*_class`` and ``activation_fn`` by dotted path
    (``activation_fn: relu`` works too)."""
    fused_adam: bool = True
    """Give PPO's and DQN's Adam torch's fused kernel (``fused=True``, SB3's other defaults kept: PPO's ``eps`` 1e-5),
    unless ``policy_kwargs`` sets ``optimizer_class`` or ``optimizer_kwargs``. The same update up to float rounding,
    one kernel over all parameters instead of several per tensor: on CPU with FlatObsWrapper's 2,739-wide input an
    Adam step costs about 5x less and PPO trains about 1.3x more steps/s. ``false``: SB3's per-tensor Adam."""


@dataclass
class BonusConfig:
    name: str = "count"
    """Registered bonus (``count``, ``forward``, ``icm``, ``rnd``, ...), a dotted path to an IntrinsicBonus, or
    ``none`` for the task reward alone."""
    preset: Union[str, None] = None
    """Tuned settings of the bonus by name (``minigrid``; ``python -c "import sb3_intrinsic as si; print(si.presets())"``
    lists them): they fill ``coef``, ``normalize_rewards``, ``clip_rewards`` and each ``kwargs`` key this config leaves
    out (a key written here wins; what neither sets is the bonus's reference). Ignored with ``name: none``."""
    coef: Union[float, None] = field(default=0.5, metadata={"follows": ("name", "preset"), "otherwise": None})
    """lambda of ``J = J_ext + lambda J_int``: larger explores longer and can drown the task reward. ``null``: the
    coefficient of ``bonus.preset``, else the one the bonus's reference ran (its ``reference_coef``: count 0.01, RIDE
    0.1, NovelD 0.05, E3B 1.0, ...); a config that names another bonus than the default's, or a preset, and leaves
    ``coef`` out gets ``null``."""
    schedule: str = "constant"
    """``constant``, ``linear`` or ``exponential`` decay of ``coef`` towards ``final_coef`` over training."""
    final_coef: float = 0.0
    """The coefficient at the end of training (``exponential`` needs it > 0)."""
    normalize_rewards: Union[bool, str, None] = field(default="return", metadata={"follows": ("name", "preset"), "otherwise": None})
    """``none``; ``return`` (divide by the running std of the intrinsic return, RND); ``reward`` (divide by the
    running std of the rewards, E3B/rllte); ``standardize`` (``(r - mean) / std``, moving averages of momentum 0.9,
    DEIR). ``true`` is ``return``, ``false`` is ``none``; ``null``: the preset's, else the bonus's reference scheme,
    which is what a config that names another bonus than the default's, or a preset, and leaves this key out gets."""
    clip_rewards: Union[float, bool, None] = None
    """Clip the total reward (task plus scaled bonus) to ``[-c, c]`` (RIDE, NovelD and ICM clip to 1); the timeout
    bootstrap is never clipped. ``false``: no clipping; ``null``: the preset's, else the bonus's reference (1 for
    icm, ride, noveld)."""
    gamma_int: float = 0.99
    """Discount of the intrinsic return used by ``normalize_rewards: return``."""
    min_update_size: int = 256
    """Off-policy only: gradient-trained bonuses learn from at least this many new transitions at a time."""
    recompute_replay: bool = False
    """Off-policy only (DQN, SAC, TD3), lifelong ``count`` only: keep each stored transition's task reward and count
    key, and pay each sampled batch ``coef * bonus(now)`` at training time (the replay buffer becomes
    ``IntrinsicReplayBuffer``, which turns SB3's n-step returns off), instead of the bonus frozen at storage."""
    kwargs: dict[str, Any] = field(default_factory=lambda: {"beta": 1.0, "episodic": False}, metadata={"follows": ("name", "preset")})
    """Keyword arguments of the bonus class, checked against its signature (``episodic: true``, ``beta``, ...);
    ``{}`` when ``bonus.name`` is not the default's or ``bonus.preset`` is set."""


@dataclass
class TrainConfig:
    total_timesteps: int = 50_000
    """Environment steps to train for (all envs together)."""
    seed: int = 0
    """Seed of the algorithm and the training envs (evaluation envs use ``seed + 10000``)."""
    eval_freq: int = 10_000
    """Evaluate every this many environment steps (all envs together) on envs without the bonus; 0: only at the end."""
    n_eval_episodes: int = 20
    """Episodes per evaluation; the success rate is the share with a return above ``success_return``."""
    eval_deterministic: bool = False
    """Evaluate the greedy policy. Off by default: a deterministic MiniGrid policy often loops forever."""
    success_return: float = 0.0
    """An episode succeeds when its extrinsic return exceeds this (MiniGrid pays > 0 only on success)."""
    checkpoint_freq: int = 10_000
    """Save model and bonus state every this many environment steps (``--resume`` continues from the last); 0: never."""
    device: str = "cpu"
    """Torch device of the policy (``cpu``, ``cuda``, ``auto``). Small MiniGrid networks run fastest on CPU."""
    torch_threads: int = 1
    """``torch.set_num_threads`` of the training process: 1 is fastest for small networks and parallel sweeps."""


@dataclass
class LoggingConfig:
    run_dir: str = "runs"
    """Folder under which each run gets its own folder (``<run_dir>/<run_name>``)."""
    run_name: str = ""
    """Name of the run's folder; empty: ``<env>_<algo>_<bonus>_seed<seed>``, with ``-2``, ``-3``... if it exists."""
    tensorboard: bool = True
    """Write TensorBoard events to ``<run folder>/tb``."""
    progress_bar: bool = True
    """Show SB3's progress bar when stdout is a terminal."""
    verbose: int = 0
    """SB3 verbosity: 0 quiet, 1 training tables, 2 debug."""
    visitation_heatmap: bool = False
    """Log a heatmap of the cells the agent visited (``visitation/heatmap`` image, ``visitation/coverage``) to
    TensorBoard every ``logging.visitation_freq`` steps; for grid envs (grid world, deep sea, MiniGrid)."""
    visitation_freq: int = 10_000
    """Env steps between two heatmaps of ``logging.visitation_heatmap``."""


@dataclass
class Config:
    env: EnvConfig = field(default_factory=EnvConfig)
    """The environment."""
    algo: AlgoConfig = field(default_factory=AlgoConfig)
    """The SB3 algorithm."""
    bonus: BonusConfig = field(default_factory=BonusConfig)
    """The intrinsic bonus and its coefficient."""
    train: TrainConfig = field(default_factory=TrainConfig)
    """Budget, seed, evaluation and checkpoints."""
    logging: LoggingConfig = field(default_factory=LoggingConfig)
    """Where results go."""

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=False)


def _require(condition: bool, key: str, message: str) -> None:
    if not condition:
        raise ConfigError(key, message)

"""Tuned settings of a bonus by name: ``preset="minigrid"`` instead of a coefficient and kwargs found by hand.

A preset is plain data (this module imports no YAML and no study files): the coefficient, the normaliser, the
clipping and the bonus's keyword arguments of the best trial of one tuning study
(``python -m sb3_intrinsic.tune``), the task(s) it was tuned on, and ``source``, the study folder committed under
``benchmarks/results/tune/<study>/`` (``trials.csv``, ``best_config.yaml``, ``best.json``). A test checks every
shipped preset against its study's files, so a preset cannot drift from the study it came from;
``python -m sb3_intrinsic.experiments.study_preset STUDY_DIR --name NAME`` prints the entry of a finished study.

Merge order wherever a preset is named (the callback, the wrappers, ``bonus.preset`` in a config): a value the
user writes explicitly wins over the preset's, the preset's wins over the bonus's reference settings
(``reference_coef``, ...); keyword arguments merge key by key, nested mappings too (a user's
``rnd_kwargs: {reduction: mean}`` keeps the preset's ``rnd_kwargs.lr``).

Example:
    >>> preset = BonusPreset("count", "demo", coef=0.02, kwargs={"episodic": True}, tasks=("MiniGrid-DoorKey-8x8-v0",))
    >>> apply_preset(preset, coef=None, normalize_rewards="return", clip_rewards=None, bonus_kwargs={"beta": 0.5})
    (0.02, 'return', None, {'episodic': True, 'beta': 0.5})
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

from sb3_intrinsic.normalization import normalize_scheme


@dataclass(frozen=True)
class BonusPreset:
    """One bonus's tuned settings; ``None`` (or a key absent from ``kwargs``) leaves that setting to the user or
    the bonus's reference.

    :param bonus: registry name of the bonus (``"count"``, ``"noveld"``, ...)
    :param name: the preset's name (``"minigrid"``)
    :param coef: lambda of ``J = J_ext + lambda * J_int`` of the best trial
    :param normalize_rewards: its normaliser (``"none"``, ``"return"``, ``"reward"``, ``"standardize"``)
    :param clip_rewards: its clipping of the total reward (a number > 0, or ``False`` for none)
    :param kwargs: its keyword arguments of the bonus class
    :param tasks: Gymnasium ids of the task(s) it was tuned on
    :param algo: the algorithm the study trained (the coefficient's scale depends on it)
    :param source: the study folder, relative to the repository root (``benchmarks/results/tune/<study>``)
    :param value: the best trial's objective (``best.json``'s ``value``: the mean over seeds of the area under the
        success-rate curve, for the default objective)
    """

    bonus: str
    name: str
    coef: float | None = None
    normalize_rewards: str | None = None
    clip_rewards: float | bool | None = None
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    tasks: tuple[str, ...] = ()
    algo: str = "PPO"
    source: str = ""
    value: float | None = None

    def __post_init__(self) -> None:
        if self.coef is not None and not self.coef >= 0:
            raise ValueError(f"preset {self.bonus}/{self.name}: coef must be >= 0, got {self.coef}")
        if self.normalize_rewards is not None:
            object.__setattr__(self, "normalize_rewards", normalize_scheme(self.normalize_rewards))
        clip = self.clip_rewards
        if clip is not None and clip is not False and (isinstance(clip, bool) or not isinstance(clip, (int, float)) or not clip > 0):
            raise ValueError(f"preset {self.bonus}/{self.name}: clip_rewards must be a number > 0, false or null, got {clip!r}")
        object.__setattr__(self, "kwargs", _frozen(self.kwargs))  # frozen all the way down, nested kwargs too
        object.__setattr__(self, "tasks", tuple(self.tasks))

    def values(self) -> dict[str, Any]:
        """The settings this preset fixes, as config keys (what the README's table lists).

        >>> BonusPreset("rnd", "demo", coef=0.5, kwargs={"learning_rate": 1.0e-4}).values()
        {'coef': 0.5, 'kwargs': {'learning_rate': 0.0001}}
        """
        out: dict[str, Any] = {key: getattr(self, key) for key in ("coef", "normalize_rewards", "clip_rewards") if getattr(self, key) is not None}
        if self.kwargs:
            out["kwargs"] = _thawed(self.kwargs)
        return out


def _frozen(value: Any) -> Any:
    """``value`` read-only at every level: mappings as ``MappingProxyType``, lists as tuples (a shared preset
    cannot be changed through one user's copy)."""
    if isinstance(value, Mapping):
        return MappingProxyType({key: _frozen(item) for key, item in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(item) for item in value)
    return value


def _thawed(value: Any) -> Any:
    """The plain ``dict``/``list`` twin of :func:`_frozen`'s ``value`` (what a YAML config holds)."""
    if isinstance(value, Mapping):
        return {key: _thawed(item) for key, item in value.items()}
    if isinstance(value, tuple):
        return [_thawed(item) for item in value]
    return value


def _merged(preset: Mapping[str, Any], user: Mapping[str, Any]) -> dict[str, Any]:
    """``preset`` updated by ``user`` key by key, recursing where both hold a mapping (the user's value wins)."""
    out = _thawed(preset)
    for key, value in user.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _merged(out[key], value)
        else:
            out[key] = value
    return out


#: The shipped presets. Entries come from committed tuning studies only (their source folder holds the study's
#: files; tests/bonuses/test_presets.py checks each against them): paste the entry that
#: ``python -m sb3_intrinsic.experiments.study_preset STUDY_DIR --name NAME`` prints; no value here is guessed.
_SHIPPED: tuple[BonusPreset, ...] = (
    # The state count on DoorKey-8x8 (configs/tune/doorkey8x8_count_state.yaml: 12 trials, 7 complete, seed 0, 200k
    # steps). Its key was MiniGridStateKey's (position, direction, carrying, doors), listed as a wrapper in the config;
    # `key: state` without that wrapper counts the full state instead (the grid's every object too).
    BonusPreset(
        bonus='count', name='minigrid', coef=0.012520653814999465, normalize_rewards='none', clip_rewards=False, kwargs={'beta': 1.0, 'episodic': False, 'key': 'state'},
        tasks=('MiniGrid-DoorKey-8x8-v0',), algo='PPO', source='benchmarks/results/tune/doorkey8x8_count_state', value=0.8674744897959183,
    ),
    # The state count on MultiRoom-N4-S5-v1 (configs/tune/multiroom_n4s5_count_state.yaml: the same space on the
    # ladder's env, 11 trials, 4 complete, 7 pruned at 75k-100k; seed 0, 300k steps), the same key as above. A third
    # of `minigrid`'s coefficient: on DoorKey-8x8 a coefficient of 0.004 was slow; here `minigrid`'s 0.0125 was.
    BonusPreset(
        bonus='count', name='multiroom', coef=0.004014344292577082, normalize_rewards='none', clip_rewards=False, kwargs={'beta': 1.0, 'episodic': False, 'key': 'state'},
        tasks=('MiniGrid-MultiRoom-N4-S5-v1',), algo='PPO', source='benchmarks/results/tune/multiroom_n4s5_count_state', value=0.744283276450512,
    ),
    # NGU, the learned episodic bonus (no state key), on MultiRoom-N4-S5-v1 (configs/tune/multiroom_n4s5_ngu.yaml:
    # coef, normaliser, learning rate; 9 trials (8 asked, two workers), 7 complete, 2 pruned at 175k; seed 0, 300k
    # steps, the ladder's flat policy). Ten times the reference coef 0.01, divided by its return's running std: every
    # trial without that normaliser, or with a coef below 0.014, stayed under AUC 0.41.
    BonusPreset(
        bonus='ngu', name='minigrid', coef=0.09549316466201994, normalize_rewards='return', kwargs={'lr': 0.00029320945487471494},
        tasks=('MiniGrid-MultiRoom-N4-S5-v1',), algo='PPO', source='benchmarks/results/tune/multiroom_n4s5_ngu', value=0.8110068259385665,
    ),
    # ICM, the lifelong learned bonus (no state key), on MultiRoom-N4-S5-v1 (configs/tune/multiroom_n4s5_icm.yaml:
    # coef, normaliser, learning rate; 11 trials (10 asked, two workers), 6 complete, 5 pruned at 150k; seed 0, 300k
    # steps, the ladder's flat policy). Unnormalised and unclipped, a smaller coef than the project's DoorKey 0.01 and
    # faster networks (lr 2.75e-3, near the space's top 3e-3): the two trials that learned had lr >= 2e-3 and no
    # normaliser; the four with the normaliser read 0.00 to 150k (three pruned there) or, at coef 0.24, at most 0.10.
    BonusPreset(
        bonus='icm', name='minigrid', coef=0.006271764080344997, normalize_rewards='none', clip_rewards=False, kwargs={'lr': 0.002754328833860695, 'beta': 0.2},
        tasks=('MiniGrid-MultiRoom-N4-S5-v1',), algo='PPO', source='benchmarks/results/tune/multiroom_n4s5_icm', value=0.5290102389078498,
    ),
    # NGU on KeyCorridorS3R3-v0's image policy (configs/tune/keycorridor_s3r3_ngu_image.yaml: coef and lr, the return
    # normaliser fixed; 9 trials (8 asked, two workers), 5 complete, 4 pruned at 350k; seed 5, a seed the ladder's cells
    # do not use, 500k steps). The rung where `minigrid` (tuned on MultiRoom-N4-S5) was slower than NGU's reference:
    # about five times the reference coef 0.01 and twice its lr 1e-3, where `minigrid` had ten times and a third.
    BonusPreset(
        bonus='ngu', name='keycorridor', coef=0.04815573400076286, normalize_rewards='return', kwargs={'lr': 0.0020272731701527604},
        tasks=('MiniGrid-KeyCorridorS3R3-v0',), algo='PPO', source='benchmarks/results/tune/keycorridor_s3r3_ngu_image', value=0.21779141104294478,
    ),
    # NovelD on KeyCorridorS3R3-v0's image policy (configs/tune/keycorridor_s3r3_noveld_image.yaml: coef and its RND
    # predictor's lr, the rest as the authors ran it; 9 trials (8 asked, two workers), 8 complete, 1 pruned at 350k;
    # seed 5, 500k steps; trial 0 the authors' coef 0.05 and lr 1e-4, AUC 0.033). Two fifths of the authors' coef
    # and a third of their lr (near the space's bottom 3e-5): novelty that fades more slowly, paid at a lower weight.
    # The gate counts the full state (`key: state`: a MiniGrid config that lists no MiniGridStateKey gets its defaults).
    # Validated on the rung's five seeds (benchmarks/results/ladder/KeyCorridorS3R3, noveld_keycorridor_image) it was
    # slower than the authors' settings (IQM 0.30 vs 0.58 at 500k, 0.93 vs 1.00 at 1M): kept as the study's result.
    BonusPreset(
        bonus='noveld', name='keycorridor', coef=0.02042433901830592, normalize_rewards='none', clip_rewards=1.0, kwargs={'key': 'state', 'rnd_kwargs': {'lr': 3.380174960245936e-05}},
        tasks=('MiniGrid-KeyCorridorS3R3-v0',), algo='PPO', source='benchmarks/results/tune/keycorridor_s3r3_noveld_image', value=0.18507157464212678,
    ),
    # The observation count for DQN on deep sea 20 (configs/tune/deepsea20_dqn_count.yaml: coef and normaliser; 12
    # trials, 5 complete, 7 pruned at 12k; seeds 0 and 1, 30k steps each, DQN as benchmarks/deep_sea.py's rows). A
    # smaller weight than deep_sea.py's hand-set 0.3 (none) and the bonus divided by its return's running std.
    BonusPreset(
        bonus='count', name='deepsea_dqn', coef=0.12132675491046145, normalize_rewards='return', clip_rewards=False, kwargs={'beta': 1.0, 'episodic': False},
        tasks=('sb3_intrinsic/DeepSea-v0',), algo='DQN', source='benchmarks/results/tune/deepsea20_dqn_count', value=0.5,
    ),
)  # fmt: skip

#: Every preset by ``(bonus, preset name)``: the shipped ones and those added by :func:`register_preset`.
PRESETS: dict[tuple[str, str], BonusPreset] = {(p.bonus, p.name): p for p in _SHIPPED}


def register_preset(preset: BonusPreset) -> BonusPreset:
    """Add ``preset`` to :data:`PRESETS` (one name per bonus: a second one under the same name is refused)."""
    key = (preset.bonus, preset.name)
    if key in PRESETS and PRESETS[key] != preset:
        raise ValueError(f"bonus {preset.bonus!r} has a preset {preset.name!r} already: {PRESETS[key]}")
    PRESETS[key] = preset
    return preset


def presets(bonus: str | None = None) -> list[BonusPreset]:
    """Every preset (of ``bonus`` only, when given), sorted by bonus and name.

    >>> presets("no-such-bonus")
    []
    """
    return [PRESETS[key] for key in sorted(PRESETS) if bonus is None or key[0] == bonus]


def get_preset(bonus: str, name: str) -> BonusPreset:
    """The preset ``name`` of ``bonus``; a ``ValueError`` listing the presets that bonus has otherwise.

    >>> get_preset("count", "minigrid").coef  # the shipped state-count preset
    0.012520653814999465
    >>> get_preset("count", "no-such-preset")
    Traceback (most recent call last):
    ...
    ValueError: unknown preset 'no-such-preset' for bonus 'count' (presets of count: deepsea_dqn, minigrid, multiroom)
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"a preset is named by a non-empty string, got {name!r}")
    found = PRESETS.get((bonus, name))
    if found is not None:
        return found
    names = [p.name for p in presets(bonus)]
    known = f"presets of {bonus}: {', '.join(names)}" if names else f"{bonus} has no presets yet"
    raise ValueError(f"unknown preset {name!r} for bonus {bonus!r} ({known})")


def apply_preset(
    preset: BonusPreset | None,
    coef: Any = None,
    normalize_rewards: str | bool | None = None,
    clip_rewards: float | bool | None = None,
    bonus_kwargs: Mapping[str, Any] | None = None,
) -> tuple[Any, str | bool | None, float | bool | None, dict[str, Any]]:
    """``(coef, normalize_rewards, clip_rewards, bonus_kwargs)`` with every ``None`` (and every absent kwarg) taken
    from ``preset``; what stays ``None`` is left to the bonus's reference. No preset: the arguments as given.
    Nested keyword arguments merge key by key too; the kwargs returned are plain dicts the caller may change.

    >>> preset = BonusPreset("count", "demo", coef=0.02, normalize_rewards="none", clip_rewards=1.0, kwargs={"beta": 2.0})
    >>> apply_preset(preset, coef=0.3, clip_rewards=False, bonus_kwargs={"episodic": True})
    (0.3, 'none', False, {'beta': 2.0, 'episodic': True})
    >>> nested = BonusPreset("noveld", "demo", kwargs={"key": "state", "rnd_kwargs": {"lr": 1.0e-4}})
    >>> apply_preset(nested, bonus_kwargs={"rnd_kwargs": {"reduction": "mean"}})[3]
    {'key': 'state', 'rnd_kwargs': {'lr': 0.0001, 'reduction': 'mean'}}
    """
    kwargs = dict(bonus_kwargs or {})
    if preset is None:
        return coef, normalize_rewards, clip_rewards, kwargs
    return (
        preset.coef if coef is None else coef,
        preset.normalize_rewards if normalize_rewards is None else normalize_rewards,
        preset.clip_rewards if clip_rewards is None else clip_rewards,
        _merged(preset.kwargs, kwargs),
    )


__all__ = ["PRESETS", "BonusPreset", "apply_preset", "get_preset", "presets", "register_preset"]

"""Gymnasium environments: :class:`TyreWearEnv` and its batched twin :class:`TyreWearVectorEnv`."""

from .config import MAX_SUBSTEP, ActionMode, EnvConfig, Randomisation, RewardWeights, make_config
from .core import EPISODE_WEAR_RATE_MIN_DISTANCE, REWARD_TERMS, CarBatch
from .observation import LAYOUT, OBS_SIZE
from .tyre_wear_env import TyreWearEnv
from .vector_env import TyreWearVectorEnv

__all__ = [
    "EPISODE_WEAR_RATE_MIN_DISTANCE",
    "LAYOUT",
    "MAX_SUBSTEP",
    "OBS_SIZE",
    "REWARD_TERMS",
    "ActionMode",
    "CarBatch",
    "EnvConfig",
    "Randomisation",
    "RewardWeights",
    "TyreWearEnv",
    "TyreWearVectorEnv",
    "make_config",
]

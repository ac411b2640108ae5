"""Agents for ``TyreWear-v0``: hand-written controllers and stable-baselines3 training.

Controllers (SB3's ``predict`` call, batched)::

    from agents import CruiseController, EcoController, ProfileController, RandomAgent

Training and evaluation (``train.py`` and ``evaluate.py`` are thin wrappers)::

    from agents.config import TrainConfig
    from agents.training import train, resume
    from agents.evaluation import evaluate_agents, load_trained_agent, write_outputs

The SB3 VecEnv adapter of the batched simulation: :class:`agents.vec_env.BatchedVecEnv`.
How a policy's action reaches the env (:mod:`agents.wrappers`): residual control on a
controller (``ResidualWrapper``), and the plain policy's steering gain
(``SteeringGainWrapper``, around any single env)::

    from agents.wrappers import SteeringGainWrapper
    env = SteeringGainWrapper(gymnasium.make("TyreWear-v0"), full_range_speed=6.0)
"""

from tyrewear_gym.drivers import (
    CruiseController,
    EcoController,
    PathFollower,
    ProfileController,
    RandomAgent,
    SpeedPlanner,
    SpeedTracker,
)

__all__ = [
    "CruiseController",
    "EcoController",
    "PathFollower",
    "ProfileController",
    "RandomAgent",
    "SpeedPlanner",
    "SpeedTracker",
]

"""tyrewear-gym: a brush-tyre wear model behind a Gymnasium driving environment.

Importing the package registers the environments (single and vector entry points) and does
nothing else; the physics, vehicle, road and environments live in their subpackages.

- ``TyreWear-v1`` (:data:`LATEST_ENV_ID`): made for ordinary RL code as it comes. Its steering
  action is a share of the steering the car can use at its speed, relative to the road's bend
  under the car; a car that stands still after 3 s has stalled; a lane-keeping shaping tells
  at once what drifting off the centreline costs (:mod:`tyrewear_gym.envs.versions`).
- ``TyreWear-v0`` (:data:`ENV_ID`, what ``agents/`` and its hyperparameter files train on):
  the raw interface, kept as it was.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

#: The first interface, the environment classes' own defaults (``agents/`` trains on it).
ENV_ID = "TyreWear-v0"
#: The newest interface (:mod:`tyrewear_gym.envs.versions`).
LATEST_ENV_ID = "TyreWear-v1"

_ENTRY_POINTS = {
    ENV_ID: ("tyrewear_gym.envs.tyre_wear_env:TyreWearEnv",
             "tyrewear_gym.envs.vector_env:TyreWearVectorEnv"),
    LATEST_ENV_ID: ("tyrewear_gym.envs.versions:make_v1",
                    "tyrewear_gym.envs.versions:make_v1_vector"),
}
for _id, (_single, _vector) in _ENTRY_POINTS.items():
    if _id not in registry:
        register(id=_id, entry_point=_single, vector_entry_point=_vector)

__all__ = ["ENV_ID", "LATEST_ENV_ID", "__version__"]

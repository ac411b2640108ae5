"""tyrewear-gym: a brush-tyre wear model behind a Gymnasium driving environment.

Importing the package registers the environments (single and vector entry points) and does
nothing else; the physics, vehicle, road and environments live in their subpackages.

- ``TyreWear-v3`` (:data:`LATEST_ENV_ID`): made for ordinary RL code as it comes. Its steering
  action is the lateral offset to keep, which a lane-keeping law steers to, and which moves no
  faster than a driver changes lanes; a car that stands still after 3 s has stalled; shaping
  tells at once what drifting off the centreline, or heading too fast into a lower limit,
  costs (:mod:`tyrewear_gym.envs.versions`).
- ``TyreWear-v2``: v3 with the kept offset the action's at once.
- ``TyreWear-v1``: its steering action a share of the steering the car can use at its speed,
  relative to the road's bend under the car; the stall rule and the lane shaping of v2.
- ``TyreWear-v0`` (:data:`ENV_ID`, what ``agents/`` and its hyperparameter files train on):
  the raw interface, kept as it was.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

#: The first interface, the environment classes' own defaults (``agents/`` trains on it).
ENV_ID = "TyreWear-v0"
#: The newest interface (:mod:`tyrewear_gym.envs.versions`).
LATEST_ENV_ID = "TyreWear-v3"

_ENTRY_POINTS = {
    ENV_ID: ("tyrewear_gym.envs.tyre_wear_env:TyreWearEnv",
             "tyrewear_gym.envs.vector_env:TyreWearVectorEnv"),
    "TyreWear-v1": ("tyrewear_gym.envs.versions:make_v1",
                    "tyrewear_gym.envs.versions:make_v1_vector"),
    "TyreWear-v2": ("tyrewear_gym.envs.versions:make_v2",
                    "tyrewear_gym.envs.versions:make_v2_vector"),
    LATEST_ENV_ID: ("tyrewear_gym.envs.versions:make_v3",
                    "tyrewear_gym.envs.versions:make_v3_vector"),
}
for _id, (_single, _vector) in _ENTRY_POINTS.items():
    if _id not in registry:
        register(id=_id, entry_point=_single, vector_entry_point=_vector)

__all__ = ["ENV_ID", "LATEST_ENV_ID", "__version__"]

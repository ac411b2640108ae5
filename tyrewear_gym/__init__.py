"""tyrewear-gym: a brush-tyre wear model behind a Gymnasium driving environment.

Importing the package registers ``TyreWear-v0`` (single and vector entry points) and does
nothing else; the physics, vehicle, road and environments live in their subpackages.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

ENV_ID = "TyreWear-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="tyrewear_gym.envs.tyre_wear_env:TyreWearEnv",
        vector_entry_point="tyrewear_gym.envs.vector_env:TyreWearVectorEnv",
    )

__all__ = ["ENV_ID", "__version__"]

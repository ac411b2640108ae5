# PPO at stable-baselines3's defaults throughout, with nothing from agents/: the file a user's
# rl-baselines3-zoo run names for the newer IDs, which hold in the env what a plain policy
# needs (tyrewear_gym/envs/versions.py). As CleanRL does, the zoo normalises the observation
# and the reward. train.py's own policies that drive alone read ppo_plain.yml instead.

# TyreWear-v1: steering as a share of grip relative to the road, the stall rule from 3 s,
# lane shaping (docs/MODEL.md section 13.4 has the runs):
#   python -m rl_zoo3.train --algo ppo --env TyreWear-v1 --gym-packages tyrewear_gym \
#       --conf-file agents/hyperparams/zoo_ppo.yml
TyreWear-v1:
  n_envs: 1
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}

# TyreWear-v2: the env keeps the lane (the steering action is the offset to keep), shapes the
# reward for braking ahead of lower limits, and lets a car that stops move off again within
# 3 s. Eight envs, as CleanRL's 8-env runs (docs/MODEL.md section 13.5 has the runs):
#   python -m rl_zoo3.train --algo ppo --env TyreWear-v2 --gym-packages tyrewear_gym \
#       --conf-file agents/hyperparams/zoo_ppo.yml
TyreWear-v2: &eight
  n_envs: 8
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}

# TyreWear-v3 (the newest): v2 with the kept offset moving no faster than a lane change
# (docs/MODEL.md section 13.6), on the same settings:
#   python -m rl_zoo3.train --algo ppo --env TyreWear-v3 --gym-packages tyrewear_gym \
#       --conf-file agents/hyperparams/zoo_ppo.yml
TyreWear-v3: *eight

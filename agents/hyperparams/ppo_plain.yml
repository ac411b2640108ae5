# PPO for TyreWear-v0 driving alone (no controller inside the policy): `train.py --no-residual`.
# stable-baselines3's PPO defaults throughout (n_steps 2048, batch 64, 10 epochs, lr 3e-4,
# gamma 0.99, GAE 0.95, clip 0.2, std 1 at the start, 64x64 tanh) on one car, as CleanRL's
# ppo_continuous_action.py and SB3's own examples run it: with one car a rollout is 2048 steps
# and the policy updates eight times as often per step as with eight (measured: the steering's
# std fell to 0.09 in 400k steps on one car, and stayed at 0.65 over 400k on eight).
# `train.py --no-residual --teacher optimum` clones this policy from the optimum before RL
# (agents/teacher.py): over three seeds it then finishes every held-out episode on country.
TyreWear-v0:
  n_envs: 1
  n_timesteps: 700000
  policy: MlpPolicy
  callback: agents.training.TyreMetricsCallback
  # The observation is already scaled to order 1 by the env (observation.LAYOUT), so
  # VecNormalize scales the reward only: running statistics of an entry that never varied in
  # training (the air on one day, a route's flat grade) would turn its first new value into +-10.
  normalize: {norm_obs: false, norm_reward: true}
  # The steering action is a share of the steering the car can use at its speed: its full
  # range at rest, narrowing as 1/v^2 above 6 m/s, so that a full action asks for ~8 m/s^2 at
  # any speed, where the env's full lock (0.6 rad) asks for 91 m/s^2 at 20 m/s. With it every
  # seed of three finished all 20 held-out episodes on country, against 95, 40 and 90 % with
  # the env's own steering (docs/MODEL.md section 13.3, run 41).
  env_wrapper:
    - agents.wrappers.SteeringGainWrapper: {full_range_speed: 6.0}
  # Half the training episodes start rolling at 0-25 m/s: from rest, every first try stalls
  # alike and teaches nothing, while a rolling car meets the road's bends and limits at once.
  # The other half start from rest, as evaluation does (trained only rolling, a policy brakes
  # at rest and stalls). The payload stays the default's.
  # The stall rule applies from 3 s in training (the env's default: 10 s). Discounted from the
  # start, the stall penalty at 10 s is worth 146, less than leaving the road at a bend 8 s
  # on (180), so stalling at rest looked the safer choice: one seed of three learnt it. At
  # 3 s it is worth 296 (docs/MODEL.md section 13.2, run 39).
  env_kwargs:
    randomisation: {payload: [0.0, 300.0], initial_speed: [0.0, 25.0], standing_starts: 0.5}
    stall_grace: 3.0

# PPO for the newest ID, TyreWear-v3, as `train.py --no-residual` trains it by default (a road
# per car, agents/routes.py's training roads, through the batched env), with nothing from
# agents/ inside the policy: the env keeps the lane and shapes the reward
# (tyrewear_gym/envs/versions.py). Many cars and large minibatches, as batched simulators are
# trained: 64 cars, rollouts of 64 steps (4,096 steps an update, one minibatch), 10 epochs,
# SB3's defaults otherwise; 4M steps (benchmarks/training_speed.py, row ppo_64, prints the
# rate). rl-baselines3-zoo users at SB3's defaults: zoo_ppo.yml.
TyreWear-v3: &batched
  n_envs: 64
  n_timesteps: 4000000
  policy: MlpPolicy
  n_steps: 64
  batch_size: 4096
  n_epochs: 10
  callback: agents.training.TyreMetricsCallback
  normalize: {norm_obs: true, norm_reward: true}

# The same for TyreWear-v2 (train.py --no-residual --env-id TyreWear-v2).
TyreWear-v2: *batched

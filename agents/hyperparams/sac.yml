# SAC for TyreWear-v0 (rl-baselines3-zoo layout).
# Budget: ~100 gradient steps/s on 2 cores (batch 256, 64x64), so it learns from many cars with a
# gradient step every few car-steps: 16 cars, 8 gradient steps every 2 vector steps
# (1 gradient step per 4 transitions).
TyreWear-v0:
  n_envs: 16
  n_timesteps: 200000
  policy: MlpPolicy
  # Logs tyre/* (wear per km, mean speed, success) in TensorBoard, here and in the zoo.
  callback: agents.training.TyreMetricsCallback
  normalize: {norm_obs: true, norm_reward: true}
  # The policy corrects the planner's pedal (agents.optimum.Planner) by at most 0.1, and the
  # planner steers alone: SAC's steering correction was what wore the tyres (on 6 new roads,
  # 230 mm^3/km with it against 193 without; the planner alone 190). Its steering output is
  # ignored (steer_scale 0). docs/MODEL.md section 13.2, runs 34-37.
  env_wrapper:
    - agents.wrappers.ResidualWrapper: {controller: planner, pedal_scale: 0.1, steer_scale: 0.0}
  # Progress pays 0.05 per m in training, the price of a second (RewardWeights.time, 1 per s)
  # at the roads' typical 20 m/s. Under gamma 0.99 the per-step time cost is a constant the
  # discount hides, and progress is what the policy trades wear against: at the env's 0.4 per m
  # SAC bought speed at eight times the reward's price of a second (147 s against the
  # planner's 151, returning less than Cruise). Over a finished trip the term sums to the same
  # however the car drives, so the return every agent is measured on is the default env's.
  env_kwargs:
    reward: {progress: 0.05}
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  train_freq: 2
  gradient_steps: 8
  gamma: 0.99
  tau: 0.01
  learning_rate: 3.0e-4
  # Exploration noise on the pedal wears the tyres and teaches the critic that driving
  # slowly pays: start the entropy weight low and aim for a narrow policy.
  ent_coef: auto_0.01
  target_entropy: -4.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.5

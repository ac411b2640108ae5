# PPO for TyreWear-v0 (rl-baselines3-zoo layout).
# Budget: 3000-6500 steps/s measured here (16 batched cars, 64x64, 1 torch thread):
# 400k steps in 1-2.5 min. On CruiseController, longer runs kept lowering wear but also the
# speed below the controller's (20.54 m/s at 550k against 20.68 at 400k), so it stops here.
TyreWear-v0:
  n_envs: 16
  n_timesteps: 400000
  policy: MlpPolicy
  # Logs tyre/* (wear per km, mean speed, success) in TensorBoard, here and in the zoo.
  callback: agents.training.TyreMetricsCallback
  normalize: {norm_obs: true, norm_reward: true}
  # The policy corrects the planner (residual RL, agents.optimum.Planner): ProfileController
  # on the road's optimum at the reward's price of a second. It starts from a car that
  # finishes at the optimum's trade of time against wear, and learns what the optimiser's
  # quasi-steady model gets wrong. The pedal's authority is 0.1: at 0.5 the learnt correction
  # lost 7-40 points of return on new roads, at 0.1 it kept the planner's within 3 in three
  # seeds (docs/MODEL.md section 13.1, runs 28 and 32; `controller: cruise` corrects
  # CruiseController instead, for action modes and laps the planner does not plan).
  env_wrapper:
    - agents.wrappers.ResidualWrapper: {controller: planner, pedal_scale: 0.1, steer_scale: 0.1}
  n_steps: 256          # x 16 cars = 4096 steps per rollout
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  # rl-baselines3-zoo's syntax (a string, as the zoo's own files write it); agents.config
  # reads it with a small parser of its own, never eval. log_std_init -1.5: std 0.22,
  # exploration of the residual, not of the whole pedal range.
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.5)"

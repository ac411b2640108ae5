# PPO for TyreWear-v0 driving alone (no controller inside the policy): `train.py --no-residual`.
# stable-baselines3's PPO defaults throughout (n_steps 2048, batch 64, 10 epochs, lr 3e-4,
# gamma 0.99, GAE 0.95, clip 0.2, std 1 at the start, 64x64 tanh); only the zoo's run keys are set.
# The observation is already scaled to order 1 by the env (observation.LAYOUT), so VecNormalize
# normalises the reward only: running statistics of an entry that never varied in training
# (the air on one day, a route's flat grade) would turn its first new value into +-10.
TyreWear-v0:
  n_envs: 8
  n_timesteps: 1000000
  policy: MlpPolicy
  callback: agents.training.TyreMetricsCallback
  normalize: {norm_obs: false, norm_reward: true}

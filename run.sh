#!/usr/bin/env bash
# The main job, in the project's virtual environment (made on first use): train a small PPO
# agent with the defaults (a few minutes on 2 cores), then evaluate it against the hand-written
# controllers on the same seeded episodes and print the table (results/quickstart/).
source "$(dirname "$0")/scripts/venv.sh"
cd "$ROOT"
"$PY" train.py --algo ppo --timesteps 200000 --seed 0 --out runs/quickstart --force \
    --no-progress-bar "$@"
# The default env draws each episode's air and payload; the gap to the optimum is measured on
# the optimiser's coarse grid (about half a minute per episode).
"$PY" evaluate.py --agents cruise eco runs/quickstart/best_model.zip --route country \
    --episodes 5 --seed 123 --out results/quickstart --front-ds 10 --front-dv 1

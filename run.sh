#!/usr/bin/env bash
# The main job, in the project's virtual environment (made on first use): the thesis'
# Chapter 7 study, written to results/chapter7/.
source "$(dirname "$0")/scripts/venv.sh"
cd "$ROOT"
"$PY" -m tyrewear_gym.studies.thesis --out results/chapter7 "$@"

"""Evaluate agents on TyreWear-v0 (see ``python evaluate.py --help``); logic in agents.cli."""

from agents.cli import evaluate_main

if __name__ == "__main__":
    raise SystemExit(evaluate_main())

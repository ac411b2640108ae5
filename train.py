"""Train an SB3 agent on TyreWear-v0 (see ``python train.py --help``); logic in agents.cli."""

from agents.cli import train_main

if __name__ == "__main__":
    raise SystemExit(train_main())

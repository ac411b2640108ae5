"""Command line of ``sweep.py`` (thin: parsing, then :func:`agents.sweep.runner.run_sweep`).

Without Ray Tune installed it exits with status 1 and one line naming the install command.
Everything that can be checked is checked before Ray starts, and each failure is one line and
status 2: the sweep file and every combination of its values, --out, the flags that cannot go
with --resume, the cluster's address (it must answer within seconds) and the resources a trial
asks for against those Ray has.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path

from agents.config import ConfigError

from . import ray_missing
from .space import AshaConfig, SweepSpec, load_sweep


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="sweep.py", description="Ray Tune sweeps of train.py's training over algorithms, "
        "seeds, reward weights, env kwargs and hyperparameters.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("sweep", nargs="?", type=Path, default=None,
                   help="sweep YAML (see agents/sweeps/example.yml)")
    p.add_argument("--out", type=Path, default=None,
                   help="sweep folder (default runs/sweep_<file name>)")
    p.add_argument("--resume", type=Path, default=None, metavar="SWEEP_DIR",
                   help="continue an interrupted sweep: finished trials stay, the others "
                   "continue from their last checkpoint")
    p.add_argument("--address", default=None,
                   help="join a running Ray cluster ('auto', or HEAD_IP:6379) instead of "
                   "starting Ray here")
    p.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs of the Ray started here (default: all); ignored with --address")
    p.add_argument("--asha", action="store_true",
                   help="early stopping by ASHA, with the sweep file's early_stopping "
                   "settings or the defaults")
    p.add_argument("--quiet", action="store_true", help="no progress table")
    return p


def resume_conflicts(args: argparse.Namespace, spec: SweepSpec) -> list[str]:
    """The flags given with ``--resume`` that the resumed sweep cannot follow: it continues
    as ``sweep.yml`` has it, in its own folder (as train.py refuses such flags)."""
    conflicts = []
    if args.asha and spec.asha is None:
        conflicts.append("--asha cannot go with --resume: the sweep was started without early "
                         "stopping, and Tune resumes it as it was started")
    if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
        conflicts.append(f"--out {args.out} cannot go with --resume: the sweep continues in "
                         f"its own folder, {args.resume}")
    return conflicts


def sweep_main(argv: Sequence[str] | None = None) -> int:
    """``sweep.py``: returns the exit status (1 without Ray, 2 on a configuration error)."""
    parser = _parser()
    args = parser.parse_args(argv)
    missing = ray_missing()
    if missing:
        print(missing, file=sys.stderr)
        return 1
    from .runner import load_sweep_folder, run_sweep

    if (args.sweep is None) == (args.resume is None):
        parser.error("give a sweep file, or --resume SWEEP_DIR")
    if args.num_cpus is not None and args.num_cpus < 1:
        parser.error(f"--num-cpus {args.num_cpus}: expected >= 1")
    try:
        spec = None
        if args.sweep is not None:
            spec = load_sweep(args.sweep)
            if args.asha and spec.asha is None:
                spec = dataclasses.replace(spec, asha=AshaConfig())
        else:
            conflicts = resume_conflicts(args, load_sweep_folder(args.resume.resolve()))
            if conflicts:
                parser.error("; ".join(conflicts))
        out = args.resume or args.out or Path("runs") / f"sweep_{args.sweep.stem}"
        result = run_sweep(spec, out, resume=args.resume is not None, address=args.address,
                           num_cpus=args.num_cpus, verbose=0 if args.quiet else 1)
    except ConfigError as exc:
        parser.error(str(exc))
    print(result.results_md.read_text())
    for path in (result.results_csv, result.results_md, result.best_config,
                 result.best_hyperparams):
        if path is not None:
            print(path)
    if result.best_config is None:
        print("no trial reported its metric: no best configuration", file=sys.stderr)
        return 1
    return 0


__all__ = ["resume_conflicts", "sweep_main"]

"""The agents' benchmark: train with train.py's defaults over seeds, measure against the optimum.

    python benchmarks/agents.py [--algos ppo sac ppo_plain] [--seeds 0 1 2] [--episodes 20]
                                [--route random] [--out runs/benchmark] [--skip-training]
                                [--jobs N]

Trains each algorithm once per seed with the defaults of ``train.py`` (``ppo`` and ``sac``:
agents/hyperparams/<algo>.yml, a policy correcting a controller: the planner for PPO, the
planner's pedal for SAC; ``ppo_plain``: ``train.py --no-residual``, a policy that drives
alone, trained on a road per car of the newest ID, ``agents/hyperparams/ppo_plain.yml``'s
entry for it; ``ppo_teacher``: a policy that drives alone on ``TyreWear-v0``, cloned from the
optimum first, ``--teacher optimum``), each run a ``train.py`` process of its own, ``--jobs`` of
them at a time (logs in ``<out>/logs``), timing each run, then drives every trained final
model, CruiseController, EcoController and the planner (ProfileController on each episode's
optimum at the reward's own price of a second: the return the reward's trade of time against
wear gives, :class:`agents.optimum.Planner`) on the same held-out episodes with evaluate.py's
code, each model in the env it was trained in and beside references driven in that env
(steering as it asks; their rows are named for the env ID when the models' envs differ). By
default the episodes are on random routes no training saw (``--route random``: episode ``k``
on ``random_route(eval_seed + k)``), each with the default env's randomised payload and air.
Every episode's gap to the optimum is measured against the optimum as driven in the env at the
agent's own trip time (:mod:`agents.optimum`).

It prints, per algorithm, the mean over seeds and a 95 % interval (Student's t over the seeds'
means) of the return, the success rate, the trip time, the wear per km, the gap to the optimum
and the training wall time, then these checks, fixed before any result was seen:

* every seed of every algorithm finishes >= 95 % of the episodes;
* every seed beats CruiseController on the env's return (mean over the same episodes);
* every seed's mean gap to the optimum is <= 10 % (the goal is 5 %); a seed none of whose
  episodes has a gap (every trip faster than the fastest optimum ProfileController drives)
  fails it, as unmeasured;
* training takes at most 5 min for PPO and 15 min for SAC (issue 25's budgets; ``ppo_teacher``,
  whose cloning drives the optimum first: 15 min).

Exit status 0 when every check passes, 1 otherwise. The tables also go to
``<out>/benchmark.md``; the README's agents table is that file's.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout

from agents.evaluation import (  # noqa: E402
    RANDOM_ROUTE,
    Agent,
    Episode,
    TrainedAgent,
    episode_values,
    evaluate_agents,
    evaluation_env_kwargs,
    load_trained_agent,
    make_agent,
)
from agents.optimum import FrontSettings, OptimumFronts  # noqa: E402
from agents.training import MODEL_FILE  # noqa: E402
from tyrewear_gym.drivers import steering_for  # noqa: E402
from tyrewear_gym.envs import make_config  # noqa: E402
from tyrewear_gym.envs.versions import VERSIONS  # noqa: E402

#: The hand-written references every env's models are held against.
REFERENCES = ("cruise", "eco", "planner")


def env_groups(models: Mapping[tuple[str, int], TrainedAgent]
               ) -> dict[str, list[tuple[str, int]]]:
    """The benchmark's models by the registered ID they were trained on, oldest ID first:
    each ID's are evaluated in its env, beside references of their own."""
    groups: dict[str, list[tuple[str, int]]] = {}
    for key, model in models.items():
        groups.setdefault(model.env_id, []).append(key)
    order = list(VERSIONS)
    return dict(sorted(groups.items(), key=lambda item: order.index(item[0])))


class Run(NamedTuple):
    """A benchmark entry: train.py's algorithm, whether the policy corrects a controller
    (its hyperparameter file's; False: ``--no-residual``), the teacher it is cloned from
    first (``--teacher``) and the most its training may take on 2 cores, s (None: no
    check)."""

    algo: str
    residual: bool = True
    teacher: str | None = None
    max_train_s: float | None = None


#: Benchmark names and the train.py runs they are; the training budgets are issues 13 and 25's.
RUNS: dict[str, Run] = {
    "ppo": Run("ppo", max_train_s=5 * 60.0), "sac": Run("sac", max_train_s=15 * 60.0),
    "td3": Run("td3"), "a2c": Run("a2c"),
    "ppo_plain": Run("ppo", residual=False, max_train_s=5 * 60.0),
    "ppo_teacher": Run("ppo", residual=False, teacher="optimum", max_train_s=15 * 60.0)}
DEFAULT_RUNS = ("ppo", "sac", "ppo_plain", "ppo_teacher")
#: Fraction of held-out episodes every seed must finish.
MIN_SUCCESS = 0.95
#: Largest mean gap to the optimum a seed may have, %, and the goal.
MAX_GAP_PERCENT, GOAL_GAP_PERCENT = 10.0, 5.0
#: Two-sided 95 % quantiles of Student's t by degrees of freedom (NIST/SEMATECH e-Handbook of
#: Statistical Methods, table 1.4.2.3.2); beyond 30 the normal's 1.96 is within 2 %.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
       9: 2.262, 10: 2.228, 15: 2.131, 20: 2.086, 30: 2.042}
TIMINGS_FILE = "train_seconds.json"


def t95(dof: int) -> float:
    """The two-sided 95 % quantile of Student's t with ``dof`` degrees of freedom (the next
    tabulated smaller dof, which errs wide)."""
    return T95[max(k for k in T95 if k <= dof)] if dof <= 30 else 1.96


def interval(values: Sequence[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % interval of the mean (0 for one value), NaNs dropped."""
    xs = [v for v in values if math.isfinite(v)]
    if not xs:
        return math.nan, math.nan
    if len(xs) == 1:
        return xs[0], 0.0
    return statistics.fmean(xs), t95(len(xs) - 1) * statistics.stdev(xs) / math.sqrt(len(xs))


def seed_summary(episodes: Sequence[Episode]) -> dict[str, float]:
    """One agent's means over its episodes (evaluation's per-episode quantities; the trip
    time, wear and gap over the finished ones, which alone have them)."""
    values = [episode_values(e) for e in episodes]
    done = [v for v, e in zip(values, episodes, strict=True) if e.success]
    gaps = [v["wear_gap_to_optimum"] for v in done if math.isfinite(v["wear_gap_to_optimum"])]

    def over_done(key: str) -> float:
        return statistics.fmean(v[key] for v in done) if done else math.nan

    return {
        "return": statistics.fmean(v["return"] for v in values),
        "success": len(done) / len(episodes),
        "trip_time": over_done("trip_time"),
        "wear_per_km": over_done("wear_per_km"),
        "gap": statistics.fmean(gaps) if gaps else math.nan,
        "gap_measured": len(gaps) / len(episodes),
    }


def _cell(mean: float, half: float, digits: int) -> str:
    if not math.isfinite(mean):
        return "-"
    return f"{mean:.{digits}f} +- {half:.{digits}f}" if half else f"{mean:.{digits}f}"


COLUMNS = (("return", "return", 1), ("success", "finished", 2), ("trip_time", "trip time [s]", 1),
           ("wear_per_km", "wear [mm^3/km]", 1), ("gap", "gap to optimum [%]", 1),
           ("gap_measured", "episodes with a gap", 2), ("train_s", "training [min]", 1))


def table(rows: Mapping[str, Sequence[Mapping[str, float]]]) -> str:
    """Markdown: one row per agent, each cell the mean over seeds +- its 95 % interval."""
    head = "| agent | seeds | " + " | ".join(title for _, title, _ in COLUMNS) + " |"
    out = [head, "|" + "---|" * (len(COLUMNS) + 2)]
    for name, seeds in rows.items():
        cells = []
        for key, _, digits in COLUMNS:
            values = [s[key] / (60.0 if key == "train_s" else 1.0) for s in seeds if key in s]
            cells.append(_cell(*interval(values), digits) if values else "-")
        out.append(f"| {name} | {len(seeds)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def checks(rows: Mapping[str, Sequence[Mapping[str, float]]], trained: Sequence[str],
           against: Mapping[str, str] | None = None) -> list[tuple[bool, str]]:
    """The benchmark's pass/fail lines (see the module docstring); ``against``: the row of
    the cruise each trained entry is held against (default ``"cruise"``), the one driven on
    its episodes in its env."""
    out = []
    for name in trained:
        cruise = rows[(against or {}).get(name, "cruise")][0]
        seeds = rows[name]
        success = [s["success"] for s in seeds]
        out.append((all(v >= MIN_SUCCESS for v in success),
                    f"{name}: every seed finishes >= {MIN_SUCCESS:.0%}: "
                    + ", ".join(f"{v:.0%}" for v in success)))
        returns = [s["return"] for s in seeds]
        out.append((all(r > cruise["return"] for r in returns),
                    f"{name}: every seed's return beats cruise's {cruise['return']:.1f}: "
                    + ", ".join(f"{r:.1f}" for r in returns)))
        gaps = [s["gap"] for s in seeds]
        out.append((all(math.isfinite(g) and g <= MAX_GAP_PERCENT for g in gaps),
                    f"{name}: every seed within {MAX_GAP_PERCENT:.0f} % of the optimum's wear "
                    f"(goal {GOAL_GAP_PERCENT:.0f} %): "
                    + ", ".join("unmeasured" if not math.isfinite(g) else f"{g:+.1f} %"
                                for g in gaps)))
        limit = RUNS[name].max_train_s
        times = [s["train_s"] for s in seeds if "train_s" in s]
        if limit is not None and times:
            out.append((max(times) <= limit, f"{name}: trains in <= {limit / 60:.0f} min: "
                        + ", ".join(f"{t / 60:.1f} min" for t in times)))
    return out


ROOT = Path(__file__).resolve().parent.parent


def train_command(name: str, seed: int, run: Path) -> list[str]:
    """train.py's command line for benchmark entry ``name`` at ``seed``: its defaults, the
    entry's flags, into folder ``run``."""
    spec = RUNS[name]
    cmd = [sys.executable, str(ROOT / "train.py"), "--algo", spec.algo, "--seed", str(seed),
           "--out", str(run), "--force", "--no-progress-bar"]
    if not spec.residual:
        cmd.append("--no-residual")
    if spec.teacher is not None:
        cmd += ["--teacher", spec.teacher]
    return cmd


class Job(NamedTuple):
    """One command to run, where its output goes and a label for errors."""

    label: str
    command: list[str]
    log: Path


def run_jobs(jobs: Sequence[Job], parallel: int, finished: Callable[[int, float], None],
             poll_s: float = 0.5) -> None:
    """Run ``jobs``, at most ``parallel`` at a time, each in its own process, calling
    ``finished(k, seconds)`` with its wall time as job ``k`` succeeds. A job that fails raises
    RuntimeError naming it and its log (the others still running are stopped)."""
    if parallel < 1:
        raise ValueError(f"parallel={parallel!r}: expected >= 1")
    waiting = list(enumerate(jobs))
    running: dict[int, tuple[subprocess.Popen, float]] = {}
    try:
        while waiting or running:
            while waiting and len(running) < parallel:
                k, job = waiting.pop(0)
                job.log.parent.mkdir(parents=True, exist_ok=True)
                with open(job.log, "w") as log:
                    proc = subprocess.Popen(job.command, stdout=log, stderr=subprocess.STDOUT)
                running[k] = (proc, time.perf_counter())
            for k, (proc, start) in list(running.items()):
                code = proc.poll()
                if code is None:
                    continue
                del running[k]
                if code != 0:
                    raise RuntimeError(f"{jobs[k].label} failed (exit status {code}); its "
                                       f"output is in {jobs[k].log}")
                finished(k, time.perf_counter() - start)
            if running:
                time.sleep(poll_s)
    finally:
        for proc, _ in running.values():
            proc.kill()
            proc.wait()


def run_dir(out: Path, name: str, seed: int) -> Path:
    """The folder of benchmark entry ``name``'s run at ``seed``."""
    return out / f"{name}_seed{seed}"


def train_runs(names: Sequence[str], seeds: Sequence[int], out: Path, force: bool,
               skip: bool, parallel: int = 1) -> dict[tuple[str, int], float]:
    """Train (or, with ``skip``, find) every run, ``parallel`` at a time, each with train.py in
    a process of its own; their wall times, s, from this call or the run's own record."""
    runs = [(name, seed) for name in names for seed in seeds]

    def done_before(name: str, seed: int) -> bool:
        run = run_dir(out, name, seed)
        return (run / TIMINGS_FILE).is_file() and (run / MODEL_FILE).is_file()

    # A run this script finished before (its model and time kept) is not retrained unless
    # --force: an interrupted benchmark resumes where it stopped.
    todo = [] if skip else [r for r in runs if force or not done_before(*r)]

    def finished(k: int, seconds: float) -> None:
        # Recorded as each run ends, so that an interruption keeps the runs already done.
        name, seed = todo[k]
        (run_dir(out, name, seed) / TIMINGS_FILE).write_text(json.dumps({"train_s": seconds}))
        print(f"trained {name} seed {seed} in {seconds / 60:.1f} min", flush=True)

    run_jobs([Job(f"training {name} seed {seed}",
                  train_command(name, seed, run_dir(out, name, seed)),
                  out / "logs" / f"{name}_seed{seed}.log") for name, seed in todo],
             parallel, finished)
    timings: dict[tuple[str, int], float] = {}
    for name, seed in runs:
        record = run_dir(out, name, seed) / TIMINGS_FILE
        if record.is_file():
            timings[(name, seed)] = float(json.loads(record.read_text())["train_s"])
    return timings


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("runs/benchmark"))
    p.add_argument("--algos", nargs="+", default=list(DEFAULT_RUNS), choices=list(RUNS))
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--route", default=RANDOM_ROUTE, help="held-out route ('random': a new "
                   "random route per episode)")
    p.add_argument("--eval-seed", type=int, default=1000, help="first held-out episode seed")
    p.add_argument("--front-ds", type=float, default=10.0, help="optimiser grid, m")
    p.add_argument("--front-dv", type=float, default=1.0, help="optimiser grid, m/s")
    p.add_argument("--force", action="store_true", help="retrain runs this script finished")
    p.add_argument("--skip-training", action="store_true", help="evaluate existing runs")
    p.add_argument("--jobs", type=int, default=1, help="runs trained at once, each in a "
                   "process of its own (each takes about one core; the training times "
                   "printed are each run's own wall time)")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes {args.episodes}: expected >= 1")
    if args.jobs < 1:
        p.error(f"--jobs {args.jobs}: expected >= 1")

    timings = train_runs(args.algos, args.seeds, args.out, args.force, args.skip_training,
                         args.jobs)
    # The planner solves each episode's optimum on the fronts' grid.
    grid = FrontSettings(ds=args.front_ds, dv=args.front_dv, aim=False)
    models = {(name, seed): load_trained_agent(run_dir(args.out, name, seed) / MODEL_FILE)
              for name in args.algos for seed in args.seeds}
    # No optimum aimed at each of the many agents' trip times: the front is interpolated.
    fronts = OptimumFronts(grid)
    start = time.perf_counter()
    rows: dict[str, list[dict[str, float]]] = {}
    against: dict[str, str] = {}
    groups = env_groups(models)
    for env_id, members in groups.items():
        # Each env's models are driven in it beside the references, steering as it asks.
        env_kwargs = evaluation_env_kwargs(
            {f"{n}_seed{k}": models[(n, k)] for n, k in members}, {}, args.route)
        steering = steering_for(make_config(route="straight", **env_kwargs))
        agents: dict[str, Agent] = {
            ref: make_agent(ref, settings=grid, steering=steering) for ref in REFERENCES}
        agents.update({f"{n}_seed{k}": models[(n, k)] for n, k in members})
        results = evaluate_agents(agents, route=args.route, episodes=args.episodes,
                                  seed=args.eval_seed, fronts=fronts, env_kwargs=env_kwargs)
        suffix = "" if len(groups) == 1 else f" ({env_id})"
        for ref in REFERENCES:
            rows[ref + suffix] = [seed_summary(results[ref])]
        for name in dict.fromkeys(n for n, _ in members):
            against[name] = "cruise" + suffix
            rows[name] = []
            for seed in args.seeds:
                summary = seed_summary(results[f"{name}_seed{seed}"])
                if (name, seed) in timings:
                    summary["train_s"] = timings[(name, seed)]
                rows[name].append(summary)
    eval_s = time.perf_counter() - start
    lines = [f"## {args.route}, {args.episodes} held-out episodes from seed {args.eval_seed}, "
             f"seeds {' '.join(map(str, args.seeds))}", "", table(rows), "",
             f"Mean over seeds +- the 95 % interval of that mean (Student's t). The planner "
             f"drives each episode's optimum at the reward's own price of a second. Evaluation "
             f"and fronts took {eval_s / 60:.1f} min ({fronts.solves} optima solved)."]
    results_ok = True
    lines.append("")
    for ok, line in checks(rows, args.algos, against):
        results_ok &= ok
        lines.append(f"- [{'PASS' if ok else 'FAIL'}] {line}")
    text = "\n".join(lines)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "benchmark.md").write_text(text + "\n")
    return 0 if results_ok else 1


if __name__ == "__main__":
    raise SystemExit(main())

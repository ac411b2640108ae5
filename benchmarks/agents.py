"""The agents' benchmark: train PPO and SAC with train.py's defaults, then race the controllers.

    python benchmarks/agents.py [--out runs/benchmark] [--episodes 10] [--seed 1000] [--force]

Trains each algorithm on the default route (country) with the defaults of ``train.py``
(hyperparameters from ``agents/hyperparams``; the whole budget fits 30 minutes on 2 cores),
then evaluates the trained agents (each run's final and best model) with CruiseController and
EcoController on held-out seeds with evaluate.py's code, prints the Markdown table and checks:

* every trained agent finishes the route in >= 90 % of the episodes;
* at least one trained agent wears its tyres less per km than CruiseController at an equal or
  higher mean speed.

Evaluation randomises payload (0-300 kg) and air temperature (285-305 K) per seed, so the
held-out seeds are other cars than the training's (which drove the default, fixed car).
Exit status 0 when both checks pass, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout

from agents.config import TrainConfig  # noqa: E402
from agents.evaluation import (  # noqa: E402
    evaluate_agents,
    load_trained_agent,
    make_agent,
    markdown_table,
    write_outputs,
)
from agents.training import BEST_MODEL_FILE, MODEL_FILE, train  # noqa: E402

ALGOS = ("ppo", "sac")
#: Success rate every trained agent must reach.
MIN_SUCCESS = 0.9
#: Held-out evaluation: other cars and weather than the training's fixed defaults.
EVAL_ENV_KWARGS = {"air_temperature": (285.0, 305.0), "randomisation": {"payload": (0.0, 300.0)}}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("runs/benchmark"))
    p.add_argument("--algos", nargs="+", default=list(ALGOS), choices=["ppo", "sac", "td3",
                                                                         "a2c"])
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=1000, help="first held-out evaluation seed")
    p.add_argument("--force", action="store_true", help="retrain over existing runs")
    p.add_argument("--skip-training", action="store_true", help="evaluate existing runs")
    args = p.parse_args()

    route = TrainConfig().route
    timings = {}
    for algo in args.algos:
        run = args.out / algo
        if args.skip_training:
            continue
        start = time.perf_counter()
        train(TrainConfig(algo=algo, out=str(run), progress_bar=False), force=args.force,
              argv=sys.argv)
        timings[algo] = time.perf_counter() - start
        print(f"trained {algo} in {timings[algo] / 60:.1f} min", flush=True)

    agents = {"cruise": make_agent("cruise"), "eco": make_agent("eco")}
    # Each run's final model, and the best one the evaluation callback kept (judged on four
    # episodes of the training's fixed car, so a noisy pick): both are trained agents.
    trained = []
    for algo in args.algos:
        run = args.out / algo
        agents[algo] = load_trained_agent(run / MODEL_FILE)
        trained.append(algo)
        if (run / BEST_MODEL_FILE).is_file():
            agents[f"{algo}_best"] = load_trained_agent(run / BEST_MODEL_FILE)
            trained.append(f"{algo}_best")
    results = evaluate_agents(agents, route=route, episodes=args.episodes, seed=args.seed,
                              env_kwargs=EVAL_ENV_KWARGS)
    rows, files = write_outputs(results, args.out / "evaluation")
    by_name = {r.agent: r for r in rows}
    print(f"\n## {route}, {args.episodes} held-out episodes from seed {args.seed}\n")
    print(markdown_table(rows))
    if timings:
        print("\ntraining time: " + ", ".join(f"{a} {t / 60:.1f} min" for a, t in timings.items()))

    cruise = by_name["cruise"]
    finish_ok = all(by_name[a].mean["success_rate"] >= MIN_SUCCESS for a in trained)
    better = [a for a in trained
              if by_name[a].mean["wear_per_km"] < cruise.mean["wear_per_km"]
              and by_name[a].mean["mean_speed"] >= cruise.mean["mean_speed"]]
    print(f"\n[{'PASS' if finish_ok else 'FAIL'}] every trained agent finishes in >= "
          f"{MIN_SUCCESS:.0%} of episodes: " + ", ".join(
              f"{a} {by_name[a].mean['success_rate']:.0%}" for a in trained))
    print(f"[{'PASS' if better else 'FAIL'}] less wear per km than cruise "
          f"({cruise.mean['wear_per_km']:.0f} mm^3/km) at >= its mean speed "
          f"({cruise.mean['mean_speed']:.2f} m/s): {', '.join(better) or 'none'}")
    print(f"outputs: {files['markdown'].parent}")
    return 0 if finish_ok and better else 1


if __name__ == "__main__":
    raise SystemExit(main())

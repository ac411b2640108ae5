"""benchmarks/thread_scaling.py: each round times every workload's two runs in turn, and bad
arguments are refused by name."""

from __future__ import annotations

import sys

import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("thread_scaling")


def test_each_round_times_every_workload_in_turn_and_divides_many_by_one(bench):
    calls = []

    def rate(name, value):
        def run():
            calls.append(name)
            return value
        return run

    work = {"a": (rate("a1", 10.0), rate("a2", 15.0)), "b": (rate("b1", 4.0), rate("b2", 8.0))}
    out = bench.scalings(work, rounds=2)
    assert calls == ["a1", "a2", "b1", "b2"] * 2
    assert out["a"] == bench.Scaling(1.5, 1.5, 1.5)
    assert out["b"] == bench.Scaling(2.0, 2.0, 2.0)


def test_the_median_and_range_are_over_the_rounds(bench):
    ratios = iter([1.2, 1.9, 1.6])
    work = {"w": (lambda: 1.0, lambda: next(ratios))}
    assert bench.scalings(work, rounds=3)["w"] == bench.Scaling(1.6, 1.2, 1.9)


def test_the_loops_on_threads_do_the_same_work_per_thread(bench):
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=1) as pool:
        done = []
        seconds = bench._on_threads(done.append, 2, pool)
    assert sorted(done) == [0, 1] and seconds > 0.0


@pytest.mark.parametrize("argv", [["--threads", "1"], ["--cars", "0"], ["--rounds", "0"]])
def test_bad_arguments_are_refused_by_name(bench, argv, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["thread_scaling.py", *argv])
    with pytest.raises(SystemExit):
        bench.main()
    assert f"{argv[0]} {argv[1]}" in capsys.readouterr().err

"""benchmarks/env_throughput.py: each run of a row is paired with the CartPole runs either side
of it, and the table reports what those pairs give."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("env_throughput")


def _calls(values):
    """A timed run that returns ``values`` in turn."""
    it = iter(values)
    return lambda: next(it)


def test_each_run_is_divided_by_the_cartpole_runs_either_side_of_it(bench):
    # CartPole halves its rate in the middle; the row's rate halves with it, so every paired
    # ratio is 4 where the best of each would give 2.
    cart = _calls([100.0, 100.0, 50.0, 50.0])
    row = _calls([400.0, 300.0, 200.0])
    paired = bench.paired_rates(cart, row, repeats=3)
    assert paired.cartpole == 100.0 and paired.rate == 400.0
    assert paired.low == pytest.approx(4.0) and paired.high == pytest.approx(4.0)
    assert paired.ratio == pytest.approx(4.0)


def test_the_ratio_is_the_median_run_and_the_range_its_extremes(bench):
    cart = _calls([100.0] * 6)
    row = _calls([300.0, 900.0, 500.0, 200.0, 400.0])
    paired = bench.paired_rates(cart, row, repeats=5)
    assert paired.ratio == pytest.approx(4.0)
    assert (paired.low, paired.high) == (pytest.approx(2.0), pytest.approx(9.0))


def test_the_table_prints_the_median_and_the_range(bench, capsys):
    bench._print_rows([("row", "steps/s", bench.PairedRates(100.0, 450.0, 4.25, 3.5, 5.125))])
    out = capsys.readouterr().out
    assert "4.250" in out and "3.50-5.12" in out and "450" in out

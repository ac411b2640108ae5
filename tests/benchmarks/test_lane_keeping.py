"""benchmarks/lane_keeping.py: a zero steering action keeps v2's car on the centreline (white
noise on v3's: tests/envs/test_env_versions.py, on a shorter drive)."""

from __future__ import annotations


def test_a_zero_v2_action_keeps_the_centreline_and_the_table_says_where_it_ended(
        load_script, capsys):
    bench = load_script("lane_keeping")
    drive = bench.zero_steering_drive("TyreWear-v2")
    assert drive["finished"] and max(drive["stretches"]) < 0.3
    bench.main(["--env-ids", "TyreWear-v2", "--steering", "zero"])
    assert "TyreWear-v2, zero steering: finished True" in capsys.readouterr().out


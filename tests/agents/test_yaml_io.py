"""agents.yaml_io and train.py --config (issue 29, items 11 and 16): every file a user writes
is read as UTF-8 YAML with each key once, and every way it can be wrong ends train.py with one
line naming the file and the problem, before anything is written."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.cli import train_main
from agents.config import ConfigError
from agents.yaml_io import parse_yaml, read_yaml


@pytest.fixture(autouse=True)
def _never_train(monkeypatch, tmp_path):
    """A configuration these tests let through must not start a run."""
    def refuse(*args, **kwargs):
        raise AssertionError("train() was reached: the configuration was not refused")

    monkeypatch.setattr("agents.training.train", refuse)
    monkeypatch.chdir(tmp_path)


def _train_fails(capsys, tmp_path, config_bytes: bytes, message: str, *flags: str) -> str:
    path = tmp_path / "c.yml"
    path.write_bytes(config_bytes)
    with pytest.raises(SystemExit) as exc:
        train_main(["--config", str(path), *flags])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yml"]  # nothing written
    return err


@pytest.mark.parametrize(("text", "message"), [
    (b"algo: [ppo\n", "not valid YAML"),
    (b"algo: ppo\nseed: \xff\xfe\n", "not UTF-8 text (byte"),
    (b"env_kwargs: null\n", "env_kwargs=None: expected a mapping"),
    (b"hyperparams_overrides: [1, 2]\n", "hyperparams_overrides=[1, 2]: expected a mapping"),
    (b"out: null\n", "out=None: expected the path of a run folder"),
    (b"out: 5\n", "out=5: expected the path of a run folder"),
    (b"out: ''\n", "out='': expected the path of a run folder"),
    (b"seed: 1\nseed: 2\n", "key 'seed' is given twice"),
    (b"env_kwargs:\n  time_limit: 3\n  time_limit: 4\n", "key 'time_limit' is given twice"),
    (b"- 1\n- 2\n", "expected a mapping of TrainConfig fields, not list"),
])
def test_a_bad_config_file_fails_in_one_line(capsys, tmp_path, text, message):
    _train_fails(capsys, tmp_path, text, message)


def test_a_null_mapping_beside_its_flag_fails_in_one_line(capsys, tmp_path):
    _train_fails(capsys, tmp_path, b"env_kwargs: null\n", "env_kwargs=None: expected a mapping",
                 "--env-kwargs", "time_limit=3")


def test_read_yaml_names_a_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="sweep x: no such file"):
        read_yaml(tmp_path / "nowhere.yml", "sweep x")


def test_the_same_key_in_different_mappings_is_fine():
    assert parse_yaml("a: {k: 1}\nb: {k: 2}\n") == {"a": {"k": 1}, "b": {"k": 2}}


_KEYS = st.text(alphabet="abcxyz_", min_size=1, max_size=4)
_SCALARS = st.one_of(st.integers(-5, 5), st.floats(allow_nan=False, allow_infinity=False),
                     st.booleans(), st.none(), st.text(alphabet="abc xyz", max_size=5))
_VALUES = st.recursive(_SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(_KEYS, inner, max_size=3)), max_leaves=8)


@settings(max_examples=80, deadline=None)
@given(value=_VALUES)
def test_parse_yaml_reads_what_pyyaml_writes(value):
    """Any document without a repeated key reads as PyYAML's safe loader reads it."""
    text = yaml.safe_dump(value)
    assert parse_yaml(text) == yaml.safe_load(text)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=40))
def test_any_bytes_as_a_config_fail_in_one_line_or_parse(capsys, tmp_path, data):
    """Whatever bytes a --config file holds, train.py either builds a configuration from them
    or ends with one line (status 2); never a traceback, and nothing is written."""
    path = tmp_path / "c.yml"
    path.write_bytes(data)
    out = tmp_path / "never"
    try:
        read_yaml(path, "--config c.yml")
    except ConfigError:
        pass
    with pytest.raises(SystemExit) as exc:
        # --timesteps 0 is refused whatever the file says, once the file has been read.
        train_main(["--config", str(path), "--out", str(out), "--timesteps", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert not out.exists()

"""benchmarks/revision_speed.py: another revision's package loaded beside this one, and what
it refuses."""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from tyrewear_gym.envs import TyreWearEnv, vector_env

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(),
                                reason="needs the git checkout")


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("revision_speed")


def test_the_revision_is_its_own_package_with_its_imports_renamed(bench, tmp_path):
    registered = dict(gym.envs.registry)
    module = bench.load_revision("HEAD", tmp_path)
    name = module.__name__.split(".")[0]
    try:
        assert re.fullmatch(r"tyrewear_gym_[0-9a-f]{4,40}", name)
        assert module.TyreWearVectorEnv is not vector_env.TyreWearVectorEnv
        for path in (tmp_path / name).rglob("*.py"):
            assert not re.search(r"\btyrewear_gym\b", path.read_text()), path
        # This checkout's registration and import path are as they were.
        assert dict(gym.envs.registry) == registered
        assert str(tmp_path) not in sys.path
    finally:
        for key in [k for k in sys.modules if k == name or k.startswith(name + ".")]:
            del sys.modules[key]


def test_identical_sees_a_changed_bit(bench):
    a = [np.zeros(3), np.ones(2)]
    b = [np.zeros(3), np.ones(2)]
    assert bench.identical(a, b)
    b[1][0] = np.nextafter(1.0, 2.0)
    assert not bench.identical(a, b)
    assert not bench.identical(a, a[:1])


def test_the_single_envs_drive_is_its_own_and_tells_configurations_apart(bench):
    assert bench.single_env_class(vector_env) is TyreWearEnv
    drive = bench.drive_single(vector_env, 20)
    assert len(drive) > 40 and bench.identical(drive, bench.drive_single(vector_env, 20))
    assert not bench.identical(drive, bench.drive_single(vector_env, 20, route="city"))


@pytest.mark.parametrize("argv, message", [
    (["--against", "no-such-revision"], r"--against 'no-such-revision': expected a git revision"),
    (["--cars", "0"], r"--cars 0: expected >= 1"),
    (["--threads", "0"], r"--threads \[0\]: expected counts >= 1"),
    (["--env-step", "--single-env"], r"not allowed with argument"),
])
def test_bad_arguments_are_named(bench, monkeypatch, capsys, argv, message):
    monkeypatch.setattr(sys, "argv", ["revision_speed.py", *argv])
    with pytest.raises(SystemExit) as exit_info:
        bench.main()
    assert exit_info.value.code == 2
    assert re.search(message, capsys.readouterr().err)

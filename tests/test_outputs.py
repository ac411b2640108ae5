"""tyrewear_gym.outputs: output folders are checked before work, and --force replaces only a
folder the project made, removing only what it wrote."""

from __future__ import annotations

import errno
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tyrewear_gym import outputs
from tyrewear_gym.outputs import (
    OutputFolderError,
    check_output_folder,
    check_replaceable,
    clear_folder,
)

OWN = ("config.yaml", "model.zip", "checkpoints")


def _run_folder(path: Path) -> Path:
    path.mkdir(parents=True)
    (path / "config.yaml").write_text("{}")
    (path / "model.zip").write_text("a model")
    (path / "checkpoints").mkdir()
    (path / "checkpoints" / "rl_model_64_steps.zip").write_text("a checkpoint")
    return path


def _snapshot(root: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(root.rglob("*"))}


def test_an_empty_path_is_refused():
    with pytest.raises(OutputFolderError, match=r"--out '': expected a folder path"):
        check_output_folder("")


@pytest.mark.parametrize("value", [None, 5, 1.5, ["runs"]])
def test_a_path_that_is_not_text_is_refused(value):
    with pytest.raises(OutputFolderError, match="expected a folder path"):
        check_output_folder(value)


def test_a_file_and_a_path_below_a_file_are_refused(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(OutputFolderError, match="exists and is not a folder"):
        check_output_folder(afile)
    with pytest.raises(OutputFolderError, match="afile is a file, not a folder"):
        check_output_folder(afile / "sub" / "deeper")


def test_a_folder_that_cannot_be_written_is_refused(tmp_path, monkeypatch):
    # The tests may run as root, whom permission bits do not stop: the probe's failure is what
    # a read-only folder or mount gives.
    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(outputs.tempfile, "mkstemp", refuse)
    with pytest.raises(OutputFolderError, match=r"cannot be written \(Permission denied\)"):
        check_output_folder(tmp_path / "new" / "run")


def test_the_probe_leaves_nothing_behind(tmp_path):
    assert check_output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert list(tmp_path.iterdir()) == []  # nothing was made, not even the probe


@pytest.mark.parametrize("where", ["cwd", "parent", "home"])
def test_force_never_replaces_the_current_or_home_folder(tmp_path, monkeypatch, where):
    run = _run_folder(tmp_path / "run")
    inner = run / "checkpoints"
    if where == "cwd":
        monkeypatch.chdir(run)
        target = Path(".")
    elif where == "parent":
        monkeypatch.chdir(inner)
        target = Path("..")
    else:
        monkeypatch.setenv("HOME", str(run))
        target = run
    before = _snapshot(run)
    with pytest.raises(OutputFolderError, match="--force replaces only a run folder"):
        check_replaceable(target, "config.yaml", OWN)
    assert _snapshot(run) == before


def test_force_refuses_a_folder_without_the_marker(tmp_path):
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "model.zip").write_text("looks like ours")
    with pytest.raises(OutputFolderError, match="has no config.yaml"):
        check_replaceable(folder, "config.yaml", OWN)


def test_force_refuses_a_run_folder_with_foreign_files(tmp_path):
    run = _run_folder(tmp_path / "run")
    (run / "notes.txt").write_text("mine")
    with pytest.raises(OutputFolderError, match=r"did not write \(notes.txt\)"):
        check_replaceable(run, "config.yaml", OWN)


def test_clear_removes_only_the_named_entries(tmp_path):
    run = _run_folder(tmp_path / "run")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("keep")
    (run / "tb").symlink_to(outside, target_is_directory=True)
    clear_folder(run, (*OWN, "tb", "absent.pkl"))
    assert run.is_dir() and list(run.iterdir()) == []
    assert (outside / "keep.txt").read_text() == "keep"  # a link is removed, not followed


_NAMES = st.text(alphabet="abcdefgh._-", min_size=1, max_size=8).filter(
    lambda n: n not in (".", ".."))


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(foreign=st.lists(_NAMES, min_size=0, max_size=4, unique=True),
       marker=st.booleans(), as_dir=st.booleans())
def test_force_deletes_nothing_it_did_not_write(tmp_path_factory, foreign, marker, as_dir):
    """Whatever a folder holds, checking and clearing it never removes a file that is not
    one of the project's own entries: either the check refuses and nothing changes, or the
    folder held only the project's entries and only they go."""
    root = tmp_path_factory.mktemp("out")
    folder = root / "run"
    folder.mkdir()
    if marker:
        (folder / "config.yaml").write_text("{}")
    for name in foreign:
        if name in OWN:
            continue
        path = folder / name
        if as_dir:
            path.mkdir()
            (path / "inner.txt").write_text(name)
        else:
            path.write_text(name)
    before = _snapshot(root)
    try:
        check_replaceable(folder, "config.yaml", OWN)
    except OutputFolderError:
        assert _snapshot(root) == before
        return
    clear_folder(folder, OWN)
    left = _snapshot(root)
    kept = {k: v for k, v in before.items()
            if Path(k).parts[:2] not in {("run", n) for n in OWN}}
    assert left == kept
    assert all(Path(k).parts[1] in OWN for k in before if len(Path(k).parts) > 1)


@settings(max_examples=60, deadline=None)
@given(text=st.text(min_size=0, max_size=12))
def test_any_text_is_checked_or_refused_with_its_value_named(text):
    """A path of any text either passes (and nothing is created) or is refused with an
    OutputFolderError that names the flag; never another exception."""
    try:
        folder = check_output_folder(text)
    except OutputFolderError as exc:
        assert str(exc).startswith("--out ")
    else:
        assert folder == Path(text)
        assert not folder.exists() or folder.is_dir()

"""Output folders of the command lines: checked before any work starts, and replaced only
when the project made them.

Every command that writes results (``train.py``, ``evaluate.py``, ``sweep.py`` and the
studies) checks its ``--out`` with :func:`check_output_folder` before it trains, solves or
drives anything, so a folder that cannot be written fails in a second rather than after the
work. :func:`check_replaceable` and :func:`clear_folder` are what ``train.py --force`` uses:
it replaces a folder only when that folder is one of the project's own run folders (it holds
the marker file the command writes, and nothing but the entries the command writes), and it
removes those entries one by one, never the folder itself and never a file it did not make.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Collection
from pathlib import Path


class OutputFolderError(ValueError):
    """An output folder that cannot be used: the message names the flag, the path and why."""


def _shown(path: str | os.PathLike[str]) -> str:
    return repr(os.fspath(path))


def _probe_writable(folder: Path) -> str | None:
    """Why nothing can be created in the existing ``folder``, or None. A real probe (a file
    made and removed), since permission bits say nothing to root or about a read-only mount."""
    try:
        fd, name = tempfile.mkstemp(prefix=".tyrewear-probe-", dir=folder)
    except OSError as exc:
        return exc.strerror or str(exc)
    os.close(fd)
    os.unlink(name)
    return None


def check_output_folder(path: str | os.PathLike[str], flag: str = "--out") -> Path:
    """``path`` as a :class:`~pathlib.Path` if it can become (or already is) a folder this
    process can write into; :class:`OutputFolderError` otherwise. Creates nothing.

    Refused: an empty path (it would mean the current folder), a path that is a file or lies
    below one, and a path whose folder
    (or, if missing, nearest existing parent) cannot be written.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise OutputFolderError(f"{flag} {path!r}: expected a folder path, not "
                                f"{type(path).__name__}")
    if os.fspath(path) == "":
        raise OutputFolderError(f"{flag} '': expected a folder path, not an empty string")
    if "\x00" in os.fspath(path):
        raise OutputFolderError(f"{flag} {_shown(path)}: a path cannot hold a NUL character")
    folder = Path(path)
    try:
        if folder.exists() and not folder.is_dir():
            raise OutputFolderError(f"{flag} {_shown(path)}: exists and is not a folder")
        existing = folder
        while not existing.exists() and existing.parent != existing:
            existing = existing.parent
        if not existing.is_dir():
            raise OutputFolderError(f"{flag} {_shown(path)}: {existing} is a file, not a "
                                    "folder")
    except OSError as exc:  # a name too long, a loop of links, ...
        raise OutputFolderError(f"{flag} {_shown(path)}: {exc.strerror or exc}") from None
    try:
        name_max = os.pathconf(existing, "PC_NAME_MAX")
    except (OSError, ValueError):  # not every file system says
        name_max = None
    too_long = next((part for part in folder.parts
                     if name_max is not None and len(os.fsencode(part)) > name_max), None)
    if too_long is not None:
        raise OutputFolderError(f"{flag} {_shown(path)}: the name {too_long[:20]!r}... is "
                                f"longer than the {name_max} bytes a name can have here")
    problem = _probe_writable(existing)
    if problem is not None:
        raise OutputFolderError(f"{flag} {_shown(path)}: {existing} cannot be written "
                                f"({problem})")
    return folder


def _protected(folder: Path) -> str | None:
    """Why ``folder`` may never be replaced whatever it holds (the current folder or one
    above it, the home folder, the root), or None."""
    resolved = folder.resolve()
    cwd = Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        return "is the current folder or holds it"
    if resolved == Path.home().resolve():
        return "is the home folder"
    if resolved.parent == resolved:
        return "is the file system's root"
    return None


def foreign_entries(folder: Path, own: Collection[str]) -> list[str]:
    """The names in ``folder`` that are not among ``own``, sorted."""
    return sorted(p.name for p in folder.iterdir() if p.name not in own)


def check_replaceable(path: str | os.PathLike[str], marker: str, own: Collection[str],
                      flag: str = "--out", what: str = "run folder") -> Path:
    """``path`` if ``--force`` may replace it: absent, empty, or a ``what`` of this project
    (it holds ``marker``) with nothing in it but ``own`` entries. Raises
    :class:`OutputFolderError` naming the path and the reason otherwise. Changes nothing."""
    folder = check_output_folder(path, flag)
    if not folder.exists() or not any(folder.iterdir()):
        return folder
    reason = _protected(folder)
    if reason is None and not (folder / marker).is_file():
        reason = f"has no {marker}"
    if reason is None:
        foreign = foreign_entries(folder, own)
        if foreign:
            listed = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
            reason = f"also holds files this project did not write ({listed})"
    if reason is not None:
        raise OutputFolderError(f"{flag} {_shown(path)}: --force replaces only a {what} of "
                                f"this project, and this folder {reason}; choose another "
                                f"{flag}")
    return folder


def clear_folder(folder: Path, own: Collection[str]) -> None:
    """Remove the entries of ``folder`` named in ``own`` (files, or folders with all they
    hold); the folder itself and anything else stay."""
    for name in own:
        entry = folder / name
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        elif entry.exists() or entry.is_symlink():
            entry.unlink()


__all__ = ["OutputFolderError", "check_output_folder", "check_replaceable", "clear_folder",
           "foreign_entries"]

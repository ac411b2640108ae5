"""Reading the YAML files users write (``--config``, sweep files, hyperparameter files): UTF-8
text, one value per key, and every failure a :class:`~agents.errors.ConfigError` that names
the file and the place."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping (PyYAML keeps the
    last silently; the route files' JSON reader refuses duplicates as well)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: the base class reports it
                break
            if duplicate:
                mark = key_node.start_mark
                raise ConfigError(f"line {mark.line + 1}: key {key!r} is given twice; "
                                  "expected each key once")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str) -> Any:
    """The value of the YAML ``text`` (safe types only; duplicate keys refused)."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise ConfigError(f"not valid YAML ({' '.join(str(exc).split())})") from None


def read_yaml(path: str | Path, what: str) -> Any:
    """The value of the YAML file ``path``; ``what`` names it in errors (``--config x.yml``).
    A missing file, one that is not UTF-8 text, bad YAML or a duplicate key is a
    ConfigError naming ``what``."""
    file = Path(path)
    if not file.is_file():
        raise ConfigError(f"{what}: no such file")
    try:
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what}: not UTF-8 text (byte {exc.start}: "
                          f"{exc.object[exc.start:exc.start + 1]!r}); expected a YAML "
                          "file") from None
    except OSError as exc:
        raise ConfigError(f"{what}: cannot be read ({exc.strerror or exc})") from None
    try:
        return parse_yaml(text)
    except ConfigError as exc:
        raise ConfigError(f"{what}: {exc}") from None


__all__ = ["parse_yaml", "read_yaml"]

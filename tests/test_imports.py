"""The package's import graph: no cycles, and data flows down the layers (docs/ARCHITECTURE.md).

The graph is read from the source with :mod:`ast`, every ``import`` counted (those inside
functions too: a lazy import that closes a cycle is still a cycle of meaning), so the test needs
no import side effects and names the modules of a cycle it finds.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("tyrewear_gym", "agents")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _imported(module: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that ``module`` imports: ``from a import b`` counts ``a.b`` if
    that is a module, else ``a``."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                       for a in node.names]
        else:
            continue
        for t in targets:
            # ``import a.b.c`` of a module not in the graph (a third-party one) is dropped; of
            # a name inside a module, that module.
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != module:
                out.add(t)
    return out


def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports, for every module of :data:`PACKAGES`."""
    sources = _sources()
    known = set(sources)
    return {m: _imported(m, p, known) for m, p in sources.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as ``[a, b, ..., a]``, or None (depth-first search)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return path[path.index(n):] + [n]
            if n not in state and (c := visit(n)):
                return c
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (c := visit(m)):
            return c
    return None


GRAPH = import_graph()


def test_graph_sees_the_package():
    # The parser resolves relative and absolute imports alike: known edges are in the graph.
    assert "tyrewear_gym.physics.tyre" in GRAPH["tyrewear_gym.vehicle.dynamics"]
    assert "tyrewear_gym.envs.core" in GRAPH["tyrewear_gym.envs.tyre_wear_env"]
    assert "tyrewear_gym.envs" in GRAPH["agents.vec_env"] or \
        any(m.startswith("tyrewear_gym.envs") for m in GRAPH["agents.vec_env"])
    assert len(GRAPH) > 50


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def _in(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


#: Each layer and the packages above it, which it must never import.
_ABOVE = {
    "tyrewear_gym.physics": ("tyrewear_gym.vehicle", "tyrewear_gym.road", "tyrewear_gym.envs",
                             "tyrewear_gym.studies", "tyrewear_gym.drivers", "agents"),
    "tyrewear_gym.vehicle": ("tyrewear_gym.envs", "tyrewear_gym.studies",
                             "tyrewear_gym.drivers", "agents"),
    "tyrewear_gym.road": ("tyrewear_gym.envs", "tyrewear_gym.vehicle", "tyrewear_gym.studies",
                          "tyrewear_gym.drivers", "agents"),
    "tyrewear_gym.envs": ("tyrewear_gym.studies", "tyrewear_gym.drivers", "agents"),
    "tyrewear_gym.drivers": ("tyrewear_gym.studies", "agents"),
    "tyrewear_gym": ("agents",),
}


@pytest.mark.parametrize("layer", sorted(_ABOVE))
def test_layers_import_only_downwards(layer):
    wrong = sorted(f"{m} imports {n}" for m, deps in GRAPH.items() if _in(m, layer)
                   for n in deps if any(_in(n, above) for above in _ABOVE[layer]))
    assert not wrong, wrong


def test_physics_imports_only_itself_and_the_base():
    # Below the physics there is only the package's plumbing: the jit decorator and the checks.
    base = ("tyrewear_gym._jit", "tyrewear_gym.checks")
    wrong = sorted(f"{m} imports {n}" for m, deps in GRAPH.items()
                   if _in(m, "tyrewear_gym.physics") for n in deps
                   if not _in(n, "tyrewear_gym.physics") and n not in base)
    assert not wrong, wrong


def test_the_architecture_doc_draws_every_layer_held_here():
    doc = (ROOT / "docs" / "ARCHITECTURE.md").read_text()
    for layer in (*_ABOVE, "tyrewear_gym.studies", "agents"):
        path = layer.replace(".", "/")
        drawn = f"{path}.py" if (ROOT / f"{path}.py").is_file() else f"{path}/"
        assert drawn in doc, f"{layer} ({drawn}) is not drawn in docs/ARCHITECTURE.md"

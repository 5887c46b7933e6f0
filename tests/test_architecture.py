"""The import graph: layers import downward only, and no module imports itself back through others.

Every ``import`` statement counts, at module level or inside a function (a lazy
import is still a dependency), except those under ``if TYPE_CHECKING:``. The
registries' deliberate lazy loads are ``"module:attribute"`` strings
(``teaming.scenarios.load``), not import statements, so they do not appear here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

LAYERS: list[tuple[str, ...]] = [
    ("teaming=", "teaming.inference", "teaming.seeds", "teaming.registry", "teaming.arguments", "teaming.assets",
     "teaming.schema", "teaming.paper", "teaming.sim.quiet_import", "teaming.plugins", "teaming.counterbalance"),
    ("teaming.sim",),
    ("teaming.human", "teaming.task", "teaming.schedulers", "teaming.safety"),
    ("teaming.metrics",),
    ("teaming.episode_log",),
    ("teaming.episode",),
    ("teaming.teleop",),
    ("teaming.scenarios",),
    ("teaming.config",),
    ("teaming.study",),
    ("teaming.envs", "teaming.viewing"),
    ("teaming.run", "teaming.view", "teaming.summaries"),
    ("teaming.__main__",),
    ("analysis",),
]
"""Lowest first; a module imports only lower layers and its own entry's modules. ``"teaming="`` is the
package's ``__init__`` alone (its version), not everything under it."""


def layer_of(module: str) -> tuple[int, str]:
    """(layer index, the layer entry the module belongs to), by the longest matching prefix."""
    best = (-1, "")
    for index, entries in enumerate(LAYERS):
        for entry in entries:
            if entry.endswith("="):
                if module == entry[:-1]:
                    return index, entry
                continue
            if (module == entry or module.startswith(entry + ".")) and len(entry) > len(best[1]):
                best = (index, entry)
    if best[0] < 0:
        raise AssertionError(f"{module} is in no layer of tests/test_architecture.py")
    return best


def modules() -> dict[str, Path]:
    """Every module of the two packages, by dotted name."""
    out = {}
    for top in ("teaming", "analysis"):
        for path in (REPO / top).rglob("*.py"):
            rel = path.relative_to(REPO).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            out[".".join(parts)] = path
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip |= {id(n) for n in ast.walk(node)}
    return skip


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """The project modules that ``name`` imports (resolved to modules that exist)."""
    tree = ast.parse(path.read_text())
    skip = _type_checking_nodes(tree)
    found = set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, *([base] if base else [])])
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    """``{module: the project modules it imports}``."""
    found = modules()
    known = set(found)
    return {name: imports_of(name, path, known) for name, path in found.items()}


def _cycle_from(start: str, edges: dict[str, set[str]]) -> list[str] | None:
    stack = [(start, [start])]
    seen = set()
    while stack:
        node, path = stack.pop()
        for nxt in edges.get(node, ()):
            if nxt == start:
                return [*path, start]
            if nxt not in seen:
                seen.add(nxt)
                stack.append((nxt, [*path, nxt]))
    return None


EDGES = graph()


def _is_ancestor_package(importer: str, imported: str) -> bool:
    return importer.startswith(imported + ".")


@pytest.mark.parametrize("module", sorted(EDGES))
def test_imports_point_down_or_within_the_same_package(module: str) -> None:
    level, entry = layer_of(module)
    upward = []
    for target in sorted(EDGES[module]):
        if _is_ancestor_package(module, target):
            continue  # a package's own __init__ (e.g. for __version__)
        target_level, target_entry = layer_of(target)
        if target_level > level or (target_level == level and target_entry != entry):
            upward.append(f"{target} (layer {target_level} {target_entry})")
    assert not upward, f"{module} (layer {level} {entry}) imports upward or sideways: {upward}"


@pytest.mark.parametrize("module", sorted(EDGES))
def test_no_import_loop_passes_through(module: str) -> None:
    edges = {m: {t for t in ts if not _is_ancestor_package(m, t)} for m, ts in EDGES.items()}
    cycle = _cycle_from(module, edges)
    assert cycle is None, " -> ".join(cycle or [])


@pytest.mark.parametrize("path", sorted(str(p.relative_to(REPO)) for p in modules().values()))
def test_no_file_is_over_400_lines(path: str) -> None:
    lines = len((REPO / path).read_text().splitlines())
    assert lines <= 400, f"{path} has {lines} lines"

"""The analysis package and the paper / viewing code this helper owns: imports point one way, rooms stay small.

Static (the files' import statements, lazy ones included), so a loop or an oversized file
fails here before it confuses a reader.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("analysis", "teaming/paper", "teaming/viewing")
MAX_LINES = 400


def _module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _files() -> list[Path]:
    return sorted(p for package in PACKAGES for p in (REPO / package).glob("*.py")) + [REPO / "teaming" / "view.py"]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{alias.name}" for alias in node.names}
    return names


def import_graph() -> dict[str, set[str]]:
    """module -> the modules of :data:`PACKAGES` (and teaming.view) it imports."""
    modules = {_module_name(p): p for p in _files()}
    return {name: {m for m in _imports(path) if m in modules and m != name} for name, path in modules.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node], _ = 1, stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node], _ = 2, stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_import_loop() -> None:
    assert _cycle(import_graph()) is None, " -> ".join(_cycle(import_graph()) or [])


def test_the_cycle_finder_finds_a_loop() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_libraries_do_not_import_the_command_lines() -> None:
    command_lines = {"analysis.report", "analysis.seeds", "analysis.stats", "analysis.figures", "analysis.timeline",
                     "analysis.replicate", "analysis.sensitivity", "analysis.populations",
                     "analysis.safety_table", "analysis.teleop_kinds", "analysis.closest_approach",
                     "analysis.hand_speeds", "analysis.robot_time"}
    allowed = {"analysis.report": {"analysis.figures"}}  # the report page holds the figures
    for module, imported in import_graph().items():
        assert not (imported & command_lines) - allowed.get(module, set()), (module, imported & command_lines)


def test_the_viewing_package_is_above_the_simulator_not_in_it() -> None:
    assert not (REPO / "teaming" / "sim" / "overlay.py").exists()
    render = _imports(REPO / "teaming" / "sim" / "render.py")
    assert not {m for m in render if m.startswith(("teaming.viewing", "teaming.episode"))}


@pytest.mark.parametrize("path", _files(), ids=lambda p: str(p.relative_to(REPO)))
def test_no_file_over_400_lines(path: Path) -> None:
    assert len(path.read_text().splitlines()) <= MAX_LINES

"""The architecture: imports point downward only (simulator -> skills -> controller families ->
harness -> reports -> command line), and none hides inside a function.

The layers are derived from the import graph, not listed by hand: the harness and everything
that imports it (directly or not) is "harness and up"; the reports are every module that reads
the results store. A new module lands in its layer by what it imports."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# Modules a report may import from the families' side: the registry and the interface.
FAMILY_INTERFACE = {"baselines.registry", "baselines.family", "baselines.base"}


def imports(path: Path, top_level_only: bool = False) -> set[str]:
    """The modules a file imports; ``from benchmark import paper`` counts as
    ``benchmark.paper`` where that is a module of ours."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else ast.walk(tree)
    found = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module:
            subs = {f"{node.module}.{a.name}" for a in node.names} & OURS
            found |= subs or {node.module}
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return found


def modules(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


OURS = {module_name(p) for p in modules("benchmark") + modules("baselines")}
# The package's __getattr__ loads the harness on first use only: not an edge of the layering.
GRAPH = {
    module_name(p): imports(p, top_level_only=p.name == "__init__.py")
    for p in modules("benchmark") + modules("baselines")
}


def importers_of(target: str) -> set[str]:
    """``target`` and every project module that imports it, directly or through others."""
    found, frontier = {target}, {target}
    while frontier:
        frontier = {m for m, deps in GRAPH.items() if deps & frontier} - found
        found |= frontier
    return found


HARNESS_AND_UP = importers_of("benchmark.harness")
REPORTS = importers_of("benchmark.store") - {"benchmark.cli"}


def test_the_derived_layers_hold_what_they_should():
    assert {"benchmark.check", "benchmark.reproduce", "benchmark.cli"} <= HARNESS_AND_UP
    assert {"benchmark.report", "benchmark.tables", "benchmark.notes"} <= REPORTS
    assert not {m for m in HARNESS_AND_UP if m.startswith(("benchmark.sim", "benchmark.skills"))}


@pytest.mark.parametrize("path", modules("baselines"), ids=lambda p: p.name)
def test_controller_families_never_import_the_harness(path):
    assert not imports(path) & HARNESS_AND_UP


@pytest.mark.parametrize(
    "path", modules("benchmark/sim") + modules("benchmark/skills"), ids=lambda p: p.name
)
def test_simulator_and_skills_never_import_controllers_or_the_harness(path):
    found = imports(path)
    assert not {m for m in found if m.startswith("baselines")}
    assert not found & HARNESS_AND_UP


@pytest.mark.parametrize("name", sorted(REPORTS))
def test_reports_import_no_family_module(name):
    families = {m for m in GRAPH[name] if m.startswith("baselines")} - FAMILY_INTERFACE
    assert not families, f"{name} imports {families}: read them through baselines.registry"


def test_no_project_import_is_tucked_inside_a_function_except_the_command_line():
    for path in modules("benchmark") + modules("baselines"):
        # The command line imports per command, so that --help starts fast; the package's
        # __getattr__ loads the harness on first use of ``benchmark.evaluate``.
        if path.name == "cli.py" or path == REPO / "benchmark" / "__init__.py":
            continue
        inner = imports(path) - imports(path, top_level_only=True)
        project = {m for m in inner if m.split(".")[0] in ("benchmark", "baselines")}
        assert not project, f"{path.relative_to(REPO)} imports {project} inside a function"


def test_no_controller_family_imports_torch_in_its_controller():
    for path in modules("baselines"):
        if path.name != "train.py":
            assert "torch" not in imports(path), path

"""The architecture: imports point downward only (simulator -> skills -> rollout -> controller
families -> harness -> reports -> command line), and none hides inside a function."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HARNESS_AND_UP = {
    "benchmark.evaluate",
    "benchmark.report",
    "benchmark.check",
    "benchmark.figures",
    "benchmark.reproduce",
    "benchmark.render_episode",
    "benchmark.bench",
    "benchmark.cli",
    "benchmark.ablation",
}


def imports(path: Path, top_level_only: bool = False) -> set[str]:
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else ast.walk(tree)
    found = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return found


def modules(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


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


def test_no_project_import_is_tucked_inside_a_function_except_the_command_line():
    for path in modules("benchmark") + modules("baselines"):
        if path.name == "cli.py":  # imports per command, so that --help starts fast
            continue
        inner = imports(path) - imports(path, top_level_only=True)
        project = {m for m in inner if m.split(".")[0] in ("benchmark", "baselines")}
        assert not project, f"{path.relative_to(REPO)} imports {project} inside a function"


def test_no_controller_family_imports_torch_in_its_controller():
    for path in modules("baselines"):
        if path.name != "train.py":
            assert "torch" not in imports(path), path

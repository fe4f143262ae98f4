"""The architecture is the folder layout: each subpackage of ``benchmark`` is a layer, the
controller families (``baselines``) are one more, and imports point downward only.

The layers are the packages on disk; their order is the one line of ``benchmark/__init__.py``
that names them from the bottom up. A module belongs to the layer of its package, so a new
module lands in a layer by where it is put, and a new package must be given its place."""

import ast
import re
from pathlib import Path

import pytest

import benchmark

REPO = Path(__file__).resolve().parents[1]
# Modules a report or the protocol may import from the families' side: the registry and the
# interface.
FAMILY_INTERFACE = {"baselines.registry", "baselines.family", "baselines.base"}
FRONT_DOOR = {"benchmark", "benchmark.__main__"}  # the package itself and python -m benchmark


def imports(path: Path, top_level_only: bool = False) -> set[str]:
    """The modules a file imports; ``from benchmark.core import paper`` counts as
    ``benchmark.core.paper`` where that is a module of ours."""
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
GRAPH = {module_name(p): imports(p) for p in modules("benchmark") + modules("baselines")}
PACKAGES = sorted(
    f"benchmark.{p.parent.name}" for p in (REPO / "benchmark").glob("*/__init__.py")
) + ["baselines"]


def _documented_order() -> list[str]:
    line = re.search(r"Layers, from the bottom up: ([^.]+)\.", " ".join(benchmark.__doc__.split()))
    assert line, "benchmark/__init__.py names no layer order"
    names = [n.strip(" `") for n in line.group(1).split(",")]
    return [n if n == "baselines" else f"benchmark.{n}" for n in names]


LAYERS = _documented_order()
RANK = {layer: k for k, layer in enumerate(LAYERS)}


def layer_of(module: str) -> str | None:
    if module in FRONT_DOOR or module.split(".")[0] not in ("benchmark", "baselines"):
        return None
    return "baselines" if module.startswith("baselines") else ".".join(module.split(".")[:2])


def test_every_package_is_a_layer_with_its_place():
    assert sorted(LAYERS) == sorted(PACKAGES), "a package is missing from the layer order"
    no_module_outside = {m for m in OURS if layer_of(m) is None} - FRONT_DOOR
    assert not no_module_outside, f"modules outside every layer: {no_module_outside}"


@pytest.mark.parametrize("module", sorted(OURS - FRONT_DOOR))
def test_imports_point_downward_only(module):
    here = RANK[layer_of(module)]
    upward = {m for m in GRAPH[module] if layer_of(m) and RANK[layer_of(m)] > here}
    assert not upward, f"{module} ({layer_of(module)}) imports a higher layer: {upward}"


def test_each_package_says_what_it_may_import():
    """Its docstring, for the reader; the order above is what the tests hold."""
    for package in PACKAGES:
        path = REPO / package.replace(".", "/") / "__init__.py"
        doc = ast.get_docstring(ast.parse(path.read_text())) or ""
        assert "May import:" in doc, f"{package}'s docstring does not say what it may import"


def test_a_layer_below_the_families_imports_none_of_them():
    for module in OURS - FRONT_DOOR:
        if RANK[layer_of(module)] < RANK["baselines"]:
            assert not {m for m in GRAPH[module] if m.startswith("baselines")}, module


@pytest.mark.parametrize("path", modules("baselines"), ids=lambda p: str(p.relative_to(REPO)))
def test_controller_families_see_no_simulator_internals(path):
    """A family sees observations and emits actions: it may name a profile or a randomisation
    of worlds to train on, but never touches a world or pymunk."""
    found = imports(path)
    internals = ("benchmark.sim.world", "benchmark.sim.batched", "benchmark.sim.chipmunk")
    internals += ("benchmark.sim.goal_zone_spaces",)
    assert not {m for m in found if m.startswith(internals) or m.startswith("pymunk")}


@pytest.mark.parametrize(
    "module",
    sorted(
        m
        for m in OURS
        if layer_of(m) in ("benchmark.protocol", "benchmark.reports", "benchmark.studies")
    ),
)
def test_protocol_reports_and_studies_reach_the_families_through_the_registry(module):
    families = {m for m in GRAPH[module] if m.startswith("baselines")} - FAMILY_INTERFACE
    assert not families, f"{module} imports {families}: read them through baselines.registry"


def test_no_project_import_is_tucked_inside_a_function_except_the_command_line():
    for path in modules("benchmark") + modules("baselines"):
        # The command line imports per command, so that --help starts fast; the package's
        # __getattr__ loads the harness on first use of ``benchmark.evaluate``.
        if module_name(path).startswith("benchmark.cli") or path == REPO / "benchmark/__init__.py":
            continue
        inner = imports(path) - imports(path, top_level_only=True)
        project = {m for m in inner if m.split(".")[0] in ("benchmark", "baselines")}
        assert not project, f"{path.relative_to(REPO)} imports {project} inside a function"


def test_torch_stays_in_the_trainers():
    """Nothing the registry, the harness or the command line loads at import imports torch: a
    controller, a config and every command's --help load without it (a trainer is named by a
    string and imported when a run starts)."""
    top = {
        module_name(p): imports(p, top_level_only=True)
        for p in modules("benchmark") + modules("baselines")
    }
    torch_users = {m for m, deps in top.items() if "torch" in {d.split(".")[0] for d in deps}}
    assert {"baselines.actor_critic.learner", "baselines.sac.learner"} <= torch_users  # it can fail
    loaded, frontier = set(), {"baselines.registry", "benchmark.protocol.harness", "benchmark.cli"}
    while frontier:
        loaded |= frontier
        frontier = {d for m in frontier for d in top.get(m, ()) if d in top} - loaded
    assert not loaded & torch_users, f"loaded with the registry: {loaded & torch_users}"


# A module that must be longer, and why.
LONG_MODULES: dict[str, str] = {}


def test_no_module_is_longer_than_one_person_holds():
    """About 400 lines, but for the exceptions above (with their reasons)."""
    long = {
        module_name(p): n
        for p in modules("benchmark") + modules("baselines")
        if (n := len(p.read_text().splitlines())) > 420
    }
    assert set(long) <= set(LONG_MODULES), long


def test_no_function_is_longer_than_one_screen_unless_it_says_why():
    """80 lines, unless its docstring says it is one function "on purpose" and why."""
    long = []
    for path in modules("benchmark") + modules("baselines"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = node.end_lineno - node.lineno + 1
                if lines > 80 and "on purpose" not in (ast.get_docstring(node) or ""):
                    long.append(f"{module_name(path)}:{node.name} ({lines} lines)")
    assert not long, long


# Inside baselines/, the interface first, then each family's folder after what it builds on: the
# shared actor-critic trainer below DDPG, TD3 and SAC, the plays above the hand-coded skills,
# and the registry, which gathers them all, last.
BASELINES_ORDER = (
    "base",
    "family",
    "handcoded",
    "actor_critic",
    "cmaes",
    "ddpg",
    "td3",
    "sac",
    "plays",
    "registry",
)


def _baselines_part(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "baselines" and len(parts) > 1 else None


@pytest.mark.parametrize("module", sorted(m for m in OURS if _baselines_part(m)))
def test_the_folders_inside_baselines_import_downward_only(module):
    here = _baselines_part(module)
    assert here in BASELINES_ORDER, f"{module}: give baselines/{here} its place in the order"
    rank = BASELINES_ORDER.index(here)
    above = {
        m
        for m in GRAPH[module]
        if (there := _baselines_part(m)) and there != here and BASELINES_ORDER.index(there) > rank
    }
    assert not above, f"{module} imports a folder above its own: {above}"


def test_no_family_looks_up_the_results_folder_itself():
    """A family reads its shipped files from the ``root`` ``make_controller`` hands it: the
    registry is the one place in baselines/ that resolves the default record."""
    readers = [
        p.relative_to(REPO)
        for p in modules("baselines")
        if p != REPO / "baselines/registry.py" and "results_dir" in p.read_text()
    ]
    assert not readers, readers

"""Skills, families and controllers from outside the benchmark get the whole harness: a toy skill
and a toy learned family (``tests/plugins/toy_plugin.py``, installed through entry points) go
through train -> ship -> evaluate -> tables; outside controllers evaluate by ``module:factory``,
by entry point and through ``from benchmark import evaluate``; the SB3 example runs."""

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import benchmark_cli, rooted

import benchmark
from baselines.base import RandomController
from baselines.registry import families, learned_families
from benchmark.core.config import field_range
from benchmark.core.errors import BadInput
from benchmark.core.paper import CMAES_SIGMA0
from benchmark.protocol.harness import records_to_csv
from benchmark.skills import SKILLS

REPO = Path(__file__).resolve().parents[1]
PLUGINS = REPO / "tests" / "plugins"
ENTRY_POINTS = """\
[ssl_benchmark.skills]
toy-reach = toy_plugin:SPEC

[ssl_benchmark.families]
toy = toy_plugin:REGISTERED

[ssl_benchmark.controllers]
mypkg-ctl = toy_plugin:make_outside
"""


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A folder on PYTHONPATH holding the toy package's metadata, as pip would leave it."""
    site = tmp_path_factory.mktemp("site")
    info = site / "toy_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    return site


def bench(root: Path, site: Path | None, *argv: str, cwd: Path | None = None):
    env = rooted(root)
    if site is not None:
        env["PYTHONPATH"] = f"{site}:{PLUGINS}"
    return benchmark_cli([*argv], cwd=cwd or root, env=env)


def test_a_toy_skill_and_family_go_through_train_ship_evaluate_and_the_tables(tmp_path, installed):
    steps = [
        ["train", "toy", "--skill", "toy-reach", "--seed", "1", "--greedy", "true"],
        ["ship", "toy", "--skill", "toy-reach", "--seed", "1"],
        ["evaluate", "--skill", "toy-reach", "--controller", "toy", "--training-seed", "1"],
        ["tables"],
    ]
    for argv in steps:
        proc = bench(tmp_path, installed, *argv)
        assert proc.returncode == 0, (argv, proc.stderr)
    shipped = tmp_path / "results" / "policies" / "toy" / "toy-reach" / "seed1" / "gain.json"
    assert shipped.is_file()
    episodes = tmp_path / "results" / "episodes" / "default" / "toy-reach" / "toy-seed1.csv"
    assert len(episodes.read_text().splitlines()) == 501
    table = (tmp_path / "results" / "table2_success.md").read_text()
    header = next(line for line in table.splitlines() if line.startswith("| skill |"))
    assert header.endswith("| toy |")
    row = next(line for line in table.splitlines() if line.startswith("| toy-reach |"))
    assert (
        "500/500 in its one run (95 % Wilson lower bound 0.992)" in row
    )  # no 1.000 [1.000, 1.000]
    assert "| toy-reach | toy | 1 | 1.000 [" in table


def test_a_bool_flag_and_a_bad_one(tmp_path, installed):
    proc = bench(tmp_path, installed, "train", "toy", "--skill", "toy-reach", "--greedy", "maybe")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "--greedy: must be true or false" in proc.stderr
    assert not (tmp_path / "runs").exists()


def test_an_entry_point_controller_evaluates_and_lands_among_the_other_controllers(
    tmp_path, installed
):
    argv = ["evaluate", "--skill", "toy-reach", "--controller", "mypkg-ctl", "--into-results"]
    proc = bench(tmp_path, installed, *argv)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "results" / "episodes" / "default" / "toy-reach" / "mypkg-ctl.csv").is_file()
    assert bench(tmp_path, installed, "tables").returncode == 0
    table = (tmp_path / "results" / "table2_success.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| mypkg-ctl |"))
    built_in = [s for s in SKILLS if s != "toy-reach"]  # its row's other cells
    assert "Other controllers" in table and row.count("not yet available") == len(built_in)
    assert row.endswith(", n = 500 |")  # its toy-reach cell


def test_a_module_factory_controller_evaluates_from_the_command_line(tmp_path):
    (tmp_path / "mine.py").write_text(
        "import numpy as np\n"
        "class Still:\n"
        "    batchable = True\n"
        "    def reset(self, seed=None): pass\n"
        "    def act(self, obs): return np.zeros((*np.shape(obs)[:-1], 2), np.float32)\n"
        "def make(skill): return Still()\n"
    )
    out = tmp_path / "still.csv"
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "mine:make", "--episodes", "8"]
    proc = bench(tmp_path, None, *argv, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert len(out.read_text().splitlines()) == 9
    wrong = bench(tmp_path, None, *argv[:2], "go-to-ball", *argv[3:])  # 2 outputs, not 3
    assert wrong.returncode == 2 and "must answer shape (3,)" in wrong.stderr


def test_the_command_line_from_another_folder_reads_the_repositorys_policies(tmp_path):
    env = {k: v for k, v in rooted(tmp_path).items() if k != "SSL_BENCH_ROOT"}
    argv = ["evaluate", "--skill", "go-to-ball", "--controller", "ddpg", "--training-seed", "1"]
    written = REPO / "scratch" / "episodes" / "default" / "go-to-ball" / "ddpg-seed1.csv"
    before = written.read_bytes() if written.is_file() else None  # a user's own, kept
    try:
        proc = benchmark_cli([*argv, "--episodes", "4"], cwd=tmp_path, env=env)
        assert proc.returncode == 0, proc.stderr
        assert str(REPO / "scratch") in proc.stdout and not (tmp_path / "results").exists()
        assert not (tmp_path / "scratch").exists()
    finally:  # the test leaves the repository's scratch/ as it found it
        if before is None:
            written.unlink(missing_ok=True)
        else:
            written.write_bytes(before)


def test_evaluate_any_controller_object_returns_records_and_a_summary():
    result = benchmark.evaluate(RandomController("turn-and-shoot"), "turn-and-shoot", episodes=6)
    assert [r["episode"] for r in result.records] == list(range(6))
    s = result.summary
    assert s.episodes == 6 and s.successes == sum(r["success"] for r in result.records)
    assert 0.0 <= s.ci95[0] <= s.success_rate <= s.ci95[1] <= 1.0
    by_name = benchmark.evaluate("random", "turn-and-shoot", episodes=6, workers=1)
    # a name or an object: the same episodes (as files: a record's NaN, no goal-line crossing,
    # is another object once a worker has sent it)
    assert records_to_csv(by_name.records) == records_to_csv(result.records)


class Closure:
    """Not picklable (holds a lambda): the forked workers must not need to pickle it."""

    batchable = False

    def __init__(self):
        self.zero = lambda: np.zeros(3, np.float32)

    def reset(self, seed=None):
        pass

    def act(self, obs):
        return self.zero()


def test_the_protocol_is_checked_before_any_episode():
    assert (
        benchmark.evaluate(Closure(), "go-to-ball", episodes=30, workers=2).summary.episodes == 30
    )
    bad = Closure()
    bad.batchable = "yes"
    with pytest.raises(BadInput, match="batchable must be True or False"):
        benchmark.evaluate(bad, "go-to-ball", episodes=2)
    with pytest.raises(BadInput, match="has no reset"):
        benchmark.evaluate(object(), "go-to-ball", episodes=2)
    with pytest.raises(BadInput, match="unknown skill"):
        benchmark.evaluate(Closure(), "dribble", episodes=2)


@pytest.mark.slow
def test_the_stable_baselines3_example_evaluates_through_the_command_line(tmp_path):
    env = {**rooted(tmp_path), "SB3_MODEL": str(tmp_path / "model.zip")}
    example = REPO / "examples" / "sb3_controller.py"
    trained = subprocess.run(
        [sys.executable, str(example), "--steps", "256"], env=env, capture_output=True, text=True
    )
    assert trained.returncode == 0, trained.stderr
    argv = ["evaluate", "--skill", "go-to-ball", "--controller", "examples.sb3_controller:make"]
    proc = subprocess.run(
        [sys.executable, "-m", "benchmark", *argv, "--episodes", "6"],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "examples.sb3_controller:make: success" in proc.stdout
    wrapper = example.read_text().split("class SB3Controller")[1].split("\n\n\ndef")[0]
    assert len(wrapper.strip().splitlines()) < 15


def test_every_skill_spec_matches_its_environment():
    for spec in SKILLS.values():
        env = spec.env()
        assert env.observation_space.shape == (spec.obs_dim,)
        assert env.action_space.shape == (spec.action_dim,)
        assert getattr(env, "kick_index", None) == spec.kick_index


def test_every_built_in_skill_has_an_entry_in_each_per_skill_table():
    from baselines.ddpg.config import OURS, PAPER
    from baselines.handcoded import make_handcoded
    from baselines.td3.config import TD3_OURS

    for skill in ("go-to-ball", "turn-and-shoot", "shoot-goalie"):
        assert skill in SKILLS and skill in PAPER and skill in OURS and skill in TD3_OURS
        assert skill in CMAES_SIGMA0
        make_handcoded(skill)
    with pytest.raises(BadInput, match="no hand-coded skill"):
        make_handcoded("dribble")


def test_every_config_field_declares_its_valid_range():
    for fam in learned_families():
        for f in dataclasses.fields(fam.config):
            if f.name != "skill":
                assert field_range(f) is not None, f"{fam.config.__name__}.{f.name}"


def test_every_registered_family_has_help_and_a_unique_name():
    names = [f.name for f in families()]
    assert len(names) == len(set(names))
    assert all(f.about for f in families())


def test_a_non_learned_family_makes_a_controller_for_every_skill_it_is_said_to_play():
    from baselines.registry import make_controller, never_plays

    for fam in families():
        if not fam.learned:
            for skill in SKILLS:
                if never_plays(fam.name, skill) is None:
                    make_controller(fam.name, skill)  # e.g. scripted: demonstration skills only


def test_an_outside_controllers_files_are_named_without_a_colon(tmp_path):
    from benchmark.protocol.harness import Cell
    from benchmark.protocol.store import cell_files, controllers_with_files

    cell = Cell("go-to-ball", "mypkg.ctl:make")
    path = cell.episodes_path(tmp_path)
    assert path.name == "mypkg.ctl+make.csv"  # Windows takes no colon in a file name
    path.parent.mkdir(parents=True)
    shutil.copy(REPO / "results" / "episodes" / "default" / "go-to-ball" / "random.csv", path)
    assert controllers_with_files(tmp_path, "default") == ["mypkg.ctl:make"]
    assert cell_files(tmp_path, "go-to-ball", "mypkg.ctl:make") == [(None, path)]


NAMED = (
    "import numpy as np\n"
    "class Still:\n"
    "    batchable = True\n"
    "    name = {name!r}\n"
    "    def reset(self, seed=None): pass\n"
    "    def act(self, obs): return np.zeros((*np.shape(obs)[:-1], 2), np.float32)\n"
    "def make(skill): return Still()\n"
)


def test_an_outside_controller_declares_its_row_and_reproduce_finds_it_again(tmp_path, monkeypatch):
    from benchmark.protocol.harness import Cell, make_cell_controller
    from benchmark.protocol.reproduce import _cells
    from benchmark.protocol.store import controllers_with_files, declared_reference

    (tmp_path / "mine.py").write_text(NAMED.format(name="still-bot"))
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "mine:make", "--episodes", "4"]
    proc = bench(tmp_path, None, *argv)
    assert proc.returncode == 0, proc.stderr
    path = tmp_path / "scratch" / "episodes" / "default" / "shoot-goalie" / "still-bot.csv"
    assert path.is_file() and "shoot-goalie/still-bot:" in proc.stdout
    assert controllers_with_files(tmp_path / "scratch", "default") == ["still-bot"]
    assert declared_reference(path) == "mine:make"

    monkeypatch.syspath_prepend(str(tmp_path))
    cells = dict(_cells(tmp_path / "scratch"))
    named = Cell("shoot-goalie", "mine:make", row="still-bot")
    assert named in cells and cells[named] is None  # runnable, under its declared row
    assert named.episodes_path(tmp_path).name == "still-bot.csv"
    (tmp_path / "mine.py").write_text(NAMED.format(name="renamed"))
    monkeypatch.delitem(sys.modules, "mine", raising=False)
    with pytest.raises(BadInput, match="declares the name 'renamed'; its files are 'still-bot'"):
        make_cell_controller(named)


def test_evaluate_makes_an_outside_controller_once(tmp_path):
    """Its name and its episodes come from one object: a factory may load a model."""
    factory = NAMED.format(name="still-bot").replace(
        "def make(skill): return Still()",
        "def make(skill):\n    print('made', flush=True)\n    return Still()",
    )
    (tmp_path / "mine.py").write_text(factory)
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "mine:make", "--episodes", "4"]
    proc = bench(tmp_path, None, *argv)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines().count("made") == 1


@pytest.mark.parametrize(
    "name, why",
    [
        ("a:b", "must be 1-64 letters"),
        ("ddpg-seed1", "without '-seed'"),
        ("ddpg", "is already a controller's"),
        (7, "must be 1-64 letters"),
    ],
)
def test_a_bad_declared_name_is_a_one_line_error_before_any_episode(tmp_path, name, why):
    (tmp_path / "mine.py").write_text(NAMED.format(name=name))
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "mine:make", "--episodes", "4"]
    proc = bench(tmp_path, None, *argv)
    assert proc.returncode == 2 and why in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "scratch").exists()


KICKER = (
    "import numpy as np\n"
    "class Kicker:\n"
    "    batchable = True\n"
    "    def reset(self, seed=None): pass\n"
    "    def act(self, obs):\n"
    "        return np.tile(np.array([0.0, 1.0], np.float32), (*np.shape(obs)[:-1], 1))\n"
    "def make(skill): return Kicker()\n"
)


def test_an_outside_controllers_protocol_run_goes_to_its_own_record(tmp_path):
    """500 episodes of an outside controller are the protocol, but the committed record is
    only read: they land in the user's record unless contributed with --into-results."""
    (tmp_path / "kicker.py").write_text(KICKER)
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "kicker:make"]
    cell = Path("episodes", "default", "shoot-goalie", "kicker+make.csv")
    proc = bench(tmp_path, None, *argv)
    assert proc.returncode == 0, proc.stderr
    mine = tmp_path / "scratch" / "record" / cell
    assert len(mine.read_text().splitlines()) == 501 and "--into-results" in proc.stdout
    assert not (tmp_path / "results" / cell).exists()
    proc = bench(tmp_path, None, *argv, "--into-results")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "results" / cell).read_bytes() == mine.read_bytes()
    argv = ["evaluate", "--skill", "shoot-goalie", "--controller", "handcoded", "--into-results"]
    proc = bench(tmp_path, None, *argv)
    assert proc.returncode == 2 and "--into-results contributes" in proc.stderr, proc.stderr


def test_installed_skills_load_when_first_asked_not_at_import(tmp_path):
    info = tmp_path / "broken_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[ssl_benchmark.skills]\nbroken = no_such_module:SPEC\n")
    env = {**rooted(tmp_path), "PYTHONPATH": f"{tmp_path}:{REPO}"}

    def run(code: str) -> subprocess.CompletedProcess:
        argv = [sys.executable, "-c", code]
        return subprocess.run(argv, env=env, cwd=tmp_path, capture_output=True, text=True)

    assert run("import benchmark, baselines.registry, benchmark.protocol.harness").returncode == 0
    asked = run("from benchmark.skills import SKILLS; print(len(SKILLS))")
    assert asked.returncode != 0 and "no_such_module" in asked.stderr

"""CMA-ES linear policies: reproducible and resumable training, policy files, bad input."""

import csv
import hashlib
import json
import lzma
import shutil
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import benchmark_cli, rooted

import baselines.cmaes.train as cmaes_train
from baselines.cmaes.policy import LinearPolicy, load_policy, n_params
from baselines.cmaes.train import CmaesConfig, play_candidates, train
from benchmark.core.errors import BadInput
from benchmark.core.seeds import TRAIN_VALIDATION_BASE
from benchmark.skills import skill_spec
from benchmark.training.runs import (
    CHECKPOINT,
    LOG,
    POLICY,
    SHIPPED_LOG,
    VALIDATION,
    RunError,
    load_checkpoint,
)

# Small but real: the trainer's code paths, a few seconds in all.
SMALL = CmaesConfig(
    skill="shoot-goalie",
    seed=5,
    generations=4,
    population=4,
    episodes_per_candidate=2,
    validation_episodes=4,
    checkpoint_every=2,
)


def test_policy_shapes_and_normalisation():
    for skill, dims in {"go-to-ball": 14, "turn-and-shoot": 10, "shoot-goalie": 16}.items():
        scales = skill_spec(skill).obs_scales
        assert len(scales) == dims and all(s > 0 for s in scales)
    theta = np.arange(n_params("turn-and-shoot"), dtype=float) / 100
    policy = LinearPolicy("turn-and-shoot", theta)
    obs = np.linspace(-1, 1, 10).astype(np.float32)
    scales = np.asarray(skill_spec("turn-and-shoot").obs_scales)
    expected = np.tanh(policy.w @ (obs / scales) + policy.b)
    np.testing.assert_allclose(policy.act(obs), expected, rtol=1e-6)


def test_saved_policy_reloads_with_identical_actions_single_and_batched(tmp_path):
    rng = np.random.default_rng(0)
    policy = LinearPolicy("go-to-ball", rng.normal(size=n_params("go-to-ball")), {"seed": 1})
    path = tmp_path / "p.json"
    path.write_text(policy.to_json())
    again = load_policy(path, "go-to-ball")
    obs = rng.normal(size=(7, 14)).astype(np.float32)
    np.testing.assert_array_equal(again.act(obs), policy.act(obs))
    batch = policy.act(obs)
    for i, o in enumerate(obs):
        np.testing.assert_array_equal(again.act(o), batch[i])
    assert json.loads(path.read_text())["metadata"] == {"seed": 1}


def run(tmp_path: Path, name: str, config=SMALL, **kwargs) -> Path:
    folder = tmp_path / name
    train(config, folder, show=False, **kwargs)
    return folder


def test_same_seed_same_strategy_trajectory_whatever_the_workers(tmp_path):
    a, b = run(tmp_path, "a", workers=1), run(tmp_path, "b", workers=2)
    c = run(tmp_path, "c", replace(SMALL, seed=6), workers=1)
    fitness_columns = [line.split(",")[:8] for line in (a / LOG).read_text().splitlines()]
    assert fitness_columns == [line.split(",")[:8] for line in (b / LOG).read_text().splitlines()]
    assert (a / POLICY).read_text() == (b / POLICY).read_text()
    assert (a / "policy_mean.json").read_text() != (c / "policy_mean.json").read_text()


def test_the_log_keeps_the_runs_cpu_seconds_its_workers_included(tmp_path):
    from benchmark.protocol.provenance import training_compute

    for workers in (1, 2):
        folder = run(tmp_path, f"w{workers}", workers=workers)
        cpu = [float(r["cpu_s"]) for r in csv.DictReader((folder / LOG).open())]
        assert len(cpu) == SMALL.generations and cpu[0] > 0 and cpu == sorted(cpu)
        assert training_compute(folder)["training_cpu_s"] == cpu[-1]


def test_numpy_global_generator_untouched(tmp_path):
    np.random.seed(123)
    before = np.random.get_state()
    run(tmp_path, "a", workers=1)
    after = np.random.get_state()
    assert before[0] == after[0] and before[2:] == after[2:]
    np.testing.assert_array_equal(before[1], after[1])


@pytest.mark.parametrize("validate_every", [None, 1])
def test_resume_after_a_kill_equals_the_uninterrupted_run(validate_every, tmp_path, monkeypatch):
    """With ``validate_every`` (tuning's curve) the curve resumes too, and each validation is
    told as it is measured."""
    config = replace(SMALL, validate_every=validate_every)
    told = []
    whole = run(tmp_path, "whole", config, workers=1, on_validation=lambda *a: told.append(a))
    save = cmaes_train.save_checkpoint

    def save_then_die(run_dir, family, config, state):
        save(run_dir, family, config, state)
        if state["generation"] == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(cmaes_train, "save_checkpoint", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path, "killed", config, workers=1)
    monkeypatch.setattr(cmaes_train, "save_checkpoint", save)
    saved = load_checkpoint(tmp_path / "killed", "cmaes", asdict(config.resolved()))
    assert saved["generation"] == 2
    train(config, tmp_path / "killed", resume=True, show=False, workers=1)
    for name in (POLICY, "policy_best.json"):
        assert (whole / name).read_text() == (tmp_path / "killed" / name).read_text()
    if validate_every is None:
        assert not told and not (whole / VALIDATION).exists()
    else:
        curve = json.loads((whole / VALIDATION).read_text())
        assert (tmp_path / "killed" / VALIDATION).read_text() == (whole / VALIDATION).read_text()
        assert list(curve["successes"]) == [f"generation{g:06d}" for g in (1, 2, 3, 4)]
        assert told == [(int(name[-6:]), k / 4) for name, k in curve["successes"].items()]
    strip = lambda p: [line.split(",")[:8] for line in (p / LOG).read_text().splitlines()]
    assert strip(whole) == strip(tmp_path / "killed")


def test_flat_fitness_training_runs_every_generation(tmp_path):
    # At sigma0 = 0.1 no shoot-goalie candidate scores early on: every fitness is -1.
    folder = run(tmp_path, "flat", replace(SMALL, generations=6), workers=1)
    rows = (folder / LOG).read_text().splitlines()[1:]
    assert len(rows) == 6
    assert {row.split(",")[4] for row in rows} == {"-1.0000"}  # the worst was -1 throughout


def test_fitness_seeds_are_shared_and_in_the_training_range():
    seeds = {tuple(cmaes_train.generation_seeds(SMALL, g)) for g in range(3)}
    assert len(seeds) == 3
    assert all(0 <= s < TRAIN_VALIDATION_BASE for g in seeds for s in g)


@pytest.mark.slow
def test_a_short_run_improves_fitness_on_go_to_ball(tmp_path):
    config = CmaesConfig(
        skill="go-to-ball",
        seed=0,
        generations=12,
        population=8,
        episodes_per_candidate=2,
        validation_episodes=2,
    )
    folder = run(tmp_path, "gtb", config, workers=2)
    mean = load_policy(folder / "policy_mean.json")
    seeds = np.arange(100, 116)
    start = play_candidates("go-to-ball", "default", np.zeros((1, n_params("go-to-ball"))), seeds)
    end = play_candidates("go-to-ball", "default", mean.theta[None], seeds)
    assert end["returns"].mean() > start["returns"].mean() + 50


def cli(tmp_path, *argv):
    return benchmark_cli([*argv], cwd=tmp_path, env=rooted(tmp_path))


def assert_one_line_error(proc):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), proc.stderr


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cmaes") / "run"
    train(SMALL, folder, show=False, workers=1)
    return folder


TRAIN = ["train", "cmaes", "--skill", "shoot-goalie", "--seed", "5", "--generations", "4"]
SMALL_FLAGS = [
    "--population",
    "4",
    "--episodes-per-candidate",
    "2",
    "--validation-episodes",
    "4",
    "--checkpoint-every",
    "2",
]


@pytest.mark.parametrize(
    "case",
    ["corrupt", "truncated", "other-config", "other-skill", "zero-generations"],
)
def test_bad_training_input_is_one_line_and_overwrites_nothing(case, tmp_path, finished_run):
    """(--resume with no checkpoint at all starts the run over: the test below.)"""
    folder = tmp_path / "run"
    folder.mkdir()
    data = (finished_run / CHECKPOINT).read_bytes()
    data = {"corrupt": b"not a pickle", "truncated": data[: len(data) // 2]}.get(case, data)
    (folder / CHECKPOINT).write_bytes(data)
    argv = [*TRAIN, *SMALL_FLAGS, "--resume", "--out", str(folder)]
    if case == "other-config":
        argv[argv.index("--population") + 1] = "6"
    if case == "other-skill":
        argv[argv.index("shoot-goalie")] = "turn-and-shoot"
    if case == "zero-generations":
        argv[argv.index("--generations") + 1] = "0"
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert_one_line_error(cli(tmp_path, *argv))
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before


def test_a_new_run_refuses_to_overwrite_a_run(tmp_path, finished_run):
    proc = cli(tmp_path, *TRAIN, *SMALL_FLAGS, "--out", str(finished_run))
    assert_one_line_error(proc)
    assert "--resume" in proc.stderr


def test_ship_copies_small_files_and_never_replaces_silently(tmp_path, finished_run):
    argv = ["ship", "cmaes", "--skill", "shoot-goalie", "--seed", "5", "--run", str(finished_run)]
    argv += ["--allow-short"]  # SMALL is not the protocol's config
    proc = cli(tmp_path, *argv)
    assert proc.returncode == 0, proc.stderr
    dest = tmp_path / "results" / "policies" / "cmaes" / "shoot-goalie" / "seed5"
    assert sorted(p.name for p in dest.iterdir()) == [SHIPPED_LOG, POLICY, "shipped.json"]
    record = json.loads((dest / "shipped.json").read_text())
    assert record["protocol"] is False and record["differs"]["generations"]["protocol"] == 1000
    assert record["sha256"][POLICY] == hashlib.sha256((dest / POLICY).read_bytes()).hexdigest()
    # the log ships xz-compressed, byte for byte the run's (its sha256 is the run's log.csv's)
    log = lzma.decompress((dest / SHIPPED_LOG).read_bytes())
    assert log == (finished_run / LOG).read_bytes()
    assert record["sha256"][LOG] == hashlib.sha256(log).hexdigest()
    assert_one_line_error(cli(tmp_path, *argv))
    assert cli(tmp_path, *argv, "--force").returncode == 0
    assert_one_line_error(cli(tmp_path, "ship", "cmaes", "--skill", "go-to-ball", "--seed", "9"))


def test_a_ship_past_the_policies_budget_is_refused_whole(tmp_path, finished_run):
    """A ship that would take results/policies past its budget is refused in one line before
    the shipped folder changes: no ship can land a record its budget test rejects. At the
    budget to the byte it ships."""
    from benchmark.protocol.shipping import POLICIES_BUDGET_BYTES
    from benchmark.training.runs import tree_bytes

    argv = ["ship", "cmaes", "--skill", "shoot-goalie", "--seed", "5", "--run", str(finished_run)]
    argv += ["--allow-short", "--no-cells"]
    assert cli(tmp_path, *argv).returncode == 0
    policies = tmp_path / "results" / "policies"
    dest = policies / "cmaes" / "shoot-goalie" / "seed5"
    shipped = {p.name: p.read_bytes() for p in dest.iterdir()}
    filler = policies / "filler.bin"
    with filler.open("wb") as f:  # sparse: its size counts, its bytes take no disk
        f.truncate(POLICIES_BUDGET_BYTES - tree_bytes(policies))
    assert cli(tmp_path, *argv, "--force").returncode == 0  # the same run again: at the budget
    with filler.open("ab") as f:
        f.truncate(filler.stat().st_size + 1)
    proc = cli(tmp_path, *argv, "--force")
    assert_one_line_error(proc)
    assert "over its budget of 64.00 MB" in proc.stderr
    assert {p.name: p.read_bytes() for p in dest.iterdir()} == shipped
    assert sorted(p.name for p in dest.parent.iterdir()) == ["seed5"]  # no staging left


def copy_run(finished_run, where):
    shutil.copytree(finished_run, where)
    return where


def test_ship_refuses_a_run_of_another_skill_seed_a_corrupt_policy_and_a_short_run(
    tmp_path, finished_run
):
    ship = ["ship", "cmaes", "--run", str(finished_run)]
    other_skill = cli(tmp_path, *ship, "--skill", "go-to-ball", "--seed", "5", "--allow-short")
    assert_one_line_error(other_skill)
    assert "is shoot-goalie seed 5, not go-to-ball seed 5" in other_skill.stderr
    other_seed = cli(tmp_path, *ship, "--skill", "shoot-goalie", "--seed", "7", "--allow-short")
    assert "not shoot-goalie seed 7" in other_seed.stderr
    short = cli(tmp_path, *ship, "--skill", "shoot-goalie", "--seed", "5")
    assert_one_line_error(short)
    assert "not the protocol's run (generations 4 (protocol 1000)" in short.stderr
    corrupt = copy_run(finished_run, tmp_path / "corrupt")
    policy = json.loads((corrupt / POLICY).read_text())
    (corrupt / POLICY).write_text(json.dumps({"format": "x", "metadata": policy["metadata"]}))
    proc = cli(
        tmp_path,
        "ship",
        "cmaes",
        "--run",
        str(corrupt),
        "--skill",
        "shoot-goalie",
        "--seed",
        "5",
        "--allow-short",
    )
    assert_one_line_error(proc)
    assert "its policy does not load" in proc.stderr
    assert not (tmp_path / "results" / "policies").exists()  # nothing was copied


@pytest.mark.slow
def test_a_short_shipped_run_stays_out_of_every_aggregate(tmp_path, finished_run):
    """train short -> ship --allow-short -> evaluate -> tables: the seed's own row is marked,
    and the family's headline cell, its interval, the comparisons and the claims are those of
    the protocol's seeds alone, as if the short seed had never been shipped."""
    repo = Path(__file__).resolve().parents[1] / "results"
    mine = tmp_path / "results"
    for seed in (1, 2, 3):  # the protocol's shipped CMA-ES shoot-goalie runs and their files
        for part in (f"policies/cmaes/shoot-goalie/seed{seed}",):
            shutil.copytree(repo / part, mine / part)
        name = f"episodes/default/shoot-goalie/cmaes-seed{seed}.csv"
        (mine / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(repo / name, mine / name)
    assert cli(tmp_path, "tables").returncode == 0
    before = {n: (mine / n).read_text() for n in ("table2_success.csv", "claims.md")}
    before_md = (mine / "table2_success.md").read_text()

    argv = ["ship", "cmaes", "--skill", "shoot-goalie", "--seed", "5", "--run", str(finished_run)]
    assert cli(tmp_path, *argv, "--allow-short").returncode == 0
    evaluate = ["evaluate", "--skill", "shoot-goalie", "--controller", "cmaes"]
    assert cli(tmp_path, *evaluate, "--training-seed", "5").returncode == 0
    assert cli(tmp_path, "tables").returncode == 0
    table = (mine / "table2_success.md").read_text()
    row = next(
        line for line in table.splitlines() if line.startswith("| shoot-goalie | CMA-ES | 5")
    )
    assert "**not the protocol: its run is not the protocol's (" in row and "generations 4" in row
    headline = next(line for line in table.splitlines() if line.startswith("| shoot-goalie |"))
    was = next(line for line in before_md.splitlines() if line.startswith("| shoot-goalie |"))
    cell = was.split(" | ")[3].split(" (paper")[0]  # CMA-ES's pooled entry over seeds 1-3
    assert f"{cell} **seed 5 left out: not the protocol**" in headline
    rows = (mine / "table2_success.csv").read_text().splitlines()
    pooled = next(r for r in rows if ",CMA-ES,cmaes,all seeds," in r and "shoot-goalie" in r)
    assert pooled.endswith("over 3 training seeds; seed 5 left out: not the protocol")
    assert (mine / "claims.md").read_text() == before["claims.md"]
    comparisons = (mine / "comparisons.csv").read_text()
    assert "cmaes-seed5" not in comparisons and "cmaes-seed3" in comparisons


def evaluate_policy(tmp_path, skill: str, policy: Path, out: Path):
    """``evaluate`` of a CMA-ES policy file on ``skill``, three episodes into ``out``."""
    argv = ["evaluate", "--skill", skill, "--controller", "cmaes", "--policy", str(policy)]
    return cli(tmp_path, *argv, "--episodes", "3", "--out", str(out))


def test_evaluate_rejects_a_policy_of_another_skill(tmp_path, finished_run):
    out = tmp_path / "e.csv"
    proc = evaluate_policy(tmp_path, "turn-and-shoot", finished_run / POLICY, out)
    assert_one_line_error(proc)
    assert "shoot-goalie policy" in proc.stderr and not out.exists()


def test_evaluate_a_policy_file(tmp_path, finished_run):
    out = tmp_path / "e.csv"
    proc = evaluate_policy(tmp_path, "shoot-goalie", finished_run / POLICY, out)
    assert proc.returncode == 0, proc.stderr
    assert len(out.read_text().splitlines()) == 4


def test_a_corrupt_policy_or_a_missing_checkpoint_is_a_clear_error(tmp_path):
    bad = tmp_path / "p.json"
    bad.write_text('{"format": "ssl-bench linear policy v1", "skill": "go-to-ball"')
    with pytest.raises(ValueError, match="corrupt"):
        load_policy(bad)
    with pytest.raises(RunError):
        load_checkpoint(tmp_path, "cmaes", {})


def test_a_randomised_run_is_reproducible_and_trains_on_other_worlds(tmp_path):
    plain = replace(SMALL, skill="go-to-ball", generations=2)  # a reward that is not flat
    robust = replace(plain, randomise=True)
    for config, name in ((robust, "a"), (robust, "b"), (plain, "plain")):
        train(config, tmp_path / name, show=False, workers=1)
    fitness = (
        lambda name: [  # noqa: E731
            line.split(",")[3] for line in (tmp_path / name / LOG).read_text().splitlines()[1:]
        ]
    )
    assert fitness("a") == fitness("b")  # the same training seed: the same worlds
    assert fitness("a") != fitness("plain")


SHIPPED_SHOOT_GOALIE = (
    Path(__file__).parents[1] / "results/policies/cmaes/shoot-goalie/seed3/policy.json"
)


@pytest.mark.parametrize("skill", ["go-to-ball", "turn-and-shoot", "shoot-goalie"])
def test_candidates_on_a_batched_world_play_the_reference_episodes(skill):
    # Candidates that drive, turn, grab and kick, so that returns differ: random ones far from
    # 0, and for shoot-goalie (where nearly all of those return -1) around a shipped policy that
    # scores.
    thetas = np.random.default_rng(1).normal(0.0, 0.5, (6, n_params(skill)))
    if skill == "shoot-goalie":
        thetas = 0.1 * thetas + load_policy(SHIPPED_SHOOT_GOALIE).theta
    seeds = np.array([3, 17, 29])
    reference = play_candidates(skill, "default", thetas, seeds)
    batched = play_candidates(skill, "default", thetas, seeds, world="batched")
    assert len(np.unique(reference["returns"])) > 1
    np.testing.assert_array_equal(batched["returns"], reference["returns"])
    np.testing.assert_array_equal(batched["success"], reference["success"])


@pytest.mark.slow
def test_a_batched_world_run_equals_the_reference_run(tmp_path):
    # One scene per space is its World bit for bit (tests/test_batched.py), so the whole run is
    # the reference run (measured over 100 generations of go-to-ball seed 1: docs/families.md).
    plain = replace(SMALL, skill="go-to-ball", generations=3)
    train(plain, tmp_path / "reference", show=False, workers=1)
    train(replace(plain, world="batched"), tmp_path / "batched", show=False, workers=2)
    columns = (
        lambda name: [  # noqa: E731
            line.split(",")[:8] for line in (tmp_path / name / LOG).read_text().splitlines()
        ]
    )
    assert columns("batched") == columns("reference")
    theta = lambda name: load_policy(tmp_path / name / POLICY).theta  # noqa: E731
    np.testing.assert_array_equal(theta("batched"), theta("reference"))


def test_a_batched_world_cannot_randomise():
    with pytest.raises(BadInput, match="cannot randomise"):
        replace(SMALL, randomise=True, world="batched").resolved()


def test_resume_before_the_first_checkpoint_starts_over_and_says_so(tmp_path, capsys):
    """A run killed before its first checkpoint leaves a folder with nothing to resume: --resume
    starts it over (the same run a fresh start trains), never a refusal."""
    folder = tmp_path / "early"
    folder.mkdir()
    (folder / "config.json").write_text("{}")  # what a killed start may leave
    train(SMALL, folder, resume=True, show=False, workers=1)
    assert "no checkpoint yet" in capsys.readouterr().out
    fresh = tmp_path / "fresh"
    train(SMALL, fresh, show=False, workers=1)
    assert (folder / POLICY).read_bytes() == (fresh / POLICY).read_bytes()

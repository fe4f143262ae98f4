"""The evaluation harness, reports and threshold check."""

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import benchmark_cli, rooted

from baselines.family import Family
from baselines.registry import make_controller, register
from benchmark.core.errors import BadInput
from benchmark.core.paths import split_run_name
from benchmark.core.seeds import EVAL_SEED_BASE, eval_seeds
from benchmark.protocol.harness import Cell, evaluate, records_to_csv, write_records
from benchmark.protocol.record import Record
from benchmark.protocol.store import read_episodes
from benchmark.skills import rollout
from benchmark.skills.rollout import run_episodes
from benchmark.studies.check import load_thresholds, record_problems, run_check, threshold_line
from benchmark.studies.steps import every_table, stale_tables, write_tables

REPO = Path(__file__).resolve().parents[1]


class FirstObservationRecorder:
    """Remembers the first observation of each episode; always stands still."""

    batchable = False
    seen: dict[str, list] = {}

    def __init__(self, skill, tag):
        self.skill, self.tag, self.fresh = skill, tag, False
        self.seen.setdefault(tag, [])

    def reset(self, seed=None):
        self.fresh = True

    def act(self, obs):
        if self.fresh:
            self.seen[self.tag].append(np.array(obs))
            self.fresh = False
        return np.zeros(3 if self.skill != "shoot-goalie" else 2, np.float32)


register(Family("recorder-a", lambda skill, **_: FirstObservationRecorder(skill, "a"), "a test's"))
register(Family("recorder-b", lambda skill, **_: FirstObservationRecorder(skill, "b"), "a test's"))


def test_cells_are_paired_on_the_evaluation_seeds():
    a = evaluate(Cell("go-to-ball", "recorder-a"), 6, workers=1)
    b = evaluate(Cell("go-to-ball", "recorder-b"), 6, workers=1)
    assert [r["seed"] for r in a] == [EVAL_SEED_BASE + i for i in range(6)]
    assert [r["seed"] for r in a] == [r["seed"] for r in b]
    np.testing.assert_array_equal(
        np.stack(FirstObservationRecorder.seen["a"]), np.stack(FirstObservationRecorder.seen["b"])
    )


@pytest.mark.parametrize("skill", ["go-to-ball", "turn-and-shoot", "shoot-goalie"])
def test_a_kept_environment_plays_each_episode_as_a_new_one_would(skill):
    # a Worlds keeps its environments for the next call (a run of cells reuses them)
    controller = make_controller("handcoded", skill)
    episodes = list(enumerate(eval_seeds(12)))
    worlds = rollout.Worlds()
    kept = run_episodes(skill, "reality-gap", controller, episodes, batch=1, worlds=worlds)
    assert len(worlds.envs(skill, "reality-gap", 1)) == 1
    assert worlds.envs(skill, "reality-gap", 1)[0] is worlds.envs(skill, "reality-gap", 1)[0]
    fresh = []
    for episode in episodes:
        fresh += run_episodes(skill, "reality-gap", controller, [episode], batch=1)
    assert len({r["end_reason"] for r in kept}) > 1 or any(r["success"] for r in kept)
    assert records_to_csv(kept) == records_to_csv(fresh)


@pytest.mark.parametrize("skill", ["go-to-ball", "turn-and-shoot", "shoot-goalie"])
def test_cell_twice_gives_identical_csv_whatever_the_workers(skill):
    one = records_to_csv(evaluate(Cell(skill, "handcoded"), 60, workers=1))
    two = records_to_csv(evaluate(Cell(skill, "handcoded"), 60, workers=2))
    assert one == two
    assert one.splitlines()[0] == "episode,seed,success,time_s,steps,return,crossing_y,end_reason"
    assert len(one.splitlines()) == 61


def test_tables_from_episode_files(tmp_path):
    records = evaluate(Cell("shoot-goalie", "handcoded"), 40, workers=1)
    write_records(records, Cell("shoot-goalie", "handcoded").episodes_path(tmp_path))
    tables = every_table(Record.load(tmp_path))
    t2 = tables[tmp_path / "table2_success.csv"].splitlines()
    successes = sum(r["success"] for r in records)
    row = next(line for line in t2 if line.startswith("shoot-goalie,shoot-goalie,hand-coded"))
    assert f",40,{successes}," in row
    assert row.endswith(',0.978,"NOT THE PROTOCOL: 40 episodes, not the protocol\'s 500"')
    assert "**not the protocol: 40 episodes" in tables[tmp_path / "table2_success.md"]
    assert "not available" in next(line for line in t2 if ",trained," in line)
    md = tables[tmp_path / "table2_success.md"]
    assert "not yet available (paper 0.999)" in md
    assert stale_tables(Record.load(tmp_path))  # nothing written yet
    write_tables(Record.load(tmp_path))
    assert stale_tables(Record.load(tmp_path)) == []


def write_toml(path, text):
    path.write_text(text)
    return path


def _mixed_shipped_run(episodes: int) -> tuple[str, int]:
    """A shipped DDPG run (skill, seed) that fails some but not most of its first
    ``episodes``, read from its committed default file (whichever runs are shipped now)."""
    record = Record.load(REPO / "results")
    for skill in ("go-to-ball", "turn-and-shoot", "shoot-goalie"):
        for seed, path in record.cell_files(skill, "ddpg", "default"):
            rate = record.episodes(path)["success"].to_numpy(bool)[:episodes].mean()
            if 0.1 <= rate <= 0.9:
                return skill, seed
    raise AssertionError("no shipped DDPG run both fails and succeeds early")


def test_check_fails_above_and_passes_below_the_measured_rate(tmp_path):
    # A shipped run that fails some of its first 20 episodes: both thresholds can bite.
    skill, seed = _mixed_shipped_run(20)
    records = evaluate(Cell(skill, "ddpg", training_seed=seed), 20, workers=1)
    rate = sum(r["success"] for r in records) / 20
    above, below = rate + 0.05, rate - 0.05
    assert 0.0 < below < rate < above <= 1.0
    write_tables(Record.load(tmp_path))
    high = write_toml(tmp_path / "high.toml", f"[{skill}]\nddpg-seed{seed} = {above}\n")
    low = write_toml(tmp_path / "low.toml", f"[{skill}]\nddpg-seed{seed} = {below}\n")
    ok, lines = run_check(high, episodes=20, workers=1, root=tmp_path)
    assert not ok and lines[0].startswith(f"FAIL {skill}/ddpg-seed{seed}")
    ok, lines = run_check(low, episodes=20, workers=1, root=tmp_path)
    assert ok and lines[0].startswith("ok")


def test_check_on_two_workers_says_what_it_says_on_one(tmp_path):
    """Two workers play whole cells and find the record's problems beside them: the same
    verdicts, in the thresholds' order, and the same problems as one process finds."""
    write_tables(Record.load(tmp_path))
    table = tmp_path / "table2_success.md"
    table.write_text(table.read_text().replace("paper 1.0", "paper 1.1"))
    thresholds = write_toml(
        tmp_path / "t.toml",
        "[go-to-ball]\nhandcoded = 0.99\nddpg-seed1 = 0.5\n[turn-and-shoot]\nhandcoded = 0.5\n",
    )
    one = run_check(thresholds, episodes=8, workers=1, root=tmp_path)
    two = run_check(thresholds, episodes=8, workers=2, root=tmp_path)
    assert one == two
    assert not one[0] and [line[:4] for line in one[1][:3]] == ["ok  ", "ok  ", "ok  "]
    assert any("table2_success.md does not match" in line for line in one[1])


def test_check_fails_when_a_table_disagrees_with_its_episodes(tmp_path):
    write_tables(Record.load(tmp_path))
    thresholds = write_toml(tmp_path / "t.toml", "[go-to-ball]\nrandom = 0.0\n")
    table = tmp_path / "table2_success.md"
    table.write_text(table.read_text().replace("paper 1.0", "paper 1.1"))
    ok, lines = run_check(thresholds, episodes=5, workers=1, root=tmp_path)
    assert not ok and any("table2_success.md does not match" in line for line in lines)


@pytest.mark.parametrize(
    "text",
    [
        "[go-to-ball\nhandcoded = 0.9",
        "[go-to-ball]\nhandcoded = 'x'",
        "[dribble]\nhandcoded = 0.5",
        "[go-to-ball]\nhandcoded = 1.5",
        "",
    ],
)
def test_corrupt_thresholds_raise(tmp_path, text):
    with pytest.raises(ValueError):
        load_thresholds(write_toml(tmp_path / "t.toml", text))


def test_committed_thresholds_parse():
    cells = load_thresholds(REPO / "results" / "thresholds.toml")
    assert {(t.skill, t.controller) for t in cells} >= {
        ("go-to-ball", "handcoded"),
        ("shoot-goalie", "handcoded"),
    }


def test_evaluate_cli_writes_csv(tmp_path):
    out = tmp_path / "gtb.csv"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "benchmark",
            "evaluate",
            "--skill",
            "go-to-ball",
            "--controller",
            "handcoded",
            "--episodes",
            "10",
            "--out",
            str(out),
        ],
        cwd=tmp_path,
        env=rooted(tmp_path),
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "episodes/s" in proc.stdout
    assert len(out.read_text().splitlines()) == 11


# Every file of the two table profiles; of each single-perturbation profile, each controller
# on one skill (the same code plays them all: a spot check keeps the suite fast).
COMMITTED = sorted((REPO / "results" / "episodes").glob("default/*/*.csv")) + sorted(
    (REPO / "results" / "episodes").glob("reality-gap/*/*.csv")
)
COMMITTED += sorted((REPO / "results" / "episodes").glob("gap-*/shoot-goalie/*seed1.csv"))


def _family_of(item) -> str:
    """What a parametrized file instance is of: its controller family, from its id."""
    ident = item.callspec.id
    stem = ident.rsplit("/", 1)[-1].removesuffix(".csv")
    return stem.rsplit("-seed", 1)[0] if "-seed" in stem else stem


def committed_key(item) -> tuple:
    """One per controller family on default (the learned plays counting as one: theirs are
    the primitives' policies, spot-checked on their own skills), one per skill on every other
    profile."""
    parts = item.callspec.id.split("/")  # results/episodes/<profile>/<skill>/<cell>.csv
    profile, skill, family = parts[-3], parts[-2], _family_of(item)
    if family.startswith("play-") and "-seed" in parts[-1]:
        family = "play-learned"
    return ("default", family) if profile == "default" else (profile, skill)


@pytest.mark.parametrize("path", COMMITTED, ids=[str(p.relative_to(REPO)) for p in COMMITTED])
@pytest.mark.spot_check(key=committed_key)
def test_committed_episodes_match_the_code(path, monkeypatch):
    """The shipped per-episode files are what the current code produces (first 10 episodes:
    a change to the physics or a controller moves nearly every trajectory)."""
    monkeypatch.chdir(REPO)
    profile, skill = path.parts[-3], path.parts[-2]
    controller, training_seed = split_run_name(path.stem)
    cell = Cell(skill, controller, profile, training_seed)
    fresh = records_to_csv(evaluate(cell, 10, workers=1))
    committed = path.read_text().splitlines(keepends=True)[:11]
    assert fresh == "".join(committed), f"{path} is stale: run make reproduce-tables"


def test_a_short_evaluate_never_touches_the_committed_file(tmp_path):
    committed = REPO / "results" / "episodes" / "default" / "go-to-ball" / "handcoded.csv"
    mine = tmp_path / "results" / "episodes" / "default" / "go-to-ball" / "handcoded.csv"
    mine.parent.mkdir(parents=True)
    mine.write_bytes(committed.read_bytes())
    argv = ["evaluate", "--skill", "go-to-ball", "--controller", "handcoded", "--episodes", "10"]
    proc = benchmark_cli([*argv], cwd=tmp_path, env=rooted(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert mine.read_bytes() == committed.read_bytes()
    scratch = tmp_path / "scratch" / "episodes" / "default" / "go-to-ball" / "handcoded.csv"
    assert len(scratch.read_text().splitlines()) == 11
    assert "scratch/" in proc.stdout and "not the 500-episode protocol" in proc.stdout


def test_check_fails_on_a_committed_file_that_is_not_the_protocol(tmp_path):
    records = evaluate(Cell("go-to-ball", "handcoded"), 10, workers=1)
    write_records(records, Cell("go-to-ball", "handcoded").episodes_path(tmp_path))
    write_tables(Record.load(tmp_path))  # even with tables that agree with it
    thresholds = write_toml(tmp_path / "t.toml", "[go-to-ball]\nrandom = 0.0\n")
    ok, lines = run_check(thresholds, episodes=5, workers=1, root=tmp_path)
    assert not ok
    assert any("is not a run of the protocol (10 episodes" in line for line in lines)


def test_reproduce_reports_per_episode_files_it_did_not_rebuild(tmp_path):
    from benchmark.protocol.reproduce import stale_episode_files

    folder = tmp_path / "episodes" / "default" / "turn-and-shoot"
    folder.mkdir(parents=True)
    for name in ("handcoded.csv", "handcoded-tuned.csv", "cmaes-seed1.csv", "random.csv"):
        (folder / name).write_text("episode\n")
    stale = stale_episode_files(tmp_path, [folder / "handcoded.csv", folder / "random.csv"])
    assert [p.name for p in stale] == ["cmaes-seed1.csv", "handcoded-tuned.csv"]


def test_the_committed_floors_are_the_rule_applied_to_the_committed_files():
    """Every eligible cell has its floor, at the rule's value, and no other cell one: the file
    is what ``python -m benchmark thresholds`` writes (nothing typed by hand)."""
    from benchmark.reports.thresholds import floor_of, thresholds_text

    assert (REPO / "results" / "thresholds.toml").read_text() == thresholds_text(
        Record.load(REPO / "results")
    )
    assert floor_of(200, 200) == 0.99 and floor_of(190, 200) == 0.94 and floor_of(0, 200) == 0.0
    assert floor_of(21, 200) == 0.09 and floor_of(1, 200) == 0.0


def test_a_floor_catches_a_drop_of_three_points_on_every_eligible_cell_and_passes_it_as_is():
    """The check replays the same episodes: a cell that plays as it was passes, and one that
    loses 0.03 of its 200 episodes (6) fails, whatever its rate (>= 0.10, the eligible)."""
    from benchmark.core.seeds import CHECK_EPISODES
    from benchmark.reports.thresholds import CATCHES_DROP, ELIGIBLE_FROM, floor_of

    n = CHECK_EPISODES
    drop = round(CATCHES_DROP * n)
    for k in range(int(ELIGIBLE_FROM * n), n + 1):
        assert k / n >= floor_of(k, n), k
        assert (k - drop) / n < floor_of(k, n), k


def test_thresholds_name_learned_runs_by_training_seed(tmp_path):
    cells = load_thresholds(write_toml(tmp_path / "t.toml", "[go-to-ball]\ncmaes-seed2 = 0.5\n"))
    assert [(t.controller, t.training_seed, t.name) for t in cells] == [("cmaes", 2, "cmaes-seed2")]


ACTOR_FILE_BUDGET_BYTES = 600_000  # one MLP actor as byte planes is 0.43-0.44 MB


def test_the_shipped_policies_fit_the_repository_budget():
    """Everything shipped under results/policies together within POLICIES_BUDGET_BYTES: every
    family's policies (actors zip-compressed), configs, curves and logs (xz). Snapshots do
    not ship: each run's Fig. 4 curve ships as curve.csv."""
    from baselines.registry import learned_families
    from benchmark.protocol.shipping import POLICIES_BUDGET_BYTES  # its reasons are there

    shipped = REPO / "results" / "policies"
    policies = [
        path for fam in learned_families() for path in (shipped / fam.name).rglob(fam.policy_file)
    ]
    assert len(policies) >= 27
    assert sum(p.stat().st_size for p in shipped.rglob("*") if p.is_file()) <= POLICIES_BUDGET_BYTES
    assert not list(shipped.rglob("snapshots"))
    assert not list(shipped.rglob("log.csv"))  # logs ship as log.csv.xz


def test_every_shipped_actor_file_is_within_its_own_budget():
    """A format regression (an actor shipped without byte planes, or with its optimiser) shows
    on the file, not only on the total."""
    from baselines.actor_critic.actor_file import is_packed

    actors = sorted((REPO / "results").rglob("actor.npz"))
    assert len(actors) >= 27
    for path in actors:
        assert path.stat().st_size <= ACTOR_FILE_BUDGET_BYTES, path
        assert is_packed(path), path


def test_check_fails_when_a_shipped_policy_differs_from_its_recorded_hash(tmp_path):
    from benchmark.protocol.provenance import write_metadata

    shipped = tmp_path / "policies" / "cmaes" / "go-to-ball" / "seed1"
    shutil.copytree(REPO / "results" / "policies" / "cmaes" / "go-to-ball" / "seed1", shipped)
    write_tables(Record.load(tmp_path))
    thresholds = write_toml(tmp_path / "t.toml", "[go-to-ball]\nrandom = 0.0\n")
    ok, lines = run_check(thresholds, episodes=5, workers=1, root=tmp_path)
    assert not ok and any("no " in line and "metadata.json" in line for line in lines)
    write_metadata(tmp_path, {}, {"commit": None, "dirty": None})
    ok, lines = run_check(thresholds, episodes=5, workers=1, root=tmp_path)
    assert ok, lines
    policy = shipped / "policy.json"
    policy.write_text(policy.read_text().replace('"seed": 1', '"seed": 1 '))
    ok, lines = run_check(thresholds, episodes=5, workers=1, root=tmp_path)
    assert not ok
    assert any("policy.json does not match its sha256 in metadata.json" in line for line in lines)


def test_the_claims_verdicts_follow_the_paired_test(tmp_path):
    from benchmark.reports.claims import FAILS, HOLDS, UNSURE, tuning_improves

    folder = tmp_path / "episodes" / "default" / "turn-and-shoot"
    _timed_episodes(folder / "handcoded.csv", 1.0)  # the verdicts read successes alone
    records = read_episodes(folder / "handcoded.csv").to_dict("records")
    solved = [dict(r, success=True) for r in records]
    failing = [dict(r, success=i >= 40) for i, r in enumerate(records)]  # 40 failures
    for tuned, first, verdict, counts in (
        (solved, failing, HOLDS, "40 / 0 discordant"),
        (failing, solved, FAILS, "0 / 40 discordant"),
    ):
        write_records(tuned, folder / "handcoded-tuned.csv")
        write_records(first, folder / "handcoded.csv")
        row = tuning_improves(Record.load(tmp_path))
        assert row["verdict"] == verdict and counts in row["measured"]
    write_records(failing, folder / "handcoded.csv")
    write_records(
        [dict(r, success=i >= 37) for i, r in enumerate(records)],
        tuned_file := folder / "handcoded-tuned.csv",
    )
    assert tuning_improves(Record.load(tmp_path))["verdict"] == UNSURE  # 3 / 0: p = 0.25
    # a first guess that fails one episode leaves no room: even winning it is p = 1
    write_records(
        [dict(r, success=i >= 1) for i, r in enumerate(records)], folder / "handcoded.csv"
    )
    write_records(solved, tuned_file)
    row = tuning_improves(Record.load(tmp_path))
    assert (
        row["verdict"].startswith("no power: ceiling at 0.99")
        and "1 / 0 discordant" in row["measured"]
    )


TORCH_IN_THE_PARENT = """
import torch
from benchmark import evaluate
from torch_mlp import make

controller = make("go-to-ball")
controller.act(torch.zeros(64, 14).numpy())  # the parent's OpenMP pool is up before the fork
print(evaluate(controller, "go-to-ball", episodes=6, workers=2).summary.episodes)
"""


def _frozen_objects(_) -> int:
    import gc

    return gc.get_freeze_count()


def test_forked_workers_inherit_the_parents_objects_frozen():
    # so that their collections never walk (and copy) the heap they inherit (fork_pool)
    import gc

    from benchmark.core.workers import fork_pool

    kept = [[] for _ in range(1000)]  # objects the parent's collector tracks
    with fork_pool(2) as pool:
        frozen = pool.map(_frozen_objects, range(2))
    assert min(frozen) >= len(kept)
    assert gc.get_freeze_count() == 0  # the parent's are its own again


@pytest.mark.parametrize("how", ["command line", "python api"])
@pytest.mark.spot_check(key=lambda item: 0 if "python" in item.callspec.id else None)
def test_a_batchable_torch_controller_never_hangs_the_forked_workers(tmp_path, how):
    """A torch MLP run on a batch in the parent, then two forked workers that call torch again:
    the workers' OpenMP runtime waited forever on threads the fork did not copy."""
    env = {**rooted(tmp_path), "PYTHONPATH": str(REPO / "tests" / "plugins")}
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):  # conftest's
        env.pop(var, None)
    if how == "command line":
        argv = ["-m", "benchmark", "evaluate", "--skill", "go-to-ball"]
        argv += ["--controller", "torch_mlp:make", "--episodes", "6", "--workers", "2"]
    else:
        argv = ["-c", TORCH_IN_THE_PARENT]
    proc = subprocess.Popen(
        [sys.executable, *argv],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # so that a hang's forked workers go with it
    )
    try:
        out, err = proc.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"the {how} evaluation of a torch controller on 2 workers hung (90 s)")
    assert proc.returncode == 0, err
    assert ("success" in out) if how == "command line" else out.strip() == "6"


def _timed_episodes(path: Path, time_s: float, successes: int = 500, spread_s=0.0) -> None:
    records = [
        {
            "episode": i,
            "seed": seed,
            "success": i < successes,
            "time_s": time_s + spread_s * ((7 * i) % 11 - 5) / 5,
            "steps": 10,
            "return": 0.0,
            "crossing_y": float("nan"),
            "end_reason": "success" if i < successes else "timeout",
        }
        for i, seed in enumerate(eval_seeds(500))
    ]
    write_records(records, path)


@pytest.mark.parametrize("times, size", [(1, "holds"), (5, "does not hold")])
def test_the_time_claim_is_judged_on_its_size_apart_from_its_sign(tmp_path, times, size):
    """The paper's "slower by 0.29 s": a gap five times that still has the sign (it is
    slower) but not the size."""
    from benchmark.core.paper import HANDCODED, TRAINED
    from benchmark.core.paper import PAPER_SKILLS as PAPER
    from benchmark.reports.claims import learned_slower, learned_slower_by

    for skill, paper in PAPER.items():
        row = paper.rows[0]
        gap_s = times * (row.time_s[TRAINED][0] - row.time_s[HANDCODED][0])
        folder = tmp_path / "episodes" / "default" / skill
        _timed_episodes(folder / f"{row.handcoded}.csv", 1.0)
        _timed_episodes(folder / "ddpg-seed1.csv", 1.0 + gap_s, spread_s=0.2)
    sign, by = learned_slower(Record.load(tmp_path)), learned_slower_by(Record.load(tmp_path))
    assert sign["verdict"] == "holds" and "slower than the hand-coded" in sign["claim"]
    assert by["verdict"] == size and "by 0.29 s" in by["claim"]


def test_a_tiny_p_value_reads_back_from_the_comparisons_csv(tmp_path):
    import pandas as pd

    from benchmark.core.stats import mcnemar_exact
    from benchmark.reports.comparisons import comparisons_tables

    folder = tmp_path / "episodes" / "default" / "go-to-ball"
    _timed_episodes(folder / "handcoded.csv", 1.0, successes=500)
    _timed_episodes(folder / "random.csv", 1.0, successes=440)  # 60 discordant: p ~ 1.7e-18
    csv_text, _ = comparisons_tables(Record.load(tmp_path), ["go-to-ball"])
    (tmp_path / "c.csv").write_text(csv_text)
    p = pd.read_csv(tmp_path / "c.csv")["mcnemar_p"].iloc[0]
    assert p == pytest.approx(mcnemar_exact(60, 0), rel=1e-6) and p < 1e-17


SHIPPED_THRESHOLDS = load_thresholds(REPO / "results" / "thresholds.toml")


@pytest.mark.parametrize("threshold", SHIPPED_THRESHOLDS, ids=lambda t: f"{t.skill}/{t.name}")
@pytest.mark.spot_check(key=lambda item: 0)
def test_the_ci_threshold_check_holds_for_a_shipped_cell(threshold):
    """``python -m benchmark check``, one test per threshold so that the suite's workers share
    them: ``make test`` (and so CI) fails when a shipped cell drops under its floor."""
    ok, line = threshold_line(threshold, workers=1)
    assert ok, line


def test_the_checks_cells_on_one_worlds_play_as_each_alone():
    """``check`` plays its cells on one ``Worlds``, as reproduce-tables does: a learned run
    after another's batched scenes and the hand-coded skill's kept environments plays the
    episodes it plays alone."""
    cells = [Cell("go-to-ball", "ddpg", training_seed=1), Cell("go-to-ball", "handcoded"),
             Cell("go-to-ball", "ddpg", training_seed=2)]  # fmt: skip
    worlds = rollout.Worlds()
    seeds = eval_seeds(16)
    shared = [records_to_csv(evaluate(c, 16, 1, seeds, worlds=worlds)) for c in cells]
    alone = [records_to_csv(evaluate(c, 16, 1, seeds)) for c in cells]
    assert shared == alone
    assert len(worlds._batched) == 1


@pytest.mark.slow
def test_the_ci_check_finds_the_committed_record_whole():
    """The rest of ``check``: every per-episode file of the protocol, every shipped policy its
    recorded hash, every table what its files give."""
    assert record_problems(Record.load(REPO / "results")) == []


def test_the_python_api_says_what_is_wrong_with_its_seeds_in_one_line():
    from benchmark import BadInput, evaluate

    for kwargs, why in (
        ({"seeds": []}, "seeds is empty"),
        ({"episodes": 10, "seeds": [5, 6]}, "10 episodes asked for, but 2 seeds given"),
        ({"episodes": 0}, "^episodes must be a whole number >= 1, got 0$"),
        ({"episodes": 2.5}, "^episodes must be a whole number >= 1, got 2.5$"),
        ({"episodes": True}, "^episodes must be a whole number >= 1, got True$"),
        ({"training_seed": -1}, "^training_seed must be a whole number >= 0, got -1$"),
    ):
        with pytest.raises(BadInput, match=why):
            evaluate("handcoded", "go-to-ball", workers=1, **kwargs)
    with pytest.raises(BadInput, match="^workers must be a whole number >= 1, got '2'$"):
        evaluate("handcoded", "go-to-ball", workers="2")
    result = evaluate("handcoded", "go-to-ball", workers=1, seeds=[5, 6, 7])
    assert [r["seed"] for r in result.records] == [5, 6, 7]


def test_errors_name_the_keyword_or_signature_the_caller_wrote(tmp_path, monkeypatch):
    import gymnasium as gym

    from benchmark import BadInput, evaluate

    with pytest.raises(BadInput, match="^goalie must be one of placed, reactive, got 'teleport'$"):
        gym.make("SSL/ShootMovingGoalie-v0", goalie="teleport")
    (tmp_path / "mine_ctl.py").write_text("def make():\n    return None\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(BadInput, match=r"^mine_ctl:make must take the skill name: def make\("):
        evaluate("mine_ctl:make", "go-to-ball", episodes=2, workers=1)


def test_a_shipped_policy_loads_in_one_line_and_a_missing_seed_names_the_shipped_ones():
    import benchmark

    controller = benchmark.load_controller("td3", "turn-and-shoot", training_seed=2)
    ours = benchmark.evaluate("td3", "turn-and-shoot", episodes=4, workers=1, training_seed=2)
    again = benchmark.evaluate(controller, "turn-and-shoot", episodes=4, workers=1)
    assert records_to_csv(ours.records) == records_to_csv(again.records)
    with pytest.raises(
        benchmark.BadInput, match=r"no shipped turn-and-shoot run of seed 99 \(shipped: 1, 2, 3"
    ):
        benchmark.load_controller("td3", "turn-and-shoot", training_seed=99)
    with pytest.raises(benchmark.BadInput, match="needs a training seed"):
        benchmark.evaluate("ddpg", "go-to-ball", episodes=2, workers=1)
    with pytest.raises(benchmark.BadInput, match="give the family's name"):
        benchmark.evaluate(controller, "turn-and-shoot", episodes=2, training_seed=1)


class ConstantController:
    """Always the same action: NaN, or one outside [-1, 1]."""

    batchable = True

    def __init__(self, value: float, after_steps: int = 0):
        self.value, self.after, self.calls = value, after_steps, 0

    def reset(self, seed=None):
        pass

    def act(self, obs):
        if obs.ndim == 1:  # the harness's shape check, before any episode
            return np.zeros(3, np.float32)
        self.calls += 1
        value = self.value if self.calls > self.after else 0.0
        return np.full((len(obs), 3), value, np.float32)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_non_finite_action_is_one_line_naming_the_episode_seed_and_step(workers):
    import benchmark

    why = r"non-finite action at episode seed \d+, step \d+: \[nan"
    with pytest.raises(benchmark.BadInput, match=why):
        benchmark.evaluate(ConstantController(np.nan, 2), "go-to-ball", episodes=4, workers=workers)


def test_an_action_outside_its_bounds_is_clipped_with_one_warning():
    import benchmark

    with pytest.warns(UserWarning, match=r"outside \[-1, 1\] are clipped") as caught:
        wide = benchmark.evaluate(ConstantController(7.0), "go-to-ball", episodes=3, workers=1)
    assert len(caught) == 1
    edge = benchmark.evaluate(ConstantController(1.0), "go-to-ball", episodes=3, workers=1)
    assert records_to_csv(wide.records) == records_to_csv(edge.records)  # clipped to 1


def test_compare_writes_a_scorecard_into_its_own_record_and_only_reads_results(tmp_path):
    import benchmark

    results = REPO / "results"
    before = {p: p.stat().st_mtime_ns for p in results.rglob("*") if p.is_file()}
    card = benchmark.compare(
        "handcoded", ["go-to-ball"], tmp_path / "mine", episodes=6, workers=1, name="mine"
    )
    assert card == tmp_path / "mine" / "scorecard.md"
    assert (tmp_path / "mine" / "scorecard.png").is_file()
    assert (tmp_path / "mine" / "episodes" / "reality-gap" / "go-to-ball" / "mine.csv").is_file()
    text = card.read_text()
    ddpg_runs = len(list((results / "policies" / "ddpg" / "go-to-ball").glob("seed*/shipped.json")))
    assert "## go-to-ball, default" in text and f"| ddpg | {ddpg_runs} |" in text
    # against itself on the same six episodes: no difference, in success or in time
    assert "| handcoded | 1 | +0.000 [+0.000, +0.000] | 0 / 0 | +0.00 [+0.00, +0.00] |" in text
    assert "over 6 episodes, rank 1 of " in text  # all six solved: no family is above it
    assert {p: p.stat().st_mtime_ns for p in results.rglob("*") if p.is_file()} == before
    with pytest.raises(benchmark.BadInput, match="inside the committed record"):
        benchmark.compare("handcoded", ["go-to-ball"], results / "mine", episodes=2)


def test_compare_plays_the_profiles_asked_for_and_prints_its_scorecard(tmp_path):
    proc = benchmark_cli(
        ["compare", "--controller", "handcoded", "--skill", "go-to-ball", "--episodes", "2",
         "--workers", "1", "--profile", "reality-gap", "--record", str(tmp_path / "mine")],
        cwd=tmp_path,
        env=rooted(REPO),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert (
        "## go-to-ball, reality-gap: " in proc.stdout
        and "## go-to-ball, default" not in proc.stdout
    )
    assert not (tmp_path / "mine" / "episodes" / "default").exists()


def test_compare_names_a_factorys_controller_by_the_name_it_declares(tmp_path, monkeypatch):
    import benchmark

    (tmp_path / "namedctl.py").write_text(
        "import numpy as np\n"
        "class Still:\n"
        "    name = 'still-robot'\n"
        "    batchable = True\n"
        "    def reset(self, seed=None):\n"
        "        pass\n"
        "    def act(self, obs):\n"
        "        return np.zeros((*np.shape(obs)[:-1], 3), np.float32)\n"
        "def make(skill):\n"
        "    return Still()\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    card = benchmark.compare(
        "namedctl:make", ["go-to-ball"], tmp_path / "mine", episodes=2, workers=1
    )
    assert card.read_text().startswith("# still-robot against the record")
    assert (tmp_path / "mine" / "episodes" / "default" / "go-to-ball" / "still-robot.csv").is_file()


def test_every_learned_family_evaluates_without_torch_and_training_says_what_it_needs(tmp_path):
    """torch is the train extra: a shipped policy of each kind plays with torch absent (a
    subprocess where importing it fails), and a training asks for the extra in one line."""
    code = (
        "import sys; sys.modules['torch'] = None\n"
        "import benchmark\n"
        "for name, skill in (('td3', 'turn-and-shoot'), ('sac-sampled', 'shoot-goalie'),\n"
        "                    ('cmaes', 'go-to-ball'), ('play-td3', 'attack')):\n"
        "    e = benchmark.evaluate(name, skill, episodes=2, workers=1, training_seed=1)\n"
        "    print(name, e.summary.episodes)\n"
        "from benchmark.cli.main import main\n"
        "sys.exit(main(['train', 'ddpg', '--skill', 'go-to-ball', '--total-steps', '10',\n"
        f"              '--out', {str(tmp_path / 'run')!r}]))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300
    )
    assert proc.stdout.split("\n")[:4] == ["td3 2", "sac-sampled 2", "cmaes 2", "play-td3 2"]
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        "error: training ddpg needs torch: pip install -e '.[train]' (or make install)"
    )


def test_the_installed_versions_are_the_locks_and_the_records():
    """make install installs requirements.lock's exact versions: here, where the record is
    checked, every package runs at its locked version, and those that shape the numbers at
    the version metadata.json recorded (check says so plainly otherwise)."""
    from importlib.metadata import PackageNotFoundError, version

    from benchmark.protocol.provenance import version_differences
    from benchmark.studies.check import recorded_versions

    lines = [
        line.split()
        for line in (REPO / "requirements.lock").read_text().splitlines()
        if line and not line.startswith("#")
    ]
    # every pin carries the sha256 of its files, which make install checks (--require-hashes)
    assert all(
        len(words) > 1 and all(w.startswith("--hash=sha256:") for w in words[1:]) for words in lines
    )
    locked = [words[0].split("==") for words in lines]
    assert len(locked) > 50
    wrong = []
    for name, want in locked:
        try:
            got = version(name)
        except PackageNotFoundError:
            got = None
        if got != want:
            wrong.append(f"{name} {got} (lock {want})")
    assert wrong == []
    assert version_differences(recorded_versions(REPO / "results")) == []
    assert version_differences({"numpy": "0.0.1"}) == [
        f"numpy {version('numpy')}, the record's 0.0.1"
    ]


def test_the_tables_read_each_per_episode_file_once(tmp_path, monkeypatch):
    """The record is loaded once and every report asks it: no report opens a per-episode
    file itself, and none is read twice."""
    import pandas as pd

    cells = [
        "default/turn-and-shoot/handcoded.csv",
        "default/turn-and-shoot/handcoded-tuned.csv",
        "default/shoot-goalie/handcoded.csv",
        "default/shoot-goalie/random.csv",
        "reality-gap/shoot-goalie/handcoded.csv",
        "reality-gap/turn-and-shoot/handcoded-tuned.csv",
    ]
    for cell in cells:
        (tmp_path / "episodes" / cell).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(REPO / "results" / "episodes" / cell, tmp_path / "episodes" / cell)
    opened: dict[Path, int] = {}
    read_csv = pd.read_csv

    def counted(path, *args, **kwargs):
        opened[Path(path)] = opened.get(Path(path), 0) + 1
        return read_csv(path, *args, **kwargs)

    monkeypatch.setattr(pd, "read_csv", counted)
    tables = every_table(Record.load(tmp_path))
    assert "0.9" in tables[tmp_path / "table2_success.md"]  # the cells were read and shown
    episodes = {p: n for p, n in opened.items() if "episodes" in p.parts}
    assert episodes == {tmp_path / "episodes" / cell: 1 for cell in cells}


def test_check_says_when_the_code_that_plays_episodes_changed_since_the_records_commit(tmp_path):
    from benchmark.studies.check import record_older_than_code

    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)

    git("init", "-q")
    git("config", "user.email", "t@example.com")
    git("config", "user.name", "t")
    (tmp_path / "benchmark" / "sim").mkdir(parents=True)
    (tmp_path / "benchmark" / "reports").mkdir()
    (tmp_path / "benchmark" / "sim" / "world.py").write_text("x = 1\n")
    git("add", "-A")
    git("commit", "-qm", "the record's code")
    commit = subprocess.run(
        ["git", "-C", str(tmp_path), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    results = tmp_path / "results"
    results.mkdir()
    (results / "metadata.json").write_text(json.dumps({"git": {"commit": commit}}))
    assert record_older_than_code(results, tmp_path) is None
    (tmp_path / "benchmark" / "reports" / "table.py").write_text("y = 2\n")  # reads only
    git("add", "-A")
    git("commit", "-qm", "a report")
    assert record_older_than_code(results, tmp_path) is None
    (tmp_path / "benchmark" / "sim" / "world.py").write_text("x = 2\n")
    git("commit", "-qam", "the world")
    note = record_older_than_code(results, tmp_path)
    assert note.startswith(f"note: the record is older than the code: it was made by {commit[:7]}")
    assert "(benchmark/sim/world.py)" in note
    (results / "metadata.json").write_text("{not json")
    assert record_older_than_code(results, tmp_path) is None


def test_a_runs_best_actor_is_a_default_only_cell_of_its_best_mode_where_it_shipped_one(
    tmp_path,
):
    """The final actor is the family's cell on every profile; a best.npz beside it makes a
    ``<family>-best`` cell on Table II's default profile, and nowhere else (issue 51)."""
    from benchmark.protocol.harness import make_cell_controller
    from benchmark.protocol.reproduce import available_cells, perturbation_cells
    from benchmark.protocol.run_cells import run_cells

    run = tmp_path / "policies" / "ddpg" / "go-to-ball" / "seed1"
    shutil.copytree(REPO / "results" / "policies" / "ddpg" / "go-to-ball" / "seed1", run)
    (run / "best.npz").unlink(missing_ok=True)  # the run as one whose best is its final actor

    def best_cells(cells):
        return [(c.profile, c.training_seed) for c, why in cells if c.controller == "ddpg-best"]

    assert best_cells(available_cells(tmp_path)) == []  # no best.npz: no cell, no complaint
    (run / "best.npz").write_bytes((run / "actor.npz").read_bytes())
    assert best_cells(available_cells(tmp_path)) == [("default", 1)]
    assert best_cells(perturbation_cells(tmp_path)) == []
    cells = run_cells("ddpg", "go-to-ball", 1, tmp_path).cells
    assert [c.profile for c in cells if c.controller == "ddpg-best"] == ["default"]
    assert {c.profile for c in cells if c.controller == "ddpg"} > {"default", "reality-gap"}
    with pytest.raises(BadInput, match="plays the default profile only, not reality-gap"):
        make_cell_controller(Cell("go-to-ball", "ddpg-best", "reality-gap", 1))


class _RaisesAtStepThree:
    """A memoryless controller that fails on its third decision of an episode."""

    def __init__(self):
        self.calls = 0

    def reset(self, seed=None):
        self.calls = 0

    def act(self, obs):
        self.calls += 1
        if self.calls == 3:
            raise ZeroDivisionError("my controller's own bug")
        return np.zeros(3)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_controller_that_raises_keeps_its_traceback_and_names_the_episode(workers):
    from benchmark import evaluate

    with pytest.raises(ZeroDivisionError, match="my controller's own bug") as caught:
        evaluate(_RaisesAtStepThree(), "go-to-ball", episodes=2, workers=workers)
    notes = " ".join(getattr(caught.value, "__notes__", []))
    assert f"go-to-ball: raised by the controller at episode seed {EVAL_SEED_BASE}, step 3" in notes


def test_reproduce_refuses_a_file_it_would_not_rebuild_before_anything_plays(tmp_path):
    from benchmark.protocol.reproduce import planned_cells

    cells, skipped = planned_cells(REPO / "results", tmp_path)
    assert cells and all(c.episodes_path(tmp_path).parent.is_relative_to(tmp_path) for c in cells)
    stray = tmp_path / "episodes" / "default" / "go-to-ball" / "newcomer-p.csv"
    stray.parent.mkdir(parents=True)
    stray.write_text("episode\n")
    with pytest.raises(BadInput, match="^nothing played: .*newcomer-p.csv would not be rebuilt"):
        planned_cells(REPO / "results", tmp_path)


def test_render_names_an_outside_controller_as_its_files_do(tmp_path, monkeypatch):
    from benchmark.reports.render_episode import render_episode

    (tmp_path / "pctl.py").write_text(
        "import numpy as np\n"
        "class Still:\n"
        "    name = 'newcomer-p'\n"
        "    def reset(self, seed=None):\n"
        "        pass\n"
        "    def act(self, obs):\n"
        "        return np.zeros(3, np.float32)\n"
        "def make(skill):\n"
        "    return Still()\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    said = render_episode("go-to-ball", "pctl:make", "default", 0, png=str(tmp_path / "e.png"))
    assert said.startswith("go-to-ball / newcomer-p / default / seed 0:"), said


def test_a_seed_1_runs_rendering_is_drawn_where_its_card_shows_it(tmp_path, monkeypatch):
    """ship draws a family's seed 1 GIF again when that run ships (``publish_shipped``), so
    the record's rendering is of the policy shipped, not of the run it replaced."""
    import benchmark.reports.figures as figures
    from benchmark.core.paths import learned_render

    drawn = []
    monkeypatch.setattr(figures, "render_episode", lambda *a, **k: drawn.append((a, k)))
    gif = figures.learned_rendering(tmp_path, "ddpg", "go-to-ball")
    assert gif == tmp_path / learned_render("ddpg", "go-to-ball")
    assert drawn == [(("go-to-ball", "ddpg", "default", 0), {"gif": gif, "frame_every": 4,
                                                              "training_seed": 1})]  # fmt: skip

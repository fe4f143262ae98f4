"""Equal tuning effort (benchmark/protocol/tuning.py): each family's declared space, a
trial's score, and a tiny study that runs, records and repeats itself from its seed."""

import csv
import json

import pytest
from conftest import rooted

from baselines.registry import family
from benchmark.core.errors import BadInput
from benchmark.protocol.tuning import (
    grid,
    open_fields,
    protocol_steps,
    trial_fields,
    trial_score,
    tune,
    tuning_description,
)
from benchmark.reports.tuning import write_tuning_table


def test_the_papers_ddpg_searches_only_what_the_paper_leaves_open():
    fixed = {"critic_lr", "actor_lr", "buffer_size", "ou_sigma", "ou_theta", "demonstrations"}
    assert not fixed & set(family("ddpg").search_space)
    assert {"critic_lr", "kick", "demo_source"} <= set(family("td3").search_space)
    with pytest.raises(BadInput, match="td3-dr declares no search space"):
        open_fields(family("td3-dr"), "turn-and-shoot")
    # go-to-ball has no kick; shoot-goalie trains without demonstrations
    assert "kick" not in open_fields(family("td3"), "go-to-ball")
    assert not {"demo_fraction", "demo_source"} & set(open_fields(family("sac"), "shoot-goalie"))
    assert protocol_steps(family("ddpg"), "turn-and-shoot") * 4 == 200_000


def test_a_trial_scores_the_mean_of_its_last_three_snapshots():
    counts = {"step00030000.npz": 10, "step00010000.npz": 200, "step00020000.npz": 40}
    validation = {"episodes": 200, "successes": {**counts, "step00040000.npz": 70}}
    assert trial_score(validation) == pytest.approx((40 + 10 + 70) / 3 / 200)
    # CMA-ES's curve is of its mean by generation, ordered as numbers, not as names
    means = {"generation000100": 30, "generation000050": 200, "generation000200": 6}
    assert trial_score({"episodes": 100, "successes": {**means, "generation000150": 9}}) == (
        pytest.approx((30 + 9 + 6) / 3 / 100)
    )


def test_cmaes_searches_what_the_paper_leaves_open_as_a_grid_of_quarter_runs():
    fixed = {"sigma0", "population", "generations"}  # paper §IV-A
    space = open_fields(family("cmaes"), "turn-and-shoot")
    assert set(space) == {"episodes_per_candidate"} and not fixed & set(space)
    assert grid(space, 12) == {"episodes_per_candidate": [1, 2, 4, 8]}
    assert grid(space, 3) is None  # more points than trials: TPE draws them
    assert grid(open_fields(family("td3"), "turn-and-shoot"), 12) is None  # intervals
    assert protocol_steps(family("cmaes"), "go-to-ball") == 250  # of the paper's 1,000
    fields = trial_fields(family("cmaes"), 250)
    assert fields == {"generations": 250, "validate_every": 50, "validation_episodes": 200}
    assert trial_fields(family("ddpg"), 50_000)["snapshot_every"] == 10_000
    assert "(its config's `CMAES_SEARCH`) once, a grid of 4" in tuning_description("cmaes")
    with pytest.raises(BadInput, match="cmaes-dr declares no search space"):
        open_fields(family("cmaes-dr"), "turn-and-shoot")
    # the tuned value, once chosen, fills in where a config leaves it open; else ours, 4
    assert family("cmaes").config(skill="turn-and-shoot").resolved().episodes_per_candidate == 4
    config = family("cmaes").config(skill="go-to-ball", episodes_per_candidate=2)
    assert config.resolved().episodes_per_candidate == 2


def studied_twice(tmp_path, monkeypatch, name: str, skill: str, **options):
    """The same tiny study in two fresh roots, one after the other: each root and its paths."""
    for k in (1, 2):
        root = tmp_path / f"root{k}"
        monkeypatch.setenv("SSL_BENCH_ROOT", rooted(root)["SSL_BENCH_ROOT"])
        yield root, tune(name, skill, root, out=lambda _: None, **options)


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_tiny_study_records_every_trial_and_repeats_itself_from_its_seed(tmp_path, monkeypatch):
    tables = []
    for root, paths in studied_twice(
        tmp_path, monkeypatch, "ddpg", "turn-and-shoot", trials=2, steps=200
    ):
        # not the protocol's tuning (12 trials of a quarter of the budget): scratch/
        assert [p.relative_to(root).as_posix() for p in paths] == [
            "scratch/tuning/ddpg/turn-and-shoot.csv"
        ]
        table = write_tuning_table(paths[0]).read_text()
        assert table.startswith("# Tuning: ddpg on turn-and-shoot")
        assert "Chosen: none. No completed trial" in table  # 200 steps: every trial scores 0
        with paths[0].open() as f:
            rows = list(csv.DictReader(f))
        assert [r["state"] for r in rows] == ["complete", "complete"]
        tables.append([{k: v for k, v in r.items() if k != "cpu_s"} for r in rows])
        assert not list((root / "runs" / "tuning").rglob("checkpoint.pkl"))  # no bulk kept
        # a finished study asked again writes its record again and trains no trial more
        again = tune("ddpg", "turn-and-shoot", root, trials=2, steps=200, out=print)
        assert again == paths and len(list(csv.DictReader(paths[0].open()))) == 2
    assert tables[0] == tables[1]  # the same seed, the same trials and scores (not CPU s)


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_study_goes_on_from_its_ledger_where_its_runs_are_gone(tmp_path, monkeypatch):
    """A study stopped after two trials goes on to its third on another machine (``runs/``
    gone, its ledger beside the record kept) as it would have on the machine that ran the two:
    the same trials, states, values and draws."""
    import shutil

    from benchmark.protocol.tuning import TRIAL_HEADER
    from benchmark.protocol.tuning_ledger import LEDGER

    records = []
    for k, moved in ((1, False), (2, True)):
        root = tmp_path / f"root{k}"
        monkeypatch.setenv("SSL_BENCH_ROOT", rooted(root)["SSL_BENCH_ROOT"])
        tune("ddpg", "turn-and-shoot", root, trials=2, steps=200, out=lambda _: None)
        ledger = root / "scratch" / "tuning" / "ddpg" / f"turn-and-shoot{LEDGER}"
        assert [t["state"] for t in json.loads(ledger.read_text())] == ["complete"] * 2
        if moved:
            shutil.rmtree(root / "runs")
        (path,) = tune("ddpg", "turn-and-shoot", root, trials=3, steps=200, out=lambda _: None)
        rows = list(csv.DictReader(path.open()))
        assert len(rows) == 3 and all(r["cpu_s"] != "" for r in rows)  # carried by the ledger
        records.append([{k: v for k, v in r.items() if k != "cpu_s"} for r in rows])
    assert records[0] == records[1]
    drawn = [{k: v for k, v in r.items() if k not in TRIAL_HEADER} for r in records[0]]
    assert drawn[2] not in drawn[:2]  # the third trial drew on


def test_a_ledger_that_is_not_one_is_said_in_one_line(tmp_path):
    from benchmark.protocol.tuning_ledger import read_ledger

    path = tmp_path / "go-to-ball.trials.json"
    path.write_text('[{"number": 0}]')
    with pytest.raises(BadInput, match="not a tuning ledger"):
        read_ledger(path)


@pytest.mark.parametrize("name", ["ddpg", "td3", "sac", "cmaes"])
def test_a_familys_tuned_values_are_its_tuning_records_choice(name):
    """Where results/tuning/<family>/<skill>.csv holds a finished study, the family's config
    takes its chosen values on that skill; where none does, the config claims none."""
    from pathlib import Path

    from benchmark.protocol.tuning import chosen_values

    fam = family(name)
    records = Path(__file__).resolve().parents[1] / "results" / "tuning" / name
    for skill in ("go-to-ball", "turn-and-shoot", "shoot-goalie"):
        path = records / f"{skill}.csv"
        if path.is_file():
            chosen = chosen_values(path, open_fields(fam, skill))
            assert fam.config.tuned.get(skill, {}) == chosen, (name, skill)
            resolved = fam.config(skill=skill).resolved()
            assert all(getattr(resolved, k) == v for k, v in chosen.items())
        else:
            assert skill not in fam.config.tuned, f"{name} {skill}: tuned with no record"


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_tiny_cmaes_grid_plays_each_point_once_and_repeats_itself(tmp_path, monkeypatch):
    tables = []
    for root, (path,) in studied_twice(tmp_path, monkeypatch, "cmaes", "shoot-goalie", steps=5):
        assert path.relative_to(root).as_posix() == "scratch/tuning/cmaes/shoot-goalie.csv"
        with path.open() as f:
            rows = list(csv.DictReader(f))
        assert sorted(int(r["episodes_per_candidate"]) for r in rows) == [1, 2, 4, 8]
        assert {(r["state"], r["last_step"]) for r in rows} == {("complete", "5")}
        curve = root / "runs/tuning/cmaes/shoot-goalie/generations5/trial000/validation.json"
        assert len(json.loads(curve.read_text())["successes"]) == 5  # one a generation
        table = write_tuning_table(path).read_text()
        assert "of at most 5 generations" in table and "| last generation |" in table
        again = tune("cmaes", "shoot-goalie", root, steps=5, out=print)  # a grid played out
        assert again == [path] and len(list(csv.DictReader(path.open()))) == 4
        tables.append([{k: v for k, v in r.items() if k != "cpu_s"} for r in rows])
    assert tables[0] == tables[1]


def test_the_chosen_values_are_the_best_completed_trials_as_its_fields_take_them(tmp_path):
    from benchmark.core.config import Searched
    from benchmark.protocol.tuning import TRIAL_HEADER, chosen_values
    from benchmark.reports.tuning import tuning_markdown

    space = {"tau": Searched(low=1e-3, high=1e-2, log=True), "n_step": Searched(choices=(1, 3))}
    rows = [
        ["0", "complete", "0.5000", "50000", "50000", "1.0", "0.002", "1"],
        ["1", "pruned", "0.9000", "20000", "50000", "1.0", "0.005", "3"],
        ["2", "complete", "0.6000", "50000", "50000", "1.0", "0.004213", "3"],
        ["3", "complete", "0.6000", "50000", "50000", "1.0", "0.009", "1"],
    ]
    path = tmp_path / "td3" / "turn-and-shoot.csv"  # a family's folder: the table names it
    path.parent.mkdir()
    path.write_text(
        "\n".join(",".join(r) for r in [[*TRIAL_HEADER, "tau", "n_step"], *rows]) + "\n"
    )
    # the pruned trial's 0.9 is not a finished score; of the two 0.6, the earlier
    assert chosen_values(path, space) == {"tau": 0.004213, "n_step": 3}
    # a study whose every completed trial scored nothing chooses nothing
    nothing = [[*r[:2], "0.0000", *r[3:]] if r[1] == "complete" else r for r in rows]
    path.write_text(
        "\n".join(",".join(r) for r in [[*TRIAL_HEADER, "tau", "n_step"], *nothing]) + "\n"
    )
    assert chosen_values(path, space) == {}
    assert "Chosen: none. No completed trial's last validations succeeded" in (
        tuning_markdown(path)
    )


def test_compute_md_gives_each_committed_studys_effort(tmp_path):
    from benchmark.protocol.tuning import TRIAL_HEADER
    from benchmark.reports.compute import tuning_effort

    assert tuning_effort(tmp_path)[-1].startswith("No family's tuning is committed yet")
    folder = tmp_path / "tuning" / "td3"
    folder.mkdir(parents=True)
    rows = [["0", "complete", "0.5", "50000", "50000", "400.0"],
            ["1", "pruned", "", "20000", "50000", "150.5"]]  # fmt: skip
    text = "\n".join(",".join(r) for r in [TRIAL_HEADER, *rows]) + "\n"
    (folder / "turn-and-shoot.csv").write_text(text)
    assert tuning_effort(tmp_path)[-1] == "| td3 | turn-and-shoot | 2 (1) | 50,000 | 70,000 | 550 |"


def test_a_killed_trial_counts_in_the_effort_not_in_the_trials(tmp_path):
    """A trial killed with its process (Optuna's "fail") is tried again as a trial of its own:
    the record keeps it, its steps and CPU seconds count in the effort, and the trial count
    is of finished trials."""
    from benchmark.protocol.tuning import TRIAL_HEADER
    from benchmark.reports.compute import tuning_effort
    from benchmark.reports.tuning import tuning_markdown

    folder = tmp_path / "tuning" / "td3"
    folder.mkdir(parents=True)
    rows = [["0", "fail", "", "20000", "50000", "100.0"],
            ["1", "complete", "0.5", "50000", "50000", "400.0"],
            ["2", "complete", "0.5", "50000", "50000", "400.0"]]  # fmt: skip
    path = folder / "turn-and-shoot.csv"
    path.write_text("\n".join(",".join(r) for r in [TRIAL_HEADER, *rows]) + "\n")
    line = "| td3 | turn-and-shoot | 2 (0; 1 killed, tried again) | 50,000 | 120,000 | 900 |"
    assert tuning_effort(tmp_path)[-1] == line
    md = tuning_markdown(path)
    assert "2 trials of at most 50,000 steps (trial 0 was killed with its process" in md
    # a trial whose log kept no CPU seconds (CMA-ES's before issue 51) leaves them unknown
    rows[0][-1] = ""
    path.write_text("\n".join(",".join(r) for r in [TRIAL_HEADER, *rows]) + "\n")
    assert tuning_effort(tmp_path)[-1].endswith("| 800 (2 of 3 trials) |")
    assert "800 CPU s of training for 2 of its 3 trials (the rest unknown)." in (
        tuning_markdown(path)
    )


def test_a_grid_plays_each_unfinished_point_once_a_killed_ones_included(tmp_path):
    """CMA-ES's go-to-ball grid lost its point 8 to two kills (a trial and its retry), and
    Optuna's GridSampler then played point 1 again: each unfinished point is queued instead."""
    import optuna
    from optuna.distributions import CategoricalDistribution
    from optuna.trial import TrialState, create_trial

    from benchmark.protocol.tuning import _play_grid

    grid_space = {"episodes_per_candidate": [1, 2, 4, 8]}
    study = optuna.create_study(direction="maximize")
    dist = {"episodes_per_candidate": CategoricalDistribution([1, 2, 4, 8])}
    for value, state in [(4, TrialState.COMPLETE), (8, TrialState.FAIL), (2, TrialState.COMPLETE),
                         (1, TrialState.COMPLETE), (8, TrialState.FAIL)]:  # fmt: skip
        params = {"episodes_per_candidate": value}
        done = state == TrialState.COMPLETE
        study.add_trial(create_trial(state=state, params=params, distributions=dist,
                                     value=0.1 if done else None))  # fmt: skip
    played = []

    def objective(trial):
        played.append(trial.suggest_categorical("episodes_per_candidate", [1, 2, 4, 8]))
        return 0.2

    finished = (TrialState.COMPLETE, TrialState.PRUNED)
    _play_grid(study, objective, grid_space, finished)
    assert played == [8]
    _play_grid(study, objective, grid_space, finished)  # a grid played out plays nothing
    assert played == [8]
    # the record keeps the killed trials, and no queued trial that has not run
    from benchmark.protocol.tuning import write_tuning

    study.enqueue_trial({"episodes_per_candidate": 8})
    (path,) = write_tuning(study, family("cmaes"), "go-to-ball", 250, tmp_path, tmp_path)
    states = [r["state"] for r in csv.DictReader(path.open())]
    assert states == ["complete", "fail", "complete", "complete", "fail", "complete"]


def test_a_resumed_study_draws_on_instead_of_drawing_its_first_trials_again(tmp_path):
    """A process that opens a study part-way through its random trials goes on with new
    draws (SAC's turn-and-shoot study, resumed after a kill, would have drawn trial 0's values
    a second time from the bare seed), and a new study still starts from the seed itself."""
    import optuna

    from benchmark.protocol.tuning import SAMPLER_SEED, STARTUP_TRIALS, _open_study

    def draws(study, n: int) -> list[float]:
        def objective(trial):
            return trial.suggest_float("x", 0.0, 1.0)

        study.optimize(objective, n_trials=n)
        return [t.params["x"] for t in study.trials]

    one = tmp_path / "one"
    one.mkdir()
    first = draws(_open_study(one, "s"), 2)
    # a second opening, as a new process makes; all three trials are random draws
    resumed = draws(_open_study(one, "s"), 1)
    assert resumed[:2] == first
    assert resumed[2] not in first
    # a study made in one go draws from the seed itself, as before the fix
    fresh = optuna.create_study(
        sampler=optuna.samplers.TPESampler(seed=SAMPLER_SEED, n_startup_trials=STARTUP_TRIALS)
    )
    two = tmp_path / "two"
    two.mkdir()
    assert draws(_open_study(two, "s"), 2) == draws(fresh, 2)

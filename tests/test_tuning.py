"""Equal tuning effort (benchmark/protocol/tuning.py): each family's declared space, a
trial's score, and a tiny study that runs, records and repeats itself from its seed."""

import csv

import pytest
from conftest import rooted

from baselines.registry import family
from benchmark.core.errors import BadInput
from benchmark.protocol.tuning import open_fields, protocol_steps, trial_score, tune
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


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_tiny_study_records_every_trial_and_repeats_itself_from_its_seed(tmp_path, monkeypatch):
    tables = []
    for k in (1, 2):
        root = tmp_path / f"root{k}"
        monkeypatch.setenv("SSL_BENCH_ROOT", rooted(root)["SSL_BENCH_ROOT"])
        paths = tune("ddpg", "turn-and-shoot", root, trials=2, steps=200, out=lambda _: None)
        # not the protocol's tuning (12 trials of a quarter of the budget): scratch/
        assert [p.relative_to(root).as_posix() for p in paths] == [
            "scratch/tuning/ddpg/turn-and-shoot.csv"
        ]
        table = write_tuning_table(paths[0]).read_text()
        assert table.startswith("# Tuning: ddpg on turn-and-shoot") and "Chosen (trial " in table
        with paths[0].open() as f:
            rows = list(csv.DictReader(f))
        assert [r["state"] for r in rows] == ["complete", "complete"]
        tables.append([{k: v for k, v in r.items() if k != "cpu_s"} for r in rows])
        assert not list((root / "runs" / "tuning").rglob("checkpoint.pkl"))  # no bulk kept
        # a finished study asked again writes its record again and trains no trial more
        again = tune("ddpg", "turn-and-shoot", root, trials=2, steps=200, out=print)
        assert again == paths and len(list(csv.DictReader(paths[0].open()))) == 2
    assert tables[0] == tables[1]  # the same seed, the same trials and scores (not CPU s)

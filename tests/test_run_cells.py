"""A shipped run's own cells (what ship plays), its record in metadata.json, and the compute
read from run logs."""

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from benchmark.core.errors import BadInput
from benchmark.protocol.provenance import training_compute, write_metadata
from benchmark.protocol.record import Record
from benchmark.protocol.run_cells import chosen_cells, record_shipped_run, run_cells
from benchmark.reports.compute import compute_rows
from benchmark.sim.params import PERTURBATION_PROFILES, TABLE_PROFILES

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"


def test_a_sac_run_owns_both_modes_on_every_profile_and_its_open_angle_replays():
    owned = run_cells("sac", "shoot-goalie", 1, RESULTS)
    profiles = (*TABLE_PROFILES, *PERTURBATION_PROFILES)
    assert len(profiles) == 9
    assert [(c.profile, c.name) for c in owned.cells] == [
        (p, name) for p in profiles for name in ("sac-seed1", "sac-sampled-seed1")
    ]
    assert [(s.skill, s.cell) for s in owned.shooters] == [
        ("shoot-goalie", "sac-seed1"),
        ("shoot-goalie", "sac-sampled-seed1"),
    ]
    assert run_cells("sac", "turn-and-shoot", 1, RESULTS).shooters == ()


def test_a_primitive_of_the_plays_owns_the_play_it_completes_and_weighs_on_play_best(tmp_path):
    owned = run_cells("ddpg", "go-to-ball", 1, RESULTS)
    assert owned.rechoose  # a candidate of play-best's choice
    assert [(c.skill, c.name) for c in owned.cells if c.profile == "gap-kick"] == [
        ("go-to-ball", "ddpg-seed1"),
        ("attack", "play-ddpg-seed1"),  # seed 1 of all three primitives is shipped
    ]
    assert not run_cells("sac", "shoot-goalie", 1, RESULTS).rechoose
    # the committed choice again: no play-best cell; another: every profile's
    path = RESULTS / "composition" / "play_best.csv"
    committed = pd.read_csv(path).to_dict("records")
    assert chosen_cells("play-best", committed, path) == []
    moved = [dict(r, chosen=not r["chosen"]) if r["skill"] == "shoot-goalie" and
             r["controller"] in ("ddpg-seed2", "ddpg-seed1") else r for r in committed]  # fmt: skip
    cells = chosen_cells("play-best", moved, path)
    assert {(c.skill, c.name) for c in cells} == {("attack", "play-best")} and len(cells) == 9
    with pytest.raises(BadInput, match="not shipped"):
        run_cells("td3", "turn-and-shoot", 99, RESULTS)


def test_a_chosen_play_is_played_again_when_its_choice_moves_or_takes_the_shipped_run(tmp_path):
    rows = [
        {"skill": "go-to-ball", "controller": "handcoded", "chosen": False},
        {"skill": "go-to-ball", "controller": "td3-seed1", "chosen": True},
        {"skill": "go-to-ball", "controller": "td3-seed2", "chosen": False},
        {"skill": "attack", "controller": "play-best: handcoded", "chosen": False},
    ]
    path = tmp_path / "play_best_on_play.csv"
    pd.DataFrame(rows).to_csv(path, index=False)
    play = "play-best-on-play"
    assert chosen_cells(play, rows, path) == []
    assert chosen_cells(play, rows, path, shipped=("go-to-ball", "td3-seed2")) == []
    # the same names, but the chosen run shipped again (retrained): its play is played again
    again = chosen_cells(play, rows, path, shipped=("go-to-ball", "td3-seed1"))
    assert {(c.skill, c.name) for c in again} == {("attack", play)} and len(again) == 9
    moved = [dict(r, chosen=r["controller"] == "td3-seed2") for r in rows]
    assert chosen_cells(play, moved, path) == again
    assert chosen_cells(play, rows, tmp_path / "none.csv") == again  # no choice committed yet


def write_log(folder: Path, header: str, rows: list[str]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "log.csv").write_text(header + "\n" + "\n".join(rows) + "\n")


def test_compute_counts_each_process_once_and_cpu_only_where_logged(tmp_path):
    head = "episode,step,return,success,length,end_reason,wall_s"
    # a run resumed once, before cpu_s: its second process's clock restarted at 0
    rows = ["1,10,0,False,10,t,50.0", "2,20,0,False,10,t,100.0", "3,30,0,False,10,t,20.0"]
    write_log(tmp_path / "old", head, [*rows, "4,40,0,False,10,t,60.0"])
    assert training_compute(tmp_path / "old") == {"training_wall_s": 160.0, "training_cpu_s": None}
    rows = ["1,10,0,False,10,t,50.0,40.0", "2,20,0,False,10,t,130.0,99.5"]
    write_log(tmp_path / "new", head + ",cpu_s", rows)
    assert training_compute(tmp_path / "new") == {"training_wall_s": 130.0, "training_cpu_s": 99.5}
    write_log(tmp_path / "cma", "generation,evaluations,wall_s", ["0,64,1.5", "1,128,2.0"])
    assert training_compute(tmp_path / "cma") == {"training_wall_s": 3.5, "training_cpu_s": None}
    assert training_compute(tmp_path / "none") == {"training_wall_s": None, "training_cpu_s": None}


def test_the_committed_compute_table_mends_the_resumed_runs():
    rows = {(r["family"], r["skill"]): r for r in compute_rows(Record.load(RESULTS))}
    attack = rows[("td3", "attack")]
    assert attack["runs"] == 3 and attack["wall_s_per_run"] < 3_000  # was 170,000 s a run
    # episodes counted from each log's evaluations: a generation plays population x
    # episodes_per_candidate (4 before CMA-ES's tuning, 8 after), as each run's config says
    configs = [
        json.loads(p.read_text())["config"]
        for p in (RESULTS / "policies" / "cmaes" / "go-to-ball").glob("seed*/shipped.json")
    ]
    played = [c["generations"] * c["population"] * c["episodes_per_candidate"] for c in configs]
    assert rows[("cmaes", "go-to-ball")]["episodes_per_run"] == sum(played) / len(played)
    assert rows[("cmaes", "go-to-ball")]["env_steps_per_run"] is None  # its log keeps none


def test_a_shipped_run_is_recorded_in_metadata_and_check_holds_it(tmp_path):
    from benchmark.protocol.provenance import policy_hash_problems

    part = "policies/cmaes/go-to-ball/seed"
    shutil.copytree(RESULTS / f"{part}1", tmp_path / f"{part}1")
    write_metadata(tmp_path, {}, {"commit": None, "dirty": None})
    shutil.copytree(RESULTS / f"{part}2", tmp_path / f"{part}2")
    assert any("not recorded" in p for p in policy_hash_problems(tmp_path))
    record_shipped_run("cmaes", "go-to-ball", 2, tmp_path)
    assert policy_hash_problems(tmp_path) == []
    entries = json.loads((tmp_path / "metadata.json").read_text())["policies"]
    assert [e["training_seed"] for e in entries] == [1, 2]
    assert entries[1]["cells_played_by"] == "ship" and "cpu" in entries[1]["cells_machine"]
    assert "cells_played_by" not in entries[0]


def test_every_shipped_run_has_its_card_and_the_card_is_its_files():
    from benchmark.core.paths import shipped_seeds
    from benchmark.reports.cards import CARD, cards

    written = cards(Record.load(RESULTS))
    runs = [p for p in (RESULTS / "policies").glob("*/*/seed*") if p.is_dir()]
    assert {p / CARD for p in runs} == set(written)
    for path, text in written.items():
        assert path.read_text() == text, path
    card = (RESULTS / "policies" / "sac" / "shoot-goalie" / "seed1" / CARD).read_text()
    assert 'load_controller("sac", "shoot-goalie", training_seed=1)' in card
    assert "| sac-sampled | reality-gap |" in card
    assert shipped_seeds("sac", "shoot-goalie", RESULTS)[0] == 1


def test_every_shipped_run_has_its_shipped_record():
    import json

    runs = [p for p in (RESULTS / "policies").glob("*/*/seed*") if p.is_dir()]
    assert runs
    for run in runs:
        record = json.loads((run / "shipped.json").read_text())
        assert (record["family"], record["skill"]) == run.parts[-3:-1], run
        assert record["training_seed"] == int(run.name.removeprefix("seed"))

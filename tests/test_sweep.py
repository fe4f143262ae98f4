"""The sweep: plans, run folders named by their config, skip and resume, a kill that resumes to
byte-identical policies, and the same plan on a local Ray."""

import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
from conftest import REPO, rooted

from baselines.registry import family
from benchmark.core.errors import BadInput
from benchmark.protocol.plans import BUDGET_STUDY_PLAN, Plan, load_plan, plan_runs
from benchmark.protocol.sweep import ship_finished, sweep

TINY = {
    "total_steps": 200,
    "buffer_size": 2000,
    "demonstrations": 200,
    "learning_starts": 50,
    "snapshot_every": 200,
    "checkpoint_every": 200,
    "validation_episodes": 2,
    "curve_episodes": 0,
}
TINY_PLAN = Plan(
    name="tiny",
    families=("ddpg",),
    skills=("turn-and-shoot",),
    seeds=(1, 2),
    overrides={"ddpg": TINY},
    tuning=False,
)


def test_a_plan_file_names_its_runs_by_config_and_bad_plans_are_one_line_errors(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text(
        'name = "more"\nfamilies = ["td3"]\nskills = ["turn-and-shoot"]\nseeds = [4]\n'
        "[overrides.td3]\ntotal_steps = 50000\n"
    )
    (run,) = plan_runs(load_plan(path))
    assert re.fullmatch(r"runs/td3/turn-and-shoot/seed4-[0-9a-f]{8}", run.folder)
    path.write_text('families = ["td3"]\nseeds = [4]\n[overrides.td3]\ncritics = 2\n')
    assert plan_runs(load_plan(path))[0].folder == "runs/td3/go-to-ball/seed4"  # TD3's default
    protocol = plan_runs(Plan())
    # each learned family x the skills it trains x seeds 1-5; shoot-moving-goalie is ours, for
    # DDPG, TD3 and SAC only (CMA-ES has no step size for it, td3-dr keeps the paper's three);
    # attack (ours) for TD3 only, the composition issue's end-to-end learner. cmaes-dr and
    # TD3's attack stay at seeds 1-3 (PROTOCOL_FEWER_SEEDS says why)
    skills = {"ddpg": 4, "cmaes": 3, "td3": 4, "td3-dr": 3, "sac": 4}
    expected = {f: 5 * n for f, n in skills.items()} | {"cmaes-dr": 3 * 3}
    expected["td3"] += 3
    assert Counter(r.family for r in protocol) == expected
    assert len(protocol) == 102
    assert {r.seed for r in protocol if (r.family, r.skill) == ("td3", "attack")} == {1, 2, 3}
    assert protocol[0].folder == "runs/ddpg/go-to-ball/seed1"
    for text, why in (
        (
            'families = ["ddpg"]\nskills = ["shoot-goalie"]\n[overrides.ddpg]\ndemonstrations = 10',
            "no demonstrations",
        ),
        ("seeds = [-1]", "seeds must be"),
        ('families = ["handcoded"]', "not a learned family"),
        ('families = ["ddpg"]\n[overrides.ddpg]\ngamma = 2.0', "--gamma must be"),
        ('families = ["ddpg"]\n[overrides.ddpg]\nwings = 2', "no config field wings"),
        ("colour = 1", "unknown plan keys"),
        ('tuning = "no"', "tuning must be true or false"),
        ('families = "cmaes"', "families must be a list of family names"),
        ("seeds = 4", "seeds must be a list of whole numbers"),
        ("overrides = 5", "overrides must be a table of tables"),
        ("seeds = [1, 1]", "seeds names one twice"),
        ("[fewer_seeds]\nsac = 2", "fewer_seeds.sac must be a list"),
        ('[fewer_seeds]\n"sac/kick-off" = [1]', "not a learned family or family/skill"),
        ('skills = ["go-to-ball", "go-to-ball"]', "skills names one twice"),
        ('families = ["cmaes"]\n[overrides.cmaes]\ngenerations = 2.5', "generations must be int"),
        ('families = ["td3"]\n[overrides.td3]\nkick = 1', "kick must be None or str"),
        ('families = ["td3"]\n[overrides."sac/go-to-ball"]\nseed = 1', "does not train"),
        ('families = ["td3"]\n[overrides."td3/kick-off"]\ntau = 0.1', "unknown skill"),
        ('families = ["td3"]\n[overrides."td3/go-to-ball"]\nwings = 1', "no config field"),
    ):
        path.write_text(text)
        with pytest.raises(BadInput, match=why):
            plan_runs(load_plan(path))


def test_a_family_skill_override_wins_over_the_familys_for_that_skill_only(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text(
        'families = ["td3"]\nskills = ["go-to-ball", "turn-and-shoot"]\nseeds = [1]\n'
        "[overrides.td3]\ntotal_steps = 1000\ntau = 0.01\n"
        '[overrides."td3/go-to-ball"]\ntotal_steps = 5000\n'
    )
    runs = {r.skill: r.overrides for r in plan_runs(load_plan(path))}
    assert runs == {
        "go-to-ball": {"total_steps": 5000, "tau": 0.01},
        "turn-and-shoot": {"total_steps": 1000, "tau": 0.01},
    }
    study = plan_runs(load_plan(BUDGET_STUDY_PLAN))
    caps = {(r.family, r.skill): r.overrides["total_steps"] for r in study}
    caps_per_skill = {"go-to-ball": 500_000, "turn-and-shoot": 200_000, "shoot-goalie": 300_000}
    assert caps == {(f, s): n for f in ("ddpg", "td3", "sac") for s, n in caps_per_skill.items()}
    # the plan of what was left to train: the same runs, folders and overrides as the study's
    rest = plan_runs(load_plan(BUDGET_STUDY_PLAN.with_name("budget-study-sac.toml")))
    assert rest == [r for r in study if (r.family, r.skill) == ("sac", "go-to-ball")]


def test_fewer_seeds_keeps_a_family_or_one_of_its_skills_to_some_seeds(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text(
        'families = ["td3", "ddpg"]\nskills = ["turn-and-shoot", "shoot-goalie"]\n'
        'seeds = [1, 2, 3]\n[fewer_seeds]\n"td3/shoot-goalie" = [2, 9]\nddpg = [3]\n'
    )
    runs = {(r.family, r.skill, r.seed) for r in plan_runs(load_plan(path))}
    assert runs == {
        *(("td3", "turn-and-shoot", k) for k in (1, 2, 3)),
        ("td3", "shoot-goalie", 2),  # 9 is not among the plan's seeds
        ("ddpg", "turn-and-shoot", 3),
        ("ddpg", "shoot-goalie", 3),
    }
    path.write_text('families = ["td3"]\nskills = ["shoot-goalie"]\nseeds = [4, 5]\n')
    assert len(plan_runs(load_plan(path))) == 2  # a plan file's exceptions are its own


@pytest.mark.slow
def test_a_sweep_trains_each_run_once_then_skips_it(tmp_path):
    lines = []
    results = sweep(TINY_PLAN, tmp_path, out=lines.append)
    assert [r["status"] for _, r in results] == ["trained", "trained"]
    for run, _ in results:
        assert (tmp_path / run.folder / "actor.npz").is_file()
        assert (tmp_path / run.folder / "sweep.json").is_file()
    assert sum(line.startswith("start ") for line in lines) == 2
    again = sweep(TINY_PLAN, tmp_path, out=lines.append)
    assert [r["status"] for _, r in again] == ["finished", "finished"]
    # finished, but not the protocol's config: named with the command that ships it, not shipped
    lines.clear()
    assert ship_finished(TINY_PLAN, tmp_path, out=lines.append) == []
    assert sum(line.startswith("not shipped: ddpg turn-and-shoot seed") for line in lines) == 2
    assert "--allow-short" in lines[0] and "total_steps = 200" in lines[0]
    assert (
        lines[-1] == "ship tiny: 0 shipped, 0 replaced, 0 already shipped, 0 not finished, "
        "2 not the protocol"
    )
    assert not (tmp_path / "results" / "policies").exists()


def test_an_override_equal_to_the_default_is_the_protocol_run():
    plan = Plan(families=("td3",), skills=("turn-and-shoot",), seeds=(1,), tuning=False)
    budget = family("td3").config(skill="turn-and-shoot").resolved().total_steps
    same = dataclasses.replace(plan, overrides={"td3": {"total_steps": budget}})
    assert plan_runs(same)[0].folder == plan_runs(plan)[0].folder == "runs/td3/turn-and-shoot/seed1"


@pytest.mark.slow
def test_a_killed_sweep_resumes_to_the_same_policy(tmp_path):
    plan = tmp_path / "plan.toml"
    slow = {**TINY, "total_steps": 500, "snapshot_every": 250, "checkpoint_every": 100}
    body = "".join(f"{k} = {v}\n" for k, v in slow.items())
    plan.write_text(
        'families = ["ddpg"]\nskills = ["turn-and-shoot"]\nseeds = [1]\n[overrides.ddpg]\n' + body
    )
    argv = [sys.executable, "-m", "benchmark", "sweep", "--plan", str(plan)]
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    for root in (whole, killed):
        root.mkdir()
    assert subprocess.run(argv, env=rooted(whole), capture_output=True).returncode == 0
    (run,) = plan_runs(load_plan(plan))
    proc = subprocess.Popen(argv, env=rooted(killed), start_new_session=True)
    checkpoint = killed / run.folder / "checkpoint.pkl"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert checkpoint.exists() and not (killed / run.folder / "actor.npz").exists()
    resumed = subprocess.run(argv, env=rooted(killed), capture_output=True, text=True)
    assert resumed.returncode == 0 and "resumed" in resumed.stdout
    same = (whole / run.folder / "actor.npz").read_bytes()
    assert (killed / run.folder / "actor.npz").read_bytes() == same


@pytest.mark.slow
def test_a_failing_run_is_named_and_the_others_go_on(tmp_path):
    first, _ = plan_runs(TINY_PLAN)
    (tmp_path / first.folder).mkdir(parents=True)
    (tmp_path / first.folder / "checkpoint.pkl").write_bytes(b"garbage")  # resumes, and fails
    results = [r for _, r in sweep(TINY_PLAN, tmp_path, out=lambda _: None)]
    assert results[0]["status"] == "failed" and "corrupt or truncated" in results[0]["error"]
    assert results[1]["status"] == "trained"
    blocked = tmp_path / "blocked"
    (blocked / first.folder).parent.mkdir(parents=True)
    (blocked / first.folder).write_text("a file where the run folder goes")
    result = sweep(TINY_PLAN, blocked, out=lambda _: None)[0][1]  # named, not a traceback
    assert result["status"] == "failed" and "File exists" in result["error"]
    argv = [sys.executable, "-m", "benchmark", "sweep", "--family", "ddpg", "--slots", "0"]
    proc = subprocess.run(argv, env=rooted(tmp_path), capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.startswith("error:")


@pytest.mark.slow
def test_the_same_plan_runs_on_a_local_ray(tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    try:
        results = sweep(TINY_PLAN, tmp_path, backend="ray", out=lambda _: None)
    finally:
        ray.shutdown()
    assert [r["status"] for _, r in results] == ["trained", "trained"]
    for run, _ in results:  # written under the root given, not a Ray worker's working folder
        assert (tmp_path / run.folder / "actor.npz").is_file()


def test_the_hand_coded_tuning_ships_from_its_run_folder(tmp_path):
    from benchmark.protocol.sweep import TUNING_FOLDER, ship_tuning, tune

    repo = Path(__file__).resolve().parents[1] / "results"
    folder = tmp_path / TUNING_FOLDER
    folder.mkdir(parents=True)
    for source in (
        repo / "tuning" / "turn-and-shoot_sweep.csv",
        repo / "policies" / "handcoded-tuned" / "turn-and-shoot.json",
    ):
        (folder / source.name).write_bytes(source.read_bytes())
    assert tune(tmp_path) == "finished"  # not run again
    assert ship_tuning(tmp_path, out=lambda _: None) == []
    shipped = tmp_path / "results" / "policies" / "handcoded-tuned" / "turn-and-shoot.json"
    assert shipped.read_bytes() == (folder / shipped.name).read_bytes()
    assert tune(tmp_path) == "shipped"
    (folder / shipped.name).write_text('{"params": {"bogus": 1}}')
    shipped.unlink()
    (refused,) = ship_tuning(tmp_path, out=lambda _: None)
    assert refused.startswith("hand-coded tuning:") and not shipped.exists()


def test_a_shipped_protocol_run_is_not_trained_again(tmp_path):
    from benchmark.protocol.sweep import is_done, stale_shipped

    run = plan_runs(Plan(families=("ddpg",), skills=("turn-and-shoot",), seeds=(1,)))[0]
    assert not is_done(run, tmp_path)
    shipped = tmp_path / "results" / "policies" / "ddpg" / "turn-and-shoot" / "seed1"
    shipped.mkdir(parents=True)
    assert is_done(run, tmp_path)
    (changed,) = plan_runs(TINY_PLAN)[:1]
    assert not is_done(changed, tmp_path)  # a plan's own settings never count as shipped
    # shipped at an older protocol (a budget raised since): trained again, and replaced
    config = dataclasses.asdict(family("ddpg").config(skill="turn-and-shoot", seed=1).resolved())
    record = {"config": {**config, "total_steps": 100_000}}
    (shipped / "shipped.json").write_text(json.dumps(record))
    assert stale_shipped(run, shipped) == {"total_steps": (100_000, config["total_steps"])}
    assert not is_done(run, tmp_path)
    (shipped / "shipped.json").write_text(json.dumps({"config": config}))
    assert stale_shipped(run, shipped) == {} and is_done(run, tmp_path)


def test_the_protocol_plans_with_an_outside_skill_registered(monkeypatch):
    """An outside skill has no DDPG/TD3 per-skill entry and no CMA-ES step size: the protocol
    plan leaves it out instead of refusing every run (make train stopped on it)."""
    monkeypatch.syspath_prepend(str(Path(__file__).parent / "plugins"))
    from toy_plugin import SPEC

    from benchmark.skills.registry import SKILLS

    before = plan_runs(Plan())
    monkeypatch.setitem(SKILLS, SPEC.name, SPEC)
    assert plan_runs(Plan()) == before
    with pytest.raises(BadInput, match="unknown skill 'toy-reach'"):
        plan_runs(Plan(families=("ddpg",), skills=(SPEC.name,)))


def test_a_dry_run_lists_the_runs_and_slots_and_writes_nothing(tmp_path):
    from benchmark.protocol.sweep import dry_run

    lines = dry_run(TINY_PLAN, tmp_path, slots=2)
    assert lines[0].startswith("trains   ddpg turn-and-shoot seed 1 -> runs/ddpg/turn-and-shoot/")
    assert lines[-1] == "sweep tiny: 2 runs, 2 to go, 2 at once (dry run: nothing trained)"
    assert lines[-2] == (
        "results/policies: 0.0 MB of its 64 MB budget; the runs to go add up to 0.0 MB "
        "(a best actor beside each final one)"
    )
    argv = [sys.executable, "-m", "benchmark", "sweep", "--family", "cmaes", "--dry-run"]
    proc = subprocess.run(argv, env=rooted(tmp_path), capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.count("cmaes ") == 15, proc.stdout  # 3 x 5
    assert list(tmp_path.iterdir()) == []
    # with a shipped run of the family and skill, each run to go gets a time from its record
    from benchmark.protocol.sweep import estimated_s

    shipped = tmp_path / "results" / "policies" / "ddpg" / "turn-and-shoot" / "seed1"
    shutil.copytree(REPO / "results" / "policies" / "ddpg" / "turn-and-shoot" / "seed1", shipped)
    (run,) = [r for r in plan_runs(TINY_PLAN) if r.seed == 2]
    lines = dry_run(TINY_PLAN, tmp_path, slots=2)
    assert lines[1].endswith(f"(~{estimated_s(run, tmp_path) / 60:.0f} min)"), lines
    assert 0 < estimated_s(run, tmp_path) < 60  # 200 steps at the shipped runs' pace
    assert "the runs to go add up to 0.0 MB" in lines[-2]  # TINY's runs are not the protocol's
    # a protocol run to go may add a best actor the size of the family's shipped ones
    protocol = Plan(families=("ddpg",), skills=("turn-and-shoot",), seeds=(1, 2))
    lines = dry_run(protocol, tmp_path, slots=2)
    assert [line.split()[0] for line in lines[:2]] == ["shipped", "trains"]
    best = (shipped / "best.npz").stat().st_size
    assert f"the runs to go add up to {best / 1e6:.1f} MB" in lines[-2], lines


def test_a_plans_wall_time_shares_the_slots_but_splits_no_run():
    from benchmark.protocol.sweep import plan_wall_s

    assert plan_wall_s([600.0], 2) == 600.0  # one run does not share itself over two slots
    assert plan_wall_s([600.0, 600.0, 600.0, 600.0], 2) == 1200.0
    assert plan_wall_s([3000.0, 100.0, 100.0], 2) == 3000.0  # the longest bounds it
    assert plan_wall_s([], 2) == 0.0


def test_a_plans_tensorboard_folder_gives_each_tracking_run_its_own(tmp_path):
    path = tmp_path / "tb.toml"
    path.write_text(
        'name = "tb"\nfamilies = ["sac", "cmaes"]\nskills = ["go-to-ball"]\nseeds = [4]\n'
        'tensorboard = "runs/tensorboard"\n'
    )
    runs = {r.family: r for r in plan_runs(load_plan(path))}
    assert runs["sac"].tensorboard == "runs/tensorboard/sac/go-to-ball/seed4"
    assert runs["cmaes"].tensorboard is None  # CMA-ES keeps no TensorBoard log
    path.write_text('name = "tb"\ntensorboard = 3\n')
    with pytest.raises(BadInput, match="tensorboard must be a folder"):
        load_plan(path)


def test_a_second_ship_waits_for_the_first_and_gives_up_in_one_line(tmp_path):
    from benchmark.core.errors import BadInput
    from benchmark.core.locks import record_lock

    lock, said = tmp_path / "runs" / ".ship.lock", []
    busy = pytest.raises(BadInput, match="another ship has held the record")
    with record_lock(lock), busy, record_lock(lock, timeout_s=0.3, out=said.append):
        pass
    assert len(said) == 1 and "waiting for it" in said[0]
    with record_lock(lock, timeout_s=0.3, out=said.append):  # released: taken at once
        pass
    assert len(said) == 1


def test_a_cmaes_estimate_scales_with_the_episodes_a_generation_plays(tmp_path):
    """CMA-ES's go-to-ball retrains at its tuned 8 episodes a candidate (it shipped at 4): a
    generation of 8 costs twice one of 4, whatever the shipped run played, and the estimate
    says so."""
    from benchmark.protocol.sweep import estimated_s

    skill = "go-to-ball"
    src = REPO / "results" / "policies" / "cmaes" / skill / "seed1"
    shutil.copytree(src, tmp_path / "results" / "policies" / "cmaes" / skill / "seed1")
    plan = Plan(families=("cmaes",), skills=(skill,), seeds=(2,))
    (run,) = plan_runs(plan)
    (four,) = plan_runs(
        dataclasses.replace(plan, overrides={"cmaes": {"episodes_per_candidate": 4}})
    )
    assert estimated_s(run, tmp_path) == pytest.approx(2 * estimated_s(four, tmp_path))

"""attack (SSL/Attack-v0), the plays that compose the primitives, play-best's choice and the
composition report."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import OneAtATime
from gymnasium.utils.env_checker import check_env

from baselines.plays import play_of, read_best_choice
from baselines.plays.play import PlayParams
from baselines.registry import family, make_controller, recording_handoffs
from benchmark.core.errors import BadInput
from benchmark.core.stats import product_difference_interval
from benchmark.protocol.handoffs import HANDOFFS, STARTS, STARTS_HEADER
from benchmark.protocol.handoffs import HEADER as HANDOFF_HEADER
from benchmark.protocol.harness import play, records_to_csv
from benchmark.protocol.record import Record
from benchmark.reports.composition import composition_tables, play_rows
from benchmark.reports.handoffs import handoff_table
from benchmark.skills import AttackEnv, skill_class
from benchmark.skills.observations import ATTACK_VIEWS, AttackObs
from benchmark.skills.shoot_goalie import ShootGoalieEnv


def test_attack_passes_gymnasiums_checker_and_starts_as_declared():
    env = AttackEnv()
    check_env(env, skip_render_check=True)
    gx, r = env.field.half_length_m, env.sim_params.robot.radius_m
    for seed in range(30):
        env.reset(seed=seed)
        x, y, _, *_, bx, by, _, _ = env.world.state()
        assert math.hypot(bx - x, by - y) <= 2.5 + 1e-9
        assert math.hypot(bx - gx, by) > r + env.sim_params.ball.radius_m + 0.05
        assert env.world.goalie_state()[:2] == (gx, 0.0)
    assert env.skill.time_limit_s == 30.0


@pytest.mark.parametrize("skill", list(ATTACK_VIEWS))
def test_each_primitive_sees_in_attack_what_its_own_environment_shows(skill):
    """One measurement (mid-episode, velocities and all), seen by the primitive's environment and
    by attack's: the primitive's view of attack's observation is its observation, bit for bit."""
    own = skill_class(skill)()
    own.reset(seed=5)
    for _ in range(20):
        own.step(np.zeros(own.action_space.shape, np.float32))
    m = own.world.observe()._replace(robot_vx=0.7, robot_vy=-0.2, ball_vx=0.3, ball_vy=0.1)
    attack = AttackEnv()
    attack.reset(seed=5)
    own.world.observe = lambda: m
    attack.world.observe = lambda: m
    seen = attack._observe()[list(ATTACK_VIEWS[skill])]
    np.testing.assert_array_equal(seen, own._observe())
    assert seen.dtype == own._observe().dtype


def test_a_held_ball_start_of_shoot_goalie_is_reachable_in_attack_and_seen_alike():
    """The same true state in both worlds (ideal profile: no noise) gives the same view."""
    goalie = ShootGoalieEnv(profile="ideal")
    attack = AttackEnv(profile="ideal")
    for seed in range(5):
        obs, _ = goalie.reset(seed=seed)
        attack.reset(seed=seed)
        x, y, heading = goalie.world.robot_pose()
        attack.world.place_robot(x, y, heading)
        attack.world.place_ball_on_dribbler()
        view = attack._observe()[list(ATTACK_VIEWS["shoot-goalie"])]
        np.testing.assert_array_equal(view, obs)


def test_a_kick_without_the_ball_does_nothing_and_a_ball_pushed_out_ends_the_episode():
    env = AttackEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(0.0, 0.0, 0.0)
    env.world.place_ball(1.0, 0.0)
    _, _, terminated, _, info = env.step(np.array([0, 0, 0, 1], np.float32))
    assert not terminated and not env.world.kicked
    env.world.place_robot(5.8, 0.0, 0.0)  # facing the goal line from inside, the ball ahead
    env.world.place_ball_on_dribbler()
    env.world.place_ball(5.96, 2.0)
    env.world.place_robot(5.8, 2.0, 0.0)
    for _ in range(60):
        _, reward, terminated, _, info = env.step(np.array([1, 0, 0, -1], np.float32))
        if terminated:
            break
    assert terminated and info["end_reason"] == "out_of_field" and reward == -1.0


def test_a_held_ball_kicked_at_the_open_goal_is_played_out_to_a_goal():
    env = AttackEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(3.0, 0.4, 0.0)
    env.world.place_ball_on_dribbler()
    for _ in range(10):  # the kick waits out the latency, then the shot is played out
        _, reward, terminated, _, info = env.step(np.array([0, 0, 0, 1], np.float32))
        if terminated:
            break
    assert terminated and info["success"] and reward == 1.0
    assert info["crossing_y"] == pytest.approx(0.4, abs=0.02)


def _obs(ball_x=0.0945, ball_y=0.0, aim=1.0, omega=0.0, speed=0.0) -> np.ndarray:
    o = np.zeros(27, np.float32)
    o[AttackObs.BALL_X], o[AttackObs.BALL_Y] = ball_x, ball_y
    o[AttackObs.BALL_DISTANCE] = math.hypot(ball_x, ball_y)
    o[AttackObs.OMEGA], o[AttackObs.VEL_X] = omega, speed
    half = 0.1  # the posts at aim +- half
    o[AttackObs.LEFT_POST_SIN], o[AttackObs.LEFT_POST_COS] = (
        math.sin(aim + half),
        math.cos(aim + half),
    )
    o[AttackObs.RIGHT_POST_SIN], o[AttackObs.RIGHT_POST_COS] = (
        math.sin(aim - half),
        math.cos(aim - half),
    )
    return o


class _Fixed:
    """A primitive that answers one action and counts its calls."""

    batchable = False

    def __init__(self, action):
        self.action, self.calls, self.resets = np.asarray(action, np.float32), 0, []

    def reset(self, seed=None):
        self.resets.append(seed)

    def act(self, obs):
        self.calls += 1
        return self.action


def _toy_play():
    prims = {
        "go-to-ball": _Fixed([0.9, 0.0, 0.1]),
        "turn-and-shoot": _Fixed([0.4, -1.0, 1.0]),
        "shoot-goalie": _Fixed([0.2, 1.0]),
    }
    return play_of(prims), prims


def test_the_play_hands_over_on_its_rules_and_goes_back_when_the_ball_is_lost():
    p, prims = _toy_play()
    p.reset(7)
    assert all(c.resets[-1] == 7 for c in prims.values())
    far = _obs(ball_x=1.0)
    a = p.act(far)
    assert p.stage == "go-to-ball" and a.tolist() == pytest.approx([0.9, 0.0, 0.1, -1.0])
    held = _obs(aim=1.0)
    stages = [p.act(held) is not None and p.stage for _ in range(3)]
    assert stages == ["go-to-ball", "go-to-ball", "turn"]  # three decisions in a row
    a = p.act(held)
    assert p.stage == "turn" and a[2] == pytest.approx(0.4) and a[3] == -1.0  # no kick
    assert p.act(_obs(aim=0.05, omega=3.0)) is not None and p.stage == "turn"  # turning fast
    a = p.act(_obs(aim=0.05))
    assert p.stage == "shoot" and a.tolist() == pytest.approx([0.0, 0.0, 0.2, 1.0])
    for _ in range(2):
        p.act(far)
    assert p.stage == "shoot" and p.returns == 0  # one noisy frame is not a lost ball
    p.act(far)
    assert p.stage == "go-to-ball" and p.returns == 1
    notes = p.episode_notes()
    assert notes["stage"] == "go-to-ball" and notes["returns"] == 1
    assert sum(notes[k] for k in notes if k.startswith("steps_")) == 10


class _Rows(_Fixed):
    """A memoryless primitive that answers its action on every row and counts the blocks."""

    batchable = True

    def __init__(self, action):
        super().__init__(action)
        self.blocks = []

    def act(self, obs):
        if np.ndim(obs) == 1:
            return self.action
        self.blocks.append(len(obs))
        return np.broadcast_to(self.action, (len(obs), len(self.action)))


def test_a_plays_lanes_ask_each_stage_once_per_decision_and_keep_each_episode_apart():
    prims = {
        "go-to-ball": _Rows([0.9, 0.0, 0.1]),
        "turn-and-shoot": _Rows([0.4, -1.0, 1.0]),
        "shoot-goalie": _Rows([0.2, 1.0]),
    }
    lanes = play_of(prims).lanes(3)
    alone = [play_of(prims) for _ in range(3)]
    far, held = _obs(ball_x=1.0), _obs(aim=1.0)
    for k in range(3):
        lanes.reset(k, k)
        alone[k].reset(k)
    # lane 0 sees the ball held from the start, lane 1 far away, lane 2 only from step 3 on
    script = [[held, far, far], [held, far, far], [held, far, held], [held, far, held]]
    for step, rows in enumerate(script):
        for prim in prims.values():
            prim.blocks.clear()
        actions = lanes.act([0, 1, 2], np.stack(rows))
        expected = np.stack([alone[k].act(rows[k]) for k in range(3)])
        np.testing.assert_array_equal(actions, expected)
        if step == 3:  # lane 0 turns, lanes 1 and 2 still drive: one block each
            assert prims["go-to-ball"].blocks[0] == 2 and prims["turn-and-shoot"].blocks[0] == 1
    assert [lanes.episode_notes(k) for k in range(3)] == [a.episode_notes() for a in alone]
    assert lanes.episode_notes(0)["steps_turn"] == 2  # held from the start: turns at step 2
    assert play_of({**prims, "go-to-ball": _Fixed([0.9, 0.0, 0.1])}).lanes(3) is None


def test_near_the_ball_the_play_caps_the_approach_and_with_it_held_brakes_gently():
    p, _ = _toy_play()
    p.reset(0)
    a = p.act(_obs(ball_x=0.2))
    assert math.hypot(a[0], a[1]) * 2.5 == pytest.approx(PlayParams().capture_speed_mps)
    for _ in range(3):
        a = p.act(_obs(speed=1.0))
    assert p.stage == "turn"
    assert a[0] * 2.5 == pytest.approx(1.0 - 2.0 / 60.0, abs=1e-6)  # 2 m/s^2 at 60 Hz


def test_a_play_needs_every_primitive_and_its_cells_their_seed():
    from benchmark.core.paths import results_dir

    with pytest.raises(BadInput, match="shoot-goalie"):
        play_of({s: make_controller("handcoded", s) for s in ("go-to-ball", "turn-and-shoot")})
    with pytest.raises(BadInput, match="training seed"):
        make_controller("play-td3", "attack")
    with pytest.raises(BadInput, match="no controller for go-to-ball"):
        make_controller("play-handcoded", "go-to-ball")

    def shipped(skill: str) -> set[int]:
        runs = (results_dir() / "policies" / "ddpg" / skill).glob("seed*/shipped.json")
        return {int(p.parent.name.removeprefix("seed")) for p in runs}

    every_primitive = shipped("go-to-ball") & shipped("turn-and-shoot") & shipped("shoot-goalie")
    seeds = family("play-ddpg").shipped_seeds("attack", results_dir())
    assert seeds == sorted(every_primitive) and seeds[:3] == [1, 2, 3]


def test_play_best_reads_its_choice_and_says_how_to_make_one(tmp_path):
    with pytest.raises(BadInput, match="composition --choose"):
        read_best_choice(tmp_path / "none.csv")
    path = tmp_path / "play_best.csv"
    path.write_text(
        "skill,controller,validation_episodes,successes,chosen\n"
        "go-to-ball,handcoded,200,199,False\ngo-to-ball,td3-seed2,200,200,True\n"
        "turn-and-shoot,handcoded,200,150,True\nshoot-goalie,ddpg-seed1,200,190,True\n"
    )
    assert read_best_choice(path) == {
        "go-to-ball": "td3-seed2",
        "turn-and-shoot": "handcoded",
        "shoot-goalie": "ddpg-seed1",
    }
    path.write_text(path.read_text().replace("shoot-goalie,ddpg-seed1,200,190,True", ""))
    with pytest.raises(BadInput, match="one chosen controller per primitive"):
        read_best_choice(path)


def test_the_harness_keeps_a_plays_notes_and_plays_it_the_same_whatever_the_workers():
    one = play(make_controller("play-handcoded", "attack"), "attack", "default", 4, workers=1)
    two = play(make_controller("play-handcoded", "attack"), "attack", "default", 4, workers=2)
    assert records_to_csv(one) == records_to_csv(two)
    header = records_to_csv(one).splitlines()[0].split(",")
    assert header[-5:] == ["stage", "returns", "steps_go_to_ball", "steps_turn", "steps_shoot"]
    for r in one:
        assert r["steps"] == r["steps_go_to_ball"] + r["steps_turn"] + r["steps_shoot"]


@pytest.mark.parametrize("name, seed", [("play-handcoded", None), ("play-td3", 1)])
def test_a_play_on_lanes_gives_the_records_it_gives_one_episode_at_a_time(name, seed):
    lanes = play(make_controller(name, "attack", training_seed=seed), "attack", "default", 6)
    alone = play(
        OneAtATime(make_controller(name, "attack", training_seed=seed)), "attack", "default", 6
    )
    assert records_to_csv(lanes) == records_to_csv(alone)


def test_the_product_interval_is_the_point_for_constant_samples_and_covers_it_otherwise():
    ones = np.ones(50)
    assert product_difference_interval(ones, [ones, ones]) == (0.0, 0.0)
    rng = np.random.default_rng(1)
    play_, a, b = (rng.random(400) < p for p in (0.6, 0.9, 0.8))
    low, high = product_difference_interval(play_, [a, b])
    point = play_.mean() - a.mean() * b.mean()
    assert low < point < high and high - low < 0.2


def _episodes(successes: list[bool], stages: list[str] | None = None) -> pd.DataFrame:
    n = len(successes)
    df = pd.DataFrame(
        {
            "episode": range(n),
            "seed": [1_000_000 + i for i in range(n)],
            "success": successes,
            "time_s": [1.0] * n,
            "steps": [60] * n,
            "return": [1.0 if s else -1.0 for s in successes],
            "crossing_y": [""] * n,
            "end_reason": ["success" if s else "timeout" for s in successes],
        }
    )
    if stages is not None:
        df["stage"], df["returns"] = stages, [1 if s == "go-to-ball" else 0 for s in stages]
    return df


def test_the_composition_report_reads_the_plays_and_their_primitives_files(tmp_path, monkeypatch):
    """500-episode files made up for the hand-coded play and its primitives: the rates, the
    product, the failure stages and the returns come out as counted."""
    monkeypatch.setattr("benchmark.reports.composition.TABLE_PROFILES", ("default",))
    root = tmp_path
    folder = root / "episodes" / "default"
    rates = {"go-to-ball": 1.0, "turn-and-shoot": 0.9, "shoot-goalie": 0.8}
    for skill, rate in rates.items():
        (folder / skill).mkdir(parents=True)
        k = round(500 * rate)
        _episodes([True] * k + [False] * (500 - k)).to_csv(
            folder / skill / "handcoded.csv", index=False
        )
    (folder / "attack").mkdir()
    stages = ["shoot"] * 360 + ["go-to-ball"] * 40 + ["turn"] * 30 + ["shoot"] * 70
    _episodes([True] * 360 + [False] * 140, stages).to_csv(
        folder / "attack" / "play-handcoded.csv", index=False
    )
    (row,) = play_rows(Record.load(root), "default")
    assert row["play"] == "play-handcoded" and row["success_rate"] == 0.72
    assert row["product"] == pytest.approx(0.72) and row["difference"] == pytest.approx(0.0)
    assert (row["failed_in_go_to_ball"], row["failed_in_turn"], row["failed_in_shoot"]) == (
        40,
        30,
        70,
    )
    assert row["returned_episodes"] == 40
    assert row["difference_ci95_low"] < 0 < row["difference_ci95_high"]
    csv_text, md = composition_tables(Record.load(root))
    assert "| play-handcoded | 0.720 [" in md and "No end-to-end learner" in md


def test_play_best_on_play_climbs_one_primitive_at_a_time(monkeypatch, tmp_path):
    """Each primitive's candidates are scored by the play they make, on attack's validation
    episodes, the others held at the choice so far; a tie keeps the first (hand-coded) one,
    and the last row scores play-best's play on the same episodes."""
    from benchmark.protocol import composition
    from benchmark.protocol.harness import Cell

    monkeypatch.setattr(
        composition,
        "candidates",
        lambda skill, root: [Cell(skill, "handcoded"), Cell(skill, "random")],
    )
    skills = composition.composed_skills()
    handcoded = dict.fromkeys(skills, "handcoded")
    rows = composition.choose_on_play(tmp_path, handcoded, episodes=6, workers=1)
    assert [r["skill"] for r in rows] == [s for s in skills for _ in range(2)] + ["attack"]
    for skill in skills:
        (chosen,) = [r for r in rows if r["skill"] == skill and r["chosen"]]
        assert chosen["controller"] == "handcoded"  # random primitives score no more
    all_handcoded = rows[0]["successes"]
    assert all_handcoded > 0 and rows[1]["successes"] == 0  # a random go-to-ball fetches none
    assert rows[-1] == {
        "skill": "attack",
        "controller": "play-best: handcoded + handcoded + handcoded",
        "validation_episodes": 6,
        "successes": all_handcoded,
        "chosen": False,
        "policies": "handcoded handcoded handcoded",
    }
    path = composition.write_choice(rows, tmp_path / "play_best_on_play.csv")
    assert read_best_choice(path) == handcoded  # the play family reads what was chosen
    assert rows[1]["policies"] == "random handcoded handcoded"


def test_a_choice_made_again_plays_only_the_plays_whose_policies_changed(monkeypatch, tmp_path):
    """The last choice's scores stand for the plays of the same policies on the same
    episodes: made again with nothing changed it plays nothing and writes the same file; a
    retrained run's plays are played again, and only they."""
    from benchmark.core.paths import policy_dir
    from benchmark.protocol import composition
    from benchmark.protocol.harness import Cell

    skills = composition.composed_skills()
    handcoded = dict.fromkeys(skills, "handcoded")
    for skill in skills:  # a shipped-looking td3 seed 1 on every primitive
        folder = policy_dir("td3", skill, 1, tmp_path)
        folder.mkdir(parents=True)
        (folder / family("td3").policy_file).write_bytes(skill.encode())
    monkeypatch.setattr(
        composition,
        "candidates",
        lambda skill, root: [Cell(skill, "handcoded"), Cell(skill, "td3", training_seed=1)],
    )
    played = []

    def evaluate(cell, episodes, workers, seeds, label, controller):
        played.append(label)
        return [{"success": label.count("td3") == 0}] * episodes  # the hand-coded play wins

    monkeypatch.setattr(composition, "evaluate", evaluate)
    monkeypatch.setattr(composition, "composed_play", lambda choice, root: None)
    first = composition.write_choice(
        composition.choose_on_play(tmp_path, handcoded, episodes=6, workers=1, out=str),
        tmp_path / "first.csv",
    )
    assert len(played) == 1 + len(skills)  # one all-hand-coded play, one with each td3 primitive
    text = first.read_bytes()

    played.clear()
    known = composition.known_scores(first, 6)
    again = composition.choose_on_play(tmp_path, handcoded, episodes=6, workers=1, known=known)
    assert played == [] and composition.write_choice(again, first).read_bytes() == text
    assert composition.known_scores(first, 200) == {}  # other episodes: nothing stands

    retrained = policy_dir("td3", "turn-and-shoot", 1, tmp_path) / family("td3").policy_file
    retrained.write_bytes(b"retrained")
    composition.choose_on_play(tmp_path, handcoded, episodes=6, workers=1, known=known, out=str)
    assert played == ["attack/handcoded + td3-seed1 + handcoded"]


def test_the_composition_claim_takes_the_play_chosen_better_on_validation(tmp_path):
    from benchmark.protocol.composition import HEADER, write_choice
    from benchmark.reports.conjectures import better_chosen_play

    skills = ("go-to-ball", "turn-and-shoot", "shoot-goalie")
    best = {"go-to-ball": "handcoded", "turn-and-shoot": "handcoded", "shoot-goalie": "ddpg-seed2"}
    rows = [
        {"skill": s, "controller": c, "validation_episodes": 200, "successes": 0, "chosen": True}
        for s, c in best.items()
    ]
    write_choice(rows, tmp_path / "composition" / "play_best.csv")

    def on_play(final: int, scored: int, of: dict[str, str]) -> None:
        stages = [
            {"skill": s, "controller": "handcoded", "validation_episodes": 200,
             "successes": final, "chosen": True}
            for s in skills
        ]  # fmt: skip
        named = "play-best: " + " + ".join(of[s] for s in skills)
        last = {"skill": "attack", "controller": named, "validation_episodes": 200,
                "successes": scored, "chosen": False}  # fmt: skip
        write_choice([*stages, last], tmp_path / "composition" / "play_best_on_play.csv")

    assert better_chosen_play(Record.load(tmp_path))[0] == "play-best"  # no choice yet
    on_play(180, 44, best)
    assert better_chosen_play(Record.load(tmp_path))[0] == "play-best"  # not played yet
    cell = tmp_path / "episodes" / "default" / "attack" / "play-best-on-play.csv"
    cell.parent.mkdir(parents=True)
    cell.write_text("episode,seed,success,time_s\n0,0,True,1.0\n")
    name, why = better_chosen_play(Record.load(tmp_path))
    assert name == "play-best-on-play" and "play-best-on-play 180, play-best 44" in why
    assert "chosen before" not in why  # it saw every candidate there is: the hand-coded ones
    (tmp_path / "policies" / "ddpg" / "go-to-ball" / "seed1").mkdir(parents=True)
    _, why = better_chosen_play(Record.load(tmp_path))
    assert "chosen before 1 of today's 4 candidates were shipped" in why
    on_play(44, 44, best)
    assert better_chosen_play(Record.load(tmp_path))[0] == "play-best"  # a tie: play-best
    on_play(180, 44, {**best, "shoot-goalie": "td3-seed1"})  # scored another play-best
    name, why = better_chosen_play(Record.load(tmp_path))
    assert name == "play-best" and "changed since" in why
    assert HEADER == ["skill", "controller", "validation_episodes", "successes", "chosen"]


def test_a_play_recording_its_handoffs_plays_the_same_episodes_and_says_what_each_was_handed():
    plain = play(make_controller("play-handcoded", "attack"), "attack", "default", 4, workers=1)
    recording = recording_handoffs(make_controller("play-handcoded", "attack"))
    handed = play(recording, "attack", "default", 4, workers=1)
    assert all(r.items() <= h.items() for r, h in zip(plain, handed, strict=True))
    assert "go_to_ball_speed_mps" not in plain[0]  # the protocol's files are unchanged
    for h in handed:
        assert h["go_to_ball_ball_distance_m"] > PlayParams().held_distance_m  # a resting ball
        assert math.isnan(h["turn_speed_mps"]) == (h["steps_turn"] == 0)
        assert math.isnan(h["shoot_speed_mps"]) == (h["steps_shoot"] == 0)
        if h["steps_turn"]:  # the turn is handed the ball on the dribbler
            assert h["turn_ball_distance_m"] <= PlayParams().held_distance_m
    with pytest.raises(BadInput, match="is not a play"):
        recording_handoffs(make_controller("handcoded", "go-to-ball"))


def test_the_handoff_table_counts_what_each_stage_was_handed_and_passed_on(tmp_path):
    """Made-up replays of the hand-coded play: 10 episodes, the turn handed 8 and passing 6 to
    the shot, which scores 3; beside its primitives' own rates."""
    folder = tmp_path / "episodes" / "default"
    for skill, k in {"go-to-ball": 500, "turn-and-shoot": 450, "shoot-goalie": 400}.items():
        (folder / skill).mkdir(parents=True)
        _episodes([True] * k + [False] * (500 - k)).to_csv(
            folder / skill / "handcoded.csv", index=False
        )
    nan = float("nan")
    rows = []
    for i in range(10):
        turn = [0.1, 4.0, 0.5, 0.2] if i < 8 else [nan] * 4
        shoot = [0.1, 4.0, -0.1, 0.0] if i < 6 else [nan] * 4
        rows.append(["play-handcoded", i, 1_000_000 + i, i < 3, "shoot", 0, 2.0, 6.0, 1.0, 0.0,
                     *turn, *shoot])  # fmt: skip
    (tmp_path / "composition").mkdir()
    pd.DataFrame(rows, columns=HANDOFF_HEADER).to_csv(tmp_path / HANDOFFS, index=False)
    starts = [[s, 0, 1_000_000, nan, 3.0, 0.2, nan] for s in ("turn-and-shoot", "shoot-goalie")]
    pd.DataFrame(starts, columns=STARTS_HEADER).to_csv(tmp_path / STARTS, index=False)
    table = handoff_table(Record.load(tmp_path))
    lines = {line.split(" | ")[1]: line for line in table.splitlines() if "play-handcoded" in line}
    assert "| 10 | 0.800 [" in lines["go-to-ball (handcoded)"]
    assert "| 8 | 0.750 [" in lines["turn (handcoded)"]
    assert (
        "| 6 | 0.500 [" in lines["shoot (handcoded)"] and "| 0.800 |" in lines["shoot (handcoded)"]
    )
    assert (
        "0.10 / 4.00 m, 28.65°, 0.20 m/s | — / 3.00 m, 11.46°, — m/s |" in lines["turn (handcoded)"]
    )

"""The open angle: the best-response goalie on known goals, the goalie placed where it is
asked, the replays as the code plays them, and the split's statistics on known values."""

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import benchmark  # noqa: F401  (registers the skills)
from benchmark.core.errors import BadInput
from benchmark.core.stats import binary_entropy_bits
from benchmark.protocol.harness import make_cell_controller, play, records_to_csv
from benchmark.protocol.open_angle import (
    BLOCK_REACH_M,
    GOALIE_GRID_M,
    Shooter,
    best_response_y,
    blocked_counts,
    recorded_goalie_y,
)
from benchmark.reports.open_angle import open_angle_rows

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"


def test_the_grid_spans_the_moving_goalies_range_in_centimetres():
    assert GOALIE_GRID_M[0] == -0.51 and GOALIE_GRID_M[-1] == 0.51 and len(GOALIE_GRID_M) == 103
    assert pytest.approx(0.09 + 0.0215 + 0.10) == BLOCK_REACH_M


def test_the_best_response_blocks_the_most_goals_ties_to_the_centre_then_lower():
    goals = np.array([0.40, 0.42, 0.45, -0.30])
    assert blocked_counts(goals, (0.0, 0.3, 0.42)).tolist() == [0, 3, 3]
    assert best_response_y(goals) == pytest.approx(0.24)  # the nearest-centre of those that take 3
    assert best_response_y(np.array([0.3, -0.3])) == pytest.approx(-0.09)  # both sides tie: lower
    assert best_response_y(np.array([])) == 0.0  # nothing to block: the paper's goalie


def test_the_entropy_of_a_split_on_known_values():
    assert binary_entropy_bits(5, 10) == 1.0
    assert binary_entropy_bits(0, 10) == 0.0 and binary_entropy_bits(10, 10) == 0.0
    assert binary_entropy_bits(1, 4) == pytest.approx(0.811278, abs=1e-6)
    assert math.isnan(binary_entropy_bits(0, 0))


def test_the_goalie_stands_where_it_is_asked_and_the_attacker_sees_it_there():
    base = gym.make("SSL/ShootGoalie-v0").unwrapped
    moved = gym.make("SSL/ShootGoalie-v0", goalie_y_m=0.3).unwrapped
    a, _ = base.reset(seed=3)
    b, _ = moved.reset(seed=3)
    assert moved.world.goalie.position.y == pytest.approx(0.3)
    # the same start, turned to face the goalie where it now stands, which it sees dead ahead
    assert a[5] == b[5] and not np.array_equal(a[6:10], b[6:10])
    x, y, heading = moved.world.robot_pose()
    assert heading == pytest.approx(math.atan2(0.3 - y, moved.field.half_length_m - x))
    assert abs(b[10]) < 0.02 and b[11] > 0.999
    for bad in (0.6, "left", math.nan):
        with pytest.raises(BadInput, match="goalie_y_m"):
            gym.make("SSL/ShootGoalie-v0", goalie_y_m=bad)


def test_a_goalie_at_the_centre_replays_the_default_cell():
    shooter = Shooter("shoot-goalie", "ddpg-seed1")
    records = play(
        make_cell_controller(shooter.controller),
        "shoot-goalie",
        "default",
        12,
        workers=1,
        env_options={"goalie_y_m": 0.0},
    )
    committed = shooter.default_path(RESULTS).read_text().splitlines(keepends=True)[:13]
    assert records_to_csv(records) == "".join(committed)


# A spot check of the committed replays (the same code plays every one of them)
REPLAYS = [("shoot-goalie", "ddpg-seed1"), ("shoot-goalie", "handcoded")]
REPLAYS += [("shoot-moving-goalie", "handcoded")]


@pytest.mark.parametrize("skill, cell", REPLAYS)
def test_the_committed_replays_are_what_the_code_plays(skill, cell):
    shooter = Shooter(skill, cell)
    goalie_y = best_response_y(shooter.goals_y_m(RESULTS))
    assert recorded_goalie_y(RESULTS)[(skill, cell)] == goalie_y
    controller = make_cell_controller(shooter.controller)
    best = play(controller, "shoot-goalie", "default", 8, 1, env_options={"goalie_y_m": goalie_y})
    files = [(best, shooter.best_response_path(RESULTS))]
    if skill == "shoot-goalie":
        files.append(
            (
                play(controller, "shoot-moving-goalie", "default", 8, 1),
                shooter.reactive_path(RESULTS),
            )
        )
    for records, path in files:
        assert records_to_csv(records) == "".join(path.read_text().splitlines(keepends=True)[:9])


def test_the_rows_count_what_the_files_hold():
    from benchmark.protocol.store import read_episodes

    rows = {(r["skill"], r["controller"]): r for r in open_angle_rows(RESULTS)}
    runs = [rows[("shoot-goalie", f"ddpg-seed{k}")] for k in (1, 2, 3)]
    for k, row in enumerate(runs, start=1):
        shooter = Shooter("shoot-goalie", f"ddpg-seed{k}")
        goals = shooter.goals_y_m(RESULTS)
        assert (row["goals"], row["left"]) == (len(goals), int((goals > 0).sum()))
        assert row["entropy_bits"] == binary_entropy_bits(row["left"], row["goals"])
        assert row["goalie_y_m"] == best_response_y(goals)
        assert row["blocked_goals"] == blocked_counts(goals, (row["goalie_y_m"],))[0]
        replay = read_episodes(shooter.best_response_path(RESULTS))["success"]
        assert row["best_response_rate"] == replay.mean()
    pooled = rows[("shoot-goalie", "ddpg (pooled)")]
    assert pooled["runs"] == 3 and pooled["goals"] == sum(r["goals"] for r in runs)
    assert pooled["best_response_rate"] == pytest.approx(
        np.mean([r["best_response_rate"] for r in runs])
    )


def test_the_open_angle_claims_follow_their_declared_tests():
    from benchmark.reports import claims

    rows = [r for r in open_angle_rows(RESULTS) if r["skill"] == "shoot-goalie"]
    ddpg = [r for r in rows if r["controller"].startswith("ddpg-seed")]
    larger = [max(r["left"], r["right"]) for r in ddpg]
    lows = [claims.wilson_interval(k, r["goals"]) for k, r in zip(larger, ddpg, strict=True)]
    one_side = claims.one_side(RESULTS)
    if all(low >= claims.ONE_SIDE_FROM for low, _ in lows):
        assert one_side["verdict"] == claims.HOLDS
    elif any(high < claims.ONE_SIDE_FROM for _, high in lows):
        assert one_side["verdict"] == claims.FAILS
    blocked = claims.fails_when_blocked(RESULTS)
    rates = [claims.wilson_interval(r["best_response_successes"], r["episodes"]) for r in ddpg]
    if any(low >= claims.FAILS_BELOW for low, _ in rates):
        assert blocked["verdict"] == claims.FAILS
    elif all(high < claims.FAILS_BELOW for _, high in rates):
        assert blocked["verdict"] == claims.HOLDS
    assert all(f"{r['controller']}:" in blocked["measured"] for r in ddpg)

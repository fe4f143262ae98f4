"""The open angle: the best-response goalie on known goals, the goalie placed where it is
asked, the replays as the code plays them, and the split's statistics on known values."""

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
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
from benchmark.protocol.record import Record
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

    rows = {(r["skill"], r["controller"]): r for r in open_angle_rows(Record.load(RESULTS))}
    seeds = [k for k in range(1, 10) if ("shoot-goalie", f"ddpg-seed{k}") in rows]
    assert seeds[:3] == [1, 2, 3]  # the paper's three, and any more the record holds
    runs = [rows[("shoot-goalie", f"ddpg-seed{k}")] for k in seeds]
    for k, row in zip(seeds, runs, strict=True):
        shooter = Shooter("shoot-goalie", f"ddpg-seed{k}")
        goals = shooter.goals_y_m(RESULTS)
        assert (row["goals"], row["left"]) == (len(goals), int((goals > 0).sum()))
        assert row["entropy_bits"] == binary_entropy_bits(row["left"], row["goals"])
        assert row["goalie_y_m"] == best_response_y(goals)
        assert row["blocked_goals"] == blocked_counts(goals, (row["goalie_y_m"],))[0]
        replay = read_episodes(shooter.best_response_path(RESULTS))["success"]
        assert row["best_response_rate"] == replay.mean()
    pooled = rows[("shoot-goalie", "ddpg (pooled)")]
    assert pooled["runs"] == len(runs) and pooled["goals"] == sum(r["goals"] for r in runs)
    assert pooled["best_response_rate"] == pytest.approx(
        np.mean([r["best_response_rate"] for r in runs])
    )


def _expected_verdict(follows: list[bool]) -> str:
    from benchmark.reports import conjectures as claims

    k, n = sum(follows), len(follows)
    return claims.HOLDS if k == n else claims.FAILS if k == 0 else f"holds for {k} of {n} runs"


def test_the_open_angle_claims_follow_their_declared_tests():
    """Run by run: each DDPG run's exact binomial test, Holm-corrected across the runs, and
    the verdict says for how many runs the claim holds (scipy's binomtest, worked here)."""
    from scipy.stats import binomtest

    from benchmark.reports import conjectures as claims

    rows = [r for r in open_angle_rows(Record.load(RESULTS)) if r["skill"] == "shoot-goalie"]
    ddpg = [r for r in rows if r["controller"].startswith("ddpg-seed")]

    def holm_follow(ps: list[float]) -> list[bool]:
        order = sorted(range(len(ps)), key=lambda i: ps[i])
        out, running = [False] * len(ps), 0.0
        for rank, i in enumerate(order):
            running = max(running, min(1.0, (len(ps) - rank) * ps[i]))
            out[i] = running < claims.SIGNIFICANCE
        return out

    larger = [max(r["left"], r["right"]) for r in ddpg]
    ps = [
        binomtest(k, r["goals"], claims.ONE_SIDE_FROM, alternative="greater").pvalue
        for k, r in zip(larger, ddpg, strict=True)
    ]
    one_side = claims.one_side(Record.load(RESULTS))
    assert one_side["verdict"] == _expected_verdict(holm_follow(ps))
    ps = [
        binomtest(r["best_response_successes"], r["episodes"], 0.5, alternative="less").pvalue
        for r in ddpg
    ]
    blocked = claims.fails_when_blocked(Record.load(RESULTS))
    assert blocked["verdict"] == _expected_verdict(holm_follow(ps))
    assert all(f"{r['controller']}:" in blocked["measured"] for r in ddpg)
    assert f"of {len(ddpg)} runs" in blocked["measured"]


def test_a_family_claim_pairs_run_with_run_not_one_run_with_three():
    """One hand-coded run against three runs of a family: the old pooled test paired each
    hand-coded episode with three runs' (1,500 pairs), the run-level one pairs it once per
    run and decides on the runs' spread. Three runs each losing the same 10 of 500: the pooled
    McNemar counts 30 discordant pairs, each run's own test 10."""
    from benchmark.core.stats import mcnemar_exact
    from benchmark.reports.comparisons import Side, compare
    from benchmark.reports.verdicts import holm_runs, runs_minus

    base = np.ones(500, bool)
    worse = base.copy()
    worse[:10] = False  # 10 of 500 lost
    hand = Side("handcoded", (pd.DataFrame({"success": base, "time_s": 1.0}),))
    runs = tuple(pd.DataFrame({"success": worse, "time_s": 1.0}) for _ in range(3))
    family = Side("ddpg (pooled)", runs, pooled=True, seeds=(1, 2, 3))
    pooled = compare(family, hand)
    assert pooled["only_b"] == 30  # the old pooled test's discordant pairs: three runs x 10
    old_p = mcnemar_exact(0, 30)  # 1.9e-9: three runs counted as 1,500 pairs
    one_run_p = mcnemar_exact(0, 10)  # 0.002: each run against the hand-coded run once
    assert old_p < one_run_p / 1e5
    # the comparison of a pooled side gives no stacked p: its run pairs, Holm-corrected
    assert math.isnan(pooled["mcnemar_p"]) and pooled["run_pairs_differ"] == "3 of 3"
    assert [d.mean() for d in runs_minus(family, hand)] == pytest.approx([-0.02] * 3)
    # Holm across the three: 3 x 0.002, each run still significantly worse on its own
    assert holm_runs(family, hand) == (["ddpg-seed1", "ddpg-seed2", "ddpg-seed3"], [])

"""shoot-moving-goalie's goalie: on its line, within an SSL robot's limits, in the way of a shot
it has seen coming, and too slow for the far corner from a standing start."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import benchmark  # noqa: F401  (registers the skills)
from benchmark.skills import MovingGoalieParams, ShootMovingGoalieEnv

DT = 1 / 60


def goalie_track(env: ShootMovingGoalieEnv) -> list[tuple[float, float, float]]:
    """The goalie's (x, y, vy) after every world step from now on."""
    track = [env.world.goalie_state()]
    env.on_world_step = lambda: track.append(env.world.goalie_state())
    return track


def test_the_environment_passes_gymnasiums_checks():
    check_env(gym.make("SSL/ShootMovingGoalie-v0").unwrapped, skip_render_check=True)


@pytest.mark.parametrize("profile", ["default", "reality-gap"])
def test_the_goalie_never_leaves_its_line_or_exceeds_its_limits(profile):
    limits = gym.make("SSL/ShootMovingGoalie-v0", profile=profile).unwrapped.sim_params.robot
    reach = MovingGoalieParams().range_m
    moved = 0.0
    for seed in range(25):
        env = gym.make("SSL/ShootMovingGoalie-v0", profile=profile).unwrapped
        env.reset(seed=seed)
        track = goalie_track(env)
        rng = np.random.default_rng(seed)
        for t in range(600):
            kick = 1.0 if t > 40 and rng.random() < 0.05 else -1.0
            *_, terminated, truncated, _ = env.step(np.array([rng.uniform(-1, 1), kick], "f"))
            if terminated or truncated:
                break
        for (_, y0, v0), (x1, y1, v1) in zip(track, track[1:], strict=False):
            assert x1 == env.field.half_length_m
            assert abs(y1) <= reach + 1e-9
            assert abs(v1) <= limits.max_speed_mps + 1e-9
            assert abs(v1 - v0) <= limits.max_accel_mps2 * DT + 1e-9
            moved = max(moved, abs(y1 - y0))
    assert moved > 0.0  # it did move


def shot_at(env: ShootMovingGoalieEnv, x: float, y: float, aim_y: float, settle_steps: int):
    """The attacker at (x, y) aimed at (goal line, aim_y), holding still ``settle_steps``, then
    a full kick; the episode's end reason."""
    env.reset(seed=0)
    gx = env.field.half_length_m
    env.world.place_robot(x, y, math.atan2(aim_y - y, gx - x))
    env.world.place_ball_on_dribbler()
    env._seen.clear()
    env._look()
    for _ in range(settle_steps):
        *_, terminated, truncated, info = env.step(np.array([0.0, -1.0], "f"))
        assert not (terminated or truncated)
    *_, terminated, _, info = env.step(np.array([0.0, 1.0], "f"))
    assert terminated
    return info["end_reason"]


def test_a_shot_at_a_reactive_goalie_already_in_place_is_blocked():
    env = gym.make("SSL/ShootMovingGoalie-v0", profile="ideal").unwrapped
    # aimed at y = 0.3: the goalie has a second to get there before the kick
    assert shot_at(env, 3.0, 0.0, 0.3, settle_steps=60) == "blocked"
    assert abs(env.world.goalie_state()[1] - 0.3) < 0.05


def test_the_reactive_goalie_cannot_reach_the_far_corner_from_a_standing_start():
    env = gym.make("SSL/ShootMovingGoalie-v0", profile="ideal").unwrapped
    # aimed at the centre, the goalie stands there; then a quick turn to the far corner
    env.reset(seed=0)
    gx = env.field.half_length_m
    env.world.place_robot(4.5, 0.0, 0.0)
    env.world.place_ball_on_dribbler()
    env._seen.clear()
    env._look()
    for _ in range(30):
        env.step(np.array([0.0, -1.0], "f"))
    assert abs(env.world.goalie_state()[1]) < 1e-9
    corner = 0.5
    env.world.place_robot(4.5, 0.0, math.atan2(corner, gx - 4.5))
    env.world.place_ball_on_dribbler()
    *_, terminated, _, info = env.step(np.array([0.0, 1.0], "f"))
    assert terminated and info["end_reason"] == "success"


def test_a_placed_goalie_stands_where_it_was_drawn_and_each_seed_draws_its_own():
    ys = set()
    for seed in range(8):
        env = gym.make("SSL/ShootMovingGoalie-v0", goalie="placed").unwrapped
        env.reset(seed=seed)
        y = env.world.goalie_state()[1]
        for _ in range(20):
            env.step(np.array([0.5, -1.0], "f"))
        assert env.world.goalie_state()[1] == y
        ys.add(y)
    assert len(ys) == 8 and max(abs(y) for y in ys) <= MovingGoalieParams().range_m


def test_an_unknown_behaviour_is_a_one_line_error():
    from benchmark.core.errors import BadInput

    with pytest.raises(BadInput, match="^goalie must be one of placed, reactive"):
        gym.make("SSL/ShootMovingGoalie-v0", goalie="teleport")
    params = MovingGoalieParams(behaviour="teleport")  # the keyword it came in by
    with pytest.raises(BadInput, match="^goalie_params.behaviour must be one of placed"):
        gym.make("SSL/ShootMovingGoalie-v0", goalie_params=params)


def test_the_same_seed_gives_the_same_episode():
    def episode():
        env = gym.make("SSL/ShootMovingGoalie-v0", profile="reality-gap").unwrapped
        env.reset(seed=7)
        track = goalie_track(env)
        for t in range(100):
            *_, terminated, truncated, _ = env.step(np.array([0.4, 1.0 if t == 50 else -1], "f"))
            if terminated or truncated:
                break
        return track

    assert episode() == episode()

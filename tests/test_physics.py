"""The simulator's physics against design §2. Each test fails if the model is wrong."""

import math

import numpy as np
import pytest

from benchmark.sim import World, make_params
from benchmark.sim.batched import BatchedWorld
from benchmark.sim.scene_view import SceneView

IDEAL = make_params("ideal")
DT = IDEAL.timing.control_dt_s


def world(profile: str = "ideal", seed: int = 0) -> World:
    return World(make_params(profile), seed=seed)


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.0, math.pi - 0.1])
def test_full_kick_launches_ball_at_max_speed_along_heading(heading):
    w = world()
    w.place_robot(0.0, 0.0, heading)
    w.place_ball_on_dribbler()
    assert w.ball_on_dribbler()
    w.command(0.0, 0.0, 0.0, kick_speed=6.5)
    w.step()
    assert w.kicked
    vx, vy = w.kick_velocity
    assert math.hypot(vx, vy) == pytest.approx(6.5, abs=0.1)
    assert abs(math.remainder(math.atan2(vy, vx) - heading, 2 * math.pi)) < 0.01
    # After one control step of sliding friction the ball still goes at the launch speed.
    assert math.hypot(*w.ball_velocity()) == pytest.approx(6.5, abs=0.1)


def test_kick_without_ball_does_nothing():
    w = world()
    w.place_robot(0.0, 0.0, 0.0)
    w.place_ball(2.0, 2.0)
    w.command(0.0, 0.0, 0.0, kick_speed=6.5)
    w.step()
    assert not w.kicked
    assert w.ball_velocity() == (0.0, 0.0)


def two_phase_distance(v0, slide=2.5, roll=0.3, ratio=0.6):
    v1 = ratio * v0
    return (v0**2 - v1**2) / (2 * slide) + v1**2 / (2 * roll)


def test_ball_stops_after_two_phase_distance():
    w = world()
    w.place_robot(-5.0, -4.0, 0.0)
    w.place_ball(-4.0, 0.0, 2.0, 0.0)
    for _ in range(int(15 / DT)):
        w.step()
    assert w.ball_velocity() == (0.0, 0.0)
    travelled = w.ball_position()[0] + 4.0
    assert travelled == pytest.approx(two_phase_distance(2.0), rel=0.05)


def test_ball_decelerates_in_two_distinct_phases():
    w = world()
    w.place_robot(-5.0, -4.0, 0.0)
    w.place_ball(-4.0, 0.0, 4.0, 0.0)
    speeds = [4.0]
    for _ in range(120):
        w.step()
        speeds.append(w.ball_velocity()[0])
    decel = -np.diff(speeds) / DT
    assert decel[5] == pytest.approx(2.5, rel=0.02)  # sliding
    assert decel[100] == pytest.approx(0.3, rel=0.02)  # rolling, after 0.6 x launch speed


def spin_with_ball(omega: float, strength: float, seconds: float) -> float | None:
    """Spin in place with the ball on the dribbler; return when it was lost, or None."""
    w = world()
    w.place_robot(0.0, 0.0, 0.3)
    w.place_ball_on_dribbler()
    for _ in range(round(seconds / DT)):
        w.command(0.0, 0.0, omega, dribble=strength)
        w.step()
        if not w.ball_on_dribbler():
            return w.time_s
    return None


def test_full_dribbler_holds_ball_at_5_radps_for_5_s():
    assert spin_with_ball(5.0, 1.0, 5.0) is None


def test_full_dribbler_loses_ball_within_1_s_at_9_radps():
    lost = spin_with_ball(9.0, 1.0, 2.0)
    assert lost is not None and lost <= 1.0


def test_weak_dribbler_loses_ball_at_4_radps():
    lost = spin_with_ball(4.0, 0.2, 2.0)
    assert lost is not None and lost <= 1.0


def test_no_dribble_turn_loses_ball():
    assert spin_with_ball(3.0, 0.0, 2.0) is not None


def test_robot_accelerates_to_max_speed_in_speed_over_accel_seconds():
    w = world()
    w.place_robot(-5.0, 0.0, 0.4)
    w.place_ball(5.0, 4.0)
    w.command(2.5, 0.0, 0.0)
    speeds, reached = [0.0], None
    for _ in range(120):
        w.step()
        speeds.append(math.hypot(*w.robot_velocity()[:2]))
        if reached is None and speeds[-1] >= 2.5 - 1e-6:
            reached = w.time_s
    assert reached == pytest.approx(2.5 / 3.0, abs=DT)
    assert max(speeds) <= 2.5 + 1e-6
    assert max(np.diff(speeds)) <= 3.0 * DT + 1e-6


def test_robot_brakes_at_brake_limit_and_limits_omega():
    w = world()
    w.place_robot(-5.0, 0.0, 0.0)
    w.place_ball(5.0, 4.0)
    w.command(2.5, 0.0, 20.0)  # omega beyond the limit is clipped
    omegas = []
    for _ in range(90):
        w.step()
        omegas.append(w.robot_velocity()[2])
    assert max(omegas) <= 10.0 + 1e-6
    assert max(np.diff([0.0, *omegas])) <= 50.0 * DT + 1e-6
    w.command(0.0, 0.0, 0.0)
    before = math.hypot(*w.robot_velocity()[:2])
    steps = 0
    while math.hypot(*w.robot_velocity()[:2]) > 1e-6:
        w.step()
        steps += 1
    assert steps * DT == pytest.approx(before / 6.0, abs=DT)


# -- tunnelling ---------------------------------------------------------------------------------


def wall_segments(params):
    f = params.field
    g = f.goal_wall_m / 2
    post_y = f.goal_half_width_m + g
    back_x = f.half_length_m + f.goal_depth_m + g
    segs = []
    for s in (1.0, -1.0):
        segs += [
            ((s * f.half_length_m, post_y), (s * (back_x + g), post_y)),
            ((s * f.half_length_m, -post_y), (s * (back_x + g), -post_y)),
            ((s * back_x, -post_y - g), (s * back_x, post_y + g)),
        ]
    return segs


def crosses(p, q, a, b) -> bool:
    """Whether segment p-q properly intersects segment a-b."""

    def orient(u, v, w):
        return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])

    return (orient(a, b, p) * orient(a, b, q) < 0) and (orient(p, q, a) * orient(p, q, b) < 0)


def batched_scene(params, goalie: bool):
    """Scene 35 of 40 (a later space than the first) of a batch whose other scenes idle."""
    return SceneView(BatchedWorld(params, 40, goalie=goalie), 35)


def own_world(params, goalie: bool, seed: int):
    w = World(params, seed=seed)
    if goalie:
        w.place_goalie(0.0)
    return w


@pytest.mark.parametrize("kind", ["world", "batched"])
def test_no_tunnelling_through_posts_walls_or_goalie(kind):
    rng = np.random.default_rng(7)
    params = IDEAL
    f = params.field
    # A fast ball overlaps a wall for a substep or two; beyond the wall's middle it is out.
    outer_x = f.half_length_m + f.runoff_m + f.boundary_wall_m / 2
    outer_y = f.half_width_m + f.runoff_m + f.boundary_wall_m / 2
    segs = wall_segments(params)
    if kind == "batched":
        batched_by_goalie = {g: batched_scene(params, g) for g in (False, True)}
    targets = [
        (6.0, 0.61),
        (6.0, -0.61),
        (6.19, 0.3),
        (6.19, -0.2),
        (-6.19, 0.0),
        (-6.0, 0.61),
        (6.3, 2.0),
        (-6.3, -3.0),
        (1.0, 4.8),
        (-2.0, -4.8),
        (6.0, 0.0),
    ]
    for trial in range(100):
        tx, ty = targets[trial % len(targets)]
        goalie = (tx, ty) == (6.0, 0.0) or trial % 4 == 0
        if kind == "world":
            w = own_world(params, goalie, trial)
        else:
            w = batched_by_goalie[goalie]
            w.reset()
        dist = rng.uniform(0.3, 1.5)
        bearing = rng.uniform(-math.pi, math.pi)
        x = float(np.clip(tx + dist * math.cos(bearing), -5.9, 5.9))
        y = float(np.clip(ty + dist * math.sin(bearing), -4.4, 4.4))
        heading = math.atan2(ty - y, tx - x) + rng.normal(0, 0.05)
        w.place_robot(x, y, heading)
        w.place_ball_on_dribbler()
        w.command(0.0, 0.0, 0.0, kick_speed=6.5)
        prev = w.ball_position()
        for _ in range(120):
            w.step()
            w.command(0.0, 0.0, 0.0)
            bx, by = w.ball_position()
            assert abs(bx) < outer_x and abs(by) < outer_y, (trial, bx, by)
            for a, b in segs:
                assert not crosses(prev, (bx, by), a, b), (trial, prev, (bx, by), a, b)
            if goalie:  # a fast ball may overlap the goalie for a substep, never pass it
                assert math.hypot(bx - 6.0, by) > params.robot.radius_m * 0.8, (trial, bx, by)
                assert not crosses(
                    prev,
                    (bx, by),
                    (6.0 - params.robot.front_m, -0.05),
                    (6.0 - params.robot.front_m, 0.05),
                ), (trial, prev, bx, by)
            prev = (bx, by)


# -- determinism --------------------------------------------------------------------------------


def trajectory(seed: int, profile: str = "default") -> list[tuple[float, ...]]:
    w = World(make_params(profile), seed=seed)
    w.place_robot(0.0, 0.0, 0.0)
    w.place_ball(1.0, 0.5)
    out = []
    for i in range(200):
        w.command(1.5, 0.3 * math.sin(i / 10), 2.0 * math.cos(i / 7), dribble=0.5)
        w.step()
        out.append(w.state() + tuple(w.observe()))
    return out


def test_same_seed_same_trajectory_different_seed_differs():
    assert trajectory(3) == trajectory(3)
    assert trajectory(3) != trajectory(4)
    assert trajectory(3, "reality-gap") == trajectory(3, "reality-gap")


def test_command_latency_delays_by_profile_steps():
    for profile, latency in (("ideal", 0), ("default", 2), ("reality-gap", 4)):
        w = world(profile)
        w.place_robot(0.0, 0.0, 0.0)
        w.place_ball(3.0, 3.0)
        w.command(2.0, 0.0, 0.0)
        still = 0
        while w.robot_velocity()[0] == 0.0:
            w.step()
            still += 1
        assert still == latency + 1, profile


def test_bad_profile_and_bad_commands_raise():
    with pytest.raises(ValueError, match="unknown profile 'real'"):
        make_params("real")
    w = world()
    with pytest.raises(ValueError, match="finite"):
        w.command(float("nan"), 0.0, 0.0)
    with pytest.raises(ValueError, match="dribble"):
        w.command(0.0, 0.0, 0.0, dribble=1.5)
    with pytest.raises(ValueError, match="kick"):
        w.command(0.0, 0.0, 0.0, kick_speed=-1.0)


def test_reality_gap_perturbs_kicks_and_ball():
    speeds, directions = [], []
    for seed in range(30):
        w = world("reality-gap", seed)
        w.place_robot(0.0, 0.0, 0.0)
        w.place_ball_on_dribbler()
        for _ in range(5):  # through the 4-step latency (a command may also be lost)
            w.command(0.0, 0.0, 0.0, kick_speed=6.5)
            w.step()
            if w.kicked:
                vx, vy = w.kick_velocity
                speeds.append(math.hypot(vx, vy))
                directions.append(math.atan2(vy, vx))
                break
    assert len(speeds) >= 25
    assert 0.02 < np.std(speeds) / 6.5 < 0.09  # sigma 5 %
    assert 0.01 < np.std(directions) < 0.04  # sigma 0.02 rad
    w = world("reality-gap")
    w.place_robot(-5.0, -4.0, 0.0)
    w.place_ball(-4.0, 0.0, 2.0, 0.0)
    for _ in range(600):
        w.step()
    assert w.ball_position()[0] + 4.0 == pytest.approx(two_phase_distance(2.0) / 1.3, rel=0.05)


def _leaves(params, prefix=""):
    """Every (dotted field, value) of a SimParams, nested dataclasses flattened."""
    import dataclasses

    out = {}
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        if dataclasses.is_dataclass(value):
            out.update(_leaves(value, f"{prefix}{f.name}."))
        elif f.name != "profile":
            out[f"{prefix}{f.name}"] = value
    return out


def test_each_perturbation_changes_default_in_its_own_fields_and_all_make_the_reality_gap():
    from benchmark.sim.params import PERTURBATION_PROFILES

    default = _leaves(make_params("default"))
    changed = {}
    for profile in PERTURBATION_PROFILES:
        fields = {k for k, v in _leaves(make_params(profile)).items() if v != default[k]}
        assert fields, profile
        assert not fields & set(changed), (profile, fields & set(changed))  # one owner each
        changed.update(dict.fromkeys(fields, profile))
    gap = _leaves(make_params("reality-gap"))
    assert {k for k, v in gap.items() if v != default[k]} == set(changed)
    assert set(changed.values()) == set(PERTURBATION_PROFILES)
    assert {changed["fidelity.latency_steps"], changed["dribbler.max_accel_mps2"]} == {
        "gap-latency",
        "gap-dribbler",
    }


def test_randomised_worlds_are_reproducible_in_range_and_leave_the_reality_gap_off_centre():
    import dataclasses

    from benchmark.sim.randomisation import Randomisation, episode_rng

    dr = Randomisation()
    a, b = dr.draw(episode_rng(1, 42)), dr.draw(episode_rng(1, 42))
    assert a == b and dr.draw(episode_rng(2, 42)) != a  # the training seed matters
    default, gap = make_params("default"), make_params("reality-gap")
    drawn = [dr.draw(episode_rng(1, s)) for s in range(200)]
    checks = {  # range: (value in a draw, the reality gap's value)
        "vision_noise_factor": (
            lambda p: p.fidelity.ball_position_sigma_m / default.fidelity.ball_position_sigma_m,
            gap.fidelity.ball_position_sigma_m / default.fidelity.ball_position_sigma_m,
        ),
        "latency_steps": (lambda p: p.fidelity.latency_steps, gap.fidelity.latency_steps),
        "ball_decel_factor": (
            lambda p: p.ball.slide_decel_mps2 / default.ball.slide_decel_mps2,
            gap.ball.slide_decel_mps2 / default.ball.slide_decel_mps2,
        ),
        "robot_accel_factor": (
            lambda p: p.robot.max_accel_mps2 / default.robot.max_accel_mps2,
            gap.robot.max_accel_mps2 / default.robot.max_accel_mps2,
        ),
        "dribbler_mps2": (lambda p: p.dribbler.max_accel_mps2, gap.dribbler.max_accel_mps2),
        "kick_speed_sigma": (lambda p: p.kicker.speed_rel_sigma, gap.kicker.speed_rel_sigma),
        "kick_direction_sigma_rad": (
            lambda p: p.kicker.direction_sigma_rad,
            gap.kicker.direction_sigma_rad,
        ),
        "command_loss": (lambda p: p.fidelity.command_loss_prob, gap.fidelity.command_loss_prob),
    }
    assert set(checks) | {"robot_mass_factor", "ball_mass_factor"} == {
        f.name for f in dataclasses.fields(dr)
    }
    for name, (value, gap_value) in checks.items():
        low, high = getattr(dr, name)
        values = [value(p) for p in drawn]
        assert low - 1e-9 <= min(values) and max(values) <= high + 1e-9, name
        assert low <= gap_value <= high, name  # the gap is among the worlds trained on ...
        centre, half = (low + high) / 2, (high - low) / 2
        assert abs(gap_value - centre) > 0.1 * half, name  # ... but not their centre


def test_a_randomised_env_draws_per_episode_and_an_unrandomised_one_never_does():
    from benchmark.sim.randomisation import Randomisation
    from benchmark.skills import TurnAndShootEnv

    plain, robust, again = TurnAndShootEnv(), TurnAndShootEnv(), TurnAndShootEnv()
    robust.randomise(Randomisation(), training_seed=3)
    again.randomise(Randomisation(), training_seed=3)
    robust.reset(seed=11)
    again.reset(seed=11)
    plain.reset(seed=11)
    assert robust.sim_params == again.sim_params != plain.sim_params
    assert plain.sim_params == make_params("default")
    first = robust.sim_params
    robust.reset(seed=12)
    assert robust.sim_params != first


def test_the_firmware_rule_over_arrays_is_the_scalar_rule_element_for_element():
    """BatchedWorld applies ``firmware_targets`` to every scene at once, World
    ``firmware_target`` to its one: the same numbers, including the clamp to the top speed and
    braking tests too close to call (a command as fast as the robot is already moving)."""
    from benchmark.sim import rules

    rng = np.random.default_rng(7)
    n = 4000
    robot = make_params("default").robot
    command = np.column_stack(
        [rng.uniform(-4, 4, n), rng.uniform(-4, 4, n), rng.uniform(-12, 12, n), np.zeros((n, 2))]
    )
    state = rng.uniform(-3, 3, (n, 10))
    # a quarter whose commanded speed equals the robot's speed now (the braking test's edge)
    edge = np.arange(0, n, 4)
    state[edge, 5] = 0.0
    c, s = np.cos(state[edge, 2]), np.sin(state[edge, 2])
    state[edge, 3] = c * command[edge, 0] - s * command[edge, 1]
    state[edge, 4] = s * command[edge, 0] + c * command[edge, 1]
    arrays = rules.firmware_targets(robot, DT, command, state)
    for i in range(n):
        x = state[i].tolist()
        moving2 = x[3] * x[3] + x[4] * x[4]
        one = rules.firmware_target(robot, DT, tuple(command[i, :3].tolist()), x[2], x[5], moving2)
        assert one == tuple(a[i].item() for a in arrays), i


def test_the_dribbler_contact_rule_over_arrays_is_the_scalar_rule():
    from benchmark.sim import rules

    p = make_params("default")
    rng = np.random.default_rng(3)
    state = np.zeros((3000, 10))
    state[:, :3] = rng.uniform(-0.05, 0.05, (3000, 3)) * [1, 1, 60]
    reach = p.robot.front_m + p.ball.radius_m
    state[:, 6] = state[:, 0] + rng.uniform(reach - 0.02, reach + 0.02, 3000)
    state[:, 7] = state[:, 1] + rng.uniform(-0.06, 0.06, 3000)
    arrays = rules.balls_on_dribbler(p, state)
    scalar = [rules.ball_on_dribbler(p, *s[[0, 1, 2, 6, 7]].tolist()) for s in state]
    assert arrays.tolist() == scalar
    assert 100 < sum(scalar) < 2900  # both outcomes are exercised

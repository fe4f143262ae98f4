"""The three skill environments: spaces, rewards on hand-computed states, success rules, errors."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import benchmark  # noqa: F401  (registers the environments)
from benchmark.skills import SKILLS, GoToBallEnv, ShootGoalieEnv, TurnAndShootEnv
from benchmark.skills.demonstrations import (
    generate_demonstrations,
    load_demonstrations,
    save_demonstrations,
)

IDS = {"SSL/GoToBall-v0": (14, 3), "SSL/TurnAndShoot-v0": (10, 3), "SSL/ShootGoalie-v0": (16, 2)}


@pytest.mark.parametrize("env_id", IDS)
def test_env_checker_and_spaces(env_id):
    env = gym.make(env_id, profile="default")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the bounded spaces leave check_env nothing to warn of
        check_env(env.unwrapped, skip_render_check=False)
    obs_dim, act_dim = IDS[env_id]
    assert env.observation_space.shape == (obs_dim,)
    assert env.action_space.shape == (act_dim,)
    assert env.action_space.dtype == np.float32 and env.observation_space.dtype == np.float32
    assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()
    obs, info = env.reset(seed=1)
    assert obs.shape == (obs_dim,) and info["time_s"] == 0.0 and info["success"] is False


def test_go_to_ball_reward_on_known_state():
    env = GoToBallEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(0.0, 0.0, 0.0)
    env.world.place_ball(1.0, 1.0)  # d = sqrt(2) m, theta = pi/4
    _, reward, terminated, truncated, info = env.step(np.zeros(3, np.float32))
    expected = 5 / math.sqrt(2 * math.pi) * math.exp(-(2.0 + (math.pi / 4) ** 2) / 2) - 2
    assert reward == pytest.approx(expected, abs=1e-9)
    assert not terminated and not truncated and not info["success"]


def test_go_to_ball_contact_gives_100_and_terminates():
    env = GoToBallEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(0.0, 0.0, 0.0)
    env.world.place_ball(0.073 + 0.0215 + 0.002, 0.0)
    _, reward, terminated, _, info = env.step(np.zeros(3, np.float32))
    d = 0.073 + 0.0215 + 0.002
    assert reward == pytest.approx(100 + 5 / math.sqrt(2 * math.pi) * math.exp(-d * d / 2) - 2)
    assert terminated and info["success"] and info["end_reason"] == "success"


def test_go_to_ball_observation_is_in_robot_frame():
    env = GoToBallEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(1.0, 2.0, math.pi / 2)
    env.world.place_ball(1.0, 3.0)
    obs = env._observe()
    np.testing.assert_allclose(obs[:2], [1.0, 0.0], atol=1e-6)  # straight ahead
    assert obs[5] == pytest.approx(1.0)
    np.testing.assert_allclose(obs[6:8], [2.5, 0.0], atol=1e-6)  # top line, 2.5 m ahead
    np.testing.assert_allclose(obs[10:12], [0.0, 7.0], atol=1e-6)  # left line, 7 m to the left


def test_straight_full_kick_at_goal_centre_reward_and_success():
    env = TurnAndShootEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(3.0, 0.0, 0.0)
    env.world.place_ball_on_dribbler()
    _, reward, terminated, truncated, info = env.step(np.array([0.0, -1.0, 1.0], np.float32))
    alpha = 2 * math.atan(0.6 / 3.0)
    beta = alpha / 2
    assert reward == pytest.approx(math.exp((alpha - beta - 0.05) * 6.5 / 5) - 1, abs=1e-6)
    assert terminated and not truncated
    assert info["success"] and info["end_reason"] == "success"
    assert info["crossing_y"] == pytest.approx(0.0, abs=1e-6)
    # The flight counts: 3 m at about 6.4 m/s is about half a second.
    assert 0.4 < info["time_s"] < 0.7


def test_kick_away_from_goal_is_penalised():
    env = TurnAndShootEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(3.0, 0.0, math.pi)
    env.world.place_ball_on_dribbler()
    _, reward, terminated, _, info = env.step(np.array([0.0, -1.0, 1.0], np.float32))
    assert terminated and not info["success"] and reward < -0.9


def test_losing_the_ball_before_a_kick():
    env = TurnAndShootEnv(profile="ideal")
    env.reset(seed=0)
    ended = None
    for _ in range(60):  # full-speed turn with the dribbler off
        _, reward, terminated, _, info = env.step(np.array([1.0, -1.0, -1.0], np.float32))
        if terminated:
            ended = (reward, info["end_reason"], info["success"])
            break
    assert ended == (-0.5, "ball_lost", False)


@pytest.mark.parametrize(
    ("offset", "success"), [(0.30, True), (-0.30, True), (0.15, False), (-0.15, False)]
)
def test_shoot_goalie_clearance_rule(offset, success):
    env = ShootGoalieEnv(profile="ideal")
    env.reset(seed=0)
    assert env.clears_goalie(offset) is success
    env.world.place_robot(4.0, offset, 0.0)
    env.world.place_ball_on_dribbler()
    _, reward, terminated, _, info = env.step(np.array([0.0, 1.0], np.float32))
    assert terminated
    assert info["crossing_y"] == pytest.approx(offset, abs=1e-6)
    assert info["success"] is success and reward == (1.0 if success else -1.0)
    assert info["end_reason"] == ("success" if success else "too_close_to_goalie")


def test_shoot_goalie_blocked_shot_fails():
    env = ShootGoalieEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(4.0, 0.0, 0.0)
    env.world.place_ball_on_dribbler()
    _, reward, terminated, _, info = env.step(np.array([0.0, 1.0], np.float32))
    assert terminated and reward == -1.0 and info["end_reason"] == "blocked"


def test_shoot_goalie_starts_facing_goalie():
    env = ShootGoalieEnv(profile="ideal")
    obs, _ = env.reset(seed=5)
    np.testing.assert_allclose(obs[10:12], [0.0, 1.0], atol=1e-6)  # f(theta_c) = (sin 0, cos 0)
    assert obs[12] > 0 > obs[14]  # left edge to the left, right edge to the right


def test_time_limit_is_a_truncation():
    env = GoToBallEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(-5.0, -4.0, 0.0)
    env.world.place_ball(5.0, 4.0)
    steps = 0
    while True:
        steps += 1
        _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 600
    assert info["end_reason"] == "timeout" and info["time_s"] == pytest.approx(10.0)


def test_same_seed_same_episode():
    def episode(seed):
        env = TurnAndShootEnv(profile="default")
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for i in range(40):
            obs, r, te, tr, _ = env.step(np.array([0.3 * math.sin(i), 0.5, -1.0], np.float32))
            out.append(np.append(obs, r))
        return np.concatenate(out)

    np.testing.assert_array_equal(episode(11), episode(11))
    assert not np.array_equal(episode(11), episode(12))


def test_demonstrations_chain_and_end_as_the_paper_says(tmp_path):
    gtb = generate_demonstrations("go-to-ball", 1500)
    tas = generate_demonstrations("turn-and-shoot", 300)
    for demos, obs_dim in ((gtb, 14), (tas, 10)):
        assert len(demos) == len(demos.obs) == len(demos.next_obs) == len(demos.action)
        assert demos.obs.shape[1] == obs_dim
        ends = demos.terminated | demos.truncated
        # Within an episode each transition starts where the previous one ended.
        inside = ~ends[:-1]
        np.testing.assert_array_equal(demos.next_obs[:-1][inside], demos.obs[1:][inside])
        assert demos.episodes == int(ends.sum())
        assert demos.cut == (not ends[-1])
        # Every complete demonstration succeeds: the ball straight ahead, the goal centre.
        assert demos.successes == demos.episodes > 0
    assert (gtb.action == [1.0, 0.0, 0.0]).all() and (tas.action == [0.0, -1.0, 1.0]).all()
    assert tas.terminated.all() and tas.episodes == 300  # one kick is one episode
    path = tmp_path / "gtb.npz"
    save_demonstrations(gtb, path)
    again = load_demonstrations(path)
    for field in ("obs", "action", "reward", "next_obs", "terminated", "truncated"):
        np.testing.assert_array_equal(getattr(again, field), getattr(gtb, field))
    assert (again.episodes, again.successes, again.cut) == (gtb.episodes, gtb.successes, gtb.cut)
    with pytest.raises(ValueError, match="no demonstrations"):
        generate_demonstrations("shoot-goalie")


@pytest.mark.parametrize("env_id", IDS)
def test_stepping_after_the_end_raises(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    while True:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert info["is_success"] == info["success"]
    with pytest.raises(gym.error.ResetNeeded):
        env.step(env.action_space.sample())
    env.reset(seed=1)
    env.step(env.action_space.sample())


def test_a_shot_still_rolling_at_the_time_limit_is_a_truncation():
    env = TurnAndShootEnv(profile="ideal")
    env.reset(seed=0)
    env.world.place_robot(-5.5, 0.0, 0.0)  # 11.5 m from the goal: a soft kick cannot get there
    env.world.place_ball_on_dribbler()
    hold = np.array([0.0, 1.0, -1.0], np.float32)
    while env.world.time_s < 9.5:
        env.step(hold)
    _, _, terminated, truncated, info = env.step(np.array([0.0, 1.0, 0.6], np.float32))
    assert truncated and not terminated
    assert info["end_reason"] == "timeout" and not info["success"] and not info["is_success"]


def test_make_vec_vector_entry_point_is_ssl_vector_env():
    from benchmark.skills.vector import SSLVectorEnv

    made = gym.make_vec("SSL/ShootGoalie-v0", 3, vectorization_mode="vector_entry_point")
    assert isinstance(made, SSLVectorEnv)
    direct = SSLVectorEnv("shoot-goalie", 3)
    a, _ = made.reset(seed=7)
    b, _ = direct.reset(seed=7)
    np.testing.assert_array_equal(a, b)
    actions = np.tile(np.array([0.5, 1.0], np.float32), (3, 1))
    for _ in range(3):
        np.testing.assert_array_equal(made.step(actions)[0], direct.step(actions)[0])


def test_a_spawned_process_makes_the_module_qualified_id():
    """Gymnasium 1.x has no plugin discovery: ``benchmark:<id>`` imports the package first."""
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(1) as pool:
        shape = pool.apply(_make_in_child, ("benchmark:SSL/GoToBall-v0",))
    assert shape == (14,)


def _make_in_child(env_id):
    import gymnasium

    env = gymnasium.make(env_id)
    return env.reset(seed=0)[0].shape


@pytest.mark.parametrize("env_id", IDS)
def test_bad_actions_raise(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    dim = IDS[env_id][1]
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(dim + 1, np.float32))
    bad = np.zeros(dim, np.float32)
    bad[0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        env.step(bad)


def test_unknown_profile_raises():
    with pytest.raises(ValueError, match="unknown profile"):
        gym.make("SSL/GoToBall-v0", profile="realistic")


def test_render_shows_field_robot_and_ball():
    env = ShootGoalieEnv(profile="ideal", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    colours = {tuple(c) for c in frame.reshape(-1, 3)[::7]}
    for colour in ((34, 139, 34), (30, 80, 230), (240, 210, 20)):  # field, robot, goalie
        assert colour in colours
    assert (frame == (255, 140, 0)).all(axis=2).any()  # the ball


@pytest.mark.parametrize("env_id", IDS)
def test_episode_does_not_depend_on_the_previous_one(env_id):
    """Reset with a seed gives the same episode whatever the environment did before."""

    def play(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for i in range(30):
            a = np.zeros(env.action_space.shape, np.float32)
            a[0] = 0.4 * math.sin(i)
            if env_id != "SSL/GoToBall-v0" and i == 20:
                a[-1] = 1.0
            obs, _, terminated, truncated, _ = env.step(a)
            out.append(obs)
            if terminated or truncated:
                break
        return np.stack(out)

    fresh = gym.make(env_id).unwrapped
    used = gym.make(env_id).unwrapped
    play(used, 99)
    play(used, 98)
    np.testing.assert_array_equal(play(fresh, 5), play(used, 5))


def test_lost_kick_command_gives_the_decision_back():
    env = TurnAndShootEnv(profile="reality-gap")
    for seed in range(200):
        env.reset(seed=seed)
        env.world.place_robot(3.0, 0.0, 0.0)
        env.world.place_ball_on_dribbler()
        loss = env.world.params.fidelity.command_loss_prob
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 1.0, 1.0], np.float32))
        if not terminated:  # the kick was lost: nothing ended, the ball is still held
            assert loss > 0 and reward == 0.0 and not truncated
            assert env.world.ball_on_dribbler() and "end_reason" not in info
            _, reward, terminated, _, info = env.step(np.array([0.0, 1.0, 1.0], np.float32))
            assert terminated and info["end_reason"] != "ball_lost"
            return
    pytest.fail("no lost kick command in 200 reality-gap episodes (3 % loss expected)")


@pytest.mark.parametrize("profile", ["default", "reality-gap"])
@pytest.mark.parametrize("env_id", [*IDS, "SSL/ShootMovingGoalie-v0"])
def test_observations_stay_inside_their_declared_bounds(env_id, profile):
    """Random actions (kicks now and then) on the noisier profiles too: every observation lies
    inside the observation space's bounds, the docstrings' Min and Max."""
    env = gym.make(env_id, profile=profile).unwrapped
    rng = np.random.default_rng(0)
    for seed in range(12):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            assert env.observation_space.contains(obs), (seed, obs)
            a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            if env_id != "SSL/GoToBall-v0":
                a[-1] = 1.0 if rng.random() < 0.03 else -1.0
            obs, _, terminated, truncated, _ = env.step(a)
            done = terminated or truncated
        assert env.observation_space.contains(obs)


def test_each_observation_is_declared_once_and_the_env_follows_it():
    from benchmark.skills import observations as obs

    declared = {
        "go-to-ball": obs.GO_TO_BALL_FIELDS,
        "turn-and-shoot": obs.TURN_AND_SHOOT_FIELDS,
        "shoot-goalie": obs.SHOOT_GOALIE_FIELDS,
        "attack": obs.ATTACK_FIELDS,
    }
    for skill, fields in declared.items():
        spec = SKILLS[skill]
        space = spec.env().observation_space
        np.testing.assert_array_equal(space.low, [f.low for f in fields])
        np.testing.assert_array_equal(space.high, [f.high for f in fields])
        assert tuple(spec.obs_scales) == tuple(f.scale for f in fields)
        assert obs.observation_table(fields) in "\n".join(
            line.strip() for line in spec.env.__doc__.splitlines()
        )
    # the composed observations name what they extend: the same fields, by name
    names = lambda fields: [f.name for f in fields]
    assert names(obs.SHOOT_GOALIE_FIELDS)[:10] == names(obs.TURN_AND_SHOOT_FIELDS)
    assert set(names(obs.ATTACK_FIELDS)) == set(names(obs.GO_TO_BALL_FIELDS)) | set(
        names(obs.SHOOT_GOALIE_FIELDS)
    )
    for skill, view in obs.ATTACK_VIEWS.items():
        assert [obs.AttackObs(i).name for i in view] == names(declared[skill])

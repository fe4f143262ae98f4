"""The batched world against the reference ``World``: what is bit-identical, and where (and
only where) a shared space makes a scene depend on the others (benchmark.sim.batched)."""

import math

import numpy as np
import pytest
from conftest import OneAtATime

from benchmark.sim import World, make_params
from benchmark.sim.batched import SCENES_PER_SPACE, BatchedWorld

N = 2 * SCENES_PER_SPACE + 3  # three spaces, the last partly filled


def starts(n: int, seed: int, ball_on_dribbler: bool):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        x, y, h = rng.uniform(-4.0, 2.0), rng.uniform(-3.0, 3.0), rng.uniform(-math.pi, math.pi)
        ball = None if ball_on_dribbler else (x + rng.uniform(0.3, 1.5), y + rng.uniform(-1, 1))
        out.append((x, y, h, ball))
    return out


def run_pair(profile: str, commands: np.ndarray, ball_on_dribbler: bool, seed: int = 0):
    """The same starts and commands in a BatchedWorld and in one World per scene; the states
    and vision frames of every step, (batched, worlds)."""
    params = make_params(profile)
    n = commands.shape[1]
    batch = BatchedWorld(params, n)
    worlds = []
    for i, (x, y, h, ball) in enumerate(starts(n, seed, ball_on_dribbler)):
        w = World(params, seed=1000 + i)
        batch.rngs[i] = np.random.default_rng(1000 + i)
        w.place_robot(x, y, h)
        batch.place_robot(i, x, y, h)
        if ball is None:
            w.place_ball_on_dribbler()
            batch.place_ball_on_dribbler(i)
        else:
            w.place_ball(*ball)
            batch.place_ball(i, *ball)
        worlds.append(w)
    got, want = [], []
    for step in commands:
        batch.command(step)
        batch.step()
        for w, c in zip(worlds, step, strict=True):
            w.command(*c)
            w.step()
        got.append(np.hstack([batch.state, batch.observe(np.arange(n))]))
        want.append(np.array([w.state() + tuple(w.observe()) for w in worlds]))
    return np.array(got), np.array(want)


def driving(n_steps: int, n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = np.zeros((n_steps, n, 5))
    c[..., 0] = rng.uniform(-3.0, 3.0, (n_steps, n))
    c[..., 1] = rng.uniform(-3.0, 3.0, (n_steps, n))
    c[..., 2] = rng.uniform(-12.0, 12.0, (n_steps, n))
    c[..., 3] = rng.uniform(0.0, 1.0, (n_steps, n))
    return c


@pytest.mark.parametrize("profile", ["ideal", "default", "reality-gap"])
def test_driving_scenes_are_bit_identical_to_their_own_worlds(profile):
    got, want = run_pair(profile, driving(300, N), ball_on_dribbler=False)
    np.testing.assert_array_equal(got, want)


def test_kicks_away_from_the_goals_are_bit_identical():
    # Robots holding the ball turn and kick at random moments; no shot reaches a goal zone in
    # 120 steps from these starts (x <= 2 m; a 1.5 m/s kick rolls 1.7 m), and the reality gap adds
    # kick noise and lost commands, each drawn from the scene's own generator.
    rng = np.random.default_rng(3)
    c = np.zeros((120, N, 5))
    c[..., 2] = rng.uniform(-3.0, 3.0, (120, N))
    c[..., 3] = 1.0
    c[..., 4] = np.where(rng.random((120, N)) < 0.03, 1.5, 0.0)
    got, want = run_pair("reality-gap", c, ball_on_dribbler=True)
    np.testing.assert_array_equal(got, want)
    assert np.abs(got[:, :, 8:10]).max() > 1.0  # balls were kicked


def shoot_at_goal(batch: BatchedWorld, scene: int) -> None:
    batch.place_robot(scene, 4.5, 0.0, 0.0)
    batch.place_ball_on_dribbler(scene)
    batch.command(np.array([[0.0, 0.0, 0.0, 0.0, 6.5]]), np.array([scene]))


def test_a_fast_ball_near_a_goal_moves_its_scene_out_and_changes_no_other_scene():
    # The shot needs finer substeps near the goal (goal_zone_*): its scene moves into a space
    # of its own, so its space-mates keep their numbers and the shot is its own World's.
    params = make_params("default")

    def play(shooter: int | None) -> tuple[np.ndarray, BatchedWorld]:
        batch = BatchedWorld(params, N)
        for i in range(N):
            batch.rngs[i] = np.random.default_rng(i)
            batch.place_robot(i, -2.0 + 0.05 * i, 1.0, 0.3)
            batch.place_ball(i, -1.0, 1.5)
        if shooter is not None:
            shoot_at_goal(batch, shooter)
        states = []
        for _ in range(60):
            others = np.zeros((N, 5))
            others[:, 0] = 1.0
            others[:, 2] = 1.0
            scenes = np.array([i for i in range(N) if i != shooter])
            batch.command(others[scenes], scenes)
            batch.step()
            states.append(batch.state.copy())
        return np.array(states), batch

    (quiet, _), (shot, batch) = play(None), play(0)
    moved = np.abs(shot - quiet).max(axis=(0, 2)) > 0
    assert moved[0] and not moved[1:].any()
    world = World(params, seed=0)
    world.place_robot(4.5, 0.0, 0.0)
    world.place_ball_on_dribbler()
    world.command(0.0, 0.0, 0.0, 0.0, 6.5)
    alone = []
    for _ in range(60):
        world.step()
        alone.append(world.state())
    np.testing.assert_array_equal(shot[:, 0], np.array(alone))
    assert world.goal_crossing_y is not None
    assert batch.goal_crossing_y[0] == world.goal_crossing_y


@pytest.mark.parametrize("dribble", [0.0, 1.0])
def test_a_scene_moved_out_while_pushing_its_ball_is_its_own_worlds(dribble):
    # The robot drives its ball into the goal zone at 2.5 m/s, touching it (held or pushed):
    # the move takes the contact's cached impulse along, so nothing changes.
    params = make_params("default")
    batch = BatchedWorld(params, 3)
    world = World(params, seed=0)
    for i in range(3):
        batch.place_robot(i, 4.2, 0.1 * i, 0.0)
        batch.place_ball_on_dribbler(i)
    world.place_robot(4.2, 0.0, 0.0)
    world.place_ball_on_dribbler()
    got, want, moved = [], [], False
    for _ in range(90):
        batch.command(np.tile([2.5, 0.0, 0.0, dribble, 0.0], (3, 1)))
        batch.step()
        world.command(2.5, 0.0, 0.0, dribble)
        world.step()
        moved |= batch._space_of[0] != batch._home[0]
        got.append(batch.state[0].copy())
        want.append(world.state())
    assert moved
    np.testing.assert_array_equal(np.array(got), np.array(want))


def test_a_paused_scene_goes_on_as_its_world_would():
    # One scene per space: scene 1 sits out 20 steps while the others move; it keeps its state,
    # clock, commands in flight (reality-gap: 4 steps of latency, lost commands) and random
    # draws, and then plays on as its own World, which never paused.
    params = make_params("reality-gap")
    batch = BatchedWorld(params, 3, scenes_per_space=1)
    world = World(params, seed=11)
    batch.rngs[1] = np.random.default_rng(11)
    for i in range(3):
        batch.place_robot(i, -1.0, 0.5 * i, 0.2)
        batch.place_ball(i, -0.4, 0.5 * i + 0.1)
    world.place_robot(-1.0, 0.5, 0.2)
    world.place_ball(-0.4, 0.6)
    commands = driving(80, 3)
    paused = np.zeros(80, dtype=bool)
    paused[30:50] = True
    got, want = [], []
    for step, c in enumerate(commands):
        active = np.array([True, not paused[step], True])
        before = batch.state[1].copy(), int(batch.steps[1])
        batch.command(c[active], active.nonzero()[0])
        batch.step(active)
        if paused[step]:
            assert np.array_equal(batch.state[1], before[0]) and batch.steps[1] == before[1]
            continue
        world.command(*c[1])
        world.step()
        got.append(np.concatenate([batch.state[1], batch.observe(np.array([1]))[0]]))
        want.append(np.array(world.state() + tuple(world.observe())))
    np.testing.assert_array_equal(np.array(got), np.array(want))


def test_resetting_a_scene_forgets_its_last_episode():
    params = make_params("default")
    batch = BatchedWorld(params, 2)
    fresh = BatchedWorld(params, 2)
    for b in (batch, fresh):
        b.rngs = [np.random.default_rng(5), np.random.default_rng(6)]
    # Scene 0 of ``batch`` plays an episode of pushing the ball against a wall first.
    batch.place_robot(0, 5.5, 4.0, 0.5)
    batch.place_ball(0, 5.65, 4.1)
    for _ in range(90):
        batch.command(np.array([[2.0, 0.0, 0.0, 1.0, 0.0]]), np.array([0]))
        batch.step()
    batch.reset_scene(0)
    batch.rngs[0] = np.random.default_rng(5)
    trajectories = []
    for b in (batch, fresh):
        b.place_robot(0, 0.0, 0.0, 0.0)
        b.place_ball(0, 0.5, 0.02)
        rows = []
        for _ in range(60):
            b.command(np.array([[1.0, 0.0, 0.5, 0.8, 0.0]]), np.array([0]))
            b.step()
            rows.append(b.state[0].copy())
        trajectories.append(np.array(rows))
    np.testing.assert_array_equal(trajectories[0], trajectories[1])


def test_bad_batched_input():
    with pytest.raises(ValueError, match="n_scenes"):
        BatchedWorld(make_params("default"), 0)
    batch = BatchedWorld(make_params("default"), 2)
    with pytest.raises(ValueError, match="finite"):
        batch.command(np.array([[math.nan, 0, 0, 0, 0]] * 2))
    with pytest.raises(ValueError, match="dribble"):
        batch.command(np.array([[0, 0, 0, 1.5, 0]] * 2))
    with pytest.raises(ValueError, match="kick"):
        batch.command(np.array([[0, 0, 0, 0, -1.0]] * 2))


@pytest.mark.slow
def test_the_hand_coded_go_to_ball_plays_the_same_500_episodes_on_both_worlds():
    # The protocol's 500 evaluation episodes come out the same, record for record.
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record
    from benchmark.core.seeds import eval_seeds
    from benchmark.skills.rollout import run_episodes

    controller = make_controller("handcoded", "go-to-ball")
    episodes = list(enumerate(eval_seeds(500)))
    ref = run_episodes("go-to-ball", "default", controller, episodes)
    got = run_episodes("go-to-ball", "default", controller, episodes, world="batched")
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    assert sum(r["success"] for r in got) >= 490


def test_a_learned_go_to_ball_batch_is_the_references_bit_for_bit():
    # A space a scene (the harness's layout) never moves a scene, so each is its World. Where
    # shared spaces part from the reference is a property of one chaotic trajectory, not of
    # the code, and is not pinned here (the pushing test above holds the mechanism).
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record
    from benchmark.core.seeds import eval_seeds
    from benchmark.skills import rollout

    controller = make_controller("ddpg", "go-to-ball", training_seed=3)
    episodes = list(enumerate(eval_seeds(32)))
    ref = rollout.run_episodes("go-to-ball", "default", controller, episodes)
    got = rollout.run_episodes("go-to-ball", "default", controller, episodes, world="batched")
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))


class Wobbly:
    """A memoryless controller that turns, grabs, releases and kicks in every way a learned
    policy might (sin of a fixed random linear map; kicks rare), computed element by element
    so that its actions do not depend on the batch they are asked in (a matrix product's
    rounding does: BLAS blocks by batch size)."""

    batchable = True

    def __init__(self, n_obs: int, n_act: int, kick: int, seed: int):
        self.w = 3.0 * np.random.default_rng(seed).normal(size=(n_obs, n_act))
        self.kick = kick

    def act(self, obs: np.ndarray) -> np.ndarray:
        o = obs.astype(np.float64)
        z = np.zeros((len(o), self.w.shape[1]))
        for k in range(self.w.shape[0]):
            z = z + o[:, k : k + 1] * self.w[k]
        a = np.sin(z)
        a[:, self.kick] -= 0.97
        return a


SHOOTING = {"turn-and-shoot": (10, 3, 2), "shoot-goalie": (16, 2, 1)}


def both_worlds(skill: str, profile: str, controller, n: int):
    from benchmark.core.seeds import eval_seeds
    from benchmark.skills.rollout import run_episodes

    episodes = list(enumerate(eval_seeds(n)))
    ref = run_episodes(skill, profile, controller, episodes)
    got = run_episodes(skill, profile, controller, episodes, world="batched")
    return ref, got


@pytest.mark.parametrize("profile", ["ideal", "reality-gap"])
@pytest.mark.parametrize("skill", sorted(SHOOTING))
@pytest.mark.spot_check(
    key=lambda item: 0 if item.callspec.id == "turn-and-shoot-reality-gap" else None
)
def test_shooting_episodes_on_the_batched_world_are_their_environments_episodes(skill, profile):
    # Turns, lost balls, kicks through the latency, lost kick commands (reality-gap) and shots
    # to their end, in shared spaces with resets all around: record for record the same.
    # (It caught the joint order a removal in a shared space shuffled: _order_joints.)
    from benchmark.bench.world import same_record

    ref, got = both_worlds(skill, profile, Wobbly(*SHOOTING[skill], seed=1), 150)
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    reasons = {r["end_reason"] for r in ref}
    assert {"ball_stopped", "ball_lost" if profile == "reality-gap" else "timeout"} <= reasons


@pytest.mark.parametrize("per_space", [1, SCENES_PER_SPACE, 31])
@pytest.mark.parametrize("skill", sorted(SHOOTING))
@pytest.mark.spot_check(key=lambda item: 0)
def test_hand_coded_shots_are_the_references_record_for_record(skill, per_space, monkeypatch):
    # Its shots reach the goal fast and need the finer substeps: in a shared space each
    # shooting scene moves into a space of its own then, so no space-mate's numbers change, at
    # any layout.
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record
    from benchmark.skills import rollout

    monkeypatch.setattr(rollout, "BATCHED_SCENES_PER_SPACE", per_space)
    controller = make_controller("handcoded", skill)
    ref, got = both_worlds(skill, "reality-gap", controller, 200)
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    assert sum(r["success"] for r in got) >= 150


def test_a_kept_batched_world_plays_the_next_call_as_a_new_world_would():
    # run_episodes keeps its BatchedWorld for the next call of the same size: scenes that
    # ended in spaces of their own, joints re-ordered and all, must not reach the next call.
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record
    from benchmark.core.seeds import eval_seeds
    from benchmark.skills import rollout

    controller = make_controller("handcoded", "shoot-goalie")  # its shots move out
    episodes = list(enumerate(eval_seeds(60)))

    def play(part, worlds):
        return rollout.run_episodes(
            "shoot-goalie",
            "reality-gap",
            controller,
            part,
            batch=16,
            world="batched",
            worlds=worlds,
        )

    worlds = rollout.Worlds()
    play(episodes[:30], worlds)
    kept = play(episodes[30:], worlds)
    assert len(worlds._batched) == 1
    fresh = play(episodes[30:], rollout.Worlds())
    assert all(same_record(a, b) for a, b in zip(kept, fresh, strict=True))
    assert 0 < sum(r["success"] for r in kept) < len(kept)


def c_joint_order(space) -> list:
    """The joints of a space in Chipmunk's own array order (the order it solves them in)."""
    from pymunk._chipmunk import ffi, lib

    found: list = []
    lib.cpSpaceEachConstraint(
        space._space, lib.ext_cpSpaceConstraintIteratorFunc, ffi.new_handle(found)
    )
    return found


def test_the_joint_order_mirror_is_chipmunks_and_each_dribbler_comes_after_its_scenes_joints():
    rng = np.random.default_rng(5)
    batch = BatchedWorld(make_params("default"), N)
    for _ in range(200):
        c = np.zeros((N, 5))
        c[:, 2] = rng.uniform(-6.0, 6.0, N)
        c[:, 3] = rng.random(N) < 0.7  # grab and release
        c[:, 4] = np.where(rng.random(N) < 0.05, 6.5, 0.0)
        batch.command(c)
        batch.step()
        for i in np.flatnonzero(rng.random(N) < 0.05):
            batch.reset_scene(i)
            batch.place_robot(i, 4.8, 0.0, 0.0)  # some shots reach the goal: moves
            batch.place_ball_on_dribbler(i)
        for j, space in enumerate(batch.spaces):
            assert c_joint_order(space) == [x._constraint for x in batch._joint_order[j]]
            order = batch._joint_order[j]
            for i in np.flatnonzero((batch._space_of == j) & batch._holding):
                last = max(order.index(x) for x in batch._joints[i])
                assert order.index(batch._dribblers[i]) > last
    assert (batch._space_of != batch._home).any()  # scenes moved out


class Striker(Wobbly):
    """A wobbly policy whose rare kicks are full-strength shots."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        a = super().act(obs)
        a[:, self.kick] = np.where(a[:, self.kick] > 0.0, 1.0, a[:, self.kick])
        return a


def alone_and_in_lanes(skill: str, profile: str, controller, n: int):
    """A controller's episodes one at a time on the reference worlds, and in lanes on the
    batched world."""
    from benchmark.core.seeds import eval_seeds
    from benchmark.skills.rollout import run_episodes

    assert controller.lanes(3) is not None
    episodes = list(enumerate(eval_seeds(n)))
    alone = run_episodes(skill, profile, OneAtATime(controller), episodes)
    return alone, run_episodes(skill, profile, controller, episodes, world="batched")


@pytest.mark.parametrize(
    "profile", ["default", pytest.param("reality-gap", marks=pytest.mark.slow)]
)
def test_attack_episodes_on_the_batched_world_are_their_environments_episodes(profile):
    # The hand-coded play's drives, captures, turns and shots through the latency (and, on
    # reality-gap, lost commands) to every way a shot ends, and the random controller's
    # timeouts: in lanes on the batched world, record for record the reference's.
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record

    ref, got = alone_and_in_lanes(
        "attack", profile, make_controller("play-handcoded", "attack"), 40
    )
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    assert {"success", "too_close_to_goalie", "out_of_field"} <= {r["end_reason"] for r in ref}
    assert "stage" in got[0]  # the play's notes, from its lanes
    ref, got = alone_and_in_lanes("attack", profile, make_controller("random", "attack"), 2)
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    assert "timeout" in {r["end_reason"] for r in ref}


@pytest.mark.parametrize("skill", ["go-to-ball", "turn-and-shoot"])
def test_the_random_controllers_lanes_play_its_episodes_one_at_a_time(skill):
    from baselines.registry import make_controller
    from benchmark.bench.world import same_record

    alone, lanes = alone_and_in_lanes(skill, "default", make_controller("random", skill), 40)
    assert all(same_record(a, b) for a, b in zip(alone, lanes, strict=True))
    assert len({r["return"] for r in lanes}) == len(lanes)  # each lane its own draws


@pytest.mark.parametrize(
    "behaviour, profile",
    [("reactive", "default"), ("reactive", "reality-gap"), ("placed", "reality-gap")],
)
def test_moving_goalies_on_the_batched_world_are_their_environments_goalies(
    behaviour, profile, monkeypatch
):
    # Each scene's goalie, placed after its robot and ball, moved and watching through its
    # delay line as its environment's: the turns, kicks, blocks and near misses of a wobbly
    # policy, record for record the reference's (and the goalie where a shot crosses the line)
    from functools import partial

    from benchmark.bench.world import same_record
    from benchmark.skills import shoot_moving_goalie

    params = partial(shoot_moving_goalie.MovingGoalieParams, behaviour=behaviour)
    monkeypatch.setattr(shoot_moving_goalie, "MovingGoalieParams", params)
    ref, got = both_worlds("shoot-moving-goalie", profile, Striker(16, 2, 1, seed=3), 120)
    assert all(same_record(a, b) for a, b in zip(ref, got, strict=True))
    reasons = {r["end_reason"] for r in ref}
    assert {"blocked", "too_close_to_goalie", "success"} <= reasons


def test_a_moving_goalie_needs_one_scene_per_space():
    params = make_params("default")
    with pytest.raises(ValueError, match="one scene per space"):
        BatchedWorld(params, 4, scenes_per_space=4, moving_goalie=True)
    with pytest.raises(ValueError, match="place_goalie needs"):
        BatchedWorld(params, 2, scenes_per_space=1).place_goalie(0, 0.0)
    batch = BatchedWorld(params, 2, scenes_per_space=1, moving_goalie=True)
    with pytest.raises(ValueError, match="each scene's goalie placed"):
        batch.move_goalie(np.array([0]), np.array([0.5]))
    batch.place_goalie(0, 0.2)
    assert batch.goalie_state(0) == (params.field.half_length_m, 0.2, 0.0)
    assert all(math.isnan(v) for v in batch.goalie_state(1))
    with pytest.raises(ValueError, match="finite"):
        batch.move_goalie(np.array([0]), np.array([math.inf]))

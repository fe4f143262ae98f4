"""DDPG: networks as the paper describes them, the noise, the buffer, reproducible and
resumable training, the NumPy controller, bad input."""

import json
import shutil
import subprocess
import sys
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import SMALL_RUN, benchmark_cli, killed_and_resumed, rooted, trainer_fixture

import baselines.actor_critic.train as ddpg_train
import benchmark.training.snapshots as snapshots
from baselines.actor_critic.learner import td_target
from baselines.actor_critic.networks import Actor, Critic
from baselines.actor_critic.replay import (
    OUNoise,
    ReplayBuffer,
    demonstration_transitions,
    n_step_transitions,
)
from baselines.actor_critic.train import train
from baselines.base import RandomController
from baselines.ddpg import load_actor
from baselines.ddpg.config import DdpgConfig
from benchmark.core.errors import BadInput
from benchmark.core.seeds import EVAL_SEED_BASE, TRAIN_VALIDATION_BASE, train_validation_seeds
from benchmark.protocol.record import Record
from benchmark.skills.demonstrations import generate_demonstrations
from benchmark.skills.rollout import run_episodes
from benchmark.training.runs import CHECKPOINT, RunError, load_checkpoint

# one worker runs the module (make test: --dist loadgroup), so that its module fixture (a
# short training) is trained once, not once per worker and again after each interleaving
pytestmark = pytest.mark.xdist_group("ddpg")

SMALL = DdpgConfig(**SMALL_RUN, seed=3, validation_episodes=20, curve_episodes=10)


@trainer_fixture
def small_run(tmp_path_factory) -> Path:
    """One finished SMALL run, shared by the tests that only read it (or copy it first)."""
    run = tmp_path_factory.mktemp("ddpg") / "run"
    train(SMALL, run, show=False)
    return run


def copy_of(run: Path, where: Path) -> Path:
    shutil.copytree(run, where)
    return where


def test_networks_are_the_papers():
    actor, critic = Actor(10, 3), Critic(10, 3)
    assert [m.out_features for m in (actor.fc1, actor.fc2, actor.out)] == [300, 400, 3]
    assert critic.fc1.in_features == 10  # the action is not in the first layer ...
    # ... it joins before the second, whose two blocks make one 303-input layer
    assert (critic.fc2_obs.in_features, critic.fc2_act.in_features) == (300, 3)
    assert critic.fc2_obs.out_features == critic.fc2_act.out_features == 400
    assert critic.fc2_act.weight.abs().max() <= 1 / np.sqrt(303)
    assert critic.out.out_features == 1
    for layer in (actor.out, critic.out):
        assert layer.weight.abs().max() <= 3e-3 and layer.bias.abs().max() <= 3e-3
    assert isinstance(actor.ln1, torch.nn.LayerNorm) and isinstance(critic.ln2, torch.nn.LayerNorm)
    out = actor(torch.randn(5, 10) * 100)
    assert out.shape == (5, 3) and out.abs().max() <= 1


def test_ou_noise_has_the_stationary_variance_of_its_discretisation():
    theta, sigma, dt = 0.15, 0.3, 1.0
    noise = OUNoise(2, theta, 0.0, sigma, dt, np.random.default_rng(0))
    expected = sigma**2 * dt / (1 - (1 - theta * dt) ** 2)
    assert noise.stationary_std**2 == pytest.approx(expected)
    noise.reset()
    xs = np.array([noise() for _ in range(200_000)])
    assert xs.var(axis=0) == pytest.approx([expected, expected], rel=0.05)
    assert xs.mean() == pytest.approx(0.0, abs=0.03)


def test_demonstrations_survive_a_full_wrap_of_the_buffer():
    demos = generate_demonstrations("turn-and-shoot", 30)
    buffer = ReplayBuffer(50, 10, 3)
    buffer.add_demonstrations(*demonstration_transitions(demos, 1, 0.99))
    for i in range(20):  # the agent part (20 slots) wraps ten times
        buffer.add(
            np.full((10, 10), i),
            np.zeros((10, 3)),
            np.arange(10.0) + 10 * i,
            np.zeros((10, 10)),
            np.ones(10),
        )
    np.testing.assert_array_equal(buffer.obs[:30], demos.obs)
    np.testing.assert_array_equal(buffer.reward[:30], demos.reward.astype(np.float32))
    assert buffer.count == 50 and sorted(buffer.reward[30:]) == list(range(180, 200))


def test_demo_fraction_fixes_the_share_of_demonstrations_in_a_batch():
    buffer = ReplayBuffer(1_000, 1, 1, demo_fraction=0.25)
    buffer.add_demonstrations(
        np.zeros((10, 1)), np.zeros((10, 1)), np.ones(10), np.zeros((10, 1)), np.zeros(10)
    )
    rng = np.random.default_rng(0)
    assert buffer.sample(rng, 64)[2].sum() == 64  # no agent transitions yet: demos only
    buffer.add(
        np.zeros((900, 1)), np.zeros((900, 1)), np.zeros(900), np.zeros((900, 1)), np.zeros(900)
    )
    assert all(buffer.sample(rng, 64)[2].sum() == 16 for _ in range(20))
    buffer.demo_fraction = None  # uniform: about 1 % demonstrations
    assert sum(buffer.sample(rng, 64)[2].sum() for _ in range(100)) < 200


def test_n_step_returns_sum_discounted_rewards_and_stop_at_a_terminal():
    reward = np.array([1.0, 2.0, 3.0, 4.0])
    after = np.arange(4.0)[:, None]  # next_obs of step i is [i]
    returns, next_obs, discount = n_step_transitions(reward, after, True, 3, 0.5)
    np.testing.assert_allclose(returns, [1 + 1 + 0.75, 2 + 1.5 + 1, 3 + 2, 4])
    np.testing.assert_array_equal(next_obs[:, 0], [2, 3, 3, 3])
    np.testing.assert_allclose(discount, [0.125, 0, 0, 0])  # the last three reach the terminal
    returns, next_obs, discount = n_step_transitions(reward, after, False, 3, 0.5)
    np.testing.assert_allclose(discount, [0.125, 0.125, 0.25, 0.5])  # a truncation bootstraps
    one = n_step_transitions(reward, after, False, 1, 0.5)
    np.testing.assert_allclose(one[0], reward)
    np.testing.assert_allclose(one[2], 0.5)


def test_demonstrations_become_n_step_transitions_episode_by_episode():
    demos = generate_demonstrations("go-to-ball", 500)
    obs, action, returns, after, discount = demonstration_transitions(demos, 5, 0.99)
    ends = np.flatnonzero(demos.terminated)
    assert len(ends) >= 2 and (discount[ends] == 0).all()  # no return runs past a terminal
    np.testing.assert_allclose(returns[ends], demos.reward[ends], rtol=1e-6)
    i = ends[0] + 1  # an episode's first step sums five of its own rewards
    np.testing.assert_allclose(
        returns[i], sum(0.99**k * demos.reward[i + k] for k in range(5)), rtol=1e-5
    )
    np.testing.assert_array_equal(after[i], demos.next_obs[i + 4])
    assert discount[-1] == pytest.approx(0.99)  # the cut-off last episode bootstraps


def test_truncation_is_not_a_terminal_in_the_target(tmp_path):
    assert td_target(1.0, 0.0, 5.0) == 1.0
    assert td_target(1.0, 0.99, 5.0) == pytest.approx(1.0 + 0.99 * 5.0)
    # A go-to-ball episode standing far from the ball is truncated at 600 steps; the buffer
    # stores every transition of it as bootstrapping, the last ones over the steps left.
    config = DdpgConfig(
        skill="go-to-ball",
        total_steps=650,
        buffer_size=1_000,
        demonstrations=0,
        n_step=10,
        learning_starts=650,
        checkpoint_every=500,
        snapshot_every=650,
        validation_episodes=2,
        curve_episodes=0,
    )
    train(config, tmp_path / "run", show=False)
    state = load_checkpoint(tmp_path / "run", "ddpg", asdict(config.resolved()))
    first = state["rows"][0]
    assert first["end_reason"] == "timeout" and first["length"] == 600
    steps_left = np.minimum(10, 600 - np.arange(600))  # n = 10; fewer at the episode's end
    np.testing.assert_allclose(state["buffer"]["discount"][:600], 0.99**steps_left, rtol=1e-6)


def weights(run):
    """The final weights (the last snapshot; the shipped actor is chosen among them)."""
    actor = load_actor(run / "snapshots" / "step00000400.npz", SMALL.skill)
    return {k: v.copy() for k, v in actor.w.items()}


@pytest.mark.slow
def test_same_seed_same_weights_and_another_seed_differs(tmp_path, small_run):
    train(SMALL, tmp_path / "b", show=False)
    train(replace(SMALL, seed=4), tmp_path / "c", show=False)
    a, b, c = weights(small_run), weights(tmp_path / "b"), weights(tmp_path / "c")
    assert all((a[k] == b[k]).all() for k in a)
    assert not all((a[k] == c[k]).all() for k in a)
    assert sorted(p.name for p in (small_run / "snapshots").iterdir()) == [
        "step00000200.npz",
        "step00000400.npz",
    ]


def test_a_runs_actor_is_its_final_snapshot_and_a_final_far_below_its_best_is_unstable():
    old = {
        "episodes": 200,
        "successes": {"step1.npz": 150, "step2.npz": 120},
        "chosen": "step1.npz",
    }
    assert snapshots.actor_snapshot(old) == "step1.npz"  # before issue 51: the best shipped
    new = {**old, "final": "step2.npz", "actor": "final"}
    assert snapshots.actor_snapshot(new) == "step2.npz"
    assert snapshots.is_unstable(new)  # 0.150 below its best
    assert not snapshots.is_unstable(new, drop=0.15)  # exactly 0.15: the flag is for more
    level = {**new, "successes": {"step1.npz": 150, "step2.npz": 131}}
    assert not snapshots.is_unstable(level)


@pytest.mark.slow
def test_the_run_ships_its_final_snapshot_and_the_best_on_validation_seeds_beside_it(
    tmp_path, monkeypatch, small_run
):
    played = []

    def fake_episodes(skill, profile, controller, episodes, *_, worlds=None, **__):
        assert episodes[0][1] < EVAL_SEED_BASE  # the curve is measured after the choice
        played.append([seed for _, seed in episodes])
        wins = {200: 3, 400: 1}[len(played) * 200]  # the first snapshot is the better one
        return [{"success": i < wins} for i in range(len(episodes))]

    monkeypatch.setattr(snapshots, "run_episodes", fake_episodes)
    run = copy_of(small_run, tmp_path / "run")  # train() ends with this choice, then the curve
    config = SMALL.resolved()

    def load(path):
        return load_actor(path, config.skill)

    snapshots.choose_snapshot(
        run, config.skill, config.profile, load, config.validation_episodes, show=False
    )
    validation = json.loads((tmp_path / "run" / "validation.json").read_text())
    assert validation["successes"] == {"step00000200.npz": 3, "step00000400.npz": 1}
    assert validation["chosen"] == "step00000200.npz"  # the best
    assert validation["final"] == "step00000400.npz" and validation["actor"] == "final"
    assert snapshots.actor_snapshot(validation) == "step00000400.npz"
    snapshot = tmp_path / "run" / "snapshots"
    assert (run / "actor.npz").read_bytes() == (snapshot / "step00000400.npz").read_bytes()
    assert (run / "best.npz").read_bytes() == (snapshot / "step00000200.npz").read_bytes()
    assert not snapshots.is_unstable(validation)  # 3 then 1 of 20: 0.10 below, not more
    from baselines.registry import family
    from benchmark.protocol.shipping import ship_run

    dest = tmp_path / "results" / "policies" / "ddpg" / config.skill / "seed3"
    ship_run(family("ddpg"), run, dest, config.skill, 3, allow_short=True)
    assert (dest / "best.npz").read_bytes() == (run / "best.npz").read_bytes()
    assert set(json.loads((dest / "shipped.json").read_text())["sha256"]) >= {
        "actor.npz",
        "best.npz",
    }
    assert played[0] == played[1] == list(train_validation_seeds(SMALL.validation_episodes))
    assert min(played[0]) >= TRAIN_VALIDATION_BASE  # never an evaluation or training seed


@pytest.mark.slow
def test_kill_and_resume_ends_with_the_same_weights(tmp_path, monkeypatch, small_run):
    killed = killed_and_resumed(train, SMALL, "ddpg", tmp_path / "killed", monkeypatch)
    whole, resumed = weights(small_run), weights(killed)
    assert all((whole[k] == resumed[k]).all() for k in whole)


@pytest.mark.slow
def test_the_numpy_controller_equals_the_torch_actor(small_run):
    policy = load_actor(small_run / "actor.npz", "turn-and-shoot")
    actor = Actor(10, 3)
    actor.load_state_dict({k: torch.from_numpy(v) for k, v in policy.w.items()})
    obs = np.random.default_rng(0).normal(size=(9, 10)).astype(np.float32)
    with torch.no_grad():
        expected = actor(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(policy.act(obs), expected, atol=1e-5)
    np.testing.assert_array_equal(policy.act(obs[0]), policy.act(obs)[0])
    with pytest.raises(BadInput, match="not go-to-ball"):
        load_actor(small_run / "actor.npz", "go-to-ball")


@pytest.mark.parametrize("case", ["corrupt", "truncated", "other-config", "no-checkpoint"])
@pytest.mark.slow
def test_a_bad_checkpoint_is_an_error_and_stays_as_it_was(case, tmp_path, small_run):
    run = copy_of(small_run, tmp_path / "run")
    path = run / CHECKPOINT
    data = path.read_bytes()
    if case == "corrupt":
        path.write_bytes(b"garbage")
    elif case == "truncated":
        path.write_bytes(data[: len(data) // 3])
    elif case == "no-checkpoint":
        path.unlink()
    before = path.read_bytes() if path.exists() else None
    config = replace(SMALL, batch_size=32) if case == "other-config" else SMALL
    with pytest.raises(RunError):
        train(config, run, resume=True, show=False)
    assert (path.read_bytes() if path.exists() else None) == before


@pytest.mark.slow
def test_cli_rejects_zero_steps_and_an_unknown_skill(tmp_path):
    for argv in (
        ["train", "ddpg", "--skill", "go-to-ball", "--total-steps", "0"],
        ["train", "ddpg", "--skill", "shoot-goalie", "--demonstrations", "10"],
        ["train", "ddpg", "--skill", "dribble"],
    ):
        proc = benchmark_cli([*argv], cwd=tmp_path, env=rooted(tmp_path))
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error:")
        assert list(tmp_path.iterdir()) == []


def test_evaluation_workers_never_import_torch():
    code = (
        "import sys, baselines.registry, benchmark.protocol.harness; print('torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_table1_matches_the_paper():
    from baselines.ddpg import FAMILY
    from benchmark.reports.presentation import shown
    from benchmark.reports.report import table1

    _, title, about = shown(FAMILY).table1
    csv_text, md = table1(FAMILY.config, title, about)
    rows = {line.split(",")[0]: line.split(",") for line in csv_text.splitlines()[1:]}
    assert rows["critic_lr"][1:4] == ["0.001"] * 3 and rows["actor_lr"][1:4] == ["0.0001"] * 3
    assert rows["buffer_size"][1:4] == ["1000000", "450000", "100000"]
    assert rows["ou_sigma"][1:4] == ["0.3", "0.1", "0.1"]
    assert rows["ou_theta"][1:4] == ["0.15"] * 3 and rows["ou_mu"][1:4] == ["0.0"] * 3
    assert rows["demonstrations"][1:4] == ["10000", "10000", "0"]
    assert "| buffer_size | 1,000,000 | 450,000 | 100,000 |" in md


@pytest.mark.slow
def test_a_run_measures_its_curve_and_fig4_gathers_the_shipped_ones(tmp_path, small_run):
    from baselines.ddpg import SHIPPED_FILES
    from benchmark.reports.curves import write_curves
    from benchmark.training.runs import copy_run

    curve = (small_run / "curve.csv").read_text().splitlines()
    assert curve[0] == "step,episodes,successes,success_rate"
    assert [line.split(",")[:2] for line in curve[1:]] == [
        ["200", "10"],
        ["400", "10"],
    ]
    dest = tmp_path / "results" / "policies" / "ddpg" / "turn-and-shoot" / "seed3"
    copy_run(small_run, dest, SHIPPED_FILES)
    csv_path, png_path = write_curves(Record.load(tmp_path / "results"))
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "family,skill,training_seed,step,episodes,successes,success_rate"
    # Fig. 4 plots the validation counts (the evaluation episodes stay the evaluation's)
    validation = json.loads((small_run / "validation.json").read_text())
    n = SMALL.validation_episodes
    assert [line.split(",")[3:] for line in lines[1:]] == [
        [str(snapshots.snapshot_step(name)), str(n), str(k), f"{k / n:.4f}"]
        for name, k in sorted(validation["successes"].items())
    ]
    assert png_path.stat().st_size > 1000


def test_an_actors_answer_for_a_row_does_not_depend_on_the_rest_of_the_batch():
    from baselines.actor_critic.policy import ActorPolicy

    torch.manual_seed(0)
    actor = Actor(14, 3)
    policy = ActorPolicy("go-to-ball", {k: v.numpy() for k, v in actor.state_dict().items()})
    rng = np.random.default_rng(0)
    x = rng.normal(size=(70, 14)).astype(np.float32)
    full = policy.act(x)
    for n, start in ((1, 0), (5, 3), (17, 10), (31, 0), (33, 2), (64, 6)):
        np.testing.assert_array_equal(policy.act(x[start : start + n]), full[start : start + n])
    perm = rng.permutation(70)
    np.testing.assert_array_equal(policy.act(x[perm]), full[perm])
    for i in range(70):
        np.testing.assert_array_equal(policy.act(x[i]), full[i])


def test_one_update_takes_both_gradients_before_either_network_moves():
    torch.manual_seed(0)
    config = DdpgConfig(skill="turn-and-shoot", seed=5).resolved()
    learner = ddpg_train.Learner(config, 10, 3)
    rng = np.random.default_rng(0)
    obs, next_obs = (rng.standard_normal((64, 10)).astype(np.float32) for _ in range(2))
    action = rng.uniform(-1, 1, (64, 3)).astype(np.float32)
    reward, discount = rng.standard_normal(64).astype(np.float32), np.full(64, 0.99, np.float32)
    # The reference: the textbook losses on copies of the networks as they were.
    actor, critic = Actor(10, 3), Critic(10, 3)
    actor.load_state_dict(learner.actor.state_dict())
    critic.load_state_dict(learner.critic.state_dict())
    o, a = torch.from_numpy(obs), torch.from_numpy(action)
    with torch.no_grad():
        target = torch.from_numpy(reward) + torch.from_numpy(discount) * learner.critic_target(
            torch.from_numpy(next_obs), learner.actor_target(torch.from_numpy(next_obs))
        )
    torch.nn.functional.mse_loss(critic(o, a), target).backward()
    expected_critic = [p.grad.clone() for p in critic.parameters()]
    critic.zero_grad()
    (-critic(o, actor(o)).mean()).backward()
    expected_actor = [p.grad.clone() for p in actor.parameters()]
    steps = []
    for name in ("critic_step", "actor_step"):  # the optimisers' steps, each handed its grads
        setattr(learner, name, lambda grads: steps.append([g.clone() for g in grads]))
    learner.update((obs, action, reward, next_obs, discount))
    for got, want in zip(steps, (expected_critic, expected_actor), strict=True):
        for g, w in zip(got, want, strict=True):
            torch.testing.assert_close(g, w, rtol=1e-4, atol=1e-6)
    # The second layer's two blocks are one linear map of (features, action).
    x = torch.randn(4, 300)
    joint = torch.cat([critic.fc2_obs.weight, critic.fc2_act.weight], dim=1)
    torch.testing.assert_close(
        critic.fc2_obs(x) + critic.fc2_act(a[:4]),
        torch.nn.functional.linear(torch.cat([x, a[:4]], 1), joint, critic.fc2_obs.bias),
    )


@pytest.mark.slow
def test_a_short_go_to_ball_training_clearly_beats_the_random_controller(tmp_path):
    # 10,000 steps with faster learning rates than the paper's, in about 40 s. Measured on these
    # 100 episodes: 12 successes, the random controller 0 (8,000 steps gave 4 and 11 for
    # training seeds 1 and 2; 15,000 steps 23). The margin of 6 leaves room for another
    # machine's arithmetic.
    steps = 10_000
    config = DdpgConfig(
        skill="go-to-ball",
        seed=1,
        total_steps=steps,
        actor_lr=1e-3,
        tau=0.01,
        n_step=10,
        demo_fraction=0.5,
        demonstrations=2_000,
        buffer_size=20_000,
        random_steps=0,
        learning_starts=500,
        snapshot_every=steps,
        checkpoint_every=steps,
        validation_episodes=1,
        curve_episodes=0,
    )
    train(config, tmp_path / "run", show=False)
    episodes = list(enumerate(train_validation_seeds(100)))
    learned = run_episodes(
        "go-to-ball", "default", load_actor(tmp_path / "run" / "actor.npz", "go-to-ball"), episodes
    )
    random = run_episodes("go-to-ball", "default", RandomController("go-to-ball"), episodes)
    wins, random_wins = (sum(bool(r["success"]) for r in records) for records in (learned, random))
    assert wins >= random_wins + 6, (wins, random_wins)

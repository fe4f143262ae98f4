"""DDPG: networks as the paper describes them, the noise, the buffer, reproducible and
resumable training, the NumPy controller, bad input."""

import subprocess
import sys
from dataclasses import asdict, replace

import numpy as np
import pytest
import torch

import baselines.ddpg.train as ddpg_train
from baselines.ddpg import load_actor
from baselines.ddpg.config import DdpgConfig
from baselines.ddpg.train import Actor, Critic, OUNoise, ReplayBuffer, td_target, train
from benchmark.errors import BadInput
from benchmark.runs import CHECKPOINT, RunError, load_checkpoint
from benchmark.skills.demonstrations import generate_demonstrations

SMALL = DdpgConfig(
    skill="turn-and-shoot",
    seed=3,
    total_steps=400,
    buffer_size=2_000,
    demonstrations=200,
    learning_starts=50,
    snapshot_every=200,
    checkpoint_every=200,
)


def test_networks_are_the_papers():
    actor, critic = Actor(10, 3), Critic(10, 3)
    assert [m.out_features for m in (actor.fc1, actor.fc2, actor.out)] == [300, 400, 3]
    assert critic.fc1.in_features == 10  # the action is not in the first layer ...
    assert critic.fc2.in_features == 300 + 3  # ... it joins before the second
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
    buffer.add_demonstrations(demos)
    for i in range(200):  # the agent part (20 slots) wraps ten times
        buffer.add(np.full(10, i), np.zeros(3), float(i), np.zeros(10), 0.0)
    np.testing.assert_array_equal(buffer.obs[:30], demos.obs)
    np.testing.assert_array_equal(buffer.reward[:30], demos.reward.astype(np.float32))
    assert buffer.count == 50 and sorted(buffer.reward[30:]) == list(range(180, 200))


def test_truncation_is_not_a_terminal_in_the_target(tmp_path):
    assert td_target(1.0, 1.0, 5.0, 0.99) == 1.0
    assert td_target(1.0, 0.0, 5.0, 0.99) == pytest.approx(1.0 + 0.99 * 5.0)
    # A go-to-ball episode standing far from the ball is truncated at 600 steps; the buffer
    # stores its last transition as not terminal.
    config = DdpgConfig(
        skill="go-to-ball",
        total_steps=650,
        buffer_size=1_000,
        demonstrations=0,
        learning_starts=650,
        checkpoint_every=500,
        snapshot_every=650,
    )
    train(config, tmp_path / "run", show=False)
    state = load_checkpoint(tmp_path / "run", "ddpg", asdict(config.resolved()))
    first = state["rows"][0]
    assert first["end_reason"] == "timeout" and first["length"] == 600
    assert state["buffer"]["terminated"][:600].sum() == 0


def weights(run):
    actor = load_actor(run / "actor.npz", SMALL.skill)
    return {k: v.copy() for k, v in actor.w.items()}


def test_same_seed_same_weights_and_another_seed_differs(tmp_path):
    train(SMALL, tmp_path / "a", show=False)
    train(SMALL, tmp_path / "b", show=False)
    train(replace(SMALL, seed=4), tmp_path / "c", show=False)
    a, b, c = weights(tmp_path / "a"), weights(tmp_path / "b"), weights(tmp_path / "c")
    assert all((a[k] == b[k]).all() for k in a)
    assert not all((a[k] == c[k]).all() for k in a)
    assert sorted(p.name for p in (tmp_path / "a" / "snapshots").iterdir()) == [
        "step00000200.npz",
        "step00000400.npz",
    ]


def test_kill_and_resume_ends_with_the_same_weights(tmp_path, monkeypatch):
    train(SMALL, tmp_path / "whole", show=False)
    save = ddpg_train.save_checkpoint

    def save_then_die(run, family, config, state):
        save(run, family, config, state)
        raise KeyboardInterrupt

    monkeypatch.setattr(ddpg_train, "save_checkpoint", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        train(SMALL, tmp_path / "killed", show=False)
    monkeypatch.setattr(ddpg_train, "save_checkpoint", save)
    state = load_checkpoint(tmp_path / "killed", "ddpg", asdict(SMALL.resolved()))
    assert 200 <= state["counters"]["step"] < 400
    train(SMALL, tmp_path / "killed", resume=True, show=False)
    whole, resumed = weights(tmp_path / "whole"), weights(tmp_path / "killed")
    assert all((whole[k] == resumed[k]).all() for k in whole)


def test_the_numpy_controller_equals_the_torch_actor(tmp_path):
    train(SMALL, tmp_path / "a", show=False)
    policy = load_actor(tmp_path / "a" / "actor.npz", "turn-and-shoot")
    actor = Actor(10, 3)
    actor.load_state_dict({k: torch.from_numpy(v) for k, v in policy.w.items()})
    obs = np.random.default_rng(0).normal(size=(9, 10)).astype(np.float32)
    with torch.no_grad():
        expected = actor(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(policy.act(obs), expected, atol=1e-5)
    np.testing.assert_array_equal(policy.act(obs[0]), policy.act(obs)[0])
    with pytest.raises(BadInput, match="not go-to-ball"):
        load_actor(tmp_path / "a" / "actor.npz", "go-to-ball")


@pytest.mark.parametrize("case", ["corrupt", "truncated", "other-config", "no-checkpoint"])
def test_a_bad_checkpoint_is_an_error_and_stays_as_it_was(case, tmp_path):
    run = tmp_path / "run"
    train(SMALL, run, show=False)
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


def test_cli_rejects_zero_steps_and_an_unknown_skill(tmp_path):
    for argv in (
        ["train", "ddpg", "--skill", "go-to-ball", "--total-steps", "0"],
        ["train", "ddpg", "--skill", "shoot-goalie", "--demonstrations", "10"],
        ["train", "ddpg", "--skill", "dribble"],
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "benchmark", *argv],
            cwd=tmp_path,
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error:")
        assert list(tmp_path.iterdir()) == []


def test_evaluation_workers_never_import_torch():
    code = "import sys, baselines.registry, benchmark.evaluate; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_table1_matches_the_paper():
    from benchmark.report import table1

    csv_text, md = table1()
    rows = {line.split(",")[0]: line.split(",") for line in csv_text.splitlines()[1:]}
    assert rows["critic_lr"][1:4] == ["0.001"] * 3 and rows["actor_lr"][1:4] == ["0.0001"] * 3
    assert rows["buffer_size"][1:4] == ["1000000", "450000", "100000"]
    assert rows["ou_sigma"][1:4] == ["0.3", "0.1", "0.1"]
    assert rows["ou_theta"][1:4] == ["0.15"] * 3 and rows["ou_mu"][1:4] == ["0.0"] * 3
    assert rows["demonstrations"][1:4] == ["10000", "10000", "0"]
    assert "| buffer_size | 1,000,000 | 450,000 | 100,000 |" in md


def test_curves_test_every_snapshot_of_every_shipped_run(tmp_path):
    from benchmark.curves import CURVE_EPISODES, write_curves
    from benchmark.runs import LOG, ship

    run = tmp_path / "run"
    train(SMALL, run, show=False)
    dest = tmp_path / "results" / "policies" / "ddpg" / "turn-and-shoot" / "seed3"
    ship(run, dest, ["actor.npz", "config.json", LOG], ["snapshots"])
    csv_path, png_path = write_curves(tmp_path / "results", workers=1)
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "skill,training_seed,step,episodes,successes,success_rate"
    assert [line.split(",")[2] for line in lines[1:]] == ["200", "400"]
    assert all(line.split(",")[3] == str(CURVE_EPISODES) for line in lines[1:])
    assert png_path.stat().st_size > 1000


def test_an_actors_answer_for_a_row_does_not_depend_on_the_rest_of_the_batch():
    from baselines.ddpg.policy import ActorPolicy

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

"""SAC (ours): its squashed-Gaussian log-probability, its learner on TD3's loop (same seed,
same run; killed and resumed, the same run), and its two controllers (the mean action, and
draws seeded per episode)."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import SMALL_RUN, OneAtATime, killed_and_resumed, trainer_fixture

from baselines.actor_critic.actor_file import read_actor_file
from baselines.actor_critic.policy import ActorPolicy
from baselines.actor_critic.train import train
from baselines.registry import family, make_controller
from baselines.sac.config import SacConfig
from baselines.sac.learner import GaussianActor, SacLearner
from baselines.sac.policy import SampledPolicy, load_sac_actor
from baselines.sac.train import SAC
from benchmark.core.errors import BadInput
from benchmark.protocol.plans import Plan, plan_runs

# one worker runs the module (make test: --dist loadgroup), so that its module fixture (a
# short training) is trained once, not once per worker and again after each interleaving
pytestmark = pytest.mark.xdist_group("sac")

SMALL_SAC = SacConfig(
    **SMALL_RUN, seed=2, validation_episodes=10, diagnostics_every=200, curve_episodes=0
)


def snapshot(run: Path, step: int = 400) -> dict[str, np.ndarray]:
    return read_actor_file(run / "snapshots" / f"step{step:08d}.npz")


@trainer_fixture
def small_sac_run(tmp_path_factory) -> Path:
    run = tmp_path_factory.mktemp("sac") / "run"
    train(SMALL_SAC, run, show=False, algorithm=SAC)
    return run


def test_the_log_probability_is_the_squashed_gaussians():
    torch.manual_seed(0)
    actor = GaussianActor(6, 3, -20.0, 2.0)
    obs = torch.randn(500, 6)
    action, logp = actor.sample(obs, torch.Generator().manual_seed(1))
    x = actor._features(obs)
    mean, std = actor.out(x), actor.log_std(x).clamp(-20, 2).exp()
    dist = torch.distributions.TransformedDistribution(
        torch.distributions.Normal(mean, std), [torch.distributions.TanhTransform()]
    )
    expected = dist.log_prob(action.clamp(-1 + 1e-6, 1 - 1e-6)).sum(-1)
    assert torch.allclose(logp, expected, atol=2e-3)
    assert (action.abs() < 1).all()


def test_an_update_moves_the_temperature_toward_the_target_entropy():
    config = SacConfig(skill="turn-and-shoot").resolved()
    learner = SacLearner(config, 10, 3)
    rng = np.random.default_rng(0)
    batch = (
        rng.standard_normal((64, 10)).astype(np.float32),
        rng.uniform(-1, 1, (64, 3)).astype(np.float32),
        rng.standard_normal(64).astype(np.float32),
        rng.standard_normal((64, 10)).astype(np.float32),
        np.full(64, 0.99, np.float32),
    )
    before = learner.alpha
    for _ in range(20):
        learner.update(batch)
    # a near-uniform initial policy has more entropy than -3 nats: the temperature falls
    assert learner.alpha < before


@pytest.mark.slow
def test_sac_same_seed_same_weights_and_kill_resume_ends_the_same(
    tmp_path, monkeypatch, small_sac_run
):
    a = snapshot(small_sac_run)
    assert {"out.weight", "log_std.weight", "log_std_bounds"} <= set(a)
    train(SMALL_SAC, tmp_path / "again", show=False, algorithm=SAC)
    again = snapshot(tmp_path / "again")
    assert all(np.array_equal(a[k], again[k]) for k in a)

    killed = killed_and_resumed(
        train, SMALL_SAC, "sac", tmp_path / "killed", monkeypatch, algorithm=SAC
    )
    resumed = snapshot(killed)
    assert all(np.array_equal(a[k], resumed[k]) for k in a)


@pytest.mark.slow
def test_the_two_modes_are_the_mean_and_draws_seeded_per_episode(small_sac_run):
    actor = small_sac_run / "actor.npz"
    mean = make_controller("sac", "turn-and-shoot", policy=str(actor))
    sampled = make_controller("sac-sampled", "turn-and-shoot", policy=str(actor))
    assert isinstance(mean, ActorPolicy) and not isinstance(mean, SampledPolicy)
    assert isinstance(sampled, SampledPolicy) and not sampled.batchable
    obs = np.random.default_rng(0).standard_normal((5, 10)).astype(np.float32)

    def episode(seed):
        sampled.reset(seed)
        return np.stack([sampled.act(o) for o in obs])

    assert np.array_equal(episode(1_000_000), episode(1_000_000))
    assert not np.array_equal(episode(1_000_000), episode(1_000_001))
    assert np.array_equal(load_sac_actor(actor, "turn-and-shoot").act(obs), mean.act(obs))
    with pytest.raises(BadInput, match="mode"):
        load_sac_actor(actor, "turn-and-shoot", mode="greedy")


def test_sac_sampled_plays_sacs_runs_and_is_never_trained():
    sampled = family("sac-sampled")
    assert sampled.runs_family == "sac" and not sampled.trains
    assert {r.family for r in plan_runs(Plan())} >= {"sac"}
    assert "sac-sampled" not in {r.family for r in plan_runs(Plan())}
    with pytest.raises(BadInput, match="plays sac.s runs"):
        plan_runs(Plan(families=("sac-sampled",)))


@pytest.mark.slow
def test_a_tensorboard_log_has_sb3s_tags_and_changes_no_weight(tmp_path, small_sac_run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    train(SMALL_SAC, tmp_path / "run", show=False, algorithm=SAC, tensorboard=tmp_path / "tb")
    a, tracked = snapshot(small_sac_run), snapshot(tmp_path / "run")
    assert all(np.array_equal(a[k], tracked[k]) for k in a)
    events = EventAccumulator(str(tmp_path / "tb"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {
        "rollout/ep_rew_mean",
        "rollout/success_rate",
        "train/actor_loss",
        "train/critic_loss",
        "train/ent_coef",
        "train/entropy",
        "eval/success_rate",
    } <= tags
    assert [e.step for e in events.Scalars("train/critic_loss")] == [200, 400]
    assert [e.step for e in events.Scalars("eval/success_rate")] == [200, 400]
    validation = json.loads((tmp_path / "run" / "validation.json").read_text())
    assert [e.value for e in events.Scalars("eval/success_rate")] == pytest.approx(
        [n / validation["episodes"] for _, n in sorted(validation["successes"].items())]
    )
    alpha = [e.value for e in events.Scalars("train/ent_coef")]
    assert 0 < alpha[-1] < SMALL_SAC.resolved().initial_alpha  # the temperature falls (above)
    with pytest.raises(BadInput, match="keeps no TensorBoard log"):
        family("cmaes").train(None, tmp_path / "c", tensorboard=tmp_path / "tb2")


@pytest.mark.parametrize("skill", ["go-to-ball", "turn-and-shoot"])
def test_sampled_lanes_give_the_records_one_episode_at_a_time_gives(skill):
    from benchmark.protocol.harness import play, records_to_csv

    sampled = make_controller("sac-sampled", skill, training_seed=2)
    assert sampled.lanes(4) is not None
    lanes = play(sampled, skill, "default", 40, workers=1)
    alone = play(OneAtATime(make_controller("sac-sampled", skill, training_seed=2)), skill,
                 "default", 40, workers=1)  # fmt: skip
    assert records_to_csv(lanes) == records_to_csv(alone)

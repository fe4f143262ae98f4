"""TD3 (ours): DDPG's trainer with twin critics, target smoothing and an actor delay; the kick
option; the shot-in-flight rule; critic diagnostics; the turn-and-shoot ablation's table."""

import csv
import dataclasses
import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import SMALL_RUN, benchmark_cli, killed_and_resumed, rooted, trainer_fixture

from baselines.actor_critic.actor_file import read_actor_file
from baselines.actor_critic.learner import Learner
from baselines.actor_critic.networks import Critic
from baselines.actor_critic.policy import ActorPolicy, sent_action
from baselines.actor_critic.replay import return_ends
from baselines.actor_critic.train import train
from baselines.ddpg import load_actor
from baselines.ddpg.config import DdpgConfig
from baselines.registry import make_controller
from baselines.td3.config import Td3Config
from benchmark.core.config import field_docs
from benchmark.core.errors import BadInput
from benchmark.core.seeds import eval_seeds
from benchmark.protocol.harness import records_to_csv
from benchmark.protocol.plans import ABLATION_PLAN, load_plan, plan_runs
from benchmark.protocol.record import Record
from benchmark.protocol.sweep import is_done

# one worker runs the module (make test: --dist loadgroup), so that its module fixture (a
# short training) is trained once, not once per worker and again after each interleaving
pytestmark = pytest.mark.xdist_group("td3")

REPO = Path(__file__).resolve().parents[1]
SMALL_TD3 = Td3Config(
    **SMALL_RUN,
    seed=3,
    validation_episodes=20,
    diagnostics_every=100,
    policy_delay=2,
    curve_episodes=0,
)


def batch(seed=0, obs_dim=10, act_dim=3, n=64):
    rng = np.random.default_rng(seed)
    obs, next_obs = (rng.standard_normal((n, obs_dim)).astype(np.float32) for _ in range(2))
    action = rng.uniform(-1, 1, (n, act_dim)).astype(np.float32)
    reward = rng.standard_normal(n).astype(np.float32)
    return obs, action, reward, next_obs, np.full(n, 0.99, np.float32)


def weights(run, step=400):
    actor = load_actor(run / "snapshots" / f"step{step:08d}.npz", "turn-and-shoot")
    return {k: v.copy() for k, v in actor.w.items()}


def test_ddpg_is_td3_with_one_critic_no_smoothing_and_no_delay():
    ddpg, td3 = DdpgConfig(skill="turn-and-shoot").resolved(), Td3Config(skill="turn-and-shoot")
    td3 = td3.resolved()
    assert (ddpg.critics, ddpg.target_noise, ddpg.policy_delay) == (1, 0.0, 1)
    assert (td3.critics, td3.target_noise, td3.target_noise_clip) == (2, 0.2, 0.5)
    assert (ddpg.kick, ddpg.shot_in_flight) == ("continuous", "bootstrap")  # the shipped runs'
    shared = {f.name for f in dataclasses.fields(DdpgConfig)}
    assert shared == {f.name for f in dataclasses.fields(Td3Config)}
    assert len(Learner(ddpg, 10, 3).critics) == 1 and len(Learner(td3, 10, 3).critics) == 2


def test_every_td3_field_has_a_docstring_and_the_kick_is_per_skill():
    docs = field_docs(Td3Config)
    assert all(docs.get(f.name) for f in dataclasses.fields(Td3Config))
    assert "TD3" in docs["critics"] and docs["critics"] != field_docs(DdpgConfig)["critics"]
    kicks = {s: Td3Config(skill=s).resolved().kick for s in ("go-to-ball", "shoot-goalie")}
    assert kicks == {"go-to-ball": "continuous", "shoot-goalie": "full"}


def test_the_td3_update_takes_the_textbook_clipped_double_q_losses():
    config = Td3Config(skill="turn-and-shoot", seed=5, critic_lr=1e-3).resolved()
    learner = Learner(config, 10, 3)
    obs, action, reward, next_obs, discount = batch()
    o, a, s2 = torch.from_numpy(obs), torch.from_numpy(action), torch.from_numpy(next_obs)
    generator = torch.Generator().manual_seed(0)
    generator.set_state(learner.noise_generator.get_state())
    critics = [Critic(10, 3) for _ in range(2)]
    for copy, critic in zip(critics, learner.critics, strict=True):
        copy.load_state_dict(critic.state_dict())
    with torch.no_grad():
        noise = (torch.randn((64, 3), generator=generator) * 0.2).clamp(-0.5, 0.5)
        next_a = (learner.actor_target(s2) + noise).clamp(-1, 1)
        q1, q2 = (t(s2, next_a) for t in learner.critic_targets)
        target = torch.from_numpy(reward) + torch.from_numpy(discount) * torch.minimum(q1, q2)
    loss = sum(torch.nn.functional.mse_loss(c(o, a), target) for c in critics)
    loss.backward()
    expected = [p.grad.clone() for c in critics for p in c.parameters()]
    got = []
    learner.critic_step = lambda grads: got.extend(g.clone() for g in grads)
    learner.update((obs, action, reward, next_obs, discount))
    assert len(got) == len(expected)
    for g, w in zip(got, expected, strict=True):
        torch.testing.assert_close(g, w, rtol=1e-4, atol=1e-6)


def test_a_policy_delay_of_two_moves_the_actor_and_the_targets_every_other_update():
    learner = Learner(replace(SMALL_TD3, policy_delay=2).resolved(), 10, 3)

    def snapshot():
        return [
            p.detach().clone()
            for net in (learner.actor, learner.actor_target, learner.critic_target)
            for p in net.parameters()
        ]

    before = snapshot()
    critic_before = [p.detach().clone() for p in learner.critic.parameters()]
    learner.update(batch(1))
    assert all(torch.equal(x, y) for x, y in zip(before, snapshot(), strict=True))
    assert not all(
        torch.equal(x, y) for x, y in zip(critic_before, learner.critic.parameters(), strict=True)
    )
    learner.update(batch(2))
    assert not any(torch.equal(x, y) for x, y in zip(before, snapshot(), strict=True))


def test_full_kicks_send_any_positive_kick_at_full_speed():
    raw = np.array([[0.3, -0.2, 0.05], [0.1, 0.9, -0.4], [0.0, 0.0, 0.0]], np.float32)
    full = sent_action(raw, 2, "full")
    np.testing.assert_array_equal(full[:, 2], np.float32([1.0, -0.4, 0.0]))  # 0 does not fire
    np.testing.assert_array_equal(full[:, :2], raw[:, :2])
    np.testing.assert_array_equal(sent_action(raw, 2, "continuous"), raw)
    np.testing.assert_array_equal(sent_action(raw, None, "full"), raw)
    np.testing.assert_array_equal(sent_action(raw[0], 2, "full"), full[0])


@pytest.mark.slow
def test_the_shipped_actor_kicks_as_its_run_trained(tmp_path, small_td3_run):
    run = small_td3_run
    policy = load_actor(run / "actor.npz", "turn-and-shoot")
    assert policy.kick == "full"
    continuous = ActorPolicy("turn-and-shoot", policy.w)
    obs = np.random.default_rng(0).normal(size=(40, 10)).astype(np.float32)
    raw = continuous.act(obs)
    np.testing.assert_array_equal(policy.act(obs), sent_action(raw, 2, "full"))
    # An actor written before the option existed (no "kick" entry) kicks as it outputs.
    old = {k: v for k, v in read_actor_file(run / "actor.npz").items() if k != "kick"}
    np.savez(tmp_path / "old.npz", **old)  # the format before byte planes, too
    assert load_actor(tmp_path / "old.npz", "turn-and-shoot").kick == "continuous"
    assert make_controller("td3", "turn-and-shoot", policy=str(run / "actor.npz")).kick == "full"


def test_a_kick_cut_by_the_time_limit_ends_the_return_only_when_declared():
    kick, hold = np.array([0.0, 0.0, 0.4]), np.array([0.0, 0.0, -0.4])
    assert return_ends(False, True, kick, 2, "terminal")
    assert not return_ends(False, True, kick, 2, "bootstrap")  # the shipped DDPG runs' rule
    assert not return_ends(False, True, hold, 2, "terminal")  # the robot still holds the ball
    assert not return_ends(False, True, kick, None, "terminal")  # go-to-ball has no kick
    assert return_ends(True, False, hold, 2, "bootstrap")


@trainer_fixture
def small_td3_run(tmp_path_factory) -> Path:
    """One finished SMALL_TD3 run, shared by the tests that only read it."""
    run = tmp_path_factory.mktemp("td3") / "run"
    train(SMALL_TD3, run, show=False)
    return run


@pytest.mark.slow
def test_td3_same_seed_same_weights_and_kill_resume_ends_the_same(
    tmp_path, monkeypatch, small_td3_run
):
    # (the same seed's second run is the diagnostics test's, below)
    a = weights(small_td3_run)
    resumed = weights(killed_and_resumed(train, SMALL_TD3, "td3", tmp_path / "killed", monkeypatch))
    assert all((a[k] == resumed[k]).all() for k in a)
    diagnostics = (small_td3_run / "diagnostics.csv").read_text()
    assert (tmp_path / "killed" / "diagnostics.csv").read_text() == diagnostics


@pytest.mark.slow
def test_critic_diagnostics_are_logged_and_never_change_the_training(tmp_path, small_td3_run):
    """The same seed without diagnostics: the same weights (so also: same seed, same run)."""
    train(replace(SMALL_TD3, diagnostics_every=10_000), tmp_path / "b", show=False)
    a, b = weights(small_td3_run), weights(tmp_path / "b")
    assert all((a[k] == b[k]).all() for k in a)
    lines = (small_td3_run / "diagnostics.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in lines[1:]]
    assert [(r["step"], r["probe"]) for r in rows[:2]] == [("100", "start"), ("100", "aimed")]
    assert len(rows) == 2 * 4  # steps 100..400, start and aimed states
    for r in rows:
        assert float(r["q_full_kick"]) == pytest.approx(float(r["q_full_kick"]))  # a number
        assert 0.0 <= float(r["full_kick_preferred"]) <= 1.0
        assert -1.0 <= float(r["actor_kick"]) <= 1.0


@pytest.mark.slow
def test_a_kick_option_the_skill_cannot_take_is_a_one_line_error(tmp_path):
    with pytest.raises(BadInput, match="has no kick"):
        DdpgConfig(skill="go-to-ball", kick="full").resolved()
    for argv in (
        ["train", "td3", "--skill", "turn-and-shoot", "--kick", "soft"],
        ["train", "td3", "--skill", "go-to-ball", "--kick", "full"],
        ["train", "td3", "--skill", "shoot-goalie", "--critics", "0"],
    ):
        proc = benchmark_cli([*argv], cwd=tmp_path, env=rooted(tmp_path))
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error:")
        assert list(tmp_path.iterdir()) == []


def test_the_ablation_is_a_sweep_plan_whose_runs_the_record_holds():
    """Its variants plan trains 12 runs of its own (td3-full's are TD3's protocol runs of when
    it ran, at 60,000 steps, copied beside the others); every one is in the committed
    results/."""
    plan = load_plan(ABLATION_PLAN)
    runs = plan_runs(plan)
    own = sorted({r.ship_to.rsplit("/", 1)[0] for r in runs if r.ship_to})
    variants = ("ddpg-continuous", "ddpg-full", "td3-continuous", "td3-full")
    assert own == [f"ablation/turn-and-shoot/{v}" for v in variants]
    assert all(r.ship_to for r in runs)
    assert all(r.folder.startswith("runs/ablation/turn-and-shoot/") for r in runs)
    assert all(is_done(r, REPO) for r in runs)


def test_a_variants_plan_with_families_or_without_a_destination_is_refused(tmp_path):
    path = tmp_path / "plan.toml"
    variant = '[[variants]]\nfamily = "td3"\nname = "a"\n'
    for text in (f'families = ["td3"]\nship_to = "x"\n{variant}', variant):
        path.write_text(text)
        with pytest.raises(BadInput, match="variants"):
            load_plan(path)


# -- the ablation's table ----------------------------------------------------------------------


def fake_run(folder, family, kick, validation, steps=60_000, aimed_kick=0.4):
    folder.mkdir(parents=True)
    (folder / "actor.npz").write_bytes(b"")
    config = {"skill": "turn-and-shoot", "kick": kick, "total_steps": steps, "family": family}
    (folder / "config.json").write_text(json.dumps(config))
    chosen = max(validation, key=lambda k: (validation[k], k))
    (folder / "validation.json").write_text(
        json.dumps({"episodes": 200, "successes": validation, "chosen": chosen})
    )
    (folder / "diagnostics.csv").write_text(
        "step,probe,critic_loss,q_actor,q_kick_off,q_full_kick,full_kick_preferred,actor_kick\n"
        f"2000,aimed,0.01,0.1,0.0,0.1,0.7500,{aimed_kick}\n"
    )


def fake_episodes(path, successes, n=500):
    records = [
        {
            "episode": i,
            "seed": seed,
            "success": i < successes,
            "time_s": 1.0 + (i % 3),
            "steps": 10,
            "return": 0.1,
            "crossing_y": float("nan"),
            "end_reason": "success" if i < successes else "ball_stopped",
        }
        for i, seed in enumerate(eval_seeds(n))
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(records_to_csv(records))


def test_the_ablation_table_comes_from_the_runs_and_chooses_the_kick_on_validation(tmp_path):
    from benchmark.protocol.ablation import episodes_path
    from benchmark.reports.ablation import (
        ablation_files,
        ablation_tables,
        chosen_kick,
        write_ablation_figure,
    )

    root = tmp_path / "results"
    counts = {("td3", "full"): (150, 400), ("td3", "continuous"): (160, 100)}
    for (family, kick), (val, eval_wins) in counts.items():
        for seed in (1, 2, 3):
            folder = root / "ablation" / "turn-and-shoot" / f"{family}-{kick}" / f"seed{seed}"
            if kick == "full":  # TD3 with full kicks: the family's shipped runs
                folder = root / "policies" / "td3" / "turn-and-shoot" / f"seed{seed}"
            fake_run(folder, family, kick, {"step00010000.npz": val - 20, "step00020000.npz": val})
            fake_episodes(episodes_path(family, kick, seed, root), eval_wins)
    # The choice reads validation only: continuous wins it although full wins evaluation.
    csv_text, md = ablation_tables(root)
    rows = list(csv.DictReader(io.StringIO(csv_text)))
    assert len(rows) == 6
    assert chosen_kick(rows) == ("continuous", {"continuous": 480, "full": 450})
    assert "**continuous**" in md
    full = [r for r in rows if r["kick"] == "full"]
    assert all(r["success_rate"] == "0.8000" and r["status"] == "measured" for r in full)
    assert all("policies/td3" in r["run"] for r in full)
    assert "| td3-full | 3 | 0.800 | 0.800–0.800 | 450/600 |" in md
    files = ablation_files(root)
    assert [p.name for p in files] == ["ablation_turn_and_shoot.csv", "ablation_turn_and_shoot.md"]
    assert list(files.values()) == [csv_text, md]
    assert write_ablation_figure(root).stat().st_size > 1000


def test_an_ablation_run_off_the_budget_or_unevaluated_is_marked(tmp_path):
    from benchmark.reports.ablation import ablation_tables

    root = tmp_path / "results"
    folder = root / "ablation" / "turn-and-shoot" / "ddpg-full" / "seed1"
    fake_run(folder, "ddpg", "full", {"step00010000.npz": 5}, steps=20_000)
    csv_text, md = ablation_tables(root)
    status = next(csv.DictReader(io.StringIO(csv_text)))["status"]
    assert "20000 steps, not the ablation's 60000" in status and "not evaluated" in status
    assert "**20000 steps" in md


@pytest.mark.slow
def test_physical_input_scaling_reaches_the_shipped_controller(tmp_path):
    from baselines.actor_critic.networks import Actor
    from benchmark.skills import skill_spec

    run = tmp_path / "run"
    train(replace(SMALL_TD3, total_steps=200, obs_scale="physical"), run, show=False)
    policy = load_actor(run / "actor.npz", "turn-and-shoot")
    scales = np.float32(skill_spec("turn-and-shoot").obs_scales)
    np.testing.assert_array_equal(policy.obs_scale, scales)
    actor = Actor(10, 3)
    actor.load_state_dict({k: torch.from_numpy(v) for k, v in policy.w.items()})
    obs = np.random.default_rng(1).normal(size=(8, 10)).astype(np.float32)
    with torch.no_grad():
        raw = actor(torch.from_numpy(obs / policy.obs_scale)).numpy()
    np.testing.assert_allclose(policy.act(obs), sent_action(raw, 2, "full"), atol=1e-5)
    with pytest.raises(BadInput, match="obs-scale"):
        replace(SMALL_TD3, obs_scale="unit").resolved()


def test_handcoded_demonstrations_are_the_handcoded_skills_own_transitions():
    from baselines.handcoded import make_handcoded
    from benchmark.skills import skill_class
    from benchmark.skills.demonstrations import record_controller

    demos = record_controller("turn-and-shoot", make_handcoded("turn-and-shoot"), 300, seed=5)
    assert len(demos) == 300 and demos.episodes >= 1 and demos.successes == demos.episodes
    # The first episode, replayed: seed 5, the controller's own actions, the same rewards.
    env, controller = skill_class("turn-and-shoot")(), make_handcoded("turn-and-shoot")
    controller.reset(5)
    obs, _ = env.reset(seed=5)
    for i in range(len(demos)):
        np.testing.assert_array_equal(obs, demos.obs[i])
        action = controller.act(obs)
        np.testing.assert_array_equal(np.float32(action), demos.action[i])
        obs, reward, terminated, truncated, _ = env.step(action)
        assert reward == demos.reward[i]
        if terminated or truncated:
            break
    config = replace(SMALL_TD3, skill="shoot-goalie", demo_source="handcoded", demonstrations=50)
    assert config.resolved().demonstrations == 50  # the paper's rule is for its own demos
    with pytest.raises(BadInput, match="no demonstrations"):
        replace(config, demo_source="paper").resolved()


def test_the_transfer_table_holds_each_robust_family_against_its_targets(tmp_path):
    from benchmark.reports.transfer import transfer_tables

    root = tmp_path / "results"
    # td3: 480 -> 100 of 500 (drop 0.76); td3-dr: 470 -> 300 (within 0.02, drop 0.34 <= 0.38)
    # on shoot-goalie; on go-to-ball td3-dr loses 0.05 on default: that target is missed; on
    # turn-and-shoot it is 0.52 better, which "no worse" meets; cmaes and cmaes-dr never
    # succeed on turn-and-shoot: nothing to compare.
    cells = {
        ("shoot-goalie", "td3"): (480, 100),
        ("shoot-goalie", "td3-dr"): (470, 300),
        ("go-to-ball", "td3"): (400, 380),
        ("go-to-ball", "td3-dr"): (375, 370),
        ("turn-and-shoot", "td3"): (200, 190),
        ("turn-and-shoot", "td3-dr"): (460, 455),
        ("turn-and-shoot", "cmaes"): (0, 0),
        ("turn-and-shoot", "cmaes-dr"): (0, 0),
        ("shoot-goalie", "cmaes"): (100, 10),
        ("shoot-goalie", "cmaes-dr"): (0, 15),  # gains on reality-gap from 0: no drop to judge
    }
    for (skill, family), (default, gap) in cells.items():
        for seed in (1, 2):
            for profile, wins in (("default", default), ("reality-gap", gap)):
                path = root / "episodes" / profile / skill / f"{family}-seed{seed}.csv"
                fake_episodes(path, wins)
    _, md = transfer_tables(Record.load(root))
    section = md[md.index("## The robust families") :]
    rows = {tuple(line.split(" | ")[:2]): line for line in section.splitlines() if " vs " in line}
    shoot = rows["| shoot-goalie", "td3-dr vs td3"]
    assert "drop +0.340 vs +0.760" in shoot
    assert "(target ≥ −0.02): met" in shoot and "NOT" not in shoot
    assert "default -0.050 (target ≥ −0.02): NOT met" in rows["| go-to-ball", "td3-dr vs td3"]
    assert "default +0.520 (target ≥ −0.02): met" in rows["| turn-and-shoot", "td3-dr vs td3"]
    both_zero = rows["| turn-and-shoot", "cmaes-dr vs cmaes"]
    assert both_zero.count("cannot separate (both 0 on default)") == 2
    assert " met" not in both_zero
    never = rows["| shoot-goalie", "cmaes-dr vs cmaes"]
    assert "NOT met; drop" in never and "cannot separate (0 on default: no rate" in never
    assert "per seed (default → reality-gap): 1: 0.940 → 0.600" in shoot

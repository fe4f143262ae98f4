"""DDPG from demonstrations (paper §III-B, §IV-A, Table I), read top to bottom.

The networks; Ornstein-Uhlenbeck noise; n-step returns; a replay buffer whose demonstration
part is never overwritten and may fill a fixed share of every batch; one update (both
gradients taken before either network steps); the loop: act (uniformly at random for the first
``random_steps``, then the actor plus noise), update once per step, store each episode when it
ends, snapshot the actor every ``snapshot_every`` steps, checkpoint at the first episode end
after every ``checkpoint_every`` steps; at the end, the snapshot that succeeds most on
training-side validation episodes becomes the run's actor. A checkpoint holds everything
(networks, targets, optimisers, noise and generator states, the buffer, the counters, the log),
and it is taken between episodes, so a resumed run continues exactly where an uninterrupted one
would.

Targets bootstrap through time-limit truncations (only ``terminated`` zeroes a discount), and
each episode's first observation comes from ``reset``, never from a previous episode's step.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from baselines.ddpg.config import DdpgConfig
from baselines.ddpg.policy import load_actor, sent_action
from baselines.handcoded import make_handcoded
from benchmark.core.atomic import csv_text, write_atomic, write_text_atomic
from benchmark.core.progress import Progress
from benchmark.core.seeds import TRAIN_VALIDATION_BASE, eval_seeds, train_validation_seeds
from benchmark.sim.randomisation import Randomisation
from benchmark.skills import skill_class, skill_spec
from benchmark.skills.demonstrations import (
    generate_demonstrations,
    record_controller,
)
from benchmark.skills.rollout import run_episodes
from benchmark.training.runs import (
    ACTOR,
    CONFIG,
    CURVE,
    DIAGNOSTICS,
    VALIDATION,
    load_checkpoint,
    prepare_new_run,
    save_checkpoint,
    write_log,
)

SNAPSHOTS = "snapshots"
LOG_HEADER = ["episode", "step", "return", "success", "length", "end_reason", "wall_s"]
PROBE_STATES = 256  # fixed states the critic diagnostics are read on
EARLY_CHECKPOINT_STEPS = 2_000  # ours: a run's first checkpoint, at most this many steps in
# -- networks --------------------------------------------------------------------------------


def _final_layer(n_in: int, n_out: int) -> nn.Linear:
    layer = nn.Linear(n_in, n_out)
    nn.init.uniform_(layer.weight, -3e-3, 3e-3)  # DDPG paper: final layers in +-3e-3
    nn.init.uniform_(layer.bias, -3e-3, 3e-3)
    return layer


class Actor(nn.Module):
    """obs -> 300 (ReLU, LayerNorm) -> 400 (ReLU, LayerNorm) -> tanh(action)."""

    def __init__(self, obs_dim: int, act_dim: int):
        super().__init__()
        self.fc1, self.ln1 = nn.Linear(obs_dim, 300), nn.LayerNorm(300)
        self.fc2, self.ln2 = nn.Linear(300, 400), nn.LayerNorm(400)
        self.out = _final_layer(400, act_dim)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = self.ln1(torch.relu(self.fc1(obs)))
        x = self.ln2(torch.relu(self.fc2(x)))
        return torch.tanh(self.out(x))


class Critic(nn.Module):
    """obs -> 300 (ReLU, LayerNorm); the action joins here -> 400 (ReLU, LayerNorm) -> Q.

    The second layer, one linear map of (features, action), is kept as its two blocks (the
    same function and initialisation), so that the actor's pass can reuse the observation
    block and differentiate through the action block alone.
    """

    def __init__(self, obs_dim: int, act_dim: int):
        super().__init__()
        self.fc1, self.ln1 = nn.Linear(obs_dim, 300), nn.LayerNorm(300)
        self.fc2_obs, self.fc2_act = nn.Linear(300, 400), nn.Linear(act_dim, 400, bias=False)
        bound = 1.0 / np.sqrt(300 + act_dim)  # nn.Linear's default for the joint 303 inputs
        for param in (self.fc2_obs.weight, self.fc2_obs.bias, self.fc2_act.weight):
            nn.init.uniform_(param, -bound, bound)
        self.ln2 = nn.LayerNorm(400)
        self.out = _final_layer(400, 1)

    def observation_part(self, obs: torch.Tensor) -> torch.Tensor:
        """The second layer's input from the observation, before the action is added."""
        return self.fc2_obs(self.ln1(torch.relu(self.fc1(obs))))

    def head(self, obs_part: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = self.ln2(torch.relu(obs_part + self.fc2_act(action)))
        return self.out(x).squeeze(-1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.head(self.observation_part(obs), action)


# -- exploration noise -----------------------------------------------------------------------


class OUNoise:
    """x <- x + theta (mu - x) dt + sigma sqrt(dt) N(0, 1), per action dimension.

    ``reset`` (every episode) draws x from the stationary distribution of this discretisation,
    variance sigma^2 dt / (1 - (1 - theta dt)^2), so that an episode of one step (a shot) is
    explored as much as a long one.
    """

    def __init__(self, dim: int, theta: float, mu: float, sigma: float, dt: float, rng):
        self.dim, self.theta, self.mu, self.sigma, self.dt, self.rng = (
            dim,
            theta,
            mu,
            sigma,
            dt,
            rng,
        )
        self.x = np.full(dim, mu)

    @property
    def stationary_std(self) -> float:
        a = 1.0 - self.theta * self.dt
        return self.sigma * np.sqrt(self.dt / (1.0 - a * a))

    def reset(self) -> None:
        self.x = self.mu + self.stationary_std * self.rng.standard_normal(self.dim)

    def __call__(self) -> np.ndarray:
        self.x = (
            self.x
            + self.theta * (self.mu - self.x) * self.dt
            + self.sigma * np.sqrt(self.dt) * self.rng.standard_normal(self.dim)
        )
        return self.x


# -- replay buffer ---------------------------------------------------------------------------


def n_step_transitions(
    reward: np.ndarray, next_obs: np.ndarray, terminated: bool, n: int, gamma: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One episode's n-step returns, as DDPG from demonstrations (Vecerik et al. 2017) uses.

    For step i: R = sum_{k<m} gamma^k r_{i+k}, the observation m steps on (m = n, or fewer at
    the episode's end), and the discount gamma^m that multiplies its value in the target, 0 when
    the episode terminated there. A time-limit truncation or a cut-off episode keeps gamma^m:
    only ``terminated`` ends a return.
    """
    length = len(reward)
    returns = np.zeros(length, np.float64)
    for k in range(min(n, length)):
        returns[: length - k] += gamma**k * reward[k:]
    last = np.minimum(np.arange(length) + n, length)  # one past the last step summed
    discount = gamma ** (last - np.arange(length)).astype(np.float64)
    if terminated:
        discount[last == length] = 0.0
    return returns.astype(np.float32), next_obs[last - 1], discount.astype(np.float32)


class ReplayBuffer:
    """Transitions in preallocated arrays; the first ``n_demo`` slots hold the demonstrations
    and are never overwritten: the agent's transitions cycle through the rest.

    A transition is (obs, action, n-step return, the observation n steps on, the discount of its
    value). ``sample`` draws ``demo_fraction`` of a batch from the demonstrations and the rest
    from the agent's part, or uniformly over both when ``demo_fraction`` is None.
    """

    FIELDS = ("obs", "action", "reward", "next_obs", "discount")

    def __init__(self, size: int, obs_dim: int, act_dim: int, demo_fraction: float | None = None):
        self.size, self.n_demo, self.count, self.cursor = size, 0, 0, 0
        self.demo_fraction = demo_fraction
        self.obs = np.zeros((size, obs_dim), np.float32)
        self.action = np.zeros((size, act_dim), np.float32)
        self.reward = np.zeros(size, np.float32)
        self.next_obs = np.zeros((size, obs_dim), np.float32)
        self.discount = np.zeros(size, np.float32)

    def add_demonstrations(self, obs, action, reward, next_obs, discount) -> None:
        n = len(reward)
        for name, value in zip(self.FIELDS, (obs, action, reward, next_obs, discount), strict=True):
            getattr(self, name)[:n] = value
        self.n_demo = self.count = self.cursor = n

    def add(self, obs, action, reward, next_obs, discount) -> None:
        """Append transitions (arrays with a leading batch axis), wrapping past the demos."""
        for j in range(len(reward)):
            i = self.cursor
            self.obs[i], self.action[i], self.reward[i] = obs[j], action[j], reward[j]
            self.next_obs[i], self.discount[i] = next_obs[j], discount[j]
            self.cursor = i + 1 if i + 1 < self.size else self.n_demo
            self.count = min(self.count + 1, self.size)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
        agent = self.count - self.n_demo
        if self.demo_fraction is None or not self.n_demo or not agent:
            idx = rng.integers(0, self.count, n)
        else:
            n_demo = round(self.demo_fraction * n)
            idx = np.concatenate(
                [
                    rng.integers(0, self.n_demo, n_demo),
                    rng.integers(self.n_demo, self.count, n - n_demo),
                ]
            )
        return tuple(getattr(self, name)[idx] for name in self.FIELDS)

    def state(self) -> dict[str, Any]:
        filled = {name: getattr(self, name)[: self.count].copy() for name in self.FIELDS}
        return {"n_demo": self.n_demo, "count": self.count, "cursor": self.cursor, **filled}

    def load(self, state: dict[str, Any]) -> None:
        self.n_demo, self.count, self.cursor = state["n_demo"], state["count"], state["cursor"]
        for name in self.FIELDS:
            getattr(self, name)[: self.count] = state[name]


def demonstration_transitions(demos, n: int, gamma: float) -> tuple[np.ndarray, ...]:
    """The demonstrations as n-step transitions, episode by episode (the cut-off last one
    bootstraps like a truncation)."""
    ends = np.flatnonzero(demos.terminated | demos.truncated) + 1
    if not len(ends) or ends[-1] != len(demos):
        ends = np.append(ends, len(demos))
    parts = []
    for start, stop in zip(np.concatenate([[0], ends[:-1]]), ends, strict=True):
        returns, after, discount = n_step_transitions(
            demos.reward[start:stop],
            demos.next_obs[start:stop],
            bool(demos.terminated[stop - 1]),
            n,
            gamma,
        )
        parts.append((demos.obs[start:stop], demos.action[start:stop], returns, after, discount))
    return tuple(np.concatenate(column) for column in zip(*parts, strict=True))


def return_ends(
    terminated: bool,
    truncated: bool,
    action: np.ndarray,
    kick_index: int | None,
    shot_in_flight: str,
) -> bool:
    """Whether an episode's last step zeroes the value after it: a termination, or with
    ``shot_in_flight`` "terminal" a time-limit cut on the step that kicked (the ball still rolling;
    the robot has no decision left, and the kick's reward is the shot's whole outcome)."""
    kicked = kick_index is not None and action[kick_index] > 0
    return terminated or (truncated and kicked and shot_in_flight == "terminal")


# -- the learner -----------------------------------------------------------------------------


def td_target(reward, discount, next_q):
    """R + discount Q'(s', mu'(s')), the discount being gamma^n, or 0 where the episode
    terminated (a time-limit truncation still bootstraps; see ``n_step_transitions``)."""
    return reward + discount * next_q


class Learner:
    """Actor, critic(s), their targets and optimisers, and one update.

    DDPG is the case of one critic, no target smoothing and no delay (Stable-Baselines3 defines
    it so); ``critics = 2``, ``target_noise > 0`` and ``policy_delay > 1`` give TD3 (Fujimoto et
    al. 2018): the target takes the minimum of the target critics at the target actor's action
    plus clipped Gaussian noise, and the actor (and the targets) step every ``policy_delay``-th
    update, guided by the first critic.
    """

    def __init__(self, config: DdpgConfig, obs_dim: int, act_dim: int):
        torch.manual_seed(config.seed)
        # The construction order keeps a one-critic learner's initial weights as they were.
        self.actor, self.critic = Actor(obs_dim, act_dim), Critic(obs_dim, act_dim)
        self.actor_target, self.critic_target = Actor(obs_dim, act_dim), Critic(obs_dim, act_dim)
        self.critics, self.critic_targets = [self.critic], [self.critic_target]
        for _ in range(config.critics - 1):
            self.critics.append(Critic(obs_dim, act_dim))
            self.critic_targets.append(Critic(obs_dim, act_dim))
        self.actor_target.load_state_dict(self.actor.state_dict())
        for critic, target in zip(self.critics, self.critic_targets, strict=True):
            target.load_state_dict(critic.state_dict())
        for target in (self.actor_target, *self.critic_targets):
            for p in target.parameters():
                p.requires_grad_(False)
        self._actor_params = list(self.actor.parameters())
        self._critic_params = [p for c in self.critics for p in c.parameters()]
        self.actor_opt = torch.optim.Adam(self._actor_params, config.actor_lr, fused=True)
        self.critic_opt = torch.optim.Adam(self._critic_params, config.critic_lr, fused=True)
        self.tau = config.tau
        self.target_noise, self.target_noise_clip = config.target_noise, config.target_noise_clip
        self.policy_delay, self.updates = config.policy_delay, 0
        self.noise_generator = torch.Generator().manual_seed(config.seed)
        self._online = [*self.actor.parameters(), *self._critic_params]
        self._target = [
            *self.actor_target.parameters(),
            *(p for c in self.critic_targets for p in c.parameters()),
        ]
        self.critic_loss_sum, self.critic_loss_count = 0.0, 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.actor(torch.from_numpy(obs[None])).numpy()[0]

    def target_q(self, next_obs: torch.Tensor) -> torch.Tensor:
        """min over the target critics of Q'(s', mu'(s') + clipped noise); no noise for DDPG."""
        next_action = self.actor_target(next_obs)
        if self.target_noise > 0:
            noise = torch.randn(next_action.shape, generator=self.noise_generator)
            clip = self.target_noise_clip
            noise = (noise * self.target_noise).clamp(-clip, clip)
            next_action = (next_action + noise).clamp(-1.0, 1.0)
        values = [target(next_obs, next_action) for target in self.critic_targets]
        return values[0] if len(values) == 1 else torch.stack(values).amin(0)

    def update(self, batch: tuple[np.ndarray, ...]) -> None:
        """One step of the critics and (every ``policy_delay``-th update) of the actor and the
        targets, each gradient taken before either network moves (as OpenAI Baselines' DDPG
        does): the actor's pass reuses the first critic's observation part and differentiates
        through its action block only, a fifth of the matrix work."""
        obs, action, reward, next_obs, discount = (torch.from_numpy(b) for b in batch)
        with torch.no_grad():
            target = td_target(reward, discount, self.target_q(next_obs))
        obs_part = self.critic.observation_part(obs)
        critic_loss = nn.functional.mse_loss(self.critic.head(obs_part, action), target)
        for critic in self.critics[1:]:
            critic_loss = critic_loss + nn.functional.mse_loss(critic(obs, action), target)
        self.updates += 1
        actor_step = self.updates % self.policy_delay == 0
        critic_grads = torch.autograd.grad(critic_loss, self._critic_params)
        steps = [(self._critic_params, critic_grads, self.critic_opt)]
        if actor_step:
            actor_loss = -self.critic.head(obs_part.detach(), self.actor(obs)).mean()
            actor_grads = torch.autograd.grad(actor_loss, self._actor_params)
            steps.append((self._actor_params, actor_grads, self.actor_opt))
        for params, grads, _ in steps:
            for p, g in zip(params, grads, strict=True):
                p.grad = g
        for _, _, opt in steps:
            opt.step()
        if actor_step:
            with torch.no_grad():
                torch._foreach_lerp_(self._target, self._online, self.tau)
        self.critic_loss_sum += float(critic_loss.detach()) / len(self.critics)
        self.critic_loss_count += 1

    def q(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        """The first critic's Q(s, a) for a batch (diagnostics only)."""
        with torch.no_grad():
            return self.critic(torch.from_numpy(obs), torch.from_numpy(action)).numpy()

    def take_critic_loss(self) -> float:
        """The mean critic loss (per critic) since the last call; NaN before any update."""
        mean = self.critic_loss_sum / self.critic_loss_count if self.critic_loss_count else np.nan
        self.critic_loss_sum, self.critic_loss_count = 0.0, 0
        return float(mean)

    def state(self) -> dict[str, Any]:
        state = {
            name: getattr(self, name).state_dict()
            for name in ("actor", "actor_target", "actor_opt", "critic_opt")
        }
        state["critics"] = [c.state_dict() for c in self.critics]
        state["critic_targets"] = [c.state_dict() for c in self.critic_targets]
        state["noise_generator"] = self.noise_generator.get_state()
        state["counters"] = (self.updates, self.critic_loss_sum, self.critic_loss_count)
        return state

    def load(self, state: dict[str, Any]) -> None:
        for name in ("actor", "actor_target", "actor_opt", "critic_opt"):
            getattr(self, name).load_state_dict(state[name])
        for nets, saved in ((self.critics, "critics"), (self.critic_targets, "critic_targets")):
            for net, value in zip(nets, state[saved], strict=True):
                net.load_state_dict(value)
        self.noise_generator.set_state(state["noise_generator"])
        self.updates, self.critic_loss_sum, self.critic_loss_count = state["counters"]

    def actor_arrays(self) -> dict[str, np.ndarray]:
        return {k: v.detach().numpy().copy() for k, v in self.actor.state_dict().items()}


def input_scale(config: DdpgConfig) -> np.ndarray | None:
    """What the networks divide each observation by (None: they read it raw)."""
    if config.obs_scale == "raw":
        return None
    return np.asarray(skill_spec(config.skill).obs_scales, np.float32)


def save_actor(path: Path, learner: Learner, config: DdpgConfig, step: int) -> None:
    """The actor's weights with what a controller needs to act as in training (skill, kick,
    the input scale)."""
    arrays = learner.actor_arrays()
    meta = {"skill": np.array(config.skill), "kick": np.array(config.kick)}
    if (scale := input_scale(config)) is not None:
        meta["obs_scale"] = scale
    write_atomic(path, lambda p: np.savez_compressed(p, step=np.array(step), **meta, **arrays))


def choose_actor(run: Path, config: DdpgConfig, show: bool = True) -> dict[str, Any]:
    """Play every snapshot of the run on the validation episodes; the one with the most
    successes (the later of equals) becomes the run's actor. Written to ``validation.json``."""
    episodes = list(enumerate(train_validation_seeds(config.validation_episodes)))
    successes = {}
    for path in sorted((run / SNAPSHOTS).glob("step*.npz")):
        records = run_episodes(
            config.skill, config.profile, load_actor(path, config.skill), episodes
        )
        successes[path.name] = sum(bool(r["success"]) for r in records)
        if show:
            print(f"validation: {path.name} {successes[path.name]}/{len(episodes)}", flush=True)
    chosen = max(successes, key=lambda name: (successes[name], name))
    data = (run / SNAPSHOTS / chosen).read_bytes()
    write_atomic(run / ACTOR, lambda p: Path(p).write_bytes(data))
    result = {"episodes": len(episodes), "successes": successes, "chosen": chosen}
    write_text_atomic(run / VALIDATION, json.dumps(result, indent=1) + "\n")
    return result


# -- critic diagnostics ----------------------------------------------------------------------

DIAGNOSTICS_HEADER = [
    "step",
    "probe",
    "critic_loss",
    "q_actor",
    "q_kick_off",
    "q_full_kick",
    "full_kick_preferred",
    "actor_kick",
]


def probe_states(skill: str, profile: str) -> dict[str, np.ndarray]:
    """The diagnostics' fixed states: the starts of the first validation episodes (``start``)
    and, where the skill has demonstrations, the demonstrations' start on the same seeds
    (``aimed``: turn-and-shoot facing the goal, go-to-ball with the ball straight ahead)."""
    env = skill_class(skill)(profile=profile)
    seeds = train_validation_seeds(PROBE_STATES)
    probes = {"start": np.array([env.reset(seed=s)[0] for s in seeds])}
    if skill_spec(skill).demo_action is not None:
        probes["aimed"] = np.array([env.reset(seed=s, options={"demo": True})[0] for s in seeds])
    return probes


def critic_diagnostics(
    learner: Learner, probes: dict[str, np.ndarray], kick_index: int | None, step: int
) -> list[dict[str, Any]]:
    """One row per probe set: the mean critic loss since the last row, the mean Q at the actor's
    action, and for a skill that kicks the mean Q with the actor's kick replaced by "off" (-1)
    and by a full kick (+1), the share of states where the full kick scores higher, and the
    actor's mean kick output (weak kicks, 0 < a << 1, stop short of the goal)."""
    loss = learner.take_critic_loss()
    rows = []
    for name, obs in probes.items():
        with torch.no_grad():
            action = learner.actor(torch.from_numpy(obs)).numpy()
        row = {"step": step, "probe": name, "critic_loss": f"{loss:.6g}"}
        row["q_actor"] = f"{learner.q(obs, action).mean():.6g}"
        row.update(q_kick_off="", q_full_kick="", full_kick_preferred="", actor_kick="")
        if kick_index is not None:
            off, full = action.copy(), action.copy()
            off[:, kick_index], full[:, kick_index] = -1.0, 1.0
            q_off, q_full = learner.q(obs, off), learner.q(obs, full)
            row["q_kick_off"] = f"{q_off.mean():.6g}"
            row["q_full_kick"] = f"{q_full.mean():.6g}"
            row["full_kick_preferred"] = f"{np.mean(q_full > q_off):.4f}"
            row["actor_kick"] = f"{action[:, kick_index].mean():.4f}"
        rows.append(row)
    return rows


def write_diagnostics(run: Path, rows: list[dict[str, Any]]) -> None:
    text = csv_text(DIAGNOSTICS_HEADER, ([r[h] for h in DIAGNOSTICS_HEADER] for r in rows))
    write_text_atomic(run / DIAGNOSTICS, text)


# -- the loop --------------------------------------------------------------------------------


def train(config: DdpgConfig, run: Path, resume: bool = False, show: bool = True) -> dict[str, Any]:
    """Run (or resume) a training into the folder ``run``."""
    torch.set_num_threads(1)  # two one-thread runs side by side use the cores best
    config = config.resolved()
    key = asdict(config)
    env = skill_class(config.skill)(profile=config.profile)
    if config.randomise:
        env.randomise(Randomisation(), config.seed)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    kick_index = type(env).kick_index
    family = config.family
    scale = input_scale(config)

    def seen(obs: np.ndarray) -> np.ndarray:
        """The observation as the networks read it."""
        return obs if scale is None else (obs / scale).astype(np.float32)

    probes = {name: seen(obs) for name, obs in probe_states(config.skill, config.profile).items()}
    learner = Learner(config, obs_dim, act_dim)
    buffer = ReplayBuffer(config.buffer_size, obs_dim, act_dim, config.demo_fraction)
    rng = np.random.default_rng([config.seed, 1])
    noise = OUNoise(act_dim, config.ou_theta, config.ou_mu, config.ou_sigma, config.ou_dt, rng)
    counters = {"step": 0, "episode": 0}
    rows: list[dict[str, Any]] = []
    diagnostics: list[dict[str, Any]] = []
    if resume:
        state = load_checkpoint(run, family, key)
        learner.load(state["learner"])
        buffer.load(state["buffer"])
        rng.bit_generator.state = state["rng"]
        counters, rows = state["counters"], state["rows"]
        diagnostics = state["diagnostics"]
        write_log(run, LOG_HEADER, rows)
        write_diagnostics(run, diagnostics)
    else:
        prepare_new_run(run)
        write_text_atomic(run / CONFIG, json.dumps({**key, "family": family}, indent=1) + "\n")
        if config.demonstrations:
            if config.demo_source == "paper":
                demos = generate_demonstrations(config.skill, config.demonstrations, config.profile)
            else:
                demos = record_controller(
                    config.skill,
                    make_handcoded(config.skill),
                    config.demonstrations,
                    config.profile,
                )
            demos = dataclasses.replace(demos, obs=seen(demos.obs), next_obs=seen(demos.next_obs))
            buffer.add_demonstrations(
                *demonstration_transitions(demos, config.n_step, config.gamma)
            )
    (run / SNAPSHOTS).mkdir(exist_ok=True)

    def episode_seed() -> int:
        return int(rng.integers(0, TRAIN_VALIDATION_BASE))

    progress = Progress(
        config.total_steps,
        f"{family} {config.skill} seed {config.seed}",
        "step",
        done=counters["step"],
        piped_lines=show,
    )
    progress.enabled &= show
    start = time.perf_counter()
    obs = seen(env.reset(seed=episode_seed())[0])
    noise.reset()
    episode: list[tuple] = []
    # The first checkpoint comes early, so that a run killed in its first minutes resumes.
    first = min(config.checkpoint_every, EARLY_CHECKPOINT_STEPS)
    ep_return, next_checkpoint = 0.0, counters["step"] + first
    while counters["step"] < config.total_steps:
        if counters["step"] < config.random_steps:
            action = rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)
        else:
            action = np.clip(learner.act(obs) + noise(), -1.0, 1.0).astype(np.float32)
        next_obs, reward, terminated, truncated, info = env.step(
            sent_action(action, kick_index, config.kick)
        )
        next_obs = seen(next_obs)
        episode.append((obs, action, reward, next_obs))
        counters["step"] += 1
        ep_return += reward
        if counters["step"] > config.learning_starts and buffer.count:
            learner.update(buffer.sample(rng, config.batch_size))
        step = counters["step"]
        if step % config.snapshot_every == 0 or step == config.total_steps:
            save_actor(run / SNAPSHOTS / f"step{step:08d}.npz", learner, config, step)
        if step % config.diagnostics_every == 0:
            diagnostics += critic_diagnostics(learner, probes, kick_index, step)
        if terminated or truncated:
            ends = return_ends(terminated, truncated, action, kick_index, config.shot_in_flight)
            # An episode enters the buffer whole: its n-step returns need all its rewards.
            ep_obs, ep_action, ep_reward, ep_next = (
                np.array(c) for c in zip(*episode, strict=True)
            )
            buffer.add(
                ep_obs,
                ep_action,
                *n_step_transitions(ep_reward, ep_next, ends, config.n_step, config.gamma),
            )
            counters["episode"] += 1
            rows.append(
                {
                    "episode": counters["episode"],
                    "step": step,
                    "return": f"{ep_return:.4f}",
                    "success": bool(info["success"]),
                    "length": len(episode),
                    "end_reason": info["end_reason"],
                    "wall_s": f"{time.perf_counter() - start:.1f}",
                }
            )
            episode, ep_return = [], 0.0
            if step >= next_checkpoint or step >= config.total_steps:
                # Between episodes: a resumed run starts the next episode exactly as this one.
                state = {
                    "learner": learner.state(),
                    "buffer": buffer.state(),
                    "rng": rng.bit_generator.state,
                    "counters": dict(counters),
                    "rows": rows,
                    "diagnostics": diagnostics,
                }
                save_checkpoint(run, family, key, state)
                write_log(run, LOG_HEADER, rows)
                write_diagnostics(run, diagnostics)
                next_checkpoint = step + config.checkpoint_every
            obs = seen(env.reset(seed=episode_seed())[0])
            noise.reset()
            recent = [r["success"] for r in rows[-100:]]
            progress.advance(
                0, f"episodes {counters['episode']} success {np.mean(recent):.2f} (last 100)"
            )
        else:
            obs = next_obs
        progress.advance(1)
    progress.close()
    write_log(run, LOG_HEADER, rows)
    write_diagnostics(run, diagnostics)
    chosen = choose_actor(run, config, show)["chosen"]
    write_curve(run, config, show)
    return {"steps": counters["step"], "episodes": counters["episode"], "chosen": chosen}


CURVE_HEADER = ["step", "episodes", "successes", "success_rate"]


def write_curve(run: Path, config: DdpgConfig, show: bool = True) -> Path:
    """Fig. 4's points of this run, measured as the run ends so that its snapshots need not
    ship: every snapshot on the first 100 evaluation episodes (paper §IV-A). The curve only
    shows the training; the actor was chosen on validation seeds before it is measured."""
    episodes = list(enumerate(eval_seeds(config.curve_episodes)))
    snapshots = sorted((run / SNAPSHOTS).glob("step*.npz")) if episodes else []
    rows = []
    for path in snapshots:
        records = run_episodes(
            config.skill, config.profile, load_actor(path, config.skill), episodes
        )
        k = sum(bool(r["success"]) for r in records)
        step = int(path.stem.removeprefix("step"))
        rows.append([step, len(records), k, f"{k / len(records):.4f}"])
        if show:
            print(f"curve: {path.name} {k}/{len(records)} evaluation episodes", flush=True)
    write_text_atomic(run / CURVE, csv_text(CURVE_HEADER, rows))
    return run / CURVE


def train_run(config: DdpgConfig, run: Path, resume: bool = False, workers: int = 1) -> str:
    """The DDPG and TD3 families' trainer (``baselines.family.Family.trainer``): one run on one
    thread (``workers`` is unused), its summary line."""
    config = config.resolved()
    result = train(config, run, resume=resume)
    return (
        f"{config.family} {config.skill} seed {config.seed}: {result['steps']} steps, "
        f"{result['episodes']} episodes -> {run}; its actor: {result['chosen']} (the "
        f"most successful snapshot on {config.validation_episodes} training-seed episodes)"
    )

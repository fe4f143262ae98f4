"""Soft Actor-Critic's networks and update (Haarnoja et al. 2018, "Soft Actor-Critic
Algorithms and Applications": twin critics, a tanh-squashed Gaussian actor and automatic
entropy tuning), behind the interface the TD3 loop drives (``baselines.actor_critic.train``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from torch import nn

from baselines.actor_critic.adam import AdamStep
from baselines.actor_critic.learner import CriticReadout, td_target
from baselines.actor_critic.networks import Critic, final_layer
from baselines.sac.config import SacConfig


class GaussianActor(nn.Module):
    """obs -> 300 (ReLU, LayerNorm) -> 400 (ReLU, LayerNorm) -> a Gaussian over the action
    before its tanh: the mean (``out``, named as TD3's action layer so that its deterministic
    action ships in the same file format) and the log standard deviation (``log_std``)."""

    def __init__(self, obs_dim: int, act_dim: int, log_std_min: float, log_std_max: float):
        super().__init__()
        self.fc1, self.ln1 = nn.Linear(obs_dim, 300), nn.LayerNorm(300)
        self.fc2, self.ln2 = nn.Linear(300, 400), nn.LayerNorm(400)
        self.out = final_layer(400, act_dim)
        self.log_std = final_layer(400, act_dim)
        self.log_std_min, self.log_std_max = log_std_min, log_std_max

    def _features(self, obs: torch.Tensor) -> torch.Tensor:
        x = self.ln1(torch.relu(self.fc1(obs)))
        return self.ln2(torch.relu(self.fc2(x)))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic action, tanh of the mean (what SAC papers evaluate)."""
        return torch.tanh(self.out(self._features(obs)))

    def sample(
        self, obs: torch.Tensor, generator: torch.Generator
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised draw and its log-probability under the squashed Gaussian."""
        x = self._features(obs)
        mean = self.out(x)
        log_std = self.log_std(x).clamp(self.log_std_min, self.log_std_max)
        std = log_std.exp()
        eps = torch.randn(mean.shape, generator=generator)
        u = mean + std * eps
        action = torch.tanh(u)
        gauss = -0.5 * eps.pow(2) - log_std - 0.5 * math.log(2 * math.pi)
        # log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)), stable for large |u|
        squash = 2.0 * (math.log(2.0) - u - nn.functional.softplus(-2.0 * u))
        return action, (gauss - squash).sum(-1)


class SacLearner(CriticReadout):
    """The actor, two critics, their targets (the critics' only: SAC has no target actor), the
    temperature, their optimisers, and one update."""

    def __init__(self, config: SacConfig, obs_dim: int, act_dim: int):
        torch.manual_seed(config.seed)
        self.actor = GaussianActor(obs_dim, act_dim, config.log_std_min, config.log_std_max)
        self.critics = [Critic(obs_dim, act_dim) for _ in range(config.critics)]
        self.critic_targets = [Critic(obs_dim, act_dim) for _ in range(config.critics)]
        self.critic = self.critics[0]  # what the diagnostics read
        for critic, target in zip(self.critics, self.critic_targets, strict=True):
            target.load_state_dict(critic.state_dict())
            for p in target.parameters():
                p.requires_grad_(False)
        self._actor_params = list(self.actor.parameters())
        self._critic_params = [p for c in self.critics for p in c.parameters()]
        self.log_alpha = torch.tensor(math.log(config.initial_alpha), requires_grad=True)
        self.target_entropy = (
            -float(act_dim) if config.target_entropy is None else config.target_entropy
        )
        # fused: one kernel per optimiser step instead of a loop of small ones (as TD3's)
        self.actor_opt = torch.optim.Adam(self._actor_params, config.actor_lr, fused=True)
        self.critic_opt = torch.optim.Adam(self._critic_params, config.critic_lr, fused=True)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], config.alpha_lr, fused=True)
        self.steps = [AdamStep(o) for o in self._optimisers()]
        self.tau = config.tau
        self.generator = torch.Generator().manual_seed(config.seed)
        self._online = list(self._critic_params)
        self._target = [p for c in self.critic_targets for p in c.parameters()]
        self.updates, self.critic_loss_sum, self.critic_loss_count = 0, 0.0, 0

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.detach().exp())

    def act(self, obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.actor(torch.from_numpy(obs[None])).numpy()[0]

    def explore(self, obs: np.ndarray, noise) -> np.ndarray:
        """A draw from the policy (SAC explores by its own randomness; ``noise`` is unused)."""
        with torch.no_grad():
            action, _ = self.actor.sample(torch.from_numpy(obs[None]), self.generator)
        return action.numpy()[0].astype(np.float32)

    def _min_q(self, critics: list[Critic], obs: torch.Tensor, action: torch.Tensor):
        return torch.stack([c(obs, action) for c in critics]).amin(0)

    def _min_q_of_actions(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """min_i Q_i(s, a) differentiable in ``a`` only: each critic's observation part is
        taken without a graph (the actor's gradient never flows through it), the same values
        as ``_min_q`` bit for bit at a fraction of its bookkeeping."""
        with torch.no_grad():
            parts = [c.observation_part(obs) for c in self.critics]
        return torch.stack(
            [c.head(p, action) for c, p in zip(self.critics, parts, strict=True)]
        ).amin(0)

    def update(self, batch: tuple[np.ndarray, ...]) -> dict[str, float]:
        """One step of the critics, then the actor, then the temperature, then the targets;
        answers the losses, the temperature this update used and the policy's entropy (the
        batch's mean of -log pi)."""
        obs, action, reward, next_obs, discount = (torch.from_numpy(b) for b in batch)
        alpha = self.log_alpha.detach().exp()
        with torch.no_grad():
            next_action, next_logp = self.actor.sample(next_obs, self.generator)
            soft_q = self._min_q(self.critic_targets, next_obs, next_action) - alpha * next_logp
            target = td_target(reward, discount, soft_q)
        critic_loss = sum(nn.functional.mse_loss(c(obs, action), target) for c in self.critics)
        actor_step, critic_step, alpha_step = self.steps
        critic_step(torch.autograd.grad(critic_loss, self._critic_params))

        pi_action, logp = self.actor.sample(obs, self.generator)
        actor_loss = (alpha * logp - self._min_q_of_actions(obs, pi_action)).mean()
        actor_step(torch.autograd.grad(actor_loss, self._actor_params))

        alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
        alpha_step(torch.autograd.grad(alpha_loss, [self.log_alpha]))
        with torch.no_grad():
            torch._foreach_lerp_(self._target, self._online, self.tau)
        self.updates += 1
        losses = {
            "critic_loss": float(critic_loss.detach()) / len(self.critics),
            "actor_loss": float(actor_loss.detach()),
            "ent_coef": float(alpha),
            "ent_coef_loss": float(alpha_loss.detach()),
            "entropy": -float(logp.detach().mean()),
        }
        self.critic_loss_sum += losses["critic_loss"]
        self.critic_loss_count += 1
        return losses

    def state(self) -> dict[str, Any]:
        return {
            "actor": self.actor.state_dict(),
            "critics": [c.state_dict() for c in self.critics],
            "critic_targets": [c.state_dict() for c in self.critic_targets],
            "log_alpha": self.log_alpha.detach().clone(),
            "optimisers": [
                o.state_dict() for o in (self.actor_opt, self.critic_opt, self.alpha_opt)
            ],
            "generator": self.generator.get_state(),
            "counters": (self.updates, self.critic_loss_sum, self.critic_loss_count),
        }

    def load(self, state: dict[str, Any]) -> None:
        self.actor.load_state_dict(state["actor"])
        for nets, saved in ((self.critics, "critics"), (self.critic_targets, "critic_targets")):
            for net, value in zip(nets, state[saved], strict=True):
                net.load_state_dict(value)
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        for opt, saved in zip(self._optimisers(), state["optimisers"], strict=True):
            opt.load_state_dict(saved)
        for step in self.steps:
            step.forget_state()
        self.generator.set_state(state["generator"])
        self.updates, self.critic_loss_sum, self.critic_loss_count = state["counters"]

    def _optimisers(self) -> tuple[torch.optim.Optimizer, ...]:
        return self.actor_opt, self.critic_opt, self.alpha_opt

    def actor_arrays(self) -> dict[str, np.ndarray]:
        """The actor's weights, and the clamp of its log standard deviation (what the sampled
        controller needs to draw as the actor did)."""
        arrays = {k: v.detach().numpy().copy() for k, v in self.actor.state_dict().items()}
        arrays["log_std_bounds"] = np.array([self.actor.log_std_min, self.actor.log_std_max])
        return arrays

"""One update of the actor and critic(s): TD3 (Fujimoto et al. 2018) in general, DDPG as its
case of one critic, no target smoothing and no delay."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from baselines.actor_critic.adam import AdamStep
from baselines.actor_critic.config import ActorCriticConfig
from baselines.actor_critic.networks import Actor, Critic


def td_target(reward, discount, next_q):
    """R + discount Q'(s', mu'(s')), the discount being gamma^n, or 0 where the episode
    terminated (a time-limit truncation still bootstraps; see ``n_step_transitions``)."""
    return reward + discount * next_q


class CriticReadout:
    """What the critic diagnostics read of a learner: its first critic (``critic``) and the
    critic loss it sums over its updates (``critic_loss_sum``, ``critic_loss_count``)."""

    def q(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        """The first critic's Q(s, a) for a batch (diagnostics only)."""
        with torch.no_grad():
            return self.critic(torch.from_numpy(obs), torch.from_numpy(action)).numpy()

    def take_critic_loss(self) -> float:
        """The mean critic loss (per critic) since the last call; NaN before any update."""
        mean = self.critic_loss_sum / self.critic_loss_count if self.critic_loss_count else np.nan
        self.critic_loss_sum, self.critic_loss_count = 0.0, 0
        return float(mean)


class Learner(CriticReadout):
    """Actor, critic(s), their targets and optimisers, and one update.

    DDPG is the case of one critic, no target smoothing and no delay (Stable-Baselines3 defines
    it so); ``critics = 2``, ``target_noise > 0`` and ``policy_delay > 1`` give TD3 (Fujimoto et
    al. 2018): the target takes the minimum of the target critics at the target actor's action
    plus clipped Gaussian noise, and the actor (and the targets) step every ``policy_delay``-th
    update, guided by the first critic.
    """

    def __init__(self, config: ActorCriticConfig, obs_dim: int, act_dim: int):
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
        self.actor_step, self.critic_step = AdamStep(self.actor_opt), AdamStep(self.critic_opt)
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

    def explore(self, obs: np.ndarray, noise) -> np.ndarray:
        """The actor's action plus the exploration noise's next value, within [-1, 1]."""
        return np.clip(self.act(obs) + noise(), -1.0, 1.0).astype(np.float32)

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

    def update(self, batch: tuple[np.ndarray, ...]) -> dict[str, float]:
        """One step of the critics and (every ``policy_delay``-th update) of the actor and the
        targets, each gradient taken before either network moves (as OpenAI Baselines' DDPG
        does): the actor's pass reuses the first critic's observation part and differentiates
        through its action block only, a fifth of the matrix work. Answers its losses (the
        critics' per critic; the actor's when it stepped)."""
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
        if actor_step:
            actor_loss = -self.critic.head(obs_part.detach(), self.actor(obs)).mean()
            actor_grads = torch.autograd.grad(actor_loss, self._actor_params)
        self.critic_step(critic_grads)
        if actor_step:
            self.actor_step(actor_grads)
            with torch.no_grad():
                torch._foreach_lerp_(self._target, self._online, self.tau)
        losses = {"critic_loss": float(critic_loss.detach()) / len(self.critics)}
        if actor_step:
            losses["actor_loss"] = float(actor_loss.detach())
        self.critic_loss_sum += losses["critic_loss"]
        self.critic_loss_count += 1
        return losses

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
        self.actor_step.forget_state()
        self.critic_step.forget_state()
        for nets, saved in ((self.critics, "critics"), (self.critic_targets, "critic_targets")):
            for net, value in zip(nets, state[saved], strict=True):
                net.load_state_dict(value)
        self.noise_generator.set_state(state["noise_generator"])
        self.updates, self.critic_loss_sum, self.critic_loss_count = state["counters"]

    def actor_arrays(self) -> dict[str, np.ndarray]:
        return {k: v.detach().numpy().copy() for k, v in self.actor.state_dict().items()}

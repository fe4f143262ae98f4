"""The actor and critic networks (paper §III-B): two hidden layers of 300 and 400 units with
ReLU and LayerNorm; the critic takes the action at its second layer."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn


def final_layer(n_in: int, n_out: int) -> nn.Linear:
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
        self.out = final_layer(400, act_dim)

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
        self.out = final_layer(400, 1)

    def observation_part(self, obs: torch.Tensor) -> torch.Tensor:
        """The second layer's input from the observation, before the action is added."""
        return self.fc2_obs(self.ln1(torch.relu(self.fc1(obs))))

    def head(self, obs_part: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = self.ln2(torch.relu(obs_part + self.fc2_act(action)))
        return self.out(x).squeeze(-1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.head(self.observation_part(obs), action)

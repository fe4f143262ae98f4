"""AdamStep: a fused Adam's step on handed gradients, the optimiser's own weights bit for bit."""

import copy

import numpy as np
import pytest
import torch

from baselines.actor_critic.adam import AdamStep


def _net(seed: int) -> torch.nn.Sequential:
    torch.manual_seed(seed)
    return torch.nn.Sequential(torch.nn.Linear(5, 7), torch.nn.LayerNorm(7), torch.nn.Linear(7, 2))


def _grads(net, x):
    return torch.autograd.grad(net(x).pow(2).mean(), list(net.parameters()))


def test_adam_step_moves_the_weights_as_the_optimiser_does_through_a_reload():
    ours, theirs = _net(0), _net(0)
    ours_opt = torch.optim.Adam(ours.parameters(), 1e-2, fused=True)
    theirs_opt = torch.optim.Adam(theirs.parameters(), 1e-2, fused=True)
    step = AdamStep(ours_opt)
    xs = torch.randn(12, 4, 5, generator=torch.Generator().manual_seed(1))
    for i, x in enumerate(xs):
        step(_grads(ours, x))
        for p, g in zip(theirs.parameters(), _grads(theirs, x), strict=True):
            p.grad = g
        theirs_opt.step()
        if i == 5:  # a checkpoint's round trip replaces the optimiser's state tensors
            ours_opt.load_state_dict(copy.deepcopy(theirs_opt.state_dict()))
            step.forget_state()
        for a, b in zip(ours.parameters(), theirs.parameters(), strict=True):
            assert torch.equal(a, b), f"step {i}"
    assert ours_opt.state_dict()["state"][0]["step"] == 12


def test_adam_step_refuses_an_optimiser_it_would_step_wrongly():
    net = _net(0)
    with pytest.raises(ValueError, match="fused Adam"):
        AdamStep(torch.optim.Adam(net.parameters(), fused=False))
    with pytest.raises(ValueError, match="fused Adam"):
        AdamStep(torch.optim.Adam(net.parameters(), amsgrad=True, fused=True))


@pytest.mark.parametrize("name", ["ddpg", "td3", "sac"])
def test_a_learner_on_adam_step_trains_the_weights_of_the_optimisers_own_step(name):
    """bench-train's reference path (``optimiser.step``) and the learners' are one algorithm."""
    from benchmark.bench.training import LEARNERS, with_optimiser_steps

    config_cls, learner_cls = LEARNERS[name]
    config = config_cls(skill="turn-and-shoot", seed=3).resolved()
    ours, theirs = learner_cls(config, 10, 3), with_optimiser_steps(learner_cls(config, 10, 3))
    rng = np.random.default_rng(0)
    for _ in range(6):
        obs, next_obs = (rng.standard_normal((64, 10)).astype(np.float32) for _ in range(2))
        action = rng.uniform(-1, 1, (64, 3)).astype(np.float32)
        reward = rng.standard_normal(64).astype(np.float32)
        batch = (obs, action, reward, next_obs, np.full(64, 0.99, np.float32))
        assert ours.update(batch) == theirs.update(batch)
    for a, b in zip(ours.actor_arrays().values(), theirs.actor_arrays().values(), strict=True):
        np.testing.assert_array_equal(a, b)

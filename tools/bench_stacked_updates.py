"""Does stacking K runs' DDPG updates with torch.func raise updates per CPU-second?

K runs' networks stacked (``stack_module_state``), each update's gradients by
``vmap(grad(loss))`` and one fused Adam over the stacked weights, against K plain updates one
after another (autograd and fused Adam). Go-to-ball's shapes (400 and 300 units, batch 64), one
thread, CPU time, the best of three repeats; it prints the ratio of the two in the same process.
Run it on an idle machine (docs/performance.md, issue 51):

    python tools/bench_stacked_updates.py
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable

import torch
from torch import nn
from torch.func import functional_call, grad, stack_module_state, vmap

OBS, ACT, BATCH = 24, 4, 64
GAMMA, TAU = 0.99, 0.001
UPDATES, REPEATS = 300, 3


def critic() -> nn.Module:
    return nn.Sequential(
        nn.Linear(OBS + ACT, 400), nn.ReLU(), nn.Linear(400, 300), nn.ReLU(), nn.Linear(300, 1)
    )


def actor() -> nn.Module:
    return nn.Sequential(
        nn.Linear(OBS, 400),
        nn.ReLU(),
        nn.Linear(400, 300),
        nn.ReLU(),
        nn.Linear(300, ACT),
        nn.Tanh(),
    )


def batch() -> tuple[torch.Tensor, ...]:
    return (
        torch.randn(BATCH, OBS),
        torch.randn(BATCH, ACT),
        torch.randn(BATCH, 1),
        torch.randn(BATCH, OBS),
    )


class PlainRun:
    """One run's DDPG update as the trainers do it: autograd, fused Adam, soft targets."""

    def __init__(self) -> None:
        self.critic, self.actor = critic(), actor()
        self.critic_target = copy.deepcopy(self.critic)
        self.actor_target = copy.deepcopy(self.actor)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), 1e-3, fused=True)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), 1e-4, fused=True)

    def update(self, data: tuple[torch.Tensor, ...]) -> None:
        s, u, r, s2 = data
        with torch.no_grad():
            y = r + GAMMA * self.critic_target(torch.cat([s2, self.actor_target(s2)], 1))
        loss = ((self.critic(torch.cat([s, u], 1)) - y) ** 2).mean()
        self.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_opt.step()
        policy_loss = -self.critic(torch.cat([s, self.actor(s)], 1)).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        policy_loss.backward()
        self.actor_opt.step()
        with torch.no_grad():
            for net, target in ((self.critic, self.critic_target), (self.actor, self.actor_target)):
                torch._foreach_lerp_(list(target.parameters()), list(net.parameters()), TAU)


class StackedRuns:
    """K runs' weights stacked along a leading axis, updated by one vmapped gradient each."""

    def __init__(self, k: int) -> None:
        critics, actors = [critic() for _ in range(k)], [actor() for _ in range(k)]
        self.critic = {n: p.detach() for n, p in stack_module_state(critics)[0].items()}
        self.actor = {n: p.detach() for n, p in stack_module_state(actors)[0].items()}
        self.critic_target = {n: p.clone() for n, p in self.critic.items()}
        self.actor_target = {n: p.clone() for n, p in self.actor.items()}
        self.critic_shape = copy.deepcopy(critics[0]).to("meta")
        self.actor_shape = copy.deepcopy(actors[0]).to("meta")
        self.critic_opt = torch.optim.Adam(list(self.critic.values()), 1e-3, fused=True)
        self.actor_opt = torch.optim.Adam(list(self.actor.values()), 1e-4, fused=True)

    def _q(self, params: dict, s: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        return functional_call(self.critic_shape, params, (torch.cat([s, a], 1),))

    def _pi(self, params: dict, s: torch.Tensor) -> torch.Tensor:
        return functional_call(self.actor_shape, params, (s,))

    def update(self, data: tuple[torch.Tensor, ...]) -> None:
        def critic_loss(params, actor_target, critic_target, s, u, r, s2):
            y = r + GAMMA * self._q(critic_target, s2, self._pi(actor_target, s2))
            return ((self._q(params, s, u) - y.detach()) ** 2).mean()

        def actor_loss(params, critic_params, s):
            return -self._q(critic_params, s, self._pi(params, s)).mean()

        s, u, r, s2 = data
        grads = vmap(grad(critic_loss))(
            self.critic, self.actor_target, self.critic_target, s, u, r, s2
        )
        for name, p in self.critic.items():
            p.grad = grads[name]
        self.critic_opt.step()
        grads = vmap(grad(actor_loss))(self.actor, self.critic, s)
        for name, p in self.actor.items():
            p.grad = grads[name]
        self.actor_opt.step()
        with torch.no_grad():
            for net, target in ((self.critic, self.critic_target), (self.actor, self.actor_target)):
                torch._foreach_lerp_(list(target.values()), list(net.values()), TAU)


def cpu_seconds_per_call(fn: Callable[[], None], n: int) -> float:
    fn()  # warm up
    start = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - start) / n


def main() -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    for k in (1, 2, 4):
        plain = [PlainRun() for _ in range(k)]
        data = [batch() for _ in range(k)]
        stacked = StackedRuns(k)
        stacked_data = tuple(torch.stack(x) for x in zip(*data, strict=True))

        def plain_updates(plain=plain, data=data) -> None:
            for run, d in zip(plain, data, strict=True):
                run.update(d)

        def stacked_update(stacked=stacked, stacked_data=stacked_data) -> None:
            stacked.update(stacked_data)

        plain_s = stacked_s = float("inf")
        for _ in range(REPEATS):  # interleaved, so that drift falls on both
            plain_s = min(plain_s, cpu_seconds_per_call(plain_updates, UPDATES))
            stacked_s = min(stacked_s, cpu_seconds_per_call(stacked_update, UPDATES))
        print(
            f"K = {k}: {k} plain updates {plain_s * 1e3:.2f} ms, stacked {stacked_s * 1e3:.2f} "
            f"ms, ratio {plain_s / stacked_s:.2f}x",
            flush=True,
        )


if __name__ == "__main__":
    main()

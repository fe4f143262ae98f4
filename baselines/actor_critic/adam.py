"""Adam's step without the optimiser's per-step Python: the learners' updates are small
(batch 64, 300/400 units), and ``torch.optim.Adam.step`` spent about 0.19 ms of Python a call
(its hooks, grouping and per-parameter state look-ups) around a 0.08 ms fused kernel: 7-8 % of
a DDPG or TD3 update on one thread (docs/performance.md). ``AdamStep`` calls that same kernel on
the same tensors, so the weights are the optimiser's bit for bit, and its state stays in the
optimiser (checkpoints and ``load_state_dict`` as before)."""

from __future__ import annotations

from collections.abc import Sequence

import torch


class AdamStep:
    """Steps a ``torch.optim.Adam(..., fused=True)`` of one parameter group with the gradients
    it is handed (what ``torch.autograd.grad`` answers, in the group's order). The first step,
    and the first after ``forget_state``, goes through ``optimiser.step`` itself, which creates
    the state; later ones call ``torch._fused_adam_`` on that state directly."""

    def __init__(self, optimiser: torch.optim.Adam):
        (group,) = optimiser.param_groups
        plain = not (group["amsgrad"] or group["maximize"] or group["decoupled_weight_decay"])
        if not (group["fused"] and plain):
            raise ValueError("AdamStep steps a fused Adam without amsgrad, maximize or AdamW")
        self.optimiser, self.params = optimiser, list(group["params"])
        self._state: tuple[list[torch.Tensor], ...] | None = None

    def forget_state(self) -> None:
        """The optimiser's state was replaced (``load_state_dict``): look it up again."""
        self._state = None

    def __call__(self, grads: Sequence[torch.Tensor]) -> None:
        if self._state is None:
            for p, g in zip(self.params, grads, strict=True):
                p.grad = g
            self.optimiser.step()
            for p in self.params:
                p.grad = None  # later steps never read it
            state = [self.optimiser.state[p] for p in self.params]
            self._state = tuple([s[k] for s in state] for k in ("exp_avg", "exp_avg_sq", "step"))
            return
        (group,) = self.optimiser.param_groups
        exp_avgs, exp_avg_sqs, steps = self._state
        torch._foreach_add_(steps, 1)
        torch._fused_adam_(
            self.params,
            list(grads),
            exp_avgs,
            exp_avg_sqs,
            [],
            steps,
            amsgrad=False,
            lr=group["lr"],
            beta1=group["betas"][0],
            beta2=group["betas"][1],
            weight_decay=group["weight_decay"],
            eps=group["eps"],
            maximize=False,
            grad_scale=None,
            found_inf=None,
        )

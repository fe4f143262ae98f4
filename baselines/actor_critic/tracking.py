"""A training's TensorBoard log (``train ... --tensorboard DIR``, the optional
``tensorboard`` extra), in Stable-Baselines3's tag layout so that a dashboard made for its
runs reads ours:

- ``rollout/ep_rew_mean``, ``rollout/ep_len_mean``, ``rollout/success_rate``: the last 100
  training episodes, at each episode's end;
- ``train/critic_loss`` (per critic, as ``diagnostics.csv`` has it), ``train/actor_loss``, and
  for SAC ``train/ent_coef`` (the temperature), ``train/ent_coef_loss`` and ``train/entropy``
  (the batch's mean of -log pi): the means of the updates since the last write, every
  ``diagnostics_every`` steps (as ``diagnostics.csv``), with ``time/fps`` (steps per second
  of this process);
- ``eval/success_rate``: each snapshot's validation success, at its step, as the run measures
  it (when it saves the snapshot: ``docs/families.md``).

The x axis is the environment step. A resumed run appends to the same folder: the steps
between its checkpoint and the kill appear twice, as they were trained twice. Logging reads
what the loop computes anyway; it changes no number of the run.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np

from benchmark.core.errors import BadInput

EPISODE_WINDOW = 100  # SB3's ep_info_buffer


class Tracker:
    """Writes a run's scalars to ``folder``, the updates' means every ``every_steps``; does
    nothing when ``folder`` is None."""

    def __init__(self, folder: Path | None, every_steps: int):
        self._writer, self._every = None, every_steps
        if folder is not None:
            try:
                from torch.utils.tensorboard import SummaryWriter
            except ImportError:
                raise BadInput(
                    "--tensorboard needs the tensorboard package: pip install -e '.[tensorboard]'"
                ) from None
            self._writer = SummaryWriter(str(folder))
        self._episodes: deque[tuple[float, int, bool]] = deque(maxlen=EPISODE_WINDOW)
        self._losses: dict[str, list[float]] = {}
        self._since = (time.perf_counter(), 0)

    def episode(self, step: int, ret: float, length: int, success: bool) -> None:
        if self._writer is None:
            return
        self._episodes.append((ret, length, success))
        returns, lengths, successes = zip(*self._episodes, strict=True)
        self._writer.add_scalar("rollout/ep_rew_mean", float(np.mean(returns)), step)
        self._writer.add_scalar("rollout/ep_len_mean", float(np.mean(lengths)), step)
        self._writer.add_scalar("rollout/success_rate", float(np.mean(successes)), step)

    def update(self, step: int, losses: dict[str, float]) -> None:
        if self._writer is None:
            return
        for name, value in losses.items():
            self._losses.setdefault(name, []).append(value)
        if step % self._every:
            return
        for name, values in self._losses.items():
            self._writer.add_scalar(f"train/{name}", float(np.mean(values)), step)
        self._losses = {}
        start, start_step = self._since
        now = time.perf_counter()
        if step > start_step and now > start:
            self._writer.add_scalar("time/fps", (step - start_step) / (now - start), step)
        self._since = (now, step)

    def validated(self, step: int, success_rate: float) -> None:
        if self._writer is not None:
            self._writer.add_scalar("eval/success_rate", success_rate, step)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()

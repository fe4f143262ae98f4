"""The DDPG and TD3 families' controller: the trained actor as a NumPy forward pass (no torch).

The actor (paper §IV-A): two hidden layers of 300 and 400 units, each a linear layer, ReLU,
then layer normalisation; a tanh output. Its weights ship as ``actor.npz`` (``actor_file``);
evaluation is deterministic (no exploration noise) and batched.

The same on every CPU: a matrix product's summation order is the BLAS kernel's, and the kernel
is chosen by the CPU (AVX-512 or AVX2 on x86-64, NEON on arm64). In float32 two orders differ
in about one output in four, by up to 1e-8, and the learned policies are chaotic enough that
such a change flips about 15 % of episode outcomes. So the forward pass runs in float64 (the
float32 weights and inputs convert exactly) and rounds to float32 once, at the output: two
summation orders then differ by about 1e-16, far below float32's step (6e-8 near 1), and the
rounded actions agree unless an output lies within that distance of a rounding boundary.
``tests/test_same_numbers.py`` checks every shipped actor against split sums and an einsum
(other summation orders, the second without BLAS) on 10,000 observations, bit for bit. Float64
costs about 1.6x float32's time per forward pass.
"""

from __future__ import annotations

import lzma
import zipfile
from pathlib import Path

import numpy as np

from baselines.actor_critic.actor_file import read_actor_file
from benchmark.core.errors import BadInput
from benchmark.skills import skill_spec

LAYER_NORM_EPS = 1e-5  # torch.nn.LayerNorm's default
ROWS = 32  # the block the actor is evaluated in (the harness batch)
# A batch's last, shorter block is padded to a multiple of this, not to ROWS: a play's stage
# or a batch's tail often holds a few rows, and a 32-row block costs 32 rows' work. With
# OpenBLAS's Haswell kernel every even block height gives each row the float64 sums of a
# 32-row block bit for bit (an odd one does not); on any kernel, float64 keeps the float32
# actions equal (module docstring; tests/test_same_numbers.py).
LAST_BLOCK_ROWS = 8
COMPUTE = np.float64  # the forward pass's precision; actions are float32 (module docstring)
ACTOR_KEYS = (
    "fc1.weight",
    "fc1.bias",
    "ln1.weight",
    "ln1.bias",
    "fc2.weight",
    "fc2.bias",
    "ln2.weight",
    "ln2.bias",
    "out.weight",
    "out.bias",
)


def sent_action(action: np.ndarray, kick_index: int | None, kick: str) -> np.ndarray:
    """The action a controller sends for the actor's output: as it is, or with ``kick`` "full"
    any kick output > 0 raised to +1 (a full-speed kick); one action or a batch."""
    if kick != "full" or kick_index is None:
        return action
    out = np.array(action, dtype=np.float32, copy=True)
    fired = out[..., kick_index] > 0.0
    out[..., kick_index] = np.where(fired, np.float32(1.0), out[..., kick_index])
    return out


def _layer_norm(x: np.ndarray, weight: np.ndarray, bias: np.ndarray) -> np.ndarray:
    # x.mean and x.var's arithmetic, step for step (NumPy's _methods), with the mean and the
    # deviations computed once: a third of the layer's time at a 32-row block
    n = x.shape[-1]
    deviation = x - np.add.reduce(x, axis=-1, keepdims=True) / n
    var = np.add.reduce(deviation * deviation, axis=-1, keepdims=True) / n
    return deviation / np.sqrt(var + LAYER_NORM_EPS) * weight + bias


class ActorPolicy:
    """A shipped DDPG actor: memoryless, deterministic, batched."""

    batchable = True

    def __init__(
        self,
        skill: str,
        weights: dict[str, np.ndarray],
        kick: str = "continuous",
        obs_scale: np.ndarray | None = None,
    ):
        missing = [k for k in ACTOR_KEYS if k not in weights]
        if missing:
            raise ValueError(f"actor weights lack {', '.join(missing)}")
        self.skill, self.kick = skill, kick
        self.obs_scale = None if obs_scale is None else np.asarray(obs_scale, np.float32)
        spec = skill_spec(skill)
        self._kick_index = spec.kick_index
        self.w = {k: np.asarray(weights[k], dtype=np.float32) for k in ACTOR_KEYS}
        self._w64 = {k: v.astype(COMPUTE) for k, v in self.w.items()}
        for k in ("fc1.weight", "fc2.weight", "out.weight"):  # x @ W.T reads W.T contiguous
            self._w64[k] = np.ascontiguousarray(self._w64[k].T)
        if self.w["fc1.weight"].shape[1] != spec.obs_dim:
            raise ValueError(
                f"the actor reads {self.w['fc1.weight'].shape[1]} inputs, not "
                f"{skill}'s {spec.obs_dim}"
            )
        if self.w["out.weight"].shape[0] != spec.action_dim:
            raise ValueError(f"the actor has {self.w['out.weight'].shape[0]} outputs")

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions for one observation or a batch; each row's answer is bit-identical whatever
        else is in the batch, so an episode depends on its seed alone."""
        x = np.asarray(obs, dtype=np.float32)
        if self.obs_scale is not None:  # the inputs as the actor was trained on them
            x = (x / self.obs_scale).astype(np.float32)
        single = x.ndim == 1
        rows = x[None] if single else x
        out = np.empty((len(rows), self.w["out.weight"].shape[0]), np.float32)
        # BLAS picks its kernels by the matrix shape too: blocks of ROWS rows (the last
        # zero-padded to LAST_BLOCK_ROWS's multiple) keep few kernels for every batch size.
        # One observation (one decision at a time) goes alone: in float64 another kernel's
        # summation order changes no float32 action (the module docstring;
        # tests/test_same_numbers.py holds the paths to each other), at a 32nd of the work.
        for start, n, block in padded_blocks(rows, 1 if single else ROWS):
            out[start : start + n] = self._forward(block)[:n]
        out = sent_action(out, self._kick_index, self.kick)
        return out[0] if single else out

    def _forward(self, x: np.ndarray) -> np.ndarray:
        return actor_forward(self._w64, x, lambda a, w_t: a @ w_t).astype(np.float32)


def padded_blocks(rows: np.ndarray, size: int):
    """``rows`` in blocks of ``size``, the last zero-padded to a multiple of ``LAST_BLOCK_ROWS``
    rows (at most ``size``), in the forward pass's precision: (first row, rows in the block,
    block)."""
    for start in range(0, len(rows), size):
        part = rows[start : start + size]
        height = min(size, -(-len(part) // LAST_BLOCK_ROWS) * LAST_BLOCK_ROWS)
        block = np.zeros((height, rows.shape[1]), COMPUTE)
        block[: len(part)] = part
        yield start, len(part), block


def actor_features(w: dict[str, np.ndarray], x: np.ndarray, product) -> np.ndarray:
    """The actor's two hidden layers on ``x`` in ``x``'s precision; ``product(a, w_t)`` is
    ``a @ w_t`` for the transposed weights (a test passes another summation order)."""
    x = np.maximum(product(x, w["fc1.weight"]) + w["fc1.bias"], 0.0)
    x = _layer_norm(x, w["ln1.weight"], w["ln1.bias"])
    x = np.maximum(product(x, w["fc2.weight"]) + w["fc2.bias"], 0.0)
    return _layer_norm(x, w["ln2.weight"], w["ln2.bias"])


def actor_forward(w: dict[str, np.ndarray], x: np.ndarray, product) -> np.ndarray:
    """The actor's action on ``x``: tanh of its output layer on its features."""
    return np.tanh(product(actor_features(w, x, product), w["out.weight"]) + w["out.bias"])


def load_actor(path: str | Path, skill: str) -> ActorPolicy:
    """An ``actor.npz`` written by the trainer; BadInput for anything else."""
    path = Path(path)
    if not path.is_file():
        raise BadInput(f"no actor file at {path}")
    try:
        weights = read_actor_file(path)
        trained_for = str(weights["skill"]) if "skill" in weights else None
        # Actors written before the kick option existed kicked as they output.
        kick = str(weights["kick"]) if "kick" in weights else "continuous"
        obs_scale = weights.get("obs_scale")
        if trained_for is not None and trained_for != skill:
            raise BadInput(f"{path}: a {trained_for} actor, not {skill}")
        return ActorPolicy(skill, weights, kick, obs_scale)
    except BadInput:
        raise
    except (ValueError, KeyError, OSError, EOFError, zipfile.BadZipFile, lzma.LZMAError) as err:
        raise BadInput(f"{path}: not an actor file ({type(err).__name__})") from None

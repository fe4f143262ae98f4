"""Disjoint seed ranges, so that evaluation never sees a training, tuning or demonstration seed.

Episode ``i`` of every evaluation cell uses ``EVAL_SEED_BASE + i``: cells are paired.
"""

TRAIN_SEED_BASE = 0  # training runs: [0, 1_000_000), split below
EVAL_SEED_BASE = 1_000_000  # evaluation episodes
TUNE_SEED_BASE = 2_000_000  # hand-coded threshold sweeps
DEMO_SEED_BASE = 3_000_000  # demonstration transitions
PROTOCOL_EPISODES = 500  # design §6: episodes per evaluated cell
# ours: the check replays the first 200 evaluation episodes of a cell, a few seconds each
CHECK_EPISODES = 200


def eval_seeds(n: int) -> list[int]:
    return [EVAL_SEED_BASE + i for i in range(n)]


# Training seeds are split: episodes a trainer learns from, and a held-out block on which a
# trainer chooses which of its policies to ship (never the evaluation seeds).
TRAIN_VALIDATION_BASE = 900_000  # training episodes draw from [0, 900_000)
TRAIN_VALIDATION_END = EVAL_SEED_BASE


def train_validation_seeds(n: int) -> list[int]:
    if n > TRAIN_VALIDATION_END - TRAIN_VALIDATION_BASE:
        raise ValueError(f"at most {TRAIN_VALIDATION_END - TRAIN_VALIDATION_BASE} validation seeds")
    return [TRAIN_VALIDATION_BASE + i for i in range(n)]

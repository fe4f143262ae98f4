"""Disjoint seed ranges, so that evaluation never sees a training, tuning or demonstration seed.

Episode ``i`` of every evaluation cell uses ``EVAL_SEED_BASE + i``: cells are paired.
"""

TRAIN_SEED_BASE = 0  # training runs: [0, 1_000_000)
EVAL_SEED_BASE = 1_000_000  # evaluation episodes
TUNE_SEED_BASE = 2_000_000  # hand-coded threshold sweeps
DEMO_SEED_BASE = 3_000_000  # demonstration transitions


def eval_seeds(n: int) -> list[int]:
    return [EVAL_SEED_BASE + i for i in range(n)]

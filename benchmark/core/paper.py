"""What "Learning Primitive Skills for Mobile Robots" (Zhu, Schwab, Veloso, ICRA 2019) publishes:
the one source of every "(paper ...)" value in the code, the tables and their notes.

Keyed by the paper's own names: skills by their ids here, families as the paper's tables head
them (``hand-coded``, ``trained`` for its DDPG, ``CMA-ES``). A family of ours says which of
these it reproduces (``baselines.family.Family.paper_column``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

HANDCODED = "hand-coded"
TRAINED = "trained"
CMAES = "CMA-ES"


@dataclass(frozen=True)
class PaperRow:
    """One row of the paper's Tables II and III: a skill, or a variant of its hand-coded skill."""

    label: str
    """the row's name in our tables"""
    handcoded: str
    """the hand-coded controller of this row (``handcoded``, or ``handcoded-tuned``)"""
    success: dict[str, float] = field(default_factory=dict)
    """Table II: success rate per paper family"""
    time_s: dict[str, tuple[float, float]] = field(default_factory=dict)
    """Table III: (mean, std) time to success in s per paper family"""


@dataclass(frozen=True)
class PaperSkill:
    """Everything the paper reports for one skill."""

    rows: tuple[PaperRow, ...]
    real_robot: tuple[int, int] | None = None
    """§IV-C: (successes, runs) of the trained policy on real robots"""


# Table II and III. The learned families' values belong to the skill: the paper's fine-tuned
# row repeats the turn-and-shoot row's 0.878 and 0.186.
_TURN_AND_SHOOT_LEARNED = {TRAINED: 0.878, CMAES: 0.186}
PAPER_SKILLS: dict[str, PaperSkill] = {
    "go-to-ball": PaperSkill(
        rows=(
            PaperRow(
                "go-to-ball",
                "handcoded",
                {HANDCODED: 1.0, TRAINED: 0.999, CMAES: 0.02},
                {HANDCODED: (1.46, 0.47), TRAINED: (2.11, 1.19)},
            ),
        ),
        real_robot=(6, 7),
    ),
    "turn-and-shoot": PaperSkill(
        rows=(
            PaperRow(
                "turn-and-shoot",
                "handcoded",
                {HANDCODED: 0.71, **_TURN_AND_SHOOT_LEARNED},
                {HANDCODED: (2.11, 0.99), TRAINED: (2.35, 2.01)},
            ),
            PaperRow(
                "turn-and-shoot (fine-tuned)",
                "handcoded-tuned",
                {HANDCODED: 0.948, **_TURN_AND_SHOOT_LEARNED},
                {TRAINED: (2.35, 2.01)},
            ),
        ),
        real_robot=(33, 36),
    ),
    "shoot-goalie": PaperSkill(
        rows=(
            PaperRow(
                "shoot-goalie",
                "handcoded",
                {HANDCODED: 0.978, TRAINED: 0.99, CMAES: 1.0},
                {HANDCODED: (1.59, 0.36), TRAINED: (1.56, 0.76)},
            ),
        ),
        real_robot=(11, 12),
    ),
}

# Table I, as the paper prints it; a dict gives one value per skill. ``table1_number`` reads
# the numbers the trainers use from this same text.
TABLE1: dict[str, str | dict[str, str]] = {
    "critic_lr": "1e-3",
    "actor_lr": "1e-4",
    "buffer_size": {
        "go-to-ball": "1,000,000",
        "turn-and-shoot": "450,000",
        "shoot-goalie": "100,000",
    },
    "ou_theta": "0.15",
    "ou_mu": "0",
    "ou_sigma": {"go-to-ball": "0.3", "turn-and-shoot": "0.1", "shoot-goalie": "0.1"},
    "demonstrations": {"go-to-ball": "10,000", "turn-and-shoot": "10,000", "shoot-goalie": "0"},
}

# §IV-A: CMA-ES's initial step size per skill.
CMAES_SIGMA0 = {"go-to-ball": 1.0, "turn-and-shoot": 0.1, "shoot-goalie": 0.1}


def table1_number(name: str, skill: str) -> float | int:
    """A Table I value as a number (``"1,000,000"`` -> 1000000, ``"1e-3"`` -> 0.001)."""
    text = TABLE1[name]
    if isinstance(text, dict):
        text = text[skill]
    plain = text.replace(",", "")
    return int(plain) if plain.isdigit() else float(plain)

"""How the reports show a family: its columns, notes, targets, Table I and figures, keyed by the
family's name. A ``Family`` says what a family is (its controller, trainer and shipped files);
this is the reports' business. Ours are declared here; an outside family hands its own to
``baselines.registry.register`` (or its entry point names a ``(Family, Shown)`` pair), and any
other gets the default: a row among the other controllers below the paper's grid.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from baselines.family import Family
from baselines.registry import presentation
from benchmark.core.paper import CMAES, CMAES_SIGMA0, HANDCODED, TRAINED


@dataclass(frozen=True)
class Shown:
    """How the reports show a family: its columns, notes, targets, Table I and figures. A family
    without any is listed among the other controllers below the paper's grid."""

    column: str | None = None
    """its column heading in Tables II and the reality-gap table (None: listed among the other
    controllers below the paper's grid)"""
    time_column: bool = False
    """whether Table III has a column for it"""
    row_controller: bool = False
    """its column shows each row's own controller (the hand-coded column: the paper's
    fine-tuned row is a second hand-coded controller)"""
    paper_column: str | None = None
    """the paper's name of the family it reproduces (``benchmark.core.paper``: ``trained``...)"""
    note_label: str = ""
    """how the Table II note names it (learned families)"""
    targets: Mapping[str, float] = field(default_factory=dict)
    """the success its runs aimed for per skill, on every training seed (its issue's)"""
    explanations: Mapping[str, str] = field(default_factory=dict)
    """why its runs land where they do per skill (the Table II note)"""
    table1: tuple[str, str, str] | None = None
    """(file stem, title, about) of its hyperparameter table from ``config`` beside the paper's
    Table I"""
    curve_label: str | None = None
    """its Fig. 4 row's label (a family that ships actor snapshots)"""
    training_figure: tuple[str, str] | None = None
    """(file stem, title) of a figure of its shipped runs' ``log.csv``, whose columns
    ``evaluations``, ``fitness_mean`` and ``success_rate`` are plotted (CMA-ES's generations)"""
    robust_of: str | None = None
    """the family this one is the randomised-worlds twin of (``results/transfer.md`` holds the
    two against the transfer issue's targets)"""
    stochastic: bool = False
    """its actions are draws from a policy, seeded per episode: the stochastic policy of the
    paper's open-angle conjecture (``benchmark.reports.conjectures``)"""


def shown(family: Family) -> Shown:
    """How the reports show ``family``: what its registration gave, else ours, else the
    default (listed among the other controllers)."""
    given = presentation(family.name)
    if given is not None:
        return given
    return _ours().get(family.name, Shown())


def _ours() -> dict[str, Shown]:
    return {
        "handcoded": Shown(
            column="hand-coded",
            time_column=True,
            row_controller=True,
            paper_column=HANDCODED,
        ),
        "ddpg": Shown(
            column="trained",
            time_column=True,
            paper_column=TRAINED,
            note_label="DDPG (the paper's: {paper})",
            # The paper's 0.999 / 0.878 / 0.99 within noise, on every training seed (its issue's).
            targets={"go-to-ball": 0.99, "turn-and-shoot": 0.85, "shoot-goalie": 0.97},
            table1=(
                "table1_hyperparameters",
                "Table I: DDPG hyperparameters",
                "Our per-skill DDPG training configs (`baselines/ddpg/config.py`); the paper's "
                "Table I value where it gives one, else the value is ours (its reason in the last "
                "column).",
            ),
            curve_label="DDPG (the paper's)",
        ),
        "td3": Shown(
            column="TD3 (not in the paper)",
            time_column=True,
            note_label="TD3 (ours: clipped double-Q, target smoothing, full-speed kicks; see "
            "ablation_turn_and_shoot.md)",
            # Past the paper on turn-and-shoot, on every training seed (its issue's).
            targets={"go-to-ball": 0.99, "turn-and-shoot": 0.90, "shoot-goalie": 0.97},
            table1=(
                "table1_td3_hyperparameters",
                "Table I for TD3 (ours, not in the paper)",
                "Our per-skill TD3 training configs (`baselines/td3/config.py`): DDPG's trainer "
                "and Table I values, with TD3's options on (the reason for each in the last "
                "column).",
            ),
            curve_label="TD3 (ours, not in the paper)",
        ),
        "sac": Shown(
            note_label="SAC (ours: mean action)",
            # the paper's DDPG on every skill and seed (its issue's)
            targets={"go-to-ball": 0.999, "turn-and-shoot": 0.878, "shoot-goalie": 0.99},
            curve_label="SAC (ours, not in the paper)",
        ),
        "cmaes": Shown(
            column="CMA-ES",
            paper_column=CMAES,
            note_label="CMA-ES",
            training_figure=(
                "fig_cmaes_training",
                "CMA-ES training (16 candidates per generation, per-generation log)",
            ),
            explanations={
                "go-to-ball": "a linear map of the robot-frame ball position already steers at the "
                "ball and turns the dribbler to it; a seed that stays low has settled in a local "
                "optimum",
                "turn-and-shoot": "holding the ball until the time limit returns 0, more than "
                "nearly every kick (the kick reward is negative unless the shot is aimed inside "
                "the posts), so the search settles on never kicking",
                "shoot-goalie": "every failure returns -1, so from x0 = 0 with sigma "
                f"{CMAES_SIGMA0['shoot-goalie']:g} the landscape is flat until a candidate "
                "happens to turn off the goalie and kick hard; a seed that never finds it drifts",
            },
        ),
        # the randomised-worlds twins, each beside its original in results/transfer.md
        "handcoded-robust": Shown(robust_of="handcoded-tuned"),
        "td3-dr": Shown(robust_of="td3"),
        "cmaes-dr": Shown(robust_of="cmaes"),
        "sac-sampled": Shown(stochastic=True),
    }

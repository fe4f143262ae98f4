"""``SkillSpec``: everything the rest of the benchmark needs to know about one skill, declared
beside its environment and registered once (``benchmark.skills.register_skill``).

Controllers, trainers and reports read a skill's sizes, names and published values from here;
no other module keeps a per-skill table of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from benchmark.core.paper import PaperRow


@dataclass(frozen=True)
class SkillSpec:
    """One skill: its name and Gymnasium id, environment, observation and action layout."""

    name: str
    """the command line's name (``go-to-ball``)"""
    env_id: str
    """the versioned Gymnasium id (``SSL/GoToBall-v0``)"""
    env: type
    """the environment class (an ``SSLSkillEnv`` taking ``profile=``)"""
    observation: type[IntEnum]
    """the observation's named indices, in order"""
    actions: tuple[str, ...]
    """the action's components, in order, each in [-1, 1]"""
    obs_scales: tuple[float, ...]
    """the physical range each observation spans (dividing by it makes inputs of order one)"""
    demo_action: tuple[float, ...] | None = None
    """the paper's demonstration action (None: the paper gives none)"""
    paper_rows: tuple[PaperRow, ...] = ()
    """the paper's Table II/III rows of this skill (none: a skill of ours)"""
    real_robot: tuple[int, int] | None = None
    """the paper's real-robot (successes, runs) of its trained policy (§IV-C)"""

    def __post_init__(self) -> None:
        if len(self.obs_scales) != len(self.observation):
            raise ValueError(
                f"{self.name}: {len(self.obs_scales)} scales for "
                f"{len(self.observation)} observations"
            )
        if self.demo_action is not None and len(self.demo_action) != len(self.actions):
            raise ValueError(f"{self.name}: the demonstration action has the wrong size")

    @property
    def obs_dim(self) -> int:
        return len(self.observation)

    @property
    def action_dim(self) -> int:
        return len(self.actions)

    @property
    def kick_index(self) -> int | None:
        """The action component that fires the kicker, if any."""
        return self.actions.index("kick") if "kick" in self.actions else None

    @property
    def rows(self) -> tuple[PaperRow, ...]:
        """The table rows of this skill: the paper's, or one plain row for a skill of ours."""
        return self.paper_rows or (PaperRow(self.name, "handcoded"),)

"""The simulator: a pymunk SSL field with one robot, a ball and an optional static goalie, one
scene at a time (``World``) or many together (``BatchedWorld``), its parameters and profiles,
randomised worlds and the field drawing. It knows no task: no skill, reward or controller.

May import: ``benchmark.core`` only.
"""

from benchmark.sim.messages import Command, Measurement
from benchmark.sim.params import PROFILES, SimParams, make_params
from benchmark.sim.world import World

__all__ = ["PROFILES", "Command", "Measurement", "SimParams", "World", "make_params"]

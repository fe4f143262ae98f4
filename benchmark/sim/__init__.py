"""The simulator: a pymunk SSL field with one robot, a ball and an optional static goalie."""

from benchmark.sim.params import PROFILES, SimParams, make_params
from benchmark.sim.world import Command, Measurement, World

__all__ = ["PROFILES", "Command", "Measurement", "SimParams", "World", "make_params"]

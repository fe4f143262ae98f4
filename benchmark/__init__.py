"""SSL primitive-skills benchmark: a pymunk SSL field, three skills, and their evaluation.

Importing the package registers ``SSL/GoToBall-v0``, ``SSL/TurnAndShoot-v0`` and
``SSL/ShootGoalie-v0`` with Gymnasium, each with ``SSLVectorEnv`` as its vector entry point.
Gymnasium 1.x has no plugin discovery, so where the package may not have been imported (a
spawned subprocess), name the module in the id: ``gymnasium.make("benchmark:SSL/GoToBall-v0")``.
"""

import gymnasium

from benchmark.skills import SKILLS
from benchmark.skills.vector import vector_entry_point

for _skill, (_env_id, _cls) in SKILLS.items():
    if _env_id not in gymnasium.registry:
        gymnasium.register(
            id=_env_id,
            entry_point=f"{_cls.__module__}:{_cls.__name__}",
            vector_entry_point=vector_entry_point(_skill),
        )

__version__ = "0.1.0"

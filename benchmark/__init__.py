"""SSL primitive-skills benchmark: a pymunk SSL field, three skills, and their evaluation.

Importing the package registers ``SSL/GoToBall-v0``, ``SSL/TurnAndShoot-v0`` and
``SSL/ShootGoalie-v0`` with Gymnasium.
"""

import gymnasium

from benchmark.skills import SKILLS

for _skill, (_env_id, _cls) in SKILLS.items():
    if _env_id not in gymnasium.registry:
        gymnasium.register(id=_env_id, entry_point=f"{_cls.__module__}:{_cls.__name__}")

__version__ = "0.1.0"

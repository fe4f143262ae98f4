"""SSL primitive-skills benchmark: a pymunk SSL field, the paper's three skills and two of
ours, and their evaluation.

Importing the package registers ``SSL/GoToBall-v0``, ``SSL/TurnAndShoot-v0``,
``SSL/ShootGoalie-v0``, ``SSL/ShootMovingGoalie-v0`` and ``SSL/Attack-v0`` with Gymnasium,
each with ``SSLVectorEnv`` as its vector entry point.
Gymnasium 1.x has no plugin discovery, so where the package may not have been imported (a
spawned subprocess), name the module in the id: ``gymnasium.make("benchmark:SSL/GoToBall-v0")``.

``from benchmark import evaluate`` gives the harness for any controller
(``benchmark.protocol.harness.evaluate_controller``; ``training_seed=K`` plays a learned
family's shipped run), ``from benchmark import load_controller`` a shipped policy in one line
(``load_controller("td3", "turn-and-shoot", training_seed=1)``), and
``from benchmark import BadInput`` the error it raises for bad input (a controller factory may
raise it too, for a skill it does not play: the command line then prints it as one line).

The folders are the architecture. Layers, from the bottom up: core, sim, skills, training,
baselines, protocol, reports, studies, bench, cli. Each imports only from layers below it
(``tests/test_layout.py``): the simulator knows no task, the skills no controller, the
families (``baselines/``) see observations only and plug in through ``baselines.registry``,
the protocol plays episodes, the reports compute from ``results/`` (two of them play episodes
too: ``scorecard`` plays an outside controller into its own record, ``render_episode`` draws
one episode), the studies play the record and write every table from it (and ``check``
replays the floors' cells against it), and the command line dispatches.
"""

import benchmark.skills  # noqa: F401  (registers the skills with Gymnasium)
from benchmark.core.errors import BadInput

__all__ = ["BadInput", "compare", "evaluate", "load_controller"]

__version__ = "0.1.0"


def __getattr__(name: str):
    # The harness imports the controller families, which import this package's lower layers:
    # loaded on first use, so that importing the simulator or a skill stays light.
    if name == "evaluate":
        from benchmark.protocol.harness import evaluate_controller

        return evaluate_controller
    if name == "compare":
        from benchmark.reports.scorecard import compare

        return compare
    if name == "load_controller":
        from benchmark.protocol.harness import load_controller

        return load_controller
    raise AttributeError(f"module 'benchmark' has no attribute {name!r}")

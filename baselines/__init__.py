"""Controller families (hand-coded STP skills, DDPG, TD3, CMA-ES, random, scripted), each
declared as a ``Family`` in its own folder and registered in ``registry``; the protocol they
share is ``base.Controller``. A family sees observations and emits actions.

May import: ``benchmark.core``, ``benchmark.skills`` (specs, observations, rollout),
``benchmark.training`` and the simulator's profiles and randomisation (what a run trains on);
never a world, pymunk, the protocol or the reports.
"""

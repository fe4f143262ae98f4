"""What every trainer shares, whatever its algorithm: run folders (config, log, checkpoint,
the shipped files), the choice of the shipped snapshot and the learning curve.

May import: ``benchmark.core``, ``benchmark.sim``, ``benchmark.skills``. Imported by the
controller families (``baselines/``), which sit on top of it; never by the simulator or a skill.
"""

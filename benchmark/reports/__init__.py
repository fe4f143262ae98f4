"""Everything read from results/ and written back as tables, notes, claims, comparisons,
transfer, the ablation table, figures and curves (the studies, above, decide which and when).

May import: every layer below (``core`` to ``protocol``); the families only through
``baselines.registry`` and its interface modules. Never the command line or the benchmarks.
"""

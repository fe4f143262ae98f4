"""The studies' commands, one per declared study (``benchmark.studies.STUDIES``) and one
handler for all: reproduce-tables, perturbations, the turn-and-shoot ablation, the open angle
and composition. What each plays and writes is in ``benchmark.studies.steps``.

The handler imports the studies' steps when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
from functools import partial

from benchmark.cli.common import (
    add_address,
    add_protocol_episodes,
    add_workers,
    check_counts,
    output_root,
)
from benchmark.core.paths import results_dir
from benchmark.core.progress import plural
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.studies import STUDIES, Study, dest


def _cmd_study(study: Study, args: argparse.Namespace) -> None:
    from benchmark.protocol.provenance import git_state
    from benchmark.studies.steps import StudyRun, run_study

    check_counts(args)
    git = git_state()  # before this run rewrites anything
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol, plural(args.episodes, "episode"))
    if not protocol and study.scratch_tables:  # its tables too: in a folder of its own
        episodes = plural(args.episodes, "episode").replace(" ", "-")
        root = root / f"{study.name.removesuffix('-tables')}-{episodes}"
    flags = {dest(flag): getattr(args, dest(flag)) for flag, _ in study.flags}
    run = StudyRun(
        results=results_dir(),
        root=root,
        episodes=args.episodes,
        workers=args.workers,
        protocol=protocol,
        address=getattr(args, "address", None),
        options=flags,
        git=git,
        repo=results_dir().parent if root == results_dir() else None,
    )
    run_study(study, run)


def add(sub: argparse._SubParsersAction) -> None:
    for study in STUDIES:
        p = sub.add_parser(study.name, help=study.help, description=study.description)
        add_protocol_episodes(p, study.unit, "" if study.scratch_tables else " and no table")
        add_workers(p)
        if study.on_ray:
            add_address(p)
        for flag, keywords in study.flags:
            p.add_argument(flag, **keywords)
        p.set_defaults(func=partial(_cmd_study, study))

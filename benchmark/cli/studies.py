"""The commands of the studies beyond the paper's tables: the turn-and-shoot ablation, the open
angle and composition (each one's protocol in ``benchmark/protocol/``, its tables in
``benchmark/reports/``).

Each command's handler imports what it needs when it runs, so that ``--help`` stays light."""

from __future__ import annotations

import argparse
import time
from functools import partial

from benchmark.cli.common import (
    UsageError,
    add_address,
    add_protocol_episodes,
    add_workers,
    check_counts,
    output_root,
    plural,
    run_available,
)
from benchmark.cli.reports import write_tables
from benchmark.core.atomic import write_text_atomic
from benchmark.core.paths import results_dir
from benchmark.core.seeds import PROTOCOL_EPISODES


def _cmd_ablation(args: argparse.Namespace) -> None:
    from benchmark.protocol.ablation import (
        evaluate_ablation,
        shipped_runs,
        write_ablation_episodes,
    )
    from benchmark.reports.ablation import write_ablation_tables

    check_counts(args)
    if not shipped_runs(results_dir()):
        raise UsageError("no ablation run is shipped (make train-ablation ship-ablation)")
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol)
    results = evaluate_ablation(results_dir(), args.episodes, args.workers)
    if not protocol:
        results = [(root / path.relative_to(results_dir()), records) for path, records in results]
        print(f"{args.episodes} episodes is not the protocol: episode files go to {root}/")
    for path in write_ablation_episodes(results):
        print(f"wrote {path}")
    if protocol:
        for path in write_ablation_tables(results_dir()):
            print(f"wrote {path}")


def _cmd_open_angle(args: argparse.Namespace) -> None:
    from benchmark.protocol.open_angle import play_replays, shooters, write_replays
    from benchmark.protocol.record import Record
    from benchmark.reports.open_angle import measure, open_angle_figure, open_angle_tables

    check_counts(args)
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol, plural(args.episodes, "episode"))
    committed = Record.load(results_dir())
    todo = shooters(committed)
    if not todo:
        raise UsageError("no shoot-goalie or shoot-moving-goalie cell has a default file yet")
    if args.missing:
        measured = measure(committed)
        ready = {m.shooter for m in measured if m.best_response is not None}
        ready &= {m.shooter for m in measured if m.reactive is not None}
        todo = [s for s in todo if s not in ready]
    start = time.perf_counter()
    results = []
    for shooter in todo:
        goalie_y, best, reactive = play_replays(shooter, results_dir(), args.episodes, args.workers)
        results.append((shooter, goalie_y, best, reactive))
        print(f"{shooter.skill}/{shooter.cell}: y* = {goalie_y:+.2f} m")
    for path in write_replays(results, root):
        print(f"wrote {path}")
    if protocol:
        record = Record.load(root)
        csv, md = open_angle_tables(record)
        for name, text in (("open_angle.csv", csv), ("open_angle.md", md)):
            write_text_atomic(root / name, text)
            print(f"wrote {root / name}")
        print(f"wrote {open_angle_figure(record)}")
    print(f"open-angle took {time.perf_counter() - start:.1f} s")


def _cmd_composition(args: argparse.Namespace) -> None:
    from baselines.plays import read_best_choice
    from baselines.registry import is_play
    from benchmark.core.paths import PLAY_BEST_CHOICE, PLAY_BEST_ON_PLAY_CHOICE
    from benchmark.protocol.composition import (
        VALIDATION_EPISODES,
        choose_best,
        choose_on_play,
        write_choice,
    )
    from benchmark.protocol.record import Record
    from benchmark.protocol.reproduce import available_cells

    check_counts(args)
    if args.handoffs:  # the record's own play cells, as they are: no choice is made again
        plays = [(c, why) for c, why in available_cells(results_dir()) if is_play(c.controller)]
        _replay_handoffs(plays, args)
        return
    protocol = args.episodes == PROTOCOL_EPISODES
    root = output_root(protocol, plural(args.episodes, "episode"))
    start = time.perf_counter()
    if protocol and not args.missing:
        rows = choose_best(results_dir(), VALIDATION_EPISODES, args.workers)
        for r in (r for r in rows if r["chosen"]):
            print(
                f"play-best takes {r['skill']} from {r['controller']} "
                f"({r['successes']}/{r['validation_episodes']} validation episodes)"
            )
        print(f"wrote {write_choice(rows, results_dir() / PLAY_BEST_CHOICE)}")
    on_play = results_dir() / PLAY_BEST_ON_PLAY_CHOICE
    if protocol and not (args.missing and on_play.is_file()):
        best = read_best_choice(results_dir() / PLAY_BEST_CHOICE)
        rows = choose_on_play(results_dir(), best, VALIDATION_EPISODES, args.workers)
        for r in (r for r in rows if r["chosen"]):
            print(
                f"play-best-on-play takes {r['skill']} from {r['controller']} "
                f"(the play {r['successes']}/{r['validation_episodes']} on attack's validation)"
            )
        print(f"wrote {write_choice(rows, on_play)}")
    cells = [(c, why) for c, why in available_cells(results_dir()) if is_play(c.controller)]
    run_available(cells, args.episodes, args.workers, root, args.address, args.missing)
    if protocol:
        write_tables(Record.load(root))
    print(f"composition took {time.perf_counter() - start:.1f} s")


def _replay_handoffs(cells, args: argparse.Namespace) -> None:
    from benchmark.protocol.handoffs import PROFILE, write_handoffs
    from benchmark.protocol.record import Record

    if args.episodes != PROTOCOL_EPISODES:
        raise UsageError("--handoffs replays the record's own 500-episode play cells")
    played = [c for c, why in cells if why is None and c.profile == PROFILE]
    record = Record.load(results_dir())
    for path in write_handoffs(record, played, args.workers, out=partial(print, flush=True)):
        print(f"wrote {path}")
    write_tables(Record.load(results_dir()))


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ablation",
        help="the turn-and-shoot ablation: every shipped ablation run on the evaluation seeds",
        description="Writes results/ablation/turn-and-shoot/episodes/*.csv and "
        "results/ablation_turn_and_shoot.{csv,md}.",
    )
    add_protocol_episodes(p, "episodes per run", " and no table")
    add_workers(p)
    p.set_defaults(func=_cmd_ablation)

    p = sub.add_parser(
        "open-angle",
        help="the open angle: every shooter against its best-response and the reactive goalie",
        description="Replays every shoot-goalie and shoot-moving-goalie shooter's 500 "
        "evaluation episodes against the static goalie that would have blocked most of its "
        "goals, and a shoot-goalie shooter's against the reactive goalie; writes "
        "results/open_angle/, results/open_angle.{csv,md} and fig_open_angle.png.",
    )
    add_protocol_episodes(p, "episodes per replay", " and no table")
    add_workers(p)
    p.add_argument(
        "--missing",
        action="store_true",
        help="only the shooters whose replays are missing, or were played at another y* than "
        "their default file now gives",
    )
    p.set_defaults(func=_cmd_open_angle)

    p = sub.add_parser(
        "composition",
        help="attack: the primitives composed into plays, each play's cells, the composition table",
        description="Chooses play-best's primitives on 200 validation episodes each "
        "(results/composition/play_best.csv) and play-best-on-play's on 200 of attack's own "
        "(play_best_on_play.csv), plays every play cell (play-handcoded, play-best, "
        "play-best-on-play, play-FAMILY-seedK) on the default and reality-gap profiles, then "
        "writes the tables (results/composition.{csv,md} among them). A run of fewer episodes "
        "keeps the committed choices and writes its files to scratch/.",
    )
    add_protocol_episodes(p, "episodes per cell", " and no table")
    add_workers(p)
    add_address(p)
    p.add_argument(
        "--missing",
        action="store_true",
        help="keep the committed choices (making only a missing one) and play only the play "
        "cells without a per-episode file",
    )
    p.add_argument(
        "--handoffs",
        action="store_true",
        help="instead, replay the record's default play cells recording each stage's hand-off "
        "(results/composition/handoffs.csv), then the tables (composition_handoffs.md)",
    )
    p.set_defaults(func=_cmd_composition)

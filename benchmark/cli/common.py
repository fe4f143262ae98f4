"""What every command group shares: the parser that reports a usage error as one line, the
flags several commands take, the checks of a file or folder a command will write, and the one
rule for where a run's files go (``output_root``: results/ for the protocol, scratch/ else)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from benchmark.core.errors import BadInput
from benchmark.core.paths import results_dir, scratch_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.sim import PROFILES
from benchmark.skills import SKILLS
from benchmark.skills.rollout import WORLD_CHOICES

UsageError = BadInput  # the command line's own input checks


def output_root(protocol: bool, what: str | None = None) -> Path:
    """results/ for a run of the full protocol, scratch/ for anything else (saying so when
    ``what`` names the run: "40 episodes", "a policy file")."""
    if protocol:
        return results_dir()
    if what is not None:
        print(f"{what} is not the protocol: everything goes to {scratch_dir()}/")
    return scratch_dir()


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def check_writable_file(path: str | None, flag: str) -> None:
    """A file the command will write: not a folder, and its parent not a file."""
    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{flag} {path} is a folder; give a file name")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{flag} {path}: {parent} is not a folder")
            _check_can_create_in(parent, f"{flag} {path}")
            break


def _check_can_create_in(folder: Path, what: str) -> None:
    """Before any work: a file can be made in ``folder`` (tried, then removed at once), so that
    a run never ends in a write that fails and loses what it computed."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-check-"):
            pass
    except OSError as err:
        raise UsageError(f"{what}: cannot write in {folder} ({err.strerror})") from None


def check_writable_folder(path: Path, flag: str) -> None:
    """A folder the command will create or fill: not a file, and no file above it."""
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise UsageError(f"{flag} {path}: {p} is not a folder")
            _check_can_create_in(p, f"{flag} {path}")
            break


def check_counts(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in the help, but only where there is one to show: not for a required option,
    a flag, a None default, or a help text that already says its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (
            action.required
            or action.default in (None, False, argparse.SUPPRESS)
            or "default" in text
        ):
            return text
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage dump) and exit status 2; run with no
    command at all, it prints its usage and the commands instead."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message}\n")


CONTROLLER_HELP = (
    "a registered family (python -m benchmark families), an installed entry point "
    "(group ssl_benchmark.controllers), or package.module:factory"
)


def add_skill(p: argparse.ArgumentParser, choices=tuple(SKILLS)) -> None:
    p.add_argument("--skill", choices=list(choices), required=True, help="the skill")


def add_profile(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", choices=PROFILES, default="default", help="fidelity profile")


def add_protocol_episodes(p: argparse.ArgumentParser, what: str, also: str = "") -> None:
    """``--episodes``, the protocol's 500 by default; any other count writes to scratch/."""
    p.add_argument(
        "--episodes",
        type=int,
        default=PROTOCOL_EPISODES,
        help=f"{what}; anything but {PROTOCOL_EPISODES} writes to scratch/{also}",
    )


def add_workers(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, default=2, help="worker processes")


def add_world(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--world",
        choices=WORLD_CHOICES,
        default="auto",
        help="the worlds a controller that plays batched (memoryless, or in lanes) plays on; the "
        "records are the same on each (auto: each skill's harness_world)",
    )


def add_policy_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default=None, help="policy file (handcoded-tuned, learned families)")
    p.add_argument(
        "--training-seed",
        type=int,
        default=None,
        help="a learned family's training seed: its shipped run in results/policies/",
    )


def add_address(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--address",
        default=None,
        help="play each cell as a task on a Ray cluster (local: one started on this machine; "
        "auto or ray://HOST:PORT: a running one; see docs/cli.md) instead of --workers forks",
    )


def run_cell(
    cell,
    episodes: int,
    workers: int,
    out: Path,
    world: str = "auto",
    controller=None,
    worlds=None,
) -> str:
    """Evaluate one cell (with its controller, if made already; on ``worlds``, ``play``'s),
    write its per-episode file, and say how it went."""
    from benchmark.protocol.harness import evaluate, write_records

    start = time.perf_counter()
    records = evaluate(cell, episodes, workers, world=world, controller=controller, worlds=worlds)
    wall = time.perf_counter() - start
    write_records(records, out)
    return cell_line(cell, records, wall, plural(workers, "worker"), out)


def run_cells(
    cells: list, episodes: int, workers: int, root: Path, world: str, address: str | None
) -> None:
    """Evaluate the cells into their per-episode files under ``root``, one line each: on
    ``workers`` forks, one cell after another (on one ``Worlds``: a batched world is built
    once), or with ``address`` as tasks of a Ray cluster, printed as they finish."""
    from benchmark.core.cluster import run_on_ray
    from benchmark.protocol.harness import play_cell, write_records
    from benchmark.skills.rollout import Worlds

    if address is None:
        worlds = Worlds()
        for cell in cells:
            print(run_cell(cell, episodes, workers, cell.episodes_path(root), world, worlds=worlds))
        return
    calls = [(cell, episodes, None, world) for cell in cells]
    for i, (records, wall) in run_on_ray(play_cell, calls, address):
        out = cells[i].episodes_path(root)
        write_records(records, out)
        print(cell_line(cells[i], records, wall, "a Ray task", out), flush=True)


def run_available(
    cells: list[tuple],
    episodes: int,
    workers: int,
    root: Path,
    address: str | None,
    missing: bool = False,
) -> None:
    """``run_cells`` over ``(cell, why not)`` pairs (``available_cells``'s): a cell that cannot
    run is said and skipped, and with ``missing`` one whose file is there already is left."""
    for cell, why_not in cells:
        if why_not:
            print(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
    playable = [
        cell
        for cell, why_not in cells
        if not why_not and not (missing and cell.episodes_path(root).is_file())
    ]
    run_cells(playable, episodes, workers, root, "auto", address)


def cell_line(cell, records: list[dict], wall: float, where: str, out: Path) -> str:
    """What a cell scored, how fast, on what, and where its file went."""
    from benchmark.skills.rollout import summarise

    s = summarise(records)
    n, k, mean_time = s.episodes, s.successes, s.mean_time_s
    timing = "no success" if k == 0 else f"mean time to success {mean_time:.2f} s"
    return (
        f"{cell.profile}/{cell.skill}/{cell.name}: success {k}/{n} = {k / n:.3f}, {timing}; "
        f"{plural(n, 'episode')} in {wall:.1f} s ({n / wall:.0f} episodes/s, {where}) -> {out}"
    )

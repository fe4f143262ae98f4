"""Your controller against the record, without touching it (``python -m benchmark compare``,
``benchmark.compare``): the controller plays the protocol's evaluation episodes into a record
of your own (default ``scratch/record/``), and a scorecard pairs it with every shipped family
on the same episodes, read from the committed ``results/`` (read-only):

- per run of each family: the paired difference in success (yours minus the run's) with its
  95 % bootstrap interval, and the exact McNemar p on the discordant episodes;
- across each family's runs: the mean of those per-run differences with a 95 % stratified
  bootstrap interval over runs and episodes (issue 40's run-level statistics), and for how
  many runs yours is significantly better or worse (Holm-corrected across the runs);

and your rank among the families by success rate (each family at the mean of its runs), on the
default and reality-gap profiles, or the profiles asked for. Written as ``scorecard.md`` and
``scorecard.png`` (success and time) beside your per-episode files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from baselines.registry import (
    declared_name,
    families,
    is_outside,
    make_controller,
)
from benchmark.core.atomic import write_atomic, write_text_atomic
from benchmark.core.cluster import run_on_ray
from benchmark.core.errors import BadInput
from benchmark.core.paths import file_name, results_dir
from benchmark.core.run_pairs import run_pairs_interval, run_pairs_mean
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.core.stats import (
    holm_adjusted,
    mcnemar_exact,
    paired_mean_interval,
    run_level_interval,
)
from benchmark.protocol.harness import Evaluation, evaluate_controller
from benchmark.protocol.record import Record
from benchmark.reports.markdown import interval_text, md_header
from benchmark.reports.plotting import subplots
from benchmark.reports.tables import p_text
from benchmark.sim.params import TABLE_PROFILES

SIGNIFICANCE = 0.05


@dataclass(frozen=True)
class Opponent:
    """A shipped family's protocol runs (or a controller's one run) on one profile and skill."""

    name: str
    runs: tuple[tuple[str, np.ndarray, np.ndarray], ...]
    """(cell name, per-episode successes, per-episode times in s) per run"""


def opponents(committed: Record, skill: str, profile: str) -> list[Opponent]:
    """Every registered family with protocol files of the skill in the committed record."""
    out = []
    for fam in families():
        runs = []
        for seed, path in committed.cell_files(skill, fam.name, profile):
            df = committed.episodes(path)
            if committed.problem(path) is None:
                runs.append((path.stem if seed is not None else fam.name, df))
        if runs:
            out.append(
                Opponent(
                    fam.name,
                    tuple(
                        (n, d["success"].to_numpy(bool), d["time_s"].to_numpy()) for n, d in runs
                    ),
                )
            )
    return out


def score_rows(
    mine: np.ndarray, skill: str, profile: str, committed: Record, mine_s: np.ndarray | None = None
) -> list[dict]:
    """One row per opponent: its per-run comparisons and the run-level summary, and, with
    ``mine_s`` (your per-episode times), the time difference over the episodes both solved,
    the mean over its runs with runs and episodes resampled."""
    rows = []
    for opp in opponents(committed, skill, profile):
        # the evaluation seeds are one sequence: n episodes pair with a file's first n
        if any(len(s) < len(mine) for _, s, _ in opp.runs):
            continue
        theirs_runs = [(n, s[: len(mine)]) for n, s, _ in opp.runs]
        times = {}
        if mine_s is not None:
            for j, (_, s, t) in enumerate(opp.runs):
                both = mine & s[: len(mine)]
                times[0, j] = mine_s[both] - t[: len(mine)][both]
        diffs = [mine.astype(float) - s.astype(float) for _, s in theirs_runs]
        ps = [mcnemar_exact(int((d > 0).sum()), int((d < 0).sum())) for d in diffs]
        adjusted = holm_adjusted(ps)
        per_run = []
        for (name, theirs), d, p in zip(theirs_runs, diffs, ps, strict=True):
            low, high = paired_mean_interval(d)
            per_run.append((name, float(theirs.mean()), float(d.mean()), low, high, p))
        low, high = run_level_interval(diffs, "mean")
        better = sum(
            1 for d, q in zip(diffs, adjusted, strict=True) if q < SIGNIFICANCE and d.mean() > 0
        )
        worse = sum(
            1 for d, q in zip(diffs, adjusted, strict=True) if q < SIGNIFICANCE and d.mean() < 0
        )
        rows.append(
            {
                "skill": skill,
                "profile": profile,
                "opponent": opp.name,
                "runs": len(diffs),
                "difference": float(np.mean([d.mean() for d in diffs])),
                "ci95_low": low,
                "ci95_high": high,
                "better": better,
                "worse": worse,
                "per_run": per_run,
                "their_rate": float(np.mean([s.mean() for _, s in theirs_runs])),
                "time_difference_s": run_pairs_mean(times) if times else float("nan"),
                "time_ci95": run_pairs_interval(times, 1, len(opp.runs)) if times else None,
            }
        )
    return rows


def rank_text(rate: float, rows: list[dict]) -> str:
    """``rank 3 of 9``: one plus the families whose runs' mean success is above yours."""
    above = sum(1 for r in rows if r["their_rate"] > rate)
    return f"rank {above + 1} of {len(rows) + 1}"


def scorecard_text(name: str, evaluations: list[Evaluation], rows: list[dict]) -> str:
    md = [
        f"# {name} against the record",
        "",
        "Each of its evaluations beside every shipped family on the same evaluation episodes "
        "(the committed `results/`, read-only). Difference: yours minus theirs, in success "
        "rate. Across runs: the mean of the per-run differences with a 95 % stratified "
        "bootstrap interval over runs and episodes, and how many runs yours beats or loses to "
        f"(exact McNemar, Holm-corrected across the runs, p < {SIGNIFICANCE}). Δt: your time "
        "to success minus theirs over the episodes both solved (s), the mean over their runs "
        "with a 95 % bootstrap over runs and episodes. Rank: among the families by success "
        "rate, each at the mean of its runs (a tie ranks you first).",
    ]
    for ev in evaluations:
        s = ev.summary
        mine = [r for r in rows if (r["skill"], r["profile"]) == (ev.skill, ev.profile)]
        md += [
            "",
            f"## {ev.skill}, {ev.profile}: {interval_text(s.success_rate, *s.ci95)}"
            f" over {s.episodes} episodes, {rank_text(s.success_rate, mine)}",
            "",
            *md_header(["against", "runs", "across runs", "better / worse", "Δt s", "per run"]),
        ]
        for r in mine:
            per_run = "; ".join(
                f"{n} {rate:.3f}: {interval_text(d, lo, hi, signed=True)}, {p_text(p)}"
                for n, rate, d, lo, hi, p in r["per_run"]
            )
            across = interval_text(r["difference"], r["ci95_low"], r["ci95_high"], signed=True)
            dt = "—"
            if r.get("time_ci95") is not None and not np.isnan(r["time_difference_s"]):
                dt = interval_text(r["time_difference_s"], *r["time_ci95"], digits=2, signed=True)
            md.append(
                f"| {r['opponent']} | {r['runs']} | {across} | {r['better']} / {r['worse']} "
                f"| {dt} | {per_run} |"
            )
    return "\n".join(md) + "\n"


def _differences(ax, mine: list[dict], key: str, bounds) -> None:
    """One panel: each family's across-runs difference ``key`` with its interval."""
    shown = [r for r in mine if bounds(r) is not None and not np.isnan(r[key])]
    y = np.arange(len(shown))
    centre = np.array([r[key] for r in shown])
    err = np.array([[c - bounds(r)[0], bounds(r)[1] - c]
                    for c, r in zip(centre, shown, strict=True)]).T.reshape(2, -1)  # fmt: skip
    ax.errorbar(centre, y, xerr=err, fmt="o", capsize=3)
    ax.axvline(0, color="grey", lw=0.8)
    ax.set_yticks(y, [f"{r['opponent']} ({r['runs']})" for r in shown], fontsize=8)


def scorecard_figure(name: str, rows: list[dict], path: Path) -> Path:
    """Per skill and profile, the across-runs difference against each family with its interval:
    in success (top) and in time to success on the episodes both solved (bottom)."""
    panels = list(dict.fromkeys((r["skill"], r["profile"]) for r in rows))
    fig, axes = subplots(2, max(1, len(panels)), figsize=(4.6 * max(1, len(panels)), 7.6),
                             squeeze=False)  # fmt: skip
    for k, (skill, profile) in enumerate(panels):
        mine = [r for r in rows if (r["skill"], r["profile"]) == (skill, profile)]
        top, bottom = axes[0][k], axes[1][k]
        _differences(top, mine, "difference", lambda r: (r["ci95_low"], r["ci95_high"]))
        top.set_xlim(-1.05, 1.05)
        top.set_title(f"{skill}, {profile}", fontsize=10)
        top.set_xlabel(f"{name} minus theirs (success)", fontsize=9)
        _differences(bottom, mine, "time_difference_s", lambda r: r.get("time_ci95"))
        bottom.set_xlabel(f"{name} minus theirs (time to success, s)", fontsize=9)
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=100))
    return path


def compare(
    controller,
    skills: list[str],
    record: Path = Path("scratch/record"),
    name: str | None = None,
    episodes: int = PROTOCOL_EPISODES,
    workers: int = 2,
    profiles: tuple[str, ...] = TABLE_PROFILES,
    root: Path | None = None,
    address: str | None = None,
) -> Path:
    """Play ``controller`` (an object or a name) on each skill and
    profile into ``record``, write its scorecard there, and return the scorecard's path.
    ``root`` (the committed record, by default the repository's results/) is only read.
    ``address``: each (skill, profile) a task of that Ray cluster (``benchmark.core.cluster``;
    the controller is pickled to it), instead of ``workers`` forks."""
    root = results_dir() if root is None else root
    record = Path(record)
    if record.resolve() == root.resolve() or root.resolve() in record.resolve().parents:
        raise BadInput(f"--record {record} is inside the committed record {root}: choose another")
    if not skills:
        raise BadInput("name at least one skill to compare on")
    if name is None and isinstance(controller, str) and is_outside(controller):
        # a factory's controller may declare its row name, as evaluate and the tables read it
        name = declared_name(make_controller(controller, skills[0]), controller)
    name = (
        name
        or getattr(controller, "name", None)
        or (controller if isinstance(controller, str) else type(controller).__name__)
    )
    calls = [(controller, skill, episodes, profile) for skill in skills for profile in profiles]
    if address is None:
        evaluations = [evaluate_controller(*call, workers) for call in calls]
    else:
        evaluations = [None] * len(calls)
        for i, ev in run_on_ray(evaluate_controller, calls, address):
            evaluations[i] = ev
    for ev in evaluations:
        ev.to_csv(record / "episodes" / ev.profile / ev.skill / f"{file_name(str(name))}.csv")
    rows = []
    committed = Record.load(root)
    for ev in evaluations:
        df = pd.DataFrame(ev.records)
        mine, mine_s = df["success"].to_numpy(bool), df["time_s"].to_numpy()
        rows += score_rows(mine, ev.skill, ev.profile, committed, mine_s)
    path = record / "scorecard.md"
    write_text_atomic(path, scorecard_text(str(name), evaluations, rows))
    scorecard_figure(str(name), rows, record / "scorecard.png")
    return path

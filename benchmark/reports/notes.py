"""The tables' notes, each computed from the data it describes: the per-episode files, the
paper's published values (``benchmark.core.paper``), the simulator's parameters, the registered
families and the shipped tuning. No number in a note is typed here."""

from __future__ import annotations

import json
import math

from baselines.family import Family
from baselines.registry import families, make_controller
from benchmark.core.paper import PAPER_SKILLS
from benchmark.core.paths import TUNED_PARAMS, policy_dir, shipped_seeds
from benchmark.core.stats import mcnemar_exact
from benchmark.protocol.record import Record
from benchmark.reports.presentation import shown
from benchmark.reports.tables import p_text
from benchmark.sim import make_params
from benchmark.skills import SKILLS

PROFILE = "default"


def _paper_values(fam: Family) -> str:
    """The paper's success of a family on its skills, as ``0.999 / 0.878 / 0.99``."""
    values = [
        PAPER_SKILLS[s].rows[0].success.get(shown(fam).paper_column)
        for s in SKILLS
        if s in PAPER_SKILLS
    ]
    return " / ".join(str(v) for v in values if v is not None)


def held_turn_limit_radps(profile: str) -> tuple[float, float, float]:
    """(turn rate, dribbler acceleration, ball offset) up to which the dribbler holds a ball
    while the robot turns on the spot: omega^2 x offset <= the dribbler's acceleration."""
    p = make_params(profile)
    offset = p.robot.front_m + p.ball.radius_m
    accel = p.dribbler.max_accel_mps2
    return math.sqrt(accel / offset), accel, offset


def tuning_gain(record: Record, profile: str = PROFILE) -> str:
    """Whether fine-tuning moved turn-and-shoot, by the paired test (``claims.md`` has more)."""
    cells = [
        record.protocol_cell("turn-and-shoot", c, profile) for c in ("handcoded-tuned", "handcoded")
    ]
    if any(df is None for df in cells):
        return ""
    tuned, first = (df["success"].to_numpy(bool) for df in cells)
    only_tuned, only_first = int((tuned & ~first).sum()), int((~tuned & first).sum())
    p = mcnemar_exact(only_tuned, only_first)
    verdict = "cannot be told apart" if p >= 0.05 else "differ"
    return (
        f"Fine-tuned vs first-guess turn-and-shoot, paired over the {len(tuned)} episodes: "
        f"{only_tuned} episodes only the tuned one solved, {only_first} only the first guess; "
        f"exact McNemar {p_text(p)}: they {verdict}."
    )


def first_guess_note(record: Record, profile: str = PROFILE) -> str:
    """Why our first-guess turn-and-shoot is far above the paper's."""
    df = record.protocol_cell("turn-and-shoot", "handcoded", profile)
    if df is None:
        return ""
    paper_rate = PAPER_SKILLS["turn-and-shoot"].rows[0].success["hand-coded"]
    cap = make_controller("handcoded", "turn-and-shoot").params.max_turn_radps
    params = make_params(profile)
    latency_ms = params.fidelity.latency_steps * params.timing.control_dt_s * 1000
    hold, _, _ = held_turn_limit_radps(profile)
    return (
        f"Our first-guess turn-and-shoot scores {df['success'].mean():.3f} where the paper's "
        f"scores {paper_rate:g}: its proportional turn slows below 0.5 rad/s inside the post "
        f"window, so the {latency_ms:.0f} ms latency and kicking while turning cost less than "
        f"the window's half-angle, and its {cap:g} rad/s cap stays under the ~{hold:.1f} rad/s "
        "a full-strength dribbler holds. The paper does not publish its hand-coded skill; we "
        "did not weaken ours to match."
    )


def explained_note(fam: Family, record: Record, profile: str = PROFILE) -> str:
    """A family's runs per skill, their usual failure and the family's own explanation."""
    parts = []
    for skill, why in shown(fam).explanations.items():
        files = record.cell_files(skill, fam.name, profile)
        if not files or files[0][0] is None:
            continue
        rates, reasons = [], []
        for seed, path in files:
            df = record.episodes(path)
            rates.append(f"seed {seed} {df['success'].mean():.3f}")
            reasons.append(f"seed {seed} mostly {df['end_reason'].mode().iloc[0]}")
        parts.append(f"{skill}: {', '.join(rates)} ({'; '.join(reasons)}): {why}.")
    if not parts:
        return ""
    return (
        f"{shown(fam).note_label} against the paper's {_paper_values(fam)}, same states, actions "
        "and rewards as DDPG, not tuned toward the paper: " + " ".join(parts)
    )


def trained_budgets(record: Record, fam: Family, skill: str) -> list[int]:
    """What a family's shipped runs of a skill trained for, from their own records (not its
    config, whose budgets may have changed since they shipped), in increasing order."""
    if fam.describe_run is None or not fam.trains:
        return []
    folders = [
        policy_dir(fam.name, skill, k, record.root)
        for k in shipped_seeds(fam.name, skill, record.root)
    ]
    return sorted({fam.describe_run(folder).done for folder in folders})


def budgets_text(record: Record, fam: Family, skills) -> str:
    """``200,000 / 100,000 / 150,000``: the shipped runs' budget per skill, ``a or b`` where
    the runs of a skill differ."""
    per_skill = [trained_budgets(record, fam, s) for s in skills]
    return " / ".join(" or ".join(f"{d:,}" for d in done) for done in per_skill if done)


def targets_note(fam: Family, record: Record, profile: str = PROFILE) -> str:
    """Where a learned family's runs stand against their targets, from the episode files."""
    parts, met, missed = [], [], []
    for skill in SKILLS:
        files = record.cell_files(skill, fam.name, profile)
        if not files or files[0][0] is None or skill not in shown(fam).targets:
            continue
        runs, rates = [], []
        mixed = len(trained_budgets(record, fam, skill)) > 1  # mid-retraining: say whose is whose
        for seed, path in files:
            df = record.episodes(path)
            failures = df.loc[~df["success"].astype(bool), "end_reason"]
            why = f" (failures mostly {failures.mode().iloc[0]})" if len(failures) else ""
            if mixed:
                done = fam.describe_run(policy_dir(fam.name, skill, seed, record.root)).done
                why += f" at {done:,} steps"
            if record.problem(path):  # shown, but no target is met or missed by it
                why += ", not the protocol"
            else:
                rates.append(df["success"].mean())
            runs.append(f"seed {seed} {df['success'].mean():.3f}{why}")
        parts.append(f"{skill}: {', '.join(runs)}.")
        if not rates:
            continue
        target = shown(fam).targets[skill]
        (met if min(rates) >= target else missed).append(f"{skill} (>= {target})")
    if not parts:
        return ""
    steps = budgets_text(record, fam, [s for s in SKILLS if s in shown(fam).targets])
    verdict = []
    if met:
        verdict.append(f"every seed reaches its target for {', '.join(met)}")
    if missed:
        verdict.append(f"not every seed does for {', '.join(missed)}")
    label = shown(fam).note_label.format(paper=_paper_values(fam))
    return (
        f"{label} after {steps} training steps per run: "
        + " ".join(parts)
        + " "
        + "; ".join(verdict).capitalize()
        + "."
    )


def family_notes(record: Record, profile: str = PROFILE) -> list[str]:
    """Every learned family's note: its targets, then its explanations (registration order
    with DDPG's first, as the paper reports it)."""
    notes = [
        targets_note(f, record, profile)
        for f in families()
        if shown(f).targets and shown(f).paper_column
    ]
    notes += [explained_note(f, record, profile) for f in families() if shown(f).explanations]
    notes += [
        targets_note(f, record, profile)
        for f in families()
        if shown(f).targets and not shown(f).paper_column
    ]
    return notes


def reality_gap_note(record: Record) -> str:
    """Why the fine-tuned turn-and-shoot collapses on the reality-gap profile."""
    df = record.protocol_cell("turn-and-shoot", "handcoded-tuned", "reality-gap")
    params = record.root / TUNED_PARAMS
    if df is None or not params.is_file():
        return ""
    cap = json.loads(params.read_text())["params"]["max_turn_radps"]
    lost = int((df["end_reason"] == "ball_lost").sum())
    hold, accel, offset = held_turn_limit_radps("reality-gap")
    return (
        f"The fine-tuned turn-and-shoot scores {df['success'].mean():.3f} here, {lost} of "
        f"{len(df)} episodes losing the ball: among the many sweep candidates that scored "
        f"every tuning episode, the shortest-time tie-break chose a {cap} rad/s turn cap, and "
        f"the reality-gap dribbler ({accel:g} m/s²) holds the ball only up to about {hold:.1f} "
        f"rad/s (ω² × {offset:g} m ≤ {accel:g} m/s²). Tuning on `default` overfits it."
    )


def times_note(record: Record, profile: str = PROFILE) -> str:
    """How our hand-coded times compare with the paper's, and the likely reason."""
    ratios = []
    for spec in SKILLS.values():
        for row in spec.paper_rows:
            paper_time = row.time_s.get("hand-coded")
            df = record.protocol_cell(spec.name, row.handcoded, profile)
            if df is None or paper_time is None:
                continue
            ratios.append(df.loc[df["success"], "time_s"].mean() / paper_time[0])
    if not ratios:
        return ""
    lo, hi = (1 - max(ratios)) * 100, (1 - min(ratios)) * 100
    p = make_params(profile)
    return (
        f"Our hand-coded times are {lo:.0f}–{hi:.0f} % shorter than the paper's. The paper "
        "gives neither its robot's speed and acceleration limits nor its skills' gains; ours "
        f"drive at design §2's limits ({p.robot.max_speed_mps:g} m/s, "
        f"{p.robot.max_accel_mps2:g} m/s², {p.robot.max_omega_radps:g} rad/s) and kick at the "
        f"full {p.kicker.max_speed_mps:g} m/s, and a shot's time includes its flight."
    )

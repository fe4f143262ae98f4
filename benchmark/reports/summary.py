"""Table II at a glance (``results/table2_summary.md``, the README's results block): one compact
cell per row and family, the mean over its training seeds with the stratified bootstrap
interval, the hand-coded skill's rate with its Wilson interval, and the paper's figures in a
column of their own. Computed from the per-episode files with Table II's own functions, so its
figures are Table II's, each rounded once; the full entries (IQM, range, n, each seed) stay in
``table2_success.md``."""

from __future__ import annotations

from baselines.registry import family
from benchmark.core.paper import CMAES, HANDCODED, PAPER_SKILLS, TRAINED
from benchmark.core.stats import stratified_bootstrap_mean, wilson_interval
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import sides
from benchmark.reports.markdown import interval_text, md_header, runs_rate_text
from benchmark.reports.notes import budgets_text
from benchmark.reports.tables import table_rows

PRIMITIVES = tuple(PAPER_SKILLS)
# the families shown, in this order, and their column names
COLUMNS = {
    "ddpg": "DDPG (the paper's)",
    "cmaes": "CMA-ES (the paper's)",
    "td3": "TD3",
    "td3-dr": "td3-dr",
    "sac": "SAC",
    "sac-sampled": "SAC sampled",
}


def summary_table(record: Record, profile: str = "default") -> str:
    md = [
        f"# Table II at a glance: success rate ({profile} profile)",
        "",
        *md_header(["", "hand-coded", *COLUMNS.values(), "paper: hand-coded / DDPG / CMA-ES"]),
    ]
    for row in table_rows():
        by_name = {s.name: s for s in sides(record, row.skill, profile)}
        hand = by_name.get(row.handcoded)
        cells = ["—" if hand is None else _single(hand.successes[0])]
        for name in COLUMNS:
            side = by_name.get(f"{name} (pooled)") or by_name.get(f"{name}-seed1")
            cells.append("—" if side is None else _family(side.successes))
        paper = [str(row.paper.success.get(k, "—")) for k in (HANDCODED, TRAINED, CMAES)]
        md.append(f"| {row.label} | {' | '.join(cells)} | {' / '.join(paper)} |")
    trained = [family(family(n).runs_of or n) for n in COLUMNS]  # sac-sampled: sac's runs
    budgets = [budgets_text(record, f, PRIMITIVES) or "—" for f in trained]
    md.append(f"| trained for (per run: {' / '.join(PRIMITIVES)}) | — | {' | '.join(budgets)} | |")
    md += [
        "",
        "A learned cell is the mean over the family's training seeds with a 95 % stratified "
        "bootstrap interval over seeds and episodes (its bounds carry a Monte Carlo error of up "
        "to about 0.015: docs/protocol.md); a hand-coded cell its rate with a 95 % Wilson "
        "interval; — where there is nothing to show. The last row gives what each family's shipped "
        "runs trained for, from their own records (steps, or CMA-ES's generations; `a or b` "
        "while a skill's runs are being retrained). Every entry in full, each seed's too: "
        "`table2_success.md`.",
    ]
    return "\n".join(md) + "\n"


def _single(successes) -> str:
    k, n = int(successes.sum()), len(successes)
    return interval_text(k / n, *wilson_interval(k, n))


def _family(runs) -> str:
    scores = [r.astype(float) for r in runs]
    low, high = stratified_bootstrap_mean(scores)
    return runs_rate_text([int(r.sum()) for r in runs], [len(r) for r in runs], low, high)

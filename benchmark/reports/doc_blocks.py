"""The tables the docs quote (README's Table II, docs/protocol.md's compute table) and the
counts they give (``benchmark.reports.facts``), kept equal to the committed files and the
code: ``tables`` writes them again whenever it writes the record's own ``results/``
(``tests/test_docs.py`` fails when a copy or a count and what it quotes disagree)."""

from __future__ import annotations

import re
from pathlib import Path

from benchmark.core.atomic import write_text_atomic
from benchmark.reports.facts import write_facts

# (page, marker, results file, the file's part quoted: its paragraphs from this index on)
BLOCKS = (
    ("README.md", "results", "table2_summary.md", 1, 2),
    ("docs/protocol.md", "compute", "compute.md", 2, None),
)


def quoted(results: Path, name: str, start: int, stop: int | None) -> str:
    """The part of a results file a page quotes: paragraphs ``start`` to ``stop``."""
    paragraphs = (results / name).read_text().split("\n\n")
    return "\n\n".join(paragraphs[start:stop]).strip()


def sync_doc_blocks(repo: Path) -> list[Path]:
    """Rewrite each page's quoted block from its results file, and its fact blocks; the pages
    changed."""
    changed = []
    for page, marker, name, start, stop in BLOCKS:
        path = repo / page
        if not path.is_file() or not (repo / "results" / name).is_file():
            continue
        text = path.read_text()
        pattern = re.compile(
            rf"(<!-- {marker}: {re.escape(name)} -->\n)(.*?)(<!-- /{marker} -->)", re.S
        )
        body = quoted(repo / "results", name, start, stop)
        found = pattern.search(text)
        if found is None:
            continue
        new = text[: found.start(2)] + body + "\n" + text[found.end(2) :]
        if new != text:
            write_text_atomic(path, new)
            changed.append(path)
    facts = write_facts(repo, repo / "results")
    return changed + [p for p in facts if p not in changed]

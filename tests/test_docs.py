"""The README and docs/ say only what is so: every command, flag, make target, file and link
they name exists, and the README's results block is the committed Table II."""

import argparse
import re
from pathlib import Path

import pytest

from benchmark.cli import build_parser

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
SPANS = [(page, span) for page in PAGES for span in re.findall(r"`([^`\n]+)`", page.read_text())]


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


COMMANDS = _subcommands(build_parser())


def _flags(parser: argparse.ArgumentParser) -> set[str]:
    return {s for a in parser._actions for s in a.option_strings}


def _command_spans() -> list[tuple[Path, str, list[str]]]:
    """(page, span, the parsers it names) for each code span that is a command line."""
    found = []
    for page, span in SPANS:
        words = span.removeprefix("python -m benchmark ").removeprefix("ssl-bench ").split()
        if not words or words[0] not in COMMANDS:
            continue
        parser = COMMANDS[words[0]]
        families = _subcommands(parser)
        if families and len(words) > 1:  # train FAMILY (or ddpg|td3)
            names = re.split(r"\\?\|", words[1])
            parsers = [families[n] for n in names if n in families]
            found.append((page, span, parsers or [parser]))
        else:
            found.append((page, span, [parser]))
    return found


def test_the_readme_is_a_five_minute_read():
    assert len((REPO / "README.md").read_text().splitlines()) <= 250


def test_the_readme_results_block_is_the_committed_table_ii():
    readme = (REPO / "README.md").read_text()
    block = re.search(r"<!-- results: table2_summary.md -->\n(.*?)<!-- /results -->", readme, re.S)
    assert block, "the README has no results block"
    table = (REPO / "results/table2_summary.md").read_text().split("\n\n")[1]
    assert block.group(1).strip() == table.strip()


def test_the_protocol_compute_block_is_the_committed_compute_table():
    page = (REPO / "docs" / "protocol.md").read_text()
    block = re.search(r"<!-- compute: compute.md -->\n(.*?)<!-- /compute -->", page, re.S)
    assert block, "docs/protocol.md has no compute block"
    table = (REPO / "results/compute.md").read_text().split("\n\n", 2)[2]
    assert block.group(1).strip() == table.strip()


def test_the_docs_name_many_commands():
    assert {span.split()[0] for _, span, _ in _command_spans()} >= {"evaluate", "train", "sweep"}


def test_the_command_table_lists_every_command_and_every_family_it_trains_or_ships():
    """docs/cli.md's command table has a row for each command of the parser, and its train and
    ship rows name every family that trains (so it cannot go stale as families are added)."""
    import argparse

    from baselines.registry import learned_families
    from benchmark.cli.main import build_parser

    rows = re.findall(r"^\| `([^`]+)`", (REPO / "docs" / "cli.md").read_text(), re.M)
    first = {row.split()[0] for row in rows if not row.startswith("make ")}
    (sub,) = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sub.choices) <= first, sorted(set(sub.choices) - first)
    for verb in ("train", "ship"):
        named = {
            name
            for row in rows
            if row.startswith(f"{verb} ")
            for name in row.split()[1].replace("\\|", "|").split("|")
        }
        trained = {f.name for f in learned_families()}
        assert trained <= named, f"no `{verb} FAMILY` row for {sorted(trained - named)}"


@pytest.mark.parametrize(
    ("page", "span", "parsers"),
    _command_spans(),
    ids=lambda x: x.name if isinstance(x, Path) else (x[:40] if isinstance(x, str) else ""),
)
def test_every_flag_the_docs_name_exists(page, span, parsers):
    named = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", span))
    known = set().union(*(_flags(p) for p in parsers))
    assert named <= known, f"{page.name}: `{span}` names {sorted(named - known)}"


def test_every_make_target_the_docs_name_exists():
    makefile = (REPO / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z][a-z0-9-]*):", makefile, re.M))
    learned = re.search(r"echo ([a-z0-9 -]+)\)", makefile).group(1).split()
    targets |= {f"{verb}-{f}" for verb in ("train", "ship") for f in learned}
    targets |= set(re.search(r"^STUDIES := (.*)$", makefile, re.M).group(1).split())
    for page, span in SPANS:
        for target in re.findall(r"^make ([a-zA-Z][\w-]*)", span):
            assert target in targets or target.endswith("FAMILY"), f"{page.name}: make {target}"


def test_every_file_and_link_the_docs_name_exists():
    for page in PAGES:
        text = page.read_text()
        for link in re.findall(r"\]\(([^)#]+)\)", text):
            if not link.startswith("http"):
                assert (page.parent / link).exists(), f"{page.name} links to {link}"
    for page, span in SPANS:
        for path in re.findall(r"^((?:benchmark|baselines|tests|docs)/[\w/.-]+)$", span):
            if "<" not in path and "*" not in path:
                assert (REPO / path).exists(), f"{page.name} names {path}"


SCREEN_PX = (1920, 1200)  # a WUXGA screen: every figure of the record fits one at 100 %


def test_every_committed_figure_fits_a_screen():
    import base64
    import io
    import json

    from PIL import Image

    figures = sorted((REPO / "results").glob("*.png")) + sorted(
        (REPO / "results" / "renders").glob("*.png")
    )
    assert len(figures) >= 6
    images = [(path.name, Image.open(path)) for path in figures]
    notebook = json.loads((REPO / "notebooks" / "results.ipynb").read_text())
    for k, cell in enumerate(notebook["cells"]):
        for out in cell.get("outputs", []):
            if "image/png" in out.get("data", {}):
                png = base64.b64decode(out["data"]["image/png"])
                images.append((f"results.ipynb cell {k}", Image.open(io.BytesIO(png))))
    assert len(images) > len(figures), "the notebook is committed with its figures"
    for name, image in images:
        width, height = image.size
        assert width <= SCREEN_PX[0] and height <= SCREEN_PX[1], (name, width, height)


def test_the_env_table_lists_every_registered_id():
    import gymnasium as gym

    import benchmark  # noqa: F401  (registers the ids)

    table = (REPO / "docs" / "extending.md").read_text()
    ids = {k for k in gym.registry if k.startswith("SSL/")}
    assert ids and all(f"| `{i}`" in table for i in ids), sorted(ids)
    assert all(i in benchmark.__doc__ for i in ids)
    design = (REPO / "docs" / "design.md").read_text()
    assert all(f"`{i}`" in design for i in ids), "docs/design.md §4 misses an env id"


def test_every_trained_family_shows_its_seed_1_run_on_the_field():
    from baselines.registry import learned_families
    from benchmark.skills import SKILLS

    results = REPO / "results"
    expected = {
        f"{skill}_{fam.name}-seed1.gif"
        for fam in learned_families()
        for skill in SKILLS
        if fam.has_skill(skill) and 1 in fam.shipped_seeds(skill, results)
    }
    assert len(expected) >= 20
    assert {p.name for p in (results / "renders").glob("*-seed1.gif")} == expected
    # and each seed 1 run's card shows its GIF, by a link that resolves
    linked = set()
    for card in (results / "policies").glob("*/*/seed1/README.md"):
        for target in re.findall(r"!\[[^]]*\]\(([^)]+\.gif)\)", card.read_text()):
            assert (card.parent / target).resolve().is_file(), f"{card}: {target}"
            linked.add(Path(target).name)
    assert linked == expected


def test_every_committed_csv_names_each_column_once():
    """pandas reads a repeated name as ``name.1``: a notebook would plot the wrong column."""
    import csv

    for path in sorted((REPO / "results").rglob("*.csv")):
        if "episodes" in path.relative_to(REPO / "results").parts:
            continue  # the per-episode files: one writer, one header (test_harness)
        with path.open(newline="") as f:
            header = next(csv.reader(f), [])
        repeated = sorted({h for h in header if header.count(h) > 1})
        assert not repeated, f"{path.relative_to(REPO)} repeats {repeated}"


def test_every_count_of_the_record_in_the_docs_is_a_fact_that_holds():
    """README.md, docs/ and examples/ give a number of seeds, runs or env ids only in a fact
    block that holds what the code and the record say (``python -m benchmark tables`` fills
    them), or in a dated measured block."""
    from benchmark.reports.facts import fact_values, pages, stale_facts, undated, unmarked_counts

    values = fact_values(REPO / "results")
    for page in pages(REPO):
        text = page.read_text()
        assert not stale_facts(text, values), f"{page.name}: run python -m benchmark tables"
        assert not unmarked_counts(text), f"{page.name}: a count outside a fact block"
        assert not undated(text), f"{page.name}: a measured block without its date"
    readme = (REPO / "README.md").read_text()
    assert "<!-- fact: seeds -->" in readme


def test_a_count_outside_a_block_is_found_and_a_fact_block_is_filled():
    from benchmark.reports.facts import filled, seed_range, stale_facts, unmarked_counts, word

    text = (
        "The protocol trains seeds 1–5 and three training seeds of X; 9 runs ship. "
        "`--seed 4 runs` is code. <!-- fact: seeds -->1–3<!-- /fact --> is a fact, and "
        "<!-- measured: 2026-12-17 -->4 DDPG runs took 77 s<!-- /measured --> a measurement."
    )
    assert unmarked_counts(text) == ["seeds 1–5", "three training seeds", "9 runs"]
    values = {"seeds": lambda key: seed_range((1, 2, 3, 4, 5))}
    assert stale_facts(text, values) == [("seeds", "1–3", "1–5")]
    assert "<!-- fact: seeds -->1–5<!-- /fact -->" in filled(text, values)
    assert stale_facts(filled(text, values), values) == []
    assert (seed_range((1, 2, 3)), seed_range((1, 3)), word(5), word(20)) == (
        "1–3",
        "1, 3",
        "five",
        "20",
    )


def test_the_package_and_the_readme_count_the_skills_the_registry_has():
    """benchmark/__init__.py's and the README's opening sentences name the paper's skills and
    ours by number: the numbers are the registries'."""
    import benchmark
    from benchmark.core.paper import PAPER_SKILLS
    from benchmark.reports.facts import word
    from benchmark.skills import SKILLS

    paper, ours = word(len(PAPER_SKILLS)), word(len(SKILLS) - len(PAPER_SKILLS))
    readme = " ".join((REPO / "README.md").read_text().split())
    package = " ".join(benchmark.__doc__.split())
    assert f"the paper's {paper} skills and {ours} of ours" in package
    assert f"the paper's {paper} skills" in readme and f"with {ours} of ours beside them" in readme
    assert f"{ours.capitalize()} skills of ours" in readme

"""The plotting notebook runs top to bottom on the committed results."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

REPO = Path(__file__).resolve().parents[1]


def test_results_notebook_runs(monkeypatch):
    monkeypatch.chdir(REPO)
    notebook = json.loads((REPO / "notebooks" / "results.ipynb").read_text())
    namespace: dict = {}
    for cell in notebook["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), "results.ipynb", "exec"), namespace)
    assert len(namespace["episodes"]) >= 500
    # its committed outputs are of today's record: it printed as many cells as it finds now
    printed = [
        "".join(o.get("text", ""))
        for cell in notebook["cells"]
        for o in cell.get("outputs", [])
        if "cells\n" in "".join(o.get("text", ""))
    ]
    assert printed and printed[0].startswith(f"{len(namespace['cells'])} cells\n"), (
        "the notebook's outputs are stale: run make notebook"
    )
    assert (
        (namespace["cells"]["low"] <= namespace["cells"]["rate"])
        & (namespace["cells"]["rate"] <= namespace["cells"]["high"])
    ).all()

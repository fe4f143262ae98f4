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
    assert (
        (namespace["cells"]["low"] <= namespace["cells"]["rate"])
        & (namespace["cells"]["rate"] <= namespace["cells"]["high"])
    ).all()

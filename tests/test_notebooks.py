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


def test_the_notebook_opens_by_the_readmes_line():
    """make notebook-open installs the lab extra (JupyterLab) when it is missing, then opens
    the committed notebook in it: the extra is declared and the target runs those lines."""
    import subprocess
    import tomllib

    repo = Path(__file__).resolve().parents[1]
    extras = tomllib.loads((repo / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    assert any(d.startswith("jupyterlab") for d in extras["lab"])
    assert "make notebook-open" in (repo / "README.md").read_text()
    dry = subprocess.run(
        ["make", "-n", "notebook-open", "STAMP=/dev/null"], cwd=repo, capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip
    assert dry.returncode == 0, dry.stderr
    assert "pip install --quiet -e '.[lab]'" in dry.stdout
    assert "-m jupyterlab notebooks/results.ipynb" in dry.stdout
    assert (repo / "notebooks" / "results.ipynb").is_file()

"""The plotting notebook (``notebooks/results.ipynb``) run top to bottom with its outputs saved
into it, so that what it shows is the record's: ``make notebook``, ``reproduce-tables`` and
``ship`` run it (its kernel and runner, nbclient and ipykernel, are the notebook extra)."""

from __future__ import annotations

from pathlib import Path

from benchmark.core.atomic import write_text_atomic

NOTEBOOK = Path("notebooks") / "results.ipynb"


def run_notebook(repo: Path, timeout_s: int = 600) -> Path | None:
    """Execute the repository's notebook in place; None (and nothing written) when the
    notebook extra is not installed or the repository has no notebook."""
    path = repo / NOTEBOOK
    try:
        import nbclient
        import nbformat
    except ImportError:
        return None
    if not path.is_file():
        return None
    nb = nbformat.read(path, 4)
    client = nbclient.NotebookClient(
        nb,
        timeout=timeout_s,
        kernel_name="python3",
        record_timing=False,  # no execution times: the same record, the same bytes
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    write_text_atomic(path, nbformat.writes(nb) + "\n")
    return path

"""Each notebook executes once in quick mode (PYMPM_QUICK=1), so a broken
notebook fails the tests; `make report` executes them at full resolution."""
import os
import pathlib

import pytest

HERE = pathlib.Path(__file__).parent
ROOT = HERE.parent
NOTEBOOKS = sorted((HERE / "notebooks").glob("*.py"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes_quick(path, monkeypatch):
    import jupytext
    from nbclient import NotebookClient

    monkeypatch.setenv("PYMPM_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    nb = jupytext.read(path)
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT)}}).execute()

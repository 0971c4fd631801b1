"""Fixtures shared by the test modules that run the notebooks in-process."""

from __future__ import annotations

import pytest
from notebook_claims import NOTEBOOKS, NotebookRun, execute


@pytest.fixture(scope="session")
def notebook():
    """``notebook("02")``: notebook 02 executed in-process (:func:`notebook_claims.execute`),
    once per session, on first use; shared by every test that reads a notebook's run (the
    alts, the Markdown checks, the lecture examples, dynamics and figures)."""
    runs: dict[str, NotebookRun | BaseException] = {}

    def get(prefix: str) -> NotebookRun:
        if prefix not in NOTEBOOKS:
            pytest.fail(f"there is no notebook {prefix} (notebooks/{prefix}-*.ipynb); the "
                        f"numbered notebooks are {', '.join(NOTEBOOKS)}", pytrace=False)
        if prefix not in runs:
            try:
                runs[prefix] = execute(NOTEBOOKS[prefix])
            except Exception as err:     # remembered: one failure per notebook, not per check
                runs[prefix] = err
        if isinstance(runs[prefix], BaseException):
            pytest.fail(f"{NOTEBOOKS[prefix].name} failed to run: {runs[prefix]}")
        return runs[prefix]

    return get

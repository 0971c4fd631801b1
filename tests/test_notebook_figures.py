"""Every figure of the course notebooks has its own text alternative for the handouts.

A figure's code cell carries ``"ctrlnb": {"alt": "..."}`` in its metadata (see
``ctrlnb.handouts.build.figure_alt``): one or two plain sentences a screen reader can say, what
is plotted where and what to notice. Without it the handout falls back to the section's name.
Its numbers are checked against the plotted lines in ``tests/test_alt_texts.py``.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))


def _figure_cells(path: Path):
    nb = nbformat.read(path, as_version=4)
    return [cell for cell in nb.cells if cell.cell_type == "code"
            and any("image/png" in out.get("data", {}) for out in cell.get("outputs", []))]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_figure_says_what_it_shows(path):
    for cell in _figure_cells(path):
        alt = cell.metadata.get("ctrlnb", {}).get("alt", "")
        assert alt.strip(), f"{path.name}, cell {cell.get('id')}: no 'ctrlnb': {{'alt': ...}}"
        assert 40 <= len(alt) <= 300, (cell.get("id"), len(alt))
        assert not any(c in alt for c in "$\\`*"), f"TeX or Markdown in the alt of {cell.get('id')}"
        # numbers the alt checks can read (tests/test_alt_texts.py): 1e-9, not 10^-9; 1000, not
        # 1,000
        assert not re.search(r"\d\^[-+]?\d|\d,\d{3}\b", alt), (
            f"{path.name}, cell {cell.get('id')}: write powers of ten as 1e-9 and no thousands "
            "separators in an alt")
        assert re.fullmatch(r"fig-[a-z0-9]+(-[a-z0-9]+)*", cell.get("id", "")), (
            f"{path.name}: the figure cell {cell.get('id')!r} needs an id 'fig-<what it shows>', "
            "the key of its check in tests/test_alt_texts.py (set it with nbformat: README, "
            "'How to add a notebook', step 1)")


def test_the_course_has_figures():
    assert sum(len(_figure_cells(p)) for p in NOTEBOOKS) >= 20

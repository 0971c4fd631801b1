"""The errata lists (README, 00-index) against the Erratum boxes in the notebooks.

Every mistake of the notes that a notebook corrects is a box (``> **Erratum N.M — ...**``) with a
cell after it; the README's table and the index notebook's table must list exactly those boxes,
in order, and the index's links must reach the notebook's errata section.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from ctrlnb.handouts.build import parse_errata

ROOT = Path(__file__).resolve().parents[1]
# every numbered notebook but the index (01..99: next term's 10-... counts too)
NOTEBOOKS = sorted(p for p in (ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb")
                   if not p.name.startswith("00-"))
ROW = re.compile(r"^\| \[?(\d+\.\d+)\]?(?:\(([^)#]+)#([^)]+)\))? \| (\d\d) \| .+ \|$", re.M)


def _boxes() -> list[tuple[str, str]]:
    """(number, notebook prefix) of every erratum box, notebook by notebook, in cell order."""
    return [(e.number, path.name[:2]) for path in NOTEBOOKS
            for e in parse_errata(nbformat.read(path, as_version=4))]


def _index_markdown() -> str:
    nb = nbformat.read(ROOT / "notebooks" / "00-index.ipynb", as_version=4)
    return "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")


def test_boxes_are_numbered_by_notebook_in_order():
    boxes = _boxes()
    assert boxes, "no erratum boxes found"
    for number, prefix in boxes:
        assert int(number.split(".")[0]) == int(prefix), (number, prefix)
    numbers = [tuple(int(p) for p in n.split(".")) for n, _ in boxes]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)


@pytest.mark.parametrize("source", ["README.md", "00-index"])
def test_errata_tables_list_exactly_the_boxes(source):
    text = (ROOT / "README.md").read_text() if source == "README.md" else _index_markdown()
    rows = [(m[0], m[3]) for m in ROW.findall(text)]
    assert rows == _boxes()


def test_index_links_reach_each_notebooks_errata_section():
    rows = ROW.findall(_index_markdown())
    assert rows
    for number, target, anchor, prefix in rows:
        path = ROOT / "notebooks" / target
        assert path.name[:2] == prefix and path.exists(), (number, target)
        markdown = "\n".join(c.source for c in nbformat.read(path, as_version=4).cells
                             if c.cell_type == "markdown")
        assert f'<a id="{anchor}"></a>' in markdown or re.search(
            rf"^#+ {re.escape(anchor)}\s*$", markdown, re.M), (number, target, anchor)


@pytest.mark.parametrize("source", ["README.md", "00-index"])
def test_notebook_tables_list_every_notebook(source):
    # How to add a notebook, step 5: a new notebook goes into both tables of notebooks.
    text = (ROOT / "README.md").read_text() if source == "README.md" else _index_markdown()
    listed = set(re.findall(r"\]\((?:notebooks/)?(\d\d-[\w-]+)\.ipynb\)", text))
    expected = {p.stem for p in NOTEBOOKS}
    assert expected <= listed, f"{source} does not list {sorted(expected - listed)}"


def test_each_notebook_links_to_the_next():
    # the last line of each notebook's header and summary navigates on to the next notebook
    for here, after in zip(NOTEBOOKS, NOTEBOOKS[1:], strict=False):
        markdown = "\n".join(c.source for c in nbformat.read(here, as_version=4).cells
                             if c.cell_type == "markdown")
        assert f"]({after.name})" in markdown, f"{here.name} has no link to {after.name}"


_COUNTS = {w: i for i, w in enumerate(
    "no one two three four five six seven eight nine ten eleven twelve".split())}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_count_of_the_errata_is_the_boxes(path):
    # "and seven errata" / "errata 2.1-2.2" went stale when 8.8 and 2.3 were added, and 01's
    # errata section said "Ten places" above eleven boxes; the handout index prints the summary
    # beside the full list
    nb = nbformat.read(path, as_version=4)
    boxes = [e.number for e in parse_errata(nb)]
    markdown = [c.source for c in nb.cells if c.cell_type == "markdown"]
    for text in (nb.metadata.get("ctrlnb", {}).get("summary", ""), *markdown):
        for word in re.findall(r"\b(\w+) (?:errat(?:a|um)|places where the notes)\b", text,
                               re.I):
            if word.lower() in _COUNTS or word.isdigit():
                count = int(word) if word.isdigit() else _COUNTS[word.lower()]
                assert count == len(boxes), (path.name, word, boxes)
        for first, last in re.findall(r"\berrata (\d+\.\d+) ?[-\u2013] ?(\d+\.\d+)", text,
                                      re.I):
            assert (first, last) == (boxes[0], boxes[-1]), (path.name, first, last, boxes)


def test_each_notebook_ends_with_its_navigation_line():
    # the README promises the "Next" link in the header and in the summary's last line
    for here, after in zip(NOTEBOOKS, NOTEBOOKS[1:], strict=False):
        cells = nbformat.read(here, as_version=4).cells
        last = [c.source for c in cells if c.cell_type == "markdown"][-1].strip().splitlines()[-1]
        assert f"]({after.name})" in last, f"{here.name} does not end with a link to {after.name}"


def _numbers(listed: str) -> set[str]:
    return set(re.findall(r"\d\d", listed))


@pytest.mark.parametrize("source", ["README.md", "00-index"])
def test_the_sentence_on_notebooks_without_errata_names_exactly_them(source):
    # "Notebook 06 has none." had to be found and edited by hand when a notebook was added
    # (instructor review): it must name exactly the notebooks with no erratum box
    none = {path.name[:2] for path in NOTEBOOKS
            if not parse_errata(nbformat.read(path, as_version=4))}
    text = (ROOT / "README.md").read_text() if source == "README.md" else _index_markdown()
    pattern = (r"Notebooks? ((?:\d\d(?:, | and )?)+) checks? [^.]* nothing to correct"
               if source == "README.md" else r"Notebooks? ((?:\d\d(?:, | and )?)+) ha(?:s|ve) none")
    found = re.search(pattern, text)
    shape = ('"Notebooks 06 and NN check ... nothing to correct"' if source == "README.md"
             else '"Notebooks 06 and NN have none"')
    seen = found[0] if found else "no such sentence"
    assert (_numbers(found[1]) if found else set()) == none, (
        f"{source}: the sentence on the notebooks without an erratum box should name exactly "
        f"{', '.join(sorted(none)) or 'none'}; found {seen!r}. "
        f"Keep its shape, {shape} (README, How to add a notebook, step 5).")


def test_the_last_notebook_ends_with_links_to_the_index_and_the_readme():
    # its header and summary end where the others have "Next": a new last notebook takes these
    # links over (README, How to add a notebook, step 5)
    cells = nbformat.read(NOTEBOOKS[-1], as_version=4).cells
    markdown = [c.source for c in cells if c.cell_type == "markdown"]
    for where, text in (("header", markdown[0]), ("summary", markdown[-1])):
        ending = text.strip().rsplit("\n\n", 1)[-1]
        assert "](00-index.ipynb)" in ending and "](../README.md)" in ending, (where, ending)

"""Notebook benchmarks (issue 3): slider redraw time per explorer, and the suite's execution time.

(a) For each notebook's explorer (``ctrlnb.explorers.REGISTRY``): the median time from a slider
    change to the finished redraw, against the floor of redrawing the same figure with
    precomputed data. Goal: at most 1.25x the floor (1.5x for the arm, notebook 08).
(b) The time to execute every notebook in a fresh kernel, against a floor notebook that only
    imports ctrlnb, times the number of notebooks. Goal: the suite at most 1.5x that.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
GOALS = {"08-two-link-tracking": 1.5}
DEFAULT_GOAL = 1.25


def _execute(nb: nbformat.NotebookNode, cwd: Path) -> float:
    client = NotebookClient(nb, timeout=900, kernel_name="python3",
                            resources={"metadata": {"path": str(cwd)}})
    start = time.perf_counter()
    client.execute()
    return time.perf_counter() - start


def _floor_notebook() -> nbformat.NotebookNode:
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import numpy as np\nimport ctrlnb\n%matplotlib inline")])


def suite_time(repeats: int) -> tuple[list[tuple[str, float]], float]:
    """Execute each notebook once and the floor notebook ``repeats`` times; return both."""
    paths = sorted(NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))
    rows = []
    for path in paths:
        print(f"  executing {path.name}", flush=True)
        rows.append((path.stem, _execute(nbformat.read(path, as_version=4), NOTEBOOKS)))
    floor = statistics.median(_execute(_floor_notebook(), NOTEBOOKS) for _ in range(repeats))
    return rows, floor


def redraw_rows(quick: bool) -> list[tuple[str, float, float, float, float]]:
    """Time every registered explorer: (stem, redraw median, floor median, ratio, goal)."""
    from ctrlnb.explorers import REGISTRY, get
    from ctrlnb.widgets import time_redraw

    rows = []
    for stem in REGISTRY:
        if not (NOTEBOOKS / f"{stem}.ipynb").exists():
            continue
        try:
            factory = get(stem)
        except ImportError:
            continue
        print(f"  timing the {stem} explorer", flush=True)
        timing = time_redraw(factory(), repeats=3 if quick else 7)
        rows.append((stem, timing["redraw"], timing["floor"], timing["ratio"],
                     GOALS.get(stem, DEFAULT_GOAL)))
    return rows


def run(quick: bool = False) -> str:
    """Run both notebook benchmarks and return a Markdown section."""
    out = ["## Notebooks: slider redraw and suite execution", ""]
    out += ["Redraw: median time from a slider change (`Explorer.set`) to the finished PNG, over a "
            "sweep of every control, against the floor of `update` + render with the same data "
            "precomputed.", "",
            "| notebook | redraw median (ms) | floor median (ms) | ratio | goal | result |",
            "|---|---:|---:|---:|---:|---|"]
    for stem, redraw, floor, ratio, goal in redraw_rows(quick):
        verdict = "PASS" if ratio <= goal else "FAIL"
        out.append(f"| {stem} | {redraw * 1e3:.1f} | {floor * 1e3:.1f} | {ratio:.2f} "
                   f"| <= {goal} | {verdict} |")
    rows, floor = suite_time(repeats=1 if quick else 3)
    total = sum(t for _, t in rows)
    budget = 1.5 * floor * len(rows)
    out += ["", "Suite: each notebook executed once in a fresh kernel (nbclient), against a floor "
            f"notebook that only imports ctrlnb (median of {1 if quick else 3}).", "",
            "| notebook | execution (s) |", "|---|---:|"]
    out += [f"| {stem} | {t:.2f} |" for stem, t in rows]
    if rows:
        verdict = "PASS" if total <= budget else "FAIL"
        out += [f"| **suite** | **{total:.2f}** |", "",
                f"Floor notebook: {floor:.2f} s; goal: suite <= 1.5 x floor x {len(rows)} = "
                f"{budget:.2f} s; measured {total:.2f} s = {total / (floor * len(rows)):.2f} x "
                f"(floor x {len(rows)}): **{verdict}**."]
    return "\n".join(out) + "\n"

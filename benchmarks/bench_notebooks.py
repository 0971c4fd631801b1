"""Notebook benchmarks (issue 3): slider redraw time per explorer, and the suite's execution time.

(a) For each notebook's explorer (``ctrlnb.explorers.REGISTRY``): the median time from a slider
    change to the finished redraw, against the floor of redrawing the same figure with
    precomputed data. Goal: at most 1.25x the floor (1.5x for the arm, notebook 08).
(b) The time to execute every notebook in a fresh kernel, against a floor notebook that only
    imports ctrlnb, times the number of notebooks. Goal: the suite at most 1.5x that.
(c) Where the suite's time over the floor goes: a second, instrumented execution of each notebook
    whose first cell wraps the figure layout, the inline PNG rendering, the explorers'
    construction and the animation's frames with timers (each second counted once, in the
    innermost of them), plus the cost of the two imports a notebook needs beyond ctrlnb
    (sympy for the derivations, ipywidgets for the sliders), measured in fresh interpreters.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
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


# The instrumented run's first cell. Each wrapped call's time goes to its own category minus the
# time of wrapped calls inside it (so tight_layout inside Explorer() counts as layout, once);
# inside an "absorbing" category (the animation, which saves one figure per frame) nothing else
# is counted.
_PROBE = r"""
import json as _pj, sys as _ps, time as _pt
_P_TOTALS, _P_STACK = {}, []


def _p_wrap(owner, attr, key, absorb=False):
    inner = getattr(owner, attr)

    def timed(*args, **kwargs):
        if _P_STACK and _P_STACK[-1][2]:
            return inner(*args, **kwargs)
        _P_STACK.append([key, 0.0, absorb])
        start = _pt.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            elapsed = _pt.perf_counter() - start
            _, children, _ = _P_STACK.pop()
            _P_TOTALS[key] = _P_TOTALS.get(key, 0.0) + elapsed - children
            if _P_STACK:
                _P_STACK[-1][1] += elapsed

    setattr(owner, attr, timed)


import matplotlib.animation, matplotlib.backend_bases, matplotlib.figure  # noqa: E401
import ctrlnb.widgets
_p_wrap(matplotlib.figure.Figure, "tight_layout", "layout")
_p_wrap(matplotlib.backend_bases.FigureCanvasBase, "print_figure", "inline figures")
_p_wrap(ctrlnb.widgets.Explorer, "__init__", "explorer")
_p_wrap(matplotlib.animation.Animation, "to_jshtml", "animation", absorb=True)
"""
_PROBE_REPORT = ("print('@@ctrlnb-probe', _pj.dumps({'totals': _P_TOTALS, 'modules': "
                 "[m for m in ('sympy', 'ipywidgets') if m in _ps.modules]}))")
CATEGORIES = ("inline figures", "layout", "explorer", "animation")
IMPORTS = ("sympy", "ipywidgets")


def _import_cost(module: str, repeats: int) -> float:
    """Median time to import ``module`` in a fresh interpreter that has imported ctrlnb."""
    code = ("import time, ctrlnb, matplotlib.pyplot\n"
            f"t = time.perf_counter(); import {module}; print(time.perf_counter() - t)")
    return statistics.median(
        float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                             text=True, cwd=ROOT).stdout) for _ in range(repeats))


def attribution(paths: list[Path], repeats: int) -> tuple[list[tuple[str, float, dict]], dict]:
    """Execute each notebook with the probe; return ``(stem, total, seconds by category)`` rows
    and the import costs ``{module: seconds}``. A notebook's imports count when it imported the
    module."""
    costs = {m: _import_cost(m, repeats) for m in IMPORTS}
    rows = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        nb.cells.insert(0, nbformat.v4.new_code_cell(_PROBE))
        nb.cells.append(nbformat.v4.new_code_cell(_PROBE_REPORT))
        total = _execute(nb, NOTEBOOKS)
        text = "".join(o.get("text", "") for o in nb.cells[-1].outputs)
        report = json.loads(text.split("@@ctrlnb-probe", 1)[1])
        seconds = {k: report["totals"].get(k, 0.0) for k in CATEGORIES}
        seconds.update({f"import {m}": costs[m] if m in report["modules"] else 0.0
                        for m in IMPORTS})
        rows.append((path.stem, total, seconds))
    return rows, costs


def _floor_notebook() -> nbformat.NotebookNode:
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import numpy as np\nimport ctrlnb\n%matplotlib inline")])


def _paths() -> list[Path]:
    return sorted(NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))


def suite_time(repeats: int) -> tuple[list[tuple[str, float]], float]:
    """Execute each notebook once and the floor notebook ``repeats`` times; return both.

    One untimed floor run comes first: this process's first kernel launch also pays for
    one-off start-up (the kernel manager's imports and caches), which would otherwise be
    charged to the first notebook alone. The timed floor runs are spread over the suite (the
    first before the notebooks, the last after them), so that a change in the machine's load
    during the run reaches the floor and the notebooks alike.
    """
    paths = _paths()
    _execute(_floor_notebook(), NOTEBOOKS)
    before = {round(k * len(paths) / max(repeats - 1, 1)) for k in range(repeats)}
    if len(before) < repeats:  # more floor runs than gaps between notebooks
        before = set(range(repeats))
    rows, floors = [], []
    for i in range(len(paths) + 1):
        if i in before:
            floors.append(_execute(_floor_notebook(), NOTEBOOKS))
        if i < len(paths):
            print(f"  executing {paths[i].name}", flush=True)
            rows.append((paths[i].stem, _execute(nbformat.read(paths[i], as_version=4),
                                                 NOTEBOOKS)))
    floors += [_execute(_floor_notebook(), NOTEBOOKS) for _ in range(repeats - len(floors))]
    return rows, statistics.median(floors)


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
            f"notebook that only imports ctrlnb (median of {1 if quick else 3} runs spread over "
            "the suite, after one untimed warm-up run).", "",
            "| notebook | execution (s) |", "|---|---:|"]
    out += [f"| {stem} | {t:.2f} |" for stem, t in rows]
    if rows:
        verdict = "PASS" if total <= budget else "FAIL"
        out += [f"| **suite** | **{total:.2f}** |", "",
                f"Floor notebook: {floor:.2f} s; goal: suite <= 1.5 x floor x {len(rows)} = "
                f"{budget:.2f} s; measured {total:.2f} s = {total / (floor * len(rows)):.2f} x "
                f"(floor x {len(rows)}): **{verdict}**."]
        out += _attribution_section(floor, repeats=1 if quick else 3)
    return "\n".join(out) + "\n"


def _attribution_section(floor: float, repeats: int) -> list[str]:
    """Markdown for (c): where each notebook's time over the floor goes."""
    print("  instrumented run: where the time over the floor goes", flush=True)
    rows, costs = attribution(_paths(), repeats)
    keys = [f"import {m}" for m in IMPORTS] + list(CATEGORIES)
    out = ["", "Where the time over the floor goes: a second, instrumented execution of each "
           "notebook (timers around `Figure.tight_layout`, the inline backend's "
           "`print_figure`, `Explorer()` and the animation's `to_jshtml`; each second counted "
           "once, in the innermost), and the import of sympy "
           f"({costs['sympy'] * 1e3:.0f} ms) and of ipywidgets ({costs['ipywidgets'] * 1e3:.0f} "
           "ms) after ctrlnb in a fresh interpreter (median of "
           f"{repeats}), counted for each notebook that imports them. \"other\" is the rest: "
           "the derivations, simulations, printing and building the figures.", "",
           "| notebook | execution (s) | over the floor | " + " | ".join(keys) + " | other |",
           "|---|" + "---:|" * (len(keys) + 3)]
    sums = dict.fromkeys(keys + ["over", "other"], 0.0)
    for stem, total, seconds in rows:
        over = total - floor
        other = over - sum(seconds.values())
        for k in keys:
            sums[k] += seconds[k]
        sums["over"] += over
        sums["other"] += other
        out.append(f"| {stem} | {total:.2f} | {over:.2f} | "
                   + " | ".join(f"{seconds[k]:.2f}" for k in keys) + f" | {other:.2f} |")
    out.append(f"| **all** | | **{sums['over']:.2f}** | "
               + " | ".join(f"**{sums[k]:.2f}**" for k in keys) + f" | **{sums['other']:.2f}** |")
    headroom = 0.5 * floor * len(rows)
    imports = sum(sums[f"import {m}"] for m in IMPORTS)
    figures = sum(sums[k] for k in CATEGORIES)
    out += ["", f"The goal leaves {headroom:.2f} s (0.5 x floor x {len(rows)}) for everything a "
            f"notebook does beyond the floor. The two imports the derivations and sliders need "
            f"take {imports:.2f} s of it ({imports / headroom:.0%}); figures, layout, explorers "
            f"and the animation {figures:.2f} s ({figures / headroom:.0%}); the rest "
            f"{sums['other']:.2f} s ({sums['other'] / headroom:.0%})."]
    return out

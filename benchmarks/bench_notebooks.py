"""Notebook benchmarks (issue 3): slider redraw time per explorer, and the suite's execution time.

(a) For each notebook's explorer (``ctrlnb.explorers.REGISTRY``): the median time from a slider
    change to the finished redraw, against the floor of redrawing the same figure with
    precomputed data. Goal: at most 1.25x the floor (1.5x for the arm, notebook 08).
(b) The time to execute every notebook in a fresh kernel, against a floor notebook that only
    imports ctrlnb, times the number of notebooks. Goal: the suite at most 1.5x that.
(c) Where the suite's time over the floor goes: instrumented executions of each notebook (three;
    the one of median total is reported) whose first cell wraps the figure layout, the inline
    PNG rendering, the explorers' construction and the animation's frames with timers (each
    second counted once, in the innermost of them) and times the cyclic garbage collector's
    passes; plus the cost of the two imports a notebook needs beyond ctrlnb (sympy for the
    derivations, ipywidgets for the sliders), measured in fresh interpreters, and the kernel's
    exit beyond the floor notebook's.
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

from ctrlnb.tools import kernel_env

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
GOALS = {"08-two-link-tracking": 1.5}
DEFAULT_GOAL = 1.25


def _execute(nb: nbformat.NotebookNode, cwd: Path) -> float:
    return _execute_split(nb, cwd)[0]


def _execute_split(nb: nbformat.NotebookNode, cwd: Path) -> tuple[float, float]:
    """Execute ``nb`` in a fresh kernel; return (total seconds, seconds after the last cell).

    The second figure is the kernel's graceful shutdown: the shutdown request, the kernel
    process's exit (the interpreter's teardown) and jupyter_client's clean-up. The kernel logs
    errors only (as ``make handouts``' kernels do): its start-up warning about plain TCP would
    otherwise be printed once per run, hundreds of times."""
    last = []
    client = NotebookClient(nb, timeout=900, kernel_name="python3",
                            resources={"metadata": {"path": str(cwd)}},
                            extra_arguments=["--IPKernelApp.log_level=ERROR"],
                            on_cell_executed=lambda **_: last.append(time.perf_counter()))
    start = time.perf_counter()
    client.execute(env=kernel_env())
    end = time.perf_counter()
    return end - start, end - (last[-1] if last else start)


# The instrumented run's first cell. Each wrapped call's time goes to its own category minus the
# time of wrapped calls inside it (so tight_layout inside Explorer() counts as layout, once);
# inside an "absorbing" category (the animation, which saves one figure per frame) nothing else
# is counted. The cyclic garbage collector's passes (``gc.callbacks``) are a category of their
# own, subtracted in the same way from the call they interrupted; they are counted from the end
# of the notebook's first code cell (its imports: those of the floor, and sympy's, which the
# import columns time whole) on, when _GC_ON sets the flag.
_PROBE = r"""
import gc as _pg, json as _pj, sys as _ps, time as _pt
_P_TOTALS, _P_STACK, _P_GC = {}, [], [0.0, False]


def _p_gc(phase, info):
    if phase == "start":
        _P_GC[0] = _pt.perf_counter()
        return
    elapsed = _pt.perf_counter() - _P_GC[0]
    if not _P_GC[1] or (_P_STACK and _P_STACK[-1][2]):
        return
    _P_TOTALS["garbage collection"] = _P_TOTALS.get("garbage collection", 0.0) + elapsed
    if _P_STACK:
        _P_STACK[-1][1] += elapsed


_pg.callbacks.append(_p_gc)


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
_GC_ON = "_P_GC[1] = True"
CATEGORIES = ("inline figures", "layout", "explorer", "animation")
RUNTIME = ("garbage collection", "kernel exit")
IMPORTS = ("sympy", "ipywidgets")


def _import_cost(module: str, repeats: int) -> float:
    """Median time to import ``module`` in a fresh interpreter that has imported ctrlnb."""
    code = ("import time, ctrlnb, matplotlib.pyplot\n"
            f"t = time.perf_counter(); import {module}; print(time.perf_counter() - t)")
    return statistics.median(
        float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                             text=True, cwd=ROOT).stdout) for _ in range(repeats))


def attribution(paths: list[Path], repeats: int) -> tuple[list[tuple[str, float, dict]], dict]:
    """Execute the floor notebook and each notebook ``repeats`` times with the probe, in rounds.

    Returns ``(stem, total, seconds by category)`` rows, each from the notebook's run of median
    total, and ``{"import sympy": s, "import ipywidgets": s, "floor": s, "floor exit": s}``: the
    import costs and the probed floor notebook's median total and shutdown. A notebook's imports
    count when it imported the module; its "kernel exit" is its shutdown beyond the floor's.
    The floor carries the same probe cells, so the probe's own cost is not charged to the
    notebooks.
    """
    costs = {f"import {m}": _import_cost(m, repeats) for m in IMPORTS}
    floors, runs = [], {path.stem: [] for path in paths}
    for _ in range(repeats):
        floors.append(_instrumented(_floor_notebook()))
        for path in paths:
            runs[path.stem].append(_instrumented(nbformat.read(path, as_version=4)))
    costs["floor"] = statistics.median(total for total, _, _ in floors)
    costs["floor exit"] = statistics.median(shutdown for _, shutdown, _ in floors)
    rows = []
    for stem, done in runs.items():
        total, shutdown, report = sorted(done, key=lambda r: r[0])[len(done) // 2]
        seconds = {k: report["totals"].get(k, 0.0) for k in CATEGORIES + RUNTIME[:1]}
        seconds["kernel exit"] = shutdown - costs["floor exit"]
        seconds.update({f"import {m}": costs[f"import {m}"] if m in report["modules"] else 0.0
                        for m in IMPORTS})
        rows.append((stem, total, seconds))
    return rows, costs


def inject_cells(nb: nbformat.NotebookNode, before: str = "",
                 after: str = "") -> nbformat.NotebookNode:
    """Insert code cells around ``nb``'s first code cell (its imports), in place; return ``nb``.

    ``before`` goes in front of that cell, ``after`` right behind it; an empty string adds no
    cell. Used by the instrumented runs here and by :mod:`benchmarks.suite_variants`.
    """
    first = next(i for i, cell in enumerate(nb.cells) if cell.cell_type == "code")
    if after:
        nb.cells.insert(first + 1, nbformat.v4.new_code_cell(after))
    if before:
        nb.cells.insert(first, nbformat.v4.new_code_cell(before))
    return nb


def _instrumented(nb: nbformat.NotebookNode) -> tuple[float, float, dict]:
    """One execution of ``nb`` with the probe: (total s, shutdown s, the probe's report)."""
    inject_cells(nb, after=_GC_ON)
    nb.cells.insert(0, nbformat.v4.new_code_cell(_PROBE))
    nb.cells.append(nbformat.v4.new_code_cell(_PROBE_REPORT))
    total, shutdown = _execute_split(nb, NOTEBOOKS)
    text = "".join(o.get("text", "") for o in nb.cells[-1].outputs)
    return total, shutdown, json.loads(text.split("@@ctrlnb-probe", 1)[1])


def figure_floor(repeats: int) -> float:
    """Median seconds to build, draw and PNG-encode one two-panel lecture figure (states and
    control, a legend and an eigenvalue title, 801 samples, 7 x 5 in at 100 dpi) with no layout
    pass at all: no ``tight_layout``, no ``bbox_inches="tight"``, no pyplot. A lower bound on
    what each inline figure of the notebooks costs."""
    import io

    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.linspace(0.0, 8.0, 801)
    x1, x2 = 3 * np.exp(-2 * t) - 2 * np.exp(-3 * t), -6 * np.exp(-2 * t) + 6 * np.exp(-3 * t)

    def once() -> float:
        start = time.perf_counter()
        fig = Figure(figsize=(7, 5), dpi=100)
        FigureCanvasAgg(fig)
        ax1, ax2 = fig.subplots(2, 1, gridspec_kw={"hspace": 0.45})
        ax1.plot(t, x1, label="$x_1$")
        ax1.plot(t, x2, label="$x_2$")
        ax1.legend()
        ax1.set(xlabel="time", ylabel="states", title=r"$\lambda_A$ are -2 and -3")
        ax2.plot(t, -6 * x1 - 5 * x2)
        ax2.set(xlabel="time", ylabel="Control")
        fig.canvas.print_figure(io.BytesIO(), format="png", dpi=fig.dpi)
        return time.perf_counter() - start

    once()  # fonts, mathtext parser
    return statistics.median(once() for _ in range(repeats))


def count_figures(paths: list[Path]) -> int:
    """The PNG outputs committed in the notebooks (the inline figures)."""
    return sum("image/png" in out.get("data", {})
               for path in paths for cell in nbformat.read(path, as_version=4).cells
               if cell.cell_type == "code" for out in cell.outputs)


def _floor_notebook() -> nbformat.NotebookNode:
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import numpy as np\nimport ctrlnb\n%matplotlib inline")])


def _paths() -> list[Path]:
    return sorted(NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))


def suite_time(repeats: int) -> tuple[list[tuple[str, float, list[float]]], float]:
    """Execute the floor notebook and every notebook in ``repeats`` rounds; return the medians.

    Each round runs the floor notebook, then each notebook once, in a fresh kernel; a notebook's
    time is its median over the rounds (with its runs, for the table), the floor's the median of
    its runs. Interleaving the rounds lets a change in the machine's load reach the floor and the
    notebooks alike. One untimed floor run comes first, so that one-off costs of the first kernel
    launch (this process's kernel-manager set-up, cold disk caches; a few seconds on some runs,
    nothing on others) are not charged to the first notebook. The medians also absorb an
    occasional stall of the kernel's graceful shutdown: jupyter_client waits half of its
    ``shutdown_wait_time`` (2.5 s) before terminating a kernel that has not exited, which happened
    in 7 of 90 runs of three one-cell notebooks, the floor notebook among them (3 of 30), and in
    3 of 30 runs of a notebook with nothing but ``print(1)``, without ctrlnb.
    """
    paths = _paths()
    _execute(_floor_notebook(), NOTEBOOKS)
    floors, runs = [], {path.stem: [] for path in paths}
    for k in range(repeats):
        floors.append(_execute(_floor_notebook(), NOTEBOOKS))
        for path in paths:
            print(f"  round {k + 1}/{repeats}: executing {path.name}", flush=True)
            runs[path.stem].append(_execute(nbformat.read(path, as_version=4), NOTEBOOKS))
    rows = [(stem, statistics.median(times), times) for stem, times in runs.items()]
    return rows, statistics.median(floors)


def _explorer_factories() -> list[tuple[str, object]]:
    """(stem, factory) of every registered explorer whose notebook exists. An explorer that
    does not import fails the benchmark: its row would otherwise be missing from the table
    without a word (it once was, when a module was edited during a run)."""
    from ctrlnb.explorers import REGISTRY, get

    return [(stem, get(stem)) for stem in REGISTRY if (NOTEBOOKS / f"{stem}.ipynb").exists()]


def redraw_rows(quick: bool) -> list[tuple[str, float, float, float, float]]:
    """Time every registered explorer: (stem, redraw median, floor median, ratio, goal)."""
    from ctrlnb.widgets import time_redraw

    rows = []
    for stem, factory in _explorer_factories():
        print(f"  timing the {stem} explorer", flush=True)
        timing = time_redraw(factory(), repeats=3 if quick else 7)
        rows.append((stem, timing["redraw"], timing["floor"], timing["ratio"],
                     GOALS.get(stem, DEFAULT_GOAL)))
    return rows


def sharpness_rows(quick: bool) -> list[tuple[str, float, float, int, int]]:
    """Every registered explorer at ``pixel_ratio`` 1 and 2, timed alternately:
    (stem, redraw median at 1, at 2, PNG bytes at 1, at 2)."""
    import os

    from ctrlnb.widgets import PIXEL_RATIO_ENV, time_redraw

    def build(factory, ratio: int):
        """The notebook's explorer, with the ratio a student would set in the environment."""
        before = os.environ.get(PIXEL_RATIO_ENV)
        os.environ[PIXEL_RATIO_ENV] = str(ratio)
        try:
            return factory()
        finally:
            if before is None:
                del os.environ[PIXEL_RATIO_ENV]
            else:
                os.environ[PIXEL_RATIO_ENV] = before

    rows = []
    for stem, factory in _explorer_factories():
        print(f"  timing the {stem} explorer at pixel_ratio 1 and 2", flush=True)
        explorers = {ratio: build(factory, ratio) for ratio in (1, 2)}
        assert all(ex.pixel_ratio == ratio for ratio, ex in explorers.items())
        times: dict = {1: [], 2: []}
        for _ in range(2 if quick else 3):      # alternate, so that load hits both alike
            for ratio, ex in explorers.items():
                times[ratio].append(time_redraw(ex, repeats=1)["redraw"])
        rows.append((stem, statistics.median(times[1]), statistics.median(times[2]),
                     len(explorers[1].png), len(explorers[2].png)))
    return rows


def _sharpness_section(quick: bool) -> list[str]:
    rows = sharpness_rows(quick)
    if not rows:
        return []
    out = ["", "Sharper live images: each explorer built with `pixel_ratio=1` (the default) and "
           "`pixel_ratio=2` (twice the pixels each way, for a high-DPI screen, on the same "
           "space of the page); the median redraw of a sweep of every control (`time_redraw`, "
           "the two explorers timed alternately) and the size of the default PNG, which is "
           "what each move sends to the browser. No goal: this is the cost of the option.", "",
           "| notebook | redraw at 1x (ms) | redraw at 2x (ms) | ratio | PNG at 1x (kB) "
           "| PNG at 2x (kB) | ratio |", "|---|---:|---:|---:|---:|---:|---:|"]
    for stem, one, two, b1, b2 in rows:
        out.append(f"| {stem} | {one * 1e3:.1f} | {two * 1e3:.1f} | {two / one:.2f} "
                   f"| {b1 / 1e3:.0f} | {b2 / 1e3:.0f} | {b2 / b1:.2f} |")
    return out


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
    out += _sharpness_section(quick)
    repeats = 1 if quick else 5
    rows, floor = suite_time(repeats=repeats)
    total = sum(t for _, t, _ in rows)
    budget = 1.5 * floor * len(rows)
    out += ["", f"Suite: {repeats} round(s), each executing the floor notebook (it only imports "
            "ctrlnb) and then every notebook, each in a fresh kernel (nbclient), after one untimed "
            "warm-up run; medians over the rounds (they absorb the occasional 2.5 s wait of a "
            "kernel's graceful shutdown, which the floor notebook shows too).", "",
            "| notebook | median execution (s) | runs (s) |", "|---|---:|---|"]
    out += [f"| {stem} | {t:.2f} | {', '.join(f'{x:.2f}' for x in times)} |"
            for stem, t, times in rows]
    if rows:
        verdict = "PASS" if total <= budget else "FAIL"
        out += [f"| **suite** | **{total:.2f}** | |", "",
                f"Floor notebook: {floor:.2f} s; goal: suite <= 1.5 x floor x {len(rows)} = "
                f"{budget:.2f} s; measured {total:.2f} s = {total / (floor * len(rows)):.2f} x "
                f"(floor x {len(rows)}): **{verdict}**."]
        out += _attribution_section(floor, repeats=1 if quick else 3)
    return "\n".join(out) + "\n"


def _attribution_section(floor: float, repeats: int) -> list[str]:
    """Markdown for (c): where each notebook's time over the floor goes."""
    print("  instrumented runs: where the time over the floor goes", flush=True)
    rows, costs = attribution(_paths(), repeats)
    keys = [f"import {m}" for m in IMPORTS] + list(CATEGORIES) + list(RUNTIME)
    out = ["", f"Where the time over the floor goes: {repeats} rounds of instrumented executions, "
           "each of the floor notebook and then of every notebook, all with the same probe "
           "cells; each row shows the notebook's run of median total, and \"over the floor\" "
           f"subtracts the probed floor notebook's median ({costs['floor']:.2f} s), so the "
           "probe's own cost is not charged to the notebooks. The probe times "
           "`Figure.tight_layout`, the inline backend's `print_figure`, `Explorer()`, the "
           "animation's `to_jshtml`, and the passes of Python's cyclic garbage collector (which "
           "walks every object the kernel holds) from the end of the notebook's first cell, its "
           "imports, on; each second is counted once, in the innermost of them (the collector's "
           "passes while ipywidgets is first imported, a few ms, also fall in that import's "
           f"cost). The imports of sympy ({costs['import sympy'] * 1e3:.0f} ms) and of "
           f"ipywidgets ({costs['import ipywidgets'] * 1e3:.0f} ms) are timed after ctrlnb in a "
           f"fresh interpreter (median of {repeats}) and counted for each notebook that imports "
           "them. \"kernel exit\" is the time from the last cell to the end of the kernel's "
           "graceful shutdown (a shutdown request, then waiting for the process to end; "
           "jupyter_client checks every 0.1 s, so each value is a multiple of about 0.1 s), "
           f"beyond the floor notebook's ({costs['floor exit']:.2f} s, median of {repeats}). "
           "\"other\" is the rest: the derivations, simulations, printing and building the "
           "figures' artists.", "",
           "| notebook | execution (s) | over the floor | " + " | ".join(keys) + " | other |",
           "|---|" + "---:|" * (len(keys) + 3)]
    sums = dict.fromkeys(keys + ["over", "other"], 0.0)
    stalled = []
    for stem, total, seconds in rows:
        over = total - costs["floor"]
        other = over - sum(seconds.values())
        for k in keys:
            sums[k] += seconds[k]
        sums["over"] += over
        sums["other"] += other
        cells = [f"{seconds[k]:.2f}" for k in keys]
        if seconds["kernel exit"] > 2.0:  # the graceful shutdown's 2.5 s wait (suite_time)
            stalled.append(stem)
            cells[keys.index("kernel exit")] += " (stalled)"
        out.append(f"| {stem} | {total:.2f} | {over:.2f} | " + " | ".join(cells)
                   + f" | {other:.2f} |")
    out.append(f"| **all** | | **{sums['over']:.2f}** | "
               + " | ".join(f"**{sums[k]:.2f}**" for k in keys) + f" | **{sums['other']:.2f}** |")
    headroom = 0.5 * floor * len(rows)
    imports = sum(sums[f"import {m}"] for m in IMPORTS)
    figures = sum(sums[k] for k in CATEGORIES)
    runtime = sum(sums[k] for k in RUNTIME)
    static = count_figures(_paths())
    explorers = sum(seconds["explorer"] > 0 for _, _, seconds in rows)
    fixed = imports + runtime + sums["other"]
    least = figure_floor(7)
    out += ["", f"The goal leaves {headroom:.2f} s (0.5 x floor x {len(rows)}) for everything the "
            "notebooks do beyond the floor (starting a kernel, importing ctrlnb, shutting "
            f"down). In these runs they take {sums['over']:.2f} s beyond it: the two imports "
            f"the derivations and sliders need {imports:.2f} s; the garbage collector and the "
            f"longer kernel exit {runtime:.2f} s; drawing (inline figures, layout, explorers' "
            f"first frames, the animation) {figures:.2f} s; the rest {sums['other']:.2f} s."]
    if stalled:
        out += ["", f"In these runs the shutdown of {', '.join(stalled)} stalled (the 2.5 s "
                "wait described above); its \"kernel exit\" and \"over the floor\" include "
                "that wait, and so do the sums."]
    if costs["floor exit"] > 1.0:
        out += ["", f"The floor notebook's shutdown took {costs['floor exit']:.2f} s (median): "
                "it stalled in most of these runs, so every \"kernel exit\" above is too low "
                "by about 2.5 s. Run `make bench` again."]
    if fixed >= headroom:
        verdict = (f"Even if drawing cost nothing, the notebooks would take {fixed:.2f} s beyond "
                   "the floor (the imports, the collector, the exit and the rest, which includes "
                   f"building the figures' artists), more than the {headroom:.2f} s the goal "
                   "leaves: faster drawing alone cannot meet it.")
    else:
        verdict = (f"With the imports, the collector, the exit and the rest as measured "
                   f"({fixed:.2f} s), the {static} inline figures and the {explorers} explorers' "
                   f"first frames would have to be drawn in {headroom - fixed:.2f} s, "
                   f"{(headroom - fixed) / max(static + explorers, 1) * 1e3:.0f} ms each.")
    out += ["", verdict + " One two-panel lecture figure with no layout pass at all (no "
            "`tight_layout`, no `bbox_inches=\"tight\"`, no pyplot) takes "
            f"{least * 1e3:.0f} ms to build, draw and encode (median of 7, in this process)."]
    return out

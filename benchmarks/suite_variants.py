"""Try a speed-up of the notebooks before adopting it: the suite with and without it, side by side.

A variant is code injected into every notebook as extra cells: ``before`` goes in front of the
notebook's first code cell (its imports), ``after`` right behind it. Each round executes the floor
notebook of :mod:`benchmarks.bench_notebooks` (it only imports ctrlnb), then every notebook once
per variant, each in a fresh kernel, so that a change in the machine's load reaches all variants
alike; a notebook's time is its median over the rounds. Not part of ``make bench``: it answers
"is this change worth making?", and docs/SUITE-TIME.md quotes its answers for the changes tried.

Usage::

    python -m benchmarks.suite_variants                      # every variant, 3 rounds
    python -m benchmarks.suite_variants gc-freeze --rounds 5 # one variant against "unchanged"
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

import nbformat

from benchmarks.bench_notebooks import NOTEBOOKS, _execute, _floor_notebook, _paths, inject_cells

#: name -> (cell before the first code cell, cell after it); "" for none.
VARIANTS = {
    "unchanged": ("", ""),
    # The inline backend draws each figure twice to crop it to its tight bounding box.
    "no-tight-bbox": ("%config InlineBackend.print_figure_kwargs = {'bbox_inches': None}", ""),
    # Move everything the imports created out of the cyclic collector's reach.
    "gc-freeze": ("", "import gc\ngc.freeze()"),
}


def _variant(path: Path, before: str, after: str) -> nbformat.NotebookNode:
    return inject_cells(nbformat.read(path, as_version=4), before, after)


def compare(names: list[str], rounds: int) -> str:
    """Run the rounds; return a Markdown table (suite time and ratio to floor x N per variant)."""
    paths = _paths()
    _execute(_floor_notebook(), NOTEBOOKS)  # untimed warm-up, as in bench_notebooks
    floors, runs = [], {name: {p.stem: [] for p in paths} for name in names}
    for k in range(rounds):
        floors.append(_execute(_floor_notebook(), NOTEBOOKS))
        for path in paths:
            for name in names:
                print(f"  round {k + 1}/{rounds}: {path.name} ({name})", flush=True)
                runs[name][path.stem].append(_execute(_variant(path, *VARIANTS[name]), NOTEBOOKS))
    floor = statistics.median(floors)
    lines = [f"Floor notebook {floor:.2f} s (median of {rounds}: "
             f"{', '.join(f'{f:.2f}' for f in floors)}); {len(paths)} notebooks.", "",
             "| variant | suite (s) | ratio to floor x N | vs unchanged (s) | "
             + " | ".join(p.stem[:2] for p in paths) + " |",
             "|---|---:|---:|---:|" + "---:|" * len(paths)]
    suites = {name: sum(statistics.median(t) for t in runs[name].values()) for name in names}
    for name in names:
        delta = (f"{suites[name] - suites['unchanged']:+.2f}" if "unchanged" in suites
                 else "")
        lines.append(f"| {name} | {suites[name]:.2f} | {suites[name] / (floor * len(paths)):.2f} "
                     f"| {delta} | "
                     + " | ".join(f"{statistics.median(t):.2f}" for t in runs[name].values())
                     + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="*", help=f"any of {list(VARIANTS)}; default: all")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    os.environ.pop("CTRLNB_PIXEL_RATIO", None)  # the defaults, as in `make bench`
    unknown = sorted(set(args.variants) - set(VARIANTS))
    if unknown:
        parser.error(f"unknown variant(s) {unknown}; choose from {list(VARIANTS)}")
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1; got {args.rounds}")
    names = ["unchanged"] + [v for v in (args.variants or VARIANTS) if v != "unchanged"]
    print(compare(names, args.rounds))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The README's benchmark figures, checked against the ``benchmarks/results.md`` they summarise.

``make bench`` rewrites ``benchmarks/results.md``; the README's table of the last run is copied
from it by hand. Here each number of that table's "measured" column (and of the sentence on the
sharper images' cost) is read back from ``results.md``, with the claims of the notebooks'
Markdown checks (``tests/notebook_claims.py``), so that a README left behind by a new run fails.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from notebook_claims import Claims

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
RESULTS = (ROOT / "benchmarks" / "results.md").read_text(encoding="utf-8")


def _tables(text: str) -> list[list[dict[str, str]]]:
    """Every Markdown table of ``text``: a list of rows, each ``{column header: cell}`` (a header
    that repeats gets ``#2``: the LTI table's two "ratio" columns)."""
    tables, lines = [], text.splitlines()
    for i, line in enumerate(lines[:-1]):
        if line.startswith("|") and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[i + 1].strip()):
            header = [c.strip() for c in line.strip("|").split("|")]
            names = [h if header[:k].count(h) == 0 else f"{h}#{header[:k].count(h) + 1}"
                     for k, h in enumerate(header)]
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                cells = [c.strip() for c in row.strip("|").split("|")]
                if len(cells) != len(names):     # a "|" inside a cell (|λ| in an errata table)
                    rows = []
                    break
                rows.append(dict(zip(names, cells, strict=True)))
            if rows:
                tables.append(rows)
    return tables


def _table(*headers: str) -> list[dict[str, str]]:
    """The one table of ``results.md`` whose columns start with ``headers``."""
    (table,) = [t for t in _tables(RESULTS) if list(t[0])[:len(headers)] == list(headers)]
    return table


def _numbers(rows, column: str) -> list[float]:
    return [float(re.sub(r"[x*%]", "", row[column])) for row in rows]


def _readme_row(benchmark: str) -> Claims:
    """The "measured" cell of the README's row for ``benchmark`` (its first cell starts so)."""
    (row,) = [r for r in _tables(README)[-1] if r["benchmark"].startswith(benchmark)]
    return Claims(f"README {benchmark}", row["measured"], noun="README",
                  source="benchmarks/results.md", rounds_equal=True)


def _line(pattern: str) -> re.Match:
    found = re.search(pattern, RESULTS)
    assert found, f"benchmarks/results.md no longer has a line like {pattern!r}"
    return found


def test_acker_row():
    ratios = _numbers(_table("order n"), "ratio ctrlnb / python-control")
    readme = _readme_row("`acker` error")
    readme.exact("median ratio {0.71}-{1.00} at every order", min(ratios), max(ratios))
    readme.verify()


def test_lti_simulator_row():
    rows = _table("case")
    readme = _readme_row("exact LTI simulator")
    # against the faster of the two tight solve_ivp runs (plain and precomputed right-hand side)
    speedups = [min(a, b) for a, b in zip(_numbers(rows, "ratio#2"), _numbers(rows, "ratio#3"),
                                          strict=True)]
    readme.exact("{15.8}x-{71.0}x faster", min(speedups), max(speedups))
    readme.exact("error {3.1e-13} or less", max(_numbers(rows, "exact err")))
    readme.exact("vs up to {3e-10}", max(_numbers(rows, "tight err") + _numbers(rows, "A_cl err")))
    readme.verify()


def test_arm_row():
    rows = {row["simulator"]: row for row in _table("simulator")}
    ours = rows["ctrlnb.arm.simulate (odeint/LSODA)"]
    theirs = rows["control.input_output_response (LSODA)"]
    readme = _readme_row("arm:")
    readme.exact("{23.5}x faster", float(theirs["ratio to ctrlnb"].rstrip("x")))
    readme.exact("({2.6} ms vs {61.4} ms)", float(ours["median (ms)"]),
                 float(theirs["median (ms)"]))
    readme.exact("error {6.0e-8}", float(ours["max error vs tight"]))
    readme.verify()


def test_redraw_rows():
    rows = _table("notebook", "redraw median (ms)", "floor median (ms)")
    ratios = {row["notebook"][:2]: float(row["ratio"]) for row in rows}
    lecture = [ratios[p] for p in ratios if p != "08"]
    readme = _readme_row("slider redraw vs the floor")
    readme.exact("{1.04}x-{1.11}x", min(lecture), max(lecture))
    readme.verify()
    arm = float(_table("redraw median (ms)")[0]["ratio"])  # 08, timed by the arm benchmark too
    readme = _readme_row("slider redraw vs its floor, notebook 08")
    if arm == ratios["08"]:
        readme.exact("{1.05}x both times it is timed", arm)
    else:
        readme.exact("{1.04}x-{1.05}x (timed twice)", min(arm, ratios["08"]),
                     max(arm, ratios["08"]))
    readme.verify()


def test_pixel_ratio_row_and_sentence():
    sharp = _table("notebook", "redraw at 1x (ms)", "redraw at 2x (ms)")
    redraw, png = _numbers(sharp, "ratio"), _numbers(sharp, "ratio#2")
    readme = _readme_row("live image at")
    readme.exact("redraw {1.30}x-{1.58}x, PNG {2.40}x-{2.47}x",
                 min(redraw), max(redraw), min(png), max(png))
    readme.verify()
    start = README.index("A redraw then takes")
    sentence = Claims("README sharper images", README[start:README.index("The default", start)],
                      noun="README", source="benchmarks/results.md", rounds_equal=True)
    sentence.exact("takes up to {1.6} times as long", max(redraw))
    sentence.exact("sends {2.4}-{2.5} times the bytes", min(png), max(png))
    sentence.verify()


def test_suite_row():
    found = _line(r"Floor notebook: ([\d.]+) s; goal: suite <= 1\.5 x floor x (\d+) = ([\d.]+) s; "
                  r"measured ([\d.]+) s = ([\d.]+) x")
    floor, count, budget, suite, ratio = (float(g) for g in found.groups())
    # the row's "floor notebook x 9" is the number of notebooks that run timed
    (row,) = [r for r in _tables(README)[-1] if r["benchmark"].startswith("notebook suite")]
    assert f"floor notebook x {count:g} " in row["benchmark"], (row["benchmark"], count)
    readme = _readme_row("notebook suite execution")
    readme.exact("{34.7} s vs a {28.5} s budget (floor {2.11} s): {1.82}x",
                 suite, budget, floor, ratio)
    readme.verify()
    tail = Claims("README suite sentence", README[README.index("The notebook suite misses"):],
                  noun="README", source="benchmarks/results.md", rounds_equal=True, prose=set())
    tail.exact("misses its goal: {1.82}x in the last run", ratio)
    sympy_ms = float(_line(r"The imports of sympy \((\d+) ms\)").group(1))
    tail.exact("sympy's import\ntook {230} ms", sympy_ms)
    # results.md says one of two things: drawing for free would still miss the goal (the
    # README gives both figures), or what would be left for each figure
    leaves = float(_line(r"The goal leaves ([\d.]+) s \(0\.5 x floor").group(1))
    if "Even if drawing cost nothing" in RESULTS:
        verdict = _line(r"Even if drawing cost nothing, the notebooks would take ([\d.]+) s "
                        r"beyond the floor .*? One two-panel lecture figure .*? takes (\d+) ms")
        rest, bare = (float(g) for g in verdict.groups())
        tail.exact("(in the last, {11.43} s against {9.51} s)", rest, leaves)
        tail.exact("bare two-panel figure takes {82}-125 ms", bare)
    else:
        budget = _line(r"With the imports, the collector, the exit and the rest as measured "
                       r"\(([\d.]+) s\), the (\d+) inline figures and the (\d+) explorers' "
                       r"first frames would have to be drawn in [\d.]+ s, (\d+) ms each\. One "
                       r"two-panel lecture figure .*? takes (\d+) ms")
        rest, figures, explorers, each, bare = (float(g) for g in budget.groups())
        tail.exact("in the last it took {9.94} s of the {10.30} s", rest, leaves)
        tail.exact("leave {11} ms to draw\neach of the {25} inline figures and the {8} explorers'",
                   each, figures, explorers)
        tail.exact("bare two-panel figure takes {125} ms", bare)
    tail.verify()


def test_arm_sentence():
    rows = {row["simulator"]: row for row in _table("simulator")}
    ratio = float(rows["control.input_output_response (LSODA)"]["ratio to ctrlnb"].rstrip("x"))
    assert ratio >= 20, "the arm misses its 20x goal again: rewrite the README's 'meets' sentence"
    start = README.index("The arm's simulator meets")
    tail = Claims("README arm sentence", README[start:README.index("## Licence", start)],
                  noun="README", source="benchmarks/results.md", rounds_equal=True, prose=set())
    tail.exact("meets its goal again: {23.5}x in the", ratio)
    ours = float(rows["ctrlnb.arm.simulate (odeint/LSODA)"]["median (ms)"])
    tail.exact("took 2.4 ms, 2.5 ms and\n{2.6} ms", ours)
    tail.verify()


def test_handouts_row():
    wall = float(_line(r"the median wall time is ([\d.]+) s").group(1))
    pages = {row["page"]: float(row["size (MB)"]) for row in _table("page")}
    largest = max(pages, key=pages.get)
    readme = _readme_row("`make handouts`")
    readme.exact("{165} s; largest page {4.05} MB ({08})", wall, pages[largest],
                 float(largest[:2]))
    readme.verify()


def test_every_readme_row_is_checked():
    benchmarks = [row["benchmark"] for row in _tables(README)[-1]]
    checked = ["`acker` error", "exact LTI simulator", "arm:", "slider redraw vs the floor",
               "slider redraw vs its floor, notebook 08", "live image at",
               "notebook suite execution", "`make handouts`"]
    unchecked = [b for b in benchmarks if not any(b.startswith(c) for c in checked)]
    assert not unchecked, f"README benchmark rows without a check here: {unchecked}"


@pytest.mark.parametrize("header", ["order n", "simulator", "case", "page", "redraw median (ms)"])
def test_the_results_tables_are_found(header):
    assert _table(header)


def test_a_quick_run_leaves_the_committed_results_alone():
    # `python -m benchmarks --quick` is a smoke run: its fewer repeats would replace the figures
    # this module holds the README to, so it writes results-quick.md (ignored by git) instead
    from benchmarks.__main__ import output_path

    assert output_path(quick=False).name == "results.md"
    assert output_path(quick=True).name == "results-quick.md"
    assert output_path(quick=True, output=Path("x.md")) == Path("x.md")
    assert "benchmarks/results-quick.md" in (ROOT / ".gitignore").read_text().split()

"""The lecture's plot cells, checked against the notebook figures that reproduce them.

Each example of the MEC 560 notes (``tests/test_lecture_examples.py`` checks its numbers) is
followed by a MATLAB plot cell: ``subplot(2,1,1)``, the states, ``axis([0 25 -1 1])``, a
``title`` with the closed-loop eigenvalues ``num2str(d(1,1))`` ...; ``subplot(2,1,2)``, the
control. The notebooks reproduce "the lecture's ode45 plots of states and control, with the
closed-loop eigenvalues in the title as the lecture does" in their ``fig-...`` cells. Here the
notes' plot code is read and each figure is held to it.

Notes
-----
Where the notes are, and the cells
    As for the examples: :func:`test_lecture_examples.load_lecture` (the notes of
    ``$CTRLNB_NOTES``, else ``<repo>/../shared/seeds``; a skip without them) and its cell
    reader (``In [NN]:``, "In" followed by a no-break space or a space). The example numbers
    (``Tspan``, the loop of ``[v,d] = eig(A-B*K)``) come from its :data:`EXAMPLES` table and
    the notebook's side of an example from its :func:`simulation_call`.

The plot code (:func:`read_plot`; no MATLAB is evaluated)
    A cell's lines, each with its ``%`` comment removed (a ``%`` inside a '...' string is
    kept; ``%axis([0 25 -10 10])`` is a comment, not a statement), are split into statements
    at the ``;`` and ``,`` that are outside brackets, parentheses and strings. Then

    - ``subplot(R,C,k)`` starts panel k of an R x C grid; every call must use the same grid,
      a panel is started once, and k is between 1 and R C. A cell without ``subplot`` is one
      panel (1 x 1);
    - ``axis([x0 x1 y0 y1])`` (the matrix read by :func:`test_lecture_examples.parse_value`,
      1 x 4, x0 < x1, y0 < y1) sets the limits of the current panel; any other ``axis(...)``
      form, a second ``axis`` in one panel or an ``axis`` before the first ``subplot`` fails;
    - ``title(...)`` titles the current panel; its eigenvalues are its ``num2str(d(i,i))``
      (``d`` the diagonal of ``[v,d] = eig(A-B*K)`` of the example cell, which must contain
      that statement): a ``num2str`` of anything else, an off-diagonal ``d(i,j)``, the same
      ``d(i,i)`` twice or a second title in one panel fails;
    - ``legend('a','b',...)`` gives the current panel's legend entries, in order: strings only
      (a MATLAB ``''`` is a quote); any other argument, or a second legend in one panel,
      fails;
    - ``xlabel('...')`` and ``ylabel('...')`` give the current panel's x and y labels: one
      string each (``''`` a quote); any other argument (a variable, a second string such as
      ``'FontSize'``), another form (``xlabel time``) or a second ``xlabel`` (``ylabel``) in
      one panel fails.

    An ``axis``, ``title``, ``legend``, ``xlabel`` or ``ylabel`` before the first ``subplot``
    of a cell that calls ``subplot`` fails (which panel is it?). Anything else (``plot``,
    ``err2 = ...``) is not read here: ``plot``'s arguments are evaluated by
    ``tests/test_lecture_dynamics.py`` (:func:`test_lecture_dynamics.plotted_lines`), which
    fails on a quoted argument (a line style such as ``'--'`` or ``'r'``, or a property such
    as ``'LineWidth'``): styles are not compared yet. The notes' 16 ``plot`` calls (In [10] to
    In [32]) give none: each is ``plot(X1,Y1,X2,Y2,...)`` with data only, e.g.
    ``plot(t,x(:,1),t,4*ones(size(t)))``, so MATLAB's default colours and solid lines.

The table (:data:`FIGURES`)
    One entry per plot cell of the notes (every cell that calls ``subplot``; a cell added to or
    removed from the notes fails until the table follows): the example cell whose run it plots
    (it must be the last ``ode45`` cell before it in the notes' file, and an entry of
    :data:`test_lecture_examples.EXAMPLES`, which gives the notebook and the simulating cell),
    and the notebook's figure cell (:meth:`notebook_claims.NotebookRun.figure`: the one figure
    that cell draws).

    =======  =======  ==  =======================  =============================================
    plot     example  nb  figure cell              deliberate differences
    =======  =======  ==  =======================  =============================================
    In [10]  In [12]  02  fig-regulator            none
    In [15]  In [14]  03  fig-set-point            none
    In [17]  In [16]  04  fig-integral-action      none
    In [19]  In [18]  05  fig-sinusoid             legend: sin(2t) (Erratum 5.2)
    In [22]  In [21]  05  fig-sinusoid-integrator  legend: sin(2t) (Erratum 5.2)
    In [25]  In [23]  06  fig-windup               none
    In [28]  In [27]  06  fig-saturated-step       none
    In [32]  In [33]  07  fig-lecture-actuator     title: all 4 eigenvalues (7.5); legend (5.2)
    =======  =======  ==  =======================  =============================================

    Three figures' legends name the reference ``sin(2t)`` where the notes' say ``sin(t)``
    (Erratum 5.2 of notebook 05: In [19] and In [22] there, and In [32] of notebook 07's
    actuator example, which 5.2 names too).

    Fields for a deliberate difference (each with its reason, each checked to be one, so that
    a stale entry fails too): ``legend`` (a panel's legend entry the notebook writes
    differently: ``{(panel, entry): (the notebook's label, reason)}``; a reason that names
    "Erratum N.M" needs that box in notebook 0N), ``labels`` (a panel's axis label the
    notebook writes differently from the notes' ``xlabel`` or ``ylabel``: ``{(panel, "x" or
    "y"): (the notebook's label, reason)}``, checked as the ``legend`` entries are; an entry
    for an axis the notes leave bare fails too: no figure has one), ``extra_panels`` (axes a
    notebook adds, e.g. a pole plot, after the notes' panels: none does), ``limits`` (a
    panel's x or y limits that differ from the notes' ``axis``, e.g. because they clip the
    curve: none does) and ``title_count`` (the number of eigenvalues the notebook's title
    lists instead of the notes' count). In [32] titles the four-state loop of In [33] with
    ``d(1,1)``, ``d(2,2)`` and ``d(3,3)``, three of four; notebook 07 lists all four and says
    so in its Erratum 7.5 (the box must be there).
    Notebook 07's ``fig-consistent-actuator`` (the consistent plant of Erratum 7.2) is not the
    lecture's run and is not in the table.

What is compared
    - The panels: the figure has as many axes as the notes' cell draws panels (+
      ``extra_panels``), and the first of them, in the order of the panels' k, are laid out as
      the notes' grid (``get_subplotspec().get_geometry()``: R, C and panel k at index k - 1).
    - Each ``axis([x0 x1 y0 y1])`` of panel k: the notebook's panel k has exactly those
      ``get_xlim()`` and ``get_ylim()``.
    - A title with eigenvalues in panel k: the notebook's panel k's title ends in
      ``... are v1, v2 and v3`` (or ``is v1``; :func:`ctrlnb.eigenvalue_title`'s sentence, real
      or ``a+bi`` values) with as many values as the notes' title (or ``title_count``), each
      within :data:`TITLE_TOL` (4 decimals) of a different eigenvalue of the example's loop,
      ``eig(sim.A - sim.B @ sim.K)`` of the example's simulation call; with all of them listed,
      they are the loop's eigenvalues as a multiset.
    - Every line of every notes panel starts at the notes' ``Tspan`` start and ends at its last
      point (:class:`test_lecture_examples.MatlabRange` ``.end``), within 1e-12 (a panel must
      have at least one line).
    - A panel's ``legend``: the notebook's panel has a legend with the same entries in the same
      order, each read without TeX (:func:`plain_label`: ``$x_{des}$`` is ``x_{des}``,
      ``$\\sin(2t)$`` is ``sin(2t)``), except the table's ``legend`` entries.
    - Each ``xlabel``/``ylabel`` of panel k: the notebook's panel k has the same x (y) label
      (``get_xlabel()``, ``get_ylabel()``), both read by :func:`plain_label` (TeX and spaces
      are no difference), except the table's ``labels`` entries. An axis the notes leave bare
      is not compared: the notebook may add its own label there for students, e.g. ``time``
      on an axis the notes do not label (In [10], In [15] and In [17] label both axes of both
      panels; In [19] to In [32] label none, and the notebooks' figures label them ``time``,
      ``states`` and ``Control`` as In [10] does).

    Not compared here: what is plotted (which state, the control, the references:
    ``tests/test_lecture_dynamics.py`` computes each line of the notes' ``plot`` from the notes'
    own run and compares it with the figure's), line styles and colours (the notes give none;
    a style string in a notes ``plot`` fails that file's reader, see "The plot code"), the
    title's words (``\\lambda_A`` or ``\\lambda_As``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import nbformat
import numpy as np
import pytest
from notebook_claims import NOTEBOOKS
from test_errata_quotes import BOXES
from test_lecture_examples import (
    EXAMPLES,
    GRID_TOL,
    MatlabRange,
    MatlabSyntaxError,
    NotesCell,
    Source,
    _cell,
    _File,
    _num,
    assert_table_covers,
    lecture_cells,
    load_lecture,
    parse_value,
    show,
    simulates,
    simulation_call,
)

TITLE_TOL = 5e-5 + 1e-12    # a title's eigenvalue (4 decimals), against the loop's


# --------------------------------------------------------------------------- the plot code


def strip_comment(line: str) -> str:
    """The line without its ``%`` comment (a ``%`` inside a '...' string is kept)."""
    in_string = False
    prev = ""
    for i, ch in enumerate(line):
        if ch == "'":
            if in_string:
                in_string = False
            elif not (prev.isalnum() or prev in "_)]}'."):
                in_string = True            # else a transpose: t'
        elif ch == "%" and not in_string:
            return line[:i]
        prev = ch
    return line


def statements(line: str, separators: str = ";,") -> list[str]:
    """The statements of a comment-free line: split at ``;`` and ``,`` outside (), [], {} and
    strings (with ``separators=","``, the arguments of a call's parentheses)."""
    out, depth, start, in_string, prev = [], 0, 0, False, ""
    for i, ch in enumerate(line):
        if ch == "'":
            if in_string:
                in_string = False
            elif not (prev.isalnum() or prev in "_)]}'."):
                in_string = True
        elif not in_string:
            if ch in "([{":
                depth += 1
            elif ch in ")]}":
                depth -= 1
            elif ch in separators and depth == 0:
                out.append(line[start:i])
                start = i + 1
        prev = ch
    out.append(line[start:])
    return [s.strip() for s in out if s.strip()]


@dataclass
class Panel:
    """One panel of a notes plot cell: its limits, its title's ``d(i,i)`` indices, its legend
    and its axis labels."""

    number: int
    limits: tuple[float, float, float, float] | None = None
    limits_said: str = ""
    title: tuple[int, ...] | None = None        # the i of each num2str(d(i,i))
    title_said: str = ""
    legend: tuple[str, ...] | None = None       # the legend's entries, in order
    legend_said: str = ""
    labels: dict[str, str] = field(default_factory=dict)        # "x"/"y" -> xlabel/ylabel
    labels_said: dict[str, str] = field(default_factory=dict)
    where: dict[str, str] = field(default_factory=dict)


@dataclass
class Plot:
    """A notes plot cell: its subplot grid and its panels by number."""

    cell: NotesCell
    grid: tuple[int, int]
    panels: dict[int, Panel]


_SUBPLOT = re.compile(r"subplot\s*\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)")
_AXIS = re.compile(r"axis\s*\((.*)\)")
_TITLE = re.compile(r"title\s*\((.*)\)")
_NUM2STR_D = re.compile(r"num2str\(\s*d\(\s*(\d+)\s*,\s*(\d+)\s*\)\s*\)")
_LEGEND = re.compile(r"legend\s*\((.*)\)")
_LABEL = re.compile(r"([xy])label\s*\((.*)\)")
_LABEL_START = re.compile(r"[xy]label\b")
_STRINGS = re.compile(r"\s*'((?:[^']|'')*)'\s*(?:,|$)")


def legend_entries(args: str) -> tuple[str, ...] | None:
    """The strings of ``legend``'s (or a label's) arguments (``'x_1','sin(t)'``), or None if any
    argument is not a string."""
    entries, pos = [], 0
    while pos < len(args):
        m = _STRINGS.match(args, pos)
        if not m or m.end() == pos:
            return None
        entries.append(m[1].replace("''", "'"))
        pos = m.end()
    return tuple(entries) if entries else None


def plain_label(label: str) -> str:
    """A legend entry or axis label without TeX, as the notes write one: no ``$``, no backslash
    before a function name, no spaces, no braces around one character (``$\\sin(2t)$`` ->
    ``sin(2t)``, ``$x_{1}$`` -> ``x_1``)."""
    text = re.sub(r"\\([A-Za-z]+)", r"\1", label.replace("$", ""))
    return re.sub(r"\{(\w)\}", r"\1", re.sub(r"\s+", "", text))


def read_plot(cell: NotesCell) -> Plot:
    """The panels of a plot cell (module Notes); MatlabSyntaxError for what is not read."""
    grid: tuple[int, int] | None = None
    panels: dict[int, Panel] = {}
    current: Panel | None = None
    loose: list[str] = []           # axis/title/legend/label statements before any subplot

    def fail(lineno: int, what: str):
        raise MatlabSyntaxError(f"In [{cell.number}], {cell.file}, line {lineno}: {what}")

    for lineno, line in cell.lines:
        for stmt in statements(strip_comment(line)):
            where = f"{cell.file}, line {lineno}"
            m = _SUBPLOT.fullmatch(stmt)
            if stmt.startswith("subplot") and not m:
                fail(lineno, f"not subplot(R,C,k): {stmt!r}")
            if m:
                if loose:
                    fail(lineno, f"{'; '.join(loose)} before the cell's first subplot: which "
                                 "panel is it?")
                rows, cols, k = (int(g) for g in m.groups())
                if grid is not None and (rows, cols) != grid:
                    fail(lineno, f"{stmt!r}: a {rows} x {cols} grid, the cell's earlier "
                                 f"subplots a {grid[0]} x {grid[1]} one")
                grid = (rows, cols)
                if not 1 <= k <= rows * cols:
                    fail(lineno, f"{stmt!r}: panel {k} of a {rows} x {cols} grid")
                if k in panels:
                    fail(lineno, f"{stmt!r}: panel {k} is started twice")
                current = panels[k] = Panel(k)
                continue
            a, t, g = _AXIS.fullmatch(stmt), _TITLE.fullmatch(stmt), _LEGEND.fullmatch(stmt)
            lab = _LABEL.fullmatch(stmt)
            if (stmt.startswith("axis") and not a or stmt.startswith("title(") and not t
                    or stmt.startswith("legend") and not g or _LABEL_START.match(stmt) and not lab):
                fail(lineno, f"not read: {stmt!r}")
            if not (a or t or g or lab):
                continue
            if grid is None:
                loose.append(f"{stmt!r} (line {lineno})")
                current = panels.setdefault(1, Panel(1))
            if lab:
                which, text = lab[1], legend_entries(lab[2])
                if text is None or len(text) != 1:
                    fail(lineno, f"{stmt!r}: not {which}label('...') with one string")
                if which in current.labels:
                    fail(lineno, f"{stmt!r}: a second {which}label in panel {current.number} "
                                 f"(the first: {current.labels_said[which]!r})")
                current.labels[which], current.labels_said[which] = text[0], stmt
                current.where[f"{which}label"] = where
            elif g:
                entries = legend_entries(g[1])
                if entries is None:
                    fail(lineno, f"{stmt!r}: not legend('a','b',...) with strings only")
                if current.legend is not None:
                    fail(lineno, f"{stmt!r}: a second legend in panel {current.number} (the "
                                 f"first: {current.legend_said!r})")
                current.legend, current.legend_said, current.where["legend"] = \
                    entries, stmt, where
            elif a:
                try:
                    value = parse_value(a[1])
                except MatlabSyntaxError as err:
                    fail(lineno, f"{stmt!r}: not axis([x0 x1 y0 y1]): {err}")
                if (not isinstance(value, np.ndarray) or value.shape != (1, 4)
                        or not (value[0, 0] < value[0, 1] and value[0, 2] < value[0, 3])):
                    fail(lineno, f"{stmt!r}: not axis([x0 x1 y0 y1]) with x0 < x1, y0 < y1")
                if current.limits is not None:
                    fail(lineno, f"{stmt!r}: a second axis in panel {current.number} "
                                 f"(the first: {current.limits_said!r})")
                current.limits = tuple(float(v) for v in value[0])
                current.limits_said, current.where["axis"] = stmt, where
            else:
                found = _NUM2STR_D.findall(t[1])
                if t[1].count("num2str(") != len(found):
                    fail(lineno, f"{stmt!r}: a num2str of something other than d(i,i)")
                if not found:
                    continue
                if any(i != j for i, j in found):
                    fail(lineno, f"{stmt!r}: an off-diagonal d(i,j)")
                indices = tuple(int(i) for i, _ in found)
                if len(set(indices)) != len(indices):
                    fail(lineno, f"{stmt!r}: the same eigenvalue twice")
                if current.title is not None:
                    fail(lineno, f"{stmt!r}: a second title in panel {current.number}")
                current.title, current.title_said, current.where["title"] = indices, stmt, where
    if grid is None:
        grid = (1, 1)
        panels.setdefault(1, Panel(1))
    return Plot(cell, grid, panels)


# --------------------------------------------------------------------------- the titles

_VALUE = re.compile(r"([+-]?\d+(?:\.\d*)?(?:e[+-]?\d+)?)(?:([+-](?:\d+(?:\.\d*)?)?)i)?")


def title_values(title: str) -> list[complex] | None:
    """The eigenvalues of ``"... are v1, v2 and v3"`` (or ``"... is v1"``), or None."""
    m = re.search(r"\b(?:are|is)\s+(.*)$", title)
    if not m:
        return None
    values = []
    for word in re.split(r",\s*|\s+and\s+", m[1].strip()):
        v = _VALUE.fullmatch(word.strip())
        if not v:
            return None
        imag = v[2]
        imag = 0.0 if imag is None else float(imag + "1" if imag in "+-" else imag)
        values.append(complex(float(v[1]), imag))
    return values


def unmatched(shown: list[complex], loop: np.ndarray) -> list[complex]:
    """The title's values with no (different) eigenvalue of the loop within TITLE_TOL."""
    free = list(np.ravel(loop).astype(complex))
    missing = []
    for value in shown:
        near = [k for k, z in enumerate(free) if abs(z - value) <= TITLE_TOL]
        if near:
            free.pop(near[0])
        else:
            missing.append(value)
    return missing


# --------------------------------------------------------------------------- the table


@dataclass(frozen=True)
class Figure:
    """A notes plot cell and the notebook figure that reproduces it (module Notes)."""

    plot: str                               # the notes' plot cell
    example: str                            # the notes' example cell it plots (EXAMPLES)
    cell: str                               # the notebook's figure cell
    extra_panels: tuple[int, str] = (0, "")             # axes added after the notes' panels
    limits: dict = field(default_factory=dict)          # {(panel, "x"|"y"): reason}
    title_count: tuple[int, str] | None = None          # (values listed, reason)
    erratum: str | None = None                          # the notebook's box for the difference
    legend: dict = field(default_factory=dict)          # {(panel, entry): (label, reason)}
    labels: dict = field(default_factory=dict)          # {(panel, "x"|"y"): (label, reason)}

    @property
    def notebook(self) -> str:
        return EXAMPLES[self.example].notebook


#: The reason for the reference's legend entry sin(2t), where the notes write sin(t).
SIN_2T = "the reference is sin(w t) with w = 2 (Erratum 5.2)"

#: Notes plot cell -> the notebook figure (the table of the module Notes).
FIGURES = {f.plot: f for f in [
    Figure("10", "12", "fig-regulator"),
    Figure("15", "14", "fig-set-point"),
    Figure("17", "16", "fig-integral-action"),
    Figure("19", "18", "fig-sinusoid", legend={(1, 2): ("sin(2t)", SIN_2T)}),
    Figure("22", "21", "fig-sinusoid-integrator", legend={(1, 2): ("sin(2t)", SIN_2T)}),
    Figure("25", "23", "fig-windup"),
    Figure("28", "27", "fig-saturated-step"),
    Figure("32", "33", "fig-lecture-actuator",
           title_count=(4, "the notes' title lists d(1,1) to d(3,3), three of the four "
                           "eigenvalues of In [33]'s loop; notebook 07 lists all four"),
           erratum="7.5", legend={(1, 2): ("sin(2t)", SIN_2T)}),
]}


# --------------------------------------------------------------------------- the legends

_ERRATUM = re.compile(r"\bErratum (\d+)\.(\d+)\b")


def has_box(notebook: str, number: str) -> bool:
    """Whether notebook ``notebook`` ("05") has the box of Erratum ``number`` ("5.2"), as the
    erratum quotes' parser (:data:`test_errata_quotes.BOXES`) reads the boxes."""
    return any(box.notebook[:2] == notebook and box.number == number for box in BOXES)


def erratum_problems(k: int, reason: str | None) -> list[str]:
    """Each "Erratum N.M" a table reason for panel k names whose box notebook 0N lacks."""
    return [f"panel {k}: the table's reason names Erratum {major}.{minor}, which notebook "
            f"{int(major):02d} has no box for"
            for major, minor in _ERRATUM.findall(reason or "")
            if not has_box(f"{int(major):02d}", f"{major}.{minor}")]


def legend_problems(entry: Figure, k: int, panel: Panel, ax) -> list[str]:
    """How panel k's legend in the figure differs from the notes' (module Notes)."""
    table = {e: v for (p, e), v in entry.legend.items() if p == k}
    if panel.legend is None:
        return [f"panel {k}: the table gives legend entries {sorted(table)}, but the notes' "
                "panel has no legend"] if table else []
    legend = ax.get_legend()
    shown = [plain_label(t.get_text()) for t in legend.get_texts()] if legend else []
    said = f"\n    the notes' code ({panel.where['legend']}): {panel.legend_said}"
    if len(shown) != len(panel.legend):
        return [f"panel {k}: legend {shown or 'none'}, the notes' {list(panel.legend)}{said}"]
    problems = []
    for e, (want, got) in enumerate(zip(panel.legend, shown, strict=True), 1):
        label, reason = table.get(e, (None, None))
        if label is None and got != want:
            problems.append(f"panel {k}: legend entry {e} is {got!r}, the notes' {want!r}{said}")
        elif label is not None:
            if not reason:
                problems.append(f"panel {k}: the table's legend entry {e} ({label!r}) needs its "
                                "reason")
            elif label == want:
                problems.append(f"panel {k}: the table's legend entry {e} ({label!r}) is the "
                                "notes' own label now: remove it from the table")
            elif got != label:
                problems.append(f"panel {k}: legend entry {e} is {got!r}, the table's "
                                f"{label!r} ({reason}){said}")
            problems += erratum_problems(k, reason)
    for e in sorted(set(table) - set(range(1, len(panel.legend) + 1))):
        problems.append(f"panel {k}: the table gives legend entry {e}, the notes' legend has "
                        f"{len(panel.legend)}")
    return problems


def label_problems(entry: Figure, k: int, panel: Panel, ax) -> list[str]:
    """How panel k's x and y labels in the figure differ from the notes' ``xlabel`` and
    ``ylabel`` (module Notes): an axis the notes leave bare is the notebook's to label."""
    problems = []
    for which, got in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
        want = panel.labels.get(which)
        label, reason = entry.labels.get((k, which), (None, None))
        if want is None:
            if label is not None:
                problems.append(f"panel {k}: the table gives its {which} label ({label!r}), but "
                                f"the notes' panel has no {which}label: remove it from the "
                                "table")
            continue
        got = plain_label(got)
        shown = f"{which} label is {got!r}" if got else f"no {which} label"
        said = (f"\n    the notes' code ({panel.where[f'{which}label']}): "
                f"{panel.labels_said[which]}")
        if label is None:
            if got != plain_label(want):
                problems.append(f"panel {k}: {shown}, the notes' {want!r}{said}")
            continue
        if not reason:
            problems.append(f"panel {k}: the table's {which} label ({label!r}) needs its reason")
        elif plain_label(label) == plain_label(want):
            problems.append(f"panel {k}: the table's {which} label ({label!r}) is the notes' own "
                            "label now: remove it from the table")
        elif got != plain_label(label):
            problems.append(f"panel {k}: {shown}, the table's {label!r} ({reason}){said}")
        problems += erratum_problems(k, reason)
    return problems


# --------------------------------------------------------------------------- the tests


@pytest.fixture(scope="module")
def lecture() -> dict[str, NotesCell]:
    return load_lecture()


def _fail(text: str):
    pytest.fail(text, pytrace=False)


def _plot(lecture, number: str) -> Plot:
    try:
        return read_plot(_cell(lecture, number))
    except MatlabSyntaxError as err:
        _fail(f"the notes' plot cell In [{number}] cannot be read: {err}")


def test_every_plot_cell_has_an_entry(lecture):
    """Every cell of the notes that calls ``subplot`` is in the table, and only those."""
    plots = {n for n, cell in lecture.items()
             if any(_SUBPLOT.search(strip_comment(line)) for _, line in cell.lines)}
    assert_table_covers(plots, FIGURES, "call subplot", "FIGURES", "tests/test_lecture_figures.py")


@pytest.mark.parametrize("number", list(FIGURES), ids=lambda n: f"In{n}-nb{FIGURES[n].notebook}")
def test_notebook_figure_follows_the_lecture_plot(number, lecture, notebook):
    entry = FIGURES[number]
    plot = _plot(lecture, number)
    example = EXAMPLES[entry.example]
    ex_cell = lecture[entry.example]
    # the example the plot cell plots: the last ode45 cell before it in the notes' file
    before = [c for c in lecture.values() if c.file == plot.cell.file and simulates(c)
              and c.lines and plot.cell.lines and c.lines[0][0] < plot.cell.lines[0][0]]
    last = max(before, key=lambda c: c.lines[0][0]).number if before else None
    assert last == entry.example, (f"In [{number}] follows In [{last}] in the notes, the table "
                                   f"says it plots In [{entry.example}]")
    tspan = Source("assigned", "Tspan").read(ex_cell)
    assert isinstance(tspan.value, MatlabRange), tspan
    run = notebook(entry.notebook)
    fig = run.figure(entry.cell)
    where = f"{run.path.name}, figure cell {entry.cell}"
    head = f"In [{number}] (plotting In [{entry.example}]) -> {where}"
    problems = []

    # the panels
    rows, cols = plot.grid
    extra, why_extra = entry.extra_panels
    assert extra == 0 or why_extra, f"{head}: extra_panels needs its reason"
    if len(fig.axes) != len(plot.panels) + extra:
        added = f", and the table adds {extra}: {why_extra}" if extra else ""
        _fail(f"{head}: the notes' cell draws {len(plot.panels)} panel(s) (subplot({rows},"
              f"{cols},k), k = {', '.join(map(str, sorted(plot.panels)))}{added}); the figure "
              f"has {len(fig.axes)} axes")
    axes = dict(zip(sorted(plot.panels), fig.axes, strict=False))
    for k, ax in axes.items():
        spec = ax.get_subplotspec()
        geometry = spec.get_geometry() if spec is not None else None
        if geometry is None or geometry[:2] != (rows, cols) or geometry[2] != k - 1:
            problems.append(f"the figure's axes for panel {k} are not subplot({rows},{cols},{k}) "
                            f"(their geometry: {geometry})")

    # the limits
    for (k, which), reason in entry.limits.items():
        assert reason and which in "xy" and k in plot.panels, (head, k, which, reason)
    for (k, which), value in entry.labels.items():
        assert which in ("x", "y") and k in plot.panels, (head, "labels", k, which, value)
    for k, panel in sorted(plot.panels.items()):
        ax = axes[k]
        if panel.limits is not None:
            for which, want, got in (("x", panel.limits[:2], ax.get_xlim()),
                                     ("y", panel.limits[2:], ax.get_ylim())):
                got = tuple(float(v) for v in got)
                differs = got != want
                reason = entry.limits.get((k, which))
                if differs and not reason:
                    problems.append(
                        f"panel {k}: {which} limits {show(got)}, the notes' {show(want)}\n"
                        f"    the notes' code ({panel.where['axis']}): {panel.limits_said}")
                elif reason and not differs:
                    problems.append(f"panel {k}: the table says its {which} limits differ "
                                    f"from the notes' ({reason}), but they are the notes' "
                                    f"{show(want)}")
        else:
            stale = [w for (p, w) in entry.limits if p == k]
            if stale:
                problems.append(f"panel {k}: the table excepts its {stale} limits but the "
                                "notes' panel has no axis")

        # the title
        if panel.title is not None:
            sim = simulation_call(run, example)
            loop = np.linalg.eigvals(np.asarray(sim.A, float) - np.asarray(sim.B, float)
                                     @ np.atleast_2d(np.asarray(sim.K, float)))
            if not re.search(r"\[\s*v\s*,\s*d\s*\]\s*=\s*eig\(\s*A\s*-\s*B\s*\*\s*K\s*\)",
                             ex_cell.text):
                _fail(f"In [{entry.example}] has no [v,d] = eig(A-B*K): what is the d of "
                      f"In [{number}]'s title?")
            if max(panel.title) > loop.size:
                problems.append(f"panel {k}: the notes' title names d({max(panel.title)},"
                                f"{max(panel.title)}) of a {loop.size}-state loop")
            count = len(panel.title)
            if entry.title_count is not None:
                count, reason = entry.title_count
                assert reason and count != len(panel.title), (
                    f"{head}: title_count {entry.title_count} is not a difference from the "
                    f"notes' {len(panel.title)} eigenvalues")
                if entry.erratum and not has_box(entry.notebook, entry.erratum):
                    problems.append(f"the table's reason for the title is Erratum "
                                    f"{entry.erratum}, which {run.path.name} has no box for")
            title = ax.get_title()
            shown = title_values(title)
            said = (f"    the notes' code ({panel.where['title']}): {panel.title_said}\n"
                    f"    the loop's eigenvalues (eig(sim.A - sim.B @ sim.K) of "
                    f"{example.cell}): {show(np.sort_complex(loop))}")
            if shown is None:
                problems.append(f"panel {k}: title {title!r} does not list eigenvalues "
                                f"('... are v1, v2 and v3')\n{said}")
            elif len(shown) != count:
                table = (f" (the table: {count}, {entry.title_count[1]})"
                         if entry.title_count else "")
                problems.append(f"panel {k}: title {title!r} lists {len(shown)} eigenvalues, "
                                f"the notes' {len(panel.title)}{table}\n{said}")
            elif unmatched(shown, loop):
                problems.append(f"panel {k}: title {title!r}: "
                                f"{', '.join(_num(v) for v in unmatched(shown, loop))} not "
                                f"within {TITLE_TOL:.1g} of a (different) eigenvalue of the "
                                f"loop\n{said}")

        # the legend and the axis labels
        problems += legend_problems(entry, k, panel, ax)
        problems += label_problems(entry, k, panel, ax)

        # the time span of the lines
        lines = ax.get_lines()
        if not lines:
            problems.append(f"panel {k} has no line")
        for line in lines:
            x = np.asarray(line.get_xdata(), dtype=float)
            if x.size == 0 or (abs(x.min() - tspan.value.start) > GRID_TOL
                               or abs(x.max() - tspan.value.end) > GRID_TOL):
                span = f"{_num(x.min())} to {_num(x.max())}" if x.size else "no points"
                problems.append(f"panel {k}: line {line.get_label()!r} spans {span}, the notes' "
                                f"Tspan {tspan.value}\n    the notes' code ({tspan.where}): "
                                f"{tspan.said}")
    if problems:
        _fail(f"{len(problems)} difference(s), {head}:\n" + "\n".join(problems)
              + "\nDraw the figure as the notes do (e.g. plot_response's state_label=, a legend's "
              "labels); a deliberate difference is an entry of FIGURES in "
              "tests/test_lecture_figures.py (legend, labels, limits, extra_panels, "
              "title_count), with its reason")


# --------------------------------------------------------------------------- self-tests

NBSP = "\u00a0"
FAKE = f"""In{NBSP}[5]:
figure;
subplot(2,1,1); plot(t,x(:,1),t,sin(w*t)); axis([0 25 -1 1]);
title(['\\lambda_As are ' num2str(d(1,1)) ', ' num2str(d(2,2)) ' and ' num2str(d(3,3))])
ylabel('states'), xlabel('time')
subplot(2,1,2)
plot(t',control(t',x'))
%axis([0 25 -10 10])
legend('50% of it')
ylabel('it''s u') % xlabel('time')
In{NBSP}[6]:
plot(t,x)
xlabel('t')
axis([0 5 0 5])
"""


def test_self_read_plot():
    cells = lecture_cells([_File("000_fake.txt", FAKE)])
    plot = read_plot(cells["5"])
    assert plot.grid == (2, 1) and sorted(plot.panels) == [1, 2]
    p1, p2 = plot.panels[1], plot.panels[2]
    assert p1.limits == (0, 25, -1, 1) and p1.title == (1, 2, 3)
    assert p1.where["axis"] == "000_fake.txt, line 3"
    assert p2.limits is None and p2.title is None            # %axis is a comment
    assert p1.labels == {"y": "states", "x": "time"}
    assert p1.where["xlabel"] == p1.where["ylabel"] == "000_fake.txt, line 5"
    assert p1.labels_said == {"y": "ylabel('states')", "x": "xlabel('time')"}
    assert p2.labels == {"y": "it's u"}                      # % xlabel is a comment
    single = read_plot(cells["6"])
    assert single.grid == (1, 1) and single.panels[1].limits == (0, 5, 0, 5)
    assert single.panels[1].labels == {"x": "t"}            # one panel: no subplot needed
    assert strip_comment("legend('50% x') % c") == "legend('50% x') "
    assert statements("plot(t',u(t',x')), axis([0 1 2 3]);") == ["plot(t',u(t',x'))",
                                                                 "axis([0 1 2 3])"]
    assert statements("t',u(t',x'),[1, 2; 3 4]", ",") == ["t'", "u(t',x')", "[1, 2; 3 4]"]


@pytest.mark.parametrize("body, says", [
    ("subplot(2,1,1)\nsubplot(3,1,2)", "grid"),
    ("subplot(2,1,3)", "panel 3 of a 2 x 1"),
    ("subplot(2,1,1)\nsubplot(2,1,1)", "twice"),
    ("subplot(2,1,1)\naxis([0 1 0 1])\naxis([0 2 0 1])", "a second axis"),
    ("subplot(2,1,1)\naxis tight", "not read"),
    ("subplot(2,1,1)\naxis([0 1 0])", "x0 < x1"),
    ("subplot(2,1,1)\naxis([1 0 0 1])", "x0 < x1"),
    ("subplot(2,1,1)\ntitle(['a ' num2str(d(1,2))])", "off-diagonal"),
    ("subplot(2,1,1)\ntitle(['a ' num2str(K(1))])", "other than d"),
    ("subplot(2,1,1)\ntitle([num2str(d(1,1)) num2str(d(1,1))])", "twice"),
    ("axis([0 1 0 1])\nsubplot(2,1,1)", "before the cell's first subplot"),
    ("subplot(2,1,1)\nlegend(names)", "strings only"),
    ("subplot(2,1,1)\nlegend show", "not read"),
    ("subplot(2,1,1)\nlegend('a')\nlegend('b')", "a second legend"),
    ("subplot(2,1,1)\nxlabel('a')\nxlabel('b')", "line 4: \"xlabel('b')\": a second xlabel in "
                                                  "panel 1 (the first: \"xlabel('a')\")"),
    ("subplot(2,1,1)\nylabel('a'); ylabel('a')", "line 3: \"ylabel('a')\": a second ylabel"),
    ("subplot(2,1,1)\nylabel(name)", "line 3: 'ylabel(name)': not ylabel('...') with one string"),
    ("subplot(2,1,1)\nxlabel('t','FontSize',12)", "not xlabel('...') with one string"),
    ("subplot(2,1,1)\nxlabel()", "not xlabel('...') with one string"),
    ("subplot(2,1,1)\nxlabel time", "line 3: not read: 'xlabel time'"),
    ("ylabel('y')\nsubplot(2,1,1)", "line 3: \"ylabel('y')\" (line 2) before the cell's first "
                                    "subplot"),
])
def test_self_malformed_plots_raise(body, says):
    cell = lecture_cells([_File("f.txt", f"In [1]:\n{body}\n")])["1"]
    with pytest.raises(MatlabSyntaxError, match=re.escape(says)):
        read_plot(cell)


def test_self_legends():
    cell = lecture_cells([_File("f.txt", "In [1]:\nsubplot(2,1,1)\nlegend('x_1', 'it''s')\n"
                                         "subplot(2,1,2)\n")])["1"]
    plot = read_plot(cell)
    assert plot.panels[1].legend == ("x_1", "it's") and plot.panels[2].legend is None
    assert legend_entries("'a',w") is None and legend_entries("") is None
    assert [plain_label(x) for x in (r"$x_{des}$", r"$\sin(2t)$", "$x_{1}$", "actual")] == [
        "x_{des}", "sin(2t)", "x_1", "actual"]
    assert has_box("05", "5.2") and not has_box("05", "5.9") and not has_box("99", "99.1")


class _Axes:
    """Just enough of a matplotlib Axes for :func:`legend_problems` and :func:`label_problems`."""

    def __init__(self, labels, xlabel="", ylabel=""):
        import matplotlib.pyplot as plt
        fig, self.ax = plt.subplots()
        for label in labels:
            self.ax.plot([0, 1], label=label)
        if labels:
            self.ax.legend()
        self.ax.set_xlabel(xlabel)
        self.ax.set_ylabel(ylabel)
        plt.close(fig)


@pytest.mark.parametrize("labels, table, says", [
    (["$x_1$", "$x_{des}$"], {}, None),
    (["$x_1$", "$x_{ref}$"], {}, "legend entry 2 is 'x_{ref}', the notes' 'x_{des}'"),
    (["$x_1$"], {}, "legend ['x_1'], the notes' ['x_1', 'x_{des}']"),
    ([], {}, "legend none"),
    (["$x_1$", "$x_{ref}$"], {(1, 2): ("x_{ref}", "renamed (Erratum 5.2)")}, None),
    (["$x_1$", "$x_{des}$"], {(1, 2): ("x_{des}", "no change")}, "remove it from the table"),
    (["$x_1$", "$x_{ref}$"], {(1, 2): ("x_{ref}", "")}, "needs its reason"),
    (["$x_1$", "$x_{ref}$"], {(1, 2): ("x_{ref}", "renamed (Erratum 5.9)")}, "no box for"),
    (["$x_1$", "$x_{des}$"], {(1, 3): ("y", "a third")}, "the notes' legend has 2"),
])
def test_self_legend_problems(labels, table, says):
    panel = Panel(1, legend=("x_1", "x_{des}"), legend_said="legend('x_1','x_{des}')",
                  where={"legend": "f.txt, line 3"})
    entry = Figure("1", "12", "fig", legend=table)
    problems = legend_problems(entry, 1, panel, _Axes(labels).ax)
    if says is None:
        assert problems == []
    else:
        assert len(problems) == 1 and says in problems[0], problems


@pytest.mark.parametrize("xlabel, ylabel, table, says", [
    ("", "states", {}, None),
    ("time", "$states$", {}, None),           # TeX is no difference
    ("time", "states", {}, None),             # x: the notebook's own label on a bare axis
    ("time", "position", {}, "panel 1: y label is 'position', the notes' 'states'\n"
                             "    the notes' code (f.txt, line 4): ylabel('states')"),
    ("time", "", {}, "panel 1: no y label, the notes' 'states'"),
    ("time", "position", {(1, "y"): ("position", "renamed (Erratum 5.2)")}, None),
    ("time", "pos", {(1, "y"): ("position", "renamed (Erratum 5.2)")},
     "y label is 'pos', the table's 'position' (renamed (Erratum 5.2))"),
    ("time", "states", {(1, "y"): ("states", "no change")},
     "the table's y label ('states') is the notes' own label now: remove it from the table"),
    ("time", "position", {(1, "y"): ("position", "")}, "needs its reason"),
    ("time", "position", {(1, "y"): ("position", "renamed (Erratum 5.9)")},
     "names Erratum 5.9, which notebook 05 has no box for"),
    ("t", "states", {(1, "x"): ("t", "short")},
     "the table gives its x label ('t'), but the notes' panel has no xlabel"),
    ("time", "states", {(2, "y"): ("u", "another panel's")}, None),
])
def test_self_label_problems(xlabel, ylabel, table, says):
    panel = Panel(1, labels={"y": "states"}, labels_said={"y": "ylabel('states')"},
                  where={"ylabel": "f.txt, line 4"})
    entry = Figure("1", "12", "fig", labels=table)
    problems = label_problems(entry, 1, panel, _Axes([], xlabel, ylabel).ax)
    if says is None:
        assert problems == []
    else:
        assert len(problems) == 1 and says in problems[0], problems


def test_self_titles():
    assert title_values(r"$\lambda_A$ are -4, -3 and -2") == [-4, -3, -2]
    assert title_values("lambda_A is -2.5") == [-2.5]
    assert title_values("poles are -1+i and -1-2.5i") == [-1 + 1j, -1 - 2.5j]
    assert title_values("no eigenvalues") is None and title_values("x are 1 and y") is None
    loop = np.array([-2.0, -3.0, -4.0])
    assert unmatched([-4, -3, -2], loop) == [] and unmatched([-2, -2], loop) == [-2]
    assert unmatched([-2.00004], loop) == [] and unmatched([-2.0001], loop) == [-2.0001]


def test_self_table_names_real_cells():
    """Every entry names an example of EXAMPLES and a code cell of its notebook."""
    for entry in FIGURES.values():
        assert entry.example in EXAMPLES, entry
        assert entry.notebook in NOTEBOOKS, f"{entry}: there is no notebook {entry.notebook}"
        cells = {c.id for c in nbformat.read(NOTEBOOKS[entry.notebook], as_version=4).cells
                 if c.cell_type == "code"}
        assert entry.cell in cells, f"{NOTEBOOKS[entry.notebook].name} has no cell {entry.cell}"

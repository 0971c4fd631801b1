"""The numbers of the lecture's MATLAB examples, checked against the notebooks that reproduce them.

The MEC 560 notes run each of their examples in a MATLAB code cell ("In [16]:" ... ``ode45``),
and notebooks 02 to 07 reproduce each one "with the same matrices, poles, time span and x0".
Nothing else holds the notebooks to the notes' *code*: nbval compares a notebook with its own
committed outputs, the Markdown and alt checks with its own computations, and
``tests/test_errata_quotes.py`` only looks up the code the erratum boxes quote. A pole retyped
wrong, a time span that ends at 20 where the lecture's ends at 25 or an initial state changed
while experimenting would go unnoticed. Here the numbers of each example cell are read from the
notes' text with a small parser and compared with the values the notebook itself computes with.

Notes
-----
Where the notes are
    As for the erratum quotes (``tests/test_errata_quotes.py``, whose :func:`load_notes` this
    module imports): the folder ``$CTRLNB_NOTES``, else ``<repo>/../shared/seeds``; without
    either the comparisons skip with its :data:`SKIP_REASON`, and a ``CTRLNB_NOTES`` that holds
    no notes fails. The parser's self-tests need no notes.

The cells of the notes
    A line ``In [NN]:`` (the space after "In" a no-break space, U+00A0, or a plain one) starts
    cell NN, which runs to the next such line or the end of its file; every ``*.txt`` file of
    the notes is read and a number found twice fails. Lines are numbered as in the file, so a
    message can say where the notes' statement is.

The parser (:func:`parse_value`, :func:`parse_statement`; no MATLAB is evaluated)
    Only the assignments the table needs are read, and each must be a statement of its own
    line, ``name = value;`` (the ``;`` optional, a trailing ``% comment`` allowed), where the
    value is one of

    - a number: ``2``, ``-0.5``, ``.5``, ``1e-3`` (real; no ``i``/``j``, no ``pi``);
    - a matrix of numbers: ``[0 1; -3 -2]``, ``[0 ;0 ;1]``, ``[1, 5, 6]``: rows split at ``;``,
      the entries of a row at commas or blanks, every row as long as the first, at least one
      entry; a column such as ``[-2;-3;-4]`` is 3 x 1. Every entry must be a number on its own:
      ``[1 - 2]`` (an expression), ``[x_des;0;0]`` and ``[1 2]'`` fail;
    - a range of numbers: ``start:stop`` or ``start:step:stop`` (``0:0.1:25``), read as MATLAB's
      colon does: ``n = floor((stop - start)/step + 1e-9) + 1`` points ``start + k step``, so
      its last point is ``start + (n - 1) step`` (:class:`MatlabRange`).

    Anything else fails with the cell, the file's line and what could not be read: an
    assignment of a needed name that is missing, made twice, made mid-line (``clc; A = ...``),
    continued with ``...``, holding a string, an expression or a call. Nothing is skipped.
    Two numbers of the examples are not assignments, and are read by a pattern of their own
    (:class:`Source`), which fails in the same way when the cell no longer has it:

    - the poles of In [12] and In [14], which place them with Ackermann's formula: the roots
      of the row of coefficients passed to ``phi_A = polyvalm([1 5 6],A);``;
    - the set point of In [14], which has no ``x_des``: the number its control line subtracts
      from the first state, ``control = @(x)[-K*([x(1,:)-4;x(2,:)])];``.

The table (:data:`EXAMPLES`)
    One entry per example cell of the notes (every cell that calls ``ode45``; a cell added to
    or removed from the notes fails until the table follows): the notebook (prefix), the id of
    its code cell that simulates the example (the example's variables all exist right after
    it), the simulation function that cell calls, and for each number of the example the
    notebook's Python expression that holds it, evaluated on the notebook's variables right
    after that cell (:meth:`notebook_claims.NotebookRun.namespace_after`). In an expression,
    ``np`` is numpy and ``sim`` the cell's one call of that function, its arguments bound to
    their names (``sim.x0``, ``sim.x_ref[1]``; both names win over a notebook variable of the
    same name): the values a notebook passes as literals are read from its call
    (:meth:`notebook_claims.NotebookRun.calls`, which runs the cell again on a copy).

    =======  ==  =======================  ============  ======================  ==============
    notes    nb  code cell                A, B          poles                   x_des / w
    =======  ==  =======================  ============  ======================  ==============
    In [12]  02  fig-regulator            A, B          poles                   (none)
    In [14]  03  fig-set-point            A, B          poles                   xd[0] (1)
    In [16]  04  fig-integral-action      A_aug, B_aug  poles                   xd (2)
    In [18]  05  fig-sinusoid             A, B          poles                   w (3)
    In [21]  05  fig-sinusoid-integrator  A_i, B_i      poles_i                 w (3)
    In [23]  06  cell-06                  A_i, B_i      eigvals(A_i - B_i @ K)  (2)
    In [27]  06  fig-saturated-step       A_i, B_i      poles                   (2)
    In [33]  07  cell-07                  A_lec, B_lec  p                       r.omega (3)
    =======  ==  =======================  ============  ======================  ==============

    The grid is ``t`` in every notebook and x0 the ``x0`` of the cell's call (no notebook keeps
    it in a variable). The set point is also read from the call: (1) ``sim.x_ref[0]``; (2)
    ``sim.x_ref[1]`` and ``sim.disturbance``, since the lecture's ``x_des`` enters both the
    control law and the ``-[x_des;0;0]`` term (06 passes both as literals); (3) the ``omega``
    of the call's sinusoid (``sim.x_ref.omega`` in In [18], ``sim.disturbance.omega`` in
    In [21] and In [33]). Notebook 02 calls ``simulate_feedback`` (imported from
    ``ctrlnb.simulate``), the others ``ctrlnb.simulate_feedback``. ``poles`` holds the
    requested poles in 02, 03 and 04 and the closed-loop eigenvalues in 05 and 06; notebook 06
    keeps no poles variable before ``fig-windup`` (hence ``np.linalg.eigvals`` in In [23]); ``p``
    in 07 is the lecture's ``p``. On the notes' side the poles are ``p`` (In [16] to In [33]) or
    the roots of ``polyvalm``'s coefficients (In [12], In [14]), the set point ``x_des``, ``w``
    or In [14]'s literal ``4``.

    Every quantity is also compared on the call itself (:data:`SIMULATED`), so that the
    variables named are the ones simulated: ``sim.A``, ``sim.B``, ``sim.t``, and for the poles
    the eigenvalues of ``sim.A - sim.B @ sim.K``.

What is compared
    - A and B: the same shape and the same entries, exactly (``array_equal`` after conversion
      to float); a message names each differing entry as MATLAB indexes it, ``A(3,2)``.
    - The poles: as a multiset: the same count, and sorted (by real part, then imaginary part)
      each within 1e-9 (:data:`POLE_TOL`) of the notes' pole.
    - The time grid: its first point, every step (``np.diff``) and its last point each within
      1e-12 (:data:`GRID_TOL`) of the range's start, step and last point (so also its length).
    - x0: the same entries, exactly (the notes' column and the notebook's 1-D array are both
      read as a vector).
    - ``w`` and ``x_des``: exactly.
    - The actuator limit of a cell that saturates (``name = @(x)[sign(x).*min(abs(x),10)];``,
      read by :meth:`NotesCell.saturation`; In [23] and In [27]): exactly, against the
      ``limit`` the notebook's simulation call passes (``sim.limit``). A cell that calls
      ``min(abs(`` without a ``limit`` entry in the table fails, and so does an entry for a
      cell that does not saturate.

    Not compared here: the gains ``K`` (they follow from A, B and the poles, which are), the
    control law and the dynamics (the reference's ``sin(w*t)``, In [33]'s ``u_ss``, the
    integrator's ``-[x_des;0;0]``: ``tests/test_lecture_dynamics.py`` runs the notes' own code
    and compares the trajectories), and the plots (``tests/test_lecture_figures.py``).

In [33] and its erratum
    Notebook 07 runs the lecture's code first as written, stiffness ``-5`` in its ``A`` included
    (``A_lec``, ``B_lec``, ``p``: compared as above), then with the consistent plant (Erratum
    7.2). For the consistent plant (:data:`CONSISTENT`, code cell ``cell-10``, variables ``A``,
    ``B``) the test checks that its ``A`` differs from the notes' ``A`` in exactly the entry the
    erratum names, ``A(3,2)``, and is the matrix of the erratum's *Correct:* line (parsed from
    the box with the same parser), whose only difference from the notes is that entry; and that
    its ``B`` is the notes' ``B``.

Failure messages
    Each names the notes' cell, the notebook and its code cell, the quantity, the notes' code
    as written (file and line) with the value read from it, and the notebook's expression with
    its value; all the differences of one example are reported together.

Cited code cells
    The notebooks cite the notes' MATLAB cells by their number, anywhere in their Markdown
    ("(In [18], In [19])", "the lecture's In [21]"). Each cited number must be a cell of the
    notes (:func:`lecture_cells`), and a code span right after a citation ("In [33]:
    `A = ...`", "In [18] has (`control = ...`)") must be in that cell, runs of whitespace
    collapsed on both sides as for a code quote of an erratum box. (This found a box that quoted
    ``...w*cos(w*t)])]`` where the notes' cell has ``...w*cos(w*t)] )]``.)
"""

from __future__ import annotations

import inspect
import math
import re
import types
from dataclasses import dataclass, field
from typing import NamedTuple

import matplotlib.pyplot as plt
import nbformat
import numpy as np
import pytest
import test_errata_quotes as errata_quotes
from notebook_claims import NOTEBOOKS, NotebookRun
from test_errata_quotes import (
    NOTEBOOK_PATHS,
    SKIP_REASON,
    load_notes,
    markdown_cells,
    plain_code,
)

import ctrlnb
from ctrlnb import examples

POLE_TOL = 1e-9             # a placed pole, against the notes' one
GRID_TOL = 1e-12            # the time grid's first point, steps and last point
RANGE_SLACK = 1e-9          # the colon's count: floor((stop - start)/step + RANGE_SLACK) + 1
SHOWN = 12                  # a message shows a longer vector by its first and last values


# --------------------------------------------------------------------------- the parser


class MatlabSyntaxError(ValueError):
    """A value or statement of the notes that the parser does not read."""


@dataclass(frozen=True)
class MatlabRange:
    """MATLAB's ``start:step:stop``: ``count`` points ``start + k step``, the last ``end``."""

    start: float
    step: float
    stop: float

    @property
    def count(self) -> int:
        return math.floor((self.stop - self.start) / self.step + RANGE_SLACK) + 1

    @property
    def end(self) -> float:
        return self.start + (self.count - 1) * self.step

    def __str__(self) -> str:
        return (f"{_num(self.start)}:{_num(self.step)}:{_num(self.stop)} ({self.count} points, "
                f"{_num(self.start)} to {_num(self.end)})")


_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER_RE = re.compile(_NUMBER)
_NAME = re.compile(r"[A-Za-z]\w*")


def _number(text: str, what: str) -> float:
    if not _NUMBER_RE.fullmatch(text):
        raise MatlabSyntaxError(f"{text!r} is not a number ({what})")
    return float(text)


def parse_value(text: str) -> float | np.ndarray | MatlabRange:
    """A number, a matrix of numbers (a 2-D float array) or a range (:class:`MatlabRange`).

    >>> parse_value("[0 1; -3 -2]").tolist()
    [[0.0, 1.0], [-3.0, -2.0]]
    >>> parse_value("[0 ;0 ;1]").shape
    (3, 1)
    >>> str(parse_value("0:0.1:8"))
    '0:0.1:8 (81 points, 0 to 8)'
    """
    text = text.strip()
    if not text:
        raise MatlabSyntaxError("no value")
    if text.startswith("["):
        if not text.endswith("]") or text.count("[") != 1 or text.count("]") != 1:
            raise MatlabSyntaxError(f"{text!r}: a matrix is [rows], one pair of brackets with "
                                    "numbers inside")
        rows = []
        for k, row in enumerate(text[1:-1].split(";"), 1):
            entries = [e for e in re.split(r"[\s,]+", row.strip()) if e] if row.strip() else []
            if not entries:
                raise MatlabSyntaxError(f"{text!r}: row {k} is empty")
            rows.append([_number(e, f"an entry of row {k} of {text!r}") for e in entries])
        if any(len(r) != len(rows[0]) for r in rows):
            raise MatlabSyntaxError(f"{text!r}: rows of different lengths "
                                    f"{[len(r) for r in rows]}")
        return np.array(rows, dtype=float)
    if ":" in text:
        parts = [p.strip() for p in text.split(":")]
        if len(parts) not in (2, 3):
            raise MatlabSyntaxError(f"{text!r}: a range is start:stop or start:step:stop")
        numbers = [_number(p, f"a bound or step of the range {text!r}") for p in parts]
        start, step, stop = numbers if len(numbers) == 3 else (numbers[0], 1.0, numbers[1])
        if step == 0 or (stop - start) / step < 0:
            raise MatlabSyntaxError(f"{text!r}: an empty range")
        return MatlabRange(start, step, stop)
    return _number(text, "nor a [matrix] nor a start:step:stop range")


def parse_statement(line: str) -> tuple[str, float | np.ndarray | MatlabRange]:
    """``name = value;`` on one line: the name and :func:`parse_value` of the value. A ``;``
    may end it and a ``% comment`` follow; a second statement, a continuation (``...``), a
    string or anything :func:`parse_value` does not read fails."""
    if "'" in line or '"' in line:
        raise MatlabSyntaxError(f"{line.strip()!r}: a string (or a transpose) is not read")
    code = line.split("%", 1)[0].strip()
    if code.endswith("..."):
        raise MatlabSyntaxError(f"{line.strip()!r}: a statement continued on the next line "
                                "(...) is not read")
    name, eq, rhs = code.partition("=")
    name = name.strip()
    if not eq or not _NAME.fullmatch(name) or rhs.startswith("="):
        raise MatlabSyntaxError(f"{line.strip()!r} is not an assignment 'name = value;'")
    rhs = rhs.strip()
    if rhs.count("[") != rhs.count("]"):
        raise MatlabSyntaxError(f"{line.strip()!r}: unbalanced brackets (a matrix continued "
                                "on the next line is not read)")
    if rhs.endswith(";"):
        rhs = rhs[:-1].rstrip()
    outside = re.sub(r"\[[^\[\]]*\]", "[]", rhs)      # the ; of a matrix separates its rows
    if ";" in outside:
        raise MatlabSyntaxError(f"{line.strip()!r}: more than one statement on the line")
    try:
        return name, parse_value(rhs)
    except MatlabSyntaxError as err:
        raise MatlabSyntaxError(f"{line.strip()!r}: {err}") from None


class Stated(NamedTuple):
    """A number of the notes: the value read, the code it was read from, where that is."""

    value: object
    said: str
    where: str          # "000_....txt, line 321"


@dataclass
class NotesCell:
    """One MATLAB cell of the notes: its number, file and lines (numbered as in the file)."""

    number: str
    file: str
    lines: list[tuple[int, str]] = field(default_factory=list)

    @property
    def text(self) -> str:
        return "\n".join(line for _, line in self.lines)

    def _where(self, lineno: int) -> str:
        return f"{self.file}, line {lineno}"

    def statement(self, name: str) -> tuple[int, str]:
        """The one line that assigns ``name``, as a statement of its own line."""
        pattern = re.compile(rf"(?<![\w.<>~=]){re.escape(name)}\s*=(?!=)")
        found = [(n, line) for n, line in self.lines if pattern.search(line)]
        if not found:
            raise MatlabSyntaxError(f"In [{self.number}] ({self.file}) assigns no {name}")
        if len(found) > 1:
            raise MatlabSyntaxError(
                f"In [{self.number}] assigns {name} more than once (lines "
                f"{', '.join(str(n) for n, _ in found)} of {self.file}): which one is the "
                "example's?")
        lineno, line = found[0]
        if not re.match(rf"\s*{re.escape(name)}\s*=", line):
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: {name} is "
                                    f"assigned mid-line, which is not read: {line.strip()!r}")
        return lineno, line

    def assigned(self, name: str) -> Stated:
        lineno, line = self.statement(name)
        try:
            _, value = parse_statement(line)
        except MatlabSyntaxError as err:
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: {err}") from None
        return Stated(value, line.strip(), self._where(lineno))

    def polyvalm_roots(self, name: str) -> Stated:
        """The roots of the coefficients of ``name = polyvalm([...],A);``."""
        lineno, line = self.statement(name)
        m = re.fullmatch(rf"\s*{re.escape(name)}\s*=\s*polyvalm\(\s*(\[[^\[\]]*\])\s*,\s*A\s*\)"
                         r"\s*;?\s*", line)
        if not m:
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: not "
                                    f"'{name} = polyvalm([c1 c2 ...],A);': {line.strip()!r}")
        coeffs = parse_value(m[1])
        if coeffs.shape[0] != 1 or coeffs.shape[1] < 2 or coeffs[0, 0] == 0:
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: polyvalm's "
                                    f"coefficients must be a row, leading one non-zero: {m[1]}")
        return Stated(np.roots(coeffs[0]), line.strip(), self._where(lineno))

    def saturation(self, name: str) -> Stated:
        """The limit N of the saturation ``name = @(x)[sign(x).*min(abs(x),N)];``."""
        lineno, line = self.statement(name)
        m = re.fullmatch(rf"\s*{re.escape(name)}\s*=\s*@\(\s*(\w+)\s*\)\s*\[\s*sign\(\s*\1\s*\)"
                         rf"\s*\.\*\s*min\(\s*abs\(\s*\1\s*\)\s*,\s*({_NUMBER})\s*\)\s*\]\s*;?\s*",
                         line)
        if not m:
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: not "
                                    f"'{name} = @(x)[sign(x).*min(abs(x),N)];': {line.strip()!r}")
        return Stated(float(m[2]), line.strip(), self._where(lineno))

    def x1_offset(self, name: str) -> Stated:
        """The number the control line ``name = @(x)[...x(1,:)-N...]`` subtracts from x1."""
        lineno, line = self.statement(name)
        found = re.findall(rf"x\(1,:\)\s*-\s*({_NUMBER})(?![\w.])", line)
        if len(found) != 1:
            raise MatlabSyntaxError(f"In [{self.number}], {self._where(lineno)}: expected one "
                                    f"'x(1,:)-<number>' in {line.strip()!r}, found {found}")
        return Stated(float(found[0]), line.strip(), self._where(lineno))


_CELL_HEAD = re.compile(r"In[ \u00a0]\[(\d+)\]:[ \t]*")


def lecture_cells(files) -> dict[str, NotesCell]:
    """The MATLAB cells of the notes' files (objects with ``name`` and ``text``), by number."""
    cells: dict[str, NotesCell] = {}
    for f in files:
        current = None
        for lineno, line in enumerate(f.text.splitlines(), 1):
            head = _CELL_HEAD.fullmatch(line)
            if head:
                if head[1] in cells:
                    raise MatlabSyntaxError(f"In [{head[1]}] is in the notes twice "
                                            f"({cells[head[1]].file} and {f.name}, line {lineno})")
                current = cells[head[1]] = NotesCell(head[1], f.name)
            elif current is not None:
                current.lines.append((lineno, line))
    return cells


# --------------------------------------------------------------------------- the table


@dataclass(frozen=True)
class Source:
    """Where a number is in a notes cell: ``kind`` is ``assigned`` (``name = value;``),
    ``polyvalm`` (the roots of ``name = polyvalm([...],A);``), ``x1_offset`` (the N of
    ``x(1,:)-N`` in the line that assigns ``name``) or ``saturation`` (the N of
    ``name = @(x)[sign(x).*min(abs(x),N)];``)."""

    kind: str
    name: str

    def read(self, cell: NotesCell) -> Stated:
        return getattr(cell, {"assigned": "assigned", "polyvalm": "polyvalm_roots",
                              "x1_offset": "x1_offset",
                              "saturation": "saturation"}[self.kind])(self.name)


@dataclass(frozen=True)
class Example:
    """One lecture example and where its notebook keeps each of its numbers (module Notes)."""

    notes: str                          # the notes' cell number
    notebook: str                       # the notebook's prefix
    cell: str                           # the notebook's code cell that simulates the example
    simulate: str                       # the function that cell calls: "ctrlnb.simulate_feedback"
    A: str
    B: str
    grid: str
    poles: str                          # the notebook's placed poles: a variable, or eig(A - B K)
    set_point: tuple[str, ...] = ()     # each must equal the notes' x_des (or w)
    notes_poles: Source = Source("assigned", "p")
    notes_set_point: Source | None = None
    limit: tuple[str, ...] = ()         # each must equal the notes' actuator limit


_SIM = "ctrlnb.simulate_feedback"
_POLYVALM = Source("polyvalm", "phi_A")
_X_DES, _W = Source("assigned", "x_des"), Source("assigned", "w")
_SATURATION = Source("saturation", "control_saturate")

#: Notes cell -> the notebook that reproduces it (the table of the module Notes).
EXAMPLES = {ex.notes: ex for ex in [
    Example("12", "02", "fig-regulator", "simulate_feedback", "A", "B", "t", "poles",
            notes_poles=_POLYVALM),
    Example("14", "03", "fig-set-point", _SIM, "A", "B", "t", "poles",
            ("xd[0]", "sim.x_ref[0]"), _POLYVALM, Source("x1_offset", "control")),
    Example("16", "04", "fig-integral-action", _SIM, "A_aug", "B_aug", "t", "poles",
            ("xd", "sim.x_ref[1]", "sim.disturbance"), notes_set_point=_X_DES),
    Example("18", "05", "fig-sinusoid", _SIM, "A", "B", "t", "poles",
            ("w", "sim.x_ref.omega"), notes_set_point=_W),
    Example("21", "05", "fig-sinusoid-integrator", _SIM, "A_i", "B_i", "t", "poles_i",
            ("w", "sim.disturbance.omega"), notes_set_point=_W),
    Example("23", "06", "cell-06", _SIM, "A_i", "B_i", "t", "np.linalg.eigvals(A_i - B_i @ K)",
            ("sim.x_ref[1]", "sim.disturbance"), notes_set_point=_X_DES, limit=("sim.limit",)),
    Example("27", "06", "fig-saturated-step", _SIM, "A_i", "B_i", "t", "poles",
            ("sim.x_ref[1]", "sim.disturbance"), notes_set_point=_X_DES, limit=("sim.limit",)),
    Example("33", "07", "cell-07", _SIM, "A_lec", "B_lec", "t", "p",
            ("r.omega", "sim.disturbance.omega"), notes_set_point=_W),
]}

#: The same quantities on the example's simulation call, compared too.
SIMULATED = {"A": "sim.A", "B": "sim.B", "grid": "sim.t", "x0": "sim.x0",
             "poles": "np.linalg.eigvals(sim.A - sim.B @ sim.K)"}


#: ctrlnb.examples.LECTURE_POLES key -> the notes' cell whose poles it holds.
LECTURE_POLES_CELLS = {"regulator": "12", "set_point": "14", "integrator": "16",
                       "sinusoid": "18", "sinusoid_integrator": "21", "saturation": "27",
                       "actuator": "33"}


@dataclass(frozen=True)
class Consistent:
    """A notebook's corrected plant for a notes cell with a wrong entry in its ``A``."""

    notes: str
    notebook: str
    cell: str
    A: str
    B: str
    erratum: str
    entry: tuple[int, int]              # MATLAB's (row, column), 1-based


#: In [33]'s consistent plant (Erratum 7.2: the stiffness A(3,2) is -3, not the code's -5).
CONSISTENT = Consistent("33", "07", "cell-10", "A", "B", "7.2", (3, 2))


# --------------------------------------------------------------------------- the comparisons


def _num(x) -> str:
    x = complex(x)
    if x.imag == 0:
        return f"{x.real + 0.0:.15g}"
    return f"{x.real + 0.0:.15g}{x.imag:+.15g}j"


def show(value) -> str:
    """A value for a message: numbers as Python writes them, to 15 digits."""
    if isinstance(value, MatlabRange):
        return str(value)
    a = np.asarray(value)
    if a.ndim == 0:
        return _num(a)
    if a.ndim == 1 and a.size > SHOWN:          # a time grid: its ends
        return (f"[{', '.join(_num(x) for x in a[:3])}, ..., "
                f"{', '.join(_num(x) for x in a[-2:])}] ({a.size} values)")
    if a.ndim == 1:
        return "[" + ", ".join(_num(x) for x in a) + "]"
    return "[" + ", ".join(show(row) for row in a) + "]"


def matrix_problem(notes: np.ndarray, shown, name: str) -> str | None:
    """How a notebook's matrix differs from the notes' (exactly), or None."""
    try:
        got = np.asarray(shown, dtype=float)
    except (TypeError, ValueError):
        return f"is not a matrix of numbers: {shown!r}"
    if got.shape != notes.shape:
        return f"has shape {got.shape}, the notes' {notes.shape}"
    if np.array_equal(got, notes):
        return None
    entries = [f"{name}({i + 1},{j + 1}) notes {_num(notes[i, j])}, notebook {_num(got[i, j])}"
               for i, j in zip(*np.nonzero(got != notes), strict=True)]
    return "differs: " + "; ".join(entries)


def vector_problem(notes: np.ndarray, shown) -> str | None:
    got = np.ravel(np.asarray(shown, dtype=float))
    want = np.ravel(notes)
    if got.shape != want.shape:
        return f"has {got.size} entries, the notes' {want.size}"
    return None if np.array_equal(got, want) else "differs"


def _pole_order(poles) -> np.ndarray:
    poles = np.ravel(np.asarray(poles, dtype=complex))
    return poles[np.lexsort((np.round(poles.imag, 6), np.round(poles.real, 6)))]


def poles_problem(notes, shown) -> str | None:
    """The poles as a multiset: same count, sorted, each within :data:`POLE_TOL`."""
    want, got = _pole_order(notes), _pole_order(shown)
    if got.size != want.size:
        return f"are {got.size} poles, the notes place {want.size}"
    off = np.abs(got - want)
    if np.all(off <= POLE_TOL):
        return None
    return (f"differ (sorted, by up to {off.max():.3g}; tolerance {POLE_TOL:g}): notebook "
            f"{show(got)}, notes {show(want)}")


def grid_problem(notes: MatlabRange, shown) -> str | None:
    """A time grid against a range: first point, every step, last point."""
    t = np.ravel(np.asarray(shown, dtype=float))
    if t.size < 2:
        return f"has {t.size} points"
    problems = []
    if abs(t[0] - notes.start) > GRID_TOL:
        problems.append(f"starts at {_num(t[0])}, the notes' at {_num(notes.start)}")
    steps = np.diff(t)
    bad = np.nonzero(np.abs(steps - notes.step) > GRID_TOL)[0]
    if bad.size:
        problems.append(f"{bad.size} of its {steps.size} steps are not {_num(notes.step)} "
                        f"(the first: t[{bad[0] + 1}] - t[{bad[0]}] = {_num(steps[bad[0]])})")
    if abs(t[-1] - notes.end) > GRID_TOL:
        problems.append(f"ends at {_num(t[-1])} ({t.size} points), the notes' at "
                        f"{_num(notes.end)} ({notes.count} points)")
    return "; ".join(problems) or None


def scalar_problem(notes: float, shown) -> str | None:
    try:
        got = float(shown)
    except (TypeError, ValueError):
        return f"is not a number: {shown!r}"
    return None if got == notes else "differs"


def problem_text(example, quantity: str, stated: Stated, expr: str, shown, why: str) -> str:
    """A failure message: notes cell, notebook and cell, the notes' code, the notebook's value."""
    where = f"{NOTEBOOKS[example.notebook].name}, code cell {example.cell}"
    if "sim." in expr:
        expr += f"  (sim: the arguments of its {example.simulate}(...) call)"
    return (f"In [{example.notes}] -> {where}: {quantity} {why}\n"
            f"    the notes' code ({stated.where}): {stated.said}  ->  {show(stated.value)}\n"
            f"    the notebook's {expr}  ->  {show(shown)}")


#: How a message names each quantity (the set point by its name in the notes: x_des, w).
LABELS = {"A": "A", "B": "B", "grid": "the time grid (Tspan)", "x0": "x0", "poles": "the poles",
          "set point": "the set point", "limit": "the actuator limit"}


def compare(example, quantity: str, stated: Stated, expr: str, shown) -> str | None:
    """A message if the notebook's ``shown`` (its ``expr``) differs from the notes' number."""
    value = stated.value
    label = LABELS[quantity]
    source = example.notes_set_point
    if quantity == "set point" and source is not None and source.kind == "assigned":
        label = source.name
    if quantity in ("A", "B"):
        why = matrix_problem(value, shown, quantity)
    elif quantity == "poles":
        why = poles_problem(value, shown)
    elif quantity == "grid":
        why = grid_problem(value, shown)
    elif quantity == "x0":
        why = vector_problem(value, shown)
    else:
        why = scalar_problem(value, shown)
    return None if why is None else problem_text(example, label, stated, expr, shown, why)


# --------------------------------------------------------------------------- the notebook side


def simulation_call(run: NotebookRun, example) -> types.SimpleNamespace:
    """The arguments, by name, of the one call of the example's simulation function its cell
    makes (the cell runs again on a copy; its figures are closed)."""
    owner_name, _, func = example.simulate.rpartition(".")
    owner = {"": None, "ctrlnb": ctrlnb}[owner_name]
    before = set(plt.get_fignums())
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plt, "show", lambda *args, **kwargs: None)
        made = run.calls(example.cell, owner, (func,))[func]
    for n in set(plt.get_fignums()) - before:
        plt.close(n)
    assert len(made) == 1, (f"{run.path.name}, code cell {example.cell} calls {func} "
                            f"{len(made)} times: the table needs the cell with the one call")
    target = getattr(ctrlnb, func)
    bound = inspect.signature(target).bind(*made[0].args, **made[0].kwargs)
    bound.apply_defaults()
    return types.SimpleNamespace(**bound.arguments)


def notebook_value(ns, expr: str, sim, where: str):
    """``expr`` evaluated on the notebook's variables ``ns``, with ``np`` (numpy) and ``sim``
    (the call's arguments) taking precedence over a notebook variable of the same name."""
    try:
        return eval(expr, {"__builtins__": {}}, {**ns, "np": np, "sim": sim})
    except NameError as err:
        try:
            ns[err.name]                # the notebook runner's message: where it is set
        except KeyError as missing:
            pytest.fail(f"{where}: the table's {expr!r}: {missing}", pytrace=False)
        raise
    except Exception as err:
        pytest.fail(f"{where}: the table's {expr!r} cannot be evaluated: {err!r}", pytrace=False)


# --------------------------------------------------------------------------- the tests


def load_lecture() -> dict[str, NotesCell]:
    """The notes' MATLAB cells (a skip without the notes, as for the erratum quotes)."""
    files = load_notes()
    try:
        cells = lecture_cells(files)
    except MatlabSyntaxError as err:
        pytest.fail(str(err), pytrace=False)
    if not cells:
        pytest.fail(f"no 'In [NN]:' cell in the notes' files {[f.name for f in files]}",
                    pytrace=False)
    return cells


@pytest.fixture(scope="module")
def lecture() -> dict[str, NotesCell]:
    return load_lecture()


def _read(cell: NotesCell, source: Source) -> Stated:
    try:
        return source.read(cell)
    except MatlabSyntaxError as err:
        pytest.fail(f"the notes' In [{cell.number}] cannot be read: {err}", pytrace=False)


def _cell(lecture, number: str) -> NotesCell:
    if number not in lecture:
        pytest.fail(f"the notes have no In [{number}] (they have In "
                    f"[{'], In ['.join(sorted(lecture, key=int))}])", pytrace=False)
    return lecture[number]


def assert_table_covers(found: set[str], table: dict, what: str, name: str, where: str) -> None:
    """The notes' cells that ``what`` (``found``) are exactly the keys of ``table``, the table
    ``name`` of ``where`` (its module docstring says what a row holds)."""
    missing, stale = sorted(found - set(table), key=int), sorted(set(table) - found, key=int)
    assert not missing and not stale, (
        f"the notes' cells that {what}: " + "; ".join(
            [f"In [{'], In ['.join(missing)}] ha{'s' if len(missing) == 1 else 've'} no row in "
             f"{name} ({where}): add one, as its docstring's table says"] * bool(missing)
            + [f"{name} ({where}) has a row for In [{'], In ['.join(stale)}], which the notes "
               f"no longer {what}: remove it"] * bool(stale)))


def simulates(cell: NotesCell) -> bool:
    """Whether a cell of the notes runs an example (calls ``ode45``)."""
    return bool(re.search(r"\bode45\s*\(", cell.text))


def test_every_simulated_example_has_an_entry(lecture):
    """Every cell of the notes that simulates (``ode45``) is in the table, and only those."""
    simulated = {n for n, cell in lecture.items() if simulates(cell)}
    assert_table_covers(simulated, EXAMPLES, "call ode45", "EXAMPLES",
                        "tests/test_lecture_examples.py")


@pytest.mark.parametrize("number", list(EXAMPLES), ids=lambda n: f"In{n}-nb{EXAMPLES[n].notebook}")
def test_notebook_reproduces_the_lecture_example(number, lecture, notebook):
    example = EXAMPLES[number]
    cell = _cell(lecture, number)
    stated = {"A": _read(cell, Source("assigned", "A")), "B": _read(cell, Source("assigned", "B")),
              "grid": _read(cell, Source("assigned", "Tspan")),
              "x0": _read(cell, Source("assigned", "x0")),
              "poles": _read(cell, example.notes_poles)}
    if example.notes_set_point is not None:
        stated["set point"] = _read(cell, example.notes_set_point)
    saturates = bool(re.search(r"\bmin\(\s*abs\(", cell.text))
    if saturates != bool(example.limit):
        said = ("saturates (min(abs(...)), but its EXAMPLES row has no" if saturates
                else "does not saturate, but its EXAMPLES row has a")
        pytest.fail(f"In [{number}] {said} limit (tests/test_lecture_examples.py)",
                    pytrace=False)
    if saturates:
        stated["limit"] = _read(cell, _SATURATION)
    kinds = {"A": np.ndarray, "B": np.ndarray, "grid": MatlabRange, "x0": np.ndarray,
             "poles": np.ndarray, "set point": float, "limit": float}
    assert bool(example.set_point) == (example.notes_set_point is not None), example
    for quantity in stated:
        kind = kinds[quantity]
        if not isinstance(stated[quantity].value, kind):
            pytest.fail(f"In [{number}] ({stated[quantity].where}): {stated[quantity].said} is "
                        f"not a {kind.__name__}, as the example's {quantity} is", pytrace=False)
    exprs: dict[str, list[str]] = {
        "A": [example.A], "B": [example.B], "grid": [example.grid], "x0": [],
        "poles": [example.poles]}
    for quantity, expr in SIMULATED.items():
        exprs[quantity].append(expr)
    if example.notes_set_point is not None:
        exprs["set point"] = list(example.set_point)
    if example.limit:
        exprs["limit"] = list(example.limit)

    run = notebook(example.notebook)
    where = f"{run.path.name}, code cell {example.cell}"
    ns = run.namespace_after(example.cell)
    sim = simulation_call(run, example)
    problems = []
    for quantity, expressions in exprs.items():
        for expr in expressions:
            shown = notebook_value(ns, expr, sim, where)
            problem = compare(example, quantity, stated[quantity], expr, shown)
            if problem:
                problems.append(problem)
    if problems:
        pytest.fail(f"{len(problems)} difference(s) between the notes' In [{number}] and "
                    f"{where}:\n" + "\n".join(problems), pytrace=False)


def test_lecture_poles_are_the_notes_poles(lecture):
    """Each entry of :data:`ctrlnb.examples.LECTURE_POLES` (the explorers' and notebooks'
    defaults) that comes from the notes holds the poles its notes cell places, as a multiset.

    A key for next term's example, which is not in the notes, needs no cell (CONVENTIONS,
    "Explorers and lecture examples"); a new lecture example gets its row in
    :data:`LECTURE_POLES_CELLS`.
    """
    missing = set(LECTURE_POLES_CELLS) - set(examples.LECTURE_POLES)
    assert not missing, f"LECTURE_POLES has lost the lecture's {sorted(missing)}"
    problems = []
    for key, number in LECTURE_POLES_CELLS.items():
        stated = _read(_cell(lecture, number), EXAMPLES[number].notes_poles)
        problem = poles_problem(stated.value, examples.LECTURE_POLES[key])
        if problem:
            problems.append(f"LECTURE_POLES[{key!r}] {problem} (In [{number}], {stated.where})")
    assert not problems, "\n".join(problems)


def erratum_correction(run: NotebookRun, erratum: str, name: str) -> tuple[str, np.ndarray]:
    """The ``name = [...]`` code span of an erratum box's *Correct:* line, parsed."""
    boxes = [src for src in run.markdown.values()
             if re.match(rf"> \*\*Erratum {re.escape(erratum)}\b", src)]
    assert len(boxes) == 1, f"{run.path.name}: {len(boxes)} boxes for Erratum {erratum}"
    correct = [line for line in boxes[0].splitlines() if line.startswith("> *Correct:*")]
    spans = [s for line in correct for s in re.findall(r"`([^`]+)`", line)
             if re.match(rf"\s*{re.escape(name)}\s*=", s)]
    assert len(spans) == 1, (f"{run.path.name}, Erratum {erratum}: expected one `{name} = ...` "
                             f"on its *Correct:* line, found {spans}")
    try:
        _, value = parse_statement(spans[0])
    except MatlabSyntaxError as err:
        pytest.fail(f"{run.path.name}, Erratum {erratum}'s correction: {err}", pytrace=False)
    return spans[0], value


def test_consistent_plant_differs_only_where_the_erratum_says(lecture, notebook):
    fix = CONSISTENT
    cell = _cell(lecture, fix.notes)
    stated_A, stated_B = (_read(cell, Source("assigned", n)) for n in ("A", "B"))
    run = notebook(fix.notebook)
    ns = run.namespace_after(fix.cell)
    where = f"{run.path.name}, code cell {fix.cell}"
    A = np.asarray(notebook_value(ns, fix.A, None, where), dtype=float)
    B = notebook_value(ns, fix.B, None, where)
    said, corrected = erratum_correction(run, fix.erratum, "A")
    i, j = fix.entry[0] - 1, fix.entry[1] - 1
    named = f"A({fix.entry[0]},{fix.entry[1]})"
    problems = []

    def differing(M) -> str:
        """The entries of M that differ from the notes' A, named as MATLAB does."""
        if M.shape != stated_A.value.shape:
            return f"shape {M.shape} (the notes' {stated_A.value.shape})"
        rows, cols = np.nonzero(M != stated_A.value)
        return ", ".join(f"A({r + 1},{c + 1})" for r, c in zip(rows, cols, strict=True)) or "none"

    for label, M in ((f"the notebook's consistent {fix.A}", A),
                     (f"Erratum {fix.erratum}'s correction `{said}`", corrected)):
        if differing(M) != named:
            problems.append(
                f"{label} should differ from the notes' A in {named} only (Erratum "
                f"{fix.erratum}); the entries that differ: {differing(M)}\n"
                f"    the notes' code ({stated_A.where}): {stated_A.said}\n"
                f"    {label}: {show(M)}")
    if A.shape == corrected.shape and not np.array_equal(A, corrected):
        problems.append(f"{where}: {fix.A} = {show(A)} is not Erratum {fix.erratum}'s "
                        f"correction `{said}` ({named} = {_num(corrected[i, j])})")
    problem = matrix_problem(stated_B.value, B, "B")
    if problem:
        problems.append(f"{where}: the consistent plant's {fix.B} {problem}\n"
                        f"    the notes' code ({stated_B.where}): {stated_B.said}\n"
                        f"    the notebook's {fix.B}: {show(B)}")
    if problems:
        pytest.fail(f"In [{fix.notes}] -> {where}:\n" + "\n".join(problems), pytrace=False)


# --------------------------------------------------------------------------- cited code cells

#: A notebook's citation of one of the notes' MATLAB cells: "the lecture's In [21]".
CITATION = re.compile(r"In \[(\d+)\]")
#: A code span right after a citation ("In [33]: `A = ...`", "In [18] has (`control = ...`"):
#: it quotes that cell.
_CITED_CODE = re.compile(r"In \[(\d+)\][^`\n]{0,12}`([^`\n]+)`")


def citations(paths=None) -> list[tuple[str, str, str, str | None]]:
    """Every "In [NN]" of the notebooks' Markdown: (notebook, cell id, NN, the code span that
    follows it and quotes that cell, or None)."""
    found = []
    for path in NOTEBOOK_PATHS if paths is None else paths:
        for cell_id, source in markdown_cells(path):
            quoted = {m.start(): m[2] for m in _CITED_CODE.finditer(source)}
            found += [(path.name, cell_id, m[1], quoted.get(m.start()))
                      for m in CITATION.finditer(source)]
    return found


CITATIONS = citations()


def citation_problems(cited, cells: dict[str, NotesCell]) -> list[str]:
    """The citations of a cell the notes do not have, and the code quoted from a cited cell
    that is not in it."""
    problems = []
    for notebook, cell_id, number, code in cited:
        where = f"{notebook}, cell {cell_id}: In [{number}]"
        if number not in cells:
            problems.append(f"{where} is not a cell of the notes (they have In "
                            f"[{'], In ['.join(sorted(cells, key=int))}])")
        elif code is not None and plain_code(code) not in plain_code(cells[number].text):
            problems.append(f"{where} does not have `{code}`; it reads:\n    "
                            + plain_code(cells[number].text)[:300])
    return problems


def test_every_cited_code_cell_is_in_the_notes(lecture):
    """Each "In [NN]" the notebooks cite is a cell of the notes, and a code span right after
    a citation is in that cell."""
    assert CITATIONS, "no 'In [NN]' citation found in the notebooks"
    problems = citation_problems(CITATIONS, lecture)
    assert not problems, "\n".join(problems)


# --------------------------------------------------------------------------- self-tests

NBSP = "\u00a0"
FAKE = f"""Some prose, A = 3 in words.

In{NBSP}[12]:
clc
A = [0 1; 0 0];
B = [0  ;1];
phi_A = polyvalm([1 5 6],A);
control = @(x)[-K*([x(1,:)-4;x(2,:)])];
Tspan = 0:0.1:8;
x0 = [1;0];   % at rest
[t,x] = ode45(sys_dyn,Tspan,x0);
In{NBSP}[16]:
p = [-2;-3;-4];
x_des= 4;
w = 2;
bad = [1 - 2];
twice = 1;
twice = 2;
clc; late = 3;
In [17]:
figure;
"""


class _File(NamedTuple):
    name: str
    text: str


def _fake() -> dict[str, NotesCell]:
    return lecture_cells([_File("000_fake.txt", FAKE)])


def test_self_parse_values():
    assert parse_value("2") == 2.0 and parse_value("-0.5") == -0.5 and parse_value(".5") == 0.5
    assert parse_value("1e-3") == 1e-3
    assert parse_value("[0 1; -3 -2]").tolist() == [[0, 1], [-3, -2]]
    assert parse_value("[0 ;0 ;1]").tolist() == [[0], [0], [1]]
    assert parse_value("[-2;-3;-4]").shape == (3, 1)
    assert parse_value("[1, 5, 6]").tolist() == [[1, 5, 6]]
    assert parse_value("[0 1 0; 0 0 1;0 -3 -2]").tolist() == [[0, 1, 0], [0, 0, 1], [0, -3, -2]]
    assert parse_value("[1 -2]").tolist() == [[1, -2]]      # two entries, as in MATLAB
    r = parse_value("0:0.1:25")
    assert (r.start, r.step, r.stop, r.count, r.end) == (0, 0.1, 25, 251, 25)
    assert parse_value("0:0.1:8").count == 81 and parse_value("0:0.1:15").end == 15
    assert parse_value("1:4").count == 4 and parse_value("0:0.3:1").end == pytest.approx(0.9)


@pytest.mark.parametrize("text", [
    "[0 1; 0]", "[1 - 2]", "[1 2", "[[1 2]]", "2*pi", "pi", "zeros(3,1)", "0:0:1", "1:0.1:0",
    "[]", "[1;]", "[1 2]'", "x_des", "[x_des;0;0]", "1+2i", "", "0:0.1:8:9", "1 2"])
def test_self_malformed_values_raise(text):
    with pytest.raises(MatlabSyntaxError):
        parse_value(text)


def test_self_statements():
    assert parse_statement("x_des= 4;") == ("x_des", 4.0)
    name, value = parse_statement("  A = [0 1; 0 0];  % the plant")
    assert name == "A" and value.tolist() == [[0, 1], [0, 0]]
    assert parse_statement("w = 2") == ("w", 2.0)
    for bad in ["A = [0 1; 0 0]; B = [0;1];", "A = [0 1; ...", "x = 1, y = 2",
                "legend('x_1')", "K = place(A,B,p);", "A == 1", "x(1) = 2;", "= 3;"]:
        with pytest.raises(MatlabSyntaxError):
            parse_statement(bad)


def test_self_cells_and_assignments():
    cells = _fake()
    assert sorted(cells) == ["12", "16", "17"]               # "In [17]" with a plain space too
    c12, c16 = cells["12"], cells["16"]
    stated = c12.assigned("A")
    assert stated.value.tolist() == [[0, 1], [0, 0]]
    assert stated.said == "A = [0 1; 0 0];" and stated.where == "000_fake.txt, line 5"
    assert c12.assigned("x0").value.tolist() == [[1], [0]]
    assert str(c12.assigned("Tspan").value) == "0:0.1:8 (81 points, 0 to 8)"
    assert sorted(c12.polyvalm_roots("phi_A").value.real) == pytest.approx([-3, -2])
    assert c12.x1_offset("control").value == 4.0
    assert c16.assigned("x_des").value == 4.0 and c16.assigned("w").value == 2.0
    assert "A = 3" not in c12.text and "figure;" not in c16.text
    for name, says in [("bad", "'-' is not a number (an entry of row 1 of '[1 - 2]')"),
                       ("twice", "more than once (lines 17, 18"), ("late", "mid-line"),
                       ("B", "assigns no B"), ("zz", "assigns no zz")]:
        with pytest.raises(MatlabSyntaxError, match=re.escape(says)):
            c16.assigned(name)
    with pytest.raises(MatlabSyntaxError, match="not 'x0 = polyvalm"):
        c12.polyvalm_roots("x0")
    with pytest.raises(MatlabSyntaxError, match=r"one 'x\(1,:\)-<number>'"):
        c12.x1_offset("A")
    with pytest.raises(MatlabSyntaxError, match="twice"):
        lecture_cells([_File("a.txt", FAKE), _File("b.txt", FAKE)])


def test_self_comparisons_and_messages():
    ex = EXAMPLES["16"]
    A = Stated(np.array([[0.0, 1], [-3, -2]]), "A = [0 1; -3 -2];", "000_fake.txt, line 5")
    assert compare(ex, "A", A, "A", [[0, 1], [-3, -2]]) is None
    msg = compare(ex, "A", A, "A_aug", np.array([[0, 1], [-5, -2]]))
    for said in ["In [16] -> 04-integral-action.ipynb, code cell fig-integral-action",
                 "A(2,1) notes -3, notebook -5", "000_fake.txt, line 5", "A = [0 1; -3 -2];",
                 "the notebook's A_aug  ->  [[0, 1], [-5, -2]]"]:
        assert said in msg, msg
    assert "shape (3, 3)" in compare(ex, "A", A, "A", np.eye(3))
    p = Stated(np.array([[-2.0], [-3], [-4]]), "p = [-2;-3;-4];", "f, line 1")
    assert compare(ex, "poles", p, "poles", [-4, -2 + 1e-12, -3]) is None
    assert "differ" in compare(ex, "poles", p, "poles", [-4, -2.5, -3])
    assert "are 2 poles" in compare(ex, "poles", p, "poles", [-2, -3])
    pair = Stated(np.array([-1 + 2j, -1 - 2j, -5]), "p", "f, line 1")
    assert compare(ex, "poles", pair, "p", [-5, -1 - 2j, -1 + 2j + 1e-14]) is None
    grid = Stated(parse_value("0:0.1:5"), "Tspan = 0:0.1:5;", "f, line 2")
    assert compare(ex, "grid", grid, "t", np.linspace(0, 5, 51)) is None
    assert compare(ex, "grid", grid, "t", np.arange(51) * 0.1) is None
    assert "ends at 4.9 (50 points)" in compare(ex, "grid", grid, "t", np.arange(50) * 0.1)
    assert "steps are not 0.1" in compare(ex, "grid", grid, "t", np.linspace(0, 5, 101))
    assert "starts at 0.1" in compare(ex, "grid", grid, "t", np.arange(1, 52) * 0.1)
    x0 = Stated(np.array([[0.0], [0], [0]]), "x0 = [0;0;0];", "f, line 3")
    assert compare(ex, "x0", x0, "sim.x0", [0, 0, 0]) is None
    msg = compare(ex, "x0", x0, "sim.x0", [0, 0, 1e-15])
    assert "differs" in msg and "sim: the arguments of its ctrlnb.simulate_feedback" in msg
    xd = Stated(4.0, "x_des = 4;", "f, line 4")
    assert compare(ex, "set point", xd, "xd", np.float64(4.0)) is None
    assert "differs" in compare(ex, "set point", xd, "xd", 4.0000001)


def test_self_notes_location(tmp_path, monkeypatch):
    """Without CTRLNB_NOTES and ../shared/seeds: skip, with the erratum quotes' reason; a
    CTRLNB_NOTES folder whose notes have no code cells fails."""
    monkeypatch.delenv("CTRLNB_NOTES", raising=False)
    monkeypatch.setattr(errata_quotes, "ROOT", tmp_path / "repo")
    with pytest.raises(pytest.skip.Exception, match=re.escape(SKIP_REASON)):
        load_lecture()
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "001_slides.txt").write_text("no code here\n", encoding="utf-8")
    monkeypatch.setenv("CTRLNB_NOTES", str(tmp_path / "notes"))
    with pytest.raises(pytest.fail.Exception, match="no 'In \\[NN\\]:' cell"):
        load_lecture()
    (tmp_path / "notes" / "000_fake.txt").write_text(FAKE, encoding="utf-8")
    assert sorted(load_lecture()) == ["12", "16", "17"]


def test_self_table_names_real_cells():
    """Every entry names a numbered notebook, one of its code cells and a known function."""
    for ex in [*EXAMPLES.values(), CONSISTENT]:
        assert ex.notebook in NOTEBOOKS, ex
        cells = {c.id for c in nbformat.read(NOTEBOOKS[ex.notebook], as_version=4).cells
                 if c.cell_type == "code"}
        assert ex.cell in cells, f"{NOTEBOOKS[ex.notebook].name} has no code cell {ex.cell}"
    for ex in EXAMPLES.values():
        assert hasattr(ctrlnb, ex.simulate.rpartition(".")[2]), ex.simulate


def test_self_citations_name_a_cell_and_its_code():
    cells = lecture_cells([_File("000_fake.txt", "Text\nIn [12]:\nA = [0 1; 0 0];\n")])
    cited = [("99-x.ipynb", "c1", "12", "A = [0 1;  0 0];"), ("99-x.ipynb", "c2", "12", None)]
    assert citation_problems(cited, cells) == []
    wrong = [("99-x.ipynb", "c1", "13", None), ("99-x.ipynb", "c2", "12", "A = [0 1; 0 1];")]
    assert citation_problems(wrong, cells) == [
        "99-x.ipynb, cell c1: In [13] is not a cell of the notes (they have In [12])",
        "99-x.ipynb, cell c2: In [12] does not have `A = [0 1; 0 1];`; it reads:\n    "
        "A = [0 1; 0 0];"]


def test_self_saturation():
    text = ("In [1]:\ncontrol_saturate = @(x)[sign(x).*min(abs(x),10)];\n"
            "sat2 = @(u)[ sign(u) .* min( abs(u) , 2.5 ) ]\nbad = @(x)[min(abs(x),10)];\n")
    cell = lecture_cells([_File("f.txt", text)])["1"]
    assert cell.saturation("control_saturate").value == 10.0
    assert cell.saturation("sat2").value == 2.5
    for name in ("bad", "missing"):
        with pytest.raises(MatlabSyntaxError):
            cell.saturation(name)

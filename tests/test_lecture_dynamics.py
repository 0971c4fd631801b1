"""The lecture's closed loops, run from the notes' own MATLAB, against the notebooks' runs.

``tests/test_lecture_examples.py`` holds each example's numbers to the notes (A, B, the poles,
the time grid, x0, the set point, the actuator limit); this module holds the rest of the
example, its control law and its dynamics: the reference the law subtracts, the integrator's
``-[x_des;0;0]``, In [33]'s feedforward ``-w^2*sin(w*t)+2*w*cos(w*t)+3*sin(w*t)``, the
saturation. Each example cell is interpreted as MATLAB (a small, strict subset, below), its
``ode45`` is replaced by SciPy's ``solve_ivp`` at tight tolerances, and the trajectory is
compared with the one the notebook's simulation call gives.

Notes
-----
The MATLAB read (:class:`Matlab`; anything else fails and names the statement)
    Statements, split as in ``tests/test_lecture_figures.py`` (:func:`statements`, comments
    removed): ``name = expression``; ``name = @(a, b) expression``, an anonymous function;
    ``[v, d] = eig(M)``; ``[t, x] = ode45(f, Tspan, x0)``, which is recorded, not run, and
    ends the cell; and ``clc``, ``close all``, ``clear all``, which do nothing here.

    Expressions: numbers; names; ``+ - * / ^`` and ``.*``; brackets ``[a b; c d]``
    (MATLAB's rule for a space: it separates two entries, and so does a space before a
    ``+``/``-`` that is not followed by one, so ``[1 -2]`` is two entries and ``[A*x + B]``
    one); the colon range ``a:b:c``; the transpose ``x'``; calls of the anonymous functions
    and of ``sin``, ``cos``, ``abs``, ``sign``, ``min`` (two arguments), ``zeros``, ``ones``,
    ``size``, ``inv``, ``ctrb``, ``polyvalm``, ``place`` (python-control's) and ``eig``; and
    indexing a matrix
    with 1-based subscripts and ``:`` (``x(1,:)``). Every value is a 2-D array, as in
    MATLAB; ``*`` is the matrix product unless one side is a scalar, ``^`` is for scalars.

What is compared (:func:`test_notebook_runs_the_lecture_closed_loop`)
    The notes' ``ode45(f, Tspan, x0)`` is run by ``solve_ivp(DOP853, rtol=1e-10,
    atol=1e-12)`` on the notes' own grid and x0. The notebook's side is
    ``ctrlnb.simulate_feedback`` called again with the arguments of the example's call
    (:func:`test_lecture_examples.simulation_call`). The states must agree at every sample
    within :data:`STATE_TOL` times ``1 + max |x|`` (the two solvers' tolerances are 1e-8
    and better). The gains come from each side's own code: the notes' ``place`` or
    Ackermann line, the notebook's ``K``.

And the figures' lines (:func:`test_notebook_figure_draws_the_lecture_lines`)
    For each plot cell of ``tests/test_lecture_figures.py``'s ``FIGURES``, its
    ``plot(X1,Y1,X2,Y2,...)`` calls are evaluated on the values of the example's cell and of its
    run (``t`` a column, ``x`` one row per sample, as ``ode45`` returns them; transposes read):
    a matrix Y draws one line per column, a row one line (MATLAB's rule). Each panel of the
    notebook's figure must draw as many lines, in the same order, each within
    :data:`LINE_TOL` times ``1 + max |y|`` of the notes' (a control line is K times the states).
    A quoted argument of ``plot`` (a line style or colour such as ``'--'`` or ``'r'``, or a
    property such as ``'LineWidth'``) fails, before any evaluation: styles are not compared
    yet (the notes' ``plot`` calls give none; ``tests/test_lecture_figures.py``'s docstring,
    "Not compared").

Where the notes are
    As for the other look-ups: ``$CTRLNB_NOTES``, else ``../shared/seeds``; without them the
    comparisons skip.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_lecture_examples import (
    EXAMPLES,
    MatlabSyntaxError,
    NotesCell,
    _cell,
    _File,
    lecture_cells,
    load_lecture,
    simulation_call,
)
from test_lecture_figures import _SUBPLOT, FIGURES, statements, strip_comment

import ctrlnb

STATE_TOL = 1e-6            # the notes' run against the notebook's, relative to 1 + max |x|
LINE_TOL = 1e-5             # a plotted line (a state, or the control K times them), likewise
IGNORED = {"clc", "close all", "clear all"}
#: What an unread statement's message adds.
UNREAD = ("tests/test_lecture_dynamics.py reads a subset of MATLAB (its docstring, 'The MATLAB "
          "read'): if the notes really have this, add a statement that does not change the loop "
          "(disp, figure) to IGNORED and a function to BUILTINS there, with a self-test")

# --------------------------------------------------------------------------- the tokens

_TOKEN = re.compile(r"""
    (?P<space>[ \t]+)
  | (?P<num>\d+(?:\.\d*)?(?:e[+-]?\d+)?|\.\d+(?:e[+-]?\d+)?)
  | (?P<name>[A-Za-z_]\w*)
  | (?P<op>\.\*|\./|\.\^|[-+*/^:;,()\[\]@='])
""", re.X)


def tokens(text: str) -> list[tuple[str, str]]:
    """The tokens of an expression: (kind, text), kind one of num, name, op. Inside brackets
    (not inside parentheses within them) a space that separates two entries becomes ``,``."""
    out: list[tuple[str, str]] = []
    pos, stack = 0, []
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise MatlabSyntaxError(f"cannot read {text[pos:pos + 20]!r} in {text!r}")
        kind, value = m.lastgroup, m.group()
        pos = m.end()
        if kind == "space":
            if stack and stack[-1] == "[" and out and _ends_operand(out[-1]):
                rest = text[pos:pos + 2]
                starts = _TOKEN.match(text, pos)
                if starts and (starts.lastgroup in ("num", "name") or starts.group() in "([@"
                               or (starts.group() in "+-" and rest[1:2] not in (" ", ""))):
                    out.append(("op", ","))
            continue
        if value in "([":
            stack.append(value)
        elif value in ")]":
            if not stack or {")": "(", "]": "["}[value] != stack.pop():
                raise MatlabSyntaxError(f"unbalanced {value!r} in {text!r}")
        out.append((kind, value))
    if stack:
        raise MatlabSyntaxError(f"unclosed {stack[-1]!r} in {text!r}")
    return out


def _ends_operand(token: tuple[str, str]) -> bool:
    return token[0] in ("num", "name") or token[1] in (")", "]", "'")


# --------------------------------------------------------------------------- the values


def _matrix(value) -> np.ndarray:
    return np.atleast_2d(np.asarray(value, dtype=float))


def _scalar(value: np.ndarray, what: str) -> float:
    if value.shape != (1, 1):
        raise MatlabSyntaxError(f"{what} needs a scalar; got a {value.shape} matrix")
    return float(value[0, 0])


def _same_shape(a: np.ndarray, b: np.ndarray, op: str):
    if a.shape != b.shape and (1, 1) not in (a.shape, b.shape):
        raise MatlabSyntaxError(f"{op} of a {a.shape} and a {b.shape} matrix")


def _times(a, b):
    return a * b if (1, 1) in (a.shape, b.shape) else a @ b


def _polyvalm(c, A):
    out = np.zeros_like(A)
    for coefficient in c.ravel():
        out = out @ A + coefficient * np.eye(A.shape[0])
    return out


def _min(a, b):
    _same_shape(a, b, "min")
    return np.minimum(a, b)


BUILTINS = {
    "sin": np.sin, "cos": np.cos, "abs": np.abs, "sign": np.sign, "min": _min,
    "zeros": lambda shape: np.zeros(tuple(int(v) for v in shape.ravel())),
    "ones": lambda shape: np.ones(tuple(int(v) for v in shape.ravel())),
    "size": lambda a: np.array([a.shape], dtype=float),
    "inv": np.linalg.inv, "ctrb": lambda A, B: np.asarray(ct.ctrb(A, B)),
    "polyvalm": _polyvalm,
    "place": lambda A, B, p: np.asarray(ct.place(A, B, p.ravel())),
}


@dataclass
class Function:
    """An anonymous function ``@(a, b) body``: called with the environment it was made in."""

    params: tuple[str, ...]
    body: list[tuple[str, str]]
    env: dict

    def __call__(self, *args):
        if len(args) != len(self.params):
            raise MatlabSyntaxError(f"@({', '.join(self.params)}) called with {len(args)} "
                                    "arguments")
        bound = dict(zip(self.params, args, strict=True))
        return Expression(self.body, {**self.env, **bound}).value()


# --------------------------------------------------------------------------- the expressions


class Expression:
    """A recursive-descent reader and evaluator of one expression (module Notes)."""

    def __init__(self, toks: list[tuple[str, str]], env: dict):
        self.toks, self.env, self.pos = toks, env, 0

    def value(self):
        if self.peek() == "@":
            return self.function()
        out = self.range()
        if self.pos != len(self.toks):
            raise MatlabSyntaxError(f"unexpected {self.toks[self.pos][1]!r}")
        return out

    def peek(self, ahead: int = 0) -> str | None:
        k = self.pos + ahead
        return self.toks[k][1] if k < len(self.toks) else None

    def take(self, want: str | None = None) -> tuple[str, str]:
        if self.pos >= len(self.toks):
            raise MatlabSyntaxError(f"the expression ends where {want or 'more'} is needed")
        tok = self.toks[self.pos]
        if want is not None and tok[1] != want:
            raise MatlabSyntaxError(f"{want!r} expected, {tok[1]!r} found")
        self.pos += 1
        return tok

    def function(self):
        self.take("@")
        self.take("(")
        params = []
        while self.peek() != ")":
            kind, name = self.take()
            if kind != "name":
                raise MatlabSyntaxError(f"a parameter name expected, {name!r} found")
            params.append(name)
            if self.peek() == ",":
                self.take(",")
        self.take(")")
        body = self.toks[self.pos:]
        self.pos = len(self.toks)
        return Function(tuple(params), body, dict(self.env))

    def range(self):
        first = self.sum()
        if self.peek() != ":":
            return first
        parts = [first]
        while self.peek() == ":":
            self.take(":")
            parts.append(self.sum())
        if len(parts) != 3:
            raise MatlabSyntaxError("only start:step:stop ranges are read")
        start, step, stop = (_scalar(p, "a range") for p in parts)
        count = int(np.floor((stop - start) / step + 1e-9)) + 1
        return _matrix(start + step * np.arange(count))

    def sum(self):
        out = self.product()
        while self.peek() in ("+", "-"):
            op = self.take()[1]
            right = self.product()
            _same_shape(out, right, op)
            out = out + right if op == "+" else out - right
        return out

    def product(self):
        out = self.unary()
        while self.peek() in ("*", "/", ".*"):
            op = self.take()[1]
            right = self.unary()
            if op == "*":
                out = _times(out, right)
            elif op == ".*":
                _same_shape(out, right, op)
                out = out * right
            else:
                out = out / _scalar(right, "/")
        return out

    def unary(self):
        if self.peek() == "-":
            self.take("-")
            return -self.unary()
        if self.peek() == "+":
            self.take("+")
            return self.unary()
        return self.power()

    def power(self):
        base = self.postfix()
        if self.peek() == "^":
            self.take("^")
            exponent = self.unary() if self.peek() == "-" else self.postfix()
            return _matrix(_scalar(base, "^") ** _scalar(exponent, "^"))
        return base

    def postfix(self):
        """A primary and its transposes (``x'``, ``x(:,4)'``)."""
        out = self.primary()
        while self.peek() == "'":
            self.take("'")
            out = out.T
        return out

    def arguments(self) -> list:
        self.take("(")
        args = []
        while self.peek() != ")":
            if self.peek() == ":":
                self.take(":")
                args.append(slice(None))
            else:
                args.append(self.range())
            if self.peek() == ",":
                self.take(",")
            elif self.peek() != ")":
                raise MatlabSyntaxError(f"',' or ')' expected, {self.peek()!r} found")
        self.take(")")
        return args

    def primary(self):
        kind, text = self.take()
        if kind == "num":
            return _matrix(float(text))
        if text == "(":
            out = self.range()
            self.take(")")
            return out
        if text == "[":
            return self.brackets()
        if kind != "name":
            raise MatlabSyntaxError(f"unexpected {text!r}")
        called = self.peek() == "("
        if text in self.env:
            value = self.env[text]
            if isinstance(value, Function):
                return _matrix(value(*self.arguments())) if called else value
            return self.index(value, self.arguments(), text) if called else value
        if text in BUILTINS and called:
            args = self.arguments()
            if any(isinstance(a, slice) for a in args):
                raise MatlabSyntaxError(f"':' as an argument of {text}")
            return _matrix(BUILTINS[text](*args))
        raise MatlabSyntaxError(f"{text!r} is not defined here" + (
            "" if text not in BUILTINS else f" (the function {text} needs its arguments)"))

    @staticmethod
    def index(value: np.ndarray, args: list, name: str) -> np.ndarray:
        if len(args) not in (1, 2):
            raise MatlabSyntaxError(f"{name}(...) with {len(args)} subscripts")
        picks = []
        for arg in args:
            if isinstance(arg, slice):
                picks.append(arg)
            else:
                k = int(_scalar(arg, f"a subscript of {name}"))
                picks.append(slice(k - 1, k))
        if len(picks) == 1:
            flat = value.reshape(-1, 1, order="F")
            return flat[picks[0]]
        return value[picks[0], picks[1]]

    def brackets(self) -> np.ndarray:
        rows, row = [], []
        while True:
            if self.peek() == "]":
                self.take("]")
                break
            row.append(self.range())
            sep = self.peek()
            if sep == ",":
                self.take(",")
            elif sep == ";":
                self.take(";")
                rows.append(row)
                row = []
            elif sep != "]":
                raise MatlabSyntaxError(f"',', ';' or ']' expected, {sep!r} found")
        if row:
            rows.append(row)
        if not rows:
            raise MatlabSyntaxError("an empty []")
        try:
            return np.vstack([np.hstack(r) for r in rows])
        except ValueError as err:
            raise MatlabSyntaxError(f"the entries of [...] do not fit: {err}") from None


# --------------------------------------------------------------------------- the cells

_ASSIGN = re.compile(r"([A-Za-z_]\w*)\s*=(?!=)\s*(.+)")
_MULTI = re.compile(r"\[\s*(\w+)\s*,\s*(\w+)\s*\]\s*=\s*(\w+)\s*\((.*)\)")


@dataclass
class Run:
    """What ``[t, x] = ode45(f, Tspan, x0)`` of a cell names, with the cell's values."""

    f: Function
    tspan: np.ndarray
    x0: np.ndarray
    env: dict


def interpret(cell: NotesCell) -> Run:
    """Run the statements of an example cell up to its ``ode45`` (module Notes)."""
    env: dict = {}
    for lineno, line in cell.lines:
        for stmt in statements(strip_comment(line)):
            where = f"In [{cell.number}], {cell.file}, line {lineno}: {stmt!r}"
            try:
                if stmt in IGNORED:
                    continue
                multi = _MULTI.fullmatch(stmt)
                if multi:
                    first, second, func, args = multi.groups()
                    values = [Expression(tokens(a), env).value() for a in statements(args, ",")]
                    if func == "ode45":
                        f, tspan, x0 = values
                        if not isinstance(f, Function):
                            raise MatlabSyntaxError("ode45's first argument is not a function")
                        return Run(f, tspan.ravel(), x0.ravel(), env)
                    if func != "eig" or len(values) != 1:
                        raise MatlabSyntaxError(f"[{first}, {second}] = {func}(...) is not read")
                    w, v = np.linalg.eig(values[0])
                    env[first], env[second] = v, np.diag(w)
                    continue
                m = _ASSIGN.fullmatch(stmt)
                if not m:
                    raise MatlabSyntaxError("a statement this reader does not run")
                env[m[1]] = Expression(tokens(m[2]), env).value()
            except MatlabSyntaxError as err:
                raise MatlabSyntaxError(f"{where}: {err}. {UNREAD}") from None
    raise MatlabSyntaxError(f"In [{cell.number}] ({cell.file}) calls no [t,x] = ode45(...)")


def notes_trajectory(run: Run) -> np.ndarray:
    """The notes' ``ode45`` as ``solve_ivp``: the states at the notes' own samples."""
    def rhs(t, x):
        dx = run.f(_matrix(t), x.reshape(-1, 1))
        if dx.shape != (x.size, 1):
            raise MatlabSyntaxError(f"the ode45 function returns a {dx.shape} matrix for a "
                                    f"{x.size}-state x")
        return dx.ravel()

    t = run.tspan
    sol = solve_ivp(rhs, (t[0], t[-1]), run.x0, t_eval=t, method="DOP853", rtol=1e-10,
                    atol=1e-12)
    assert sol.success, sol.message
    return sol.y.T


# --------------------------------------------------------------------------- the test


@pytest.fixture(scope="module")
def lecture() -> dict[str, NotesCell]:
    return load_lecture()


@pytest.fixture(scope="module")
def notes_runs(lecture):
    """``notes_runs("16")``: In [16] interpreted and integrated (:func:`interpret`,
    :func:`notes_trajectory`), once for the closed-loop and the figure tests; a cell that
    cannot be read raises MatlabSyntaxError each time it is asked for."""
    done: dict[str, tuple[Run, np.ndarray]] = {}

    def get(number: str) -> tuple[Run, np.ndarray]:
        if number not in done:
            run = interpret(_cell(lecture, number))
            done[number] = run, notes_trajectory(run)
        return done[number]
    return get


def notes_read(cells: str, read):
    """``read()``, or a failure without a traceback when the notes' ``cells`` cannot be read
    (a MatlabSyntaxError, whose message names the statement); the failure is raised after the
    ``except``, so that it does not chain the reader's exception."""
    try:
        return read()
    except MatlabSyntaxError as err:
        problem = f"the notes' {cells} cannot be read: {err}"
    pytest.fail(problem, pytrace=False)


@pytest.mark.parametrize("number", list(EXAMPLES), ids=lambda n: f"In{n}-nb{EXAMPLES[n].notebook}")
def test_notebook_runs_the_lecture_closed_loop(number, lecture, notes_runs, notebook):
    example = EXAMPLES[number]
    cell = _cell(lecture, number)
    _, x_notes = notes_read(f"In [{number}]", lambda: notes_runs(number))
    run = notebook(example.notebook)
    sim = simulation_call(run, example)
    res = getattr(ctrlnb, example.simulate.rpartition(".")[2])(**vars(sim))
    where = f"{run.path.name}, code cell {example.cell}"
    if res.x.shape != x_notes.shape:
        pytest.fail(f"In [{number}] -> {where}: the notebook's run has {res.x.shape[0]} samples "
                    f"of {res.x.shape[1]} states, the notes' {x_notes.shape[0]} of "
                    f"{x_notes.shape[1]}", pytrace=False)
    gap = np.abs(res.x - x_notes)
    k, state = np.unravel_index(np.argmax(gap), gap.shape)
    allowed = STATE_TOL * (1.0 + float(np.abs(x_notes).max()))
    if gap[k, state] > allowed:
        law = "\n    ".join(f"{cell.file}, line {n}: {line.strip()}" for n, line in cell.lines
                            if re.match(r"\s*(control\w*|sys_dyn)\s*=", line))
        call = ", ".join(f"{name}={_short(value)}" for name, value in vars(sim).items()
                         if name in ("x_ref", "u_ff", "disturbance", "limit", "E")
                         and value is not None)
        pytest.fail(
            f"In [{number}] -> {where}: the notebook's closed loop is not the notes'.\n"
            f"  the largest gap: state x({state + 1}) (the notes' numbering, as in the "
            f"notebook's state) at t = {res.t[k]:g}: the notebook {res.x[k, state]:.6g}, the "
            f"notes' code {x_notes[k, state]:.6g}; allowed {STATE_TOL:g} x (1 + max|x|) = "
            f"{allowed:.2g}\n  the notes' law and dynamics:\n    {law}\n"
            f"  the notebook's call: {example.simulate}(A, B, K, x0, t, {call or 'no reference'})"
            "\n  Reproduce the notes' code as written (if it is wrong, correct it afterwards in "
            "an erratum, as notebook 07 does with A_lec).", pytrace=False)


_PLOT = re.compile(r"plot\s*\((.*)\)")


def plotted_lines(cell: NotesCell, env: dict) -> dict[int, list[np.ndarray]]:
    """Panel -> the y data of each line the plot cell's ``plot(X1,Y1,X2,Y2,...)`` calls draw,
    in order, evaluated on ``env`` (the example's values, with ``t`` and ``x`` of its run): a
    matrix Y draws one line per column (MATLAB's rule), a row one line."""
    panels: dict[int, list[np.ndarray]] = {}
    current = 1
    for lineno, line in cell.lines:
        for stmt in statements(strip_comment(line)):
            m, p = _SUBPLOT.fullmatch(stmt), _PLOT.fullmatch(stmt)
            if m:
                current = int(m[3])
            if not p:
                continue
            where = f"In [{cell.number}], {cell.file}, line {lineno}: {stmt!r}"
            quoted = [a for a in statements(p[1], ",") if a[:1] in ("'", '"')]
            if quoted:
                raise MatlabSyntaxError(
                    f"{where}: the quoted argument(s) {', '.join(quoted)} (a line style, colour "
                    "or property): styles are not compared yet. Compare them in "
                    "tests/test_lecture_figures.py (its docstring, 'Not compared'), and read "
                    "plot(X1,Y1,LineSpec,...) here")
            try:
                args = [Expression(tokens(a), env).value() for a in statements(p[1], ",")]
            except MatlabSyntaxError as err:
                raise MatlabSyntaxError(f"{where}: {err}. {UNREAD}") from None
            if len(args) % 2:
                raise MatlabSyntaxError(f"{where}: plot(X1,Y1,...) with an odd number of "
                                        "arguments")
            for X, Y in zip(args[::2], args[1::2], strict=True):
                if Y.shape[0] != X.size and Y.shape[1] == X.size:
                    Y = Y.T
                if Y.shape[0] != X.size:
                    raise MatlabSyntaxError(f"{where}: a {Y.shape} Y against {X.size} times")
                panels.setdefault(current, []).extend(Y[:, j] for j in range(Y.shape[1]))
    return panels


@pytest.mark.parametrize("number", list(FIGURES), ids=lambda n: f"In{n}-nb{FIGURES[n].notebook}")
def test_notebook_figure_draws_the_lecture_lines(number, lecture, notes_runs, notebook):
    """Each line of the notes' plot cell, computed from the notes' run, is the notebook
    figure's line at the same place in the same panel."""
    entry = FIGURES[number]

    def read():
        notes_run, x_notes = notes_runs(entry.example)
        env = {**notes_run.env, "t": notes_run.tspan.reshape(-1, 1), "x": x_notes}
        return plotted_lines(_cell(lecture, number), env)

    lines = notes_read(f"In [{number}] or In [{entry.example}]", read)
    run = notebook(entry.notebook)
    fig = run.figure(entry.cell)
    head = f"In [{number}] -> {run.path.name}, figure cell {entry.cell}"
    problems = []
    for k, wanted in sorted(lines.items()):
        drawn = fig.axes[k - 1].get_lines()
        if len(drawn) != len(wanted):
            problems.append(f"panel {k}: {len(drawn)} lines, the notes' plot draws "
                            f"{len(wanted)}")
            continue
        for j, (want, line) in enumerate(zip(wanted, drawn, strict=True), 1):
            got = np.asarray(line.get_ydata(), dtype=float)
            allowed = LINE_TOL * (1.0 + float(np.abs(want).max()))
            if got.shape != want.shape:
                problems.append(f"panel {k}, line {j} ({line.get_label()!r}): {got.size} "
                                f"points, the notes' {want.size}")
            elif np.abs(got - want).max() > allowed:
                i = int(np.argmax(np.abs(got - want)))
                problems.append(f"panel {k}, line {j} ({line.get_label()!r}): at sample {i} "
                                f"the figure has {got[i]:.6g}, the notes' plot {want[i]:.6g} "
                                f"(allowed {allowed:.2g})")
    if problems:
        pytest.fail(f"{head}: the figure's lines are not the notes' plot:\n  "
                    + "\n  ".join(problems), pytrace=False)


def _short(value) -> str:
    text = repr(value.tolist() if isinstance(value, np.ndarray) else value)
    return text if len(text) <= 60 else text[:57] + "..."


# --------------------------------------------------------------------------- self-tests


def _env_value(text: str, **env):
    return Expression(tokens(text), {k: _matrix(v) for k, v in env.items()}).value()


def test_self_spaces_in_brackets():
    assert _env_value("[1 -2]").tolist() == [[1, -2]]
    assert _env_value("[1 - 2]").tolist() == [[-1]]
    assert _env_value("[1 , 2; 3 4]").tolist() == [[1, 2], [3, 4]]
    assert _env_value("[A*x + B]", A=[[2]], x=[[3]], B=[[1]]).tolist() == [[7]]
    assert _env_value("[0 ;0 ;1]").tolist() == [[0], [0], [1]]
    assert _env_value("[x(1,:)-4;x(2,:)]", x=[[5], [6]]).tolist() == [[1], [6]]


def test_self_expressions():
    K, x = [[2.0, 3.0]], [[1.0], [-1.0]]
    assert _env_value("-K*(x - [0;1] )", K=K, x=x).tolist() == [[4.0]]
    assert _env_value("-w^2*sin(w*t)+2*w*cos(w*t)", w=2, t=0).tolist() == [[4.0]]
    assert _env_value("sign(u).*min(abs(u),10)", u=[[-12.0], [3.0]]).tolist() == [[-10], [3]]
    assert _env_value("[zeros(size(t));x_des*ones(size(t))]", t=0.5, x_des=4).tolist() == [
        [0], [4]]
    assert _env_value("0:0.1:0.3").shape == (1, 4)
    assert _env_value("polyvalm([1 5 6],A)", A=[[0, 1], [0, 0]]).tolist() == [[6, 5], [0, 6]]
    f = _env_value("@(t,x)[A*x + B*t]", A=[[1]], B=[[2]])
    assert f(_matrix(3.0), _matrix(1.0)).tolist() == [[7.0]]


@pytest.mark.parametrize("text, says", [
    ("foo(1)", "not defined"), ("[1 2", "unclosed"), ("A^2", "scalar"), ("1:2", "start:step"),
    ("[1 2; 3]", "do not fit"), ("sin", "needs its arguments"), ("2 3", "unexpected"),
    ("[1 2] + [1 2 3]", "+ of a (1, 2) and a (1, 3)"),
])
def test_self_unread_expressions_fail(text, says):
    with pytest.raises(MatlabSyntaxError, match=re.escape(says)):
        _env_value(text, A=[[1, 0], [0, 1]])


FAKE = """In [5]:
clc
A = [0 1; 0 0];
B = [0  ;1];
M_A = ctrb(A,B);
phi_A = polyvalm([1 5 6],A);
K = [0 1]*inv(M_A)*phi_A;
[v,d] = eig(A-B*K);
control = @(x)[-K*([x(1,:)-4;x(2,:)])];
sys_dyn = @(t,x)[A*x + B*control(x)];
Tspan = 0:0.1:8;
x0 = [1;0];
[t,x] = ode45(sys_dyn,Tspan,x0);
"""


def test_self_interpret_a_cell():
    """The double integrator with K = [6, 5] from In [12]'s Ackermann line and a set point 4
    in the law, from x0 = [1; 0]: x1 = 4 - 3 (3 e^{-2t} - 2 e^{-3t}), the loop's closed form."""
    run = interpret(lecture_cells([_File("f.txt", FAKE)])["5"])
    assert run.env["K"].tolist() == [[6.0, 5.0]]
    assert sorted(np.linalg.eigvals(run.env["d"]).real) == pytest.approx([-3, -2])
    x = notes_trajectory(run)
    t = run.tspan
    # e = x1 - 4 from e(0) = -3, e'(0) = 0 with poles -2, -3: e = -3 (3 e^{-2t} - 2 e^{-3t})
    assert np.allclose(x[:, 0], 4 - 3 * (3 * np.exp(-2 * t) - 2 * np.exp(-3 * t)), atol=1e-8)
    with pytest.raises(MatlabSyntaxError, match="calls no"):
        interpret(lecture_cells([_File("f.txt", "In [6]:\nA = 1;\n")])["6"])
    with pytest.raises(MatlabSyntaxError, match=r"line 2: 'plot\(t,x\)'"):
        interpret(lecture_cells([_File("f.txt", "In [7]:\nplot(t,x)\n")])["7"])



def test_self_plotted_lines():
    text = ("In [9]:\nfigure;\nsubplot(2,1,1)\nplot(t,x,t,2*ones(size(t)))\nlegend('a','b','c')\n"
            "subplot(2,1,2)\nplot(t',u(x'))\n")
    cell = lecture_cells([_File("f.txt", text)])["9"]
    t = np.array([[0.0], [1.0], [2.0]])
    x = np.array([[1.0, 4.0], [2.0, 5.0], [3.0, 6.0]])
    u = Function(("x",), tokens("-[1 1]*x"), {})
    lines = plotted_lines(cell, {"t": t, "x": x, "u": u})
    assert [y.tolist() for y in lines[1]] == [[1, 2, 3], [4, 5, 6], [2, 2, 2]]   # per column
    assert [y.tolist() for y in lines[2]] == [[-5, -7, -9]]                        # a row: one
    odd = lecture_cells([_File("f.txt", "In [9]:\nplot(t)\n")])["9"]
    with pytest.raises(MatlabSyntaxError, match="odd number"):
        plotted_lines(odd, {"t": t})
    unread = lecture_cells([_File("f.txt", "In [9]:\nplot(t,stairs(t))\n")])["9"]
    with pytest.raises(MatlabSyntaxError, match="IGNORED and a function to BUILTINS"):
        plotted_lines(unread, {"t": t})


@pytest.mark.parametrize("call, quoted", [
    ("plot(t,x,'--')", "'--'"),
    ("plot(t,x(:,1),'r',t,x(:,2))", "'r'"),
    ("plot(t, x, 'LineWidth', 2)", "'LineWidth'"),
    ('plot(t,x,"k:")', '"k:"'),
])
def test_self_plot_styles_raise(call, quoted):
    """A style string in a notes ``plot`` fails, named, before the evaluation (which would
    otherwise fail on the quote with the misleading advice of UNREAD)."""
    cell = lecture_cells([_File("f.txt", f"In [9]:\nsubplot(2,1,1)\n{call}\n")])["9"]
    says = f"In [9], f.txt, line 3: {call!r}: the quoted argument(s) {quoted}"
    with pytest.raises(MatlabSyntaxError, match=re.escape(says) + ".*styles are not compared"):
        plotted_lines(cell, {})
    assert plotted_lines(lecture_cells([_File("f.txt", "In [9]:\nplot(t',x')\n")])["9"],
                         {"t": np.array([[0.0], [1.0]]), "x": np.array([[1.0], [2.0]])})

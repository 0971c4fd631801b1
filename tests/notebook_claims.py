"""The notebooks run in-process, and the claims a test makes about the numbers in their text.

Shared by ``tests/test_alt_texts.py`` (the figures' text alternatives, checked against the
plotted lines) and ``tests/test_markdown_numbers.py`` (the numbers the Markdown cells state,
checked against what the notebook computes). Both describe their rules in their module Notes;
the notebook fixture that runs each notebook once per session is in ``tests/conftest.py``.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import io
import re
import types
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import matplotlib
import matplotlib.pyplot as plt
import nbformat
import numpy as np
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
#: Every numbered notebook but the index (00), by its two-digit prefix: next term's 09 too.
NOTEBOOKS = {p.name[:2]: p for p in sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
             if not p.name.startswith("00-")}
SKIP_TAG = "nbval-ignore-output"
ABOUT = 0.05                # "about": within 5 %, when rounding does not already match
JUST_UNDER = 0.10           # "just under X": 0.9 X <= value < X
ZERO = 1e-3                 # a stated plain 0: |value| <= 1e-3 (the smallest plotted range is 0.2)
DESIGN = 1e-6               # a placed pole or a gain: equal to 1e-6, relative
EQUAL = 1e-9                # an exact claim this close to its number should be a design claim
CLOSE = 0.01                # "close": within 1 % (a settled value where rounding allows +-0.5)
WITHIN_LOW = 0.75           # "within about T": at least 3/4 T

# a number, or the upper end of a range ("2.7-2.8 s", "1.04x-1.10x"): a minus right after a
# letter, a dot, a power or a bracket belongs to a name or an expression, not to a number. TeX's
# powers of ten are one number with their exponent: "$10^{-3}$", "$3\cdot10^{-4}$" (3e-4).
_TEX_POWER = r"(?:(-?\d+(?:\.\d+)?)\s*\\(?:cdot|times)\s*)?10\^\{(-?\d+)\}"
NUMBER = re.compile(r"(?<![\w.^/)\-])" + _TEX_POWER.replace("(-?", "(?:-?")
                    + r"|(?<![\w.^/)\-])-?\d+(?:\.\d+)?(?:/\d+)?(?:e-?\d+)?"
                    r"|(?<=\d-)\d+(?:\.\d+)?|(?<=\d[x%]-)\d+(?:\.\d+)?")  # 1.04x-1.10x
_MAGIC = re.compile(r"^%matplotlib\b.*$", re.M)


def alt_cells(nb) -> dict[str, str]:
    """The alt of every code cell that has one, by cell id (``fig-...``)."""
    return {cell.id: cell.metadata["ctrlnb"]["alt"] for cell in nb.cells
            if cell.cell_type == "code" and cell.metadata.get("ctrlnb", {}).get("alt")}


def check_registry() -> tuple[dict[str, Callable], Callable]:
    """A dict of checks by key, and the decorator ``@check(key)`` that adds one (once per key:
    two checks for one alt or cell would leave one of them unused)."""
    checks: dict[str, Callable] = {}

    def check(key: str):
        def register(func):
            assert key not in checks, f"two checks for {key}"
            checks[key] = func
            return func
        return register

    return checks, check


# --------------------------------------------------------------------------- the claims


def _plain(text: str) -> str:
    """A number as Python writes it: TeX's "3\\cdot10^{-4}" is "3e-4", "10^{-3}" is "1e-3"."""
    power = re.fullmatch(_TEX_POWER, text)
    return f"{power[1] or 1}e{power[2]}" if power else text


def _value(text: str) -> float:
    text = _plain(text)
    if "/" in text:
        num, den = text.split("/")
        return float(num) / float(den)
    return float(text)


def _half_unit(text: str) -> float:
    """Half a unit of the last digit written: "41.7" -> 0.05, "12" -> 0.5, "1e-12" -> 5e-13;
    0 for a fraction ("1/2" is exact); :data:`ZERO` for a plain 0."""
    text = _plain(text)
    if "/" in text:
        return 0.0
    if text.lstrip("-") == "0":
        return ZERO
    mantissa, _, exponent = text.lstrip("-").partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def phrase_pieces(phrase: str) -> tuple[list[str], list[str]]:
    """A claim's phrase cut into the text around its numbers and the numbers in braces:
    ``texts`` has one more entry than ``numbers`` (``"x_{{des}} = {4}"`` is ``["x_{des} = ",
    ""]`` and ``["4"]``). A literal brace is doubled, as in ``str.format``; ValueError for a
    lone brace, a phrase without a number or braces around something else."""
    texts, expected, current = [], [], []
    for piece in re.findall(r"\{\{|\}\}|\{[^{}]*\}|[^{}]+|[{}]", phrase):
        if piece in ("{{", "}}"):          # a literal brace, as in str.format: TeX's {}
            current.append(piece[0])
        elif piece.startswith("{") and len(piece) > 1:
            texts.append("".join(current))
            expected.append(piece[1:-1])
            current = []
        elif piece in ("{", "}"):
            raise ValueError(f"a lone brace in {phrase!r}: write a literal one as {{{{ or }}}}")
        else:
            current.append(piece)
    texts.append("".join(current))
    if not expected:
        raise ValueError(f"a claim needs a number in braces: {phrase!r}")
    for number in expected:
        if not NUMBER.fullmatch(number) and not NUMBER.fullmatch(_plain(number)):
            raise ValueError(f"{{{number}}} in {phrase!r} is not a number (a literal brace "
                             "is doubled: x_{{des}})")
    return texts, expected


class Claims:
    """One text (a figure's alt, a Markdown cell) and the claims a check makes about it.

    ``noun`` names the text in messages ("alt", "Markdown"), ``source`` what its numbers are
    measured on ("the figure", "the notebook"). ``prose`` is the set of positions of the
    numbers that :meth:`verify` requires a claim for (default: every number of the text).
    ``rounds_equal`` lets :meth:`exact` find the value equal to the number (a text that copies
    rounded figures from another file, as the README copies ``benchmarks/results.md``).

    Failed claims are collected, so that :meth:`verify` reports all of them at once.
    """

    def __init__(self, key: str, text: str, *, noun: str = "alt", source: str = "the figure",
                 prose: set[int] | None = None, rounds_equal: bool = False):
        self.key, self.text, self.noun, self.source = key, text, noun, source
        self.rounds_equal = rounds_equal
        self.tokens = {m.start(): m.group() for m in NUMBER.finditer(text)}
        self.required = set(self.tokens) if prose is None else set(prose) & set(self.tokens)
        self.checked: set[int] = set()
        self.failures: list[str] = []
        self.log: list[tuple[str, str, float, str, bool]] = []     # for reports

    # ---------------------------------------------------------------- the phrase
    def _stated(self, phrase: str) -> tuple[str, list[str]] | None:
        """The phrase as the text says it and its numbers as written there.

        A phrase has one number in braces, or several ("K = [{24}, {23}, {7}]"); a literal brace
        is doubled, as in ``str.format`` (r"x_{{des}} = {4}" is the TeX "x_{des} = 4"). If the
        text says the phrase with other numbers, that is a failure (the check is out of date),
        but the text's numbers are still returned, so that the failure message also tells
        whether the new numbers match what is measured.
        """
        texts, expected = phrase_pieces(phrase)
        pattern = "".join(re.escape(t) + (f"({NUMBER.pattern})" if k < len(expected) else "")
                          for k, t in enumerate(texts))
        plain = "".join(t + (expected[k] if k < len(expected) else "")
                        for k, t in enumerate(texts))
        found = [m for m in re.finditer(pattern, self.text)
                 if all(self.tokens.get(m.start(g)) == m[g] for g in range(1, len(expected) + 1))]
        if len(found) != 1:
            said = "says it more than once" if found else "no longer says it"
            at = self.text.find(plain) if not found else -1
            if at >= 0:             # said, but the braces do not hold its numbers whole
                whole = [m.group() for m in NUMBER.finditer(self.text, at, at + len(plain))]
                self.failures.append(
                    f"{plain!r}: the {self.noun} says it, but its numbers are "
                    f"{', '.join(whole)}: put each whole number in braces, its sign "
                    f"included ({{-2}}); a power of ten is one number, written as Python "
                    f"writes it ({{3e-4}} for $3\\cdot10^{{-4}}$)")
                return None
            self.failures.append(f"{plain!r}: the {self.noun} {said}; update the check. "
                                 f"{self.noun[:1].upper() + self.noun[1:]}: {self.text!r}")
            return None
        written = [found[0][g] for g in range(1, len(expected) + 1)]
        said = found[0][0]
        if [_plain(w) for w in written] != expected:
            self.failures.append(f"{said!r}: the {self.noun} now says {', '.join(written)} "
                                 f"where its check says {', '.join(expected)}: correct the "
                                 f"{self.noun} if its number is wrong, else the check")
        self.checked.update(found[0].start(g) for g in range(1, len(expected) + 1))
        return said, written

    def _claim(self, phrase: str, values: tuple, named: dict, rule: str,
               ok: Callable[[float, float, float], bool]):
        """Check every measured value against the number the phrase states. ``values`` are
        numbers or arrays; ``named`` the same with a name the failure message gives them. A
        phrase with several numbers takes one value per number, in order (one array or as
        many scalars)."""
        stated = self._stated(phrase)
        if stated is None:
            return
        plain, written = stated
        if len(written) == 1:
            pairs = [(written[0], float(m), name)
                     for name, value in [("", v) for v in values]
                     + [(f" ({k})", v) for k, v in named.items()]
                     for m in np.ravel(np.asarray(value, dtype=float))]
        else:
            measured = np.ravel(np.asarray(values, dtype=float))
            if named or measured.size != len(written):
                raise ValueError(f"{phrase!r} states {len(written)} numbers: give one value "
                                 f"for each, in order; got {measured.size}"
                                 f"{' and named ones' if named else ''}")
            pairs = [(w, float(m), f" (number {k + 1})")
                     for k, (w, m) in enumerate(zip(written, measured, strict=True))]
        for number, measured, name in pairs:
            passed = bool(ok(measured, _value(number), _half_unit(number)))
            self.log.append((plain, number, measured, rule, passed))
            if not passed:
                self.failures.append(f"{plain!r} states {number}, {self.source} shows "
                                     f"{measured:.6g}{name} (rule: {rule})")

    # ---------------------------------------------------------------- the rules
    def exact(self, phrase: str, *values, **named):
        """The value rounds to the stated number at its last digit.

        Two results fail all the same, unless the text was made with ``rounds_equal=True``,
        because a looser rule than the value allows would let an edited number pass:

        - the value *equals* the number (a parameter, a placed pole, K = [6, 5]): claim it
          with :meth:`design`, since ``exact`` would let "6" stand for 5.6;
        - the value is within :data:`CLOSE` of a number whose rounding is looser than that
          (x1 "settles at 2" at 1.9997, a fitted frequency 1.99999): claim it with
          :meth:`close`, since ``exact`` would let "2" stand for 2.4.
        """
        start = len(self.log)
        self._claim(phrase, values, named, "rounds to it at its last digit", _rounds)
        logged = self.log[start:]
        if self.rounds_equal or not logged or not all(passed for *_, passed in logged):
            return
        written = ", ".join(n for _, n, *_ in logged)
        if all(_equal(measured, _value(number)) for _, number, measured, *_ in logged):
            self.failures.append(f"{logged[0][0]!r}: {self.source} gives exactly {written}: "
                                 "claim it with design (exact accepts anything that rounds "
                                 "to it)")
        elif all(_loosely_rounded(measured, number) for _, number, measured, *_ in logged):
            shown = ", ".join(f"{measured:.6g}" for _, _, measured, *_ in logged)
            self.failures.append(f"{logged[0][0]!r}: {self.source} gives {shown}, within "
                                 f"{CLOSE:.0%} of {written}: claim it with close (exact accepts "
                                 "anything that rounds to it, "
                                 f"{_rounding_range(logged[0][1])})")

    def close(self, phrase: str, *values, **named):
        """A result that should be the number, where its rounding is loose (a settled value,
        a slope, a fitted frequency): it rounds to the number and is within :data:`CLOSE` of
        it, relative (a stated plain 0 takes :data:`ZERO`, as for :meth:`exact`)."""
        self._claim(phrase, values, named, f"rounds to it and within {CLOSE:.0%} of it",
                    lambda m, x, h: _rounds(m, x, h) and (x == 0 or abs(m - x) <= CLOSE * abs(x)))

    def about(self, phrase: str, *values, **named):
        self._claim(phrase, values, named, f"rounds to it or within {ABOUT:.0%}", _about)

    def just_under(self, phrase: str, *values, log: bool = False, **named):
        rule = ("less than a tenth of a decade below it" if log
                else f"below it by less than {JUST_UNDER:.0%}")
        floor = 10 ** -0.1 if log else 1 - JUST_UNDER
        self._claim(phrase, values, named, rule, lambda m, x, h: x * floor <= m < x)

    def within(self, phrase: str, *values, **named):
        self._claim(phrase, values, named,
                    f"at most it or about it, and at least {WITHIN_LOW:g} of it",
                    lambda m, x, h: WITHIN_LOW * x <= m and (m <= x or _about(m, x, h)))

    def design(self, phrase: str, *values, **named):
        self._claim(phrase, values, named, f"equal to it within {DESIGN:g}, relative",
                    lambda m, x, h: abs(m - x) <= DESIGN * max(abs(x), 1.0))

    def below_about(self, phrase: str, *values, **named):
        self._claim(phrase, values, named, "below it or about it",
                    lambda m, x, h: m < x or _about(m, x, h))

    def less(self, phrase: str, *values, **named):
        self._claim(phrase, values, named, "strictly less", lambda m, x, h: m < x)

    def greater(self, phrase: str, *values, **named):
        self._claim(phrase, values, named, "strictly greater", lambda m, x, h: m > x)

    def given(self, phrase: str) -> float:
        """A number the text states as its own criterion; the check uses the returned value."""
        stated = self._stated(phrase)
        if stated is not None and len(stated[1]) != 1:
            raise ValueError(f"given takes one number in braces: {phrase!r}")
        return np.nan if stated is None else _value(stated[1][0])

    def holds(self, phrase: str, condition: bool, shown: str):
        # the phrase as whole words: "rises" is not found in "arises"
        if not re.search(rf"(?<!\w){re.escape(phrase)}(?!\w)", self.text):
            self.failures.append(f"{phrase!r}: the {self.noun} no longer says it; update the "
                                 f"check. {self.noun[:1].upper() + self.noun[1:]}: {self.text!r}")
        elif not condition:
            self.failures.append(f"{phrase!r} does not hold: {self.source} shows {shown}")

    def verify(self):
        """Fail with every claim that did not hold and every number no claim checked."""
        unchecked = [f"{self.tokens[i]!r} in {self.text[max(i - 20, 0):i + 12]!r}"
                     for i in sorted(self.required - self.checked)]
        if unchecked:
            named = (", or name one that is not a result with states(phrase, kind)"
                     if hasattr(self, "states") else "")
            self.failures.append(f"numbers no claim checks: {'; '.join(unchecked)}. Claim "
                                 f"each (design, exact, about, ...){named}")
        if self.failures:
            pytest.fail(f"{self.noun} of {self.key}:\n  " + "\n  ".join(self.failures),
                        pytrace=False)


def _rounds(measured: float, stated: float, half: float) -> bool:
    return abs(measured - stated) <= half * (1 + 1e-9)


def _equal(measured: float, stated: float) -> bool:
    """Equal far inside :data:`DESIGN`: what a claim with ``exact`` should not find."""
    return abs(measured - stated) <= EQUAL * max(abs(stated), 1.0)


def _loosely_rounded(measured: float, number: str) -> bool:
    """Within :data:`CLOSE` of a non-zero number whose rounding allows more than that."""
    stated = _value(number)
    return (stated != 0 and _half_unit(number) > CLOSE * abs(stated)
            and abs(measured - stated) <= CLOSE * abs(stated))


def _rounding_range(number: str) -> str:
    """What ``exact`` accepts for a number: "1.5 to 2.5" for "2"."""
    stated, half = _value(number), _half_unit(number)
    return f"{stated - half:g} to {stated + half:g}"


def _about(measured: float, stated: float, half: float) -> bool:
    return _rounds(measured, stated, half) or abs(measured - stated) <= ABOUT * abs(stated)


# --------------------------------------------------------------------------- the notebooks


class NotebookRun:
    """One executed notebook: the figures each code cell drew and the namespace after it, by
    cell id, and its alts and Markdown cells."""

    def __init__(self, path: Path, nb):
        self.path = path
        self.alts = alt_cells(nb)
        self.markdown = {cell.id: cell.source for cell in nb.cells
                         if cell.cell_type == "markdown"}
        self.code = {cell.id: cell.source for cell in nb.cells if cell.cell_type == "code"}
        self.order = [(cell.cell_type, cell.id) for cell in nb.cells]
        self.figures: dict[str, list] = {}
        self.namespaces: dict[str, dict] = {}

    def figure(self, cell: str):
        figures = self.figures.get(cell, [])
        assert len(figures) == 1, (f"{self.path.name}, cell {cell}: expected one figure, the "
                                   f"cell drew {len(figures)}")
        return figures[0]

    def namespace_under(self, markdown: str) -> Namespace:
        """The notebook's variables once the code under a Markdown cell has run: after the last
        code cell executed before the next Markdown cell (or before this one, if no code cell
        follows it). The values are a deep copy taken when that cell ran, so a later cell
        that binds a name again or changes an object in place (a list it appends to, an array
        it writes into) does not change them; figures, axes, modules and the few objects that
        cannot be copied are shared (:func:`_deep_copy`)."""
        at = self.order.index(("markdown", markdown))
        end = next((k for k in range(at + 1, len(self.order))
                    if self.order[k][0] == "markdown"), len(self.order))
        ran = self._ran_before(end)             # the code under this cell, else the code above
        assert ran, f"{self.path.name}: no code ran before or under {markdown}"
        return Namespace(self, ran[-1])

    def _ran_before(self, end: int) -> list[str]:
        """The code cells among the notebook's first ``end`` cells that ran, in order."""
        return [cell_id for _, cell_id in self.order[:end] if cell_id in self.namespaces]

    def calls(self, cell: str, owner, names: tuple[str, ...], watch: tuple[str, ...] = ()
              ) -> dict[str, list[Call]]:
        """Every call the code cell ``cell`` makes of ``owner.<name>`` for each of ``names``:
        ``owner`` is a module (``ctrlnb``, ``ctrlnb.energy``) or ``None`` for the names the
        cell finds among the notebook's variables (``from ctrlnb.discrete import ...``).

        The cell runs again, its output discarded, on a deep copy of the variables it started
        from (a list it appends to, an array it fills, are copies), with the functions wrapped
        to record their arguments, their result and the cell's variables ``watch`` at the call
        (a loop variable): for the values a cell passes as literals or keeps only for its last
        pass. The notebook's own run is left as it was.
        """
        before = self._ran_before(self.order.index(("code", cell)))
        variables = _deep_copy(self.namespaces[before[-1]]) if before else {}
        source = self.code[cell]
        log: dict[str, list[Call]] = {name: [] for name in names}

        def recorded(name, func):
            def wrapper(*args, **kwargs):
                result = func(*args, **kwargs)
                log[name].append(Call(args, kwargs, result,
                                      {w: variables.get(w) for w in watch}))
                return result
            return wrapper

        with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(io.StringIO()):
            for name in names:
                if owner is None:
                    variables[name] = recorded(name, variables[name])
                else:
                    mp.setattr(owner, name, recorded(name, getattr(owner, name)))
            exec(compile(_python(source), f"{self.path.name}, cell {cell} (again)", "exec"),
                 variables)
        missing = [name for name, made in log.items() if not made]
        assert not missing, f"{self.path.name}, cell {cell} never called {missing}"
        return log

    def namespace_at(self, cell: str) -> Namespace:
        """The variables after the code cell ``cell``, or, for a cell the runner skips (an
        explorer), after the last code cell that ran before it."""
        ran = self._ran_before(self.order.index(("code", cell)) + 1)
        assert ran, f"{self.path.name}: no code ran up to {cell}"
        return Namespace(self, ran[-1])

    def namespace_after(self, cell: str) -> Namespace:
        """The notebook's variables right after the code cell ``cell`` ran."""
        assert cell in self.namespaces, (f"{self.path.name}: no code cell {cell!r} ran (the "
                                         f"skipped explorers keep no namespace)")
        return Namespace(self, cell)


def _deep_copy(variables: dict) -> dict:
    """A deep copy of a notebook's variables, one memo for all (``res`` and ``x = res.x`` stay
    one array); a value that cannot be copied (a module, an open file) is shared, and so are
    the figures and axes (slow to copy, closed once their cell has run) and the builtins."""
    memo: dict = {}
    copied = {}
    for name, value in variables.items():
        if (type(value).__module__.startswith("matplotlib.") or name == "__builtins__"
                or isinstance(value, types.ModuleType | type)):
            memo[id(value)] = copied[name] = value    # builtins: patched ones stay seen
            continue
        try:
            copied[name] = copy.deepcopy(value, memo)
        except Exception:
            copied[name] = value
    return copied


class Call(NamedTuple):
    """One recorded call (:meth:`NotebookRun.calls`)."""

    args: tuple
    kwargs: dict
    result: object
    watched: dict


class Namespace(dict):
    """A notebook's variables after one of its code cells (as they were then), which can also
    give the variables after another: ``ns.after("03-06")["xd"]``, for a sentence about a
    result computed further down (a header, a summary)."""

    def __init__(self, run: NotebookRun, cell: str):
        super().__init__(run.namespaces[cell])
        self.run, self.cell = run, cell

    def after(self, cell: str) -> Namespace:
        return self.run.namespace_after(cell)

    def __missing__(self, name: str):
        later = [c for kind, c in self.run.order
                 if kind == "code" and name in self.run.namespaces.get(c, {})]
        where = (f"it is first set by code cell {later[0]!r}: if a cell was inserted between "
                 f"a Markdown cell and its code, the code under it changed; else read it with "
                 f"ns.after({later[0]!r})" if later else "no cell of the notebook sets it")
        raise KeyError(f"{name!r} is not among {self.run.path.name}'s variables after code "
                       f"cell {self.cell!r}; {where}")


def _python(source: str) -> str:
    """A cell's source as plain Python: ``%matplotlib inline`` is dropped (Agg is in use)."""
    source = _MAGIC.sub("", source)
    assert not re.search(r"^\s*[%!]", source, re.M), f"IPython syntax left in:\n{source}"
    return source


@contextlib.contextmanager
def _sandbox(folder: Path):
    """What the notebook changes (cwd, sys.path, rcParams, print options, warnings) is undone
    after. As in a kernel, the notebook's folder is the working directory and importable."""
    with contextlib.ExitStack() as stack:
        mp = stack.enter_context(pytest.MonkeyPatch.context())
        mp.chdir(folder)
        mp.syspath_prepend(str(folder))
        mp.setattr(plt, "show", lambda *args, **kwargs: None)
        stack.enter_context(matplotlib.rc_context())
        stack.enter_context(np.printoptions())
        stack.enter_context(warnings.catch_warnings())
        stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
        yield


def execute(path: Path) -> NotebookRun:
    """Run a notebook's code cells in one namespace and keep the figures of each cell."""
    nb = nbformat.read(path, as_version=4)
    run = NotebookRun(path, nb)
    namespace = {"__name__": "__main__", "display": lambda *args, **kwargs: None}
    with _sandbox(path.parent):
        for cell in nb.cells:
            if cell.cell_type != "code":
                continue
            if SKIP_TAG in cell.metadata.get("tags", []):
                assert "alt" not in cell.metadata.get("ctrlnb", {}), (path.name, cell.id)
                continue
            before = set(plt.get_fignums())
            try:
                exec(compile(_python(cell.source), f"{path.name}, cell {cell.id}", "exec"),
                     namespace)
            except Exception as err:
                raise RuntimeError(f"{path.name}, cell {cell.id}: {err!r}") from err
            new = [plt.figure(n) for n in plt.get_fignums() if n not in before]
            run.figures[cell.id] = new
            run.namespaces[cell.id] = _deep_copy(namespace)
            for fig in new:
                plt.close(fig)
    return run


# --------------------------------------------------------------------------- Markdown

#: What a number in a Markdown cell can be when it is not a result of the notebook's code.
STATED_KINDS = {
    "notes": "the lecture notes' own number, quoted (as in an erratum), or where in the notes",
    "course": "the course's structure: a notebook, section, erratum or step number",
    "suggestion": "a value the reader is invited to try (a slider setting, a change to make)",
    "convention": "a threshold or definition the text sets (a 2 % band, a tolerance)",
}
# an exponential's rate is a result (a pole): the -2 of $e^{-2t}$, $e^{-3k\Delta t}$
_RATE = r"-?\d+(?:\.\d+)?\s*(?:k\s*)?(?:\\Delta\s*)?t\}"
_NOT_CLAIMED = re.compile(
    r"(?s:`{3}.*?`{3})|`[^`]*`"                  # code blocks and spans
    r"|\]\([^)]*\)|</?[A-Za-z][^<>\n]*>"         # link targets, HTML tags (not "|z| < 1 ... >")
    r"|[_^](?:\{(?!" + _RATE + r")[^{}]*\}|\\?\w)"  # sub-, superscripts: x_{1,ss}, (A-BK)^{-1}
    r"|^.*(?:Previous:|Next:).*$"                # the navigation line
    r"|^# .*$|^\*MEC 560\b.*$"                   # the header: title and lecture section
    r"|^[ \t>]*\d+\.(?=\s)|^#+ \d+(?:\.\d+)*"    # list markers, heading numbers
    r"|\bErratum \d+(?:\.\d+)*",                 # erratum labels
    re.M)


def required_positions(text: str) -> set[int]:
    """Where the numbers of a Markdown text that a check must claim start: every number, in
    the prose and in TeX math, but not in code, link targets, HTML tags, sub- and superscripts
    (notation: $x_1$, $(A-BK)^{-1}$), the header and navigation lines, list markers, heading
    numbers and erratum labels (the course's structure). An exponential's rate ($e^{-2t}$,
    $e^{-3k\\Delta t}$) is claimed, and a power of ten ($3\\cdot10^{-4}$) is one number."""
    hidden = [m.span() for m in _NOT_CLAIMED.finditer(text)]
    return {m.start() for m in NUMBER.finditer(text)
            if not any(a <= m.start() < b for a, b in hidden)}


class Markdown(Claims):
    """The claims a check makes about one Markdown cell. Every number :func:`required_positions`
    finds needs a claim; any other number of the cell may have one."""

    def __init__(self, key: str, text: str):
        super().__init__(key, text, noun="Markdown", source="the notebook",
                         prose=required_positions(text))
        self.stated: list[tuple[str, str]] = []

    def states(self, phrase: str, kind: str):
        """A number (or several) that is not a result of the notebook's code: ``kind`` is one
        of :data:`STATED_KINDS`. Nothing is measured; the phrase must still be in the text.

        A "course" reference that can be looked up is: a notebook number ("notebook {04}")
        names a notebook that exists, a section number ("section {5}") a numbered heading of
        this notebook ("## 5. ..."), an erratum number ("({7.2})", "errata {1.1}") an
        erratum box of that notebook (:func:`course_reference_problems`)."""
        if kind not in STATED_KINDS:
            raise ValueError(f"kind must be one of {sorted(STATED_KINDS)}; got {kind!r}")
        stated = self._stated(phrase)
        if stated is None:
            return
        self.stated.append((phrase, kind))
        if kind == "course":
            self.failures += course_reference_problems(self.key[:2], stated[0], stated[1])


@functools.cache
def _structure(prefix: str) -> tuple[frozenset, frozenset]:
    """The numbered sections ("## 5. ...") and the erratum labels ("7.2") of notebook
    ``prefix``."""
    cells = nbformat.read(NOTEBOOKS[prefix], as_version=4).cells
    text = "\n".join(cell.source for cell in cells if cell.cell_type == "markdown")
    sections = frozenset(re.findall(r"^## (\d+)\. ", text, re.M))
    errata = frozenset(re.findall(r"\*\*Erratum (\d+\.\d+)\b", text))
    return sections, errata


def course_reference_problems(prefix: str, said: str, numbers: list[str]) -> list[str]:
    """What is wrong with the notebook, section and erratum numbers a "course" phrase of
    notebook ``prefix`` states (``said``, as the cell says it; ``numbers``, as written there):
    a notebook that does not exist, a section this notebook has no numbered heading for, an
    erratum no notebook has a box for. Other course numbers (a step of "Try this") pass."""
    problems = []
    tokens = NUMBER.finditer(said)          # the numbers in order; each goes with the word
    # ("notebook", "section") last before it: "notebook 04 and section 5"
    for number in numbers:
        at = next(m for m in tokens if m.group() == number).start()
        words = re.findall(r"\b([Nn]otebooks?|[Ss]ections?)\b", said[:at])
        notebook = bool(words) and words[-1].lower().startswith("notebook")
        section = bool(words) and not notebook
        if re.fullmatch(r"\d+\.\d+", number):
            owner = f"{int(number.split('.')[0]):02d}"
            if owner not in NOTEBOOKS or number not in _structure(owner)[1]:
                problems.append(f"{said!r}: no notebook has an erratum {number}")
        elif notebook:
            if f"{int(number):02d}" not in NOTEBOOKS and int(number) != 0:
                problems.append(f"{said!r}: there is no notebook {number} "
                                f"(there are {', '.join(NOTEBOOKS)})")
        elif section and number not in _structure(prefix)[0]:
            problems.append(f"{said!r}: notebook {prefix} has no section {number} (its "
                            f"numbered headings: {', '.join(sorted(_structure(prefix)[0]))})")
    return problems


def comment_positions(source: str) -> set[int]:
    """Where the numbers of a code cell's comments start (``# poles -2, -3``): every number of
    a ``#`` comment, found with Python's tokenizer, so that a ``#`` inside a string is not
    taken for one; a cell the tokenizer cannot read (IPython syntax) is read line by line."""
    import tokenize

    lines = source.splitlines(keepends=True)
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line))
    spans = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(source).readline):
            if tok.type == tokenize.COMMENT:
                row, col = tok.start
                spans.append((starts[row - 1] + col, starts[row - 1] + col + len(tok.string)))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        spans = [m.span() for m in re.finditer(r"(?m)(?<![\"'])#[^\n]*$", source)]
    return {m.start() for a, b in spans for m in NUMBER.finditer(source, a, b)}


class Comments(Markdown):
    """The claims a check makes about the numbers of one code cell's comments (the cell's
    whole source is the text; every number of its comments needs a claim, as for Markdown)."""

    def __init__(self, key: str, source: str):
        Claims.__init__(self, key, source, noun="comments", source="the notebook",
                        prose=comment_positions(source))
        self.stated = []

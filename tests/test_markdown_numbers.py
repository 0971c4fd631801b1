"""The numbers the notebooks' Markdown cells state, checked against what the notebooks compute.

The Markdown of a notebook says things like "K = [24, 23, 7]", "x1 settles at 2, half of
x_des", "the error falls about 5.5 times as dt falls five times" or "the peak torque is 41.7
N m". nbval compares a notebook's outputs with the committed ones, never its prose: a change of
a pole or a gain changes the printed numbers, nbval is updated with ``make notebooks``, and the
sentence above them goes on saying the old number. Here every number of every Markdown cell's
prose has a check, run on the notebook's own variables, so that such a sentence fails.

Notes
-----
Which numbers
    Every number of the cell, in the prose and in its TeX math ("$K = [24, 23, 7]$", a matrix,
    the 3 of "$e_{1,ss} = -3x_{des}/(3+k_1)$"), except the course's structure and notation,
    which :func:`notebook_claims.required_positions` leaves out: code, link targets, HTML tags,
    sub- and superscripts ($x_1$, $(A-BK)^{-1}$), the header and navigation lines, list
    markers, heading numbers and erratum labels. Each of these numbers needs a claim in its
    cell's check; a number left out may have one too. Two superscripts are results and are
    claimed: an exponential's rate (the -2 of $e^{-2t}$ and of $e^{-2k\\Delta t}$, a pole) and
    the exponent of a power of ten, which makes one number with it ($10^{-3}$,
    $3\\cdot10^{-4}$; its claim writes it as Python does: ``md.less("within ${1e-3}$ at",
    dev)``). A rate's braces are the number's inside TeX's doubled ones, sign included:
    ``md.design(r"like $e^{{{-2}t}}$", pole)``. The index notebook (00) states no results and
    is not read.

The variables
    Each notebook runs once per session, in-process (``tests/conftest.py``, shared with
    ``tests/test_alt_texts.py``, whose Notes describe the runner). A cell's check gets the
    notebook's variables once the code under the cell has run: after the last code cell
    before the next Markdown cell (or, for a cell with no code under it, after the code above
    it). ``ns.after("<code cell id>")`` gives the variables after any other code cell (for a
    header or a summary that states a result computed further down), and
    ``ns.run.calls(cell, owner, names)`` the calls a cell makes (for a value it passes as a
    literal or keeps only for its last loop pass). A check may also compute a number again
    with ctrlnb, where the notebook does not keep it in a variable.

Writing a check
    In ``tests/markdown_checks/nbNN.py``, one function per Markdown cell, registered under the
    key ``"NN-<cell id>"``: the notebook's two-digit prefix, a dash, the cell's id (for a cell
    whose id is ``04-12`` that is ``"04-04-12"``; for an id ``integral-state``,
    ``"04-integral-state"``)::

        @check("04-integral-state")
        def _integral_state(md, ns):
            '''After the lecture's simulation: where the integral state settles.'''
            md.design(r"set point $x_{{des}} = {4}$", ns["xd"])
            md.exact(r"settles at $e_I = {-0.5}$", ns["res_long"].x[-1, 0])

    The test names the cells without a check and, for each check, the numbers no claim covers.
    A Markdown edit changes no output: nbval and ``make notebooks`` are not needed for it.

Code comments
    A code cell's comments state numbers too (``# poles -2, -3, -4``, ``# 0:0.1:5`` for the
    notes' MATLAB grid, ``# [[3, 3]]``), and a student reads them as the text. Every number of
    a ``#`` comment (:func:`notebook_claims.comment_positions`) needs a claim in a check
    registered with ``@comments("NN-<code cell id>")`` in the same module, run with the
    variables after that cell (or, for a cell the runner skips, after the one before it).

Claims
    As for the alts (the Notes of ``tests/test_alt_texts.py``, "Claims", say what each rule
    accepts): ``md.exact`` (rounds to the number at its last digit: a simulated or measured
    value), ``md.about`` (that, or within 5 %), ``md.design`` (equal to 1e-6: a pole, a gain, a
    matrix entry, a parameter; ``exact`` on a value equal to its number fails and says to use
    ``design``), ``md.close`` (rounds and within 1 %: "settles at 2", where ``exact`` would take
    2.4; ``exact`` on a value that close fails and says to use it), ``md.within``,
    ``md.just_under``, ``md.less``, ``md.greater``, ``md.below_about``, each with the number
    in braces in a phrase the cell says exactly once. A phrase may hold several numbers, checked in
    order against one value each: ``md.design("K = [{24}, {23}, {7}]", K)``. A literal brace
    of the TeX is doubled, as in ``str.format``: ``md.design(r"$x_{{des}} = {4}$", xd[0])``.
    ``md.holds(phrase, condition, shown)`` checks a statement without a number. A number that
    is not a result of the notebook's code is named with ``md.states(phrase, kind)`` and a
    kind of :data:`notebook_claims.STATED_KINDS` (the notes' own number, the course's
    structure, a suggestion to try, a convention the text sets); nothing is measured for it,
    but the phrase must still be in the cell, so that an edited sentence is looked at again.
    A "course" number that can be looked up is: "notebook {04}" names a notebook that exists,
    "section {5}" a numbered heading ("## 5. ...") of the cell's notebook, "({7.2})" an
    erratum box. A "notes" number must lie in a quote of the notes that is looked up (a quoted
    piece of a box's *Notes:* line, the notes' "..." in prose) or be an "In [NN]" citation, or
    be listed with its reason in ``NOT_LOOKED_UP`` of ``tests/test_notes_numbers.py``.
"""

from __future__ import annotations

import builtins
import importlib
import math
import pkgutil
from typing import NamedTuple

import markdown_checks
import nbformat
import pytest
from markdown_checks import CHECKS, COMMENT_CHECKS
from notebook_claims import (
    NOTEBOOKS,
    NUMBER,
    Comments,
    Markdown,
    Namespace,
    comment_positions,
    execute,
    required_positions,
)

for _module in pkgutil.iter_modules(markdown_checks.__path__):
    importlib.import_module(f"markdown_checks.{_module.name}")


#: Every cell of the numbered notebooks, by key ("04-04-12"): read once, at collection.
CELLS = {f"{prefix}-{cell.id}": cell for prefix, path in NOTEBOOKS.items()
         for cell in nbformat.read(path, as_version=4).cells}
#: The cells each kind of check covers: how to find the numbers that need a claim.
POSITIONS = {"markdown": required_positions, "code": comment_positions}
MD_KEYS = [key for key, cell in CELLS.items()
           if cell.cell_type == "markdown" and required_positions(cell.source)]
COMMENT_KEYS = [key for key, cell in CELLS.items()
                if cell.cell_type == "code" and comment_positions(cell.source)]


def _where(key: str) -> str:
    return f"tests/markdown_checks/nb{key[:2]}.py"


def _fail_unmatched(keys: list[str], checks: dict, what: str, decorator: str) -> None:
    """Fail naming each cell without a check and each check without its cell."""
    problems = [f"no check for {what} {key}: add @{decorator}({key!r}) to {_where(key)}"
                for key in sorted(set(keys) - set(checks))]
    problems += [f"the check {key!r} has no {what} with numbers (a key is 'NN-<cell id>', e.g. "
                 f"'04-' + the id; or the cell was renamed, removed or lost its numbers)"
                 for key in sorted(set(checks) - set(keys))]
    if problems:
        pytest.fail("\n".join(problems), pytrace=False)


def _fail_no_check(key: str, what: str, decorator: str) -> None:
    """Fail for a cell without a check, saying where to write it and what it must claim."""
    source = CELLS[key].source
    positions = POSITIONS[CELLS[key].cell_type](source)
    numbers = [NUMBER.match(source, i).group() for i in sorted(positions)]
    pytest.fail(f"{key}: no check for {what}. Add to {_where(key)} a function registered with "
                f"@{decorator}({key!r}) that claims each of its numbers {numbers} (the Notes "
                f"of tests/test_markdown_numbers.py, 'Writing a check')", pytrace=False)


def test_every_markdown_cell_with_numbers_has_a_check():
    _fail_unmatched(MD_KEYS, CHECKS, "the Markdown cell", "check")


class _Kind(NamedTuple):
    """How one kind of cell is checked: its registry, its claims, its text and variables in a
    run (a :class:`NotebookRun` attribute and method), and the words of a missing check."""

    checks: dict
    claims: type
    text: str
    variables: str
    what: str
    decorator: str


KINDS = {"markdown": _Kind(CHECKS, Markdown, "markdown", "namespace_under", "this Markdown cell",
                           "check"),
         "code": _Kind(COMMENT_CHECKS, Comments, "code", "namespace_at",
                       "this code cell's comments", "comments")}


def _run_check(key: str, notebook) -> None:
    """Run the check of cell ``key`` (a Markdown cell, or a code cell's comments) on the
    notebook's variables under or after that cell."""
    kind = KINDS[CELLS[key].cell_type]
    prefix, cell_id = key.split("-", 1)
    if key not in kind.checks:
        _fail_no_check(key, kind.what, kind.decorator)
    run = notebook(prefix)
    md = kind.claims(key, getattr(run, kind.text)[cell_id])
    kind.checks[key](md, getattr(run, kind.variables)(cell_id))
    md.verify()


@pytest.mark.parametrize("key", MD_KEYS)
def test_markdown_numbers_match_the_notebook(key, notebook):
    _run_check(key, notebook)


# --------------------------------------------------------------------------- code comments


def test_every_code_comment_with_numbers_has_a_check():
    _fail_unmatched(COMMENT_KEYS, COMMENT_CHECKS, "the comments of code cell", "comments")


@pytest.mark.parametrize("key", COMMENT_KEYS)
def test_comment_numbers_match_the_notebook(key, notebook):
    _run_check(key, notebook)


# --------------------------------------------------------------------------- the checker itself


def test_required_numbers_leave_code_links_notation_and_structure_out():
    text = ("# 03 · Set point\n*MEC 560, section 3*\n"
            "1. Poles -2 and -3 give $K = [6, 5]$ (`acker(A, B, [-2, -3])`), e^{-2t}; see "
            "[02](02-regulator.ipynb) and <img width=40>.\n$$x_1 = 4 (A-BK)^{-1}$$ and 2 %.\n"
            "> **Erratum 3.1 — see 3.2**\n## 2. Next\n[Previous: 02 · Regulator](02-r.ipynb)")
    found = [text[i:i + 2] for i in sorted(required_positions(text))]
    # the rate of e^{-2t} is a result (a pole); the -1 of (A-BK)^{-1} is notation
    assert found == ["-2", "-3", "6,", "5]", "-2", "02", "4 ", "2 ", "3."]
    # a power of ten is one number with its exponent, which a claim may write as Python does
    text = r"within $10^{-3}$, about $3\cdot10^{-4}$, then $2\cdot 10^{-9}$; $x_{1}^{2}$"
    assert [NUMBER.match(text, i).group() for i in sorted(required_positions(text))] == [
        "10^{-3}", r"3\cdot10^{-4}", r"2\cdot 10^{-9}"]
    md = Markdown("00-test", text)
    md.less("within ${1e-3}$,", 4e-4)
    md.about(r"about ${3e-4}$,", 3.1e-4)
    md.about(r"then ${2e-9}$;", 2e-8)
    assert md.failures == ["'then $2\\\\cdot 10^{-9}$;' states 2\\cdot 10^{-9}, the notebook "
                           "shows 2e-08 (rule: rounds to it or within 5%)"]
    # a range's upper end is a number; a minus after a name or a bracket is not a sign
    assert [NUMBER.findall(t) for t in ("2.7-2.8 s", "x[k-1]", "in 02-regulator", "(A-BK)-1")] \
        == [["2.7", "2.8"], [], ["02"], []]
    # a "<" of the text is not an HTML tag, even with a blockquote's ">" on the next line
    assert len(required_positions("> |z| < 1, not 2\n> so 3 <br/> and <b>4</b>")) == 4


def test_every_prose_number_needs_a_claim():
    md = Markdown("00-test", "Poles -2 and -3 give $K = [6, 5]$.")
    md.design("Poles {-2} and", -2.0)
    with pytest.raises(pytest.fail.Exception, match=r"numbers no claim checks: '-3'"):
        md.verify()
    md = Markdown("00-test", "Poles -2 and -3 give $K = [6, 5]$, $x_1$.")
    md.design("Poles {-2} and {-3}", [-2.0, -3.0])
    md.design("K = [{6}, {5}]", [6.0, 5.0])
    md.verify()                                    # the 1 of x_1 is not required


def test_a_phrase_with_several_numbers_checks_each_in_order():
    md = Markdown("00-test", "It gives $K = [24, 23, 7]$.")
    md.design("K = [{24}, {23}, {7}]", [24.0, 23.0, 7.5])
    assert md.failures == ["'K = [24, 23, 7]' states 7, the notebook shows 7.5 (number 3) "
                           "(rule: equal to it within 1e-06, relative)"]
    with pytest.raises(ValueError, match="3 numbers"):
        md.design("K = [{24}, {23}, {7}]", [24.0, 23.0])


def test_a_literal_brace_is_doubled():
    md = Markdown("00-test", r"$x_{des} = 4$ and $\begin{bmatrix} 0 & 1 \end{bmatrix}$")
    md.design(r"$x_{{des}} = {4}$", 4.0)
    md.design(r"\begin{{bmatrix}} {0} & {1} \end{{bmatrix}}", [0.0, 1.0])
    md.verify()
    with pytest.raises(ValueError, match="not a number"):
        md.exact(r"$x_{des} = {4}$", 4.0)
    with pytest.raises(ValueError, match="lone brace"):
        md.exact(r"$x_{{des} = {4}$", 4.0)


def test_a_phrase_that_splits_a_number_says_how_to_brace_it():
    md = Markdown("00-test", r"down to about $3\cdot10^{-4}$, like $e^{-2t}$.")
    md.about(r"about ${3}\cdot10^{{{-4}}}$", 3e-4)
    md.design(r"like $e^{{-{2}t}}$", -2.0)
    assert [f.split(": put")[0] for f in md.failures] == [
        r"'about $3\\cdot10^{-4}$': the Markdown says it, but its numbers are 3\cdot10^{-4}",
        r"'like $e^{-2t}$': the Markdown says it, but its numbers are -2"]
    md = Markdown("00-test", r"down to about $3\cdot10^{-4}$, like $e^{-2t}$.")
    md.about(r"about ${3e-4}$", 3e-4)
    md.design(r"like $e^{{{-2}t}}$", -2.0)
    md.verify()


def test_an_exact_claim_on_an_equal_value_asks_for_design():
    md = Markdown("00-test", "Poles -2 and -3 give K = [6, 5]; x1 settles at 2.")
    md.exact("K = [{6}, {5}]", [6.0, 5.0 + 1e-12])
    md.exact("settles at {2}.", 2.4)                   # rounds, but over 1 % off: exact stays
    assert md.failures == ["'K = [6, 5]': the notebook gives exactly 6, 5: claim it with design "
                           "(exact accepts anything that rounds to it)"]
    md = Markdown("00-test", "K = [6, 5]")
    md.exact("K = [{6}, {5}]", [6.0, 5.4])             # 5.4 rounds to 5: exact lets it pass
    assert md.failures == []
    md.design("K = [{6}, {5}]", [6.0, 5.4])
    assert md.failures == ["'K = [6, 5]' states 5, the notebook shows 5.4 (number 2) "
                           "(rule: equal to it within 1e-06, relative)"]


def test_an_exact_claim_on_a_close_value_asks_for_close():
    """A value within 1 % of a number whose rounding allows more (x1 "settles at 2" at 1.9997)
    takes close, which would fail at 2.4; where rounding is already tighter than 1 % ("41.7"),
    or the value is further off ("40 %" at 40.43), exact stays."""
    md = Markdown("00-test", "x1 settles at 2; the peak is 41.7 N m; a 40 % error.")
    md.exact("settles at {2};", 1.9997)
    assert md.failures == ["'settles at 2;': the notebook gives 1.9997, within 1% of 2: claim "
                           "it with close (exact accepts anything that rounds to it, 1.5 to "
                           "2.5)"]
    md.failures.clear()
    md.exact("peak is {41.7} N", 41.702)               # rounding: +-0.12 %, tighter than 1 %
    md.exact("a {40} % error", 40.43)                  # 1.1 % off: a rounded figure
    md.close("settles at {2};", 1.9997)
    md.verify()
    md = Markdown("00-test", "x1 settles at 2; it stays at 0.")
    md.close("settles at {2};", 2.4)                   # exact would take it
    md.close("stays at {0}.", 5e-4)                    # a plain 0: within ZERO, as for exact
    assert md.failures == ["'settles at 2;' states 2, the notebook shows 2.4 (rule: rounds to it "
                           "and within 1% of it)"]


def test_an_edited_sentence_fails_its_check():
    md = Markdown("00-test", "x1 settles at 2.5, half of x_des.")
    md.exact("settles at {2}, half", 2.0)
    assert md.failures == ["'settles at 2.5, half': the Markdown now says 2.5 where its check "
                           "says 2: correct the Markdown if its number is wrong, else the check",
                           "'settles at 2.5, half' states 2.5, the notebook shows 2 (rule: "
                           "rounds to it at its last digit)"]
    md = Markdown("00-test", "See section 4 of the notes.")
    md.states("section {3} of", "notes")
    assert md.failures == ["'section 4 of': the Markdown now says 4 where its check says 3: "
                           "correct the Markdown if its number is wrong, else the check"]
    md = Markdown("00-test", "See the notes.")
    md.states("section {3} of", "notes")
    assert "no longer says it" in md.failures[0]
    with pytest.raises(ValueError, match="kind must be one of"):
        md.states("section {4} of", "because")


def test_calls_records_a_cells_calls_without_changing_the_run(tmp_path):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import math\nfrom math import hypot\nroots = []"),
                nbformat.v4.new_code_cell("for c in (1, 4, 9):\n    roots.append(math.sqrt(c))\n"
                                          "far = hypot(3, 4)\nprint(far)")]
    path = tmp_path / "99-probe.ipynb"
    nbformat.write(nb, path)
    run = execute(path)
    second = nb.cells[1].id
    made = run.calls(second, math, ("sqrt",), watch=("c",))["sqrt"]
    assert [(call.args, call.result, call.watched) for call in made] == [
        ((1,), 1.0, {"c": 1}), ((4,), 2.0, {"c": 4}), ((9,), 3.0, {"c": 9})]
    (hyp,) = run.calls(second, None, ("hypot",))["hypot"]      # a name among the variables
    assert hyp.args == (3, 4) and hyp.result == 5.0
    (shown,) = run.calls(second, builtins, ("print",))["print"]   # a builtin, what it printed
    assert shown.args == (5.0,)
    assert run.namespaces[second]["roots"] == [1.0, 2.0, 3.0]  # the run's own values stay
    assert math.sqrt(4) == 2.0 and not hasattr(math.sqrt, "__wrapped__")
    with pytest.raises(AssertionError, match="never called"):
        run.calls(second, math, ("cos",))


def test_a_cells_variables_stay_as_they_were_when_it_ran(tmp_path):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import numpy as np\nxs = [1]\nx = np.zeros(2)\n"
                                          "pair = {'x': x}"),
                nbformat.v4.new_code_cell("xs.append(2)\nx[0] = 5.0\nlater = 1")]
    path = tmp_path / "99-probe.ipynb"
    nbformat.write(nb, path)
    run = execute(path)
    first, second = (cell.id for cell in nb.cells)
    assert run.namespaces[first]["xs"] == [1] and run.namespaces[second]["xs"] == [1, 2]
    assert run.namespaces[first]["x"].tolist() == [0.0, 0.0]
    assert run.namespaces[second]["x"].tolist() == [5.0, 0.0]
    with pytest.raises(KeyError, match=r"'later' is not among .* first set by code cell"):
        Namespace(run, first)["later"]
    # one copy per cell: a value and the container holding it are still one object
    assert run.namespaces[first]["pair"]["x"] is run.namespaces[first]["x"]
    assert run.namespaces[first]["np"] is run.namespaces[second]["np"]      # modules shared


def test_course_references_are_looked_up():
    md = Markdown("01-test", "As notebook 04 and section 5 show, and errata 1.1 and 7.2 "
                             "correct; see step 6.")
    md.states("As notebook {04} and section {5} show", "course")
    md.states("errata {1.1} and {7.2} correct", "course")
    md.states("see step {6}.", "course")                # not a reference that can be read
    assert md.failures == []
    md = Markdown("01-test", "As notebook 12 and section 9 show, and erratum 7.9.")
    md.states("As notebook {12} and section {9} show", "course")
    md.states("erratum {7.9}.", "course")
    assert [f.split(": ", 1)[1][:30] for f in md.failures] == [
        "there is no notebook 12 (there", "notebook 01 has no section 9 (",
        "no notebook has an erratum 7.9"]


def test_comment_numbers_are_the_comments_only():
    source = ('label = "#1 is not a comment"  # poles -2, -3\n%matplotlib inline\n'
              't = np.linspace(0, 5, 51)  # 0:0.1:5\n')
    assert [NUMBER.match(source, i).group() for i in sorted(comment_positions(source))] == [
        "-2", "-3", "0", "0.1", "5"]
    md = Comments("00-test", source)
    md.design("# poles {-2}, {-3}", [-2.0, -3.0])
    with pytest.raises(pytest.fail.Exception, match=r"comments of 00-test:\n  numbers no claim "
                                                    r"checks: '0'"):
        md.verify()

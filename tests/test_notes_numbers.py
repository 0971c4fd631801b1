"""Every number a Markdown check calls the lecture notes' own is looked up in the notes, or says
why it cannot be.

The checks of ``tests/markdown_checks/nbNN.py`` claim each number of the notebooks' prose. A
number that is no result of the notebook's code but the notes' own ("the notes' "... is not
0"", "In [21]") is claimed with ``md.states(phrase, "notes")``, which measures nothing. Most
of these numbers are looked up all the same, by two other tests that read the notes:

- a number inside a quote of the notes: a quoted piece ``"..."`` of an erratum box's
  ``*Notes:*`` line (:data:`test_errata_quotes.QUOTES`) or a prose quote ``the notes' "..."``
  (:data:`test_errata_quotes.PROSE_QUOTES`), each found in the notes word for word;
- the number of a citation of a notes cell, ``In [NN]``
  (:data:`test_lecture_examples.CITATIONS`, each a cell of the notes).

Notes
-----
This test reads the check modules' source (``ast``; no notebook is run), finds every
``states(phrase, "notes")`` call of a check registered with ``@check("NN-<cell id>")`` or
``@comments(...)``, locates the phrase in that cell (as the claims do: ``{x}`` is the number
x, ``{{`` a brace) and requires each braced number to lie inside one of those quotes (the
box's quoted piece is read as :func:`test_errata_quotes.parse_box` joins the box's lines) or to
be a citation's number. Every other "notes" number needs an entry in :data:`NOT_LOOKED_UP`,
``{(cell key, phrase): reason}``, saying why it cannot be a quote: the notes' numbered list
restated in the notebook's words, an erratum's title restating the notes' wrong claim, a
reference to a textbook's chapter. An entry that is looked up now, or whose claim is gone,
fails, and so does a "notes" phrase that is not a literal string (literal strings joined with
``+`` are read).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import nbformat
import pytest
from notebook_claims import NOTEBOOKS, phrase_pieces
from test_errata_quotes import _BOX, _FIELD, _PIECE, _PROSE_QUOTE, PROSE_QUOTES, QUOTES, tokens
from test_lecture_examples import CITATION, CITATIONS

MIN_TOKENS = 3              # a quote of fewer tokens is no evidence (see :func:`evidence`)
CHECKS_DIR = Path(__file__).resolve().parent / "markdown_checks"

#: The "notes" numbers no quote or citation holds, with why: ``{(key, phrase): reason}``.
NOT_LOOKED_UP = {
    **{("01-bf12dfd9", phrase): "the notes' list \"When do systems become uncontrollable?\" "
       "numbers its five causes; the cell discusses them by number in its own words (the "
       "list itself is quoted in Erratum 1.8's box)"
       for phrase in ("Only {1} makes the rank", "below). {4} adds nothing",
                      "{2} is a practical limit", "{3} is not a cause at all",
                      "{5} is about the motion left")},
    ("01-8b00fea8", "not |Re λ| < {1}."): "Erratum 1.1's title restates the notes' wrong test "
    "in a formula; the box's Notes line quotes it (\"absolute value of real parts less than 1\")",
    ("04-04-18", "The integrator row is C, not {1}."): "Erratum 4.1's title names the notes' 1 "
    "of the augmented matrix; the box's Notes line quotes that matrix",
    ("04-04-18", 'the "{1}" is the identity'): "the box names the 1 of the quoted matrix above "
    "it, a single character (a quote of one digit would be found anywhere in the notes)",
    ("04-04-18", 'the "{1}" has the wrong size'): "the same 1 of the quoted matrix, named again",
    ("04-04-23", 'The notes\' "{1}" in'): "the summary names the same 1 of Erratum 4.1's quoted "
    "matrix; a one-digit quote would be found anywhere in the notes",
    ("08-740d5d3a", "ch. {8})"): "the chapter of Spong, Hutchinson & Vidyasagar that the RBE502 "
    "notes follow, as the header cites it; not a number of the notes",
    ("08-94b01668", "Spong ch. {8};"): "the same chapter of Spong, against which the errata are "
    "checked",
    ("08-5c015203", "Spong ch. {8} there"): "the same chapter of Spong",
    ("08-797e8fb8", "e = {0}, e = {0}"): "Erratum 8.5's label renders the OCR's "
    "\\begin{cases} e = 0 \\\\ e = 0 \\end{cases} as a set; DECIPHERED's entry for 8.5 "
    "holds that OCR text verbatim and test_errata_quotes finds it in the notes",
    ("08-ae1aa0de", "3 as {4})"): "the notebook's reading of the OCR (a 3 transcribed as a 4), "
    "not a quote of it; the box's Notes line quotes the OCR",
}


# --------------------------------------------------------------------------- reading the checks

def _literal(node) -> str | None:
    """A string constant, or string constants joined with ``+``; None for anything else."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        left, right = _literal(node.left), _literal(node.right)
        return None if left is None or right is None else left + right
    return None


def notes_claims(directory: Path = CHECKS_DIR) -> list[tuple[str, str | None, str]]:
    """Every ``states(phrase, "notes")`` of the check modules: (cell key, phrase or None when
    it is not a literal, "file:line")."""
    found = []
    for path in sorted(directory.glob("nb*.py")):
        for func in ast.parse(path.read_text(encoding="utf-8")).body:
            if not isinstance(func, ast.FunctionDef):
                continue
            keys = [d.args[0].value for d in func.decorator_list
                    if isinstance(d, ast.Call) and getattr(d.func, "id", "") in ("check",
                                                                                 "comments")]
            for node in ast.walk(func):
                if (keys and isinstance(node, ast.Call)
                        and getattr(node.func, "attr", "") == "states" and len(node.args) == 2
                        and _literal(node.args[1]) == "notes"):
                    found.append((keys[0], _literal(node.args[0]),
                                  f"{path.name}:{node.lineno}"))
    return found


def plain(phrase: str) -> tuple[str, list[tuple[int, str]]]:
    """The phrase as its cell says it, and its braced numbers: (where each starts in that
    text, the number), cut as the claims cut it (:func:`notebook_claims.phrase_pieces`)."""
    texts, numbers = phrase_pieces(phrase)
    said, starts = texts[0], []
    for number, text in zip(numbers, texts[1:], strict=True):
        starts.append((len(said), number))
        said += number + text
    return said, starts


def cell_source(key: str) -> str | None:
    nb = nbformat.read(NOTEBOOKS[key[:2]], as_version=4)
    return next((c.source for c in nb.cells if c.id == key[3:]), None)


def notes_line_quote(source: str, offset: int) -> str | None:
    """The quoted piece ``"..."`` of an erratum box's ``*Notes:*`` line that holds the character
    of ``source`` at ``offset``, or None. The line and the box lines after it are joined as
    :func:`test_errata_quotes.parse_box` joins them (the ``> `` dropped, each line stripped,
    one space between), up to the next field or blank line."""
    if not _BOX.match(source):
        return None
    joined, where, pos, inside = [], None, 0, False
    for line in source.splitlines(keepends=True):
        body = re.sub(r"^>[ \t]?", "", line.rstrip("\n"))
        lead = len(line.rstrip("\n")) - len(body)
        field = _FIELD.match(body)
        if field and inside or (inside and not body.strip()):
            break
        if field and field["name"] == "Notes":
            inside, text = True, field["rest"]
            lead += field.start("rest")
        elif inside:
            text = body.strip()
            lead += len(body) - len(body.lstrip())
        if inside:
            if pos <= offset < pos + len(line):
                where = sum(len(j) + 1 for j in joined) + offset - pos - lead
            joined.append(text)
        pos += len(line)
    if where is None:
        return None
    for m in _PIECE.finditer(" ".join(joined).strip()):
        if m["text"] is not None and m.start("text") <= where < m.end("text"):
            return m["text"]
    return None


def prose_quote(source: str, offset: int) -> str | None:
    """The prose quote ``the notes' "..."`` (the errata test's own pattern) that holds the
    character of ``source`` at ``offset``, or None."""
    return next((m[1] for m in _PROSE_QUOTE.finditer(source)
                 if m.start(1) <= offset < m.end(1)), None)


def evidence(text: str | None) -> bool:
    """A quote that shows something: three tokens or more. A quote of one or two ("1", "0,")
    would be found almost anywhere in the notes."""
    return text is not None and len(tokens(text)[0]) >= MIN_TOKENS


def problems_of(claims, not_looked_up) -> list[str]:
    on_notes_lines = {(q.box.notebook[:2], q.text) for q in QUOTES if q.kind == "text"}
    in_prose = {(notebook[:2], cell_id, text) for notebook, cell_id, text in PROSE_QUOTES}
    cited = {(notebook[:2], cell_id) for notebook, cell_id, _, _ in CITATIONS}
    problems, used = [], set()
    for key, phrase, where in claims:
        if phrase is None:
            problems.append(f"{where}: a \"notes\" claim of {key} whose phrase is not a literal "
                            "string: write it literally, so that this test can find it")
            continue
        source = cell_source(key)
        said, starts = plain(phrase)
        at = source.find(said) if source is not None else -1
        if at < 0:
            problems.append(f"{where}: {phrase!r} is not in cell {key} "
                            "(tests/test_markdown_numbers.py says more)")
            continue
        loose = []
        for start, number in starts:
            offset = at + start
            citation = CITATION.match(source, max(offset - 4, 0))
            if citation and citation.start(1) == offset and (key[:2], key[3:]) in cited:
                continue
            boxed, prose = notes_line_quote(source, offset), prose_quote(source, offset)
            if ((key[:2], boxed) in on_notes_lines and evidence(boxed)
                    or ((key[:2], key[3:], prose) in in_prose or (key[:2], prose)
                        in on_notes_lines) and evidence(prose)):
                continue
            loose.append(number)
        if (key, phrase) in not_looked_up:
            used.add((key, phrase))
            if not loose:
                problems.append(f"{where}: {phrase!r} of {key} is looked up in the notes now "
                                "(a quote or citation holds each number): remove it from "
                                "NOT_LOOKED_UP")
        elif loose:
            problems.append(
                f"{where}: {phrase!r} of {key} claims {', '.join(loose)} as the notes' own, but "
                "no quote of the notes holds it, and it is no \"In [NN]\" citation. Quote the "
                "notes' words around it, word for word and at least "
                f"{MIN_TOKENS} tokens: a quoted piece \"...\" of an erratum box's *Notes:* "
                "line, or the notes' \"...\" in prose (tests/test_errata_quotes.py looks both "
                "up). Or add it to NOT_LOOKED_UP in tests/test_notes_numbers.py with why it "
                "cannot be looked up")
    problems += [f"NOT_LOOKED_UP has {key} {phrase!r}, but no check states it as the notes' "
                 "any more: remove the entry" for key, phrase in not_looked_up
                 if (key, phrase) not in used]
    return problems


CLAIMS = notes_claims()


def test_every_notes_number_is_looked_up_or_says_why_not():
    """Each number a check states as the notes' own lies in a quote of the notes or a citation
    that another test looks up, or is in NOT_LOOKED_UP with its reason."""
    assert len(CLAIMS) > 30, f"only {len(CLAIMS)} 'notes' claims found: is the reader broken?"
    assert all(reason.strip() for reason in NOT_LOOKED_UP.values())
    problems = problems_of(CLAIMS, NOT_LOOKED_UP)
    if problems:
        pytest.fail("\n".join(problems), pytrace=False)


# --------------------------------------------------------------------------- self-tests

def test_self_plain():
    assert plain(r"x_{{des}} = {4} and {-2}") == ("x_{des} = 4 and -2", [(10, "4"), (16, "-2")])


def test_self_quotes_are_found_where_the_errata_test_reads_them():
    source = ('> **Erratum 9.9 — x.**\n>\n> *Notes:* "the states converge\n> to 0, for" and '
              '"1"\n> *Correct:* "not 2" and the notes\' "error is 3".')
    assert notes_line_quote(source, source.index("0, for")) == "the states converge to 0, for"
    assert notes_line_quote(source, source.index("and")) is None
    assert notes_line_quote(source, source.index("not 2")) is None      # not the Notes line
    assert prose_quote(source, source.index("3")) == "error is 3"
    assert prose_quote(source, source.index("not 2")) is None
    assert [evidence(t) for t in ("1", "0,", "is not 0", None)] == [False, False, True, False]


def test_self_reads_literal_and_joined_phrases(tmp_path):
    (tmp_path / "nb99.py").write_text(
        '@check("99-abc")\n'
        'def _c(md, ns):\n'
        '    md.states("is {1}", "notes")\n'
        '    md.states("a " + "{2}", "notes")\n'
        '    md.states(f"{x}", "notes")\n'
        '    md.states("{3}", "course")\n', encoding="utf-8")
    assert notes_claims(tmp_path) == [("99-abc", "is {1}", "nb99.py:3"),
                                      ("99-abc", "a {2}", "nb99.py:4"),
                                      ("99-abc", None, "nb99.py:5")]


@pytest.mark.parametrize("claim, table, says", [
    (("01-bf12dfd9", "Only {1} makes the rank", "nb01.py:1"), {},
     "claims 1 as the notes' own, but no quote"),
    (("01-bf12dfd9", "Only {1} makes the rank", "nb01.py:1"),
     {("01-bf12dfd9", "Only {1} makes the rank"): "r", ("01-bf12dfd9", "gone {2}"): "r"},
     "NOT_LOOKED_UP has 01-bf12dfd9 'gone {2}', but no check"),
    (("03-03-18", 'the steady state error is not {0}"', "nb03.py:1"),
     {("03-03-18", 'the steady state error is not {0}"'): "r"}, "is looked up in the notes now"),
    (("03-03-18", None, "nb03.py:1"), {}, "is not a literal string"),
    (("03-03-18", "no such {7} words", "nb03.py:1"), {}, "is not in cell 03-03-18"),
])
def test_self_problems(claim, table, says):
    assert any(says in p for p in problems_of([claim], table)), problems_of([claim], table)


def test_self_a_quote_and_a_citation_pass():
    assert problems_of([("03-03-18", 'the steady state error is not {0}"', "nb03.py:1"),
                        ("05-cell-07", "(In [{18}], In [{19}])", "nb05.py:1")], {}) == []

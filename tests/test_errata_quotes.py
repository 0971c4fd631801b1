r"""The words of the lecture notes that the erratum boxes quote, checked against the notes.

Every erratum box of a notebook (a Markdown cell that starts ``> **Erratum N.M — title.**``)
says on its ``*Notes:*`` line what the lecture notes state, mostly by quoting them. Nothing
else checks those quotes: a number retyped wrong, a word changed while editing, or an OCR
glitch of the notes "repaired" inside the quotation marks would make a box argue against a
sentence the notes never wrote. Here every quoted piece is looked up in the notes' text; one
that is not there fails with its notebook, its erratum, the quote and the nearest passage of
the notes, and what differs between the two.

Notes
-----
Where the notes are
    The folder named by the environment variable ``CTRLNB_NOTES``, else ``<repo>/../shared/seeds``
    when it exists; every ``*.txt`` file in it is one set of notes (``000_*.txt``, MEC 560;
    ``001_*.txt``, the OCR of the RBE502 slides). Without either folder the checks against the
    notes skip ("the lecture notes are not next to this checkout: set CTRLNB_NOTES to their
    folder"), or fail with ``CTRLNB_REQUIRE_NOTES=1``; a ``CTRLNB_NOTES`` that names no such
    folder, or a folder without ``*.txt`` files, fails. The structure test and the self-tests
    need no notes.

What is a quote
    In every box of ``notebooks/[0-9][0-9]-*.ipynb``, the ``*Notes:*`` paragraph: the line that
    starts with ``*Notes:*`` (or ``*Notes (label):*``) and the box lines after it, up to the
    next field (``*Correct:*``) or the box's next blank line. After its label, each piece in
    straight double quotes (``"..."``: prose and TeX) and each code span in backticks (MATLAB
    copied from the notes' code cells) is a quote; every other word of the line (bare math such
    as ``$\frac{d}{dt}[e_I;\ x] = \dots$``, locations such as "(Recap)", the notebook's
    comments) is the notebook's own and is not looked up. The label's parenthesis describes
    the source ("as OCR'd", "as far as it can be deciphered") and is not a quote either. A
    quote may be found in any of the notes' files.

How a prose quote is compared (:func:`tokens`, the same function for the quote and the notes)
    Both are cut into tokens and the quote's tokens must occur, in order and contiguous, in
    the tokens of one notes file. Only these rules make two texts equal, each for a difference
    that changes nothing a reader sees:

    1. *Whitespace only separates tokens.* Outside math a token is a word or a number
       (``\w+``) or one other character, so "Set-point" is ``Set - point`` and a line break,
       a list's indent or a double space does not matter; "1.07" stays ``1 . 07``.
    2. *Math is read as TeX reads it.* ``$``, ``$$``, ``\(``, ``\)``, ``\[`` and ``\]`` switch
       math on or off and are not tokens (the notes write ``\( A \)``, the notebooks ``$A$``).
       Inside math TeX ignores spaces, so every letter is its own token (``Bu`` and ``B u``
       are ``B u``; a control word such as ``\lambda`` is one token), while a run of digits is
       one number (``10`` is never ``1 0``). A math span ends at the end of its line (so an
       odd ``$`` of the OCR cannot turn the rest of the file into math).
    3. *Math markup with no content is dropped*: the spacing commands ``\,`` ``\:`` ``\;``
       ``\!`` ``\ `` ``~`` ``\quad`` ``\qquad``, the column separator ``&``, ``\left`` and
       ``\right``, and an array's frame ``\begin{array}{ccc}`` / ``\end{array}``;
       ``\begin{bmatrix}`` and ``\end{bmatrix}`` are the brackets they draw, ``[`` and ``]``.
       So the notes' ``\left[ \begin{array}{cc} 0 & 1 \\ 0 & 0 \end{array} \right]`` equals a
       box's ``\begin{bmatrix}0&1\\0&0\end{bmatrix}`` and ``[B \;\; AB]`` equals
       ``\left[ \begin{array}{cc} B & AB \end{array} \right]``; the rows' ``\\`` are kept.
    4. *Braces around a single token are dropped* (``x_{f}`` is ``x_f``, ``\dot{x}`` is
       ``\dot x``, ``\int_{0}^{t}`` is ``\int_0^t``): TeX sets them alike. Braces around
       more (``A^{n-1}``) stay.
    5. *Typographic quotes are plain*: ``’`` and ``‘`` are ``'``, ``“`` and ``”`` are ``"``
       (the notes write "Ackermann’s", a box "Ackermann's").
    6. *An editor's "[sic]" is not part of the quote* (dropped on both sides; the notes have
       none).
    7. *An ellipsis is a gap*: ``...`` or ``…`` outside math splits a quote into parts, which
       must occur in the same notes file in order, each starting at most :data:`MAX_GAP`
       tokens (80: about two list items of the notes) after the end of the one before; a leading
       or trailing ellipsis only marks a quote that starts or ends mid-sentence. (``\dots``
       in math is TeX, not a gap.)

    Nothing else is normalized: every word, number, sign, letter, punctuation mark and TeX
    command must be the notes' own, case included. ``\sin`` (upright) is not ``sin`` (three
    italic letters), ``r(t)`` is not ``\overline{r(t)}``, and a colon the notes do not have
    fails. A code quote is compared as code: runs of whitespace are one space on both sides
    (the notes' and the box's), nothing else.

Deciphered OCR
    Some boxes of notebook 08 quote the OCR of the RBE502 slides *as deciphered*: the OCR
    itself is garbled (``s^5 + k_{pi}s^5`` for what the frequency-domain line shows is
    ``s^3 + k_{Di}s^2``), and the box says so in its label ("the OCR, as far as it can be
    deciphered", "as deciphered"). Those quotes, and only those, are listed in
    :data:`DECIPHERED`, keyed by erratum number and the quote's exact text, each with the
    notes' text it deciphers (verbatim, up to whitespace) and why it reads as it does. For
    them the test checks instead that the box's label says it deciphers, that the listed OCR
    text is in the notes, and that the quote does not already match the notes (an entry that
    is no longer needed fails, and so does a quote edited away from its entry: it is then
    compared as any other). The boxes whose ``*Notes:*`` line has no quoted piece at all are
    listed, with the reason, in :data:`NO_QUOTE` (none today: every box quotes the notes).

Quotes in the prose
    A quote of the notes outside a box, "the notes' "..."" or "the notes' discrete test
    ("...")", is compared in the same way (:data:`_PROSE_QUOTE`); other quotation marks (a
    term, an answer) are the notebook's own. (This found four quotes that were not the notes'
    words: "actuator with smaller bandwidth" for "Actuator ...", a paraphrase of the discrete
    test, and two more in notebook 01.)
"""

from __future__ import annotations

import difflib
import functools
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Every numbered notebook, the index (00) included: it has no erratum boxes today.
NOTEBOOK_PATHS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
#: At most this many tokens of the notes may be left out at one "..." of a quote: a little
#: more than the longest gap the boxes use (Erratum 1.8 leaves out two list items, 64 tokens).
MAX_GAP = 80
SKIP_REASON = ("the lecture notes are not next to this checkout (../shared/seeds): set "
               "CTRLNB_NOTES to their folder, e.g. CTRLNB_NOTES=/path/to/seeds make test")

# --------------------------------------------------------------------------- the boxes


@dataclass(frozen=True)
class Box:
    """One erratum box: its notebook's file name, number ("1.2"), cell source, the label of its
    ``*Notes (label):*`` line ("" without one) and the rest of that paragraph."""

    notebook: str
    number: str
    source: str
    label: str
    notes: str | None           # None: the box has no *Notes:* line


@dataclass(frozen=True)
class Quote:
    """One quoted piece of a box's ``*Notes:*`` line: ``kind`` is "text" or "code"."""

    box: Box
    index: int                  # 1, 2, ... in the order of the line
    count: int                  # how many pieces the line has
    kind: str
    text: str

    @property
    def id(self) -> str:
        return f"{self.box.notebook[:2]}-{self.box.number}-{self.index}"

    @property
    def where(self) -> str:
        return (f"{self.box.notebook}, Erratum {self.box.number}, quote {self.index} of "
                f"{self.count}")


_BOX = re.compile(r"\A> \*\*Erratum (\d+(?:\.\d+)+)\b")
# a field of a box: "*Notes:*", "*Notes (as OCR'd):*", "*Correct:*"
_FIELD = re.compile(r"^\*(?P<name>[A-Z][a-z]+)(?: \((?P<label>.*?)\))?:\*[ \t]*(?P<rest>.*)$")
_PIECE = re.compile(r"`(?P<code>[^`\n]+)`|\"(?P<text>[^\"\n]+)\"")


def parse_box(notebook: str, source: str) -> Box | None:
    """The erratum box a Markdown cell is, or None if it is not one."""
    head = _BOX.match(source)
    if not head:
        return None
    label, notes, paragraph = "", None, None
    for line in source.splitlines():
        line = re.sub(r"^>[ \t]?", "", line)
        field = _FIELD.match(line)
        if field:
            if paragraph is not None:
                break                               # the next field ends the Notes line
            if field["name"] == "Notes":
                label, paragraph = field["label"] or "", [field["rest"]]
        elif paragraph is not None:
            if not line.strip():
                break                               # so does a blank line of the box
            paragraph.append(line.strip())
    if paragraph is not None:
        notes = " ".join(paragraph).strip()
    return Box(notebook, head[1], source, label, notes)


def quotes_of(box: Box) -> list[Quote]:
    """The quoted pieces of a box's ``*Notes:*`` line, in order."""
    found = [(m["code"], "code") if m["code"] else (m["text"], "text")
             for m in _PIECE.finditer(box.notes or "")]
    return [Quote(box, i, len(found), kind, text) for i, (text, kind) in enumerate(found, 1)]


@functools.cache
def markdown_cells(path: Path) -> tuple[tuple[str, str], ...]:
    """The Markdown cells of a notebook, (id, source), in order: read once per module run."""
    return tuple((cell.id, cell.source) for cell in nbformat.read(path, as_version=4).cells
                 if cell.cell_type == "markdown")


def all_boxes(paths=None) -> list[Box]:
    """Every erratum box of the notebooks, notebook by notebook, in cell order."""
    return [box for path in (NOTEBOOK_PATHS if paths is None else paths)
            for _, source in markdown_cells(path) if (box := parse_box(path.name, source))]


BOXES = all_boxes()
QUOTES = [q for box in BOXES for q in quotes_of(box)]

#: The boxes whose ``*Notes:*`` line quotes nothing, with the reason; the structure test
#: asserts that these, and only these, have no quoted piece.
NO_QUOTE: dict[str, str] = {}


@dataclass(frozen=True)
class Deciphered:
    """A quote that renders garbled OCR: ``ocr`` is the notes' text it deciphers (verbatim up
    to whitespace), ``reason`` what the deciphering changes and why."""

    ocr: str
    reason: str


#: The quotes that decipher the OCR, by (erratum number, the quote's exact text).
DECIPHERED = {
    ("8.2", r"$e_i^{(4)} + k_{pi}\ddot e_i + k_{pi}\dot e_i + k_{Ii}\dots$"): Deciphered(
        r"e_{i}^{(4)} + k_{p_{i}} \ddot{e}_{i}^{2} + k_{p_{i}} \dot{e}_{i}^{2} + k_{Ii} "
        r"\dot{e}_{i}^{2}",
        "the OCR puts a square on every derivative and writes the subscript as p_{i}; the box "
        "reads the handwriting as e_i^{(4)} + k_{pi} e_i'' + k_{pi} e_i' + k_{Ii} ... and "
        "keeps the OCR's fourth derivative and its two k_{p}"),
    ("8.3", r"$\dot z =$ ... $= \begin{bmatrix} 0 & 1 & 0 \\ 0 & 0 & 1 \\ k_{Ii} & -k_{Pi} & "
            r"-k_{Pi}\end{bmatrix} z$"): Deciphered(
        r"\dot{z} = \begin{bmatrix} A \hat{z} \\ \vdots \\ e_i \end{bmatrix}$   $= "
        r"\begin{bmatrix} 0 & 1 & 0 \\ 0 & 0 & 1 \\ k_{LL} & -k_{Pl} & -k_{Pl} \end{bmatrix} "
        r"\vec{z}",
        "the OCR reads k_{LL} for k_{Ii} and k_{Pl} for k_{Pi} (the same line's last equation "
        "writes k_{Pl} and k_{Ll} for these gains) and \\vec{z} for the state z of the line "
        "above (\\hat{z} = [e_i; e_i'; e_i'']); the box leaves out, at '...', the OCR's garbled "
        "middle term [A \\hat{z}; \\vdots; e_i]. The entry the erratum is about, k_{LL} with no "
        "minus sign, is the OCR's as printed"),
    ("8.5", r"$\dot V = -r^T K_v r \le 0$ and $\dot V = 0$ iff $r = 0 \Rightarrow "
            r"e = 0,\ \dot e = 0$."): Deciphered(
        r"= -r^{T} k_{f} r \leq 0. \quad \text{and} \quad \dot{V} = 0 \quad \text{iff} \quad "
        r"r = 0 \quad \Rightarrow \begin{cases} e = 0 \\ e = 0 \end{cases}",
        "the line ends the chain V' = ... of the lines above it (203-207); the OCR reads k_f "
        "for K_v (as the box's label says) and a brace of 'e = 0' twice for the two "
        "conditions, the second of which the box reads as e' = 0"),
    ("8.6", r"$\lim_{s\to 0} E_i(s) = \lim_{s\to 0} \frac{R(s)}{s^3 + k_{Di}s^2 + k_{Pi}s "
            r"+ k_{Ii}}$"): Deciphered(
        r"\lim_{s\to 0} E_i(s) = \lim_{s\to 0} \frac{R(s)}{s^5 + k_{pi}s^5 + k_{pi}s + "
        r"k_{\bar{i}}}",
        "the OCR reads s^5, s^5, k_{pi}, k_{pi}, k_{\\bar{i}}; the box restores the "
        "denominator of the notes' frequency-domain line, s^3 + K_D s^2 + K_P s + K_I"),
    ("8.7", r"$\dot V = -r^T K_v r \le 0$"): Deciphered(
        r"= -r^{T} k_{f} r \leq 0.",
        "as in Erratum 8.5: the line ends the chain V' = ... of the lines above it (203-207), "
        "and the OCR reads k_f for K_v (as the box's label says)"),
    ("8.7", r"Suppose $\int_{t=0}^{T} -r^T(t)\Phi(t)\,dt \ge -\beta$ for all $T > 0$ and "
            r"for some $\beta \ge 0$, then as $t \to \infty$, $r(t) \to 0$"): Deciphered(
        r"then as  $t\to\infty$ ,  $\overline{r(t)}\to 0$",
        "the OCR draws a bar over r(t) (a stroke of the handwriting, as the box's label says): "
        "the lemma's conclusion, which the erratum discusses, is r(t) -> 0"),
}

# --------------------------------------------------------------------------- the normalization

_TEXT = re.compile(r"(?P<math>\$\$?|\\\(|\\\[)|(?P<tok>\.\.\.|…|\w+|\S)|\s+")
_MATH = re.compile(
    r"(?P<end>\$\$?|\\\)|\\\])"
    r"|(?P<drop>\\begin\{array\}\{[^{}]*\}|\\end\{array\}"
    r"|\\(?:left|right|quad|qquad)(?![A-Za-z])|\\[,:;! ]|[~&])"
    r"|(?P<open>\\begin\{bmatrix\})|(?P<close>\\end\{bmatrix\})"
    r"|(?P<tok>\\[A-Za-z]+|\\.|\d+|\S)|\s+")
_PLAIN = {"’": "'", "‘": "'", "“": '"', "”": '"', "…": "..."}
GAP = "..."


def tokens(text: str) -> tuple[list[str], list[tuple[int, int]]]:
    """The tokens of ``text`` after the rules of the module's Notes, and each one's
    ``(start, end)`` in ``text``."""
    out: list[str] = []
    spans: list[tuple[int, int]] = []
    offset = 0
    for line in text.splitlines(keepends=True):
        math, pos = False, 0
        while pos < len(line):
            m = (_MATH if math else _TEXT).match(line, pos)
            pos = m.end()
            kind = m.lastgroup
            if kind in ("math", "end"):
                math = not math
            elif kind in ("tok", "open", "close"):
                if kind != "tok":                               # rule 3: bmatrix
                    tok = "[" if kind == "open" else "]"
                else:                                           # rules 5 and 7, not in math
                    tok = m["tok"] if math else _PLAIN.get(m["tok"], m["tok"])
                out.append(tok)
                spans.append((offset + m.start(), offset + m.end()))
        offset += len(line)
    return _unbrace(_drop_sic(out, spans))


def _drop_sic(toks, spans):
    keep = [True] * len(toks)
    for i in range(len(toks) - 2):
        if toks[i:i + 3] == ["[", "sic", "]"]:
            keep[i:i + 3] = [False] * 3
    return [t for t, k in zip(toks, keep, strict=True) if k], \
        [s for s, k in zip(spans, keep, strict=True) if k]


def _unbrace(toks_spans):
    """Drop a pair of braces that holds exactly one token (rule 4), innermost first."""
    toks, spans = toks_spans
    out: list[str] = []
    out_spans: list[tuple[int, int]] = []
    opened: list[int] = []                  # where each open "{" is in ``out``
    for tok, span in zip(toks, spans, strict=True):
        if tok == "{":
            opened.append(len(out))
        elif tok == "}" and opened:
            start = opened.pop()
            if len(out) - start == 2:       # "{", one token
                del out[start], out_spans[start]
                continue
        out.append(tok)
        out_spans.append(span)
    return out, out_spans


def quote_parts(text: str) -> list[list[str]]:
    """A prose quote's tokens, cut at its ellipses (rule 7); empty parts left out."""
    parts: list[list[str]] = [[]]
    for tok in tokens(text)[0]:
        if tok == GAP:
            parts.append([])
        else:
            parts[-1].append(tok)
    return [p for p in parts if p]


def plain_code(text: str) -> str:
    """Code with every run of whitespace one space."""
    return " ".join(text.split())


# --------------------------------------------------------------------------- the notes


@dataclass
class NotesFile:
    """One file of the lecture notes, with its tokens."""

    name: str
    text: str

    def __post_init__(self):
        self.tokens, self.spans = tokens(self.text)
        self.code = plain_code(self.text)

    def line_of(self, offset: int) -> int:
        return self.text.count("\n", 0, offset) + 1

    def passage(self, start: int, end: int) -> tuple[str, str]:
        """Lines "a-b" and the source text of tokens ``start:end``, whitespace collapsed."""
        a, b = self.spans[start][0], self.spans[end - 1][1]
        first, last = self.line_of(a), self.line_of(b)
        lines = f"line {first}" if first == last else f"lines {first}-{last}"
        return lines, " ".join(self.text[a:b].split())


def notes_folder() -> Path | None:
    """``$CTRLNB_NOTES``, else ``<repo>/../shared/seeds`` if it exists, else None."""
    if os.environ.get("CTRLNB_NOTES"):
        return Path(os.environ["CTRLNB_NOTES"])
    default = ROOT.parent / "shared" / "seeds"
    return default if default.is_dir() else None


def load_notes() -> list[NotesFile]:
    """The lecture notes' files, or a skip (none here) or a failure (a wrong CTRLNB_NOTES)."""
    folder = notes_folder()
    if folder is None:
        if os.environ.get("CTRLNB_REQUIRE_NOTES") == "1":
            pytest.fail("CTRLNB_REQUIRE_NOTES=1, but " + SKIP_REASON, pytrace=False)
        pytest.skip(SKIP_REASON)
    if not folder.exists():
        pytest.fail(f"CTRLNB_NOTES={str(folder)!r}: no such folder", pytrace=False)
    if folder.is_file():
        pytest.fail(f"CTRLNB_NOTES={str(folder)!r} is a file: give the folder that holds the "
                    f"notes' *.txt files, CTRLNB_NOTES={str(folder.parent)!r}")
    files = sorted(folder.glob("*.txt")) if folder.is_dir() else []
    if not files:
        pytest.fail(f"CTRLNB_NOTES={os.environ.get('CTRLNB_NOTES')!r}: no lecture notes "
                    f"(*.txt files) in {folder}")
    return [NotesFile(f.name, f.read_text(encoding="utf-8")) for f in files]


@pytest.fixture(scope="module")
def notes() -> list[NotesFile]:
    return load_notes()


# --------------------------------------------------------------------------- the search


def _starts(part: list[str], toks: list[str], lo: int, hi: int):
    first, n = part[0], len(part)
    for s in range(lo, min(hi, len(toks) - n) + 1):
        if toks[s] == first and toks[s:s + n] == part:
            yield s


def _match_from(parts: list[list[str]], toks: list[str], lo: int, hi: int) -> int | None:
    """End of the first placement of ``parts`` whose first part starts in ``lo..hi`` and each
    next part at most MAX_GAP tokens after the one before, or None."""
    for s in _starts(parts[0], toks, lo, hi):
        end = s + len(parts[0])
        if len(parts) == 1:
            return end
        rest = _match_from(parts[1:], toks, end, end + MAX_GAP)
        if rest is not None:
            return rest
    return None


def find_parts(parts: list[list[str]], notes: list[NotesFile]):
    """Where a quote's parts are in the notes: the file and the token range, or None."""
    for f in notes:
        for s in _starts(parts[0], f.tokens, 0, len(f.tokens)):
            end = s + len(parts[0])
            last = end if len(parts) == 1 else _match_from(parts[1:], f.tokens, end,
                                                           end + MAX_GAP)
            if last is not None:
                return f, s, last
    return None


def find_text(text: str, notes: list[NotesFile]) -> tuple[NotesFile, int, int] | None:
    """Where a prose quote is in the notes: the file and its token range, or None."""
    return find_parts(quote_parts(text), notes)


def _nearest(part: list[str], notes: list[NotesFile]):
    """The passage of the notes most like ``part``: (ratio, file, start, end, opcodes)."""
    sm = difflib.SequenceMatcher(None, autojunk=False)
    sm.set_seq2(part)
    width = len(part) + len(part) // 4 + 2
    best = (-1.0, None, 0, 0)
    for f in notes:
        for s in range(max(1, len(f.tokens) - len(part) + 1)):
            sm.set_seq1(f.tokens[s:s + width])
            if sm.real_quick_ratio() > best[0] and sm.quick_ratio() > best[0]:
                ratio = sm.ratio()
                if ratio > best[0]:
                    best = (ratio, f, s, s + width)
    ratio, f, s, e = best
    sm.set_seq1(f.tokens[s:e])
    blocks = [b for b in sm.get_matching_blocks() if b.size]
    if blocks:                                  # trim the window to what matches
        s, e = s + blocks[0].a, s + blocks[-1].a + blocks[-1].size
        s = max(0, s - blocks[0].b)             # and widen it by what the quote has before
        e = min(len(f.tokens), e + len(part) - blocks[-1].b - blocks[-1].size)
    sm.set_seq1(f.tokens[s:e])
    return sm.ratio(), f, s, e, sm.get_opcodes()


def _differences(part: list[str], window: list[str], opcodes) -> list[str]:
    said = []
    for op, a1, a2, b1, b2 in opcodes:
        notes_has, quote_has = " ".join(window[a1:a2]), " ".join(part[b1:b2])
        if op == "replace":
            said.append(f"the quote has '{quote_has}' where the notes have '{notes_has}'")
        elif op == "delete":
            said.append(f"the notes have '{notes_has}' that the quote leaves out")
        elif op == "insert":
            said.append(f"the quote adds '{quote_has}'")
    return said


def text_problem(text: str, notes: list[NotesFile]) -> str | None:
    """Why a prose quote is not in the notes (the nearest passage and what differs), or None."""
    if find_text(text, notes):
        return None
    parts = quote_parts(text)
    missing = [p for p in parts if not find_parts([p], notes)]
    if not missing:
        return (f"each of its {len(parts)} parts (cut at '...') is in the notes, but not in "
                f"this order in one file, each within {MAX_GAP} tokens of the one before")
    part = missing[0]
    ratio, f, s, e, opcodes = _nearest(part, notes)
    lines, source = f.passage(s, e)
    head = "" if len(parts) == 1 else f"its part {' '.join(part)!r} is not in the notes; "
    said = "\n    ".join(_differences(part, f.tokens[s:e], opcodes))
    return (f"{head}the nearest passage is {f.name}, {lines} ({ratio:.0%} alike):\n"
            f"    {source}\n  what differs (token by token, after the normalization in "
            f"this module's Notes):\n    {said}")


def code_problem(text: str, notes: list[NotesFile]) -> str | None:
    """Why a code quote is not in the notes (the nearest line of code), or None."""
    code = plain_code(text)
    if any(code in f.code for f in notes):
        return None
    ratio, where, line = max(
        (difflib.SequenceMatcher(None, code, plain_code(line), autojunk=False).ratio(),
         f"{f.name}, line {n}", line.strip())
        for f in notes for n, line in enumerate(f.text.splitlines(), 1) if line.strip())
    return f"the nearest line of the notes is {where} ({ratio:.0%} alike):\n    {line}"


def decipher_problems(quote: Quote, entry: Deciphered, notes: list[NotesFile]) -> list[str]:
    """What is wrong with a quote listed in DECIPHERED (see the module's Notes)."""
    problems = []
    if "decipher" not in quote.box.label:
        problems.append(f"it is listed in DECIPHERED but the box's label, "
                        f"({quote.box.label}), does not say that it deciphers the OCR")
    if not any(plain_code(entry.ocr) in f.code for f in notes):
        problems.append(f"the OCR text DECIPHERED gives for it is not in the notes: "
                        f"{entry.ocr}")
    if find_text(quote.text, notes):
        problems.append("it now matches the notes as it is: remove it from DECIPHERED")
    return problems


# --------------------------------------------------------------------------- the tests


def test_every_box_has_a_notes_line_and_quotes():
    """Needs no notes: every box has a ``*Notes:*`` line; every notebook with boxes has at
    least one quote; exactly the boxes of NO_QUOTE quote nothing; DECIPHERED has no stale
    entry and only boxes that say they decipher."""
    assert BOXES, "no erratum boxes found in notebooks/"
    every_header = {(p.name, n) for p in NOTEBOOK_PATHS for _, source in markdown_cells(p)
                    for n in re.findall(r"^> \*\*Erratum (\d+(?:\.\d+)+)\b", source, re.M)}
    assert {(b.notebook, b.number) for b in BOXES} == every_header, \
        "an erratum box does not start its cell (the parser only reads boxes that do)"
    no_notes = [b.number for b in BOXES if b.notes is None]
    assert not no_notes, f"erratum boxes without a *Notes:* line: {no_notes}"
    for notebook in sorted({b.notebook for b in BOXES}):
        assert any(q.box.notebook == notebook for q in QUOTES), f"{notebook}: no quote found"
    quoteless = {b.number for b in BOXES if not quotes_of(b)}
    assert quoteless == set(NO_QUOTE), (
        f"boxes whose *Notes:* line quotes nothing: {sorted(quoteless)}; NO_QUOTE lists "
        f"{sorted(NO_QUOTE)}")
    listed = {(q.box.number, q.text): q for q in QUOTES}
    for key in DECIPHERED:
        assert key in listed, f"DECIPHERED lists a quote no box has any more: {key}"
        assert "decipher" in listed[key].box.label, \
            f"Erratum {key[0]}: DECIPHERED lists {key[1]!r}, but its box does not say so"


def quote_problem(quote: Quote, notes: list[NotesFile]) -> str | None:
    """What is wrong with one quote, for the student or the instructor who edits the box
    (its notebook, erratum, text and the nearest passage of the notes), or None."""
    entry = DECIPHERED.get((quote.box.number, quote.text))
    if entry is not None:
        problems = decipher_problems(quote, entry, notes)
        return (f'{quote.where} (listed in DECIPHERED): "{quote.text}"\n  '
                + "\n  ".join(problems)) if problems else None
    problem = (code_problem if quote.kind == "code" else text_problem)(quote.text, notes)
    shown = f"`{quote.text}`" if quote.kind == "code" else f'"{quote.text}"'
    return None if problem is None else (
        f"{quote.where} is not what the lecture notes say.\n  quote: {shown}\n  {problem}")


@pytest.mark.parametrize("quote", QUOTES, ids=[q.id for q in QUOTES])
def test_quote_is_in_the_notes(quote: Quote, notes):
    problem = quote_problem(quote, notes)
    if problem:
        pytest.fail(problem, pytrace=False)


# --------------------------------------------------------------------------- quotes in the prose

#: A quote of the notes in a notebook's prose: "the notes' "..."", or a quote in parentheses
#: after a few words ("The notes' discrete test ("...")"); not "the notes' test says "no"".
#: The words may break across lines, a box's "> " included ("the notes' state matrix\n>
#: ("...")").
_SPACE = r"(?:[ \t]*\n>?)?[ \t]*"
_PROSE_QUOTE = re.compile(rf"""[Nn]otes'{_SPACE}(?:"|(?:[\w-]+(?:[ \t]+|{_SPACE})){{1,3}}\(")"""
                          r"""([^"\n]+)\"""")


def prose_quotes(paths=None) -> list[tuple[str, str, str]]:
    """The quotes of the notes in the notebooks' Markdown outside the boxes' *Notes:* lines:
    (notebook, cell id, quote)."""
    on_notes_lines = {(q.box.notebook, q.text) for q in QUOTES}
    found = []
    for path in NOTEBOOK_PATHS if paths is None else paths:
        for cell_id, source in markdown_cells(path):
            found += [(path.name, cell_id, m[1]) for m in _PROSE_QUOTE.finditer(source)
                      if (path.name, m[1]) not in on_notes_lines]
    return found


PROSE_QUOTES = prose_quotes()


@pytest.mark.parametrize("quote", PROSE_QUOTES, ids=[f"{n[:2]}-{c}-{i}" for i, (n, c, _)
                                                     in enumerate(PROSE_QUOTES)])
def test_prose_quote_is_in_the_notes(quote, notes):
    """A quote of the notes in the prose ("the notes' "may"") is compared as a box's is."""
    notebook, cell_id, text = quote
    problem = text_problem(text, notes)
    if problem:
        pytest.fail(f'{notebook}, cell {cell_id}: the notes\' "{text}" is not what the lecture '
                    f"notes say.\n  {problem}", pytrace=False)


# --------------------------------------------------------------------------- self-tests

FAKE_NOTES = """Recap

  1. Solution of state space for linear control affine systems

    • If eigen values of \\( A \\) have negative real parts, the states converge to 0.
    • For Discrete systems $$ x[k] = A^{k} x[0] + \\sum_{i=0}^{k-1}A^{k-i-1} B u[i] $$

Controller synthesis

  1. Regularization
  2. Set-point tracking
  3. Tracking

Pole placement

$$ K = \\left[ \\begin{array}{cccc}0 & \\dots & 0 & 1 \\end{array} \\right]_{1 \\times n} M $$
Ackermann’s Formula places the poles at -2 and -3.

In [12]:
A = [0 1; 0 0];
"""


@pytest.fixture
def fake_notes(tmp_path, monkeypatch) -> list[NotesFile]:
    (tmp_path / "000_fake.txt").write_text(FAKE_NOTES, encoding="utf-8")
    (tmp_path / "README.md").write_text("not notes: only *.txt files are read")
    monkeypatch.setenv("CTRLNB_NOTES", str(tmp_path))
    return load_notes()


def test_self_exact_quote_passes(fake_notes):
    assert [f.name for f in fake_notes] == ["000_fake.txt"]
    for quote in ["If eigen values of $A$ have negative real parts, the states converge to 0.",
                  "For Discrete systems $x[k] = A^k x[0] + \\sum_{i=0}^{k-1}A^{k-i-1} Bu[i]$",
                  "$K = [0 \\;\\dots\\; 0 \\;\\; 1]_{1 \\times n} M$",
                  "Ackermann's Formula places the poles at -2 and -3."]:
        assert text_problem(quote, fake_notes) is None, quote
    assert code_problem("A = [0 1;  0 0];", fake_notes) is None


def test_self_changed_number_or_word_fails(fake_notes):
    for quote, differs in [
            ("Ackermann's Formula places the poles at -2 and -4.", "'4' where the notes have '3'"),
            ("the states converge to 1.", "'1' where the notes have '0'"),
            ("$K = [0 \\;\\dots\\; 0 \\;\\; 10]_{1 \\times n}$", "'10' where the notes have '1'"),
            ("If eigen values of $A$ have positive real parts", "'positive' where the notes "
                                                                "have 'negative'"),
            ("For Discrete systems $x[k] = A^{k+1} x[0]$", "the quote adds '+ 1 }'"),
            ("Controller synthesis: 1. Regularization", "the quote adds ':'")]:
        problem = text_problem(quote, fake_notes)
        assert problem is not None, quote
        assert differs in problem and "000_fake.txt" in problem, problem
    problem = code_problem("A = [0 1; 0 1];", fake_notes)
    assert problem is not None and "line 20" in problem and "A = [0 1; 0 0];" in problem


def test_self_ellipsis_is_a_gap(fake_notes):
    assert text_problem("Controller synthesis ... 3. Tracking", fake_notes) is None
    assert text_problem("... 2. Set-point tracking …", fake_notes) is None
    # the parts must keep their order, and each must be there exactly
    assert "not in this order" in text_problem("3. Tracking ... 1. Regularization", fake_notes)
    assert "'Trackers'" in text_problem("Controller synthesis ... 3. Trackers", fake_notes)
    # and close together: not more than MAX_GAP tokens apart
    far = FAKE_NOTES.replace("  2. Set-point tracking", "  2. Set-point tracking"
                              + " x" * (MAX_GAP + 1))
    spread = [NotesFile("far.txt", far)]
    assert text_problem("1. Regularization ... 3. Tracking", spread) is not None
    assert text_problem("2. Set-point tracking ... 3. Tracking", spread) is not None
    assert text_problem("1. Regularization 2. Set-point tracking", spread) is None


def test_self_normalization_is_narrow():
    same = [("$Bu$", "\\( B u \\)"), ("$\\int_0^t$", "$$\\int_{0}^{t}$$"),
            ("$\\begin{bmatrix}0&1\\end{bmatrix}$",
             "\\( \\left[ \\begin{array}{cc} 0 & 1 \\end{array} \\right] \\)"),
            ("Set-point\n   tracking", "Set-point tracking"),
            ("futher [sic] driving", "futher driving")]
    for a, b in same:
        assert tokens(a)[0] == tokens(b)[0], (a, b)
    different = [("$10$", "$1 0$"), ("$\\sin t$", "$sin t$"), ("the state", "thes tate"),
                 ("$A^{n-1}$", "$A^n-1$"), ("$\\dot x$", "$\\dotx$"), ("Regulation",
                                                                     "regulation"),
                 ("$\\overline{r(t)}$", "$r(t)$"), ("$x_{des}$", "$x_{de}$")]
    for a, b in different:
        assert tokens(a)[0] != tokens(b)[0], (a, b)
    assert quote_parts("$a \\dots b$") == [["a", "\\dots", "b"]]   # TeX's \dots is no gap


def test_self_notes_location(tmp_path, monkeypatch):
    monkeypatch.delenv("CTRLNB_NOTES", raising=False)
    monkeypatch.delenv("CTRLNB_REQUIRE_NOTES", raising=False)
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path / "repo")
    assert notes_folder() is None
    with pytest.raises(pytest.skip.Exception, match="set CTRLNB_NOTES to their folder"):
        load_notes()
    monkeypatch.setenv("CTRLNB_REQUIRE_NOTES", "1")             # a skip becomes a failure
    with pytest.raises(pytest.fail.Exception, match="CTRLNB_REQUIRE_NOTES=1, but the lecture"):
        load_notes()
    (tmp_path / "shared" / "seeds").mkdir(parents=True)
    assert notes_folder() == tmp_path / "shared" / "seeds"
    monkeypatch.setenv("CTRLNB_NOTES", str(tmp_path / "nowhere"))
    with pytest.raises(pytest.fail.Exception, match="'.*nowhere': no such folder"):
        load_notes()
    monkeypatch.setenv("CTRLNB_NOTES", str(tmp_path / "shared"))  # a folder without notes
    with pytest.raises(pytest.fail.Exception, match="no lecture notes"):
        load_notes()
    (tmp_path / "shared" / "seeds" / "000_notes.txt").write_text("Recap")
    monkeypatch.setenv("CTRLNB_NOTES", str(tmp_path / "shared" / "seeds" / "000_notes.txt"))
    with pytest.raises(pytest.fail.Exception, match="is a file: give the folder"):
        load_notes()


def test_self_deciphered_quotes_are_checked(fake_notes):
    box = Box("08-x.ipynb", "8.9", "", "the OCR, as far as it can be deciphered", "")
    quote = Quote(box, 1, 1, "text", "$K_D$ is diagonal")
    assert decipher_problems(quote, Deciphered("Ackermann’s Formula", "r"), fake_notes) == []
    plain = Quote(Box("08-x.ipynb", "8.9", "", "as OCR'd", ""), 1, 1, "text", "3. Tracking")
    problems = decipher_problems(plain, Deciphered("not in the notes", "r"), fake_notes)
    assert len(problems) == 3, problems     # label, OCR text, and the quote already matches


def test_self_failure_message_names_notebook_erratum_quote_and_passage(fake_notes):
    box = Box("02-regulator.ipynb", "2.2", "", "", "")
    quote = Quote(box, 1, 2, "text", "Controller synthesis: 1. Regularization")
    problem = quote_problem(quote, fake_notes)
    for said in ["02-regulator.ipynb, Erratum 2.2, quote 1 of 2",
                 '"Controller synthesis: 1. Regularization"',
                 "000_fake.txt, lines 8-10", "Controller synthesis 1. Regularization",
                 "the quote adds ':'"]:
        assert said in problem, problem
    assert quote_problem(Quote(box, 2, 2, "code", "A = [0 1; 0 0];"), fake_notes) is None


def test_self_prose_quotes_are_the_notes_own(tmp_path, fake_notes):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(
        'The notes\' "Set-point tracking" and the notes\' first task ("Regularization"); the '
        'notes\' test says "no", and "complex pair" is not a quote.')]
    path = tmp_path / "99-probe.ipynb"
    nbformat.write(nb, path)
    found = [text for _, _, text in prose_quotes([path])]
    assert found == ["Set-point tracking", "Regularization"]
    assert [text_problem(text, fake_notes) for text in found] == [None, None]
    assert text_problem("Set-point Tracking", fake_notes) is not None

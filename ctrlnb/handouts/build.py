"""Build the offline HTML handouts: execute, scan, convert, check, then swap into place.

The steps of :func:`build_handouts`, each a small function tested on its own:

1. copy ``notebooks/`` into a scratch folder and execute every copy there with nbclient, the
   kernel's environment carrying ``CTRLNB_HANDOUT=1`` (:func:`execute_notebook`);
2. scan the Markdown for errata and give each an anchor (:func:`parse_errata`,
   :func:`add_erratum_anchors`), rewrite the navigation links (:func:`rewrite_links`) and take
   each notebook's title and summary (:func:`notebook_summary`);
3. convert with nbconvert's ``lab`` template, overridden so nothing is loaded from the network
   (:func:`export_page`), inline any remaining local image (:func:`inline_local_images`) and
   refuse a page that still refers to a remote resource (:func:`find_remote_resources`) or
   exceeds the size limit;
4. write ``index.html`` and a local MathJax, all in a temporary folder beside the target, and
   only then replace the previous handouts (:func:`swap_into_place`).
"""

from __future__ import annotations

import asyncio
import base64
import html
import mimetypes
import os
import posixpath
import re
import shutil
import tempfile
import time
from collections.abc import Awaitable, Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import nbformat

from .._calls import explains_bad_calls
from .._validate import positive_scalar, whole_number
from ..errors import ControlInputError
from ..tools import kernel_env

__all__ = [
    "DEFAULT_MAX_PAGE_BYTES",
    "BuildReport",
    "Erratum",
    "HandoutBuildError",
    "PageReport",
    "add_erratum_anchors",
    "build_handouts",
    "copy_mathjax",
    "execute_notebook",
    "export_page",
    "find_notebooks",
    "find_remote_resources",
    "inline_local_images",
    "make_offline",
    "notebook_summary",
    "page_name",
    "parse_errata",
    "prepare_notebook",
    "rewrite_links",
    "swap_into_place",
]

#: A page larger than this fails the build (5 MB, decimal): lower the explorer's frame count.
DEFAULT_MAX_PAGE_BYTES = 5_000_000

TEMPLATES = Path(__file__).parent / "templates"
MATHJAX_URL = "mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe"

#: What of jupyter_server_mathjax's MathJax 2.7 the handouts need (paths under its static/).
#: Left out: the SVG output (its jax.js is not shipped), the a11y explorer and the localisations
#: (both only loaded from MathJax's context menu, which the pages switch off).
MATHJAX_FILES = (
    "MathJax.js",
    "LICENSE",
    "config",
    "extensions",
    "jax/input",
    "jax/element",
    "jax/output/HTML-CSS",
    "fonts/HTML-CSS/STIX-Web",
)
MATHJAX_SKIP = ("a11y",)

# Index-link targets: the course README (the repository's front page) or an index notebook.
_INDEX_NAMES = {"readme.md", "index.ipynb", "index.md", "index.html"}
_INDEX_NOTEBOOK = re.compile(r"^\d+-index\.ipynb$", re.IGNORECASE)


class HandoutBuildError(RuntimeError):
    """The handouts could not be built; the message names the notebook and what to fix."""


@dataclass(frozen=True)
class Erratum:
    """One erratum of the lecture notes as a notebook marks it.

    Attributes
    ----------
    number : str
        Its number as written, e.g. ``"1.2"``.
    title : str
        The short title (Markdown).
    notes : str
        What the notes state (Markdown), empty when the cell does not say.
    correct : str
        The correction (Markdown), empty when the cell does not say.
    anchor : str
        The HTML id of the erratum on its page, e.g. ``"erratum-1-2"``.
    cell_index : int
        Index of the Markdown cell in the notebook.
    """

    number: str
    title: str
    notes: str
    correct: str
    anchor: str
    cell_index: int


@dataclass(frozen=True)
class PageReport:
    """One written handout page: its notebook, file, size in bytes and execution time (s)."""

    notebook: str
    page: str
    title: str
    summary: str
    nbytes: int
    seconds: float
    errata: tuple[Erratum, ...] = ()


@dataclass
class BuildReport:
    """What :func:`build_handouts` wrote: the target folder, its pages and the total time (s)."""

    target: Path
    pages: list[PageReport] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def errata(self) -> list[tuple[PageReport, Erratum]]:
        """Every erratum with the page that shows it, in page order."""
        return [(page, e) for page in self.pages for e in page.errata]


# --------------------------------------------------------------------------------------------
# Errata
# --------------------------------------------------------------------------------------------

# "> **Erratum 1.2 — Title.**" (dash, en dash, hyphen or colon; the final period optional and
# inside or outside the bold; the ">" optional); the header line may carry more text.
_ERRATUM_MD = re.compile(
    r"^(?P<lead>[ \t]{0,3}(?:>[ \t]*)?(?:<a\b[^>]*>\s*</a>[ \t]*)?)"
    r"(?P<bold>\*\*|__)[ \t]*Erratum[ \t]+(?P<num>\d+(?:\.\d+)*)[ \t]*"
    r"(?:(?:—|–|-{1,2}|:)[ \t]*(?P<title>.*?))?[ \t]*(?P=bold)"
    r"(?P<rest>.*)$",
    re.MULTILINE,
)
# Text form of the same header, used inside HTML erratum elements once tags are stripped.
_ERRATUM_TEXT = re.compile(
    r"Erratum[ \t]+(?P<num>\d+(?:\.\d+)*)[ \t]*(?:(?:—|–|-{1,2}|:)[ \t]*(?P<title>[^\n]*?))?"
    r"[ \t]*(?:\.(?=\s|$)|\n|$)"
)
# "*Notes:*", "**Notes:**", "*The notes:*", "*Notes*:", "*Notes (as OCR'd):*" and the same for
# Correct/Correction.
_FIELD = re.compile(
    r"^[ \t]*(?:\*\*|\*|__|_)?[ \t]*(?P<name>(?:the[ \t]+)?notes?(?:[ \t]+says?)?|correct(?:ion)?)"
    r"(?:[ \t]*\([^)\n]*\))?"  # "*Notes (as OCR'd):*"
    r"[ \t]*(?::[ \t]*(?:\*\*|\*|__|_)|(?:\*\*|\*|__|_)[ \t]*:|:)[ \t]*(?P<text>.*)$",
    re.IGNORECASE,
)
_ERRATUM_HTML = re.compile(
    r"<(?P<tag>[a-zA-Z][a-zA-Z0-9]*)\b[^>]*\bclass\s*=\s*(?P<q>[\"'])[^\"']*\berratum\b[^\"']*(?P=q)"
    r"[^>]*>",
    re.IGNORECASE,
)
_TAG = re.compile(r"<[^>]+>")


# --------------------------------------------------------------------------------------------
# The public functions' arguments
# --------------------------------------------------------------------------------------------


def _path_arg(value, name: str, example: str = "notebooks") -> Path:
    """``value`` as a Path (a str or os.PathLike), or ControlInputError."""
    if isinstance(value, str | os.PathLike) and str(value):
        return Path(value)
    raise ControlInputError(f"{name} must be a path (a str or pathlib.Path), e.g. "
                            f"{example!r}; got {value!r}.")


def _text_arg(value, name: str) -> str:
    if isinstance(value, str):
        return value
    raise ControlInputError(f"{name} must be text (a str); got {type(value).__name__} "
                            f"{value!r:.60}.")


def _pages_arg(value, name: str) -> set[str]:
    """A collection of page file names (not one str, whose letters would be the pages)."""
    if isinstance(value, str):
        raise ControlInputError(f"{name} must be a list of page names; got the one str "
                                f"{value!r}: put it in a list, [{value!r}].")
    try:
        pages = set(value)
    except TypeError:
        raise ControlInputError(f"{name} must be a list of page names, e.g. "
                                f"['02-regulator.html']; got {value!r}.") from None
    bad = [p for p in pages if not isinstance(p, str)]
    if bad:
        raise ControlInputError(f"{name} must hold page names (str); got {bad[0]!r}.")
    return pages


def _notebook_arg(value, name: str) -> nbformat.NotebookNode:
    """A notebook as nbformat reads it (cells and metadata), or ControlInputError."""
    if isinstance(value, nbformat.NotebookNode) and isinstance(value.get("cells"), list):
        return value
    raise ControlInputError(f"{name} must be a notebook as nbformat.read(path, as_version=4) "
                            f"returns it; got {type(value).__name__} {value!r:.60}. Read the "
                            "file first.")


def _anchor_for(number: str) -> str:
    return "erratum-" + number.replace(".", "-")


def _clean_title(title: str | None) -> str:
    title = (title or "").strip()
    return title[:-1].rstrip() if title.endswith(".") else title


def _split_fields(lines: Iterable[str]) -> tuple[str, str]:
    """Collect the ``Notes:`` and ``Correct:`` fields (each may continue on later lines)."""
    notes: list[str] = []
    correct: list[str] = []
    current: list[str] | None = None
    for line in lines:
        match = _FIELD.match(line)
        if match:
            current = correct if match["name"].lower().startswith("correct") else notes
            current.append(match["text"].strip())
        elif current is not None:
            if line.strip():
                current.append(line.strip())
            else:
                current = None
    return " ".join(notes).strip(), " ".join(correct).strip()


def _markdown_errata(source: str, cell_index: int) -> list[tuple[Erratum, int]]:
    """Markdown errata of one cell, each with where its anchor goes (before the bold)."""
    headers = list(_ERRATUM_MD.finditer(source))
    found = []
    for i, match in enumerate(headers):
        end = headers[i + 1].start() if i + 1 < len(headers) else len(source)
        lines = [match["rest"]]
        quoted = ">" in match["lead"]
        for line in source[match.end() : end].splitlines()[1:]:
            stripped = line.lstrip()
            if quoted:
                if not stripped.startswith(">"):
                    break  # the erratum box ends with its blockquote
                stripped = stripped[1:]
            lines.append(stripped)
        notes, correct = _split_fields(lines)
        erratum = Erratum(match["num"], _clean_title(match["title"]), notes, correct,
                          _anchor_for(match["num"]), cell_index)
        found.append((erratum, match.start("bold")))
    return found


def _element_end(source: str, tag: str, start: int) -> int:
    """Index just past the element whose start tag ends at ``start`` (nesting counted)."""
    depth = 1
    for match in re.finditer(rf"<(/?){tag}\b[^>]*?(/?)>", source[start:], re.IGNORECASE):
        if match[2]:
            continue
        depth += -1 if match[1] else 1
        if depth == 0:
            return start + match.end()
    return len(source)


def _html_errata(source: str, cell_index: int) -> list[tuple[Erratum, int]]:
    """HTML errata (elements of class ``erratum``) of one cell, each with its element's start."""
    found = []
    for match in _ERRATUM_HTML.finditer(source):
        inner = source[match.end() : _element_end(source, match["tag"], match.end())]
        text = html.unescape(_TAG.sub("\n", inner))
        text = re.sub(r"[ \t]*\n[ \t]*(?=[:.,;])", "", text)  # "<em>Notes</em>:" -> "Notes:"
        text = re.sub(r"[ \t]*\n\s*", "\n", text).strip()
        header = _ERRATUM_TEXT.search(text)
        if header is None:
            continue
        rest = re.sub(r"\n(?!(?:the notes|notes?|correct(?:ion)?)\s*(?:says?\s*)?:)", " ",
                      text[header.end() :], flags=re.IGNORECASE)
        notes, correct = _split_fields(rest.splitlines())
        erratum = Erratum(header["num"], _clean_title(header["title"]), notes, correct,
                          _anchor_for(header["num"]), cell_index)
        found.append((erratum, match.start()))
    return found


def _cell_errata(source: str, cell_index: int) -> list[tuple[Erratum, int]]:
    found = _markdown_errata(source, cell_index) + _html_errata(source, cell_index)
    return sorted(found, key=lambda pair: pair[1])


def parse_errata(nb: nbformat.NotebookNode) -> list[Erratum]:
    r"""Find the errata a notebook marks, in cell order.

    An erratum is a Markdown cell (or part of one) that is either a blockquote whose first line
    is ``> **Erratum N.M — short title.**`` or an HTML element with class ``erratum`` holding
    the same header text. Within it, a line starting with ``*Notes:*`` gives what the lecture
    notes state and one starting with ``*Correct:*`` gives the correction (see
    :mod:`ctrlnb.handouts` for the full convention).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A version-4 notebook.

    Returns
    -------
    list of Erratum

    Examples
    --------
    >>> cell = nbformat.v4.new_markdown_cell(
    ...     "> **Erratum 1.1 — Discrete stability.** The notes test the real part.\n"
    ...     "> *Notes:* stable when $\\mathrm{Re}\\,\\lambda < 0$.\n"
    ...     "> *Correct:* stable when $|\\lambda| < 1$.")
    >>> [e] = parse_errata(nbformat.v4.new_notebook(cells=[cell]))
    >>> e.number, e.title, e.anchor
    ('1.1', 'Discrete stability', 'erratum-1-1')
    >>> print(e.correct)
    stable when $|\lambda| < 1$.
    """
    nb = _notebook_arg(nb, "parse_errata: nb")
    found: list[Erratum] = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "markdown":
            found.extend(e for e, _ in _cell_errata(cell.source, index))
    return found


def add_erratum_anchors(nb: nbformat.NotebookNode) -> list[Erratum]:
    r"""Give every erratum of ``nb`` an HTML anchor, in place, and return the errata.

    A Markdown erratum gets ``<a id="erratum-N-M"></a>`` at the start of its header line (inside
    the blockquote); an HTML erratum gets the anchor just before its element. A number used
    twice in one notebook gets ``-2``, ``-3`` ... appended so every id stays unique.

    Examples
    --------
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
    ...     "> **Erratum 4.1 — C, not 1.**\n> *Correct:* $A_{aug}$ has $C$.")])
    >>> [e.anchor for e in add_erratum_anchors(nb)]
    ['erratum-4-1']
    >>> nb.cells[0].source.splitlines()[0]
    '> <a id="erratum-4-1" class="ctrlnb-erratum-anchor"></a>**Erratum 4.1 — C, not 1.**'
    """
    nb = _notebook_arg(nb, "add_erratum_anchors: nb")
    errata: list[Erratum] = []
    used: dict[str, int] = {}
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown":
            continue
        found = []
        for erratum, position in _cell_errata(cell.source, index):
            used[erratum.anchor] = used.get(erratum.anchor, 0) + 1
            if used[erratum.anchor] > 1:
                erratum = replace(erratum, anchor=f"{erratum.anchor}-{used[erratum.anchor]}")
            found.append((erratum, position))
        source = cell.source
        for erratum, position in reversed(found):
            anchor = f'<a id="{erratum.anchor}" class="ctrlnb-erratum-anchor"></a>'
            source = source[:position] + anchor + source[position:]
        cell.source = source
        errata.extend(e for e, _ in found)
    return errata


# --------------------------------------------------------------------------------------------
# Links, titles, summaries
# --------------------------------------------------------------------------------------------

_MD_LINK = re.compile(r"(?P<pre>\]\(\s*<?)(?P<target>[^)\s>]+)(?P<post>>?(?:\s+\"[^\"]*\")?\s*\))")
_HTML_LINK = re.compile(r"(?P<pre>\bhref\s*=\s*(?P<q>[\"']))(?P<target>[^\"']*)(?P<post>(?P=q))",
                        re.IGNORECASE)
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def page_name(notebook: str | Path) -> str:
    """The handout page of a notebook: ``02-regulator.ipynb`` -> ``02-regulator.html``.

    Examples
    --------
    >>> page_name("notebooks/02-regulator.ipynb")
    '02-regulator.html'
    """
    return _path_arg(notebook, "page_name: notebook", "notebooks/02-regulator.ipynb").stem + ".html"


def _rewrite_target(target: str, pages: set[str], broken: list[str]) -> str:
    if not target or target.startswith(("#", "//")) or _SCHEME.match(target):
        return target
    path, sep, fragment = target.partition("#")
    path = path.split("?", 1)[0]
    name = posixpath.basename(path.rstrip("/")) if path not in ("", ".", "./") else ""
    if (name.lower() in _INDEX_NAMES or _INDEX_NOTEBOOK.match(name)
            or (path.endswith("/") and path.strip("./") == "")):
        return "index.html" + sep + fragment
    if name.lower().endswith(".ipynb"):
        page = name[: -len(".ipynb")] + ".html"
        if page not in pages:
            broken.append(target)
        return page + sep + fragment
    return target


def rewrite_links(source: str, pages: Iterable[str]) -> tuple[str, list[str]]:
    """Point a Markdown cell's links at the handout pages.

    ``NN-title.ipynb`` (in any folder, with or without a ``#fragment``) becomes
    ``NN-title.html``; the index link (``00-index.ipynb``, ``README.md``, ``../README.md``,
    ``index.ipynb``) becomes ``index.html``. Absolute URLs and in-page ``#anchors`` are left
    alone. Both Markdown links and HTML ``href`` attributes are rewritten.

    Parameters
    ----------
    source : str
        Markdown source.
    pages : iterable of str
        The page file names being built, used to report links to notebooks that are not.

    Returns
    -------
    source : str
        The rewritten Markdown.
    broken : list of str
        Notebook links whose page is not among ``pages``.

    Examples
    --------
    >>> rewrite_links("[next](03-set-point.ipynb) | [index](../README.md#notebooks)",
    ...               {"03-set-point.html"})
    ('[next](03-set-point.html) | [index](index.html#notebooks)', [])
    """
    source = _text_arg(source, "rewrite_links: source")
    pages = _pages_arg(pages, "rewrite_links: pages")
    broken: list[str] = []

    def sub(match: re.Match) -> str:
        new = _rewrite_target(match["target"], pages, broken)
        return match["pre"] + new + match["post"]

    source = _MD_LINK.sub(sub, source)
    source = _HTML_LINK.sub(sub, source)
    return source, broken


_HEADING = re.compile(r"^[ \t]{0,3}(#{1,6})[ \t]+(?P<text>.+?)[ \t]*#*[ \t]*$")
_MATH = re.compile(r"\$\$.+?\$\$|\$[^$\n]+\$|\\\(.+?\\\)", re.DOTALL)
_ABBREVIATIONS = ("e.g.", "i.e.", "cf.", "vs.", "etc.", "Fig.", "Eq.", "eq.", "Sec.", "No.")


def _is_navigation(block: str) -> bool:
    """A block made only of links and separators (a notebook's navigation header)."""
    without = re.sub(r"!?\[[^\]]*\]\([^)]*\)", "", block)
    without = _TAG.sub("", without)
    return bool(re.search(r"\]\(|href", block)) and not re.search(r"[A-Za-z0-9]{3,}", without)


def _first_sentence(text: str, limit: int = 240) -> str:
    masked = _MATH.sub(lambda m: "x" * len(m.group()), text)
    for abbr in _ABBREVIATIONS:
        masked = masked.replace(abbr, "x" * len(abbr))
    match = re.search(r"[.!?](?=\s|$)", masked)
    sentence = text[: match.end()] if match else text
    sentence = " ".join(sentence.split())
    if len(sentence) > limit:
        sentence = sentence[: limit - 1].rsplit(" ", 1)[0] + "…"
    return sentence


def notebook_summary(nb: nbformat.NotebookNode, fallback_title: str = "") -> tuple[str, str]:
    """A notebook's title and one-line summary for the index (both Markdown).

    The title is ``nb.metadata["ctrlnb"]["title"]`` if present, else the text of the first
    Markdown heading, else ``fallback_title``. The summary is ``nb.metadata["ctrlnb"]["summary"]``
    if present, else the first sentence of the first ordinary paragraph (headings, the
    navigation line of links, blockquotes, lists, tables, code and HTML blocks are skipped).

    Examples
    --------
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
    ...     "# 2. The regulator\\n\\n[previous](01-a.ipynb) | [index](../README.md)\\n\\n"
    ...     "Pole placement moves the poles, e.g. to $-2, -3$. Then we simulate.")])
    >>> notebook_summary(nb)
    ('2. The regulator', 'Pole placement moves the poles, e.g. to $-2, -3$.')
    >>> nb.metadata["ctrlnb"] = {"summary": "Ackermann's formula."}
    >>> notebook_summary(nb)[1]
    "Ackermann's formula."
    """
    nb = _notebook_arg(nb, "notebook_summary: nb")
    fallback_title = _text_arg(fallback_title, "notebook_summary: fallback_title")
    meta = nb.metadata.get("ctrlnb", {}) or {}
    title = str(meta.get("title", "")).strip()
    summary = str(meta.get("summary", "")).strip()
    for cell in nb.cells:
        if title and summary:
            break
        if cell.cell_type != "markdown":
            continue
        in_fence = False
        blocks: list[list[str]] = [[]]
        for line in cell.source.splitlines():
            if line.lstrip().startswith(("```", "~~~")):
                in_fence = not in_fence
                blocks.append([])
                continue
            if in_fence:
                continue
            heading = _HEADING.match(line)
            if heading:
                if not title:
                    title = heading["text"].strip()
                blocks.append([])
            elif not line.strip():
                blocks.append([])
            else:
                blocks[-1].append(line)
        for block in blocks:
            if summary or not block:
                continue
            first = block[0].lstrip()
            if first.startswith((">", "<", "|", "- ", "* ", "+ ", "$$", "---", "***", "===")):
                continue
            if re.match(r"\d+[.)]\s", first):
                continue
            text = " ".join(line.strip() for line in block)
            if _is_navigation(text):
                continue
            summary = _first_sentence(text)
    return title or fallback_title, summary


# --------------------------------------------------------------------------------------------
# Execution
# --------------------------------------------------------------------------------------------


def find_notebooks(folder: str | Path) -> list[Path]:
    """The notebooks of ``folder`` that become handouts: ``*.ipynb``, sorted by name.

    Checkpoint copies and names starting with ``_`` or ``.`` are skipped.
    """
    folder = _path_arg(folder, "find_notebooks: folder")
    return sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith(("_", ".")))


def _first_line(source: str) -> str:
    for line in source.splitlines():
        if line.strip():
            return line.strip()
    return "(empty cell)"


def _error_summary(exc: BaseException) -> str:
    ename = getattr(exc, "ename", None)
    evalue = getattr(exc, "evalue", None)
    if ename:
        return f"{ename}: {evalue}"
    text = re.sub(r"\x1b\[[0-9;]*m", "", str(exc)).strip()
    return text.splitlines()[-1] if text else type(exc).__name__


async def _execute_async(path: Path, workdir: Path, timeout: int, kernel_name: str,
                         env: dict[str, str]) -> nbformat.NotebookNode:
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    current = {"index": None}

    def on_start(cell, cell_index):
        current["index"] = cell_index

    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(workdir)}},
                            on_cell_start=on_start,
                            extra_arguments=["--IPKernelApp.log_level=ERROR"])
    try:
        await client.async_execute(env=env, cwd=str(workdir))
    except Exception as exc:  # nbclient raises several types: name the cell whatever it was
        index = current["index"]
        if index is None:
            where = "before any cell ran (could the kernel start?)"
        else:
            where = (f"in cell {index + 1} of {len(nb.cells)} (index {index}), which starts "
                     f"with {_first_line(nb.cells[index].source)!r}")
        raise HandoutBuildError(
            f"{path.name}: execution failed {where}: {_error_summary(exc)}. "
            f"Run the notebook in JupyterLab (or `make notebooks`) to see the full traceback."
        ) from exc
    return nb


def _run(make_coroutine: Callable[[], Awaitable]):
    """Run a coroutine to completion, in a thread of its own when a loop already runs here.

    (JupyterLab's kernel and Playwright's sync API both keep a running loop on the main thread,
    where ``asyncio.run`` refuses to start.)
    """
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return asyncio.run(make_coroutine())
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(lambda: asyncio.run(make_coroutine())).result()


def execute_notebook(path: str | Path, workdir: str | Path, timeout: int = 600,
                     kernel_name: str = "python3",
                     env: dict[str, str] | None = None) -> nbformat.NotebookNode:
    """Execute a fresh copy of a notebook for a handout and return it (the file is not written).

    Parameters
    ----------
    path : path
        The notebook to read.
    workdir : path
        The kernel's working directory (a scratch copy of the notebook's folder).
    timeout : int
        Per-cell timeout in seconds.
    kernel_name : str
        Jupyter kernel to run.
    env : dict, optional
        The kernel's environment; by default this process's environment with
        ``CTRLNB_HANDOUT=1``, which makes :class:`ctrlnb.widgets.Explorer` emit an offline
        slider control.

    Raises
    ------
    HandoutBuildError
        When a cell fails; the message names the notebook and the cell (index and first line).
    """
    if env is None:
        env = kernel_env({**os.environ, "CTRLNB_HANDOUT": "1"})
    return _run(lambda: _execute_async(Path(path), Path(workdir), timeout, kernel_name, env))


# --------------------------------------------------------------------------------------------
# Conversion and checks
# --------------------------------------------------------------------------------------------


#: Put under a notebook's "## Try this" heading on its handout page: its prompts are written
#: for the live notebook.
TRY_OFFLINE = ("*On this offline page each slider has only the positions drawn for it, and "
               "it moves alone unless the note under the sliders says it moves together with "
               "another, or lists the prompt's setting under \"Also drawn\". Other prompts, and "
               "values between the positions, need the live notebook (`make lab`).*")
_TRY_THIS = re.compile(r"##\s+Try this\s*(\n|$)")


def prepare_notebook(nb: nbformat.NotebookNode, pages: Iterable[str],
                     warn: Callable[[str], None] | None = None) -> list[Erratum]:
    """Ready an executed notebook for conversion, in place; return its errata.

    Drops the saved widget state (it would make nbconvert load the CDN widget manager),
    anchors the errata, rewrites the navigation links of every Markdown cell and tells the
    reader of a "Try this" section what the offline sliders cannot do (:data:`TRY_OFFLINE`).
    Each figure gets a text alternative (:func:`figure_alt`).
    """
    nb.metadata.pop("widgets", None)
    errata = add_erratum_anchors(nb)
    pages = set(pages)
    missing: dict[str, int] = {}
    heading = ""
    for cell in nb.cells:
        if cell.cell_type == "code":
            for output in cell.get("outputs", []):
                if "image/png" in output.get("data", {}):
                    meta = output.setdefault("metadata", {}).setdefault("image/png", {})
                    meta.setdefault("alt", figure_alt(cell, heading, output))
        if cell.cell_type == "markdown":
            heading = _last_heading(cell.source) or heading
            if _TRY_THIS.match(cell.source):
                head, _, rest = cell.source.partition("\n")
                cell.source = f"{head}\n\n{TRY_OFFLINE}\n{rest}"
            cell.source, broken = rewrite_links(cell.source, pages)
            for target in broken:
                missing[target] = missing.get(target, 0) + 1
    if warn is not None:                   # each target once, however often the page links it
        for target, count in missing.items():
            times = f" ({count} links)" if count > 1 else ""
            warn(f"link to {target!r} has no handout page{times}")
    return errata


_AXES = re.compile(r"with (\d+) Axes")


def _last_heading(markdown: str) -> str:
    """The text of a Markdown cell's last heading, without markup ("" if it has none)."""
    from ..widgets import spoken_label

    found, in_fence = [], False
    for line in markdown.splitlines():
        if line.lstrip().startswith(("```", "~~~")):      # a "# comment" in code is no heading
            in_fence = not in_fence
        elif not in_fence and (m := _HEADING.match(line)):
            found.append(m["text"])
    if not found:
        return ""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", found[-1])       # [text](link) -> text
    return spoken_label(re.sub(r"<[^>]+>|[*`]", "", text))


def figure_alt(cell, heading: str, output=None) -> str:
    """A figure's text alternative on a handout page.

    The code cell's ``metadata["ctrlnb"]["alt"]``, if its author wrote one (the notebook's own
    metadata keeps ctrlnb's keys under ``"ctrlnb"`` too); otherwise the section it is
    in and its number of panels, which tells a screen reader what the figure is for (the
    figure itself says what it shows in its title).

    Examples
    --------
    >>> import nbformat
    >>> from ctrlnb.handouts.build import figure_alt
    >>> cell = nbformat.v4.new_code_cell("plot_response(res)")
    >>> out = {"data": {"text/plain": "<Figure size 900x500 with 2 Axes>"}}
    >>> figure_alt(cell, "The lecture's example", out)
    "Figure with 2 panels, in the section 'The lecture's example'"
    >>> cell.metadata["ctrlnb"] = {"alt": "x1 and x2 decaying to 0; u starts at -6"}
    >>> figure_alt(cell, "The lecture's example", out)
    'x1 and x2 decaying to 0; u starts at -6'
    """
    own = cell.get("metadata", {}).get("ctrlnb", {}).get("alt")
    if isinstance(own, str) and own.strip():
        return own.strip()
    plain = str((output or {}).get("data", {}).get("text/plain", ""))
    axes = _AXES.search(plain)
    panels = int(axes[1]) if axes else 0
    what = "Figure" if panels < 2 else f"Figure with {panels} panels"
    return f"{what}, in the section '{heading}'" if heading else what


def export_page(nb: nbformat.NotebookNode, workdir: str | Path, name: str,
                show_code: bool = False) -> str:
    """Convert a prepared notebook to one offline HTML page and return its text.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An executed notebook, after :func:`prepare_notebook`.
    workdir : path
        Folder relative image paths in Markdown are resolved against.
    name : str
        The notebook's name (the page title when the notebook has none).
    show_code : bool
        Keep the code cells (default: hide them, showing outputs only).
    """
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        template_name="handout",
        extra_template_basedirs=[str(TEMPLATES)],
        exclude_input=not show_code,
        exclude_input_prompt=not show_code,
        exclude_output_prompt=True,
        mathjax_url=MATHJAX_URL,
        require_js_url="",
        embed_images=True,
    )
    resources = {"metadata": {"path": str(workdir), "name": name}}
    body, _ = exporter.from_notebook_node(nb, resources=resources)
    return make_offline(inline_local_images(drop_idle_tab_stops(body), workdir))


#: nbconvert makes every cell's input and every output a Tab stop (tabindex="0"), so that a
#: scrolling one can be scrolled from the keyboard; on a handout they stood, hundreds of them,
#: between a keyboard user and the explorer's controls
_WRAPPERS = "div.jp-Cell-inputWrapper, div.jp-OutputArea-output"


def drop_idle_tab_stops(page: str) -> str:
    """Remove nbconvert's ``tabindex="0"`` from the cells' inputs and outputs that hold nothing
    that may scroll.

    Kept where there is preformatted text or a table (a code cell, printed arrays may be wider
    than a phone); Markdown text, an image or an offline explorer (whose controls are Tab
    stops of their own) has none.

    Examples
    --------
    >>> from ctrlnb.handouts.build import drop_idle_tab_stops
    >>> drop_idle_tab_stops('<div class="jp-Cell-inputWrapper" tabindex="0"><p>text</p></div>')
    '<div class="jp-Cell-inputWrapper"><p>text</p></div>'
    >>> drop_idle_tab_stops('<div class="jp-OutputArea-output" tabindex="0"><pre>[1 2]</pre></div>')
    '<div class="jp-OutputArea-output" tabindex="0"><pre>[1 2]</pre></div>'
    """
    from bs4 import BeautifulSoup

    # the parser nbconvert wrote the page with: writing it out again changes nothing else
    soup = BeautifulSoup(page, features="html.parser")
    idle = [div for div in soup.select(_WRAPPERS)
            if div.get("tabindex") == "0" and div.find(["pre", "table"]) is None]
    for div in idle:
        del div["tabindex"]
    return str(soup) if idle else page


_IMG_SRC = re.compile(r"(?P<pre><img\b[^>]*?\bsrc\s*=\s*(?P<q>[\"']))(?P<src>[^\"']+)(?P=q)",
                      re.IGNORECASE)


def inline_local_images(page: str, workdir: str | Path) -> str:
    """Replace ``<img src="relative/file">`` by a data URI when the file exists under workdir.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "dot.gif").write_bytes(b"GIF89a")
    >>> inline_local_images('<img alt="" src="dot.gif">', d)
    '<img alt="" src="data:image/gif;base64,R0lGODlh">'
    """
    workdir = Path(workdir)

    def sub(match: re.Match) -> str:
        src = html.unescape(match["src"])
        if src.startswith(("data:", "#", "//")) or _SCHEME.match(src):
            return match.group()
        file = (workdir / src.split("?", 1)[0].split("#", 1)[0]).resolve()
        if not file.is_file():
            return match.group()
        kind = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        data = base64.b64encode(file.read_bytes()).decode("ascii")
        return f"{match['pre']}data:{kind};base64,{data}{match['q']}"

    return _IMG_SRC.sub(sub, page)


# matplotlib's to_jshtml() links Font Awesome 4 from a CDN for its button icons; the pages drop
# that link and draw the icons with plain characters instead.
_FONT_AWESOME_LINK = re.compile(
    r"<link\b[^>]*\bhref\s*=\s*[\"'][^\"']*font-awesome[^\"']*[\"'][^>]*>", re.IGNORECASE)
_ANIMATION_ICONS = {
    "minus": "\u2212", "plus": "+", "fast-backward": "|\u25c0\u25c0", "step-backward": "|\u25c0",
    "play": "\u25b6", "pause": "\u275a\u275a", "step-forward": "\u25b6|",
    "fast-forward": "\u25b6\u25b6|",
}
_ANIMATION_CSS = (
    '<style type="text/css">/* ctrlnb: offline icons for matplotlib animation controls */\n'
    + "".join(f'.fa-{name}:before {{ content: "{glyph}"; }}\n'
              for name, glyph in _ANIMATION_ICONS.items())
    + ".fa { font-style: normal; font-family: sans-serif; }\n"
    ".fa-flip-horizontal { display: inline-block; transform: scaleX(-1); }\n"
    # on a phone the 374 px frame slider and the row of nine buttons ran past the screen's edge
    "/* narrow screens: the frame slider and the buttons fit the width */\n"
    ".animation { max-width: 100%; }\n"
    "input[type=range].anim-slider { max-width: 100%; box-sizing: border-box; }\n"
    ".anim-buttons { display: flex; flex-wrap: wrap; justify-content: center; gap: 4px; }\n"
    "</style>\n"
)


def make_offline(page: str) -> str:
    """Drop the CDN loads third-party outputs add, replacing what they provided.

    matplotlib's ``to_jshtml`` animation links Font Awesome from a CDN for the icons of its
    buttons; the link is removed and the icons are drawn with plain characters.

    Examples
    --------
    >>> page = ('<head></head><link rel="stylesheet" '
    ...         'href="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/font-awesome.min.css">'
    ...         '<button><i class="fa fa-play"></i></button>')
    >>> offline = make_offline(page)
    >>> find_remote_resources(page), find_remote_resources(offline)
    (['https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/font-awesome.min.css'], [])
    >>> '.fa-play:before' in offline
    True
    """
    page, removed = _FONT_AWESOME_LINK.subn("", page)
    if removed and "</head>" in page:
        page = page.replace("</head>", _ANIMATION_CSS + "</head>", 1)
    # its frame slider has no label a screen reader could read, its image nbconvert's "no
    # description"
    page = _ANIMATION_SLIDER.sub(r'\g<0> aria-label="animation frame"', page)
    return _ANIMATION_IMAGE.sub(r'\g<pre>alt="Animation: the buttons below play it, the slider '
                                r'picks a frame"', page)


_ANIMATION_SLIDER = re.compile(r'<input\b(?=[^>]*\bclass="anim-slider")(?![^>]*\baria-label)')
_ANIMATION_IMAGE = re.compile(r'(?P<pre><img\b[^>]*?)alt="No description has been provided for '
                              r'this image"(?=[^>]*\bid="_anim_img)')


_REMOTE = re.compile(
    r"<(?:script|img|iframe|audio|video|source|embed|track|input)\b[^>]*?\bsrc\s*=\s*[\"']?"
    r"(?P<a>(?:https?:)?//[^\"'\s>]+)"
    r"|<link\b[^>]*?\bhref\s*=\s*[\"']?(?P<b>(?:https?:)?//[^\"'\s>]+)"
    r"|<object\b[^>]*?\bdata\s*=\s*[\"']?(?P<c>(?:https?:)?//[^\"'\s>]+)"
    r"|url\(\s*[\"']?(?P<d>(?:https?:)?//[^\"')\s]+)"
    r"|@import\s+[\"'](?P<e>(?:https?:)?//[^\"']+)"
    r"|\bimport\(\s*[\"'](?P<f>(?:https?:)?//[^\"']+)",
    re.IGNORECASE,
)


def find_remote_resources(page: str) -> list[str]:
    """The remote URLs a page would load (scripts, styles, images, frames, fonts, imports).

    Plain hyperlinks (``<a href="https://...">``) are not loads and are not reported.

    Examples
    --------
    >>> find_remote_resources('<script src="https://cdn.example/require.js"></script>'
    ...                       '<a href="https://python-control.org">docs</a>')
    ['https://cdn.example/require.js']
    """
    page = _text_arg(page, "find_remote_resources: page")
    return [next(g for g in m.groups() if g) for m in _REMOTE.finditer(page)]


def copy_mathjax(dest: str | Path) -> Path:
    """Copy the MathJax 2.7 subset the pages use into ``dest`` (from jupyter_server_mathjax).

    Raises
    ------
    HandoutBuildError
        When jupyter_server_mathjax is not installed.
    """
    try:
        import jupyter_server_mathjax
    except ImportError as exc:  # pragma: no cover - the pinned environment has it
        raise HandoutBuildError(
            "the handouts bundle MathJax from the package jupyter_server_mathjax, which is not "
            "installed; install it (it is in environment.txt) and rebuild"
        ) from exc
    source = Path(jupyter_server_mathjax.__file__).parent / "static"
    dest = Path(dest)
    for item in MATHJAX_FILES:
        src = source / item
        if src.is_dir():
            shutil.copytree(src, dest / item, ignore=shutil.ignore_patterns(*MATHJAX_SKIP))
        else:
            (dest / item).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / item)
    return dest


def _render_inline(markdown: str) -> str:
    from nbconvert.filters.markdown_mistune import markdown2html_mistune

    if not markdown:
        return ""
    rendered = markdown2html_mistune(markdown).strip()
    match = re.fullmatch(r"<p>(.*)</p>", rendered, re.DOTALL)
    return match.group(1) if match else rendered


def write_index(folder: str | Path, pages: list[PageReport]) -> Path:
    """Write ``index.html``: one line per page and the table of errata."""
    import jinja2

    from .. import __version__

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=False)
    template = env.get_template("handouts_index.html.j2")
    items = [
        {"href": html.escape(p.page), "title_html": _render_inline(p.title),
         "summary_html": _render_inline(p.summary)}
        for p in pages
    ]
    errata = [
        {"href": html.escape(f"{p.page}#{e.anchor}"), "anchor": f"index-{e.anchor}-{p.page[:2]}",
         "number": html.escape(e.number), "title_html": _render_inline(e.title) or "&mdash;",
         "notes_html": _render_inline(e.notes) or "&mdash;",
         "correct_html": _render_inline(e.correct) or "&mdash;",
         "page_title_html": _render_inline(p.title)}
        for p, e in ((p, e) for p in pages for e in p.errata)
    ]
    text = template.render(
        title="ctrlnb handouts",
        intro="The course notebooks as offline pages: state-space control (MEC 560) and "
              "trajectory tracking for a two-link manipulator (RBE502).",
        pages=items, errata=errata, version=__version__, resources={"mathjax_url": MATHJAX_URL},
    )
    path = Path(folder) / "index.html"
    path.write_text(text, encoding="utf-8")
    return path


#: Written into every handouts folder: the build replaces only folders that carry it (or that
#: hold nothing but pages and MathJax, as builds before the marker did).
MARKER = ".ctrlnb-handouts"


def _check_target(target: Path, notebooks: Path) -> None:
    """Refuse a target the build must not replace: the notebooks' folder, a folder holding it
    or held by it, or an existing folder with files that are not handouts."""
    nb = notebooks.resolve()
    if target == nb or nb.is_relative_to(target) or target.is_relative_to(nb):
        raise HandoutBuildError(
            f"the handouts folder {str(target)!r} must be a folder of its own, outside the "
            f"notebooks folder {str(nb)!r} (the build replaces the whole handouts folder); "
            "e.g. build/handouts")
    if target.exists():
        if not target.is_dir():
            raise HandoutBuildError(f"{str(target)!r} is a file, not a folder; choose a folder "
                                    "for the handouts, e.g. build/handouts")
        def handout(entry: Path) -> bool:
            return (entry.is_file() and entry.suffix == ".html") or (
                entry.is_dir() and entry.name == "mathjax")

        others = [e.name for e in target.iterdir() if not handout(e)]
        if others and not (target / MARKER).exists():
            other = others[0]
            raise HandoutBuildError(
                f"{str(target)!r} exists and holds files that are not handouts (e.g. "
                f"{other!r}); the build replaces the whole folder, so choose a new or empty "
                "folder, e.g. build/handouts")


def swap_into_place(built: str | Path, target: str | Path) -> None:
    """Replace ``target`` by the folder ``built`` (same parent), keeping the old one until done.

    The old folder is renamed aside, the new one renamed into place, and only then is the old
    one removed, so at every moment ``target`` is either the previous or the new handouts.
    """
    built, target = Path(built), Path(target)
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
        old.rmdir()
        target.rename(old)
    try:
        built.rename(target)
    except OSError:
        if old is not None:
            old.rename(target)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


# --------------------------------------------------------------------------------------------
# The build
# --------------------------------------------------------------------------------------------


async def _execute_all(paths: list[Path], workdir: Path, timeout: int, kernel_name: str,
                       env: dict[str, str], jobs: int,
                       progress: Callable[[str], None]) -> list:
    gate = asyncio.Semaphore(max(1, jobs))
    done = 0

    async def one(path: Path):
        nonlocal done
        async with gate:
            progress(f"  executing {path.name} ...")
            start = time.perf_counter()
            try:
                nb = await _execute_async(workdir / path.name, workdir, timeout, kernel_name,
                                          env)
            except BaseException:
                done += 1
                progress(f"[{done}/{len(paths)}] {path.name} FAILED")
                raise
            done += 1
            seconds = time.perf_counter() - start
            progress(f"[{done}/{len(paths)}] {path.name} executed in {seconds:.1f} s")
            return nb, seconds

    return await asyncio.gather(*(one(p) for p in paths), return_exceptions=True)


@explains_bad_calls
def build_handouts(target: str | Path = "build/handouts", notebooks: str | Path = "notebooks",
                   *, show_code: bool = False, timeout: int = 600, kernel_name: str = "python3",
                   jobs: int | None = None, max_page_bytes: int | None = DEFAULT_MAX_PAGE_BYTES,
                   progress: Callable[[str], None] | None = print) -> BuildReport:
    """Build the offline handouts of every notebook in ``notebooks`` into ``target``.

    Parameters
    ----------
    target : path
        Output folder; replaced as a whole only when every page built (the previous handouts
        stay intact otherwise).
    notebooks : path
        Folder of ``NN-title.ipynb`` notebooks; never modified (copies are executed).
    show_code : bool
        Keep the code cells on the pages (default: hidden).
    timeout : int
        Per-cell timeout in seconds.
    kernel_name : str
        Jupyter kernel to execute with.
    jobs : int, optional
        Notebooks executed at once (default: 2, or 1 on a single-core machine).
    max_page_bytes : int or None
        A page above this size fails the build (default 5 MB); None disables the check.
    progress : callable or None
        Called with one line per step (default: print).

    Returns
    -------
    BuildReport

    Raises
    ------
    HandoutBuildError
        No notebook found, a cell failed (named with notebook and cell), a page refers to a
        remote resource, or a page is too large; before anything runs: a bad argument, or a
        ``target`` the build must not replace (the notebooks folder, one holding it or inside
        it, or an existing folder with files that are not handouts).
    """
    from ..widgets.offline import size_text

    if progress is not None and not callable(progress):
        raise HandoutBuildError(f"progress must be a function of one line of text (e.g. print) "
                                f"or None; got {progress!r}")
    try:
        target = _path_arg(target, "target (the handouts folder)", "build/handouts")
        notebooks = _path_arg(notebooks, "notebooks (the notebooks folder)")
        timeout = positive_scalar(timeout, "timeout (seconds per cell)")
        if jobs is not None:
            jobs = whole_number(jobs, "jobs (notebooks run at once)", minimum=1)
        if max_page_bytes is not None:
            max_page_bytes = positive_scalar(max_page_bytes, "max_page_bytes")
    except ControlInputError as err:
        raise HandoutBuildError(str(err)) from None
    say = progress or (lambda _line: None)
    start = time.perf_counter()
    target = target.resolve()
    paths = find_notebooks(notebooks)
    if not paths:
        raise HandoutBuildError(
            f"no notebooks found in {str(notebooks)!r}: expected files like 02-regulator.ipynb; "
            f"pass the notebooks folder with --notebooks"
        )
    _check_target(target, notebooks)
    jobs = min(2, os.cpu_count() or 1) if jobs is None else jobs
    env = kernel_env({**os.environ, "CTRLNB_HANDOUT": "1"})
    pages_set = {page_name(p) for p in paths}
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.new-", dir=target.parent))
    staging.chmod(0o755)  # mkdtemp makes it private; the handouts are for everyone to read
    say(f"handouts: {len(paths)} notebook(s) from {notebooks} -> {target}")
    try:
        with tempfile.TemporaryDirectory(prefix="ctrlnb-handouts-") as scratch:
            workdir = Path(scratch) / "notebooks"
            shutil.copytree(notebooks, workdir,
                            ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
            results = _run(lambda: _execute_all(paths, workdir, timeout, kernel_name, env, jobs,
                                                say))
            failures = [r for r in results if isinstance(r, BaseException)]
            if failures:
                for failure in failures[1:]:
                    say(f"also failed: {failure}")
                if isinstance(failures[0], HandoutBuildError):
                    raise failures[0]
                raise HandoutBuildError(f"execution failed: {failures[0]}") from failures[0]
            reports = []
            for path, (nb, seconds) in zip(paths, results, strict=True):
                page = page_name(path)
                title, summary = notebook_summary(nb, fallback_title=path.stem)
                errata = prepare_notebook(nb, pages_set,
                                          warn=lambda m, n=path.name: say(f"warning: {n}: {m}"))
                text = export_page(nb, workdir, path.stem, show_code=show_code)
                remote = find_remote_resources(text)
                if remote:
                    raise HandoutBuildError(
                        f"{page} would load {len(remote)} remote resource(s), e.g. "
                        f"{remote[0]!r}; the handouts must work offline: embed it or drop it"
                    )
                data = text.encode("utf-8")
                (staging / page).write_bytes(data)
                reports.append(PageReport(path.name, page, title, summary, len(data), seconds,
                                          tuple(errata)))
                count = f"{len(errata)} erratum" if len(errata) == 1 else f"{len(errata)} errata"
                say(f"  wrote {page}: {size_text(len(data))}, {count}")
            too_big = [r for r in reports if max_page_bytes and r.nbytes > max_page_bytes]
            if too_big:
                names = ", ".join(f"{r.page} ({size_text(r.nbytes)})" for r in too_big)
                raise HandoutBuildError(
                    f"page(s) over the {size_text(max_page_bytes)} limit: {names}; render "
                    f"fewer explorer frames or smaller figures (the previous handouts are kept)"
                )
        copy_mathjax(staging / "mathjax")
        write_index(staging, reports)
        (staging / MARKER).write_text("Built by ctrlnb.handouts; the next build replaces this "
                                      "folder.\n")
        swap_into_place(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    report = BuildReport(target, reports, time.perf_counter() - start)
    say(f"handouts: {len(reports)} page(s) and index.html in {report.seconds:.1f} s -> {target}")
    return report

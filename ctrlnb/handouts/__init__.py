"""Offline HTML handouts of the course notebooks: ``python -m ctrlnb.handouts build/handouts``.

``make handouts`` executes a fresh copy of every notebook in ``notebooks/`` (the originals are
never modified) with ``CTRLNB_HANDOUT=1`` in the kernel's environment, so each
:class:`ctrlnb.widgets.Explorer` emits a self-contained slider control with pre-rendered frames
instead of a live widget. It then writes ``build/handouts/index.html`` and one page per notebook
(``NN-title.html``) that open anywhere without a network or a kernel:

- MathJax 2.7 is bundled in ``build/handouts/mathjax/`` (copied from the package
  ``jupyter_server_mathjax``); require.js, the widget manager and mermaid.js are not loaded;
  every image is embedded as a data URI. A page that would still load a remote resource fails
  the build.
- Code cells are hidden; ``--show-code`` keeps them.
- Links between notebooks work between the pages: ``NN-title.ipynb`` becomes ``NN-title.html``
  and the index link (``00-index.ipynb``, ``../README.md``, ``README.md`` or ``index.ipynb``)
  becomes ``index.html``.
- A page over 5 MB fails the build (``--max-page-mb`` changes the limit): the remedy is fewer
  explorer frames or smaller figures, and it is better found at build time than by a student.
- The build is written to a temporary folder beside the target and swapped in only when every
  page is done, so a failing notebook (named with its cell's index and first line) leaves the
  previous handouts intact. Two notebooks execute at once (``--jobs``).

Conventions the notebooks follow
--------------------------------
**Index line.** The index lists each notebook with its title and summary. The title is the
first Markdown heading; the summary is the first sentence of the first ordinary paragraph
(headings, the navigation line of links, blockquotes, lists, tables and HTML are skipped).
Notebook metadata overrides either::

    "metadata": {"ctrlnb": {"title": "2. The regulator",
                            "summary": "Pole placement with Ackermann's formula."}}

**Errata.** Each erratum of the lecture notes is a Markdown blockquote of this shape, in its own
Markdown cell, directly before the code cell that demonstrates it::

    > **Erratum 1.2 — Discrete-time stability.** One or more sentences of explanation.
    > *Notes:* the system is stable when $\\mathrm{Re}(\\lambda_i) < 0$.
    > *Correct:* $x[k+1] = A x[k]$ is stable when $|\\lambda_i| < 1$ for every eigenvalue.

``N.M`` is the notebook number and the erratum's number within it; the dash may be an em dash,
an en dash, a hyphen or a colon, and the final period may sit inside or outside the bold. The
field labels ``*Notes:*`` (also ``*The notes:*``, ``**Notes:**``, ``*Notes (as OCR'd):*``) and
``*Correct:*`` (also ``*Correction:*``) each start a line of the quote; a field continues on the
following lines up to the next label or an empty ``>`` line, after which the box may go on with
more explanation (not copied to the index). Both fields are optional (the index shows a dash).
Alternatively an HTML element with class ``erratum`` holding the same text is recognised::

    <div class="erratum"><strong>Erratum 4.1 — The augmented matrix.</strong>
    <em>Notes:</em> ... <em>Correct:</em> ...</div>

The builder gives each erratum the anchor ``erratum-N-M`` on its page, and ``index.html`` lists
every erratum (number, title, what the notes say, the correction) with a link to
``NN-title.html#erratum-N-M``.

Examples
--------
>>> from ctrlnb.handouts import page_name, rewrite_links
>>> page_name("notebooks/08-two-link-tracking.ipynb")
'08-two-link-tracking.html'
>>> rewrite_links("[index](../README.md)", [])[0]
'[index](index.html)'
"""

from .build import (
    DEFAULT_MAX_PAGE_BYTES,
    BuildReport,
    Erratum,
    HandoutBuildError,
    PageReport,
    add_erratum_anchors,
    build_handouts,
    find_notebooks,
    find_remote_resources,
    notebook_summary,
    page_name,
    parse_errata,
    rewrite_links,
)

__all__ = [
    "DEFAULT_MAX_PAGE_BYTES",
    "BuildReport",
    "Erratum",
    "HandoutBuildError",
    "PageReport",
    "add_erratum_anchors",
    "build_handouts",
    "find_notebooks",
    "find_remote_resources",
    "notebook_summary",
    "page_name",
    "parse_errata",
    "rewrite_links",
]

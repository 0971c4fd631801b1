"""The checks of the numbers the notebooks' Markdown cells state: one module per notebook
(``nb01.py`` for ``01-controllability.ipynb``), run by ``tests/test_markdown_numbers.py``.

A check is a function of ``(md, ns)``, registered with ``@check("<prefix>-<cell id>")``:
``md`` is the cell's :class:`~notebook_claims.Markdown` (its claims), ``ns`` the notebook's
variables once the code under the cell has run
(:meth:`notebook_claims.NotebookRun.namespace_under`). The rules are in the Notes of
``tests/test_markdown_numbers.py``.
"""

from __future__ import annotations

import numpy as np
from notebook_claims import check_registry

#: The check of each Markdown cell, ``(md, ns) -> None``, registered with ``@check(key)``.
CHECKS, check = check_registry()
#: The check of the numbers in each code cell's comments, ``(md, ns) -> None``, registered with
#: ``@comments("<prefix>-<code cell id>")``; ``ns`` holds the variables after that cell ran.
COMMENT_CHECKS, comments = check_registry()


def matlab_grid(md, phrase: str, t) -> None:
    """A MATLAB range ``start:step:end`` the text states (the notes' ``Tspan = 0:0.1:5``), with
    its three numbers in braces, against the samples ``t`` of a run: the first sample, every
    step and the last sample."""
    t = np.asarray(t, dtype=float)
    steps = np.diff(t)
    md.design(phrase, [t[0], steps.min(), t[-1]])
    md.design(phrase, [t[0], steps.max(), t[-1]])

"""The checks of the numbers the notebooks' Markdown cells state: one module per notebook
(``nb01.py`` for ``01-controllability.ipynb``), run by ``tests/test_markdown_numbers.py``.

A check is a function of ``(md, ns)``, registered with ``@check("<prefix>-<cell id>")``:
``md`` is the cell's :class:`~notebook_claims.Markdown` (its claims), ``ns`` the notebook's
variables once the code under the cell has run
(:meth:`notebook_claims.NotebookRun.namespace_under`). The rules are in the Notes of
``tests/test_markdown_numbers.py``.
"""

from __future__ import annotations

from notebook_claims import check_registry

#: The check of each Markdown cell, ``(md, ns) -> None``, registered with ``@check(key)``.
CHECKS, check = check_registry()

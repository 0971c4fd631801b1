"""Maintenance tools for the course repository (not needed by students)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

__all__ = ["kernel_env"]


def kernel_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment for a notebook kernel that imports the same ctrlnb as this process.

    A kernel runs in the notebook's folder, so it imports whichever ctrlnb its interpreter's
    site-packages name. In a copied checkout (a virtual environment installed elsewhere in
    editable mode) that is another folder's ctrlnb, and a new function "does not exist". When
    this process's ``ctrlnb`` is a checkout's (its folder holds ``pyproject.toml``), that folder
    goes first on ``PYTHONPATH``, so that :mod:`ctrlnb.tools.execute`, the handouts and the
    benchmarks run the notebooks on the package beside them (``conftest.py`` does the same for
    nbval and the browser tests). An installed ctrlnb (in site-packages) changes nothing: its
    folder on ``PYTHONPATH`` would put site-packages ahead of the standard library.

    Parameters
    ----------
    base : mapping, optional
        The environment to extend (default: this process's, ``os.environ``).

    Returns
    -------
    dict
        A copy of ``base``, with ``PYTHONPATH`` starting with the checkout's folder.

    Examples
    --------
    >>> from pathlib import Path
    >>> import ctrlnb
    >>> from ctrlnb.tools import kernel_env
    >>> env = kernel_env({"PYTHONPATH": "/elsewhere"})
    >>> first, rest = env["PYTHONPATH"].split(os.pathsep, 1)
    >>> Path(first) == Path(ctrlnb.__file__).resolve().parents[1], rest
    (True, '/elsewhere')
    """
    env = dict(os.environ if base is None else base)
    checkout = Path(__file__).resolve().parents[2]
    if not (checkout / "pyproject.toml").is_file():
        return env
    here = str(checkout)
    rest = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and p != here]
    env["PYTHONPATH"] = os.pathsep.join([here, *rest])
    return env

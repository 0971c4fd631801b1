"""Re-execute notebooks cleanly, in place, so committed outputs are reproducible.

Usage::

    python -m ctrlnb.tools.execute notebooks/*.ipynb

Each notebook has its outputs and execution counts cleared, is run top to bottom in a fresh
kernel with the working directory set to its own folder, and is written back. A failing cell
stops with the notebook's name and the cell number.

Re-executing an unchanged notebook writes the same file (see :func:`normalize`): widget state is
not stored, so a widget's output keeps only its text (a view of a model that is not saved would
show an error when the notebook is opened); consecutive chunks of one stream are joined; and
an animation's random element ids become ids derived from the cell's position.
"""

from __future__ import annotations

import argparse
import hashlib
import re
import sys
import time
from pathlib import Path

import nbformat
import zmq
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError
from traitlets.config import Config

from . import kernel_env

__all__ = ["clean", "execute_notebook", "main", "normalize"]

# Encrypt the kernel's messages (CurveZMQ) when pyzmq and the kernelspec support it, as
# ipykernel asks: otherwise every kernel start warns "Kernel is running over TCP without
# encryption". "auto" falls back to plain TCP where curve is missing.
_KERNEL_CONFIG = Config()
if zmq.has("curve"):
    _KERNEL_CONFIG.KernelManager.transport_encryption = "auto"


def clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Clear outputs, execution counts and volatile metadata from a notebook, in place.

    Examples
    --------
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
    >>> nb.cells[0].outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "2"})]
    >>> len(clean(nb).cells[0].outputs)
    0
    """
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            cell.metadata.pop("execution", None)
    return nb


def execute_notebook(path: Path, timeout: int = 600, kernel_name: str = "python3") -> float:
    """Execute one notebook in place and return the elapsed time in seconds."""
    path = Path(path)
    nb = clean(nbformat.read(path, as_version=4))
    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name, config=_KERNEL_CONFIG,
                            resources={"metadata": {"path": str(path.parent.resolve())}})
    start = time.perf_counter()
    client.execute(env=kernel_env())       # the kernel imports this ctrlnb, not another copy's
    elapsed = time.perf_counter() - start
    nbformat.write(normalize(nb, path.name), path)
    return elapsed


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
# matplotlib's to_jshtml names its elements "anim" + uuid4().hex (and "_anim_img" + ..., etc.)
_ANIMATION_ID = re.compile(r"(?<=anim)[0-9a-f]{32}")


def normalize(nb: nbformat.NotebookNode, name: str = "") -> nbformat.NotebookNode:
    """Make an executed notebook's outputs reproducible, in place; return it.

    Drops widget state and widget views (keeping each widget output's text), joins consecutive
    chunks of the same stream, and replaces the random ids of matplotlib animations with ids
    derived from ``name``, the cell's index and the animation's order in it (unique on a page).

    Examples
    --------
    >>> cell = nbformat.v4.new_code_cell("print('a'); print('b')")
    >>> cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="a\\n"),
    ...                 nbformat.v4.new_output("stream", name="stdout", text="b\\n"),
    ...                 nbformat.v4.new_output("display_data", {
    ...                     WIDGET_VIEW: {"model_id": "f00"}, "text/plain": "<Explorer>"})]
    >>> out = normalize(nbformat.v4.new_notebook(cells=[cell])).cells[0].outputs
    >>> [o.get("text") or dict(o.data) for o in out]
    ['a\\nb\\n', {'text/plain': '<Explorer>'}]
    """
    nb.metadata.pop("widgets", None)
    for index, cell in enumerate(nb.cells):
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        outputs = []
        for out in cell.outputs:
            data = out.get("data", {})
            if WIDGET_VIEW in data:
                data.pop(WIDGET_VIEW)
                if not data:
                    continue
            previous = outputs[-1] if outputs else None
            if (out.output_type == "stream" and previous is not None
                    and previous.output_type == "stream" and previous.name == out.name):
                previous.text += out.text
                continue
            outputs.append(out)
        cell.outputs = outputs
        _renumber_animations(cell, f"{name}:{index}")
    return nb


def _renumber_animations(cell: nbformat.NotebookNode, key: str) -> None:
    count = 0  # animations so far in this cell, over all its outputs
    for out in cell.outputs:
        html = out.get("data", {}).get("text/html")
        if not isinstance(html, str):
            continue
        for old in dict.fromkeys(_ANIMATION_ID.findall(html)):
            new = hashlib.sha1(f"{key}:{count}".encode()).hexdigest()[:32]
            html = html.replace(old, new)
            count += 1
        out.data["text/html"] = html


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point: execute every notebook given, report progress."""
    parser = argparse.ArgumentParser(prog="python -m ctrlnb.tools.execute",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--timeout", type=int, default=600, help="per-cell timeout (s)")
    args = parser.parse_args(argv)
    for i, path in enumerate(sorted(args.notebooks), 1):
        print(f"[{i}/{len(args.notebooks)}] {path} ...", end=" ", flush=True)
        try:
            elapsed = execute_notebook(path, timeout=args.timeout)
        except CellExecutionError as exc:
            print("FAILED")
            print(f"{path}: a cell raised an error:\n{exc}", file=sys.stderr)
            return 1
        print(f"{elapsed:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

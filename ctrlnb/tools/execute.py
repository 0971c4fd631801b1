"""Re-execute notebooks cleanly, in place, so committed outputs are reproducible.

Usage::

    python -m ctrlnb.tools.execute notebooks/*.ipynb

Each notebook has its outputs and execution counts cleared, is run top to bottom in a fresh
kernel with the working directory set to its own folder, and is written back. Widget state is
not stored (it is volatile and would make diffs noisy). A failing cell stops with the notebook's
name and the cell number.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

__all__ = ["clean", "execute_notebook", "main"]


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
    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(path.parent.resolve())}})
    start = time.perf_counter()
    client.execute()
    elapsed = time.perf_counter() - start
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    nbformat.write(nb, path)
    return elapsed


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point: execute every notebook given, report progress."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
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

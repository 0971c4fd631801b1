"""Command line: ``python -m ctrlnb.handouts [TARGET] [--notebooks DIR] [--show-code]
[--timeout S] [--jobs N] [--max-page-mb MB]``.

Builds the offline handouts (see :mod:`ctrlnb.handouts`); exits with status 1 and a message
naming the notebook and cell when the build fails, leaving the previous handouts in place.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .build import DEFAULT_MAX_PAGE_BYTES, HandoutBuildError, build_handouts


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, build the handouts and print a table of the pages.

    Examples
    --------
    A missing notebooks folder is reported on stderr and gives exit status 1:

    >>> main(["build/handouts", "--notebooks", "no-such-folder"])
    1
    """
    parser = argparse.ArgumentParser(
        prog="python -m ctrlnb.handouts",
        description="Build offline HTML handouts (index.html + one page per notebook).",
    )
    parser.add_argument("target", nargs="?", type=Path, default=Path("build/handouts"),
                        help="output folder (default: build/handouts)")
    parser.add_argument("--notebooks", type=Path, default=Path("notebooks"),
                        help="folder of NN-title.ipynb notebooks (default: notebooks)")
    parser.add_argument("--show-code", action="store_true",
                        help="keep the code cells on the pages (default: hide them)")
    parser.add_argument("--timeout", type=int, default=600, help="per-cell timeout in seconds")
    parser.add_argument("--jobs", type=int, default=None,
                        help="notebooks executed at once (default: 2, 1 on one core)")
    parser.add_argument("--max-page-mb", type=float, default=DEFAULT_MAX_PAGE_BYTES / 1e6,
                        help="fail when a page exceeds this many MB (default: 5; 0 disables)")
    args = parser.parse_args(argv)
    limit = int(args.max_page_mb * 1e6) or None
    try:
        report = build_handouts(args.target, args.notebooks, show_code=args.show_code,
                                timeout=args.timeout, jobs=args.jobs, max_page_bytes=limit)
    except HandoutBuildError as exc:
        print(f"handouts: FAILED: {exc}", file=sys.stderr)
        return 1
    width = max(len(p.page) for p in report.pages)
    for page in report.pages:
        print(f"  {page.page:<{width}}  {page.nbytes / 1e6:6.2f} MB  {page.seconds:6.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Run every benchmark module and write ``benchmarks/results.md``.

Each ``benchmarks/bench_<topic>.py`` defines ``run(quick: bool = False) -> str`` returning a
Markdown section. Timings are medians of repeats on a shared machine: compare the ratios, which
come from one run, rather than the absolute seconds.

Usage::

    python -m benchmarks            # all benchmarks, full repeats
    python -m benchmarks --quick    # fewer repeats (a smoke run), into results-quick.md
    python -m benchmarks acker arm  # only some
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import os
import platform
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _modules(selected: list[str]) -> list[str]:
    names = sorted(p.stem for p in HERE.glob("bench_*.py"))
    if selected:
        wanted = {f"bench_{s}" if not s.startswith("bench_") else s for s in selected}
        unknown = wanted - set(names)
        if unknown:
            raise SystemExit(f"unknown benchmark(s) {sorted(unknown)}; available: {names}")
        names = [n for n in names if n in wanted]
    return names


def _environment() -> str:
    import control
    import numpy
    import scipy
    import sympy

    return (f"Python {platform.python_version()}, numpy {numpy.__version__}, "
            f"scipy {scipy.__version__}, control {control.__version__}, "
            f"sympy {sympy.__version__}; {os.cpu_count()} CPUs, {platform.machine()}")


def output_path(quick: bool, output: Path | None = None) -> Path:
    """Where the results go: ``output`` if given, else ``results.md``, or for a quick run
    ``results-quick.md`` (not tracked), so a smoke run never replaces the committed figures
    that the README's table must match (``tests/test_readme_benchmarks.py``).
    """
    if output is not None:
        return output
    return HERE / ("results-quick.md" if quick else "results.md")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Run ctrlnb's benchmarks.")
    parser.add_argument("only", nargs="*", help="benchmark names (e.g. acker arm)")
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--output", type=Path, default=None,
                        help="default: benchmarks/results.md (results-quick.md with --quick)")
    args = parser.parse_args(argv)
    # Measure the defaults: a CTRLNB_PIXEL_RATIO exported for JupyterLab would otherwise reach
    # every explorer and kernel started here (the sharpness table sets its own).
    os.environ.pop("CTRLNB_PIXEL_RATIO", None)

    sections, failed = [], []
    for name in _modules(args.only):
        print(f"== {name}", flush=True)
        start = time.perf_counter()
        try:
            section = importlib.import_module(f"benchmarks.{name}").run(quick=args.quick)
        except Exception:  # a broken benchmark is reported, the others still run
            failed.append(name)
            section = f"## {name}\n\nFAILED:\n\n```\n{traceback.format_exc()}```\n"
        print(section)
        print(f"({name}: {time.perf_counter() - start:.1f} s)\n", flush=True)
        sections.append(section.strip() + "\n")

    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    header = (f"# ctrlnb benchmark results\n\nWritten by `make bench` on {stamp}"
              f"{' (quick run)' if args.quick else ''}. {_environment()}.\n"
              "Times are medians of repeats; ratios compare runs made side by side in this "
              "one invocation.\n")
    if not args.only:
        output = output_path(args.quick, args.output)
        output.write_text(header + "\n" + "\n".join(sections))
        print(f"wrote {output}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

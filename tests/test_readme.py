"""The README's Python examples run as printed: each ``print(...)  # value`` line prints
exactly the text of its comment, so the README cannot drift from ctrlnb."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def _expected(source: str) -> list[str]:
    """The comments of the print lines: what each should print."""
    return [line.split("#", 1)[1].strip()
            for line in source.splitlines() if line.startswith("print(") and "#" in line]


def test_the_readme_has_examples():
    assert len(BLOCKS) >= 2 and all(_expected(b) for b in BLOCKS)


@pytest.mark.parametrize("source", BLOCKS, ids=[f"block{k + 1}" for k in range(len(BLOCKS))])
def test_a_readme_example_prints_what_its_comments_say(source):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(source, str(README), "exec"), {})
    assert out.getvalue().splitlines() == _expected(source)

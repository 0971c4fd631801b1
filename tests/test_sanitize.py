"""The nbval sanitizer (tests/sanitize.cfg) hides what differs from machine to machine, no more.

A committed output is compared with a fresh run's character for character, so a number at the
level of rounding (a residual of 5e-14 printed as a check) would fail on a machine whose BLAS
kernels round differently. The sanitizer replaces such numbers, memory addresses, figure sizes
and elapsed times; every other number is still compared.
"""

from __future__ import annotations

import configparser
import re
from pathlib import Path

import pytest

CFG = Path(__file__).resolve().parent / "sanitize.cfg"


def sanitize(text: str) -> str:
    """Apply every regex/replace section of sanitize.cfg, in order, as nbval does."""
    parser = configparser.ConfigParser()
    parser.read(CFG)
    for section in parser.sections():
        text = re.sub(parser[section]["regex"], parser[section]["replace"], text)
    return text


@pytest.mark.parametrize("text, expected", [
    ("offset -1.1e-15", "offset ROUNDING"),
    ("max |e1| over the last 3 periods: 4.9e-14 (predicted", "max |e1| over the last 3 periods: "
     "ROUNDING (predicted"),
    ("= 2.2e-16", "= ROUNDING"),
    ("predicted amplitude 3.7e-16\n", "predicted amplitude ROUNDING\n"),
    ("1e-300", "ROUNDING"),
    ("<Figure size 700x300 with 2 Axes>", "<Figure>"),
    ("at 0x7f5b597389a0>", "at 0xADDRESS>"),
])
def test_machine_dependent_text_is_replaced(text, expected):
    assert sanitize(text) == expected


@pytest.mark.parametrize("text", [
    "|e(10)| < 1e-12: True",            # a bound the notebook states, not a rounding residual
    "2.6e-09", "3.1e-05", "1.2e-12", "x1 settles at 0.5", "K = [[3. 3.]]",
    "1.5e-130x",                        # not a number on its own
])
def test_other_numbers_are_still_compared(text):
    assert sanitize(text) == text

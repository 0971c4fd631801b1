"""Every public docstring example runs on its own, as a student pasting it into a notebook would
run it: with empty globals, so each example imports what it uses (doctest itself would lend it
the module's names)."""

from __future__ import annotations

import doctest
import importlib
import io
import pkgutil
import re

import matplotlib
import pytest

import ctrlnb

matplotlib.use("Agg")

# the handout builder and the notebook executor start kernels and browsers in their examples'
# neighbourhood; their examples are run by `pytest --doctest-modules` as usual
SKIP = ("ctrlnb.handouts", "ctrlnb.tools")


def _public_examples():
    finder = doctest.DocTestFinder()
    for info in pkgutil.walk_packages(ctrlnb.__path__, "ctrlnb."):
        if info.name.startswith(SKIP):
            continue
        module = importlib.import_module(info.name)
        for test in finder.find(module):
            if test.examples and not any(p.startswith("_") for p in test.name.split(".")[2:]):
                yield test


EXAMPLES = {t.name: t for t in _public_examples()}


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_imports_what_it_uses(name):
    test = EXAMPLES[name]
    alone = doctest.DocTest(test.examples, {}, test.name, test.filename, test.lineno,
                            test.docstring)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = io.StringIO()
    runner.run(alone, out=out.write)
    missing = sorted(set(re.findall(r"NameError: name '(\w+)' is not defined", out.getvalue())))
    assert not missing, f"{name} uses {missing} without importing them"

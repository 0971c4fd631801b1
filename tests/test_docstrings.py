"""The docstrings say what the code takes: a Parameters section lists the signature's parameters,
in its order, and the functions and classes students call (ctrlnb, ctrlnb.arm, ctrlnb.symbolic)
have one. help() and Jupyter's Shift-Tab show these sections, so a missing or reordered entry
misleads (a review found a parameter documented in another function, and one out of order)."""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

#: The modules whose ``__all__`` is public (the handouts' and tools' internals aside).
MODULES = ["ctrlnb", "ctrlnb.arm", "ctrlnb.symbolic", "ctrlnb.explorers", "ctrlnb.widgets",
           "ctrlnb.plotting", "ctrlnb.frequency", "ctrlnb.antiwindup", "ctrlnb.energy",
           "ctrlnb.tracking", "ctrlnb.simulate", "ctrlnb.placement", "ctrlnb.controllability",
           "ctrlnb.discrete", "ctrlnb.references"]

#: What a student calls: each of these needs a Parameters (or, for a dataclass, Attributes)
#: section whenever it takes an argument.
STUDENT_API = ["ctrlnb", "ctrlnb.arm", "ctrlnb.symbolic"]


def sections(doc: str) -> dict[str, list[str]]:
    """numpydoc sections of ``doc``: heading -> its lines (dedented)."""
    lines = inspect.cleandoc(doc).splitlines()
    found, current = {}, None
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and line.strip() and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            current = line.strip()
            found[current] = []
        elif current is not None and not re.fullmatch(r"-{3,}", line.strip()):
            found[current].append(line)
    return found


def documented(lines: list[str]) -> list[str]:
    """The parameter names of a Parameters section (``a, b : type`` names two)."""
    names = []
    for line in lines:
        if line.strip() and not line.startswith(" "):
            head = line.split(" : ")[0].rstrip(" :")
            names += [n.strip().lstrip("*") for n in head.split(",")]
    return names


def _public(modules):
    seen = set()
    for module_name in modules:
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            seen.add(id(obj))
            yield f"{module_name}.{name}", obj
            if inspect.isclass(obj):
                for attr, value in vars(obj).items():
                    func = getattr(value, "__func__", value)        # classmethod, staticmethod
                    if (not attr.startswith("_") or attr == "__call__") and \
                            inspect.isfunction(func) and id(func) not in seen:
                        seen.add(id(func))
                        yield f"{module_name}.{name}.{attr}", func


def _parameters(obj) -> list[str]:
    return [p for p in inspect.signature(obj).parameters if p not in ("self", "cls")]


WITH_SECTION = [(name, obj) for name, obj in _public(MODULES)
                if obj.__doc__ and "Parameters" in sections(obj.__doc__)]


@pytest.mark.parametrize(("name", "obj"), WITH_SECTION, ids=[n for n, _ in WITH_SECTION])
def test_a_parameters_section_lists_the_signature_in_order(name, obj):
    assert documented(sections(obj.__doc__)["Parameters"]) == _parameters(obj), name


STUDENT_CALLS = [(name, obj) for name, obj in _public(STUDENT_API)
                 if name.count(".") <= (2 if name.startswith("ctrlnb.") else 1)
                 and not (inspect.isclass(obj) and issubclass(obj, Exception))]


@pytest.mark.parametrize(("name", "obj"), STUDENT_CALLS, ids=[n for n, _ in STUDENT_CALLS])
def test_what_students_call_documents_its_arguments(name, obj):
    if name.count(".") == 2 and not name.startswith(("ctrlnb.arm.", "ctrlnb.symbolic.")):
        return                                  # a method of a top-level class: see above
    if not _parameters(obj):
        return
    found = sections(obj.__doc__ or "")
    assert "Parameters" in found or "Attributes" in found, f"{name} documents no arguments"


def test_the_check_reads_a_section_as_numpydoc_does():
    def f(a, b, *rest, c=1, **options):
        """Summary.

        Parameters
        ----------
        a, b : float
            Two numbers.
        *rest
            More.
        c : int, default 1
        **options
            Passed on.

        Returns
        -------
        float
        """
    assert documented(sections(f.__doc__)["Parameters"]) == _parameters(f)
    assert list(sections(f.__doc__)) == ["Parameters", "Returns"]
    f.__doc__ = f.__doc__.replace("a, b : float", "b, a : float")
    assert documented(sections(f.__doc__)["Parameters"]) != _parameters(f)

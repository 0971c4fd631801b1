"""The docstrings say what the code takes: a Parameters section lists the signature's parameters,
in its order, and the functions and classes students call (ctrlnb, ctrlnb.arm, ctrlnb.symbolic)
have one. help() and Jupyter's Shift-Tab show these sections, so a missing or reordered entry
misleads (a review found a parameter documented in another function, and one out of order)."""

from __future__ import annotations

import ast
import importlib
import inspect
import re
import warnings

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


def _literal(text: str):
    """The value a type line's ``default ...`` names: a Python literal (``"fit"``, ``(0, 1)``,
    ``1e-3``), with reST backquotes, or a quotient of two numbers (``1/12``)."""
    text = text.strip().strip("`")
    with warnings.catch_warnings():                 # "$\lambda_A$" is written as printed
        warnings.simplefilter("ignore", SyntaxWarning)      # Python 3.12 on
        warnings.simplefilter("ignore", DeprecationWarning)  # Python 3.11
        node = ast.parse(text, mode="eval").body
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
        return ast.literal_eval(node.left) / ast.literal_eval(node.right)
    return ast.literal_eval(node)


def defaults_problems(obj) -> list[str]:
    """Where a Parameters section's type lines disagree with the signature's defaults.

    A parameter with a default says ``optional`` or ``default <value>`` after its type, and
    ``default <value>`` names the signature's value; one without a default is not
    ``optional`` (``*args`` and ``**kwargs`` aside)."""
    parameters, problems = inspect.signature(obj).parameters, []
    for line in sections(obj.__doc__)["Parameters"]:
        if not line.strip() or line.startswith(" ") or " : " not in line:
            continue
        head, kind = line.split(" : ", 1)
        stated = re.search(r"\bdefault\s+(.+)$", kind)
        for name in (n.strip().lstrip("*") for n in head.split(",")):
            p = parameters.get(name)
            if p is None or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            if p.default is inspect.Parameter.empty:
                if stated or re.search(r"\boptional\b", kind):
                    problems.append(f"{name}: documented as optional, but it has no default")
            elif stated:
                try:
                    value = _literal(stated.group(1))
                except (SyntaxError, ValueError):
                    problems.append(f"{name}: 'default {stated.group(1)}' is not a Python value")
                    continue
                if value != p.default:
                    problems.append(f"{name}: documented default {value!r}, "
                                    f"the signature's is {p.default!r}")
            elif not re.search(r"\boptional\b", kind):
                problems.append(f"{name}: has the default {p.default!r}, documented neither "
                                "'optional' nor 'default ...'")
    return problems


def _entries(lines: list[str]):
    """(names, description) of each entry of a Parameters section, the description joined
    into one line."""
    head, body = None, []
    for line in [*lines, "-"]:
        if line.strip() and not line.startswith(" "):
            if head is not None:
                names = head.split(" : ")[0].rstrip(" :")
                yield [n.strip().lstrip("*") for n in names.split(",")], " ".join(body)
            head, body = line, []
        elif line.strip():
            body.append(line.strip())


# "(default 1e6)", "(default 0.02: 2 %)", "(default 0; pi/2 gives a cosine)",
# "(defaults 1e-8 and 1e-10, much tighter ...)": the value(s) up to ")", ";", ":" or ", <word>"
_PROSE_DEFAULT = re.compile(r"\(defaults? ((?:[^();:]|\([^()]*\))+?)(?=[);:]|, (?!``)[a-z])")


def prose_defaults_problems(obj) -> list[str]:
    """Where a description's "(default X)", or "(defaults X and Y)" for ``a, b : ...``,
    names a Python value other than the signature's default. Prose that is not a value
    (":data:`ARM`", "none: only the boundary is drawn") and a signature default of None
    (the value is then worked out in the function) are not compared."""
    parameters, problems = inspect.signature(obj).parameters, []
    for names, text in _entries(sections(obj.__doc__)["Parameters"]):
        for found in _PROSE_DEFAULT.finditer(text):
            said = found.group(1)
            values = [said] if len(names) == 1 else re.split(r",\s*|\s+and\s+", said)
            if len(values) != len(names):
                continue
            for name, written in zip(names, values, strict=True):
                p = parameters.get(name)
                if p is None or p.default is inspect.Parameter.empty or p.default is None:
                    continue
                try:
                    value = _literal(written)
                except (SyntaxError, ValueError):
                    continue
                if value != p.default:
                    problems.append(f"{name}: the description says '(default {written})', "
                                    f"the signature's default is {p.default!r}")
    return problems


@pytest.mark.parametrize(("name", "obj"), WITH_SECTION, ids=[n for n, _ in WITH_SECTION])
def test_a_parameters_section_states_the_signature_defaults(name, obj):
    assert defaults_problems(obj) == [], name
    assert prose_defaults_problems(obj) == [], name


def test_the_prose_defaults_check_reads_one_value_or_one_per_name():
    def f(blowup=1e6, rtol=1e-8, atol=1e-10, band=0.02, arm=None):
        """Summary.

        Parameters
        ----------
        blowup : float, optional
            Stop once |x| exceeds this (default 1e6), or when ...
        rtol, atol : float, optional
            Tolerances (defaults 1e-8 and
            1e-10, much tighter than solve_ivp's).
        band : float, optional
            The band (default 0.02: 2 %).
        arm : TwoLinkArm, optional
            The arm (default :data:`ARM`).
        """
    assert prose_defaults_problems(f) == []
    doc = f.__doc__
    for slip, problem in [(("(default 1e6)", "(default 1e5)"), "blowup: the description says"),
                          (("1e-10, much", "1e-9, much"), "atol: the description says"),
                          (("(default 0.02:", "(default 0.05:"), "band: the description says")]:
        f.__doc__ = doc.replace(*slip)
        found = prose_defaults_problems(f)
        assert len(found) == 1 and problem in found[0], found


def test_the_defaults_check_catches_each_kind_of_slip():
    def f(a, b=2, c="fit", d=1.0 / 12.0, e=None, *rest, **options):
        """Summary.

        Parameters
        ----------
        a : float
        b : int, default 2
        c : {"fit", "grow"}, default ``"fit"``
        d : float, default 1/12
        e : str, optional
        *rest : float, optional
        **options
        """
    assert defaults_problems(f) == []
    doc = f.__doc__
    for slip, problem in [(("default 2", "default 3"), "b: documented default 3"),
                          (("a : float", "a : float, optional"), "a: documented as optional"),
                          (("e : str, optional", "e : str"), "e: has the default None"),
                          (("default 1/12", "default one twelfth"), "is not a Python value")]:
        f.__doc__ = doc.replace(*slip)
        found = defaults_problems(f)
        assert len(found) == 1 and problem in found[0], found

"""pyproject.toml's lower bounds are the versions ``make test-oldest`` tests, and the pinned
environment lies within them."""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]


def _pins(name: str) -> dict[str, str]:
    """``package: version`` for every ``package==version`` line of a requirements file."""
    pins = {}
    for line in (ROOT / name).read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            package, sep, version = line.partition("==")
            assert sep, f"{name}: {line!r} is not pinned with =="
            pins[_normal(package)] = version
    return pins


def _normal(package: str) -> str:
    return re.sub(r"[-_.]+", "-", package).lower()


def _bounds() -> dict[str, str]:
    """``package: lower bound`` for each of pyproject.toml's dependencies."""
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    bounds = {}
    for dep in deps:
        match = re.fullmatch(r"([A-Za-z0-9_.-]+)>=([0-9.]+)", dep)
        assert match, f"pyproject.toml: {dep!r} should read 'package>=version'"
        bounds[_normal(match[1])] = match[2]
    return bounds


def test_the_lower_bounds_are_the_oldest_tested_versions():
    oldest = _pins("environment-oldest.txt")
    bounds = _bounds()
    assert {p: oldest.get(p) for p in bounds} == bounds


@pytest.mark.parametrize("package", sorted(_bounds()))
def test_the_pinned_environment_meets_the_lower_bounds(package):
    pinned = _pins("environment.txt").get(package)
    assert pinned is not None, f"environment.txt does not pin {package}, a dependency of ctrlnb"
    assert Version(pinned) >= Version(_bounds()[package]), (
        f"environment.txt pins {package}=={pinned}, below pyproject.toml's >={_bounds()[package]}")


def test_the_installed_libraries_meet_the_lower_bounds():
    # make installs ctrlnb with --no-deps, so pip never checks pyproject.toml's bounds against
    # the environment: this does (in .venv-oldest it finds the bounds themselves installed)
    from importlib.metadata import version

    low = {p: version(p) for p, v in _bounds().items() if Version(version(p)) < Version(v)}
    assert low == {}, f"installed below pyproject.toml's bounds {_bounds()}: {low}"

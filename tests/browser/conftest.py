"""Fixtures of the browser tests: headless Chromium, and handouts built once per session.

Chromium is Debian's ``/usr/bin/chromium`` driven by Playwright. When it is missing the tests
skip with the reason, except when ``CTRLNB_REQUIRE_BROWSER=1`` (set by ``.ci/run``): in CI a
missing browser is a failure.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from ctrlnb.handouts import build_handouts, find_notebooks
from ctrlnb.handouts.browser import CHROMIUM, block_network, chromium_path, launch
from ctrlnb.handouts.sample import write_sample_notebooks

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"

#: Course notebooks present now (the browser tests follow whichever exist).
COURSE = [p.name for p in find_notebooks(NOTEBOOKS)]


def _uses_course(item) -> bool:
    return "course_handouts" in getattr(item, "fixturenames", ())


def pytest_collection_modifyitems(config, items):
    """Mark the browser tests; run the ones on the course's handouts last among them.

    The course's handouts take the longest to build, so the build starts in a background
    thread with the first browser test (see :func:`pytest_runtest_setup`) and the sample and
    JupyterLab tests run meanwhile.
    """
    here = Path(__file__).parent
    browser = [i for i in items if here in Path(str(i.path)).parents]
    if not browser:
        return
    for item in browser:
        item.add_marker(pytest.mark.browser)
    ordered = [i for i in browser if not _uses_course(i)] + [i for i in browser if _uses_course(i)]
    start = items.index(browser[0])
    chosen = set(browser)
    rest = [i for i in items if i not in chosen]
    items[:] = rest[:start] + ordered + rest[start:]


def pytest_collection_finish(session):
    """Build the course's handouts only if a test left after ``-k``/``-m`` deselection uses them.

    (The hook above runs before pytest deselects: deciding there, ``-k sample`` would still
    build every page in the background and wait for it at the end.)
    """
    here = Path(__file__).parent
    _COURSE_BUILD["wanted"] = any(_uses_course(i) for i in session.items
                                  if here in Path(str(i.path)).parents)


_COURSE_BUILD: dict = {}


def pytest_runtest_setup(item):
    if (_COURSE_BUILD.get("wanted") and "future" not in _COURSE_BUILD and COURSE
            and chromium_path() is not None
            and Path(__file__).parent in Path(str(item.path)).parents):
        target = Path(tempfile.mkdtemp(prefix="ctrlnb-course-handouts-")) / "handouts"
        pool = ThreadPoolExecutor(1)
        _COURSE_BUILD.update(pool=pool, root=target.parent,
                             future=pool.submit(build_handouts, target, NOTEBOOKS, progress=None))


def pytest_sessionfinish(session, exitstatus):
    if "pool" in _COURSE_BUILD:
        _COURSE_BUILD["pool"].shutdown(wait=True)
        shutil.rmtree(_COURSE_BUILD["root"], ignore_errors=True)


def _unavailable(reason: str):
    if os.environ.get("CTRLNB_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{reason} (CTRLNB_REQUIRE_BROWSER=1: a missing browser is a failure)",
                    pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="session")
def browser():
    """A headless Chromium for the whole session (skips, or fails in CI, when missing)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("Playwright's Python package is not installed")
    if chromium_path() is None:
        where = os.environ.get("CTRLNB_CHROMIUM", CHROMIUM)
        _unavailable(f"no Chromium at {where}: install it with `apt-get install -y chromium`")
    with sync_playwright() as playwright:
        browser = launch(playwright)
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture(scope="session")
def axe():
    """axe-core's runner (``axe-playwright-python``; skips, or fails in CI, when missing)."""
    try:
        from axe_playwright_python.sync_playwright import Axe
    except ImportError:
        _unavailable("axe-playwright-python is not installed (it is in environment.txt)")
    return Axe()


@pytest.fixture(scope="session")
def sample_handouts(browser, tmp_path_factory):
    """Handouts of the two-notebook sample course (ctrlnb.handouts.sample)."""
    root = tmp_path_factory.mktemp("sample")
    write_sample_notebooks(root / "notebooks")
    return build_handouts(root / "handouts", root / "notebooks", progress=None)


@pytest.fixture(scope="session")
def course_handouts(browser):
    """Handouts of the course's own notebooks, built once into a temporary folder."""
    if not COURSE:
        pytest.skip("no notebooks in notebooks/ yet")
    if "future" not in _COURSE_BUILD:  # run on its own: build now
        target = Path(tempfile.mkdtemp(prefix="ctrlnb-course-handouts-")) / "handouts"
        pool = ThreadPoolExecutor(1)
        _COURSE_BUILD.update(pool=pool, root=target.parent,
                             future=pool.submit(build_handouts, target, NOTEBOOKS, progress=None))
    return _COURSE_BUILD["future"].result()


class OfflinePage:
    """A page opened with the network off; records blocked requests and console errors."""

    def __init__(self, browser, url: str, width: int = 1280):
        self.context = browser.new_context(viewport={"width": width, "height": 900})
        self.blocked: list[str] = []
        self.failed: list[str] = []
        self.errors: list[str] = []
        block_network(self.context, self.blocked)
        self.page = self.context.new_page()
        self.page.on("console",
                     lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("requestfailed",
                     lambda r: None if r.url in self.blocked else self.failed.append(
                         f"{r.url}: {r.failure}"))
        self.page.goto(url)
        self.page.wait_for_selector("body[data-mathjax='done']", state="attached",
                                    timeout=60_000)

    def close(self):
        self.context.close()


@pytest.fixture
def open_offline(browser):
    """``open_offline(path, width=1280) -> OfflinePage``; every page opened is closed after the
    test."""
    opened = []

    def opener(path: Path, width: int = 1280) -> OfflinePage:
        page = OfflinePage(browser, Path(path).resolve().as_uri(), width)
        opened.append(page)
        return page

    yield opener
    for page in opened:
        page.close()

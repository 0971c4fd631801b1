"""Headless Chromium for checking handouts: the browser tests and the benchmark's screenshot.

Debian's ``chromium`` driven by Playwright's Python package (no Playwright browser download).

Examples
--------
>>> "--no-sandbox" in LAUNCH_ARGS
True
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CHROMIUM", "LAUNCH_ARGS", "block_network", "chromium_path", "launch"]

#: Where Debian's chromium package installs the browser (override with CTRLNB_CHROMIUM).
CHROMIUM = "/usr/bin/chromium"

#: Headless flags: no sandbox (containers), no GPU, and no background traffic of its own.
LAUNCH_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


def chromium_path() -> Path | None:
    """The Chromium executable to use, or None when it is not installed."""
    path = Path(os.environ.get("CTRLNB_CHROMIUM", CHROMIUM))
    return path if path.is_file() and os.access(path, os.X_OK) else None


def launch(playwright, **kwargs):
    """Launch headless Chromium with :data:`LAUNCH_ARGS` from a ``sync_playwright()`` handle."""
    path = chromium_path()
    if path is None:
        raise FileNotFoundError(
            f"Chromium not found at {os.environ.get('CTRLNB_CHROMIUM', CHROMIUM)}; install "
            f"Debian's package with `apt-get install -y chromium` or set CTRLNB_CHROMIUM"
        )
    return playwright.chromium.launch(executable_path=str(path), headless=True,
                                      args=list(LAUNCH_ARGS), **kwargs)


def block_network(context, blocked: list[str]) -> None:
    """Abort every request of ``context`` that is not ``file:``/``data:``/``blob:``; record it.

    Parameters
    ----------
    context : playwright.sync_api.BrowserContext
    blocked : list of str
        Receives the URL of every aborted request.
    """

    def handle(route):
        url = route.request.url
        if url.startswith(("file:", "data:", "blob:", "about:")):
            route.continue_()
        else:
            blocked.append(url)
            route.abort()

    context.route("**/*", handle)

"""Handout benchmark (issue 5): ``make handouts`` time, each page's size, and the README figure.

Runs the Makefile's command (``python -m ctrlnb.handouts build/handouts``) as a subprocess,
reports its wall time and the size of every page against the 5 MB goal, and takes the README's
screenshot of one handout page with its offline slider (headless Chromium, network off) into
``docs/handout-screenshot.png``.
"""

from __future__ import annotations

import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "build" / "handouts"
SCREENSHOT = ROOT / "docs" / "handout-screenshot.png"
LIMIT = 5_000_000
#: Pages tried for the screenshot, in order (the first with an offline explorer wins).
SCREENSHOT_PAGES = ("02-regulator.html", "03-set-point-error.html", "04-integral-action.html")


def build_once() -> float:
    """Run ``make handouts``'s command once; return its wall time in seconds."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "ctrlnb.handouts", str(TARGET)], cwd=ROOT,
                          capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"make handouts failed:\n{done.stderr[-3000:]}")
    return elapsed


def page_rows() -> list[tuple[str, int, int, str, str]]:
    """(page, bytes, offline explorer frames, frames per slider, settings kept) for every page
    written; the last two are "" on a page without an explorer, joined by "; " for several."""
    rows = []
    for page in sorted(TARGET.glob("*.html")):
        text = page.read_text(encoding="utf-8")
        frames = sum(int(n) for n in re.findall(r'data-ctrlnb-frames="(\d+)"', text))
        per_slider = "; ".join(re.findall(r'data-ctrlnb-per-slider="(\d+)"', text))
        settings = "; ".join(s.replace("/", " of ")
                             for s in re.findall(r'data-ctrlnb-settings="(\d+/\d+)"', text))
        rows.append((page.name, page.stat().st_size, frames, per_slider, settings))
    return rows


def take_screenshot() -> str:
    """Screenshot a handout page's first offline explorer after moving its slider."""
    from ctrlnb.handouts.browser import block_network, chromium_path, launch

    if chromium_path() is None:
        return "no screenshot: Chromium is not installed (`apt-get install -y chromium`)"
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return "no screenshot: Playwright is not installed"
    candidates = [TARGET / n for n in SCREENSHOT_PAGES] + sorted(TARGET.glob("[0-9][0-9]-*.html"))
    with sync_playwright() as playwright:
        browser = launch(playwright)
        try:
            context = browser.new_context(viewport={"width": 1200, "height": 900},
                                          device_scale_factor=1)
            blocked: list[str] = []
            block_network(context, blocked)
            page = context.new_page()
            for path in candidates:
                if not path.is_file():
                    continue
                page.goto(path.resolve().as_uri())
                page.wait_for_selector("body[data-mathjax='done']", state="attached",
                                       timeout=60_000)
                explorer = page.locator(".ctrlnb-offline-explorer").first
                if explorer.count() == 0:
                    continue
                slider = explorer.locator("input[type=range]").first
                if slider.count():
                    slider.evaluate("""el => {
                        el.value = String(Math.round(Number(el.max) * 0.75));
                        el.dispatchEvent(new Event('input', {bubbles: true})); }""")
                explorer.scroll_into_view_if_needed()
                box = explorer.bounding_box()
                pad = 16
                clip = {"x": max(box["x"] - pad, 0), "y": max(box["y"] - pad, 0),
                        "width": box["width"] + 2 * pad, "height": box["height"] + 2 * pad}
                SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(SCREENSHOT), clip=clip)
                note = f"{path.name}, first explorer, slider moved"
                if blocked:
                    note += f" (blocked network requests: {blocked[:3]})"
                return note
            return "no screenshot: no handout page has an offline explorer"
        finally:
            browser.close()


def run(quick: bool = False) -> str:
    """Build the handouts (1 run quick, 3 runs full), then report times, sizes and goal."""
    repeats = 1 if quick else 3
    times = []
    for k in range(repeats):
        print(f"  make handouts, run {k + 1}/{repeats} ...", flush=True)
        times.append(build_once())
        print(f"    {times[-1]:.1f} s", flush=True)
    rows = page_rows()
    # a smoke run leaves the README's committed figure alone, as it leaves results.md
    note = "not retaken in a quick run" if quick else take_screenshot()
    print(f"  {note}", flush=True)
    median = statistics.median(times)
    ok = all(size < LIMIT for page, size, *_ in rows if page != "index.html")
    lines = [
        "## Handouts (`make handouts`)",
        "",
        f"`python -m ctrlnb.handouts build/handouts` (the Makefile's command: execute every "
        f"notebook with `CTRLNB_HANDOUT=1`, convert, bundle MathJax) run {repeats} time(s) as a "
        f"subprocess; the median wall time is {median:.1f} s "
        f"(runs: {', '.join(f'{t:.1f}' for t in times)} s). Each page's size is compared with "
        f"the 5 MB goal; frames are the offline explorers' distinct pre-rendered figures, drawn "
        f"with the frames per slider shown, in the settings of the switches and lists shown "
        f"(a slider moved there keeps them; a slider that changes nothing in a setting is "
        f"not drawn there). The README "
        f"figure `docs/handout-screenshot.png` is taken by the same headless Chromium ({note}).",
        "",
        "| page | size (MB) | ratio to 5 MB | explorer frames | frames per slider "
        "| switch settings kept | goal |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for page, size, frames, per_slider, settings in rows:
        verdict = "PASS" if size < LIMIT else "FAIL"
        lines.append(f"| {page} | {size / 1e6:.2f} | {size / LIMIT:.2f} | {frames} "
                     f"| {per_slider} | {settings} | {verdict} |")
    total = sum(size for _, size, *_ in rows)
    mathjax = sum(f.stat().st_size for f in (TARGET / "mathjax").rglob("*") if f.is_file())
    lines += [
        "",
        f"Total {total / 1e6:.1f} MB of pages plus {mathjax / 1e6:.1f} MB of bundled MathJax.",
        "",
        f"Goal: every page under 5 MB. **{'PASS' if ok else 'FAIL'}**",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))

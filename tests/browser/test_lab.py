"""The live notebooks in a real JupyterLab: run every cell, no widget error, a slider redraws.

Kernel-side tests cannot see the most common ipywidgets failure, a front end that shows "Error
displaying widget" because the pinned ipywidgets and jupyterlab_widgets disagree. This starts
JupyterLab on 127.0.0.1 with a token and throwaway Jupyter folders, opens notebooks in headless
Chromium, runs all cells from the Run menu, checks that no widget reports an error, moves an
explorer's slider from the keyboard and checks that the figure (an ipywidgets Image) changes.

A fast drag must not queue one redraw per step: ipywidgets' front end keeps at most one state
message per widget in flight and merges the changes made meanwhile into the next one. So the
kernel computes the first value, then, each time it is free again, the value the slider has by
then. :func:`test_lab_fast_drag_is_coalesced` measures that with an explorer whose compute is
slow and logs every value it is called with.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

from ctrlnb.handouts import find_notebooks

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"
EXISTING = {p.name for p in find_notebooks(NOTEBOOKS)}
# A state-space notebook with sliders, and the manipulator notebook.
STATE_SPACE = next((n for n in ("02-regulator.ipynb", "03-set-point-error.ipynb",
                                "04-integral-action.ipynb", "01-controllability.ipynb")
                    if n in EXISTING), None)
ARM = next((n for n in sorted(EXISTING) if n.startswith("08-")), None)
SAMPLE = "lab-sample-explorer.ipynb"

_SAMPLE_SOURCE = """\
import numpy as np
from ctrlnb.widgets import Explorer, Slider

t = np.linspace(0, 5, 101)

def compute(a):
    return {"y": np.sin(a * t)}

def setup(fig):
    ax = fig.add_subplot()
    (line,) = ax.plot(t, 0 * t)
    ax.set_ylim(-1.1, 1.1)
    return {"line": line}

def update(artists, data):
    artists["line"].set_ydata(data["y"])

Explorer(compute, setup, update, [Slider("a", 0.5, 4.0, 1.0, step=0.5)], figsize=(4, 2.5))
"""


FAST_DRAG = "lab-fast-drag.ipynb"
FAST_DRAG_LOG = "fast-drag.log"
FAST_DRAG_PRESSES = 40
_FAST_DRAG_SOURCE = f"""\
import time
from pathlib import Path

import numpy as np
from ctrlnb.widgets import Explorer, Slider

LOG = Path({FAST_DRAG_LOG!r})
LOG.unlink(missing_ok=True)
t = np.linspace(0, 1, 51)

def compute(k):
    time.sleep(0.2)                  # slower than any lecture explorer's redraw
    with LOG.open("a") as log:       # every value the kernel computes, for the test
        log.write(f"{{k}}\\n")
    return {{"y": k * t}}

def setup(fig):
    ax = fig.add_subplot()
    (line,) = ax.plot(t, 0 * t)
    ax.set_ylim(0, 100)
    return {{"line": line}}

def update(artists, data):
    artists["line"].set_ydata(data["y"])

Explorer(compute, setup, update, [Slider("k", 0, 100, 10, step=1)], figsize=(4, 2.5),
         continuous_update=True)
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, timeout: float = 2.0):
    with urllib.request.urlopen(url, timeout=timeout) as response:  # noqa: S310 - localhost
        return response.status, response.read()


@pytest.fixture(scope="module")
def lab(tmp_path_factory, browser):
    """A JupyterLab server on a copy of the notebooks; yields (base_url, token, root)."""
    base = tmp_path_factory.mktemp("lab")
    root = base / "notebooks"
    shutil.copytree(NOTEBOOKS, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(_SAMPLE_SOURCE)])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)",
                                 "language": "python"}
    nbformat.write(nb, root / SAMPLE)
    fast = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(_FAST_DRAG_SOURCE)],
                                    metadata={"kernelspec": nb.metadata["kernelspec"]})
    nbformat.write(fast, root / FAST_DRAG)
    settings = base / "lab-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    # no news or update checks (they would reach the network and pop up a notification)
    (settings / "notification.jupyterlab-settings").write_text(
        json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    # start the notebook's kernel without asking
    docmanager = base / "lab-settings" / "@jupyterlab" / "docmanager-extension"
    docmanager.mkdir(parents=True)
    (docmanager / "plugin.jupyterlab-settings").write_text(
        json.dumps({"autoStartDefaultKernel": True}))
    env = {k: v for k, v in os.environ.items() if not k.startswith(("JUPYTER", "CTRLNB_HANDOUT"))}
    env.update(
        JUPYTER_CONFIG_DIR=str(base / "config"), JUPYTER_RUNTIME_DIR=str(base / "runtime"),
        JUPYTER_DATA_DIR=str(base / "data"), IPYTHONDIR=str(base / "ipython"),
        JUPYTERLAB_SETTINGS_DIR=str(base / "lab-settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(base / "workspaces"), JUPYTER_PLATFORM_DIRS="1",
    )
    token, port = secrets.token_hex(16), _free_port()
    log = (base / "server.log").open("w")
    command = [sys.executable, "-m", "jupyterlab", "--no-browser",
               f"--IdentityProvider.token={token}", "--ServerApp.ip=127.0.0.1", f"--port={port}",
               "--ServerApp.port_retries=0", f"--ServerApp.root_dir={root}", "--LabApp.news_url="]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        command.append("--allow-root")  # containers and CI often run as root
    server = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=base)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited ({server.returncode}):\n"
                            f"{(base / 'server.log').read_text()[-3000:]}")
            try:
                if _get(f"{url}/api/status?token={token}")[0] == 200:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail("JupyterLab did not answer within 90 s")
            time.sleep(0.5)
        yield url, token, root
    finally:
        try:
            request = urllib.request.Request(f"{url}/api/shutdown?token={token}", method="POST")
            urllib.request.urlopen(request, timeout=5)  # noqa: S310 - localhost
            server.wait(timeout=20)
        except Exception:  # the server may already be gone; terminate below
            pass
        if server.poll() is None:
            server.terminate()
            try:
                server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait()
        log.close()


# the notebook panel on show (other tabs' notebooks stay in the page, hidden)
NB = ".jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook"
_ALL_DONE = """() => {
    const NB = '""" + NB + """';
    const prompts = Array.from(
        document.querySelectorAll(`${NB} .jp-CodeCell .jp-InputPrompt`));
    const idle = document.querySelector('.jp-Notebook-ExecutionIndicator[data-status="idle"]');
    return prompts.length > 0 && idle !== null
        && prompts.every(p => /\\[\\d+\\]/.test(p.textContent));
}"""


_ANY_QUEUED = """() => Array.from(document.querySelectorAll(
    '""" + NB + """ .jp-CodeCell .jp-InputPrompt'))
    .some(p => /\\[(\\d+|\\*)\\]/.test(p.textContent))"""


def run_notebook(browser, lab, name: str, timeout_s: float = 150):
    """Open ``name`` in JupyterLab, run all cells, return the (context, page, console errors)."""
    url, token, _root = lab
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    # a workspace of its own per notebook: no tab restored from an earlier test
    page.goto(f"{url}/lab/workspaces/{Path(name).stem}/tree/{name}?reset&token={token}")
    page.wait_for_selector(f"{NB} .jp-Cell", timeout=60_000)
    page.wait_for_selector('.jp-Notebook-ExecutionIndicator[data-status="idle"]',
                           state="attached", timeout=60_000)
    # should the kernel dialog still come up, accept the notebook's own kernel
    select = page.locator(".jp-Dialog").get_by_role("button", name="Select", exact=True)
    try:
        select.wait_for(timeout=3_000)
        select.click()
    except Exception:  # no dialog: the kernel started by itself
        pass
    def run_all():
        page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
        page.locator('.lm-Menu-item[data-command="runmenu:run-all"]').click()  # Run All Cells

    run_all()
    try:    # a Run All that queued no cell (once in CI: every prompt stayed "[ ]") is sent again
        page.wait_for_function(_ANY_QUEUED, timeout=60_000, polling=500)
    except Exception:
        run_all()
    try:
        page.wait_for_function(_ALL_DONE, timeout=timeout_s * 1000, polling=500)
    except Exception:
        shot = Path(lab[2]).parent / f"{Path(name).stem}-timeout.png"
        page.screenshot(path=str(shot))
        prompts = page.evaluate("""(NB) => Array.from(document.querySelectorAll(
            `${NB} .jp-CodeCell .jp-InputPrompt`)).map(p => p.textContent)""", NB)
        context.close()
        pytest.fail(f"{name}: cells not all run within {timeout_s:.0f} s; prompts {prompts}; "
                    f"screenshot {shot}; console errors {errors[:5]}")
    return context, page, errors


def check_no_widget_error(page) -> None:
    text = page.locator(NB).inner_text()
    assert "Error displaying widget" not in text
    assert "Traceback (most recent call last)" not in text
    stderr = page.locator(f'{NB} .jp-OutputArea-output'
                          '[data-mime-type="application/vnd.jupyter.stderr"]')
    assert stderr.filter(has_text="Error").count() == 0
    # every widget view rendered (none stuck at "Loading widget...")
    page.wait_for_function("""() => !Array.from(document.querySelectorAll('.jp-OutputArea-output'))
        .some(o => o.textContent.trim() === 'Loading widget...')""", timeout=30_000)


def move_slider_and_check_figure(page) -> None:
    """Focus the first explorer slider's handle, press keys, wait for its figure to change."""
    output = page.locator(f"{NB} .jp-OutputArea-output").filter(
        has=page.locator(".widget-slider")).filter(has=page.locator("img")).first
    assert output.count() == 1, "no output with both a slider and an image (an explorer)"
    output.scroll_into_view_if_needed()
    image = output.locator("img").first
    page.wait_for_function("el => el.src && el.naturalWidth > 0", arg=image.element_handle(),
                           timeout=30_000)
    before = image.get_attribute("src")
    handle = output.locator(".widget-slider .noUi-handle").first
    handle.focus()
    readout = output.locator(".widget-readout").first.inner_text()
    for key in ("ArrowRight", "ArrowRight", "PageUp"):
        handle.press(key)
    if output.locator(".widget-readout").first.inner_text() == readout:  # at the top end
        for key in ("ArrowLeft", "ArrowLeft", "PageDown"):
            handle.press(key)
    page.wait_for_function("([el, src]) => el.src !== src && el.naturalWidth > 0",
                           arg=[image.element_handle(), before], timeout=30_000)
    assert output.locator(".widget-readout").first.inner_text() != readout


def test_lab_sample_explorer(browser, lab):
    context, page, errors = run_notebook(browser, lab, SAMPLE)
    try:
        check_no_widget_error(page)
        move_slider_and_check_figure(page)
        check_no_widget_error(page)
        assert not [e for e in errors if "widget" in e.lower()], errors
    finally:
        context.close()


@pytest.mark.skipif(STATE_SPACE is None, reason="no state-space notebook in notebooks/ yet")
def test_lab_state_space_notebook(browser, lab):
    context, page, errors = run_notebook(browser, lab, STATE_SPACE)
    try:
        check_no_widget_error(page)
        move_slider_and_check_figure(page)
        assert not [e for e in errors if "widget" in e.lower()], errors
    finally:
        context.close()


@pytest.mark.skipif(ARM is None, reason="notebook 08 is not in notebooks/ yet")
def test_lab_arm_notebook(browser, lab):
    context, page, errors = run_notebook(browser, lab, ARM, timeout_s=240)
    try:
        check_no_widget_error(page)
        move_slider_and_check_figure(page)
        assert not [e for e in errors if "widget" in e.lower()], errors
    finally:
        context.close()


def _logged(path: Path) -> list[str]:
    return path.read_text().split() if path.exists() else []


def test_lab_fast_drag_is_coalesced(browser, lab):
    """40 quick steps of a slider whose compute takes 0.2 s: the kernel computes far fewer than
    40 times (about once per 0.2 s of key presses, plus the first and the last), and ends at
    the value the slider shows."""
    context, page, errors = run_notebook(browser, lab, FAST_DRAG)
    log = Path(lab[2]) / FAST_DRAG_LOG
    try:
        check_no_widget_error(page)
        assert _logged(log) == ["10"], _logged(log)  # the explorer's first frame
        output = page.locator(f"{NB} .jp-OutputArea-output").filter(
            has=page.locator(".widget-slider")).first
        image = output.locator("img").first
        before = image.get_attribute("src")
        handle = output.locator(".widget-slider .noUi-handle").first
        handle.focus()
        start = time.monotonic()
        for _ in range(FAST_DRAG_PRESSES):
            handle.press("ArrowRight")
        pressing = time.monotonic() - start
        final = output.locator(".widget-readout").first.inner_text().strip()
        assert final == str(10 + FAST_DRAG_PRESSES), final
        deadline = time.monotonic() + 30
        while (_logged(log) or [""])[-1] != final and time.monotonic() < deadline:
            time.sleep(0.1)
        computed = _logged(log)[1:]
        assert computed and computed[-1] == final, (
            f"the kernel's last compute was for {computed[-1:]}, the slider shows {final}")
        # One compute per message: without the front end's throttle there would be one per
        # step, 40. With it, a compute (0.2 s at least) starts only when the previous one is
        # done, so there are at most pressing / 0.2 of them, plus the first and the last. Key
        # presses slower than a compute cannot show the difference: skip rather than pass.
        if pressing > 0.2 * (FAST_DRAG_PRESSES - 5):
            pytest.skip(f"{FAST_DRAG_PRESSES} key presses took {pressing:.1f} s, too slow to "
                        "outpace a 0.2 s compute on this machine")
        bound = int(pressing / 0.2) + 3  # the first, the last, one for message latency
        assert len(computed) <= bound < FAST_DRAG_PRESSES, (
            f"{len(computed)} computes for {FAST_DRAG_PRESSES} steps pressed in {pressing:.2f} s "
            f"(at most {bound} expected): {computed}")
        page.wait_for_function("([el, src]) => el.src !== src && el.naturalWidth > 0",
                               arg=[image.element_handle(), before], timeout=30_000)
        assert not [e for e in errors if "widget" in e.lower()], errors
    finally:
        context.close()

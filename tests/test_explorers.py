"""Every notebook's slider explorer: every control moved to both ends of its range.

The explorers are found through ``ctrlnb.explorers.REGISTRY`` (one per notebook), so a new
notebook's explorer is tested as soon as it is registered.
"""

from __future__ import annotations

import importlib.util

import matplotlib.pyplot as plt
import pytest

from ctrlnb.explorers import REGISTRY, get
from ctrlnb.widgets import Explorer, slider_moves, sweep

AVAILABLE = [stem for stem, target in REGISTRY.items()
             if importlib.util.find_spec(target.split(":")[0]) is not None]


def test_every_notebook_has_an_explorer():
    from pathlib import Path

    folder = Path(__file__).parents[1] / "notebooks"
    notebooks = sorted(p.stem for p in folder.glob("[0-9][0-9]-*.ipynb"))
    missing = [stem for stem in notebooks if stem != "00-index" and stem not in AVAILABLE]
    assert not missing, f"notebooks without a registered explorer module: {missing}"


@pytest.fixture(params=AVAILABLE)
def explorer(request) -> Explorer:
    return get(request.param)()


def test_defaults_draw_without_error(explorer):
    assert isinstance(explorer, Explorer)
    assert explorer.last_error is None, explorer.last_error


def test_every_control_both_ends(explorer):
    figures_before = plt.get_fignums()
    figure = explorer.figure
    results = sweep(explorer, points=2)
    assert results, "the explorer has no controls"
    errors = [(r.name, r.value, r.error) for r in results if r.error is not None]
    assert not errors, f"controls that break the explorer: {errors}"
    assert explorer.figure is figure, "the explorer replaced its figure"
    assert plt.get_fignums() == figures_before, "the explorer registered pyplot figures"


def test_moving_a_control_changes_the_picture(explorer):
    explorer.widget  # noqa: B018 -- build the widget so the image exists
    before = bytes(explorer.image.value)
    first_move = slider_moves(explorer, points=2)[0]
    explorer.set(**first_move)
    assert bytes(explorer.image.value) != before, f"moving {first_move} left the figure as it was"

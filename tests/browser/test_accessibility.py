"""axe-core's accessibility rules on every handout page, at a laptop's width and a phone's.

The README says the pages are usable from the keyboard and with a screen reader, and that
axe-core finds no violation on any page; this module holds that claim. axe-core comes bundled
in the ``axe-playwright-python`` package (pinned in ``environment.txt``), so it runs with the
network off, like the other browser tests. The rules are WCAG 2.0, 2.1 and 2.2 at levels A and
AA, and axe's best practices.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_handouts import _NO_COURSE, COURSE_PAGES, SAMPLE_PAGES

#: The axe-core rule tags run on each page.
TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "wcag22aa", "best-practice"]

#: Window widths in CSS pixels: a laptop's, and a phone's (where wide formulas scroll).
WIDTHS = {"laptop": 1366, "phone": 390}
_LABELS = {width: label for label, width in WIDTHS.items()}


def violations(axe, page) -> list[str]:
    """axe-core's violations on ``page``, one line each: rule, impact, help and where."""
    found = axe.run(page, options={"runOnly": {"type": "tag", "values": TAGS}})
    lines = []
    for rule in found.response["violations"]:
        where = [" ".join(node["target"][0:1]) for node in rule["nodes"]]
        lines.append(f"{rule['id']} ({rule['impact']}, {len(where)} element(s)): "
                     f"{rule['help']}; {rule['helpUrl']}; e.g. {where[:3]}")
    return lines


def check_page(axe, open_offline, path: Path, width: int) -> None:
    opened = open_offline(path, width=width)
    found = violations(axe, opened.page)
    assert not found, (
        f"{path.name} at {width} px breaks axe-core's accessibility rules:\n  "
        + "\n  ".join(found)
        + "\nThe help link explains each rule. Fix the page's template or CSS in ctrlnb/handouts/,"
          " or the notebook cell the element comes from (a Markdown heading, link or table, a "
          "figure's alt), then check this page again: .venv/bin/python -m pytest "
          f"tests/browser/test_accessibility.py -k '{path.name} and {_LABELS[width]}'")


@pytest.mark.parametrize("width", list(WIDTHS.values()), ids=list(WIDTHS))
@pytest.mark.parametrize("name", SAMPLE_PAGES)
def test_sample_page_is_accessible(sample_handouts, open_offline, axe, name, width):
    check_page(axe, open_offline, sample_handouts.target / name, width)


@pytest.mark.parametrize("width", list(WIDTHS.values()), ids=list(WIDTHS))
@pytest.mark.parametrize("name", COURSE_PAGES or _NO_COURSE)
def test_course_page_is_accessible(course_handouts, open_offline, axe, name, width):
    check_page(axe, open_offline, course_handouts.target / name, width)

"""The handouts on a phone (390 px wide) in headless Chromium: nothing is cut off at the
screen's edge, and what scrolls sideways can be scrolled from the keyboard (the review of the
handouts at 1366, 390 px and from the keyboard); and the link back to the index starts where
the text does, at any width."""

from __future__ import annotations

from pathlib import Path

from test_handouts import _gated_explorer, check_animation_plays


def _handout_page(folder: Path, *cells) -> Path:
    """A handout page (the handouts' template, CSS and MathJax) of ``cells``: Markdown text, or
    ``("html", text)`` for a code cell's HTML output, ``("stdout", text)`` for its printed
    text."""
    import nbformat

    from ctrlnb.handouts.build import copy_mathjax, export_page, prepare_notebook

    v4 = nbformat.v4
    made = []
    for cell in cells:
        if isinstance(cell, tuple):
            code = v4.new_code_cell("shown()")
            code.outputs = ([v4.new_output("stream", name="stdout", text=cell[1])]
                            if cell[0] == "stdout" else
                            [v4.new_output("display_data", data={"text/html": cell[1],
                                                                 "text/plain": "shown"})])
            made.append(code)
        else:
            made.append(v4.new_markdown_cell(cell))
    nb = v4.new_notebook(cells=made)
    prepare_notebook(nb, set())
    copy_mathjax(folder / "mathjax")
    path = folder / "page.html"
    path.write_text(export_page(nb, folder, "page"), encoding="utf-8")
    return path


_PAST_THE_EDGE = """() => Array.from(document.querySelectorAll(SELECTOR))
    .map(e => [e.tagName, e.getAttribute('data-ctrlnb-control') || e.className,
               Math.round(e.getBoundingClientRect().right)])
    .filter(([, , right]) => right > document.documentElement.clientWidth - 23)"""


def test_an_explorer_with_long_labels_fits_a_phone(open_offline, tmp_path):
    # the review at 390 px: beside 08's long labels the list's text and the sliders' right
    # ends were cut off (the output scrolled sideways, with nothing to say so)
    ex = _gated_explorer(
        shapes={"computed torque PD, the lecture's": 1.0, "computed torque PID": 0.5,
                "Slotine-Li": 0.33},
        descriptions={"a": "unmodelled payload (% of $m_2$)", "k": "$K_D$ / $K_v$",
                      "on": "torque limits 25 / 8 N m", "shape": "controller"},
        frames=3)
    fragment = ex.to_html()
    opened = open_offline(_handout_page(tmp_path, ("html", fragment)), width=390)
    past = opened.page.evaluate(_PAST_THE_EDGE.replace(
        "SELECTOR", "'.ctrlnb-offline-control, .ctrlnb-offline-explorer output'"))
    assert past == [], past
    scrolls = opened.page.evaluate("""() => Array.from(document.querySelectorAll(
        '.jp-OutputArea-output')).filter(e => e.scrollWidth > e.clientWidth + 1).length""")
    assert scrolls == 0
    # a laptop keeps the labels beside their controls
    opened.page.set_viewport_size({"width": 1280, "height": 900})
    rows = opened.page.evaluate("""() => Array.from(document.querySelectorAll(
        '.ctrlnb-offline-controls label')).map(l => [l.children[0].getBoundingClientRect().top,
                                                    l.children[1].getBoundingClientRect().left,
                                                    l.children[0].getBoundingClientRect().right])""")
    assert all(field_left > label_right for _, field_left, label_right in rows), rows


def test_the_animation_controls_fit_a_phone(sample_handouts, open_offline):
    # the frame slider (374 px) and the nine buttons ran past a 390 px screen's edge (review)
    opened = open_offline(sample_handouts.target / "01-sample-math.html", width=390)
    past = opened.page.evaluate(_PAST_THE_EDGE.replace(
        "SELECTOR", "'.animation input, .animation button'"))
    assert past == [], past
    check_animation_plays(opened)


def test_a_text_cell_that_scrolls_on_a_phone_is_a_tab_stop(open_offline, tmp_path):
    # a long in-line formula (and a wide sympy matrix, also in-line) makes its whole cell
    # scroll on a phone; nbconvert's Tab stops were dropped from text, so the keyboard could
    # not reach what lay past the edge (review)
    wide = " + ".join(f"a_{{{k}}} x^{{{k}}}" for k in range(12))
    opened = open_offline(_handout_page(tmp_path, f"Short text, then ${wide}$.",
                                        "Short text only.", "A printed line:\n\n    [1 2 3]"),
                          width=390)
    cells = opened.page.evaluate("""() => Array.from(document.querySelectorAll(
        '.jp-RenderedMarkdown')).map(e => [e.scrollWidth > e.clientWidth + 1,
                                           e.getAttribute('tabindex')])""")
    assert cells[0] == [True, "0"] and cells[1] == [False, None], cells
    opened.page.set_viewport_size({"width": 1600, "height": 900})
    opened.page.wait_for_function("""() => !document.querySelector(
        '.jp-RenderedMarkdown').hasAttribute('tabindex')""", timeout=10_000)
    assert opened.errors == []


def test_the_index_link_starts_where_the_text_starts(open_offline, tmp_path):
    # the review at 1366 px: centred in 1100 px, the link stood 105 px right of the text
    page = _handout_page(tmp_path, "# A title\n\nSome text.")
    for width in (1366, 800, 390):
        lefts = open_offline(page, width=width).page.evaluate("""() => [
            document.querySelector('.ctrlnb-handout-nav a').getBoundingClientRect().left,
            document.querySelector('.jp-RenderedMarkdown p').getBoundingClientRect().left]""")
        assert abs(lefts[0] - lefts[1]) < 4, (width, lefts)


def test_a_printed_line_wraps_between_words_on_a_phone(open_offline, tmp_path):
    # the review on a phone: JupyterLab's word-break: break-all cut 02's place error mid-word
    # ("repeated 2 t" / "imes"); a printed line now wraps as prose does, and stays on screen
    message = ("... with place: The pole -2 is repeated 2 times, but place (scipy's "
               "place_poles) can place a pole at most rank(B) = 1 times.\n")
    opened = open_offline(_handout_page(tmp_path, "Text.", ("stdout", message)), width=390)
    lines = opened.page.evaluate("""() => {
        const pre = document.querySelector('.jp-RenderedText pre');
        const range = document.createRange(), text = pre.firstChild, lines = {};
        for (let i = 0; i < text.length; i++) {          // each character's line, by its top
            range.setStart(text, i); range.setEnd(text, i + 1);
            const top = Math.round(range.getBoundingClientRect().top);
            lines[top] = (lines[top] || '') + text.data[i];
        }
        return [Object.values(lines), pre.getBoundingClientRect().right,
                document.documentElement.clientWidth];
    }""")
    shown, right, width = lines
    assert len(shown) > 1 and right <= width, lines
    words = set(message.split())
    for line in shown[:-1]:                 # every line ends at the end of a word
        assert line.rstrip().split()[-1] in words, shown
    assert opened.errors == []

"""Unit tests of the handout builder (no browser): errata, links, summaries, pages, the build."""

from __future__ import annotations

import asyncio
import base64
import re
from concurrent.futures import ThreadPoolExecutor

import nbformat
import pytest
from nbconvert.filters.markdown_mistune import markdown2html_mistune

from ctrlnb.errors import ArgumentError, ControlInputError
from ctrlnb.handouts import (
    HandoutBuildError,
    add_erratum_anchors,
    build_handouts,
    find_notebooks,
    find_remote_resources,
    notebook_summary,
    page_name,
    parse_errata,
    rewrite_links,
)
from ctrlnb.handouts.build import (
    Erratum,
    PageReport,
    copy_mathjax,
    export_page,
    figure_alt,
    inline_local_images,
    make_offline,
    prepare_notebook,
    swap_into_place,
    write_index,
)

v4 = nbformat.v4


def notebook(*cells, **metadata):
    """A notebook from strings (Markdown) and ("code", source) pairs."""
    made = []
    for cell in cells:
        if isinstance(cell, tuple):
            made.append(v4.new_code_cell(cell[1]))
        else:
            made.append(v4.new_markdown_cell(cell))
    nb = v4.new_notebook(cells=made)
    nb.metadata.update(metadata)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    return nb


# -- errata ------------------------------------------------------------------------------------


def test_markdown_erratum_fields_and_anchor():
    nb = notebook(
        "# Title",
        "> **Erratum 1.2 — Discrete-time stability.** The notes use the real part.\n"
        "> *Notes:* stable when $\\mathrm{Re}\\,\\lambda < 0$\n"
        "> for every eigenvalue.\n"
        ">\n"
        "> *Correct:* stable when $|\\lambda| < 1$.",
    )
    [e] = parse_errata(nb)
    assert (e.number, e.title, e.anchor, e.cell_index) == (
        "1.2", "Discrete-time stability", "erratum-1-2", 1)
    assert e.notes == "stable when $\\mathrm{Re}\\,\\lambda < 0$ for every eigenvalue."
    assert e.correct == "stable when $|\\lambda| < 1$."


@pytest.mark.parametrize("header, number, title", [
    ("> **Erratum 3.1 — Half the set point.**", "3.1", "Half the set point"),
    ("> **Erratum 3.1 – En dash**", "3.1", "En dash"),
    ("> **Erratum 3.1 - Hyphen.**", "3.1", "Hyphen"),
    ("> **Erratum 3.1: Colon**.", "3.1", "Colon"),
    (">**Erratum 12**", "12", ""),
    ("> __Erratum 7.3 — Underscores.__", "7.3", "Underscores"),
    ("**Erratum 5.1 — Not in a blockquote.**", "5.1", "Not in a blockquote"),
])
def test_erratum_header_variants(header, number, title):
    [e] = parse_errata(notebook(header + "\n> *Correct:* fixed."))
    assert (e.number, e.title) == (number, title)


@pytest.mark.parametrize("notes_label, correct_label", [
    ("*Notes:*", "*Correct:*"),
    ("**Notes:**", "**Correct:**"),
    ("*The notes:*", "*Correction:*"),
    ("*Notes*:", "*Correct*:"),
    ("Notes:", "Correction:"),
    ("*The notes say:*", "*Correct:*"),
    ("*Notes (as OCR'd):*", "*Correct (slide 12):*"),
])
def test_erratum_field_label_variants(notes_label, correct_label):
    src = f"> **Erratum 2.1 — t.**\n> {notes_label} wrong $K$.\n> {correct_label} right $K$."
    [e] = parse_errata(notebook(src))
    assert (e.notes, e.correct) == ("wrong $K$.", "right $K$.")


def test_erratum_without_fields_and_box_end():
    src = "> **Erratum 6.1 — Windup.** Explained in prose only.\n\nAfter the box: *Correct:* no."
    [e] = parse_errata(notebook(src))
    assert (e.notes, e.correct) == ("", "")


def test_several_errata_in_one_cell_and_cells():
    nb = notebook(
        "> **Erratum 7.1 — First.**\n> *Correct:* one.\n\n"
        "> **Erratum 7.2 — Second.**\n> *Correct:* two.",
        ("code", "# > **Erratum 9.9 — in code, ignored.**"),
        "Prose that mentions Erratum 7.1 — is not a header.",
        "> **Erratum 7.3 — Third.**\n> *Notes:* three.",
    )
    errata = parse_errata(nb)
    assert [(e.number, e.cell_index) for e in errata] == [("7.1", 0), ("7.2", 0), ("7.3", 3)]
    assert [e.correct for e in errata] == ["one.", "two.", ""]


def test_html_erratum():
    src = ('<div class="note erratum" style="x">\n<b>Erratum 4.1 — The augmented matrix.</b>\n'
           "<p><em>Notes:</em> a <code>1</code> in $A_{aug}$.</p>\n"
           "<p><em>Correct</em>: $C$ &amp; not 1.</p></div>\n\nAfter.")
    [e] = parse_errata(notebook(src))
    assert (e.number, e.title, e.anchor) == ("4.1", "The augmented matrix", "erratum-4-1")
    assert e.notes == "a 1 in $A_{aug}$."
    assert e.correct == "$C$ & not 1."


def test_html_without_erratum_header_is_ignored():
    assert parse_errata(notebook('<div class="erratum">nothing numbered here</div>')) == []
    assert parse_errata(notebook('<div class="errata-list">Erratum 1.1 — x.</div>')) == []


def test_anchors_inserted_unique_and_rendered():
    nb = notebook(
        "> **Erratum 1.1 — A.**\n> *Correct:* a.",
        "> **Erratum 1.1 — Same number again.**",
        '<div class="erratum"><strong>Erratum 1.2 — Html.</strong></div>',
    )
    errata = add_erratum_anchors(nb)
    assert [e.anchor for e in errata] == ["erratum-1-1", "erratum-1-1-2", "erratum-1-2"]
    for cell, e in zip(nb.cells, errata, strict=True):
        assert f'id="{e.anchor}"' in cell.source
        rendered = markdown2html_mistune(cell.source)
        assert f'<a id="{e.anchor}"' in rendered
    assert "<blockquote>" in markdown2html_mistune(nb.cells[0].source)
    # the anchored source still parses to the same errata
    assert [e.number for e in parse_errata(nb)] == ["1.1", "1.1", "1.2"]
    assert parse_errata(nb)[0].correct == "a."


# -- links -------------------------------------------------------------------------------------


@pytest.mark.parametrize("before, after", [
    ("[next](02-regulator.ipynb)", "[next](02-regulator.html)"),
    ("[s](./02-regulator.ipynb#sliders)", "[s](02-regulator.html#sliders)"),
    ("[s](../notebooks/02-regulator.ipynb)", "[s](02-regulator.html)"),
    ("[index](../README.md)", "[index](index.html)"),
    ("[index](README.md#notebooks)", "[index](index.html#notebooks)"),
    ("[index](00-index.ipynb)", "[index](index.html)"),
    ("[index](index.ipynb)", "[index](index.html)"),
    ("[t](02-regulator.ipynb \"Regulator\")", "[t](02-regulator.html \"Regulator\")"),
    ("[<x>](<02-regulator.ipynb>)", "[<x>](<02-regulator.html>)"),
    ('<a href="02-regulator.ipynb">n</a>', '<a href="02-regulator.html">n</a>'),
    ("<a href='../README.md'>i</a>", "<a href='index.html'>i</a>"),
    ("[py](https://python-control.org/x.ipynb)", "[py](https://python-control.org/x.ipynb)"),
    ("[up](#top)", "[up](#top)"),
    ("![fig](figures/a.png)", "![fig](figures/a.png)"),
    ("[mail](mailto:a@b.c)", "[mail](mailto:a@b.c)"),
])
def test_rewrite_links(before, after):
    assert rewrite_links(before, {"02-regulator.html"}) == (after, [])


def test_rewrite_links_reports_missing_pages():
    source, broken = rewrite_links("[a](01-a.ipynb) [b](09-b.ipynb)", {"01-a.html"})
    assert source == "[a](01-a.html) [b](09-b.html)"
    assert broken == ["09-b.ipynb"]


def test_a_missing_page_is_reported_once_per_target_with_its_count():
    # a draft built alone links its neighbours from its header and its summary
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("[p](07-x.ipynb) [n](08-x.ipynb#Errata)"),
        nbformat.v4.new_markdown_cell("[n](08-x.ipynb#Errata) [me](09-me.ipynb)"),
        nbformat.v4.new_markdown_cell("[n](08-x.ipynb#Errata)")])
    said = []
    prepare_notebook(nb, {"09-me.html"}, warn=said.append)
    assert said == ["link to '07-x.ipynb' has no handout page",
                    "link to '08-x.ipynb#Errata' has no handout page (3 links)"]


def test_try_this_sections_say_what_the_offline_sliders_cannot_do():
    from ctrlnb.handouts.build import TRY_OFFLINE

    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("## Try this\n\n1. Put both poles at $-8$."),
        nbformat.v4.new_markdown_cell("See [Try this](#Try-this) 1."),
        nbformat.v4.new_markdown_cell("## Try thistle")])
    prepare_notebook(nb, set())
    assert nb.cells[0].source == f"## Try this\n\n{TRY_OFFLINE}\n\n1. Put both poles at $-8$."
    assert [c.source for c in nb.cells[1:]] == ["See [Try this](#Try-this) 1.", "## Try thistle"]


def test_page_name():
    assert page_name("notebooks/05-sinusoid-tracking.ipynb") == "05-sinusoid-tracking.html"


# -- summaries ---------------------------------------------------------------------------------


def test_summary_skips_navigation_and_quotes():
    nb = notebook(
        "# 03 · Set-point error\n\n"
        "[← 02](02-regulator.ipynb) · [index](../README.md) · [04 →](04-integral-action.ipynb)\n\n"
        "> Lecture section 3.\n\n"
        "Full-state feedback leaves an error of $e = -(A-BK)^{-1} A x_{des}$. It is half here."
    )
    assert notebook_summary(nb) == (
        "03 · Set-point error",
        "Full-state feedback leaves an error of $e = -(A-BK)^{-1} A x_{des}$.",
    )


def test_summary_sentence_rules():
    nb = notebook("## Title #", "Gains, e.g. $K = [6. 5]$, i.e. two numbers. Next sentence.")
    assert notebook_summary(nb) == (
        "Title", "Gains, e.g. $K = [6. 5]$, i.e. two numbers.")
    long = notebook("word " * 200)
    assert len(notebook_summary(long, "x")[1]) <= 240


def test_summary_metadata_and_fallback():
    nb = notebook("no heading, a sentence here", ctrlnb={"summary": "From metadata."})
    assert notebook_summary(nb, fallback_title="07-actuator") == ("07-actuator", "From metadata.")
    nb = notebook("# Heading", ctrlnb={"title": "Meta title"})
    assert notebook_summary(nb) == ("Meta title", "")


def test_summary_ignores_code_fences_and_lists():
    nb = notebook("# T\n\n```\nnot. this.\n```\n\n- a list. item.\n\n1. numbered.\n\nReal one.")
    assert notebook_summary(nb)[1] == "Real one."


# -- page content ------------------------------------------------------------------------------


def test_find_remote_resources():
    page = (
        '<script src="https://cdnjs.cloudflare.com/require.js"></script>'
        "<link rel='stylesheet' href='//cdn.example/a.css'>"
        '<img src="http://x.org/a.png"><style>@import "https://f.org/x.css";'
        " .a{background:url( 'https://i.org/b.png')}</style>"
        '<script type="module">await import("https://cdn.jsdelivr.net/m.mjs")</script>'
        '<a href="https://python-control.org">docs</a><img src="data:image/png;base64,AA">'
        '<script src="mathjax/MathJax.js"></script>'
    )
    assert find_remote_resources(page) == [
        "https://cdnjs.cloudflare.com/require.js", "//cdn.example/a.css", "http://x.org/a.png",
        "https://f.org/x.css", "https://i.org/b.png", "https://cdn.jsdelivr.net/m.mjs",
    ]


def test_inline_local_images(tmp_path):
    (tmp_path / "fig").mkdir()
    (tmp_path / "fig" / "a.png").write_bytes(b"\x89PNG\r\n")
    page = '<img src="fig/a.png" alt="a"><img src="missing.png"><img src="https://x/y.png">'
    out = inline_local_images(page, tmp_path)
    assert '<img src="data:image/png;base64,iVBORw0K" alt="a">' in out
    assert '<img src="missing.png">' in out and '<img src="https://x/y.png">' in out


def test_make_offline_leaves_other_pages_alone():
    page = "<head></head><body>nothing</body>"
    assert make_offline(page) == page


def _executed_notebook():
    nb = notebook(
        "# 02 · Regulator\n\n[← 01](01-controllability.ipynb) | [index](../README.md)\n\n"
        "Pole placement.",
        ("code", "print('SECRET_SOURCE_MARKER')"),
        "> **Erratum 2.1 — Gain.**\n> *Correct:* $K = [6, 5]$.",
        ("code", "widget_cell()"),
    )
    nb.cells[1].outputs = [v4.new_output("stream", name="stdout", text="OUTPUT_MARKER\n")]
    nb.cells[3].outputs = [v4.new_output("display_data", data={
        "text/plain": "IntSlider(value=0)",
        "application/vnd.jupyter.widget-view+json": {"version_major": 2, "version_minor": 0,
                                                     "model_id": "abc"}})]
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {
        "version_major": 2, "version_minor": 0, "state": {}}}
    return nb


def test_export_page_is_offline_and_hides_code(tmp_path):
    nb = _executed_notebook()
    warnings = []
    errata = prepare_notebook(nb, {"01-controllability.html", "02-regulator.html"},
                              warn=warnings.append)
    assert [e.anchor for e in errata] == ["erratum-2-1"] and warnings == []
    assert "widgets" not in nb.metadata
    page = export_page(nb, tmp_path, "02-regulator")
    assert find_remote_resources(page) == []
    for banned in ("require.js", "widget-state+json", "widget-view+json", "unpkg", "jsdelivr",
                   "cdnjs", "mermaid"):
        assert banned not in page, banned
    assert "SECRET_SOURCE_MARKER" not in page and "OUTPUT_MARKER" in page
    assert 'href="01-controllability.html"' in page and 'href="index.html"' in page
    assert ".ipynb" not in page
    assert 'id="erratum-2-1"' in page
    assert 'src="mathjax/MathJax.js?config=' in page
    assert "ctrlnb-widget-placeholder" in page
    shown = export_page(_executed_notebook(), tmp_path, "02-regulator", show_code=True)
    assert "SECRET_SOURCE_MARKER" in shown


def test_copy_mathjax_has_what_the_page_loads(tmp_path):
    root = copy_mathjax(tmp_path / "mathjax")
    for rel in ("MathJax.js", "config/TeX-AMS-MML_HTMLorMML-full.js", "config/Safe.js",
                "extensions/Safe.js", "jax/output/HTML-CSS/fonts/STIX-Web/fontdata.js",
                "jax/input/TeX/config.js", "fonts/HTML-CSS/STIX-Web/woff"):
        assert (root / rel).exists(), rel
    assert not (root / "extensions" / "a11y").exists()
    size = sum(f.stat().st_size for f in root.rglob("*") if f.is_file())
    assert size < 6_000_000


def test_swap_into_place(tmp_path):
    target = tmp_path / "handouts"
    target.mkdir()
    (target / "old.html").write_text("old")
    built = tmp_path / ".new"
    built.mkdir()
    (built / "new.html").write_text("new")
    swap_into_place(built, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["handouts"]
    assert [p.name for p in target.iterdir()] == ["new.html"]


# -- the build (executes a kernel) -------------------------------------------------------------


def _write(folder, name, nb):
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / name)
    return folder / name


def test_build_writes_pages_index_and_leaves_notebooks_alone(tmp_path):
    src = tmp_path / "notebooks"
    _write(src, "01-first.ipynb", notebook(
        "# 01 · First\n\n[next](02-second.ipynb) | [index](../README.md)\n\nIt computes $x^2$.",
        ("code", "import os\nprint('HANDOUT', os.environ.get('CTRLNB_HANDOUT'))\n"
                 "print(open('data.txt').read())"),
        "> **Erratum 1.1 — Squares.**\n> *Notes:* $x^2 < 0$.\n> *Correct:* $x^2 \\ge 0$.",
    ))
    _write(src, "02-second.ipynb", notebook("# 02 · Second\n\n[back](01-first.ipynb)\n\nDone."))
    (src / "data.txt").write_text("RELATIVE_PATH_OK")
    before = {p.name: p.read_bytes() for p in src.iterdir()}
    lines = []
    report = build_handouts(tmp_path / "out", src, jobs=1, progress=lines.append)
    assert {p.name: p.read_bytes() for p in src.iterdir()} == before
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir()) == [
        ".ctrlnb-handouts", "01-first.html", "02-second.html", "index.html", "mathjax"]
    first = (out / "01-first.html").read_text()
    assert "HANDOUT 1" in first and "RELATIVE_PATH_OK" in first
    assert 'href="02-second.html"' in first and 'id="erratum-1-1"' in first
    assert [(p.page, len(p.errata)) for p in report.pages] == [
        ("01-first.html", 1), ("02-second.html", 0)]
    assert all(p.nbytes == (out / p.page).stat().st_size for p in report.pages)
    index = (out / "index.html").read_text()
    assert 'href="01-first.html#erratum-1-1"' in index and "Squares" in index
    assert "01 · First" in index and "It computes $x^2$." in index
    assert find_remote_resources(index) == []
    assert any("01-first.ipynb executed" in line for line in lines)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]


def test_failing_notebook_names_cell_and_keeps_previous_handouts(tmp_path):
    src = tmp_path / "notebooks"
    _write(src, "01-ok.ipynb", notebook("# ok", ("code", "x = 1")))
    _write(src, "02-bad.ipynb", notebook(
        "# bad", ("code", "y = 2"), ("code", "\n# divide\n1 / 0"), ("code", "z = 3")))
    out = tmp_path / "out"
    out.mkdir()
    (out / "index.html").write_text("PREVIOUS")
    with pytest.raises(HandoutBuildError) as info:
        build_handouts(out, src, progress=None)
    message = str(info.value)
    assert "02-bad.ipynb" in message and "index 2" in message and "'# divide'" in message
    assert "ZeroDivisionError" in message
    assert (out / "index.html").read_text() == "PREVIOUS"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notebooks", "out"]


def test_oversize_page_fails_clearly(tmp_path):
    src = tmp_path / "notebooks"
    _write(src, "01-big.ipynb", notebook("# big", ("code", "print('x' * 5000)")))
    with pytest.raises(HandoutBuildError, match=r"01-big\.html \(\d\.\d\d MB\).*fewer explorer"):
        build_handouts(tmp_path / "out", src, max_page_bytes=2000, progress=None)
    assert not (tmp_path / "out").exists()


def test_no_notebooks_is_an_error(tmp_path):
    with pytest.raises(HandoutBuildError, match="no notebooks found"):
        build_handouts(tmp_path / "out", tmp_path, progress=None)


def test_page_html_has_no_leftover_ipynb_links(tmp_path):
    nb = notebook("[a](01-x.ipynb) and <a href=\"../README.md\">i</a>")
    prepare_notebook(nb, {"01-x.html"})
    page = export_page(nb, tmp_path, "x")
    assert not re.search(r"href=\"[^\"]*\.ipynb", page)


def test_coroutines_run_inside_a_running_loop():
    # a kernel or Playwright's sync API may hold a running loop on the calling thread
    from ctrlnb.handouts.build import _run

    async def inner():
        return 42

    async def outer():
        return _run(inner)

    assert _run(inner) == 42
    with ThreadPoolExecutor(1) as pool:  # a thread of our own, where outer's loop can run
        assert pool.submit(asyncio.run, outer()).result() == 42


@pytest.mark.parametrize(("call", "message"), [
    (lambda: page_name(None), r"page_name: notebook must be a path \(a str or pathlib.Path\), "
                              r"e.g. 'notebooks/02-regulator.ipynb'; got None\."),
    (lambda: find_notebooks(3), r"find_notebooks: folder must be a path .* got 3\."),
    (lambda: rewrite_links(None, []), r"rewrite_links: source must be text \(a str\); got "
                                      r"NoneType None\."),
    # one page name for the list: each of its letters was a page, and the link "broken"
    (lambda: rewrite_links("[a](02-x.ipynb)", "02-x.html"),
     r"pages must be a list of page names; got the one str '02-x.html': put it in a list, "
     r"\['02-x.html'\]\."),
    (lambda: rewrite_links("", [2]), r"pages must hold page names \(str\); got 2\."),
    (lambda: find_remote_resources(b"<html>"), r"page must be text \(a str\); got bytes"),
    (lambda: parse_errata({}), r"parse_errata: nb must be a notebook as nbformat.read\(path, "
                               r"as_version=4\) returns it; got dict \{\}\. Read the file"),
    (lambda: notebook_summary("02-regulator.ipynb"), r"notebook_summary: nb must be a notebook"),
    (lambda: notebook_summary(notebook(), fallback_title=2), r"fallback_title must be text"),
    (lambda: add_erratum_anchors("x"), r"add_erratum_anchors: nb must be a notebook"),
])
def test_the_public_helpers_refuse_what_they_cannot_read(call, message):
    with pytest.raises(ControlInputError, match=message):
        call()


def test_build_handouts_names_a_bad_argument_before_anything_runs(tmp_path):
    with pytest.raises(ArgumentError, match=r"There is no argument 'notebook'; did you mean "
                                            r"notebooks=\?"):
        build_handouts(tmp_path / "out", notebook="notebooks")
    with pytest.raises(HandoutBuildError, match=r"target \(the handouts folder\) must be a "
                                                r"path .* e.g. 'build/handouts'; got None"):
        build_handouts(target=None)
    with pytest.raises(HandoutBuildError, match=r"notebooks \(the notebooks folder\) must be "):
        build_handouts(tmp_path / "out", notebooks=["a.ipynb"])
    assert not (tmp_path / "out").exists()


def test_build_refuses_targets_it_must_not_replace(tmp_path):
    # the build replaces its whole target: never the notebooks, nor a folder of other files
    notebooks = tmp_path / "nbs"
    notebooks.mkdir()
    nbformat.write(nbformat.v4.new_notebook(), notebooks / "01-a.ipynb")
    (notebooks / "keep-me.txt").write_text("mine")
    for target in (notebooks, tmp_path, notebooks / "handouts"):
        with pytest.raises(HandoutBuildError, match="must be a folder of its own"):
            build_handouts(target, notebooks, progress=None)
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "notes.txt").write_text("mine")
    with pytest.raises(HandoutBuildError, match="holds files that are not handouts .*notes.txt"):
        build_handouts(docs, notebooks, progress=None)
    assert (notebooks / "keep-me.txt").read_text() == "mine" and (docs / "notes.txt").exists()
    for kwargs, match in [({"jobs": "2"}, r"jobs .* must be a whole number; got '2'"),
                          ({"jobs": 1.5}, r"jobs .* must be a whole number"),
                          ({"max_page_bytes": "5MB"}, "max_page_bytes must be a number"),
                          ({"progress": 5}, "progress must be a function")]:
        with pytest.raises(HandoutBuildError, match=match):
            build_handouts(tmp_path / "out", notebooks, **kwargs)
    assert not any(p.name.startswith(".out.new-") for p in tmp_path.iterdir())


def test_pages_keep_keyboard_and_screen_reader_users_in_mind(tmp_path):
    """Accessibility review: a figure says what it is (nbconvert's alt had been "No description
    has been provided for this image"), Markdown and images are not Tab stops (hundreds stood
    before the explorer's controls), printed text keeps its stop (it may scroll), and MathJax
    leaves formulas out of the tab order and gives screen readers their MathML."""
    png = base64.b64encode(b"\x89PNG\r\n\x1a\n" + b"\0" * 16).decode()
    nb = notebook("# 03 · Set point\n\n## The lecture's example $x_{des} = 4$",
                  ("code", "fig"), ("code", "print(K)"))
    nb.cells[1].outputs = [v4.new_output("display_data", data={
        "image/png": png, "text/plain": "<Figure size 900x500 with 2 Axes>"})]
    nb.cells[2].outputs = [v4.new_output("stream", name="stdout", text="[[3. 3.]]\n")]
    prepare_notebook(nb, set())
    page = export_page(nb, tmp_path, "03-set-point-error")
    assert "alt=\"Figure with 2 panels, in the section 'The lecture's example x des = 4'\"" in page
    assert "No description has been provided" not in page
    stops = re.findall(r'<div\b[^>]*tabindex="0"[^>]*>', page)
    assert len(stops) == 1 and "jp-OutputArea-output" in stops[0]        # the printed K
    assert "assistiveMML: true, inTabOrder: false" in page
    # an author's own text alternative wins
    nb = notebook(("code", "fig"))
    nb.cells[0].metadata["ctrlnb"] = {"alt": "x1 rises to 2, half of x_des"}
    nb.cells[0].outputs = [v4.new_output("display_data", data={"image/png": png})]
    prepare_notebook(nb, set())
    assert 'alt="x1 rises to 2, half of x_des"' in export_page(nb, tmp_path, "x")


def test_the_animation_slider_gets_a_name():
    page = ('<img alt="No description has been provided for this image" id="_anim_img1f"/>'
            '<input id="_anim_slider" type="range" class="anim-slider" name="points" min="0">'
            '<input type="range" aria-label="mine" class="anim-slider">')
    offline = make_offline(page)
    assert offline.count('aria-label="animation frame"') == 1 and 'aria-label="mine"' in offline
    assert '<img alt="Animation: the buttons below play it' in offline


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_blank_line_ends_an_erratum_field():
    # prose after a blank line of the box is not part of what the notes say
    src = ("> **Erratum 2.2 — Gain.**\n> *Notes:* wrong $K$.\n>\n"
           "> The slide has it twice.\n>\n> *Correct:* right $K$.")
    [e] = parse_errata(notebook(src))
    assert (e.notes, e.correct) == ("wrong $K$.", "right $K$.")


def test_the_index_gives_every_erratum_row_its_own_id(tmp_path):
    # two pages with an erratum of the same number: the table rows need distinct ids
    e = Erratum("1.1", "Same number", "", "", "erratum-1-1", 0)
    pages = [PageReport(f"0{n}-x.ipynb", f"0{n}-x.html", f"0{n}", "", 1, 0.0, (e,))
             for n in (1, 2)]
    text = write_index(tmp_path, pages).read_text()
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids)), ids
    assert 'href="01-x.html#erratum-1-1"' in text and 'href="02-x.html#erratum-1-1"' in text


@pytest.mark.parametrize("axes, alt", [(1, "Figure, in the section 'Poles'"),
                                       (2, "Figure with 2 panels, in the section 'Poles'"),
                                       (3, "Figure with 3 panels, in the section 'Poles'")])
def test_a_figure_alt_counts_its_panels_in_words(axes, alt):
    # one axes is "Figure", not "Figure with 1 panels"
    out = {"data": {"text/plain": f"<Figure size 640x480 with {axes} Axes>"}}
    assert figure_alt(v4.new_code_cell("fig"), "Poles", out) == alt


def test_inline_local_images_ignores_a_query_and_a_fragment(tmp_path):
    # "a.png?v=2" and "a.png#x" name the file a.png
    (tmp_path / "a.png").write_bytes(b"\x89PNG\r\n")
    out = inline_local_images('<img src="a.png?v=2"><img src="a.png#x">', tmp_path)
    assert out.count('src="data:image/png;base64,iVBORw0K"') == 2


def test_html_and_markdown_errata_of_one_cell_keep_their_order_and_anchors():
    # an HTML erratum above a Markdown one: parsed in that order, each anchor before its own
    nb = notebook('<div class="erratum"><b>Erratum 2.1 — Html first.</b></div>\n\n'
                  "> **Erratum 2.2 — Markdown second.**\n> *Correct:* two.")
    assert [e.number for e in parse_errata(nb)] == ["2.1", "2.2"]
    assert [e.anchor for e in add_erratum_anchors(nb)] == ["erratum-2-1", "erratum-2-2"]
    src = nb.cells[0].source
    assert (src.index('id="erratum-2-1"') < src.index("Erratum 2.1")
            < src.index('id="erratum-2-2"') < src.index("Erratum 2.2"))
    assert [e.number for e in parse_errata(nb)] == ["2.1", "2.2"]


# From a third mutation review: the build's own refusals, each checked where it decides

def test_a_page_that_would_load_a_remote_resource_fails_the_build(tmp_path):
    # a third-party output that links a CDN script: refused by name, the old handouts kept
    src = tmp_path / "notebooks"
    _write(src, "01-cdn.ipynb", notebook("# cdn", ("code", (
        "from IPython.display import HTML\n"
        "HTML('<script src=\"https://cdn.example.org/lib.js\"></script>')"))))
    out = tmp_path / "out"
    out.mkdir()
    (out / "index.html").write_text("PREVIOUS")
    with pytest.raises(HandoutBuildError, match=r"01-cdn\.html would load 1 remote resource\(s\), "
                                                r"e\.g\. 'https://cdn\.example\.org/lib\.js'; the "
                                                r"handouts must work offline"):
        build_handouts(out, src, progress=None)
    assert (out / "index.html").read_text() == "PREVIOUS"


def test_the_page_size_limit_is_the_limit_given(tmp_path):
    # a page one byte over the limit fails the build; at exactly the limit it builds
    src = tmp_path / "notebooks"
    _write(src, "01-page.ipynb", notebook("# page", ("code", "print('x' * 5000)")))
    size = build_handouts(tmp_path / "out", src, max_page_bytes=None, progress=None).pages[0].nbytes
    with pytest.raises(HandoutBuildError, match=r"page\(s\) over the .* limit: 01-page\.html"):
        build_handouts(tmp_path / "out", src, max_page_bytes=size - 1, progress=None)
    assert build_handouts(tmp_path / "out", src, max_page_bytes=size,
                          progress=None).pages[0].nbytes == size


def test_find_remote_resources_sees_protocol_relative_sources():
    # "//host/x" loads over the network as surely as "https://host/x"
    page = ('<script src="//cdn.example/lib.js"></script><img src=//img.example/a.png>'
            '<iframe src="//player.example/v"></iframe><img src="/local/a.png">')
    assert find_remote_resources(page) == ["//cdn.example/lib.js", "//img.example/a.png",
                                           "//player.example/v"]


def test_a_swap_that_fails_leaves_the_previous_handouts_in_place(tmp_path):
    target = tmp_path / "handouts"
    target.mkdir()
    (target / "index.html").write_text("PREVIOUS")
    with pytest.raises(OSError):
        swap_into_place(tmp_path / "never-built", target)
    assert (target / "index.html").read_text() == "PREVIOUS"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["handouts"]

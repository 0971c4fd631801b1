"""The handouts in headless Chromium with the network off.

Every page: no request leaves the file system, MathJax typesets every formula (no raw TeX left),
every image decodes, every offline slider swaps its figure, the links between pages resolve, and
the console stays free of errors. Run on the sample course (always) and on the course's own
notebooks (whichever exist).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from ctrlnb.errors import HandoutSizeWarning
from ctrlnb.handouts import find_notebooks
from ctrlnb.handouts.sample import SAMPLE_ERRATA
from ctrlnb.widgets.offline import _is

COURSE = [p.name for p in find_notebooks(Path(__file__).resolve().parents[2] / "notebooks")]

SAMPLE_PAGES = ["01-sample-math.html", "02-sample-explorer.html", "index.html"]
COURSE_PAGES = [Path(name).stem + ".html" for name in COURSE] + (["index.html"] if COURSE else [])
_NO_COURSE = [pytest.param("none", marks=pytest.mark.skip(reason="no notebooks in notebooks/"))]

_RAW_TEX = re.compile(r"\$\$|\\begin\{|\\end\{|\\frac\{|(?<![\w$])\$[^$\s][^$\n]{0,80}\$(?![\w$])")


def check_offline_page(opened) -> None:
    """All the checks a handout page must pass (see the module docstring)."""
    page = opened.page
    # mathematics: every TeX source MathJax found was typeset, none failed, none left raw
    state = page.evaluate("""() => ({
        sources: document.querySelectorAll('script[type^="math/tex"]').length,
        rendered: document.querySelectorAll('.MathJax, .MathJax_Display').length,
        errors: document.querySelectorAll('.MathJax .merror, .MathJax_Error').length,
        prose: Array.from(document.querySelectorAll('.jp-RenderedMarkdown, .jp-MarkdownOutput,'
                                                    + ' body > p, table, li'))
                    .map(e => e.innerText).join('\\n'),
        text: document.body.innerText,
    })""")
    assert state["errors"] == 0, "MathJax reported a TeX error"
    assert state["rendered"] >= state["sources"]
    raw = _RAW_TEX.findall(state["prose"]) + re.findall(r"\$\$|\\begin\{", state["text"])
    assert raw == [], f"raw TeX visible: {raw[:5]}"
    # images: every <img> decoded
    broken = page.evaluate("""() => Array.from(document.images)
        .filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src.slice(0, 80))""")
    assert broken == [], f"images that do not decode: {broken}"
    # offline sliders: each range input swaps its explorer's figure
    explorers = page.locator(".ctrlnb-offline-explorer")
    for k in range(explorers.count()):
        explorer = explorers.nth(k)
        ranges = explorer.locator('input[type="range"]')
        assert ranges.count() >= 1 or explorer.locator("input, select").count() >= 1
        for j in range(ranges.count()):
            # every position of the slider, in turn: at least one must swap the figure (an end
            # of a range may legitimately draw the same picture as the default)
            seen = ranges.nth(j).evaluate("""(el) => {
                const img = el.closest('.ctrlnb-offline-explorer')
                              .querySelector('img.ctrlnb-offline-image');
                const start = el.value, seen = [img.src];
                for (let v = Number(el.min); v <= Number(el.max); v++) {
                    el.value = String(v);
                    el.dispatchEvent(new Event('input', {bubbles: true}));
                    seen.push(img.src);
                }
                el.value = start;
                el.dispatchEvent(new Event('input', {bubbles: true}));
                return seen; }""")
            name = ranges.nth(j).get_attribute("data-ctrlnb-control")
            assert len(set(seen)) > 1, (
                f"explorer {k}: no position of slider {name!r} changes the figure (with the "
                f"other controls at their defaults)")
            assert all(src.startswith("data:image/png;base64,") for src in seen)
    check_offline_states(page)
    check_accessible(page)
    # nothing left the file system, nothing failed to load, nothing complained
    assert opened.blocked == [], f"requests that left the file: {opened.blocked}"
    assert opened.failed == [], f"resources that failed to load: {opened.failed}"
    assert opened.errors == [], f"console errors: {opened.errors}"


#: Tab stops a keyboard user may pass before an explorer's first control: the navigation and
#: the text's links and printed outputs, not every formula and cell: 57 in 08 and 53 in 01, where
#: there had been 402 and 358.
TAB_STOPS_BEFORE_CONTROLS = 80


def check_accessible(page) -> None:
    """The accessibility review's findings stay fixed: formulas are not Tab stops and carry
    MathML for screen readers; images have a real text alternative; an offline slider's value
    and banner are read out as shown."""
    state = page.evaluate("""() => {
        const focusable = Array.from(document.querySelectorAll(
            'a[href], input, select, button, textarea, [tabindex]'))
            .filter(e => e.tabIndex >= 0 && !e.disabled);
        const first = focusable.findIndex(e => e.classList.contains('ctrlnb-offline-control'));
        return {
            before: first,
            math: document.querySelectorAll('.MathJax, .MathJax_Display').length,
            mathml: document.querySelectorAll('.MJX_Assistive_MathML').length,
            mathStops: document.querySelectorAll('.MathJax[tabindex="0"]').length,
            plainLinks: Array.from(document.querySelectorAll('.jp-RenderedHTMLCommon p a[href]'))
                .filter(a => !getComputedStyle(a).textDecorationLine.includes('underline'))
                .map(a => a.textContent),
            noAlt: Array.from(document.images).filter(i => !i.alt
                || i.alt.startsWith('No description')).map(i => i.src.slice(0, 40)),
            sliders: Array.from(document.querySelectorAll(
                '.ctrlnb-offline-explorer input[type=range]')).map(el => [
                    el.getAttribute('aria-valuetext'),
                    el.parentNode.querySelector('output').textContent,
                    (el.getAttribute('aria-label') || '').includes('$')]),
            explorers: Array.from(document.querySelectorAll('.ctrlnb-offline-explorer')).map(
                root => {
                    const spec = root.ctrlnbSpec;
                    const img = root.querySelector('img.ctrlnb-offline-image');
                    const frame = spec.frames.findIndex(
                        f => img.src === 'data:image/png;base64,' + f);
                    return [img.alt, spec.banners[frame],
                            root.querySelector('[role=status]').textContent];
                }),
        };
    }""")
    assert state["before"] <= TAB_STOPS_BEFORE_CONTROLS, state["before"]
    assert state["mathStops"] == 0
    assert state["plainLinks"] == [], state["plainLinks"][:5]      # told apart by colour only
    assert state["math"] == 0 or state["mathml"] > 0, "no MathML for screen readers"
    assert state["noAlt"] == [], state["noAlt"]
    for valuetext, shown, tex in state["sliders"]:
        assert valuetext == shown and not tex, (valuetext, shown, tex)
    for alt, banner, status in state["explorers"]:
        assert alt.startswith("Explorer figure at ") and alt.endswith(banner), alt
        assert status == banner, (status, banner)


# A seeded random walk over an offline explorer's controls, in the page itself. After each move
# it checks that the moved control shows the chosen position, that the picture is the frame
# drawn for the positions now shown, and the rules of the page: a slider moved in a setting
# where its frames were drawn keeps the switches and lists (and the sliders paired with it,
# Explorer's handout_pairs, where their combination was drawn, and every other control where the
# positions it leaves are drawn: a setting of handout_combinations); a switch or list changed
# to a setting that was drawn with the slider now shown keeps everything else.
_WALK = """([root, moves]) => {
  const spec = root.ctrlnbSpec;  // the payload, the first picture filled in from the image
  const img = root.querySelector('img.ctrlnb-offline-image');
  const inputs = Array.from(root.querySelectorAll('.ctrlnb-offline-control'));
  const controls = spec.controls;
  const pos = el => el.type === 'checkbox' ? (el.checked ? 1 : 0) : parseInt(el.value, 10);
  const shown = () => inputs.map(pos);
  const frame = st => {
    const i = spec.states[st.join(',')];
    return i === undefined ? null : 'data:image/png;base64,' + spec.frames[i];
  };
  let seed = 12345;  // Park-Miller: exact in double precision
  const rand = n => { seed = (seed * 16807) % 2147483647; return seed % n; };
  const problems = [], seen = new Set();
  for (let step = 0; step < moves; step++) {
    const before = shown();
    seen.add(before.join(','));
    const k = rand(inputs.length), c = controls[k], count = c.labels.length;
    const p = (before[k] + 1 + rand(count - 1)) % count;
    const el = inputs[k];
    if (el.type === 'checkbox') { el.checked = p === 1; }
    else { el.value = String(p); }
    el.dispatchEvent(new Event(el.type === 'range' ? 'input' : 'change'));
    const after = shown();
    const say = what => problems.push(
      `${what}: ${c.name} -> ${p} from [${before}] gave [${after}]`);
    if (after[k] !== p) { say('the control does not show the chosen position'); }
    if (frame(after) === null) { say('no frame for the positions shown'); }
    else if (img.src !== frame(after)) { say('the picture is not the frame of the positions'); }
    // a slider puts the others back to their defaults, but not the sliders drawn with it,
    // and not where the positions it leaves them at are drawn (a prompt's setting)
    const partners = new Set((spec.pairs || []).filter(q => q.includes(k)).flat());
    const expect = before.slice();
    expect[k] = p;
    if (c.kind === 'slider' && frame(expect) === null) {
      controls.forEach((o, j) => {
        if (j !== k && o.kind === 'slider' && !partners.has(j)) { expect[j] = o['default']; }
      });
    }
    if (frame(expect) !== null && after.join(',') !== expect.join(',')) {
      say(c.kind === 'slider' ? 'the switches, lists and paired sliders were not kept'
                              : 'the other controls were not kept');
    }
    if (problems.length >= 10) { break; }
  }
  return {problems: problems, states: seen.size, drawn: Object.keys(spec.states).length};
}"""


def check_offline_states(page, moves: int = 1500) -> list[dict]:
    """Walk every offline explorer on ``page`` (see _WALK); return each walk's report."""
    reports = []
    explorers = page.locator(".ctrlnb-offline-explorer")
    for k in range(explorers.count()):
        report = page.evaluate(_WALK, [explorers.nth(k).element_handle(), moves])
        assert report["problems"] == [], f"explorer {k}: {report['problems']}"
        reports.append(report)
    return reports


def check_local_links(opened, folder: Path) -> None:
    """Every local link points at a file of the handouts and, with a #fragment, an element."""
    links = opened.page.evaluate("""() => Array.from(document.querySelectorAll('a[href]'))
        .map(a => a.href).filter(h => h.startsWith('file:'))""")
    for href in links:
        url = urlparse(href)
        target = Path(unquote(url.path))
        assert target.is_file(), f"link to a missing file: {href}"
        assert target.suffix in (".html", ".png", ".svg"), f"link to a non-page: {href}"
        assert folder.resolve() in target.resolve().parents
        if url.fragment and target.name != Path(unquote(urlparse(opened.page.url).path)).name:
            assert f'id="{url.fragment}"' in target.read_text(encoding="utf-8"), href


def check_animation_plays(opened) -> None:
    """A matplotlib to_jshtml animation has its controls, and "next frame" changes the image."""
    page = opened.page
    animation = page.locator(".animation").first
    assert animation.count() == 1, "no matplotlib animation on the page"
    for label in ("Play", "Pause", "Next frame", "Previous frame", "First frame"):
        assert animation.get_by_role("button", name=label, exact=True).count() == 1, label
    image = animation.locator("img").first
    before = image.get_attribute("src")
    animation.get_by_role("button", name="Next frame", exact=True).click()
    page.wait_for_function("([el, src]) => el.src !== src", arg=[image.element_handle(), before],
                           timeout=5_000)
    animation.get_by_role("button", name="Play", exact=True).click()
    page.wait_for_timeout(300)
    animation.get_by_role("button", name="Pause", exact=True).click()
    icon = page.evaluate("""() => getComputedStyle(
        document.querySelector('.animation .fa-play'), '::before').content""")
    assert icon not in ("", "none", "normal"), "animation buttons have no icons offline"
    assert opened.errors == [] and opened.blocked == []


# -- the sample course ------------------------------------------------------------------------


@pytest.mark.parametrize("name", SAMPLE_PAGES)
def test_sample_page_works_offline(sample_handouts, open_offline, name):
    opened = open_offline(sample_handouts.target / name)
    check_offline_page(opened)
    check_local_links(opened, sample_handouts.target)


def test_sample_has_typeset_math_slider_and_animation(sample_handouts, open_offline):
    math = open_offline(sample_handouts.target / "01-sample-math.html")
    assert math.page.locator(".MathJax_Display").count() >= 2
    check_animation_plays(math)
    explorer = open_offline(sample_handouts.target / "02-sample-explorer.html")
    assert explorer.page.locator(".ctrlnb-offline-explorer input[type=range]").count() == 1
    output = explorer.page.locator(".ctrlnb-offline-explorer output").first
    assert output.inner_text() == "1.0"


def test_sample_slider_keeps_the_toggle_setting(sample_handouts, open_offline):
    """Switch the toggle off, then move the slider: the toggle stays off, and each picture is
    the frame pre-rendered for exactly that combination (slider position, toggle)."""
    opened = open_offline(sample_handouts.target / "02-sample-explorer.html")
    page = opened.page
    root = page.locator(".ctrlnb-offline-explorer").first
    spec = root.evaluate("el => el.ctrlnbSpec")
    toggle = root.locator('input[type="checkbox"]')
    slider = root.locator('input[type="range"]')
    image = root.locator("img.ctrlnb-offline-image")

    def frame(key: str) -> str:
        return "data:image/png;base64," + spec["frames"][spec["states"][key]]

    assert toggle.is_checked()                       # "damped" is on by default
    toggle.click()
    assert not toggle.is_checked()
    top = int(slider.get_attribute("max"))
    shown = []
    for position in range(top + 1):
        slider.evaluate("(el, v) => { el.value = String(v);"
                        " el.dispatchEvent(new Event('input', {bubbles: true})); }", position)
        assert not toggle.is_checked(), f"moving the slider to {position} switched the toggle on"
        assert image.get_attribute("src") == frame(f"{position},0")
        shown.append(image.get_attribute("src"))
    assert len(set(shown)) == top + 1                # every position is its own picture
    toggle.click()                                   # back on: the slider stays where it is
    assert slider.input_value() == str(top)
    assert image.get_attribute("src") == frame(f"{top},1") != shown[-1]
    note = root.locator(".ctrlnb-offline-controls").inner_text()
    assert "The switches and lists keep their setting." in note
    assert opened.errors == []


def test_sample_index_links_to_every_page_and_erratum(sample_handouts, open_offline):
    opened = open_offline(sample_handouts.target / "index.html")
    hrefs = opened.page.evaluate(
        "() => Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))")
    assert {"01-sample-math.html", "02-sample-explorer.html"} <= set(hrefs)
    for page, anchor in SAMPLE_ERRATA:
        assert f"{page}#{anchor}" in hrefs
    rows = opened.page.locator("table.ctrlnb-errata tbody tr")
    assert rows.count() == len(SAMPLE_ERRATA)
    # following an erratum link lands on the erratum
    opened.page.locator(f'a[href="{SAMPLE_ERRATA[0][0]}#{SAMPLE_ERRATA[0][1]}"]').first.click()
    opened.page.wait_for_selector("body[data-mathjax='done']", state="attached")
    assert opened.page.url.endswith(f"{SAMPLE_ERRATA[0][0]}#{SAMPLE_ERRATA[0][1]}")
    assert opened.page.locator(f"#{SAMPLE_ERRATA[0][1]}").count() == 1


def test_sample_navigation_header_links_between_pages(sample_handouts, open_offline):
    opened = open_offline(sample_handouts.target / "01-sample-math.html")
    opened.page.get_by_role("link", name="next: the explorer →").click()
    opened.page.wait_for_selector("body[data-mathjax='done']", state="attached")
    assert opened.page.url.endswith("/02-sample-explorer.html")
    opened.page.get_by_role("link", name="index", exact=True).last.click()
    assert opened.page.url.endswith("/index.html")


# -- the course's notebooks -------------------------------------------------------------------


@pytest.mark.parametrize("name", COURSE_PAGES or _NO_COURSE)
def test_course_page_works_offline(course_handouts, open_offline, name):
    opened = open_offline(course_handouts.target / name)
    if name.startswith("08-"):  # the arm's animation plays offline
        check_animation_plays(opened)
    check_offline_page(opened)
    check_local_links(opened, course_handouts.target)


def test_a_link_to_an_erratum_shows_the_top_of_its_box(course_handouts, open_offline):
    """The index's link to Erratum 5.1 scrolled its anchor to the window's top edge, and the
    box's first line, a matrix taller than the text, was cut by it (15 px above the window)."""
    if not COURSE_PAGES:
        pytest.skip("no notebooks in notebooks/")
    opened = open_offline(course_handouts.target / "05-sinusoid-tracking.html")
    top = opened.page.evaluate("""() => {
        location.hash = 'erratum-5-1';        // what following the index's link does
        return document.getElementById('erratum-5-1').closest('blockquote')
            .getBoundingClientRect().top; }""")
    assert top >= 0, f"Erratum 5.1's box starts {-top:.0f} px above the window"


@pytest.mark.parametrize(("name", "p1", "p2"), [("02-regulator.html", "-8.0", "-8.0"),
                                                 ("03-set-point-error.html", "-1.0", "-6.0"),
                                                 ("03-set-point-error.html", "-8.0", "-8.0")])
def test_course_poles_move_together_for_the_try_this_prompts(course_handouts, open_offline,
                                                              name, p1, p2):
    """02's Try this 2 (both poles at -8) and 03's 1 and 2 (-1 and -6; both at -8) on the
    offline page: each pole keeps the other's position, and the picture is that state's."""
    if not COURSE_PAGES:
        pytest.skip("no notebooks in notebooks/")
    opened = open_offline(course_handouts.target / name)
    root = opened.page.locator(".ctrlnb-offline-explorer")
    spec = root.evaluate("el => el.ctrlnbSpec")
    names = [c["name"] for c in spec["controls"]]
    for pole, label in (("p1", p1), ("p2", p2)):
        position = spec["controls"][names.index(pole)]["labels"].index(label)
        root.locator(f'input[data-ctrlnb-control="{pole}"]').evaluate(
            f"el => {{ el.value = '{position}'; el.dispatchEvent(new Event('input')); }}")
    outputs = {c: root.locator(f'input[data-ctrlnb-control="{c}"] + output').inner_text()
               for c in ("p1", "p2")}
    assert outputs == {"p1": p1, "p2": p2}
    shown = root.evaluate("""el => Array.from(el.querySelectorAll('.ctrlnb-offline-control'))
        .map(c => c.type === 'checkbox' ? (c.checked ? 1 : 0) : parseInt(c.value, 10))""")
    frame = spec["frames"][spec["states"][",".join(map(str, shown))]]
    assert root.locator("img.ctrlnb-offline-image").get_attribute("src").endswith(frame)
    note = root.locator(".ctrlnb-offline-controls").inner_text()
    assert "pole p1 and pole p2 move together: every combination of their positions is drawn" \
        in note
    assert opened.errors == [] and opened.blocked == []


#: The course's "Try this" prompts, as a reader of the offline page would follow them: the
#: controls set in this order, then, if named, one control moved through the labels given
#: ("all": every position it has) while the others hold; and the clause of the note under the
#: sliders that names the setting (the explorers' handout_combinations), if it sets several
_COURSE_PROMPTS = [
    ("01-controllability.html", [("k", "0.05")], ("T", "all"),                   # Try this 2
     "time allowed T at each of its positions once coupling (spring) k = 0.05 is set"),
    ("05-sinusoid-tracking.html", [("p1", "-8.0"), ("p2", "-8.0")], None,        # Try this 2
     "pole p1 = -8.0 with pole p2 = -8.0 (either alone or both, in either order)"),
    ("05-sinusoid-tracking.html", [("p2", "-8.0"), ("p1", "-8.0")], None,
     "pole p1 = -8.0 with pole p2 = -8.0 (either alone or both, in either order)"),
    ("06-actuator-saturation.html", [("limit", "4.0"), ("x_des", "1.0")],        # Try this 3
     ("method", "all"), "anti-windup at each of its settings once limit |u| ≤ 4.0 and set "
                        "point x des = 1.0 are set"),
    ("06-actuator-saturation.html", [("method", "back-calculation"), ("x_des", "1.0"),
                                     ("limit", "4.0")], None, "anti-windup at each of"),
    ("08-two-link-tracking.html", [("Kd", "40"), ("payload", "50"), ("Kp", "400")], None,  # 1
     "controller = computed torque PD with K P (computed torque) = 400, K D / K v = 40 and "
     "unmodelled payload (% of m2) = 50 (each alone or together, in any order)"),
    ("08-two-link-tracking.html", [("controller", "computed torque PID"), ("Kp", "10"),
                                   ("Kd", "2")], ("Ki", ["0", "10", "20", "30", "40"]),  # 2
     "K I (PID) at 0, 10, 20, 30 and 40 once controller = computed torque PID, K P (computed "
     "torque) = 10 and K D / K v = 2 are set"),
    ("08-two-link-tracking.html", [("controller", "Slotine-Li"), ("payload", "50")],
     ("Lambda", "all"), "Lambda (Slotine-Li, passivity) at each of its positions once "
                        "controller = Slotine-Li and unmodelled payload (% of m2) = 50 are set"),
    ("08-two-link-tracking.html", [("controller", "passivity-based"), ("payload", "50")],
     ("Lambda", "all"), "once controller = passivity-based and"),                 # 4, after 3
    ("08-two-link-tracking.html", [("saturate", "on"), ("Kp", "400"), ("Kd", "40")], None,  # 5
     "torque limits 25 / 8 N m = on"),
    # prompts that move one control at a time (a slider's marks, the switches' settings): no
    # clause of their own in the note
    ("01-controllability.html", [], ("k", ["0.32", "0.16", "0.08", "0.04", "0.02"]), None),
    ("02-regulator.html", [("p1", "-1.0")], ("p1", ["0.5"]), None),              # Try this 1
    ("02-regulator.html", [("parametrisation", "complex pair: damping ratio, natural "
                                               "frequency"), ("wn", "3.0")],
     ("zeta", ["0.10", "0.50", "1.00", "1.50"]), None),                          # Try this 3
    ("03-set-point-error.html", [], ("p1", ["-0.8"]), None),                    # Try this 3
    ("03-set-point-error.html", [], ("x_des", ["0.0", "-2.5"]), None),           # Try this 4
    ("04-integral-action.html", [("d", "5.0")], ("d", ["-5.0"]), None),          # Try this 1
    ("04-integral-action.html", [], ("p3", ["-0.5"]), None),                     # Try this 2
    ("04-integral-action.html", [("integrator", "off")], ("d", ["10.0"]), None),  # Try this 5
    ("05-sinusoid-tracking.html", [("integrator", "on")], ("omega", ["0.2"]), None),  # 3
    ("05-sinusoid-tracking.html", [("feedforward", "on")], ("omega", ["0.2", "6.0"]), None),
    ("06-actuator-saturation.html", [], ("limit", ["20.0", "46.0", "50.0"]), None),  # 1
    ("06-actuator-saturation.html", [], ("x_des", ["3.4", "4.0"]), None),        # 2, 4
    ("07-actuator-dynamics.html", [("k_u", "0.5")],                              # Try this 1
     ("design", ["re-placed for this K_u"]), None),
    ("07-actuator-dynamics.html", [("design", "ignoring the actuator: K = [24, 23, 7, 0]")],
     ("k_u", ["0.4", "0.5", "0.7"]), None),                                      # Try this 2
    ("07-actuator-dynamics.html", [("design", "re-placed for this K_u")], ("k_u", ["50.0"]),
     None),                                                                      # Try this 3
]


def _set_offline(root, spec, name: str, label: str) -> None:
    """Set one offline control to the position labelled ``label``, as a reader would."""
    names = [c["name"] for c in spec["controls"]]
    control = spec["controls"][names.index(name)]
    position = control["labels"].index(label)
    field = root.locator(f'[data-ctrlnb-control="{name}"]')
    if control["kind"] == "toggle":
        field.evaluate(f"el => {{ el.checked = {str(position == 1).lower()}; "
                       "el.dispatchEvent(new Event('change')); }")
    else:
        field.evaluate(f"el => {{ el.value = '{position}'; el.dispatchEvent(new Event('input'));"
                       " el.dispatchEvent(new Event('change')); }")


def _assert_shows(root, spec, wanted: dict) -> None:
    """The controls show ``wanted`` ({name: label}) and the image is that state's frame."""
    shown = root.evaluate("""el => Array.from(el.querySelectorAll('.ctrlnb-offline-control'))
        .map(c => c.type === 'checkbox' ? (c.checked ? 1 : 0) : parseInt(c.value, 10))""")
    labels = {c["name"]: c["labels"][pos] for c, pos in zip(spec["controls"], shown,
                                                             strict=True)}
    assert {name: labels[name] for name in wanted} == wanted
    key = ",".join(map(str, shown))
    assert key in spec["states"], f"{wanted}: the page fell back to another state"
    src = root.locator("img.ctrlnb-offline-image").get_attribute("src")
    assert src.endswith(spec["frames"][spec["states"][key]])
    # the image's text, written by the page's script, says every setting as Python would
    said = ", ".join(_is(c["spoken"], c["labels"][pos]) for c, pos in zip(spec["controls"],
                                                                           shown, strict=True))
    alt = root.locator("img.ctrlnb-offline-image").get_attribute("alt")
    assert alt.startswith(f"Explorer figure at {said}."), alt


def _prompt_id(prompt) -> str:
    name, steps, sweep, _ = prompt
    return "-".join([name[:2], *(control for control, _ in steps), *(sweep[:1] if sweep else ())])


@pytest.mark.parametrize(("name", "steps", "sweep", "clause"), _COURSE_PROMPTS,
                         ids=[_prompt_id(p) for p in _COURSE_PROMPTS])
def test_course_prompts_work_offline(course_handouts, open_offline, name, steps, sweep, clause):
    """Each such prompt on its offline page: every control keeps the value set, in the order
    given, and the picture is that state's; the note names the prompt's setting (if it sets
    several controls)."""
    if not COURSE_PAGES:
        pytest.skip("no notebooks in notebooks/")
    opened = open_offline(course_handouts.target / name)
    root = opened.page.locator(".ctrlnb-offline-explorer")
    spec = root.evaluate("el => el.ctrlnbSpec")
    wanted: dict = {}
    for control, label in steps:
        _set_offline(root, spec, control, label)
        wanted[control] = label
        _assert_shows(root, spec, wanted)
    if sweep is not None:
        control, labels = sweep
        names = [c["name"] for c in spec["controls"]]
        labels = spec["controls"][names.index(control)]["labels"] if labels == "all" else labels
        for label in labels:
            _set_offline(root, spec, control, label)
            _assert_shows(root, spec, {**wanted, control: label})
    if clause is not None:
        note = root.locator(".ctrlnb-offline-controls").inner_text()
        assert "Also drawn, for the notebook's prompts:" in note and clause in note
    assert opened.errors == [] and opened.blocked == []


def test_course_explorers_keep_every_setting_of_their_switches(course_handouts):
    """Prompts such as 05's "switch the integrator on and slide omega" move a slider in a
    setting of the switches and lists: each course explorer draws its sliders in all of them."""
    for page in course_handouts.pages:
        text = (course_handouts.target / page.page).read_text(encoding="utf-8")
        for kept, of in re.findall(r'data-ctrlnb-settings="(\d+)/(\d+)"', text):
            assert kept == of, f"{page.page}: the sliders are drawn in {kept} of {of} settings"


def test_course_index_lists_every_notebook(course_handouts):
    index = (course_handouts.target / "index.html").read_text(encoding="utf-8")
    for page in course_handouts.pages:
        assert f'href="{page.page}"' in index
    for page, erratum in course_handouts.errata:
        assert f'href="{page.page}#{erratum.anchor}"' in index
        assert f'id="{erratum.anchor}"' in (course_handouts.target / page.page).read_text()


def test_course_index_is_no_wider_than_the_window(course_handouts, open_offline):
    # the errata table's long formulas and code made the page 1819 px wide at 1280 (review)
    opened = open_offline(course_handouts.target / "index.html")
    check_offline_page(opened)
    wide = opened.page.evaluate("[document.documentElement.scrollWidth, window.innerWidth]")
    assert wide[0] <= wide[1], wide


def test_course_index_errata_stack_on_a_phone(course_handouts, open_offline):
    # at 640 px the five columns were 909 px wide: the correction was off screen (review)
    opened = open_offline(course_handouts.target / "index.html")
    opened.page.set_viewport_size({"width": 400, "height": 800})
    opened.page.wait_for_timeout(500)
    cells = opened.page.evaluate("""() => Array.from(
        document.querySelectorAll('table.ctrlnb-errata td')).map(td => {
            const box = td.getBoundingClientRect();
            return [box.left, box.right, getComputedStyle(td).display, td.dataset.label];
        })""")
    assert cells, "no errata in the index"
    width = opened.page.evaluate("window.innerWidth")
    off = [c for c in cells if c[0] < 0 or c[1] > width]
    assert off == [], off[:3]
    assert {c[2] for c in cells} == {"block"}                      # one labelled row each
    assert {c[3] for c in cells} == {"Erratum", "What", "The notes say", "Correction",
                                     "Shown in"}


def _display_tab_stops(page):
    """[(scrolls, tabindex)] of every MathJax display on ``page``."""
    return page.evaluate("""() => Array.from(
        document.querySelectorAll('.MathJax_Display')).map(
            d => [d.scrollWidth > d.clientWidth + 1, d.getAttribute('tabindex')])""")


def _assert_tab_stops_follow_scrolling(displays):
    assert all(tab == "0" for scrolls, tab in displays if scrolls)
    assert all(tab is None for scrolls, tab in displays if not scrolls)


def test_a_wide_equation_on_a_phone_can_be_scrolled_from_the_keyboard(course_handouts,
                                                                       open_offline):
    # the formulas left the tab order, so a display that scrolls on its own is a Tab stop
    opened = open_offline(course_handouts.target / "01-controllability.html", width=400)
    displays = _display_tab_stops(opened.page)
    assert any(scrolls for scrolls, _ in displays), \
        "no display of notebook 01 is wider than a 400 px screen"
    _assert_tab_stops_follow_scrolling(displays)


def test_a_wide_equation_becomes_a_tab_stop_when_the_window_narrows(course_handouts,
                                                                    open_offline):
    # decided again on resize: a laptop window narrowed to a phone's width, then widened
    opened = open_offline(course_handouts.target / "01-controllability.html", width=1280)
    assert not any(scrolls for scrolls, _ in _display_tab_stops(opened.page))
    for width in (400, 1280):
        opened.page.set_viewport_size({"width": width, "height": 900})
        # the resize handler waits for the next frame: wait until the stops are updated
        opened.page.wait_for_function("""() => Array.from(
            document.querySelectorAll('.MathJax_Display')).every(
                d => (d.scrollWidth > d.clientWidth + 1) === (d.getAttribute('tabindex') === '0'))
            """, timeout=10_000)
        displays = _display_tab_stops(opened.page)
        assert any(scrolls for scrolls, _ in displays) == (width == 400)
        _assert_tab_stops_follow_scrolling(displays)


def test_course_pages_under_limit(course_handouts):
    sizes = {p.page: p.nbytes for p in course_handouts.pages}
    assert all(n < 5_000_000 for n in sizes.values()), sizes


# -- the offline explorer's rules, on a small explorer, in each of its plans ------------------


def _gated_explorer(shapes=None, descriptions=None, frames: int = 5, pairs=()):
    """Slider ``a`` acts everywhere; slider ``k`` only with the toggle ``on``; the choice
    ``shape`` scales the curve (``shapes``: its options and their scales; ``descriptions``:
    labels of the controls by name, default their names)."""
    import numpy as np

    from ctrlnb.widgets import Choice, Explorer, Slider, Toggle

    t = np.linspace(0, 4, 41)
    shapes = shapes or {"sin": 1.0, "half": 0.5, "third": 0.33}
    labels = {name: {"description": text} for name, text in (descriptions or {}).items()}

    def compute(a, k, on, shape):
        y = a * np.sin(t) + (k * t if on else 0.0)
        return {"y": y * shapes[shape]}

    def setup(fig):
        ax = fig.add_subplot()
        (line,) = ax.plot(t, 0 * t)
        ax.set_ylim(-3, 12)
        return {"line": line}

    def update(artists, data):
        artists["line"].set_ydata(data["y"])

    return Explorer(compute, setup, update,
                    [Slider("a", 0.0, 2.0, 1.0, step=0.5, **labels.get("a", {})),
                     Slider("k", 0.0, 2.0, 1.0, step=0.5, **labels.get("k", {})),
                     Toggle("on", False, **labels.get("on", {})),
                     Choice("shape", list(shapes), **labels.get("shape", {}))],
                    figsize=(3, 2), dpi=40, handout_dpi=30, handout_frames=frames,
                    handout_pairs=pairs)


def _budget_for(ex, plan: str) -> int:
    size = ex.handout_size()
    if plan == "every setting":
        return 2_500_000
    if plan == "fewest frames":
        return 1
    want = (lambda s: 1 < s["settings"] < s["of"]) if plan == "some settings" \
        else (lambda s: s["settings"] == 1)
    while not want(size):
        size = ex.handout_size(max_bytes=size["bytes"] - 1)
    return size["bytes"] + 200


@pytest.mark.parametrize("plan", ["every setting", "some settings", "defaults only",
                                  "fewest frames"])
def test_offline_explorer_rules_in_every_plan(open_offline, tmp_path, plan):
    ex = _gated_explorer()
    budget = _budget_for(ex, plan)
    if plan == "fewest frames":          # a budget of 1 byte: built over it, and it says so
        with pytest.warns(HandoutSizeWarning, match="even one control at a time, at 3 frames"):
            fragment = ex.to_html(max_bytes=budget)
    else:
        fragment = ex.to_html(max_bytes=budget)
    page_file = tmp_path / "explorer.html"
    page_file.write_text(f'<!DOCTYPE html><html><head><meta charset="utf-8"></head>'
                         f'<body data-mathjax="done">{fragment}</body></html>', encoding="utf-8")
    opened = open_offline(page_file)
    (report,) = check_offline_states(opened.page, moves=600)
    assert report["states"] >= min(report["drawn"], 12)   # the walk went round the plan
    root = opened.page.locator(".ctrlnb-offline-explorer")
    settings = root.get_attribute("data-ctrlnb-settings")
    kept, of = (int(x) for x in settings.split("/"))
    assert of == 6 and {"every setting": kept == 6, "some settings": 1 < kept < 6,
                        "defaults only": kept == 1, "fewest frames": kept == 1}[plan]
    # k changes nothing with "on" off: moving it there shows "on" switched on
    root.locator('input[data-ctrlnb-control="on"]').evaluate(
        "el => { el.checked = false; el.dispatchEvent(new Event('change')); }")
    root.locator('input[data-ctrlnb-control="k"]').evaluate(
        "el => { el.value = '0'; el.dispatchEvent(new Event('input')); }")
    assert root.locator('input[data-ctrlnb-control="on"]').is_checked()
    # ... and a list the context does not name keeps its setting where that state is drawn
    # (the review: 08's torque limits went off when K_I switched the controller to PID)
    shape = root.locator('[data-ctrlnb-control="shape"]')
    for el in ("on", "shape"):
        value = "false" if el == "on" else "'1'"
        prop = "checked" if el == "on" else "value"
        root.locator(f'[data-ctrlnb-control="{el}"]').evaluate(
            f"el => {{ el.{prop} = {value}; el.dispatchEvent(new Event('change')); }}")
    root.locator('input[data-ctrlnb-control="k"]').evaluate(
        "el => { el.value = '0'; el.dispatchEvent(new Event('input')); }")
    assert root.locator('input[data-ctrlnb-control="on"]').is_checked()
    spec = json.loads(root.locator("script.ctrlnb-offline-frames").text_content())
    wanted = [c["default"] for c in spec["controls"]]
    wanted[1:] = [0, 1, 1]                          # k at its first position, on, "half"
    drawn = ",".join(map(str, wanted)) in spec["states"]
    assert drawn or plan != "every setting"
    assert shape.evaluate("el => el.value") == ("1" if drawn else "0")
    note = root.locator(".ctrlnb-offline-controls").inner_text()
    assert "shows the setting where it acts" in note
    assert ("keep their setting." in note) == (plan == "every setting")
    assert opened.errors == [] and opened.blocked == []


def test_paired_sliders_move_together_offline(open_offline, tmp_path):
    """``a`` and ``k`` are drawn together (``k`` acts only with ``on``): moving one keeps the
    other where their combination is drawn, the walk finds every rule kept, and an unpaired
    move (the choice excepted) still puts them back to their defaults."""
    ex = _gated_explorer(pairs=[("a", "k")], frames=3)
    assert ex.handout_size()["pairs"] == {("a", "k"): (3, 3)}   # the three shapes with "on"
    page_file = tmp_path / "explorer.html"
    page_file.write_text(f'<!DOCTYPE html><html><head><meta charset="utf-8"></head>'
                         f'<body data-mathjax="done">{ex.to_html()}</body></html>',
                         encoding="utf-8")
    opened = open_offline(page_file)
    (report,) = check_offline_states(opened.page, moves=600)
    assert report["states"] >= 12
    root = opened.page.locator(".ctrlnb-offline-explorer")

    def move(name: str, position: int) -> None:
        root.locator(f'input[data-ctrlnb-control="{name}"]').evaluate(
            f"el => {{ el.value = '{position}'; el.dispatchEvent(new Event('input')); }}")

    def shown(name: str) -> str:
        return root.locator(f'input[data-ctrlnb-control="{name}"]').evaluate("el => el.value")

    root.locator('input[data-ctrlnb-control="on"]').evaluate(
        "el => { el.checked = false; el.dispatchEvent(new Event('change')); }")
    move("a", 0)
    assert not root.locator('input[data-ctrlnb-control="on"]').is_checked()
    move("k", 2)                      # k acts only with "on": its context switches it on ...
    assert root.locator('input[data-ctrlnb-control="on"]').is_checked()
    assert (shown("a"), shown("k")) == ("0", "2")      # ... and a stays where it was put
    move("a", 2)
    assert (shown("a"), shown("k")) == ("2", "2")
    spec = root.evaluate("el => el.ctrlnbSpec")
    assert spec["pairs"] == [[0, 1]]
    image = root.locator("img.ctrlnb-offline-image").get_attribute("src")
    shape = root.locator('[data-ctrlnb-control="shape"]').evaluate("el => el.value")
    assert image.endswith(spec["frames"][spec["states"][f"2,2,1,{shape}"]])
    note = root.locator(".ctrlnb-offline-controls").inner_text()
    assert "except that a and k move together in 3 of the" not in note
    assert "a and k move together: every combination of their positions is drawn" in note
    assert opened.errors == [] and opened.blocked == []


def test_a_slider_in_two_pairs_keeps_the_partner_whose_pair_is_drawn(open_offline, tmp_path):
    """a, b and c pairwise paired: with a and b moved, moving c keeps one of them (b, whose
    pair with c is drawn) instead of putting both back (the review of handout_pairs)."""
    import numpy as np

    from ctrlnb.widgets import Explorer, Slider

    t = np.linspace(0, 1, 30)

    def setup(fig):
        (line,) = fig.add_subplot().plot(t, t)
        line.axes.set_ylim(-10, 10)
        return {"line": line}

    ex = Explorer(lambda a, b, c: {"y": a * t + b * t**2 + c * np.sin(5 * t)}, setup,
                  lambda art, d: art["line"].set_ydata(d["y"]),
                  [Slider("a", -2.0, 2.0, 0.0), Slider("b", -2.0, 2.0, 0.0),
                   Slider("c", -2.0, 2.0, 0.0)], figsize=(2, 1.5), dpi=30, handout_dpi=30,
                  handout_frames=3, handout_pairs=[("a", "b"), ("b", "c"), ("a", "c")])
    page_file = tmp_path / "explorer.html"
    page_file.write_text(f'<!DOCTYPE html><html><head><meta charset="utf-8"></head>'
                         f'<body data-mathjax="done">{ex.to_html()}</body></html>',
                         encoding="utf-8")
    opened = open_offline(page_file)
    root = opened.page.locator(".ctrlnb-offline-explorer")
    for name, position in (("a", 2), ("b", 2), ("c", 0)):
        root.locator(f'input[data-ctrlnb-control="{name}"]').evaluate(
            f"el => {{ el.value = '{position}'; el.dispatchEvent(new Event('input')); }}")
    shown = root.evaluate("""el => Array.from(el.querySelectorAll('.ctrlnb-offline-control'))
        .map(c => parseInt(c.value, 10))""")
    assert shown in ([2, 1, 0], [1, 2, 0])             # one partner kept, not both reset
    spec = root.evaluate("el => el.ctrlnbSpec")
    image = root.locator("img.ctrlnb-offline-image").get_attribute("src")
    assert image.endswith(spec["frames"][spec["states"][",".join(map(str, shown))]])
    (report,) = check_offline_states(opened.page, moves=600)
    assert opened.errors == [] and opened.blocked == []


def test_a_pair_is_tried_in_its_sliders_context_when_only_the_defaults_are_kept():
    # the review: with only the defaults' setting kept, k (which acts only with "on") was never
    # tried with a, and the note said that the two never act together; they do, with "on"
    plain = _gated_explorer(frames=3)
    budget = _budget_for(plain, "defaults only")
    ex = _gated_explorer(pairs=[("a", "k")], frames=3)
    size = ex.handout_size(max_bytes=budget)
    assert size["settings"] == 1 and size["contexts"]["k"] == {"on": True}
    assert size["pairs"] == {("a", "k"): (0, 1)}
    assert "There is no room on this page for every combination of a and k" in \
        ex.to_html(max_bytes=budget)

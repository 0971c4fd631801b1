"""The offline control of a handout: the plan of pre-rendered frames, their size, the text
alternatives and the labels a screen reader says, and the page's JavaScript
(:meth:`ctrlnb.widgets.Explorer.to_html` uses them).
"""

from __future__ import annotations

import html
import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from .._calls import explains_bad_calls
from ..errors import ControlInputError
from .controls import Slider


@dataclass
class _HandoutPlan:
    """What the offline control draws: the values per control, the sliders' contexts, and
    ``states`` (``{frame key: control values}``, every combination drawn)."""

    values: dict
    contexts: dict
    states: dict
    frames_per_slider: int
    frame: Callable[[Mapping], str]  # control values -> base64 frame (rendered once)
    settings: int  # settings of the toggles and choices that keep their setting (defaults too)
    of: int        # all their settings
    left_out: bool  # a slider is not drawn in some setting: moved there, it shows another
    # per pair of sliders drawn together: (name, name, the settings of the toggles and choices
    # where their grid is drawn ({}: the defaults), in how many of those tried both act)
    pairs: tuple = ()


def size_text(nbytes: float) -> str:
    """A size as a page's reader is told it: megabytes (decimal) from 100 kB, else kilobytes.

    Examples
    --------
    >>> from ctrlnb.widgets.offline import size_text
    >>> size_text(2_834_112), size_text(51_300)
    ('2.83 MB', '51 kB')
    """
    return f"{nbytes / 1e6:.2f} MB" if nbytes >= 100_000 else f"{nbytes / 1e3:.0f} kB"


def _html_bytes(pictures: set, states: Mapping[tuple, Mapping], controls: Sequence,
                messages: Mapping[str, str]) -> int:
    """Size of an offline control with these distinct base64 ``pictures`` and ``states``
    (``{frame key: control values}``) of ``controls``: the pictures and their banners' text
    (``messages``), the states' entries in the payload, each control's spec and markup, and
    the script.

    A state's entry is ``"3,10,0":12,``: each control's position, digit by digit (a
    position is a value's rank among that control's values in the states, which hold every
    position of every control), the commas, quotes and colon, and the index of its picture
    (counted at its longest). A control's spec lists a label and a picture index per
    position."""
    banners = sum(len(json.dumps(messages.get(p, ""))) + 1 for p in pictures)
    index = len(str(max(len(pictures) - 1, 0)))   # a picture's index, at most this long
    keys = len(states) * (len(controls) - 1 + 4 + index)   # commas, quotes, colon, index
    specs = 0
    for i, c in enumerate(controls):
        values = {key[i]: v[c.name] for key, v in states.items()}
        digits = {text: len(str(rank)) for rank, text in enumerate(
            sorted(values, key=lambda text: _sort_key(values[text])))}
        keys += sum(digits[key[i]] for key in states)             # the positions themselves
        copies = 1 if isinstance(c, Slider) else 2       # a list's labels are its options too
        specs += 300 + sum(copies * len(json.dumps(c.label(v))) + index + 2
                           for v in values.values())
    return (sum(len(p) + 3 for p in pictures) + banners + keys + specs + len(_OFFLINE_JS)
            + 2500)


def _sort_key(value):
    """Order of a control's values by position: a slider's by value, a toggle's off first; a
    choice's in any fixed order (its positions are its options', all one digit long but for
    lists of more than ten)."""
    return (0, value, "") if isinstance(value, int | float) else (1, 0, repr(value))


class _Frames(dict):
    """The rendered frames of one offline control (frame key -> picture), and each picture's
    banner text (``messages``)."""

    def __init__(self):
        super().__init__()
        self.messages: dict[str, str] = {}


#: A label that ends in one of these, after a space ("limit |u| ≤"), states a relation: its
#: value follows it directly ("limit |u| ≤ 10.0"), not after " = ".
_RELATIONS = ("≤", "≥", "<", ">", "=", "<=", ">=", "≠")


def _joiner(label: str) -> str:
    """What stands between a control's spoken label and its value: " " after a label that
    ends in a relation sign ("limit |u| ≤", "x1>": spoken_label writes ``$x_1 >$`` so), " = "
    otherwise; a name in angle brackets ("pole <p>") is not a relation.

    Examples
    --------
    >>> _joiner("limit |u| ≤"), _joiner("x1>"), _joiner("x >="), _joiner("pole <p>")
    (' ', ' ', ' ', ' = ')
    >>> _joiner("pole p1")
    ' = '
    """
    relation = label.endswith(_RELATIONS) and not re.search(r"<[^<>\s]+>$", label)
    return " " if relation else " = "


def _is(label: str, value: str) -> str:
    """A control's setting in words: "pole p1 = -8.0"; "limit |u| ≤ 4.0" for a label that
    ends in a relation (:func:`_joiner`)."""
    return f"{label}{_joiner(label)}{value}"


def _frame_alt(settings: Sequence[tuple[str, str]], banner: str) -> str:
    """The offline image's text alternative: the controls' settings, then the banner's text
    (the offline JavaScript writes the same for every frame it shows).

    Examples
    --------
    >>> _frame_alt([("pole p1", "-2.0"), ("integrator on", "off")], "")
    'Explorer figure at pole p1 = -2.0, integrator on = off.'
    >>> _frame_alt([("limit |u| ≤", "10.0")], "Warning: x1 stalls at 3.33")
    'Explorer figure at limit |u| ≤ 10.0. Warning: x1 stalls at 3.33'
    """
    text = "Explorer figure at " + ", ".join(_is(name, value) for name, value in settings)
    return f"{text}. {banner}" if banner else f"{text}."


@explains_bad_calls
def spoken_label(text: str) -> str:
    r"""A control's label without TeX, as a screen reader should say it.

    The page typesets ``$...$`` in the visible label; an ``aria-label`` is read as written,
    dollar signs and backslashes included. Within ``$...$``: a command is its name
    (``\omega`` -> "omega"), a few are words or signs (``\frac{a}{b}`` -> "a over b",
    ``\leq`` -> "≤"), ``\mathrm{..}``, ``\text{..}`` and the like are their text, and
    ``\left``/``\right`` and spacing vanish; a subscript of digits joins its letter ("p1"),
    any other is a separate word ("x des", "omega n"). An escaped ``\$`` is a dollar sign.

    Examples
    --------
    >>> from ctrlnb.widgets import spoken_label
    >>> spoken_label("pole $p_1$"), spoken_label(r"$\omega_n$"), spoken_label("$x_{des}$")
    ('pole p1', 'omega n', 'x des')
    >>> spoken_label(r"$\Lambda$ (Slotine-Li)"), spoken_label("unmodelled payload (% of $m_2$)")
    ('Lambda (Slotine-Li)', 'unmodelled payload (% of m2)')
    >>> spoken_label(r"ratio $\frac{k}{m}$"), spoken_label(r"$x_{\mathrm{des}} \leq 4$")
    ('ratio k over m', 'x des ≤ 4')
    """
    if not isinstance(text, str):
        raise ControlInputError(f"spoken_label takes a label's text; got {text!r:.40}.")

    def math(match: re.Match) -> str:
        tex = match[1]
        tex = re.sub(r"\\frac\s*\{([^{}]*)\}\s*\{([^{}]*)\}", r" \1 over \2 ", tex)
        tex = re.sub(r"\\(?:mathrm|mathbf|mathit|mathsf|text|textrm|operatorname)\s*"
                     r"\{([^{}]*)\}", r" \1 ", tex)
        tex = re.sub(r"\\(?:left|right)\b\s*\\?", " ", tex)             # \left( -> (
        tex = re.sub(r"\\([A-Za-z]+)", lambda m: f" {_TEX_WORDS.get(m[1], m[1])} ", tex)
        tex = re.sub(r"(?<![_^])\{([^{}]*)\}", r" \1 ", tex)         # \dot{q}_1 -> dot q_1
        tex = re.sub(r"\s*_\s*\{?\s*(\d+)\s*\}?", r"\1", tex)             # p_1 -> p1
        tex = re.sub(r"\s*_\s*\{([^}]*)\}|\s*_\s*(\w)", lambda m: " " + (m[1] or m[2]), tex)
        tex = re.sub(r"\\[,;:! ]|[{}\\^]", " ", tex)                   # spacing, braces
        return re.sub(r"([(\[])\s+|\s+([)\]])", r"\1\2", " ".join(tex.split()))

    dollar = "\x00"                                    # an escaped \$ is not a delimiter
    spoken = re.sub(r"\$([^$]*)\$", math, text.replace("\\$", dollar))
    return " ".join(spoken.replace(dollar, "$").split())


#: TeX commands a screen reader should hear as a word or sign (others are read by name)
_TEX_WORDS = {"leq": "≤", "le": "≤", "geq": "≥", "ge": "≥", "neq": "≠", "pm": "±",
              "cdot": "·", "times": "×", "to": "→", "infty": "infinity", "ddot": "double dot"}


def _offline_note(plan: _HandoutPlan, sliders: int, spoken: Mapping[str, str],
                  setting_text: Callable[[Mapping], str] = lambda setting: "") -> str:
    """The sentence under the offline controls: what moves together and what does not
    (``spoken``: each control's label without TeX; ``setting_text``: a setting of the
    toggles and choices as the page names it, "" for the defaults). The settings drawn for
    the prompts follow it as a list (:func:`_combinations_html`).

    Examples
    --------
    >>> plan = _HandoutPlan({}, {}, {}, 9, str, settings=1, of=1, left_out=False,
    ...                     pairs=(("p1", "p2", ({},), 1),))
    >>> _offline_note(plan, 3, {"p1": "pole p1", "p2": "pole p2"})  # doctest: +NORMALIZE_WHITESPACE
    'Offline handout: pre-rendered frames. Moving a slider puts the other sliders back to their
    defaults, except that pole p1 and pole p2 move together: every combination of their
    positions is drawn.'
    """
    note = "Offline handout: pre-rendered frames."
    together = [(spoken[a], spoken[b], [setting_text(s) for s in drawn], acting)
                for a, b, drawn, acting in plan.pairs if drawn]
    if plan.of > 1 and plan.settings == 1:
        note += " One control at a time: moving one puts the others back to their defaults"
        note += _pairs_clause(together) + "."
    elif sliders > 1:
        note += " Moving a slider puts the other sliders back to their defaults"
        note += _pairs_clause(together) + "."
    if plan.of > 1 and plan.settings == plan.of:
        note += " The switches and lists keep their setting."
    elif 1 < plan.settings < plan.of:
        note += (f" The switches and lists keep their setting in {plan.settings} of their "
                 f"{plan.of} combinations (the rest did not fit the page); elsewhere a move "
                 "puts the other controls back to their defaults.")
    if plan.left_out:
        note += (" A slider that changes nothing in the current setting shows the setting "
                 "where it acts.")
    for a, b, drawn, acting in plan.pairs:
        if not drawn and acting:
            note += (f" There is no room on this page for every combination of {spoken[a]} and "
                     f"{spoken[b]}, so they move one at a time.")
        elif not drawn:
            note += (f" {spoken[a][:1].upper()}{spoken[a][1:]} and {spoken[b]} do not both "
                     "change the picture in any setting drawn here, so they move one at a "
                     "time.")
    return note


def _combinations_html(texts: Sequence[str]) -> str:
    """The list under the offline note of the settings drawn for the notebook's prompts
    (``texts``: each as the page names it); "" for none.

    Examples
    --------
    >>> print(_combinations_html(["p1 = -8.0 with p2 = -8.0", "k = 0.05 with T = 6.00"]))
    ... # doctest: +ELLIPSIS
     Also drawn, for the notebook&#x27;s prompts:<ul ...><li>p1 = -8.0 with p2 = -8.0</li>...</ul>
    """
    if not texts:
        return ""
    items = "".join(f"<li>{html.escape(text)}</li>" for text in texts)
    return (f" {html.escape('Also drawn, for the notebook' + chr(39) + 's prompts:')}"
            f'<ul style="margin:2px 0 0;padding-left:1.4em">{items}</ul>')


def _pairs_clause(together: Sequence[tuple[str, str, list[str], int]]) -> str:
    """", except that p1 and p2 move together: ..." for the pairs whose grids are drawn
    (each with its settings' names, "" for the defaults', and how many settings both act
    in)."""
    if not together:
        return ""
    parts = []
    for a, b, drawn, acting in together:
        where = ""
        if len(drawn) < acting:
            names = [text or "the switches and lists are at their defaults" for text in drawn]
            where = " only when " + " or when ".join(names) + " (the page has no room for " \
                "the rest)"
        parts.append(f"{a} and {b} move together{where}")
    what = "every combination of their positions is drawn" if len(parts) == 1 else \
        "every combination of each pair's positions is drawn"
    return ", except that " + "; ".join(parts) + ": " + what


_OFFLINE_JS = """(function () {
  var root = document.getElementById("ROOT_ID");
  if (!root || root.dataset.ctrlnbReady) { return; }
  root.dataset.ctrlnbReady = "1";
  var spec = JSON.parse(root.querySelector("script.ctrlnb-offline-frames").textContent);
  var img = root.querySelector("img.ctrlnb-offline-image");
  var inputs = root.querySelectorAll(".ctrlnb-offline-control");
  var controls = spec.controls;
  var defaults = controls.map(function (c) { return c["default"]; });
  var shown = defaults.slice();
  var partners = controls.map(function () { return []; });  // sliders drawn together with each
  (spec.pairs || []).forEach(function (p) {
    partners[p[0]].push(p[1]);
    partners[p[1]].push(p[0]);
  });
  function position(el) {
    if (el.type === "checkbox") { return el.checked ? 1 : 0; }
    return parseInt(el.value, 10);
  }
  var status = root.querySelector(".ctrlnb-offline-status");
  var banners = spec.banners || [];
  var first = spec.states[defaults.join(",")];  // its picture is the image's own source
  if (first !== undefined && !spec.frames[first]) {
    spec.frames[first] = img.getAttribute("src").split(",")[1];
  }
  root.ctrlnbSpec = spec;  // the payload with every picture, for tests and other scripts
  function place(el, c, pos) {
    if (el.type === "checkbox") { el.checked = pos === 1; }
    else { el.value = String(pos); }
    if (el.type === "range") { el.setAttribute("aria-valuetext", c.labels[pos]); }
    var out = el.parentNode.querySelector("output");
    if (out) { out.textContent = c.labels[pos]; }
  }
  function inContext(k, pos, from) {  // from (default: the defaults), in k's context, k at pos
    var state = (from || defaults).slice(), context = controls[k].context || {};
    for (var j = 0; j < controls.length; j++) {
      if (Object.prototype.hasOwnProperty.call(context, controls[j].name)) {
        state[j] = context[controls[j].name];
      }
    }
    state[k] = pos;
    return state;
  }
  function show(k) {
    var pos = position(inputs[k]);
    var kept = shown.slice();
    kept[k] = pos;
    var reset = kept.slice();
    for (var j = 0; j < controls.length; j++) {
      if (j !== k && controls[j].kind === "slider") { reset[j] = defaults[j]; }
    }
    var paired = reset.slice();  // k's partners keep their positions too
    partners[k].forEach(function (j) { paired[j] = kept[j]; });
    var alone = defaults.slice();
    alone[k] = pos;
    // other switches stay as set where that state is drawn, also when k's context changes one
    var candidates = [kept, paired, inContext(k, pos, paired)];
    if (partners[k].length > 1) {  // in two pairs: keep the one partner whose pair is drawn
      partners[k].forEach(function (j) {
        var one = reset.slice();
        one[j] = kept[j];
        candidates.push(one, inContext(k, pos, one));
      });
    }
    candidates.push(reset, inContext(k, pos, reset), inContext(k, pos), alone);
    for (var i = 0; i < candidates.length; i++) {
      var frame = spec.states[candidates[i].join(",")];
      if (frame !== undefined) { display(candidates[i], frame); return; }
    }
    display(inContext(k, pos), controls[k].frames[pos]);  // its frames are always there
  }
  function display(state, frame) {
    shown = state;
    for (var m = 0; m < inputs.length; m++) { place(inputs[m], controls[m], shown[m]); }
    img.src = "data:image/png;base64," + spec.frames[frame];
    // the same text as the page's first image (_frame_alt), and the banner for a screen reader
    var banner = banners[frame] || "";
    img.alt = "Explorer figure at " + controls.map(function (c, m) {
      return c.spoken + c.joiner + c.labels[shown[m]];
    }).join(", ") + "." + (banner ? " " + banner : "");
    if (status && status.textContent !== banner) { status.textContent = banner; }
  }
  // a reloaded page may keep the positions the reader left: show them if they were drawn
  var restored = Array.prototype.map.call(inputs, position);
  var start = spec.states[restored.join(",")];
  if (start === undefined) { display(defaults, first); }
  else { display(restored, start); }
  Array.prototype.forEach.call(inputs, function (el, k) {
    el.addEventListener("input", function () { show(k); });
    el.addEventListener("change", function () { show(k); });
  });
})();"""



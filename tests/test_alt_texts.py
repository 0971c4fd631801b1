"""The numbers in the figures' text alternatives, checked against what the figures plot.

Every figure cell of the numbered notebooks carries a hand-written text alternative,
``cell.metadata["ctrlnb"]["alt"]`` (read by screen readers on the HTML handouts; see
``tests/test_notebook_figures.py``). These sentences state numbers: "x2 dips to about -0.9",
"peak torque 41.7 N m", "within about 0.5 s". This module runs each notebook's own code, takes
the figures its cells draw and checks every number of every alt against the plotted lines, so
that an alt that no longer matches its figure (or a figure that changed under its alt) fails.
With the figures drawn, it also checks that no legend hides part of a plotted line.

Notes
-----
Running the notebooks
    (``tests/notebook_claims.py``, with the claims below; shared with the Markdown number checks
    of ``tests/test_markdown_numbers.py``.) Each notebook is executed once per session,
    in-process (the fixture ``notebook``, ``tests/conftest.py``): its code cells in order, in one
    namespace, with the working directory in ``notebooks/``, the Agg backend, ``plt.show`` a
    no-op, ``display`` and printing discarded, and rcParams, numpy's print options and the
    warning filters restored afterwards. Cells tagged ``nbval-ignore-output`` (the slider
    explorers and the arm animation: widgets and HTML, no static figure, nothing later cells
    use) are skipped. The pyplot figures a cell creates are kept and closed after it, as the
    inline backend does.

Claims
    Which rule, in short: a number the code sets (a placed pole, a gain, a parameter) takes
    ``design``; a computed value written to all its meaningful digits ("41.7") takes ``exact``;
    a computed value written rounder than 1 % ("settles at 2", "16 %") takes ``close``. A
    wrong choice among the three fails and names the right one.

    A check quotes a phrase of the alt with the number it tests in braces, e.g.
    ``alt.about("dips to about {-0.9}", min(x2))``. The phrase (without the braces) must occur
    exactly once in the alt, and every number of the alt must be in braces in one claim, so an
    edited alt whose check was not updated fails. The stated number is read from the alt; its
    last digit sets the tolerance:

    - ``exact``: the measured value rounds to the stated number at its last digit (41.7
      accepts 41.65 to 41.75, 12 accepts 11.5 to 12.5), except that a plain 0 ("settles at
      0") means at most 1e-3 (:data:`ZERO`), under a pixel on these figures. A value that
      comes out *equal* to the number fails ``exact`` with "claim it with design": ``exact``
      would let "6" stand for 5.6; and one within 1 % of a number whose rounding allows more
      (x1 at 1.9997 for "settles at 2") fails with "claim it with close";
    - ``close``: a result that should be the number, where its rounding is loose (a settled
      value, a slope, a fitted frequency): it rounds to the number and is within 1 %
      (:data:`CLOSE`), so "settles at 2" no longer accepts 2.4;
    - ``design``: a value the design sets exactly (a placed pole, a gain): within 1e-6 of it,
      relative (:data:`DESIGN`), whatever digits are written;
    - ``about`` ("about", "near", "roughly"): as ``exact``, or within 5 % of it;
    - ``just_under`` ("just under", "nearly"): below the number by less than 10 % of it (on a
      log axis: by less than a tenth of a decade);
    - ``within`` ("within / by about T s"): the time is at most T or ``about`` T, and at least
      3/4 T (:data:`WITHIN_LOW`; a far earlier time would make "about T" misleading);
    - ``below_about``: less than the number, or ``about`` it; ``less`` and ``greater``: strict;
    - ``given``: a number the alt states as the criterion it uses ("within 2 % of 2"), which
      the check then applies.

    ``alt.holds(phrase, condition, shown)`` checks a claim without a number ("lie exactly on top
    of each other") and says what the figure shows when it fails.

Measurements (all on the plotted lines)
    - settling ("decays to 0 within", "join", "vanish", "settle by"): the first sample after
      the last one at which a line is farther from its final value than 2 % of the largest
      deviation from it, or than the band the alt itself states ("within 2 % of 2")
      (``ctrlnb.response_metrics`` takes 2 % of the target: the same for a step from 0);
    - steady amplitudes and lags: a least-squares sinusoid (with offset) over the last three
      periods of the plot, the frequency measured from the zero crossings of the curve;
    - the time of a peak: a parabola through the three samples around the extreme;
    - eigenvalues: fitted to the plotted samples of a free response (a linear recurrence
      with a constant term, whose roots are the sampled modes), or read from the figure's
      title when the plotted response is forced by a sinusoid or a saturation.
"""

from __future__ import annotations

import re
import sys

import nbformat
import numpy as np
import pytest
from notebook_claims import NOTEBOOKS, ROOT, NotebookRun, alt_cells, check_registry, execute
from notebook_claims import Claims as Alt

from ctrlnb.widgets import lines_under_legends

# with pytest-xdist's --dist loadfile (README), every test of a module runs on one worker, which
# executes each notebook at most once (the fixture ``notebook``, tests/conftest.py, shared with
# the Markdown checks and the lecture examples' on the same worker)
SETTLING_BAND = 0.02        # 2 % of the largest deviation from the final value
STEADY_PERIODS = 3          # steady sinusoids are fitted over the plot's last three periods

ALT_KEYS = [f"{prefix}-{cell_id}" for prefix, path in NOTEBOOKS.items()
            for cell_id in alt_cells(nbformat.read(path, as_version=4))]


# --------------------------------------------------------------------------- the figures


def _axes(fig, ylabel: str | None = None):
    axes = [ax for ax in fig.axes if ylabel is None or ax.get_ylabel() == ylabel]
    assert len(axes) == 1, f"no single axes with ylabel {ylabel!r}: " + str(
        [ax.get_ylabel() for ax in fig.axes])
    return axes[0]


def _line(ax, label: str | None = None, *, dashed: bool = False):
    """The line with this label (exact, else the one label containing it), or the only line."""
    lines = [ln for ln in ax.get_lines() if not dashed or ln.get_linestyle() == "--"]
    if label is not None:
        exact = [ln for ln in lines if ln.get_label() == label]
        lines = exact or [ln for ln in lines if label in ln.get_label()]
    assert len(lines) == 1, (f"no single {'dashed ' if dashed else ''}line {label!r} among "
                             f"{[ln.get_label() for ln in ax.get_lines()]}")
    return lines[0]


def _xy(line) -> tuple[np.ndarray, np.ndarray]:
    return (np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float))


def _y(ax, label: str | None = None, **kwargs) -> np.ndarray:
    return _xy(_line(ax, label, **kwargs))[1]


def _numbers(text: str) -> list[float]:
    """The numbers written in a title or label ("-4, -3 and -2", "K = [24, 23, 7]")."""
    fractions = [int(a) / int(b) for a, b in re.findall(r"\\frac\{(\d+)\}\{(\d+)\}", text)]
    plain = re.sub(r"\\frac\{\d+\}\{\d+\}|_\{[^}]*\}|_\w", "", text)
    return fractions + [float(s) for s in re.findall(r"(?<![\w.])-?\d+(?:\.\d+)?", plain)]


# --------------------------------------------------------------------------- measurements


def _settling_time(t, *lines, final: float = 0.0, band: float | None = None) -> float:
    """First time after which every line stays within ``band`` of ``final`` (default: 2 % of
    the largest deviation from it); infinity if the last sample is still outside."""
    dev = np.max([np.abs(np.asarray(y) - final) for y in lines], axis=0)
    band = SETTLING_BAND * dev.max() if band is None else band
    outside = np.nonzero(dev > band)[0]
    if outside.size == 0:
        return float(t[0])
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else np.inf


def _peak_time(t, y, lowest: bool = False) -> float:
    """Time of the maximum (minimum) of y, refined by a parabola through three samples."""
    y = -np.asarray(y) if lowest else np.asarray(y)
    k = int(np.clip(np.argmax(y), 1, len(y) - 2))
    a, b, c = y[k - 1:k + 2]
    curvature = a - 2 * b + c
    shift = 0.5 * (a - c) / curvature if curvature else 0.0
    return float(t[k] + shift * (t[k + 1] - t[k]))


def _frequency(t, y) -> float:
    """Angular frequency of a zero-mean oscillation: pi over the mean spacing of its zero
    crossings (interpolated between samples)."""
    t, y = np.asarray(t), np.asarray(y)
    k = np.nonzero(np.sign(y[:-1]) * np.sign(y[1:]) < 0)[0]
    crossings = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return float(np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0]))


def _steady(t, y, omega: float | None = None) -> tuple[float, float, float]:
    """(amplitude, phase in degrees, worst residual) of y ~ a sin(w t + phase) + c over the
    last three periods of the plot; w from the zero crossings there unless given."""
    t, y = np.asarray(t), np.asarray(y)
    if omega is None:
        omega = _frequency(t[t >= t[-1] - t[-1] / 3], y[t >= t[-1] - t[-1] / 3])
    late = t >= t[-1] - STEADY_PERIODS * 2 * np.pi / omega
    basis = np.column_stack([np.sin(omega * t[late]), np.cos(omega * t[late]),
                             np.ones(late.sum())])
    coef = np.linalg.lstsq(basis, y[late], rcond=None)[0]
    residual = np.abs(basis @ coef - y[late]).max()
    return (float(np.hypot(coef[0], coef[1])), float(np.degrees(np.arctan2(coef[1], coef[0]))),
            float(residual))


def _lag(t, y, reference) -> float:
    """How far (degrees) y's steady sinusoid lags the reference's."""
    omega = _frequency(t, reference)
    return _steady(t, reference, omega)[1] - _steady(t, y, omega)[1]


def _modes(y, order: int, dt: float | None = None) -> np.ndarray:
    """The modes of a sampled free response (plus a constant): roots z of the linear
    recurrence y[k+n] = sum c_i y[k+i] + c fitted to the samples; ln(z)/dt if dt is given.
    Sorted by real part."""
    y = np.asarray(y, dtype=float)
    rows = len(y) - order
    lagged = np.column_stack([y[i:i + rows] for i in range(order)] + [np.ones(rows)])
    coef, *_ = np.linalg.lstsq(lagged, y[order:], rcond=None)
    z = np.roots(np.r_[1.0, -coef[:order][::-1]]).astype(complex)
    modes = z if dt is None else np.log(z) / dt
    return modes[np.argsort(modes.real, kind="stable")]


def _real_modes(alt: Alt, y, order: int, dt: float | None = None) -> np.ndarray:
    """:func:`_modes` of a plotted free response, which the alt says are real."""
    modes = _modes(y, order, dt)
    alt.holds("eigenvalues", np.abs(modes.imag).max() < 1e-6 * np.abs(modes).max(),
              f"complex modes {np.round(modes, 4)}")
    return modes.real


def _step(t) -> float:
    return float(np.median(np.diff(t)))


def _crossing(t, y, level: float) -> float:
    """First time y falls below level, interpolated in log10 (for a log axis)."""
    logs, target = np.log10(np.asarray(y)), np.log10(level)
    k = int(np.argmax(logs < target))
    assert k > 0, "the line never falls below the level"
    return float(t[k - 1] + (t[k] - t[k - 1]) * (logs[k - 1] - target) / (logs[k - 1] - logs[k]))


def _straight(t, y, log: bool = False) -> float:
    """Worst distance of y (log10 y) from its fitted straight line, as a fraction of its span."""
    y = np.log10(y) if log else np.asarray(y)
    fit = np.polyval(np.polyfit(t, y, 1), t)
    return float(np.abs(fit - y).max() / np.ptp(y))


def _held(t, y, value: float) -> tuple[float, float]:
    """First and last time of the first run of samples at ``value`` (a torque limit)."""
    at = np.isclose(y, value, rtol=1e-9, atol=0)
    start = int(np.argmax(at))
    stop = start + int(np.argmin(at[start:])) if not at[start:].all() else len(y)
    return float(t[start]), float(t[stop - 1])


def _title_poles(ax) -> list[float]:
    """The eigenvalues in a plot_response title ("lambda_A are -4, -3 and -2"), sorted."""
    return sorted(_numbers(ax.get_title()))


# --------------------------------------------------------------------------- the checks

#: The check of each alt, ``(alt, run) -> None``, registered with ``@check("02-fig-regulator")``.
CHECKS, check = check_registry()


@check("01-fig-minimum-energy")
def _minimum_energy(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-minimum-energy")
    top, bottom = _axes(fig, "states"), _axes(fig, "control")
    t, x1 = _xy(_line(top, "$x_1$"))
    x2 = _y(top, "$x_2$")
    tu, u = _xy(_line(bottom))
    alt.design("falls smoothly from {1} to 0", x1[0])
    alt.design("from 1 to {0} while", x1[-1])
    alt.holds("falls smoothly", bool(np.all(np.diff(x1) <= 1e-12)), "x1 rising somewhere")
    alt.about("x2 dips to about {-0.75}", x2.min())
    alt.design("-0.75 at t = {1}", _peak_time(t, x2, lowest=True))
    alt.design("returns to {0}, so", x2[-1])
    alt.design("at T = {2}", t[-1])
    alt.holds("at rest at the origin", max(abs(x1[-1]), abs(x2[-1])) < 1e-6,
              f"x(T) = ({x1[-1]:.2g}, {x2[-1]:.2g})")
    alt.holds("a straight line", _straight(tu, u) < 1e-9, f"{_straight(tu, u):.1e} off a line")
    alt.design("straight line from {-1.5} to", u[0])
    alt.design("from -1.5 to {1.5};", u[-1])
    alt.close("E = {1.5}", np.trapezoid(u**2, tu))              # E = int_0^T u^2 dt


@check("01-fig-discrete-spiral")
def _spiral(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-discrete-spiral"))
    k, x1 = _xy(_line(ax, "$x_1[k]$"))
    envelope = _line(ax, "|\\lambda|^k", dashed=True)
    env = _xy(envelope)[1]
    z = _modes(x1, 2)
    alt.design("steps {0} to 40", k[0])
    alt.design("steps 0 to {40}", k[-1])
    alt.design("(eigenvalues {0.5} plus/minus", z.real)
    alt.design("plus/minus {0.95}j)", np.abs(z.imag))
    alt.holds("oscillates with growing amplitude",
              np.count_nonzero(np.diff(np.sign(x1))) >= 5
              and np.abs(x1[-10:]).max() > 2 * np.abs(x1[:10]).max(), "no growing oscillation")
    alt.holds("inside the dashed envelope", bool(np.all(np.abs(x1) <= env * (1 + 1e-12))),
              f"|x1| beyond it at k = {k[np.argmax(np.abs(x1) > env)]:g}")
    alt.exact("plus/minus {1.07}^k", np.exp(np.polyfit(k, np.log(env), 1)[0]))
    alt.about("reaching about {15} at", x1[-1])
    alt.design("at step {40}:", k[-1])
    alt.design("|Re| = {0.5} < 1", np.abs(z.real))
    alt.less("0.5 < {1}, yet", np.abs(z.real))
    alt.exact("|lambda| = {1.07}", np.abs(z))
    alt.holds("diverges", abs(x1[-1]) > 10 * abs(x1[0]), f"|x1[40]| = {abs(x1[-1]):.3g}")


@check("01-fig-similarity")
def _similarity(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-similarity"))
    t, truth = _xy(_line(ax, "(truth)"))
    right, notes = _y(ax, "$PAP^{-1}, PB$"), _y(ax, "$P^{-1}AP, P^{-1}B$")
    alt.design("Over {0} to 6 s", t[0])
    alt.design("0 to {6} s", t[-1])
    alt.holds("lie exactly on top of each other", np.abs(truth - right).max() < 1e-9,
              f"apart by {np.abs(truth - right).max():.2g}")
    alt.design("starting at {1};", truth[0], right[0], notes[0])
    alt.holds("departs at once", abs(notes[1] - truth[1]) > 0.1,
              f"{abs(notes[1] - truth[1]):.2g} apart at t = {t[1]:g}")
    alt.just_under("rising to nearly {6}", notes.max())
    alt.about("near t = {0.6}", _peak_time(t, notes))
    alt.exact("off by up to {5.79}", np.abs(truth - notes).max())


@check("02-fig-regulator")
def _regulator(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-regulator")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    x2, u = _y(top, "$x_2$"), _y(bottom)
    poles = _real_modes(alt, x1, 2, _step(t))                    # [-3, -2]
    alt.design("eigenvalues {-2} and", poles[1])
    alt.design("-2 and {-3}. Top", poles[0])
    alt.design("from x1 = {1},", x1[0])
    alt.design("x2 = {0}, x1", x2[0])
    alt.exact("decays to {0} within", x1[-1])
    alt.within("within about {3} s", _settling_time(t, x1))
    alt.about("dips to about {-0.9}", x2.min())
    alt.exact("returns to {0}; bottom", x2[-1])
    alt.design("starts at {-6},", u[0])
    alt.about("overshoots to about {0.8},", u.max())
    alt.exact("settles at {0}.", u[-1])


@check("02-fig-sampled-regulator")
def _sampled(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-sampled-regulator")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, xc = _xy(_line(top, "continuous $x_1(t)$"))
    td, xd = _xy(_line(top, "discrete"))
    uc, held = _y(bottom, "continuous $u$"), _line(bottom, "held $u[k]$")
    ud = _xy(held)[1]
    z = _real_modes(alt, xd, 2)                           # the dots' own modes
    alt.design("dt = {0.1},", _step(td))
    alt.exact("eigenvalues {0.7408} and", z[0])
    alt.exact("and {0.8187} (", z[1])
    alt.less("(|z| < {1})", np.abs(z))
    gap = np.abs(xd - np.interp(td, t, xc)).max()
    alt.holds("dots lie on the continuous x1(t)", gap < 0.01 * np.ptp(xc), f"{gap:.3g} apart")
    alt.design("decaying from {1} to 0", xc[0], xd[0])
    alt.exact("from 1 to {0} by", xc[-1], xd[-1])
    alt.within("by about {3} s", _settling_time(t, xc), _settling_time(td, xd))
    alt.holds("held staircase", held.get_drawstyle() == "steps-post", held.get_drawstyle())
    late = np.abs(ud - np.interp(td, t, uc))[td >= 1].max()
    alt.holds("follows the continuous u", late < 0.05 * np.ptp(uc), f"{late:.3g} apart after 1 s")
    alt.about("starts near {-4.7}", ud[0])
    alt.design("not {-6}.", uc[0])


def _set_point_lines(fig):
    """t, x1, the dashed x_des and u of a set-point figure (03 and 04)."""
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    return t, x1, _y(top, "$x_{des}$", dashed=True), _y(bottom)


@check("03-fig-set-point")
def _set_point(alt: Alt, run: NotebookRun):
    t, x1, ref, u = _set_point_lines(run.figure("fig-set-point"))
    poles = _real_modes(alt, x1, 2, _step(t))
    alt.design("eigenvalues {-3} and", poles[0])
    alt.design("-3 and {-2}. Top", poles[1])
    alt.design("from {0}, x1", x1[0])
    alt.close("settles at {2}, only", x1[-1])
    alt.holds("only half of", np.isclose(x1[-1] / ref[-1], 0.5, rtol=1e-3),
              f"x1 ends at {x1[-1] / ref[-1]:.3g} of x_des")
    alt.design("x_des = {4} (dashed line)", ref)
    alt.design("starts at {12},", u[0])
    alt.about("dips to about {4.5}", u.min())
    alt.about("near t = {0.7}", _peak_time(t, u, lowest=True))
    alt.close("settles at {6}.", u[-1])


@check("04-fig-integral-action")
def _integral(alt: Alt, run: NotebookRun):
    t, x1, ref, u = _set_point_lines(run.figure("fig-integral-action"))
    poles = _real_modes(alt, x1, 3, _step(t))
    alt.design("eigenvalues {-4}, -3", poles[0])
    alt.design("-4, {-3} and", poles[1])
    alt.design("and {-2}. Top", poles[2])
    alt.design("rises from {0}", x1[0])
    alt.design("overshoots x_des = {4} to", ref)
    alt.about("to about {4.6} near", x1.max())
    alt.about("near t = {1.1}", _peak_time(t, x1))
    alt.close("settles on {4};", x1[-1])
    alt.design("starts at {92},", u[0])
    alt.about("dips to about {6},", u.min())
    alt.close("settles at {12}.", u[-1])


@check("04-fig-disturbance")
def _disturbance(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-disturbance"), "$x_1$")
    with_i, without = _line(ax, "with integrator"), _line(ax, "without")
    t, x_i = _xy(with_i)
    x_p, ref = _xy(without)[1], _y(ax, "$x_{des}$")
    k_i, k_p = _numbers(with_i.get_label()), _numbers(without.get_label())
    alt.design("d = {-3}, over", _numbers(ax.get_title()))
    alt.design("over {20} s", t[-1])
    alt.design("(K = [{24}, 23, 7])", k_i[0])
    alt.design("(K = [24, {23}, 7])", k_i[1])
    alt.design("(K = [24, 23, {7}])", k_i[2])
    alt.about("overshoots to about {4.6}", x_i.max())
    alt.design("holds x_des = {4};", x_i[-1], ref)
    alt.design("(K = [{3}, 3])", k_p[0])
    alt.design("(K = [3, {3}])", k_p[1])
    alt.design("settles at {1.5},", x_p[-1])
    alt.holds("far below the set point", x_p[-1] < 0.5 * ref[0], f"x1 ends at {x_p[-1]:.3g}")


@check("05-fig-sinusoid")
def _sinusoid(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-sinusoid")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    ref, u = _y(top, "$\\sin(2t)$"), _y(bottom)
    poles = _title_poles(top)                             # forced response: the title's
    alt.design("eigenvalues {-3} and", poles[0])
    alt.design("-3 and {-2}, 0", poles[1])
    alt.design("-2, {0} to 25", t[0])
    alt.design("0 to {25} s", t[-1])
    alt.close("follows sin({2}t)", _frequency(t, ref))
    alt.holds("with a lag", _lag(t, x1, ref) > 0, f"a lag of {_lag(t, x1, ref):.3g} degrees")
    alt.about("about {0.66} instead", _steady(t, x1)[0])
    alt.close("instead of {1};", _steady(t, ref)[0])
    alt.about("starts at about {6},", u[0])
    alt.holds("oscillates steadily", _steady(t, u)[2] < 1e-3 * _steady(t, u)[0], "no sinusoid")
    alt.about("amplitude about {2.7}", _steady(t, u)[0])


@check("05-fig-sinusoid-integrator")
def _sinusoid_integrator(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-sinusoid-integrator")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    ref, u = _y(top, "$\\sin(2t)$"), _y(bottom)
    poles, top_of_range = _title_poles(top), bottom.get_ylim()[1]
    alt.design("eigenvalues {-4}, -3", poles[0])
    alt.design("-4, {-3} and", poles[1])
    alt.design("and {-2}. Top", poles[2])
    alt.about("full amplitude {1} of", _steady(t, x1)[0])
    alt.close("of sin({2}t)", _frequency(t, ref))
    alt.holds("only a small lag", 0 < _lag(t, x1, ref) < 15,
              f"a lag of {_lag(t, x1, ref):.3g} degrees (small: under 15)")
    alt.holds("starts off the top of the plotted range", u[0] > top_of_range,
              f"u(0) = {u[0]:.3g}, range up to {top_of_range:.3g}")
    alt.design("(above {10})", top_of_range)
    alt.about("amplitude about {4.2}", _steady(t, u)[0])


@check("05-fig-tracking-errors")
def _tracking_errors(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-tracking-errors"))
    t, plain = _xy(_line(ax, "$u = -K(x - x_d)$"))
    integ, ff = _y(ax, "with integrator"), _y(ax, "(feedforward)")
    late = t >= t[-1] - t[-1] / 3
    alt.close("x1 - sin {2}t", _frequency(t[late], plain[late]))
    alt.holds("three control laws", len(ax.get_lines()) == 3, f"{len(ax.get_lines())} lines")
    alt.about("amplitude about {0.4},", _steady(t, plain)[0])
    alt.about("integrator about {0.18},", _steady(t, integ)[0])
    alt.holds("decays to zero", abs(ff[-1]) < 1e-6, f"e(end) = {ff[-1]:.2g}")
    alt.within("within about {3} s", _settling_time(t, ff))


@check("06-fig-windup")
def _windup(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-windup")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    ref, poles = _y(top, "$x_{des}$"), _title_poles(top)
    command, actual = _y(bottom, "commanded"), _y(bottom, "actual")
    alt.design("x_des = {4}, |u|", ref)
    alt.design("|u| <= {10}, eigen", np.abs(actual).max())
    alt.design("eigenvalues {-4}, -3", poles[0])
    alt.design("-4, {-3}, -2", poles[1])
    alt.design("-3, {-2}. Top", poles[2])
    alt.about("peaks near {3.7}", x1.max())
    alt.exact("stalls at {3.33}", x1[-1])
    alt.holds("stalls at", np.ptp(x1[t >= t[-1] - 3]) < 1e-3, "x1 still moving at the end")
    alt.design("short of {4};", ref)
    alt.design("at the limit {10} while", actual.min(), actual.max())
    last = t >= 2 * t[-1] / 3
    alt.holds("climbs without end", np.polyfit(t[last], command[last], 1)[0] > 0
              and command[-1] == command.max(), "the command levelling off")
    alt.about("from about {90} to", command[0])
    alt.about("to about {310} at", command[-1])
    alt.design("at t = {15} (windup)", t[-1])


@check("06-fig-saturated-step")
def _saturated_step(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-saturated-step")
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    ref = _y(top, "$x_{des}$")
    command, actual = _y(bottom, "commanded"), _y(bottom, "actual")
    alt.design("x_des = {2} with", ref)
    alt.design("|u| <= {10}. Top", np.abs(actual).max())
    alt.about("overshoots to about {2.6}", x1.max())
    alt.about("near t = {1.4}", _peak_time(t, x1))
    alt.design("settles at {2};", x1[-1])
    alt.greater("starts above {40}", command[0])
    alt.design("at the limit {10} until", actual[0])
    alt.about("until about {0.8} s", _held(t, actual, actual.max())[1])
    alt.holds("both dip", max(command.min(), actual.min()) < min(command[-1], actual[-1]),
              "no dip below the final value")
    alt.design("settle at {6}.", command[-1], actual[-1])


@check("06-fig-integrator-state")
def _integrator_state(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-integrator-state"), "integrator state $e_I$")
    limited = [ln for ln in ax.get_lines() if "|u| <= 10" in ln.get_label()]
    winds = min(limited, key=lambda ln: ln.get_ydata()[-1])       # the one that winds up
    settles = max(limited, key=lambda ln: ln.get_ydata()[-1])
    t, e_wind = _xy(winds)
    e_lim, e_free = _xy(settles)[1], _y(ax, "no limit")
    ramp = t >= t[-1] / 5
    alt.design("for x_des = {4} with", _numbers(winds.get_label())[0])
    alt.holds("along a straight line", _straight(t[ramp], e_wind[ramp]) < 0.01,
              f"{_straight(t[ramp], e_wind[ramp]):.1%} of its span off a line")
    alt.about("to about {-12} at", e_wind[-1])
    alt.design("at t = {15};", t[-1])
    alt.design("for x_des = {2} it", _numbers(settles.get_label())[0])
    alt.exact("dips to {-1.06} with", e_lim.min())
    alt.exact("against {-0.64} without", e_free.min())
    alt.design("settle at {-0.25}.", e_lim[-1], e_free[-1])


@check("06-fig-antiwindup")
def _antiwindup(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-antiwindup")
    ax_x, ax_u, ax_e = _axes(fig, "$x_1$"), _axes(fig, "commanded $u$"), _axes(fig, "$e_I$")
    t, none = _xy(_line(ax_x, "none"))
    target = _y(ax_x, dashed=True)
    overshoot = {m: _y(ax_x, m).max() / target[0] - 1 for m in ("conditional", "back-calculation")}
    commands = [_y(ax_u, f"{m}: commanded") for m in ("none", "conditional", "back-calculation")]
    alt.holds("Three panels", len(fig.axes) == 3, f"{len(fig.axes)} panels")
    alt.design("x_des = {2}, |u|", target)
    alt.design("|u| <= {10}: with", _y(ax_u, "limit"))
    alt.about("overshoots to about {2.6}", none.max())
    alt.about("dips to about {-1.06}", _y(ax_e, "none").min())
    alt.holds("barely overshoot", max(overshoot.values()) < 0.05,
              f"overshoots of {', '.join(f'{v:.1%}' for v in overshoot.values())} (under 5 %?)")
    alt.design("settle at {6}.", [c[-1] for c in commands])


@check("06-fig-step-down")
def _step_down(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-step-down"), "$x_1$")
    t, ref = _xy(_line(ax, "$x_{des}$"))
    runs = {m: _y(ax, m) for m in ("none", "conditional", "back-calculation")}
    k = int(np.argmax(ref < ref[0]))                      # first sample of the new set point
    alt.design("steps from {4} to", ref[0])
    alt.design("from 4 to {2} at", ref[-1])
    alt.design("at t = {10} s", t[k])
    alt.about("stall near {3.3};", [x[k - 1] for x in runs.values()])
    percent = alt.given("within {2} % of")
    alt.design("% of {2} after", ref[-1])
    after = t >= t[k]
    settle = {m: _settling_time(t[after], x[after], final=ref[-1], band=percent / 100 * ref[-1])
              - t[k] for m, x in runs.items()}
    half_way = (runs["none"][k - 1] + ref[-1]) / 2
    alt.holds("drops at once", all(runs[m][k + 5] < half_way for m in ("conditional",
                                                                         "back-calculation")),
              "x1 still above half way 0.5 s after the step")
    alt.design("after {2.7} and", settle["conditional"])
    alt.design("and {2.8} s)", settle["back-calculation"])
    stuck = np.nonzero(np.abs(runs["none"] - runs["none"][k - 1]) < 0.01 * runs["none"][k - 1])
    alt.greater("stuck past {15} s", t[stuck[0][-1]])
    alt.design("needs {8.0} s", settle["none"])


def _lecture_plot(alt: Alt, fig, stated_poles: list[str], follows: str):
    """Notebook 07's two figures: eigenvalues, the reference and the controls' spikes."""
    top, bottom = _axes(fig, "states"), _axes(fig, "Control")
    t, x1 = _xy(_line(top, "$x_1$"))
    ref = _y(top, "$\\sin(2t)$")
    command, actual = _y(bottom, "commanded"), _y(bottom, "actual")
    for phrase, pole in zip(stated_poles, _title_poles(top), strict=True):
        alt.design(phrase, pole)
    alt.close(follows, _frequency(t, ref))
    alt.about("spikes to about {40} at", command.max())
    alt.design("at t = {0},", t[np.argmax(command)])
    return t, x1, ref, command, actual


@check("07-fig-lecture-actuator")
def _lecture_actuator(alt: Alt, run: NotebookRun):
    t, x1, ref, command, actual = _lecture_plot(
        alt, run.figure("fig-lecture-actuator"),
        ["eigenvalues {-10}, -4", "-10, {-4}, -3", "-4, {-3}, -2", "-3, {-2}. Top"],
        "follows sin({2}t) with")
    alt.holds("with a lag", _lag(t, x1, ref) > 0, f"a lag of {_lag(t, x1, ref):.3g} degrees")
    alt.about("amplitude, about {0.88};", _steady(t, x1)[0])
    alt.about("rises only to about {10},", actual.max())
    alt.about("amplitudes about {3.9} (commanded)", _steady(t, command)[0])
    alt.about("and {3.6} (actual)", _steady(t, actual)[0])


@check("07-fig-consistent-actuator")
def _consistent_actuator(alt: Alt, run: NotebookRun):
    t, x1, ref, command, actual = _lecture_plot(
        alt, run.figure("fig-consistent-actuator"),
        ["eigenvalues {-10}, -4", "-10, {-4}, -3", "-4, {-3} and", "and {-2}. Top"],
        "almost on sin({2}t),")
    amplitude, lag = _steady(t, x1)[0], _lag(t, x1, ref)
    alt.holds("lies almost on sin(2t)", abs(amplitude - 1) < 0.05 and 0 < lag < 10,
              f"amplitude {amplitude:.3g}, lag {lag:.3g} degrees (almost: 5 %, 10 degrees)")
    alt.about("the actual to about {10},", actual.max())
    alt.about("amplitudes about {4.5} (commanded)", _steady(t, command)[0])
    alt.about("and {4.2} (actual)", _steady(t, actual)[0])


def _tracking(fig) -> dict:
    """An arm tracking figure's lines: t, q, qd, e (pairs, one per joint) and tau."""
    angle, error = _axes(fig, "angle (rad)"), _axes(fig, "error (rad)")
    torque = _axes(fig, "torque (N m)")
    t = _xy(_line(angle, "$q_1$"))[0]
    return {"t": t, "axes": (angle, error, torque),
            "q": [_y(angle, f"$q_{j}$") for j in (1, 2)],
            "qd": [_y(angle, f"$q_{{d,{j}}}$", dashed=True) for j in (1, 2)],
            "e": [_y(error, f"$e_{j} = ") for j in (1, 2)],
            "tau": [_y(torque, f"$\\tau_{j}$") for j in (1, 2)]}


@check("08-fig-computed-torque")
def _computed_torque(alt: Alt, run: NotebookRun):
    arm = _tracking(run.figure("fig-computed-torque"))
    t, (e1, e2), (tau1, tau2) = arm["t"], arm["e"], arm["tau"]
    offset = [q - qd for q, qd in zip(arm["q"], arm["qd"], strict=True)]
    peak = np.abs(np.r_[tau1, tau2]).max()
    alt.design("start {0.2} rad off", np.abs([d[0] for d in offset]))
    alt.within("join them within about {0.6} s", _settling_time(t, *offset))
    alt.design("the errors ({0.2} and", e1[0])
    alt.design("and {-0.2} rad)", e2[0])
    alt.holds("decaying smoothly to zero", max(abs(e1[-1]), abs(e2[-1])) < 1e-6, "errors left")
    alt.holds("tau1 starts at the peak torque", abs(tau1[0]) == peak, f"tau1(0) = {tau1[0]:.3g}")
    alt.exact("peak torque {41.7} N m", peak)
    fallen = int(np.argmax(tau1 < 20))
    alt.below_about("below about {20} N m", tau1[fallen:].max(), np.abs(tau2).max())


@check("08-fig-pid-payload")
def _pid_payload(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-pid-payload")
    arm = _tracking(fig)
    t, (e1, e2), (tau1, tau2) = arm["t"], arm["e"], arm["tau"]
    alt.design("a {30} % unmodelled", _numbers(arm["axes"][0].get_title()))
    alt.design("over {8} s", t[-1])
    alt.close("move to {0.3} and", arm["qd"][0][-1], arm["q"][0][-1])
    alt.close("and {1.2} rad", arm["qd"][1][-1], arm["q"][1][-1])
    alt.about("peak at about {0.11} rad", np.abs(e2).max())
    alt.holds("(e2)", np.abs(e2).max() > np.abs(e1).max(), "e1 peaking higher")
    alt.within("vanish by about {4.5} s", _settling_time(t, e1, e2))
    alt.exact("(final e = {0})", abs(e1[-1]), abs(e2[-1]))
    alt.holds("tau1 settles", np.ptp(tau1[t >= t[-1] - 2]) < 1e-2, "tau1 still moving")
    alt.about("settles near {17} N m", tau1[-1])
    alt.exact("peak {21.3} N m", np.abs(np.r_[tau1, tau2]).max())


@check("08-fig-pd-versus-pid")
def _pd_versus_pid(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-pd-versus-pid"), "error (rad)")
    t, pd1 = _xy(_line(ax, "$e_1$, PD"))
    pd2, pid1, pid2 = _y(ax, "$e_2$, PD"), _y(ax, "$e_1$, PID"), _y(ax, "$e_2$, PID")
    styles = {ln.get_label(): ln.get_linestyle() for ln in ax.get_lines()}
    alt.design("the {30} % payload", _numbers(ax.get_title()))
    alt.holds("PD solid and PID dashed", all(s == ("-" if "PD" in k and "PID" not in k else "--")
                                             for k, s in styles.items() if "PD" in k or "PID" in k),
              str(styles))
    alt.about("down to about {-0.17} rad", pd2.min())
    alt.holds("keeps constant errors", max(np.ptp(pd1[t >= 5]), np.ptp(pd2[t >= 5])) < 1e-4,
              "PD errors still moving after 5 s")
    alt.about("errors of about {-0.02} rad", pd1[-1])
    alt.about("and {0.03} rad (e2)", pd2[-1])
    alt.holds("PID brings both back to zero", max(abs(pid1[-1]), abs(pid2[-1])) < 1e-6,
              f"PID errors {pid1[-1]:.2g}, {pid2[-1]:.2g} at the end")


@check("08-fig-slotine-li")
def _slotine_li(alt: Alt, run: NotebookRun):
    arm, pd = _tracking(run.figure("fig-slotine-li")), _tracking(run.figure("fig-computed-torque"))
    t, (e1, e2), (tau1, tau2) = arm["t"], arm["e"], arm["tau"]
    peak = np.abs(np.r_[tau1, tau2]).max()
    alt.holds("same start offset as the PD case",
              np.allclose([e1[0], e2[0]], [pd["e"][0][0], pd["e"][1][0]]), "another start")
    alt.within("within about {0.8} s", _settling_time(t, e1, e2))
    alt.exact("(RMS error {0.028} rad)", np.sqrt(np.mean(np.r_[e1, e2] ** 2)))
    alt.exact("The {49.7} N m peak", peak)
    alt.holds("one-sample tau2 spike", abs(tau2[0]) == peak and abs(tau2[1]) < peak / 2,
              f"tau2 = {tau2[0]:.3g}, {tau2[1]:.3g} on the first two samples")
    alt.design("at t = {0},", t[0])
    alt.holds("hidden at the plot's edge", arm["axes"][2].get_xlim()[0] == t[0], "inside")
    alt.about("falls from about {40}", tau1.max())
    alt.less("to below {20} N m", tau1[int(np.argmax(tau1 < 20)):].max())


def _lyapunov(alt: Alt, ax, lines: dict[str, str], straight: str, falls: str):
    """Log-scale V(t) lines: ``straight`` (log V is a line) and ``falls`` (never rising above
    the floor), the two phrases as the alt words them for one line or for two."""
    floor = ax.get_ylim()[0]
    alt.holds("log scale", ax.get_yscale() == "log", ax.get_yscale())
    for name, label in lines.items():
        t, v = _xy(_line(ax, label))
        shown = v >= floor
        off = _straight(t[shown], v[shown], log=True)
        alt.holds(straight, off < 0.02, f"{name}: {off:.1%} of its decades off a line")
        rises = np.diff(v)[shown[1:]].max()
        alt.holds(falls, rises <= 0, f"{name} rising by {rises:.2g}")
    return floor


@check("08-fig-slotine-li-lyapunov")
def _lyapunov_slotine_li(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-slotine-li-lyapunov"), "V(t)")
    t, v = _xy(_line(ax, "Slotine-Li"))
    floor = _lyapunov(alt, ax, {"V": "Slotine-Li"}, "along a straight line", "falls")
    alt.holds("without ever rising", np.diff(v)[v[1:] >= floor].max() <= 0, "V rising")
    alt.about("starts near {8.4} and", v[0])
    alt.design("floor of {1e-12}", floor)
    alt.about("at about {3} s", _crossing(t, v, floor))


@check("08-fig-two-lyapunov")
def _two_lyapunov(alt: Alt, run: NotebookRun):
    ax = _axes(run.figure("fig-two-lyapunov"), "V(t)")
    t, v = _xy(_line(ax, "Slotine-Li $V$"))
    passivity = _line(ax, "passivity")
    v_p = _xy(passivity)[1]
    floor = _lyapunov(alt, ax, {"V": "Slotine-Li $V$", "V_p": "passivity"},
                      "as straight lines", "both fall")
    slope = {name: np.polyfit(t[y >= floor], np.log10(y[y >= floor]), 1)[0]
             for name, y in (("V", v), ("V_p", v_p))}
    alt.holds("two Lyapunov functions", len(ax.get_lines()) == 2, f"{len(ax.get_lines())} lines")
    alt.about("V starts near {8.4} and", v[0])
    alt.design("V_p = {1/2} r^T M r", _numbers(passivity.get_label()))
    alt.less("r^T M r below {1};", v_p[0])
    alt.holds("V_p faster", slope["V_p"] < slope["V"], f"slopes {slope}")
    alt.design("the {1e-12} floor", floor)
    alt.about("about {1.8} s versus", _crossing(t, v_p, floor))
    alt.about("versus about {3} s", _crossing(t, v, floor))


@check("08-fig-torque-limits")
def _torque_limits(alt: Alt, run: NotebookRun):
    fig = run.figure("fig-torque-limits")
    error, torque = _axes(fig, "error (rad)"), _axes(fig, "torque (N m)")
    t, free1 = _xy(_line(error, "$e_1$ no limit"))
    free2, lim1, lim2 = (_y(error, f"$e_{j}$ {k}") for j, k in ((2, "no"), (1, "lim"), (2, "lim")))
    tau1, tau1_lim = _y(torque, "$\\tau_1$ no limit"), _y(torque, "$\\tau_1$ limited")
    tau2_lim = _y(torque, "$\\tau_2$ limited")
    hold = _held(t, tau1_lim, np.abs(tau1_lim).max())
    alt.design("start at {0.7} and", free1[0], lim1[0])
    alt.design("and {-0.7} rad;", free2[0], lim2[0])
    alt.about("decay in about {0.6} s", _settling_time(t, free1, free2))
    alt.design("the {25} / 8 N m", np.abs(tau1_lim).max())
    alt.design("25 / {8} N m", np.abs(tau2_lim).max())
    alt.about("overshoots to about {0.47} rad", lim2.max())
    alt.within("settle by about {1} s", _settling_time(t, lim1, lim2))
    alt.exact("starts at {-52.3} N m", tau1[0])
    alt.design("holds {25} N m", tau1_lim[int(np.argmax(tau1_lim))])
    alt.about("from about {0.1} to", hold[0])
    alt.about("to {0.55} s.", hold[1])


# --------------------------------------------------------------------------- the tests


def test_every_numbered_notebook_is_read():
    numbered = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
    # two notebooks with one prefix would leave one of them out here
    assert sorted(NOTEBOOKS.values()) == [p for p in numbered if not p.name.startswith("00-")]
    assert len(NOTEBOOKS) >= 8


def test_every_alt_has_a_check():
    assert sorted(CHECKS) == sorted(ALT_KEYS), (
        f"alts without a check: {sorted(set(ALT_KEYS) - set(CHECKS))}; checks without their "
        f"alt (its cell renamed or gone?): {sorted(set(CHECKS) - set(ALT_KEYS))}")


@pytest.mark.parametrize("key", ALT_KEYS)
def test_alt_numbers_match_the_figure(key, notebook):
    prefix, cell_id = key.split("-", 1)
    if key not in CHECKS:
        pytest.fail(f"{key}: no check written for this alt")
    run = notebook(prefix)
    alt = Alt(key, run.alts[cell_id])
    CHECKS[key](alt, run)
    alt.verify()


@pytest.mark.parametrize("prefix", list(NOTEBOOKS))
def test_no_legend_covers_a_plotted_line(prefix, notebook):
    """The figures are drawn here anyway: check that each legend found a free place, since
    "best" settles for the least covered corner when there is none."""
    run = notebook(prefix)
    found = {cell: lines_under_legends(run.figure(cell)) for cell in run.alts}
    assert not any(found.values()), {cell: lines for cell, lines in found.items() if lines}


# --------------------------------------------------------------------------- the checker itself


def test_holds_reads_a_phrase_as_whole_words():
    alt = Alt("00-fig-test", "The response arises slowly and rises to 4.")
    alt.holds("rises", True, "")
    assert alt.failures == []
    alt = Alt("00-fig-test", "The response arises slowly.")
    alt.holds("rises", True, "")                      # only inside "arises": not said
    assert len(alt.failures) == 1 and "no longer says it" in alt.failures[0]


def test_a_notebook_runs_with_its_folder_importable(tmp_path):
    (tmp_path / "helper_for_alt_test.py").write_text("VALUE = 7\n")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("%matplotlib inline\nimport helper_for_alt_test\n"
                                          "assert helper_for_alt_test.VALUE == 7")]
    path = tmp_path / "99-probe.ipynb"
    nbformat.write(nb, path)
    assert execute(path).figures == {nb.cells[0].id: []}
    assert str(tmp_path) not in sys.path                # undone afterwards

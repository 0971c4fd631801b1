"""Explorer for notebook 03 (set-point error): poles and set point of the spring-mass-damper.

The lecture's set-point controller: x'' + 2 x' + 3 x = u with u = -K (x - x_des), K from
Ackermann's formula for two poles, x_des = [x_des, 0], started at rest. The state settles at
x_des + e_ss with e_ss = -(A - BK)^-1 A x_des, here e1_ss = -3 x_des / (p1 p2): the figure
overlays that prediction (dashed) on the simulated x1, with the control below and the poles in
the complex plane. A pole on or right of the imaginary axis is flagged on the figure (there is
no steady state to predict then).

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.set_point import compute
>>> data = compute(-2.0, -3.0, 4.0)
>>> print(np.round(data["K"], 4), np.round(data["e_ss"], 4))
[[3. 3.]] [-2.  0.]
>>> round(float(data["x"][-1, 0]), 3)
2.0
"""

from __future__ import annotations

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..examples import LECTURE_POLES, spring_mass_damper
from ..placement import acker
from ..plotting import (
    _legend,
    eigenvalue_title,
    legend_band,
    response_layout,
    update_response,
    value_text,
)
from ..simulate import simulate_feedback
from ..tracking import steady_state_error
from ..widgets import Explorer, Slider
from . import loop_stability, verdict_first

__all__ = ["compute", "explorer"]

_A, _B = spring_mass_damper()
_X0 = np.zeros(2)
_T = np.linspace(0.0, 5.0, 101)          # the lecture's 0:0.1:5, at twice the resolution


def compute(p1: float, p2: float, x_des: float) -> dict:
    """Gain, simulated response and predicted steady state for the chosen poles (no plotting).

    Parameters
    ----------
    p1, p2 : float
        The desired (real) closed-loop poles.
    x_des : float
        The position set point; the desired state is ``[x_des, 0]``.

    Returns
    -------
    dict
        ``"K"`` (1, 2), ``"poles"`` (eigenvalues of A - BK), ``"t"``, ``"x"`` (N, 2), ``"u"``
        (N, 1), ``"e_ss"`` (2,) from the formula (NaN when there is no steady state),
        ``"refs"`` (the constants ``[x_des, x_des + e1_ss]`` for the two reference lines),
        ``"title"``, ``"text"`` (written on the plot) and ``"warning"`` for a pole on or right
        of the imaginary axis.

    Examples
    --------
    >>> from ctrlnb.explorers.set_point import compute
    >>> d = compute(-4.0, -6.0, 2.0)          # p1 p2 = 24: e1_ss = -3 * 2 / 24
    >>> round(float(d["e_ss"][0]), 4)
    -0.25
    >>> d = compute(0.5, -3.0, 4.0)
    >>> d["warning"]
    'unstable: a closed-loop pole at Re = +0.5 > 0, so there is no steady state (e_ss not shown)'
    """
    K = acker(_A, _B, [p1, p2])
    no_steady_state = ", so there is no steady state (e_ss not shown)"
    stability = loop_stability(_A, _B, K, grows=no_steady_state, stays=no_steady_state)
    poles = stability.poles
    xd = np.array([float(x_des), 0.0])
    res = simulate_feedback(_A, _B, K, _X0, _T, x_ref=xd)
    e_ss = (steady_state_error(_A, _B, K, xd) if stability.kind == "stable"
            else np.full(2, np.nan))
    warning = verdict_first(stability.verdict, res)
    # two lines, as the control panel's left title: one line ran out of the axes
    text = (f"K = [{K[0, 0]:.3g}, {K[0, 1]:.3g}]   simulated x1(5) - x_des = "
            f"{res.x[-1, 0] - xd[0]:.3g}\n"
            "formula: e1_ss = -3 x_des/(p1 p2) = "
            f"{value_text(e_ss[0], missing=stability.none_text)}")
    data = {"K": K, "poles": poles, "t": res.t, "x": res.x, "u": res.u, "e_ss": e_ss,
            "refs": np.array([xd[0], xd[0] + e_ss[0]]), "title": eigenvalue_title(poles, digits=2),
            "text": text}
    if warning:
        data["warning"] = warning
    return data


def _setup(fig) -> dict:
    art = response_layout(fig, states=("$x_1$",), controls=("$u = -K(x - x_{des})$",),
                          references=("$x_{des}$", "$x_{des} + e_{ss}$ (formula)"),
                          with_poles=True)
    art["references"][0].set_linestyle(":")
    art["references"][0].set_color("k")
    art["references"][1].set_color("C3")
    # one row in the top band of the axes, which _update keeps free of curves: x1, x_des and
    # x_des + e_ss can leave no free corner for "best" (p1 = -1, p2 = -4.4, x_des = 1.4: x1
    # and the formula's line low across the axes, x_des along the top)
    _legend(art["ax_states"], "band", fontsize="small")
    # the numbers above the control panel, clear of the curves (as notebooks 06 and 08); the
    # x10^k of a diverging u goes right, or it would lift them into the states panel
    art["text"] = art["ax_control"].set_title("", loc="left", fontsize="small")
    art["ax_control"].yaxis.set_offset_position("right")
    return art


def _update(artists: dict, data: dict) -> None:
    update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"],
                    refs=data["refs"], title=data["title"])
    ax = artists["ax_states"]                          # fitted to the curves: add the band
    ax.set_ylim(*legend_band(*ax.get_ylim()), auto=True)
    artists["text"].set_text(data["text"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the two closed-loop poles and the set point of the lecture's set-point loop.

    Parameters
    ----------
    **overrides
        Start values of the controls: ``p1``, ``p2`` (in [-8, 1]; default the lecture's -2
        and -3) and ``x_des`` (in [-5, 5], default 4).

    Returns
    -------
    ctrlnb.widgets.Explorer
        Display it in a notebook to get the sliders and the figure.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.set_point import explorer
    >>> ex = explorer()
    >>> print(np.round(ex.data["e_ss"], 4))
    [-2.  0.]
    >>> ex.set(p1=-4.0, p2=-6.0, x_des=2.0)
    >>> print(np.round(ex.data["K"], 4), round(float(ex.data["refs"][1]), 4), ex.last_error)
    [[21. 8.]] 1.75 None
    >>> ex.set(p1=1.0); ex.banner.startswith("Warning: unstable")
    True
    """
    p1, p2 = LECTURE_POLES["set_point"]
    defaults = {"p1": p1, "p2": p2, "x_des": 4.0}
    v = start_values(defaults, overrides)
    controls = [
        Slider("p1", -8.0, 1.0, float(v["p1"]), step=0.1, description="pole $p_1$",
               marks=(-0.8, -1.0)),           # Try this 3: p1 p2 < 3, k1 < 0; 1: -1, -6
        Slider("p2", -8.0, 1.0, float(v["p2"]), step=0.1, description="pole $p_2$",
               marks=(-6.0,)),
        Slider("x_des", -5.0, 5.0, float(v["x_des"]), step=0.1, description="set point $x_{des}$"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title="Set point: x'' + 2x' + 3x = u,  u = -K(x - x_des)",
                    handout_pairs=[("p1", "p2")])   # Try this 1 (-1 and -6) and 2 (both -8)

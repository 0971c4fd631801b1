"""Explorer for notebook 06 (actuator saturation): limit, set point and anti-windup method.

The lecture's integrator loop (state [e_I, x1, x2] of x'' + 2 x' + 3 x = u, poles -3, -4, -2,
K = [24, 23, 7]) with the actuator clipped to |u| <= limit, stepping from rest to x_des over
0..15 s. The figure shows x1 against x_des, the commanded and the actual control, and the
integrator state e_I (which winds up while the actuator is saturated); the overshoot and the
settling time are written on the plot. A set point that needs more than the limit at steady
state (u_ss = 3 x_des > limit, like the lecture's x_des = 4 with limit 10) is flagged.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.saturation import compute
>>> d = compute(10.0, 2.0, "none")
>>> print(np.round(d["K"], 4), round(d["metrics"].overshoot, 1) > 5)
[[24. 23.  7.]] True
>>> compute(10.0, 4.0, "none")["warning"][:40]
'x_des = 4 needs u = 3 x_des = 12 at stea'
"""

from __future__ import annotations

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..antiwindup import METHODS, response_metrics, simulate_antiwindup
from ..examples import LECTURE_POLES, smd_with_integrator
from ..placement import closed_loop_poles, place
from ..plotting import eigenvalue_title, rescale, short_ticks
from ..widgets import Choice, Explorer, Slider

__all__ = ["compute", "explorer"]

_A, _B = smd_with_integrator()
_K = place(_A, _B, LECTURE_POLES["saturation"])
_E = np.array([[-1.0], [0.0], [0.0]])
_T = np.linspace(0.0, 15.0, 151)           # the lecture's 0:0.1:15
_TITLE = eigenvalue_title(closed_loop_poles(_A, _B, _K), digits=2)


def compute(limit: float, x_des: float, method: str) -> dict:
    """Simulate the saturated integrator loop and measure it (no plotting).

    Parameters
    ----------
    limit : float
        Actuator limit, ``|u| <= limit``.
    x_des : float
        Position set point (> 0).
    method : {"none", "conditional", "back-calculation"}
        Anti-windup method (see :mod:`ctrlnb.antiwindup`).

    Returns
    -------
    dict
        ``"K"``, ``"t"``, ``"x1"``, ``"e_I"``, ``"u"`` (N, 2: commanded, actual), ``"refs"``,
        ``"limit"``,
        ``"metrics"`` (:class:`ctrlnb.antiwindup.ResponseMetrics`), ``"text"``, ``"title"``, and
        ``"warning"`` when the set point cannot be held within the limit or the run stopped.

    Examples
    --------
    >>> from ctrlnb.explorers.saturation import compute
    >>> d = compute(10.0, 2.0, "back-calculation")
    >>> round(d["metrics"].overshoot, 1) < 2, round(float(d["x1"][-1, 0]), 3)
    (True, 2.0)
    """
    # slider settings: modest tolerances, large steps (the solution is interpolated onto _T) and
    # a 1 % fade band for conditional integration; plots agree with the defaults to ~1e-4
    res = simulate_antiwindup(_A, _B, _K, np.zeros(3), _T, limit=limit,
                              x_ref=[0.0, x_des, 0.0], disturbance=x_des, E=_E,
                              method=method, band=1e-2, rtol=1e-5, atol=1e-7, max_step=1.0)
    metrics = response_metrics(res.t, res.x[:, 1], x_des)
    settle = ("not settled" if np.isnan(metrics.settling_time)
              else f"{metrics.settling_time:.2f} s")
    data = {"K": _K, "t": res.t, "x1": res.x[:, [1]], "e_I": res.x[:, 0],
            "u": np.column_stack([res.u_cmd[:, 0], res.u[:, 0]]),
            "refs": [float(x_des)], "limit": float(limit), "metrics": metrics, "title": _TITLE,
            "text": (f"overshoot {metrics.overshoot:.1f} %   2% settling {settle}   "
                     f"max |u_cmd| {np.max(np.abs(res.u_cmd)):.3g}")}
    warnings = []
    if abs(3.0 * x_des) > limit:
        warnings.append(f"x_des = {x_des:g} needs u = 3 x_des = {3 * x_des:g} at steady state, "
                        f"more than the limit {limit:g}: x1 stalls at "
                        f"{np.copysign(limit / 3, x_des):.3g}")
    if res.diverged:                            # first: the banner is cut to one line
        warnings.insert(0, f"the run stops at t = {res.t[-1]:.3g} s ({res.message})")
    if warnings:
        data["warning"] = "; ".join(warnings)
    return data


def _setup(fig) -> dict:
    grid = fig.add_gridspec(2, 2, width_ratios=(2.3, 1.0))
    ax_x = fig.add_subplot(grid[0, 0])
    ax_u = fig.add_subplot(grid[1, 0], sharex=ax_x)
    ax_i = fig.add_subplot(grid[:, 1], sharex=ax_x)
    (x1,) = ax_x.plot([], [], label="$x_1$")
    (ref,) = ax_x.plot([], [], "--", color="0.3", label="$x_{des}$")
    (cmd,) = ax_u.plot([], [], label="commanded")
    (act,) = ax_u.plot([], [], label="actual")
    (e_i,) = ax_i.plot([], [], color="C2")
    ax_x.set_ylabel("states")
    ax_u.set_ylabel("control")
    ax_u.set_xlabel("time")
    ax_i.set_xlabel("time")
    ax_i.set_title("integrator state $e_I$", fontsize="medium")
    ax_x.set_xlim(_T[0], _T[-1])
    for ax in (ax_x, ax_u, ax_i):
        ax.grid(True, alpha=0.3)
        short_ticks(ax)
    # placed at each draw, off the curves: a fixed corner sat on x1 when it settles low (a
    # small limit) and on the commanded u of a large set point
    ax_x.legend(loc="best", fontsize="small")
    ax_u.legend(loc="best", fontsize="small")
    # the limits +-limit, dotted, drawn only while u_cmd goes past them (after the legend: no
    # entry); NaN when hidden, so that they do not stretch the axis
    limits = [ax_u.axhline(np.nan, color="0.35", linestyle=":", linewidth=1.0, zorder=1)
              for _ in range(2)]
    # the run's numbers go above the control panel, clear of the curves and the legend
    text = ax_u.set_title("", loc="left", fontsize="small")
    return {"ax_x": ax_x, "ax_u": ax_u, "ax_i": ax_i, "x1": x1, "ref": ref, "cmd": cmd,
            "act": act, "e_I": e_i, "text": text, "title": ax_x.title, "limits": limits}


def _update(artists: dict, data: dict) -> None:
    t = data["t"]
    artists["x1"].set_data(t, data["x1"][:, 0])
    artists["ref"].set_data(t, np.full(t.shape, data["refs"][0]))
    artists["cmd"].set_data(t, data["u"][:, 0])
    artists["act"].set_data(t, data["u"][:, 1])
    artists["e_I"].set_data(t, data["e_I"])
    u_cmd = data["u"][:, 0]
    for line, bound in zip(artists["limits"], (data["limit"], -data["limit"]), strict=True):
        hit = bool(np.any(u_cmd > bound) if bound > 0 else np.any(u_cmd < bound))
        line.set_ydata([bound, bound] if hit else [np.nan, np.nan])
        line.set_visible(hit)
    artists["text"].set_text(data["text"])
    artists["title"].set_text(data["title"])
    for key in ("ax_x", "ax_u", "ax_i"):
        rescale(artists[key], "fit", x=False)


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the actuator limit and the set point; a choice of anti-windup method.

    Parameters
    ----------
    **overrides
        Start values: ``limit`` (in [2, 50], default the lecture's 10), ``x_des`` (in
        [0.5, 6], default 2) and ``method`` (one of :data:`ctrlnb.antiwindup.METHODS`,
        default "none", the lecture's loop).

    Returns
    -------
    ctrlnb.widgets.Explorer

    Examples
    --------
    >>> from ctrlnb.explorers.saturation import explorer
    >>> ex = explorer()
    >>> over = ex.data["metrics"].overshoot
    >>> ex.set(method="conditional")
    >>> ex.data["metrics"].overshoot < over, ex.last_error
    (True, None)
    >>> ex.set(x_des=4.0); ex.banner[:22]
    'Warning: x_des = 4 nee'
    """
    defaults = {"limit": 10.0, "x_des": 2.0, "method": "none"}
    v = start_values(defaults, overrides)
    controls = [
        Slider("limit", 2.0, 50.0, float(v["limit"]), step=0.5, description="limit |u| ≤",
               marks=(46.0,)),                # Try this 1: u(0) = 23 x_des = 46
        Slider("x_des", 0.5, 6.0, float(v["x_des"]), step=0.1, description="set point $x_{des}$",
               marks=(3.4, 4.0)),             # Try this 2, and the lecture's 4
        Choice("method", list(METHODS), v["method"], description="anti-windup"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title="Saturation: |u| ≤ limit on the integrator loop, K = [24, 23, 7]",
                    # Try this 3: limit 4 at x_des = 1, under each anti-windup method
                    handout_combinations=[{"limit": 4.0, "x_des": 1.0, "method": ...}])

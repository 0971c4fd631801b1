"""Explorer for notebook 04 (integral action): poles, a load disturbance, integrator on/off.

The lecture's loop: the spring-mass-damper x'' + 2 x' + 3 x = u with the error integrator
e_I' = x1 - x_des appended (state [e_I, x1, x2]), u = -K ([e_I; x] - [0; x_des]), K from
Ackermann's formula for three poles, x_des = 4, started at rest. At t = 6 s a constant input
disturbance d starts acting through B (x' = A x + B (u + d)). The integrator brings x1 back to
x_des; without it (the plain u = -K (x - x_des) of notebook 03, poles p1 and p2) x1 settles at
x_des + e_ss with e_ss = -(A - BK)^-1 (A x_des + B d). The toggle chooses which loop is drawn
in full; the other one is drawn faintly for comparison.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.integral import compute
>>> data = compute(-2.0, -3.0, -4.0, -3.0, True)
>>> print(np.round(data["K_I"], 4), np.round(data["K_P"], 4))
[[24. 23.  7.]] [[3. 3.]]
>>> abs(data["final_error"]["integrator"]) < 1e-4, round(data["final_error"]["proportional"], 3)
(True, -2.5)
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ctrlnb.explorers import loop_stability, settings_by_name, start_values, verdict_first

from ..examples import LECTURE_POLES, spring_mass_damper
from ..placement import acker
from ..plotting import (
    LEGEND_BAND,
    _legend,
    eigenvalue_title,
    legend_band,
    response_layout,
    update_response,
    value_text,
)
from ..simulate import simulate_feedback
from ..tracking import augment_integrator, steady_state_error
from ..widgets import Explorer, Slider, Toggle

__all__ = ["T_DISTURBANCE", "X_DES", "proportional_error", "compute", "explorer"]

_A, _B = spring_mass_damper()
_A_AUG, _B_AUG, _B_REF = augment_integrator(_A, _B)            # C = [1, 0]: track x1
_E_AUG = np.hstack([_B_REF, _B_AUG])                            # w = [r, d]
#: the set point of x1 (the lecture's x_des = 4)
X_DES = 4.0
#: the time at which the constant input disturbance starts (s)
T_DISTURBANCE = 6.0
_T1 = np.linspace(0.0, T_DISTURBANCE, 61)
_T2 = np.linspace(T_DISTURBANCE, 2 * T_DISTURBANCE, 61)
_T = np.concatenate([_T1, _T2[1:]])


def proportional_error(K, d: float, x_des: float = X_DES) -> np.ndarray:
    """Steady-state error of u = -K (x - x_des) on the spring-mass-damper with a load d.

    With ``x' = A x + B (u + d)``: ``e_ss = -(A - BK)^-1 (A x_des + B d)`` for
    ``x_des = [x_des, 0]`` (the formula of notebook 03 with the disturbance added):
    :func:`ctrlnb.tracking.steady_state_error` on the lecture's plant.

    Parameters
    ----------
    K : array_like, shape (1, 2)
        A stabilising gain.
    d : float
        The constant input disturbance.
    x_des : float, optional
        The position set point (default 4).

    Returns
    -------
    ndarray, shape (2,)

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.integral import proportional_error
    >>> print(np.round(proportional_error([[3.0, 3.0]], 0.0), 4))     # notebook 03: half of 4
    [-2.  0.]
    >>> np.allclose(proportional_error([[3.0, 3.0]], 12.0), 0)   # d = 3 x_des holds the spring
    True
    """
    return steady_state_error(_A, _B, K, [x_des, 0.0], disturbance=d)


def _padded(res_parts, n_total: int, col: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Join the two phases' x[:, col] and u, NaN-padded to n_total samples if one diverged."""
    x = np.concatenate([p.x[:, col] if i == 0 else p.x[1:, col] for i, p in enumerate(res_parts)])
    u = np.concatenate([p.u[:, 0] if i == 0 else p.u[1:, 0] for i, p in enumerate(res_parts)])
    message = next((p.message for p in res_parts if p.diverged), "")
    pad = n_total - x.size
    if pad > 0:
        x = np.concatenate([x, np.full(pad, np.nan)])
        u = np.concatenate([u, np.full(pad, np.nan)])
    return x, u, message


def _run_integrator(K, d: float):
    x_ref = [0.0, X_DES, 0.0]
    first = simulate_feedback(_A_AUG, _B_AUG, K, np.zeros(3), _T1, x_ref=x_ref,
                              disturbance=X_DES, E=_B_REF)
    parts = [first]
    if not first.diverged:
        parts.append(simulate_feedback(_A_AUG, _B_AUG, K, first.x[-1], _T2, x_ref=x_ref,
                                       disturbance=[X_DES, d], E=_E_AUG))
    return _padded(parts, _T.size, col=1)


def _run_proportional(K, d: float):
    x_ref = [X_DES, 0.0]
    first = simulate_feedback(_A, _B, K, np.zeros(2), _T1, x_ref=x_ref)
    parts = [first]
    if not first.diverged:
        parts.append(simulate_feedback(_A, _B, K, first.x[-1], _T2, x_ref=x_ref,
                                       disturbance=d, E=_B))
    return _padded(parts, _T.size, col=0)


def _final_text(error: float, kind: str, spec: str) -> str:
    """x1(12) - x_des as written on the figure: "diverged" for a run that stopped early,
    "unstable" for a loop that grows (its last value means nothing), else the number."""
    if not np.isfinite(error):
        return "diverged"
    if kind == "unstable":
        return "unstable"
    return format(error, spec)


def _run(x: np.ndarray, message: str) -> SimpleNamespace:
    """What :func:`ctrlnb.explorers.verdict_first` reads of a joined two-phase run."""
    finite = np.isfinite(x)
    return SimpleNamespace(diverged=bool(message), message=message,
                           t=_T[finite] if finite.any() else _T[:1])


def _limits(*arrays) -> tuple[float, float]:
    """The y limits matplotlib's autoscale would give these arrays alone (5 % margins)."""
    values = np.concatenate([np.ravel(a) for a in arrays])
    values = values[np.isfinite(values)]
    if values.size == 0:
        return -1.0, 1.0
    lo, hi = float(values.min()), float(values.max())
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi), 1.0):     # flat: widen as matplotlib does
        half = 0.05 * abs(lo) if lo else 0.05
        return lo - half, hi + half
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def compute(p1: float, p2: float, p3: float, d: float, integrator: bool) -> dict:
    """Both loops' gains and responses for the chosen poles and disturbance (no plotting).

    Parameters
    ----------
    p1, p2, p3 : float
        Desired real closed-loop poles: all three for the loop with the integrator; p1 and p2
        for the loop without it.
    d : float
        The constant input disturbance acting from t = 6 s.
    integrator : bool
        Which loop is drawn in full (True: with the integrator).

    Returns
    -------
    dict
        ``"K_I"`` (1, 3) and ``"K_P"`` (1, 2); ``"poles"`` of the selected loop; ``"t"``;
        ``"x"`` (x1 of the selected loop) and ``"u"`` (N, 2: selected, other); ``"refs"`` (N, 2:
        x_des, x1 of the other loop); ``"final_error"`` (dict, x1(12) - x_des of each loop),
        ``"predicted_error"`` (the formula's e1_ss of the loop without integrator, NaN when it
        is unstable), ``"ylim"`` (the y limits of the states and the control axes, from the
        selected loop, x_des and the other loop if it is stable), ``"other_note"`` (how the
        grey loop's legend entry
        ends: "" or e.g. ", unstable, off scale"), ``"title"``, ``"text"`` (two lines) and
        ``"warning"`` for an unstable choice (the verdict first).

    Examples
    --------
    >>> from ctrlnb.explorers.integral import compute
    >>> d = compute(-2.0, -3.0, -4.0, 0.0, False)         # no disturbance: notebook 03 again
    >>> round(d["final_error"]["proportional"], 4), round(d["predicted_error"], 4)
    (-2.0, -2.0)
    >>> compute(-2.0, -3.0, 0.5, 0.0, True)["warning"]
    'unstable with integrator: a closed-loop pole at Re = +0.5 > 0'
    """
    d = float(d)
    K_I = acker(_A_AUG, _B_AUG, [p1, p2, p3])
    K_P = acker(_A, _B, [p1, p2])
    stays = ", the error does not decay"
    loop_I = loop_stability(_A_AUG, _B_AUG, K_I, loop=" with integrator", stays=stays)
    loop_P = loop_stability(_A, _B, K_P, loop=" without integrator", stays=stays)
    poles_I, poles_P = loop_I.poles, loop_P.poles
    x_I, u_I, msg_I = _run_integrator(K_I, d)
    x_P, u_P, msg_P = _run_proportional(K_P, d)
    predicted = (float(proportional_error(K_P, d)[0]) if loop_P.kind == "stable"
                 else float("nan"))
    final = {"integrator": float(x_I[-1] - X_DES), "proportional": float(x_P[-1] - X_DES)}
    shown_loop, other_loop = (loop_I, loop_P) if integrator else (loop_P, loop_I)
    other = {"stable": "", "boundary": "on the boundary"}.get(other_loop.kind, "unstable")
    verdict = shown_loop.verdict
    # the grey loop's verdict goes before where the run stopped: the banner is cut to one line,
    # and the plot itself shows where a run ends
    if verdict and other:
        verdict += f"; the grey loop is {other}" + (" too" if other_loop.kind == shown_loop.kind
                                                    else "")
    if integrator:
        x, u, x_other, u_other, poles = x_I, u_I, x_P, u_P, poles_I
        warning = verdict_first(verdict, _run(x_I, msg_I))
        gains = f"K = [{K_I[0, 0]:.3g}, {K_I[0, 1]:.3g}, {K_I[0, 2]:.3g}]"
    else:
        x, u, x_other, u_other, poles = x_P, u_P, x_I, u_I, poles_P
        warning = verdict_first(verdict, _run(x_P, msg_P))
        gains = f"K = [{K_P[0, 0]:.3g}, {K_P[0, 1]:.3g}] (p3 unused)"
    # the limits follow the selected loop, and the grey one only while it is stable: an
    # unstable grey loop would squash the selected one flat, so it may run off the axes
    shown = ((), ()) if other else ((x_other,), (u_other,))
    ylim = (_limits(x, X_DES, *shown[0]), _limits(u, *shown[1]))
    off_scale = any(np.any((v < lo) | (v > hi)) for v, (lo, hi) in
                    ((x_other[np.isfinite(x_other)], ylim[0]),
                     (u_other[np.isfinite(u_other)], ylim[1])))
    note = f", {other}" if other else ""
    note += ", off scale" if off_scale else ""
    text = (f"{gains}   e1_ss formula (no integrator) = "
            f"{value_text(predicted, missing=loop_P.none_text)}\n"
            f"final error x1(12) - x_des: with integrator "
            f"{_final_text(final['integrator'], loop_I.kind, '.2g')}, without "
            f"{_final_text(final['proportional'], loop_P.kind, '.3g')}")
    data = {"K_I": K_I, "K_P": K_P, "poles": poles, "t": _T, "x": x,
            "u": np.column_stack([u, u_other]),
            "refs": np.column_stack([np.full(_T.size, X_DES), x_other]),
            "final_error": final, "predicted_error": predicted, "ylim": ylim,
            "other_note": note, "title": eigenvalue_title(poles, digits=2), "text": text}
    if warning:
        data["warning"] = warning
    return data


def _setup(fig) -> dict:
    art = response_layout(fig, states=("$x_1$",), controls=("$u$", "$u$ (other loop)"),
                          references=("$x_{des}$", "$x_1$ (other loop)"), with_poles=True)
    ref, other = art["references"]
    ref.set_linestyle(":")
    ref.set_color("k")
    other.set_linestyle("-")
    other.set_color("0.6")
    other.set_linewidth(1.0)
    art["controls"][1].set_color("0.6")
    art["controls"][1].set_linewidth(1.0)
    # the states' legend has the top band of its axes to itself (_update leaves it free of
    # curves, and the load marker stops below it): "best" had found no free place at some
    # slider values (p1 = 1, d = -10), where the curves and the marker at t = 6 s cross the
    # whole axes
    top = 1.0 - LEGEND_BAND
    art["ax_states"].axvline(T_DISTURBANCE, ymax=top, color="C3", linewidth=0.8,
                             linestyle="--", zorder=0)
    art["ax_control"].axvline(T_DISTURBANCE, color="C3", linewidth=0.8, linestyle="--",
                              zorder=0)
    art["ax_states"].text(T_DISTURBANCE, top, " load d on", color="C3", fontsize="small",
                          va="top", transform=art["ax_states"].get_xaxis_transform(), zorder=4,
                          bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0})
    legend = _legend(art["ax_states"], "band", fontsize="small")
    if art["ax_control"].get_legend() is not None:  # grey = other loop, as in the states legend
        art["ax_control"].get_legend().remove()
    art["other_label"] = legend.get_texts()[-1]     # "... (other loop, unstable, off scale)"
    # the numbers above the control panel, clear of the curves (as notebooks 06 and 08); the
    # x10^k of a diverging u goes right, or it would lift them into the states panel
    art["text"] = art["ax_control"].set_title("", loc="left", fontsize="small")
    art["ax_control"].yaxis.set_offset_position("right")
    return art


def _update(artists: dict, data: dict) -> None:
    update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"],
                    refs=data["refs"], title=data["title"])
    # the grey loop may run off the axes; the top band is the legend's
    artists["ax_states"].set_ylim(*legend_band(*data["ylim"][0]))
    artists["ax_control"].set_ylim(*data["ylim"][1])
    artists["other_label"].set_text(f"$x_1$ (other loop{data['other_note']})")
    artists["text"].set_text(data["text"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the three poles and the disturbance, and a toggle for the integrator.

    Parameters
    ----------
    **overrides
        Start values of the controls: ``p1``, ``p2``, ``p3`` (in [-8, 1]; default the
        lecture's -2, -3, -4), ``d`` (in [-10, 10], default -3) and ``integrator`` (default
        True).

    Returns
    -------
    ctrlnb.widgets.Explorer
        Display it in a notebook to get the controls and the figure.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.integral import explorer
    >>> ex = explorer()
    >>> print(np.round(ex.data["K_I"], 4))
    [[24. 23.  7.]]
    >>> ex.set(d=5.0, integrator=False)
    >>> round(ex.data["final_error"]["proportional"], 3), ex.last_error
    (-1.167, None)
    >>> ex.set(p3=1.0, integrator=True); ex.banner.startswith("Warning: unstable")
    True
    """
    p1, p2, p3 = LECTURE_POLES["integrator"]
    defaults = {"p1": p1, "p2": p2, "p3": p3, "d": -3.0, "integrator": True}
    v = start_values(defaults, overrides)
    controls = [
        # Try this 2: a pole close to the imaginary axis, -0.5
        Slider("p1", -8.0, 1.0, float(v["p1"]), step=0.1, description="pole $p_1$", marks=(-0.5,)),
        Slider("p2", -8.0, 1.0, float(v["p2"]), step=0.1, description="pole $p_2$", marks=(-0.5,)),
        Slider("p3", -8.0, 1.0, float(v["p3"]), step=0.1, description="pole $p_3$", marks=(-0.5,)),
        Slider("d", -10.0, 10.0, float(v["d"]), step=0.5, description="disturbance $d$"),
        Toggle("integrator", bool(v["integrator"]), description="integrator on"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title=f"Integral action: x_des = {X_DES:g}, load d from t = "
                          f"{T_DISTURBANCE:g} s")

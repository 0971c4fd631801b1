"""Explorer for notebook 05 (sinusoid tracking): frequency, poles, integrator and feedforward.

The lecture's tracking loop: x'' + 2 x' + 3 x = u follows x_des = sin(w t) with
u = u_ff - K (x - [sin w t; w cos w t]), K from Ackermann's formula; optionally with the error
integrator (state [e_I, x1, x2], e_I' = x1 - sin w t, three poles) and optionally with the
feedforward u_ff = x_d'' + 2 x_d' + 3 x_d that removes the residual error. The figure shows x1
against the reference, the control, the closed-loop poles, and the steady-state error amplitude
predicted from the frequency response next to the one fitted to the simulation.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.sinusoid import compute
>>> d = compute(2.0, -2.0, -3.0, -4.0, False, False)
>>> print(np.round(d["K"], 4), round(d["predicted"], 4), round(d["simulated"], 4))
[[3. 3.]] 0.4043 0.4043
>>> round(compute(2.0, -2.0, -3.0, -4.0, True, False)["predicted"], 4)
0.1808
"""

from __future__ import annotations

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..examples import LECTURE_POLES, smd_with_integrator, spring_mass_damper
from ..frequency import fit_sinusoid, sinusoid_error, sinusoid_response
from ..placement import acker
from ..plotting import eigenvalue_title, response_layout, update_response, value_text
from ..references import Sinusoid, stack
from ..widgets import Explorer, Slider, Toggle
from . import fitted_text, loop_stability, verdict_first

__all__ = ["loop", "compute", "explorer"]

_T = np.linspace(0.0, 25.0, 501)          # the lecture's 0:0.1:25, at twice the resolution
_PERIODS = 3                               # fit the error over the last 3 periods


def loop(omega: float, integrator: bool, feedforward: bool) -> dict:
    """The lecture's tracking loop for x_des = sin(omega t), in the forms ctrlnb needs.

    Parameters
    ----------
    omega : float
        Reference frequency (rad/s).
    integrator : bool
        Use the integrator-augmented state ``[e_I, x1, x2]`` (notes' In [21]).
    feedforward : bool
        Add ``u_ff = x_d'' + 2 x_d' + 3 x_d``.

    Returns
    -------
    dict
        ``"A"``, ``"B"``; for :func:`ctrlnb.simulate_feedback`: ``"x_ref"``, ``"u_ff"``,
        ``"disturbance"``, ``"E"``; for :mod:`ctrlnb.frequency` (coefficients of
        ``[r, r', r'']``): ``"M"``, ``"F"``, ``"E_freq"``; and ``"x0"``.

    Examples
    --------
    >>> from ctrlnb.explorers.sinusoid import loop
    >>> L = loop(2.0, True, True)
    >>> L["A"].shape, L["M"].tolist(), L["F"].tolist()
    ((3, 3), [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[3.0, 2.0, 1.0]])
    """
    r = Sinusoid(omega=float(omega))
    out = {"u_ff": r.diff(2) + 2 * r.diff() + 3 * r if feedforward else None,
           "F": np.array([[3.0, 2.0, 1.0]]) if feedforward else None}
    if integrator:
        A, B = smd_with_integrator()
        E = np.array([[-1.0], [0.0], [0.0]])
        out.update(A=A, B=B, x_ref=stack(0.0, r, r.diff()), disturbance=r, E=E,
                   M=np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), E_freq=E, x0=np.zeros(3))
    else:
        A, B = spring_mass_damper()
        out.update(A=A, B=B, x_ref=r, disturbance=None, E=None, M=np.eye(2), E_freq=None,
                   x0=np.zeros(2))
    return out


def compute(omega: float, p1: float, p2: float, p3: float, integrator: bool,
            feedforward: bool) -> dict:
    """Gain, simulation and predicted/simulated error amplitude (no plotting).

    Parameters
    ----------
    omega : float
        Reference frequency (rad/s), > 0.
    p1, p2 : float
        Closed-loop poles (the plant's two).
    p3 : float
        The third pole, used only with the integrator.
    integrator, feedforward : bool
        See :func:`loop`.

    Returns
    -------
    dict
        ``"K"``, ``"poles"``, ``"t"``, ``"x1"`` (N, 1), ``"ref"`` (N, 1), ``"u"`` (N, 1),
        ``"predicted"`` (steady-state error amplitude from the frequency response),
        ``"simulated"`` (fitted over the last 3 periods, but not before half the run; NaN if
        the loop is unstable), ``"settled"`` (False while the slowest pole's transient,
        exp(max Re t_from), is above 1e-3 of its start when the fit begins: the text then says
        "not settled" instead of the fitted number),
        ``"title"``, ``"text"`` and ``"warning"`` when unstable.

    Examples
    --------
    >>> from ctrlnb.explorers.sinusoid import compute
    >>> d = compute(2.0, -2.0, -3.0, -4.0, False, True)     # feedforward: no residual error
    >>> d["predicted"] < 1e-9, d["simulated"] < 1e-6
    (True, True)
    """
    L = loop(omega, integrator, feedforward)
    poles = [p1, p2, p3] if integrator else [p1, p2]
    K = acker(L["A"], L["B"], poles)
    stability = loop_stability(L["A"], L["B"], K, grows=", no steady state",
                               stays=", no steady state")
    cl = stability.poles
    # exact: forced response from the frequency response + free response (same as
    # simulate_feedback, which tests/test_explorer_sinusoid.py checks, but ~10x faster)
    res = sinusoid_response(L["A"], L["B"], K, L["M"], omega, L["x0"], _T, u_ff=L["F"],
                            E=L["E_freq"])
    i1 = 1 if integrator else 0
    t = res.t
    ref = np.sin(omega * t)
    err = sinusoid_error(L["A"], L["B"], K, L["M"], omega, u_ff=L["F"], E=L["E_freq"])
    # the last 3 periods, but never starting before half the run (t = 12.5 s; 3 periods do not
    # fit after it for omega < 1.5): a sin + cos + offset fit at the known frequency is exact on
    # any window once the transient has died out
    t_from = max(_T[-1] - _PERIODS * 2 * np.pi / omega, _T[-1] / 2)
    simulated = (fit_sinusoid(t, res.x[:, i1] - ref, omega, t_from=t_from)[0]
                 if err.stable and not res.diverged else float("nan"))
    settled, shown = fitted_text(simulated, cl, t_from, _T[-1])
    data = {"K": K, "poles": cl, "t": t, "x1": res.x[:, [i1]], "ref": ref[:, None],
            "u": res.u, "predicted": err.amplitude, "simulated": simulated, "settled": settled,
            "title": eigenvalue_title(cl, digits=2),
            "text": (f"steady-state |e|: predicted {value_text(err.amplitude, '.4f')}, {shown}"
                     if err.stable else
                     f"steady-state |e|: {value_text(np.nan, missing=stability.none_text)}")}
    warning = verdict_first(stability.verdict, res)
    if warning:
        data["warning"] = warning
    return data


def _setup(fig) -> dict:
    art = response_layout(fig, states=("$x_1$",), references=(r"$\sin\omega t$",),
                          controls=("$u$",), with_poles=True, legend="outside")
    # the numbers above the control panel, clear of the curves (as notebooks 06 and 08): a box
    # inside hid the peaks of u (omega = 6) and its hump (omega = 0.2); the x10^k of a
    # diverging u goes right, or it would lift them into the states panel
    art["text"] = art["ax_control"].set_title("", loc="left", fontsize="small", pad=3)
    art["ax_control"].yaxis.set_offset_position("right")
    return art


def _update(artists: dict, data: dict) -> None:
    update_response(artists, data["t"], data["x1"], data["u"], poles=data["poles"],
                    refs=data["ref"], title=data["title"], t_end=_T[-1])
    artists["text"].set_text(data["text"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the reference frequency and the poles; toggles for integrator and feedforward.

    Parameters
    ----------
    **overrides
        Start values: ``omega`` (in [0.2, 6], default the lecture's 2), ``p1``, ``p2``, ``p3``
        (in [-10, 1]; default -2, -3, -4), ``integrator`` and ``feedforward`` (default False).

    Returns
    -------
    ctrlnb.widgets.Explorer

    Examples
    --------
    >>> from ctrlnb.explorers.sinusoid import explorer
    >>> ex = explorer()
    >>> round(ex.data["predicted"], 4)
    0.4043
    >>> ex.set(integrator=True)
    >>> round(ex.data["predicted"], 4), ex.last_error
    (0.1808, None)
    >>> ex.set(feedforward=True, omega=4.0)
    >>> ex.data["predicted"] < 1e-9
    True
    >>> ex.set(p1=0.5); ex.banner[:20]
    'Warning: unstable: a'
    """
    p1, p2, p3 = LECTURE_POLES["sinusoid_integrator"]
    defaults = {"omega": 2.0, "p1": p1, "p2": p2, "p3": p3, "integrator": False,
                "feedforward": False}
    v = start_values(defaults, overrides)
    controls = [
        Slider("omega", 0.2, 6.0, float(v["omega"]), step=0.1, description=r"$\omega$ (rad/s)"),
        Slider("p1", -10.0, 1.0, float(v["p1"]), step=0.1, description="pole $p_1$"),
        Slider("p2", -10.0, 1.0, float(v["p2"]), step=0.1, description="pole $p_2$"),
        Slider("p3", -10.0, 1.0, float(v["p3"]), step=0.1,
               description="pole $p_3$ (integrator)"),
        Toggle("integrator", bool(v["integrator"]), description="error integrator"),
        Toggle("feedforward", bool(v["feedforward"]), description="feedforward $u_d$"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title=r"Tracking $\sin\omega t$: x'' + 2x' + 3x = u",
                    handout_combinations=[{"p1": -8.0, "p2": -8.0}])   # Try this 2

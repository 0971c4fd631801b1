"""Explorer for notebook 07 (actuator dynamics): the actuator bandwidth K_u and the gain design.

The lecture's loop: the spring-mass-damper with the error integrator and a first-order actuator
u' = -K_u (u - u_c), state [e_I, x1, x2, u], tracking x_des = sin(2t) with
u_c = u_ff - K (z - z_ref), poles -2, -3, -4, -10. The slider moves K_u; the gain is either the
one designed for the lecture's K_u = 5, re-placed for the current K_u, or the 3-state integrator
gain K = [24, 23, 7] that ignores the actuator. The reference for the u state is 0 or the
steady-state input u_ss = x_d'' + 2 x_d' + 3 x_d (the lecture), or the lecture's u_ss plus the
commanded feedforward u_c,ff = u_ss + u_ss'/K_u that removes the error. The figure shows x1
against the reference, the commanded and the actual input, the closed-loop poles, and the
steady-state error amplitude (predicted and simulated); lightly damped or unstable loops are
flagged.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.actuator import compute
>>> d = compute(5.0, "lecture", "u_ss")
>>> print(np.round(d["K"], 4), round(d["predicted"], 4))
[[48.  46.6 15.8  2.4]] 0.0955
>>> compute(5.0, "lecture", "exact")["predicted"] < 1e-9
True
"""

from __future__ import annotations

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..examples import LECTURE_POLES, smd_with_integrator_and_actuator
from ..frequency import fit_sinusoid, sinusoid_error, sinusoid_response
from ..placement import place
from ..plotting import (
    eigenvalue_title,
    response_layout,
    update_response,
    value_text,
)
from ..widgets import Choice, Explorer, Slider
from . import fitted_text, loop_stability, verdict_first

__all__ = ["DESIGNS", "FEEDFORWARDS", "reference_matrices", "gain", "compute", "explorer"]

#: label -> value of the "design" choice
DESIGNS = {"designed for K_u = 5 (lecture)": "lecture",
           "re-placed for this K_u": "replace",
           "ignoring the actuator: K = [24, 23, 7, 0]": "ignore"}
#: label -> value of the "feedforward" choice
FEEDFORWARDS = {"none: u reference 0": "none",
                "u reference u_ss (lecture)": "u_ss",
                "u_ss and u_c,ff = u_ss + u_ss'/K_u": "exact"}

_OMEGA = 2.0
_T = np.linspace(0.0, 20.0, 401)                    # the lecture's 0:0.1:20, twice as fine
_POLES = LECTURE_POLES["actuator"]
_E = np.array([[-1.0], [0.0], [0.0], [0.0]])
_DAMPING_FLAG = 0.2
_ON_FLAG = 1e-9         # a damping ratio this close to the flag is on it (rounding), not below


def reference_matrices(k_u: float, feedforward: str) -> tuple[np.ndarray, np.ndarray | None]:
    """The reference state and feedforward as coefficients of ``[r, r', r'', r''']``.

    Parameters
    ----------
    k_u : float
        Actuator bandwidth.
    feedforward : {"none", "u_ss", "exact"}

    Returns
    -------
    M : ndarray, shape (4, 4)
        ``z_ref = M [r, r', r'', r''']``: ``[0, r, r', u_ref]`` with ``u_ref`` 0 or
        ``u_ss = 3 r + 2 r' + r''``.
    F : ndarray, shape (1, 4) or None
        ``u_c,ff = u_ss + u_ss' / k_u`` for ``"exact"``, else None.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.actuator import reference_matrices
    >>> M, F = reference_matrices(5.0, "exact")
    >>> M[3].tolist(), np.round(F, 4).tolist()
    ([3.0, 2.0, 1.0, 0.0], [[3.0, 2.6, 1.4, 0.2]])
    """
    M = np.zeros((4, 4))
    M[1, 0] = M[2, 1] = 1.0
    if feedforward in ("u_ss", "exact"):
        M[3, :3] = (3.0, 2.0, 1.0)
    elif feedforward != "none":
        raise ValueError(f"feedforward must be one of {list(FEEDFORWARDS.values())}; "
                         f"got {feedforward!r}.")
    F = None
    if feedforward == "exact":
        u_ss = np.array([3.0, 2.0, 1.0, 0.0])
        F = (u_ss + np.roll(u_ss, 1) / float(k_u))[None, :]
    return M, F


def gain(k_u: float, design: str) -> np.ndarray:
    """The state-feedback gain for the chosen design (see :data:`DESIGNS`).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.actuator import gain
    >>> print(np.round(gain(0.5, "replace"), 4))
    [[480. 466. 158.  33.]]
    >>> gain(0.5, "ignore").tolist()
    [[24.0, 23.0, 7.0, 0.0]]
    """
    if design == "lecture":
        return place(*smd_with_integrator_and_actuator(5.0), _POLES)
    if design == "replace":
        return place(*smd_with_integrator_and_actuator(k_u), _POLES)
    if design == "ignore":
        return np.array([[24.0, 23.0, 7.0, 0.0]])
    raise ValueError(f"design must be one of {list(DESIGNS.values())}; got {design!r}.")


def compute(k_u: float, design: str, feedforward: str) -> dict:
    """Poles, exact response and error amplitude for one actuator bandwidth (no plotting).

    Returns
    -------
    dict
        ``"K"``, ``"poles"``, ``"damping"`` (smallest damping ratio of the poles), ``"t"``,
        ``"x1"`` (N, 1), ``"ref"`` (N, 1), ``"u"`` (N, 2: commanded u_c, actual u),
        ``"predicted"`` and ``"simulated"`` steady-state error amplitudes, ``"settled"``
        (False while the slowest pole's transient, exp(max Re t_from), is above 1e-3 of its
        start when the fit window begins: the text then says "not settled" instead of the
        fitted number), ``"title"``, ``"text"`` and ``"warning"`` (unstable, or damping below
        0.2).

    Examples
    --------
    >>> from ctrlnb.explorers.actuator import compute
    >>> d = compute(0.5, "ignore", "u_ss")
    >>> d["warning"][:8]
    'unstable'
    """
    A, B = smd_with_integrator_and_actuator(k_u)
    K = gain(k_u, design)
    M, F = reference_matrices(k_u, feedforward)
    gain_note = f" (K_u = {k_u:g} with this gain)"
    stability = loop_stability(A, B, K, grows=gain_note, stays=f"{gain_note}: it never decays")
    poles = stability.poles
    res = sinusoid_response(A, B, K, M, _OMEGA, np.zeros(4), _T, u_ff=F, E=_E)
    err = sinusoid_error(A, B, K, M, _OMEGA, u_ff=F, E=_E)
    t = res.t
    ref = np.sin(_OMEGA * t)
    t_from = _T[-1] - 3 * np.pi          # the last 3 periods of sin(2t)
    simulated = (fit_sinusoid(t, res.x[:, 1] - ref, _OMEGA, t_from=t_from)[0]
                 if err.stable and not res.diverged else float("nan"))
    damping = float(np.min(-poles.real / np.abs(poles)))
    re_max = float(np.max(poles.real))
    settled, shown = fitted_text(simulated, poles, t_from, _T[-1])
    data = {"K": K, "poles": poles, "damping": damping, "t": t, "x1": res.x[:, [1]],
            "ref": ref[:, None], "u": np.column_stack([res.u[:, 0], res.x[:, 3]]),
            "predicted": err.amplitude, "simulated": simulated, "settled": settled,
            "title": eigenvalue_title(poles, digits=2),
            "text": ((f"|e| predicted {value_text(err.amplitude, '.4f')}, {shown}"
                      if err.stable else f"|e|: {value_text(np.nan, missing=stability.none_text)}")
                     + f"\nmin damping {_damping_text(damping)}   "
                     f"K = [{', '.join(f'{k:.3g}' for k in np.ravel(K))}]")}
    verdict = stability.verdict
    if verdict is None and damping < _DAMPING_FLAG - _ON_FLAG:
        verdict = (f"lightly damped: damping ratio {_damping_text(damping)} < {_DAMPING_FLAG} "
                   f"(slowest decay Re = {re_max:.3g})")
    warning = verdict_first(verdict, res)
    if warning:
        data["warning"] = warning
    return data


def _damping_text(damping: float) -> str:
    """Two decimals, or one significant digit where those would read 0.00 or -0.00 (a pair just
    across the imaginary axis has a damping ratio of -0.0005); 0.00 on the axis itself, up to
    rounding. More decimals where two would round onto the flag's 0.2 from either side (0.197
    read "0.20 < 0.2"; 0.1996 is "0.1996", not "0.200")."""
    if abs(damping) < 1e-9:
        return "0.00"
    if abs(damping - _DAMPING_FLAG) < _ON_FLAG:          # the flag itself, up to rounding
        return f"{_DAMPING_FLAG:.2f}"
    if abs(damping) >= 0.005:
        decimals = 2
        while float(f"{damping:.{decimals}f}") == _DAMPING_FLAG:
            decimals += 1                                    # 0.1996: "0.1996", not "0.200"
        return f"{damping:.{decimals}f}"
    return f"{damping:.1g}"


def _setup(fig) -> dict:
    art = response_layout(fig, states=("$x_1$",), references=(r"$\sin 2t$",),
                          controls=("commanded $u_c$", "actual $u$"), with_poles=True,
                          legend="outside")
    # the numbers above the control panel, clear of the curves (as notebooks 06 and 08): a box
    # inside hid the peaks of u_c at small K_u; the x10^k of a large u goes right, or it would
    # lift them into the states panel
    art["text"] = art["ax_control"].set_title("", loc="left", fontsize="small")
    art["ax_control"].yaxis.set_offset_position("right")
    return art


def _update(artists: dict, data: dict) -> None:
    update_response(artists, data["t"], data["x1"], data["u"], poles=data["poles"],
                    refs=data["ref"], title=data["title"], t_end=_T[-1])
    artists["text"].set_text(data["text"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """A slider for the actuator bandwidth K_u; choices of gain design and feedforward.

    Parameters
    ----------
    **overrides
        Start values: ``k_u`` (in [0.2, 50], default the lecture's 5), ``design`` (one of
        the values of :data:`DESIGNS`, default "lecture") and ``feedforward`` (one of the
        values of :data:`FEEDFORWARDS`, default "u_ss").

    Returns
    -------
    ctrlnb.widgets.Explorer

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.actuator import explorer
    >>> ex = explorer()
    >>> round(ex.data["predicted"], 4)
    0.0955
    >>> ex.set(k_u=0.5)
    >>> round(ex.data["damping"], 2), ex.banner[:23]
    (0.14, 'Warning: lightly damped')
    >>> ex.set(design="replace")
    >>> print(np.round(ex.data["poles"].real, 4), ex.last_error)
    [-10.  -4.  -3.  -2.] None
    """
    defaults = {"k_u": 5.0, "design": "lecture", "feedforward": "u_ss"}
    v = start_values(defaults, overrides)
    controls = [
        Slider("k_u", 0.2, 50.0, float(v["k_u"]), step=0.1, description="actuator $K_u$",
               marks=(0.4, 0.5, 0.7)),        # Try this 1-2: the unstable window near 0.5
        Choice("design", DESIGNS, v["design"], description="gain"),
        Choice("feedforward", FEEDFORWARDS, v["feedforward"], description="feedforward"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title="Actuator dynamics u' = -K_u (u - u_c), tracking sin 2t")

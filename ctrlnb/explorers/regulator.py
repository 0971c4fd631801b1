"""Explorer for notebook 02 (regulator): move the closed-loop poles of the double integrator.

The lecture's regulator: x'' = u with u = -K x, K from Ackermann's formula for two poles, started
at x0 = [1, 0]. The poles are given either as two real numbers p1, p2 or, for a complex pair, by
the damping ratio zeta and natural frequency w_n (s^2 + 2 zeta w_n s + w_n^2). The figure shows
the response, the control effort (peak |u| written on the plot) and the poles in the complex
plane; an unstable or undamped choice is flagged on the figure.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.explorers.regulator import compute
>>> data = compute("real", -2.0, -3.0, 0.7, 2.0)
>>> print(np.round(data["K"], 4), round(data["peak_u"], 4))
[[6. 5.]] 6.0
"""

from __future__ import annotations

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..errors import ControlInputError
from ..examples import LECTURE_POLES, double_integrator
from ..placement import acker
from ..plotting import eigenvalue_title, response_layout, update_response
from ..simulate import simulate_feedback
from ..widgets import Choice, Explorer, Slider
from . import loop_stability, verdict_first

__all__ = ["PARAMETRISATIONS", "design_poles", "compute", "explorer"]

#: label shown in the drop-down -> value passed to :func:`design_poles`
PARAMETRISATIONS = {"two real poles p1, p2": "real",
                    "complex pair: damping ratio, natural frequency": "complex"}

_A, _B = double_integrator()
_X0 = np.array([1.0, 0.0])
_T = np.linspace(0.0, 8.0, 161)          # the lecture's 0:0.1:8, at twice the resolution


def design_poles(parametrisation: str, p1: float, p2: float, zeta: float, wn: float
                 ) -> np.ndarray:
    """The two desired closed-loop poles for either parametrisation.

    Parameters
    ----------
    parametrisation : {"real", "complex"}
        ``"real"``: the poles are ``p1`` and ``p2``. ``"complex"``: the roots of
        ``s^2 + 2 zeta wn s + wn^2``, i.e. ``-zeta wn +- j wn sqrt(1 - zeta^2)`` when zeta < 1
        (a real pair when zeta >= 1).
    p1, p2 : float
        The real poles (used when ``parametrisation == "real"``).
    zeta, wn : float
        Damping ratio (>= 0) and natural frequency (> 0) (used when ``"complex"``).

    Returns
    -------
    ndarray, shape (2,)
        Complex dtype for a complex pair, float otherwise.

    Examples
    --------
    >>> from ctrlnb.explorers.regulator import design_poles
    >>> print(design_poles("complex", 0, 0, 0.6, 5.0))
    [-3.+4.j -3.-4.j]
    >>> print(design_poles("real", -2.0, -3.0, 0.6, 5.0))
    [-2. -3.]
    """
    if parametrisation == "real":
        return np.array([float(p1), float(p2)])
    if parametrisation != "complex":
        raise ControlInputError(f"parametrisation must be 'real' or 'complex'; got "
                                f"{parametrisation!r}.")
    zeta, wn = float(zeta), float(wn)
    if wn <= 0 or zeta < 0:
        raise ControlInputError(f"the damping ratio zeta must be >= 0 and the natural frequency "
                                f"wn > 0; got zeta = {zeta}, wn = {wn}.")
    if zeta < 1:
        wd = wn * np.sqrt(1.0 - zeta**2)
        return np.array([-zeta * wn + 1j * wd, -zeta * wn - 1j * wd])
    root = wn * np.sqrt(zeta**2 - 1.0)
    return np.array([-zeta * wn + root, -zeta * wn - root])


def compute(parametrisation: str, p1: float, p2: float, zeta: float, wn: float) -> dict:
    """Gain, closed-loop response and control effort for the chosen poles (no plotting).

    Returns
    -------
    dict
        ``"K"`` (1, 2) from Ackermann's formula, ``"poles"`` (the eigenvalues of A - BK),
        ``"t"``, ``"x"`` (N, 2), ``"u"`` (N, 1), ``"peak_u"`` (max |u|), ``"title"`` (the
        lecture's "lambda_A are ..." title), ``"effort"`` (the text written on the control
        plot) and ``"warning"`` when a pole is on or right of the imaginary axis.

    Examples
    --------
    >>> from ctrlnb.explorers.regulator import compute
    >>> d = compute("complex", 0.0, 0.0, 0.0, 2.0)      # zeta = 0: undamped
    >>> d["warning"]
    'on the stability boundary: a closed-loop pair at ±2i (zeta = 0): it oscillates forever'
    """
    desired = design_poles(parametrisation, p1, p2, zeta, wn)
    K = acker(_A, _B, desired)
    stability = loop_stability(
        _A, _B, K, grows=", the response grows",
        stays=(" (zeta = 0): it oscillates forever" if parametrisation == "complex"
               else ": the response does not decay"))
    poles = stability.poles
    res = simulate_feedback(_A, _B, K, _X0, _T)
    peak = float(np.max(np.abs(res.u)))
    data = {"K": K, "poles": poles, "t": res.t, "x": res.x, "u": res.u, "peak_u": peak,
            "title": eigenvalue_title(poles, digits=2),
            "effort": f"peak |u| = {peak:.3g}   K = [{K[0, 0]:.3g}, {K[0, 1]:.3g}]"}
    warning = verdict_first(stability.verdict, res)
    if warning:
        data["warning"] = warning
    return data


def _setup(fig) -> dict:
    art = response_layout(fig, states=("$x_1$", "$x_2$"), controls=("$u = -Kx$",),
                          with_poles=True)
    # placed at each draw, off the curves (a growing response fills the upper right)
    art["ax_states"].legend(loc="best", fontsize="small")
    # the numbers above the control panel, clear of the curves (as notebooks 06 and 08): a box
    # inside hid u's troughs (zeta = 0) and its growth (an unstable pole); the x10^k of a
    # growing u goes right, or it would lift them into the states panel
    art["effort"] = art["ax_control"].set_title("", loc="left", fontsize="small")
    art["ax_control"].yaxis.set_offset_position("right")
    return art


def _update(artists: dict, data: dict) -> None:
    update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"],
                    title=data["title"], t_end=_T[-1])
    artists["effort"].set_text(data["effort"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the regulator's two closed-loop poles (or zeta and w_n of a complex pair).

    Parameters
    ----------
    **overrides
        Start values of the controls: ``parametrisation`` ("real" or "complex"), ``p1``,
        ``p2`` (in [-8, 1]; default the lecture's -2 and -3), ``zeta`` (in [0, 2], default
        0.7) and ``wn`` (in [0.5, 8], default 3).

    Returns
    -------
    ctrlnb.widgets.Explorer
        Display it in a notebook to get the controls and the figure.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.regulator import explorer
    >>> ex = explorer()
    >>> print(np.round(ex.data["K"], 4))
    [[6. 5.]]
    >>> ex.set(parametrisation="complex", zeta=0.5, wn=2.0)
    >>> print(np.round(ex.data["poles"], 4), ex.last_error)
    [-1.-1.7321j -1.+1.7321j] None
    >>> ex.set(parametrisation="real", p1=0.5); ex.banner
    'Warning: unstable: a closed-loop pole at Re = +0.5 > 0, the response grows'
    """
    p1, p2 = LECTURE_POLES["regulator"]
    defaults = {"parametrisation": "real", "p1": p1, "p2": p2, "zeta": 0.7, "wn": 3.0}
    v = start_values(defaults, overrides)
    controls = [
        Choice("parametrisation", PARAMETRISATIONS, v["parametrisation"],
               description="poles given as"),
        Slider("p1", -8.0, 1.0, float(v["p1"]), step=0.1, description="pole $p_1$",
               marks=(-1.0, 0.5)),            # Try this 1: towards 0, then +0.5
        Slider("p2", -8.0, 1.0, float(v["p2"]), step=0.1, description="pole $p_2$"),
        Slider("zeta", 0.0, 2.0, float(v["zeta"]), step=0.05, description=r"damping $\zeta$",
               marks=(0.1,)),                 # Try this 3: zeta from 0.1 to 1.5
        Slider("wn", 0.5, 8.0, float(v["wn"]), step=0.1, description=r"$\omega_n$"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9, 5),
                    title="Regulator: x'' = u, u = -Kx, from x0 = [1, 0]",
                    handout_pairs=[("p1", "p2")])   # Try this 2: both poles at -8

"""Explorer for notebook 01 (controllability): a coupling that fades drives a system uncontrollable.

Two carts on a track, joined by a spring of stiffness ``k``; the force ``u`` pushes only cart 1,
state ``[q1, q1', q2, q2']``. Cart 2 feels the input only through the spring, so at ``k = 0`` the
pair (A, B) is uncontrollable (cart 2's position and velocity, the double eigenvalue 0, cannot be
moved). As ``k -> 0`` the smallest singular value of M_A shrinks like ``k`` and the least energy
``int u^2 dt`` that moves both carts by 1 m (from rest to rest) in ``T`` seconds grows like
``1 / k^2``: controllable on paper, but at a price that grows without bound.

Examples
--------
>>> from ctrlnb.explorers.controllability import smallest_singular_value, two_carts
>>> A, B = two_carts(0.5)
>>> print(A)
[[ 0.   1.   0.   0. ]
 [-0.5  0.   0.5  0. ]
 [ 0.   0.   0.   1. ]
 [ 0.5  0.  -0.5  0. ]]
>>> round(smallest_singular_value(0.1) / smallest_singular_value(0.01), 2)   # ~ proportional to k
9.95
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from ..controllability import ctrb, uncontrollable_modes
from ..energy import minimum_energy, minimum_energy_control
from ..errors import NotControllableError
from ..plotting import _legend, format_eigenvalue, info_box, short_ticks
from ..widgets import Explorer, Slider

__all__ = ["TARGET", "two_carts", "smallest_singular_value", "energy_curve", "compute",
           "explorer"]

#: The target state: both carts moved by 1 m and at rest, starting from rest at 0.
TARGET = np.array([1.0, 0.0, 1.0, 0.0])
_X0 = np.zeros(4)
_K_GRID = np.geomspace(1e-3, 2.0, 40)           # the curves' abscissa (log scale)
_SAMPLES = 81


def two_carts(k: float) -> tuple[np.ndarray, np.ndarray]:
    """Two unit masses joined by a spring of stiffness ``k``; the force acts on cart 1 only.

    Parameters
    ----------
    k : float
        Spring stiffness (>= 0); ``k = 0`` uncouples the carts.

    Returns
    -------
    A : ndarray, shape (4, 4)
        For the state ``[q1, q1', q2, q2']``.
    B : ndarray, shape (4, 1)
        ``[0, 1, 0, 0]^T``.

    Examples
    --------
    >>> from ctrlnb import uncontrollable_modes
    >>> from ctrlnb.explorers.controllability import two_carts
    >>> A, B = two_carts(0.0)
    >>> print(uncontrollable_modes(A, B))
    [0. 0.]
    """
    k = float(k)
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-k, 0.0, k, 0.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [k, 0.0, -k, 0.0]])
    return A, np.array([[0.0], [1.0], [0.0], [0.0]])


def smallest_singular_value(k: float) -> float:
    """sigma_min(M_A) for :func:`two_carts` with stiffness ``k`` (0 when uncontrollable).

    Examples
    --------
    >>> from ctrlnb.explorers.controllability import smallest_singular_value
    >>> smallest_singular_value(0.0)
    0.0
    >>> round(smallest_singular_value(1.0), 4)
    0.618
    """
    s = np.linalg.svd(ctrb(*two_carts(k)), compute_uv=False)
    return float(s[-1])


@lru_cache(maxsize=64)
def _energy_curve(T: float) -> np.ndarray:
    return np.array([minimum_energy(*two_carts(k), _X0, TARGET, T) for k in _K_GRID])


def energy_curve(T: float) -> tuple[np.ndarray, np.ndarray]:
    """Minimum energy to reach :data:`TARGET` in time ``T`` for a grid of stiffnesses.

    Returns
    -------
    k : ndarray, shape (40,)
        From 1e-3 to 2 (geometric spacing).
    energy : ndarray, shape (40,)
        ``min int_0^T u^2 dt`` for each ``k`` (from the controllability Gramian).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.controllability import energy_curve
    >>> k, E = energy_curve(3.0)
    >>> bool(np.all(np.diff(E) < 0))     # weaker spring, more energy
    True
    """
    return _K_GRID.copy(), _energy_curve(float(T)).copy()


_SIGMA_CURVE = np.array([smallest_singular_value(k) for k in _K_GRID])


def compute(k: float, T: float) -> dict:
    """Numbers for one position of the sliders (no plotting).

    Parameters
    ----------
    k : float
        Spring stiffness (>= 0).
    T : float
        Time allowed to reach :data:`TARGET` (> 0).

    Returns
    -------
    dict
        ``"sigma_min"`` (of M_A), ``"energy"`` (minimum energy, ``inf`` when unreachable),
        ``"modes"`` (uncontrollable eigenvalues), the curves ``"k_grid"``, ``"sigma_curve"``,
        ``"energy_curve"``, the minimum-energy steering ``"t"``, ``"q"`` (N, 2: the two cart
        positions), ``"u"`` (N,), ``"peak_u"``, the texts ``"summary"`` and ``"warning"``
        (when uncontrollable).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers.controllability import compute
    >>> d = compute(0.5, 3.0)
    >>> round(d["sigma_min"], 4), round(d["energy"], 1), bool(np.allclose(d["q"][-1], [1, 1]))
    (0.437, 150.7, True)
    >>> compute(0.0, 3.0)["warning"].startswith("k = 0")
    True
    """
    k, T = float(k), float(T)
    A, B = two_carts(k)
    sigma = smallest_singular_value(k)
    modes = uncontrollable_modes(A, B)
    t = np.linspace(0.0, T, _SAMPLES)
    data = {"sigma_min": sigma, "modes": modes, "k_grid": _K_GRID,
            "sigma_curve": _SIGMA_CURVE, "energy_curve": _energy_curve(T), "t": t, "k": k,
            "T": T}
    try:
        steer = minimum_energy_control(A, B, _X0, TARGET, T, t)
    except NotControllableError:
        nan = np.full(t.size, np.nan)
        data.update(energy=float("inf"), q=np.column_stack([nan, nan]), u=nan,
                    peak_u=float("inf"))
        names = ", ".join(format_eigenvalue(z) for z in modes)
        data["warning"] = (f"k = 0 uncouples the carts: no force on cart 1 moves cart 2 "
                           f"(uncontrollable modes {names}); E_min is infinite")
        data["summary"] = (f"k = {k:.2f}:  sigma_min(M_A) = 0,  E_min = inf\n"
                           "uncontrollable: no input reaches the target")
        return data
    data.update(energy=steer.energy, q=steer.x[:, [0, 2]], u=steer.u[:, 0],
                peak_u=float(np.max(np.abs(steer.u))))
    data["summary"] = (f"k = {k:.2f}:  sigma_min(M_A) = {sigma:.3g},  "
                       f"E_min = {steer.energy:.3g}\npeak |u| = {data['peak_u']:.3g}")
    return data


def _limits(values: np.ndarray, floor: float) -> tuple[float, float]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return -floor, floor
    lo, hi = min(float(finite.min()), -0.1 * floor), max(float(finite.max()), floor)
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def _setup(fig) -> dict:
    grid = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.25))
    ax_sigma = fig.add_subplot(grid[0, 0])
    ax_energy = fig.add_subplot(grid[1, 0], sharex=ax_sigma)
    ax_q = fig.add_subplot(grid[0, 1])
    ax_u = fig.add_subplot(grid[1, 1], sharex=ax_q)
    (sigma_line,) = ax_sigma.loglog(_K_GRID, _SIGMA_CURVE, color="C0")
    (sigma_dot,) = ax_sigma.loglog([], [], "o", color="C3")
    ax_sigma.set_ylabel(r"$\sigma_{min}(M_A)$")
    ax_sigma.set_title("distance from uncontrollability")
    ax_sigma.tick_params(labelbottom=False)
    (energy_line,) = ax_energy.loglog(_K_GRID, np.ones_like(_K_GRID), color="C1")
    (energy_dot,) = ax_energy.loglog([], [], "o", color="C3")
    ax_energy.set_xlabel("spring stiffness $k$")
    ax_energy.set_ylabel(r"$E_{min} = \int_0^T u^2\,dt$")
    (q1,) = ax_q.plot([], [], label="cart 1, $q_1$")
    (q2,) = ax_q.plot([], [], label="cart 2, $q_2$")
    target = ax_q.axhline(TARGET[0], color="0.4", linestyle="--", linewidth=0.9, label="target")
    # one row, placed at each draw off the curves: not on the right, where both carts reach the
    # target at t = T (the point of the panel), nor on cart 1's swing when T is short (three
    # rows found no free corner at the defaults and covered cart 1's swing below 0)
    _legend(ax_q, "row", fontsize="small")
    ax_q.set_ylabel("position")
    ax_q.set_title("minimum-energy steering to the target")
    ax_q.tick_params(labelbottom=False)
    (u_line,) = ax_u.plot([], [], color="C2")
    ax_u.set_xlabel("time")
    ax_u.set_ylabel("force $u$ on cart 1")
    summary = info_box(ax_u, 0.98, 0.95, ha="right")
    for ax in (ax_sigma, ax_energy, ax_q, ax_u):
        ax.grid(True, alpha=0.3)
    for ax in (ax_q, ax_u):
        short_ticks(ax)                 # "-50000" (k = 0.01, T = 1) becomes "-5" and x10^4
    return {"sigma_dot": sigma_dot, "sigma_line": sigma_line, "energy_line": energy_line,
            "energy_dot": energy_dot, "q1": q1, "q2": q2, "target": target, "u": u_line,
            "summary": summary, "ax_energy": ax_energy, "ax_q": ax_q, "ax_u": ax_u}


def _update(artists: dict, data: dict) -> None:
    k, E = data["k"], data["energy"]
    on_scale = k >= _K_GRID[0] and np.isfinite(E)
    artists["sigma_dot"].set_data([k] if on_scale else [], [data["sigma_min"]] if on_scale else [])
    artists["energy_dot"].set_data([k] if on_scale else [], [E] if on_scale else [])
    curve = data["energy_curve"]
    artists["energy_line"].set_data(data["k_grid"], curve)
    artists["ax_energy"].set_ylim(0.5 * float(curve.min()), 2.0 * float(curve.max()))
    t, q, u = data["t"], data["q"], data["u"]
    artists["q1"].set_data(t, q[:, 0])
    artists["q2"].set_data(t, q[:, 1])
    artists["u"].set_data(t, u)
    artists["ax_q"].set_xlim(0.0, data["T"])
    artists["ax_q"].set_ylim(*_limits(q, 1.2))
    artists["ax_u"].set_ylim(*_limits(u, 1.0))
    artists["summary"].set_text(data["summary"])


@settings_by_name
def explorer(**overrides) -> Explorer:
    """Sliders for the spring stiffness ``k`` (the coupling) and the time allowed ``T``.

    Parameters
    ----------
    **overrides
        Start values of the controls: ``k`` (in [0, 2], default 0.5) and ``T`` (in [1, 6],
        default 3).

    Returns
    -------
    ctrlnb.widgets.Explorer

    Examples
    --------
    >>> from ctrlnb.explorers.controllability import explorer
    >>> ex = explorer()
    >>> ex.set(k=0.05)
    >>> round(ex.data["sigma_min"], 4), ex.data["energy"] > 1e4, ex.last_error
    (0.05, True, None)
    >>> ex.set(k=0.0); ex.banner.startswith("Warning: k = 0")
    True
    """
    defaults = {"k": 0.5, "T": 3.0}
    v = start_values(defaults, overrides)
    controls = [
        Slider("k", 0.0, 2.0, float(v["k"]), step=0.01, description="coupling (spring) $k$",
               marks=(0.32, 0.16, 0.08, 0.04, 0.02)),  # Try this 1: halve k from 0.32
        Slider("T", 1.0, 6.0, float(v["T"]), step=0.25, description="time allowed $T$"),
    ]
    return Explorer(compute, _setup, _update, controls, figsize=(9.5, 5.5),
                    title="Two carts, force on cart 1 only: move both by 1 m in T seconds",
                    handout_combinations=[{"k": 0.05, "T": ...}])   # Try this 2: T at k = 0.05

"""Figures for the two-link arm: tracking plots, V(t), the arm drawn and animated.

Every helper takes the axes (or figure) to draw on, or makes its own with pyplot when given
none, and returns what it drew. Nothing here sets rcParams or calls ``plt.show()``.
"""

from __future__ import annotations

import numpy as np

from .._calls import explains_bad_calls
from .._validate import finite_scalar, whole_number
from ..errors import ControlInputError
from ..plotting import _check_figure, short_ticks
from .model import TwoLinkArm, joint_values
from .simulation import ArmSimResult

__all__ = ["tracking_layout", "update_tracking", "plot_tracking", "plot_lyapunov",
           "draw_arm", "animate"]

_JOINT_COLORS = ("C0", "C1")


_KINDS = {ArmSimResult: "an ArmSimResult (what simulate(arm, controller, reference, t, q0, "
                        "dq0) returns)",
          TwoLinkArm: "a TwoLinkArm (e.g. TwoLinkArm())"}


def _need(value, kind, name):
    """ControlInputError unless ``value`` is a ``kind`` (an ArmSimResult or a TwoLinkArm)."""
    if not isinstance(value, kind):
        raise ControlInputError(f"{name} must be {_KINDS[kind]}; got {type(value).__name__} "
                                f"{value!r:.40}.")


def _figure(fig, figsize):
    if fig is None:
        import matplotlib.pyplot as plt
        fig = plt.figure(figsize=figsize)
    _check_figure(fig, "plot_tracking", titled=True)
    return fig


def _axes(ax, caller: str):
    """ControlInputError unless ``ax`` is None or a matplotlib Axes (a string is a label)."""
    if ax is None or (hasattr(ax, "plot") and hasattr(ax, "set_yscale")):
        return
    hint = (f" A label goes by name: {caller}(res, label={ax!r:.40})."
            if isinstance(ax, str) else
            " For a figure, pass one of its axes: ax=fig.add_subplot()."
            if hasattr(ax, "add_subplot") else "")
    raise ControlInputError(
        f"{caller}: ax must be the matplotlib Axes to draw on, or None for a new figure; got "
        f"{type(ax).__name__} {ax!r:.40}.{hint}")


@explains_bad_calls
def tracking_layout(fig, *, angles: bool = True) -> dict:
    """Create the axes and lines of a tracking figure once (for an Explorer or a static plot).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    angles : bool, default True
        Include a first panel with q and q_d; otherwise only error and torque.

    Returns
    -------
    dict
        ``"axes"`` (list), ``"q"``, ``"qd"``, ``"e"``, ``"tau"`` (pairs of lines, one per
        joint), ``"text"`` (a text artist: the error panel's left-aligned title).

    Examples
    --------
    >>> from ctrlnb.arm.plotting import tracking_layout
    >>> from matplotlib.figure import Figure
    >>> art = tracking_layout(Figure(), angles=False)
    >>> len(art["axes"]), len(art["tau"])
    (2, 2)
    """
    n = 3 if angles else 2
    axes = list(np.atleast_1d(fig.subplots(n, 1, sharex=True)))
    for ax in axes:
        short_ticks(ax)                 # a diverging run's labels stay short, inside the figure
    art = {"axes": axes}
    if angles:
        ax = axes[0]
        art["q"] = [ax.plot([], [], color=c, label=f"$q_{i + 1}$")[0]
                    for i, c in enumerate(_JOINT_COLORS)]
        art["qd"] = [ax.plot([], [], color=c, ls="--", lw=1, label=f"$q_{{d,{i + 1}}}$")[0]
                     for i, c in enumerate(_JOINT_COLORS)]
        ax.set_ylabel("angle (rad)")
        ax.legend(loc="best", ncol=2, fontsize="small")     # placed at draw time, off the data
    ax_e, ax_tau = axes[-2], axes[-1]
    art["e"] = [ax_e.plot([], [], color=c, label=f"$e_{i + 1} = q_{i + 1} - q_{{d,{i + 1}}}$")[0]
                for i, c in enumerate(_JOINT_COLORS)]
    ax_e.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax_e.set_ylabel("error (rad)")
    ax_e.legend(loc="best", ncol=2, fontsize="small")        # placed at draw time, off the data
    art["tau"] = [ax_tau.plot([], [], color=c, label=fr"$\tau_{i + 1}$")[0]
                  for i, c in enumerate(_JOINT_COLORS)]
    ax_tau.set_ylabel("torque (N m)")
    ax_tau.set_xlabel("t (s)")
    # placed at draw time: a fixed corner lay on tau_1 pinned at a torque limit
    ax_tau.legend(loc="best", ncol=2, fontsize="small")
    # the run's numbers go above the error panel, clear of the curves and the legend
    art["text"] = ax_e.set_title("", loc="left", fontsize="small")
    return art


def _fit(ax, t, arrays, pad=0.08, t_end=None):
    lo = min(float(np.nanmin(a)) for a in arrays)
    hi = max(float(np.nanmax(a)) for a in arrays)
    if not np.isfinite(lo) or not np.isfinite(hi):
        lo, hi = -1.0, 1.0
    span = max(hi - lo, 1e-9)
    ax.set_ylim(lo - pad * span, hi + pad * span)
    end = t[-1] if t_end is None else max(float(t_end), t[-1])
    ax.set_xlim(t[0], end if end > t[0] else t[0] + 1.0)


@explains_bad_calls
def update_tracking(art: dict, result, text: str = "", t_end: float | None = None) -> None:
    """Move the lines of :func:`tracking_layout` to ``result`` (an ArmSimResult) and refit.

    ``t_end`` (default the result's last time) ends the time axis: pass the planned horizon, so
    that a run that diverged and stopped early is seen to stop.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, computed_torque, simulate
    >>> from ctrlnb.arm.plotting import tracking_layout, update_tracking
    >>> from matplotlib.figure import Figure
    >>> arm = TwoLinkArm()
    >>> res = simulate(arm, computed_torque(arm, 100, 20), JointSinusoid(),
    ...                np.linspace(0, 1, 51), [0.1, 0], [0, 0])
    >>> art = tracking_layout(Figure())
    >>> update_tracking(art, res, "PD")
    >>> art["text"].get_text(), len(art["e"][0].get_xdata())
    ('PD', 51)
    """
    _need(result, ArmSimResult, "result")
    t = result.t
    if "q" in art:
        for j in range(2):
            art["q"][j].set_data(t, result.q[:, j])
            art["qd"][j].set_data(t, result.qd[:, j])
        _fit(art["axes"][0], t, [result.q, result.qd], t_end=t_end)
    for j in range(2):
        art["e"][j].set_data(t, result.e[:, j])
        art["tau"][j].set_data(t, result.tau[:, j])
    _fit(art["axes"][-2], t, [result.e], t_end=t_end)
    _fit(art["axes"][-1], t, [result.tau], t_end=t_end)
    art["text"].set_text(text)


@explains_bad_calls
def plot_tracking(result, fig=None, title: str | None = None, *, figsize=(8, 6),
                  t_end: float | None = None):
    """Static tracking figure: q and q_d, the error, the torque. Returns the figure.

    A run that diverged says so above the torque panel, with where it stopped; pass the
    planned horizon as ``t_end`` to see the time axis go on past the stop.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, slotine_li, simulate
    >>> from ctrlnb.arm.plotting import plot_tracking
    >>> arm = TwoLinkArm()
    >>> res = simulate(arm, slotine_li(arm, 5, 20), JointSinusoid(), np.linspace(0, 1, 51),
    ...                [0.1, 0], [0, 0])
    >>> len(plot_tracking(res, title="Slotine-Li").axes)
    3
    """
    _need(result, ArmSimResult, "result")
    if t_end is not None:                   # before the figure: no empty figure left behind
        t_end = finite_scalar(t_end, "t_end")
    fig = _figure(fig, figsize)
    art = tracking_layout(fig)
    text = f"RMS error {result.rms_error():.2e} rad, peak torque {result.peak_torque():.1f} N m"
    if result.diverged and result.t.size:
        text = f"diverged: the run stops at t = {result.t[-1]:.3g} s. Up to there: {text}"
    update_tracking(art, result, text, t_end=t_end)
    if title:
        art["axes"][0].set_title(title)
    return fig


@explains_bad_calls
def plot_lyapunov(result, ax=None, label: str | None = None, *, log: bool = True):
    """Plot V(t) of a result that has one; returns the axes.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, slotine_li, simulate
    >>> from ctrlnb.arm.plotting import plot_lyapunov
    >>> arm = TwoLinkArm()
    >>> res = simulate(arm, slotine_li(arm, 5, 20), JointSinusoid(), np.linspace(0, 1, 51),
    ...                [0.1, 0], [0, 0])
    >>> plot_lyapunov(res).get_yscale()
    'log'
    """
    _need(result, ArmSimResult, "result")
    _axes(ax, "plot_lyapunov")
    if result.V is None:
        raise ControlInputError(
            "this result has no V(t): only slotine_li and passivity_based define one.")
    if ax is None:
        import matplotlib.pyplot as plt
        ax = plt.figure(figsize=(7, 3)).add_subplot()
    ax.plot(result.t, result.V, label=label)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("V(t)")
    if label:
        ax.legend()
    return ax


def draw_arm(ax, arm, q=None, **style):
    """Draw the arm at joint angles ``q`` as a line base-elbow-tip; return the Line2D.

    ``draw_arm(ax, arm, q)``: the axes to draw on first (``plt.gca()``,
    ``fig.add_subplot()``); ``style`` goes to ``ax.plot`` (``color="C1"``, ``ls="--"``).

    Examples
    --------
    >>> from ctrlnb.arm import TwoLinkArm
    >>> from ctrlnb.arm.plotting import draw_arm
    >>> from matplotlib.figure import Figure
    >>> line = draw_arm(Figure().add_subplot(), TwoLinkArm(), [0.0, 0.0])
    >>> line.get_xdata().tolist()
    [0.0, 1.0, 2.0]
    """
    if isinstance(ax, TwoLinkArm):
        raise ControlInputError(
            "draw_arm(ax, arm, q): the axes to draw on come first, then the arm and its 2 "
            "joint angles; got the arm first. E.g. draw_arm(plt.gca(), arm, [0.5, 0.3]) or "
            "draw_arm(fig.add_subplot(), arm, q).")
    if not hasattr(ax, "plot"):
        raise ControlInputError(
            f"draw_arm(ax, arm, q): ax must be the matplotlib Axes to draw on (plt.gca(), "
            f"fig.add_subplot()); got {type(ax).__name__} {ax!r:.40}.")
    _need(arm, TwoLinkArm, "arm")
    if q is None:
        raise ControlInputError("draw_arm(ax, arm, q): q, the 2 joint angles [rad], is missing; "
                                "e.g. draw_arm(ax, arm, [0.5, 0.3]) or res.q[-1] of a result.")
    q, stacked = joint_values(q, "q")
    if stacked:
        raise ControlInputError(
            f"draw_arm draws one configuration: q must be 2 joint angles, shape (2,); got a stack "
            f"of shape {q.shape}. For sample k of a result pass res.q[k] (res.q[-1] is the last); "
            "to show the motion use animate(arm, res).")
    elbow, tip = arm.positions(q)
    kw = {"marker": "o", "lw": 3, "color": "C0"} | style
    (line,) = ax.plot([0.0, elbow[0], tip[0]], [0.0, elbow[1], tip[1]], **kw)
    return line


@explains_bad_calls
def animate(arm, result, frames: int = 60, dpi: float = 60, figsize=(4, 4), interval=None):
    """Animate the arm following its reference (a FuncAnimation; call ``.to_jshtml()``).

    The reference arm is drawn dashed, the tip's reference path dotted.

    Parameters
    ----------
    arm : TwoLinkArm
        The arm to draw (its link lengths).
    result : ArmSimResult
    frames : int, default 60
        Frames, evenly spaced over the result (keep it modest: the HTML embeds each frame).
    dpi, figsize :
        Size of the frames.
    interval : float, optional
        Milliseconds between frames; default real time.

    Returns
    -------
    matplotlib.animation.FuncAnimation

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, computed_torque, simulate
    >>> from ctrlnb.arm.plotting import animate
    >>> arm = TwoLinkArm()
    >>> res = simulate(arm, computed_torque(arm, 100, 20), JointSinusoid(),
    ...                np.linspace(0, 1, 21), [0.1, 0], [0, 0])
    >>> anim = animate(arm, res, frames=5)
    >>> "<script" in anim.to_jshtml()
    True
    """
    _need(arm, TwoLinkArm, "arm")
    _need(result, ArmSimResult, "result")
    frames = whole_number(frames, "frames (the number of frames, e.g. 60)", minimum=1)
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    idx = np.unique(np.linspace(0, len(result.t) - 1, frames).round().astype(int))
    fig = plt.figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    reach = arm.l1 + arm.l2
    ax.set_xlim(-1.1 * reach, 1.1 * reach)
    ax.set_ylim(-1.1 * reach, 1.1 * reach)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    _, tip_ref = arm.positions(result.qd)
    ax.plot(tip_ref[:, 0], tip_ref[:, 1], ":", color="0.6", lw=1)
    ref_line = draw_arm(ax, arm, result.qd[0], color="0.6", ls="--", lw=2)
    line = draw_arm(ax, arm, result.q[0])
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize="small")

    def frame(k):
        for artist, q in ((line, result.q[k]), (ref_line, result.qd[k])):
            elbow, tip = arm.positions(q)
            artist.set_data([0.0, elbow[0], tip[0]], [0.0, elbow[1], tip[1]])
        label.set_text(f"t = {result.t[k]:.2f} s")
        return line, ref_line, label

    if interval is None:
        span = result.t[idx[-1]] - result.t[idx[0]]
        interval = 1000.0 * span / max(len(idx) - 1, 1)
    anim = FuncAnimation(fig, frame, frames=list(idx), interval=interval, blit=False)
    plt.close(fig)
    return anim

"""Explorer for notebook 08 (two-link tracking): controller, gains, Lambda, payload, saturation.

The arm (:class:`ctrlnb.arm.TwoLinkArm` with its defaults) tracks a joint sinusoid from an
initial error of (0.2, -0.2) rad for 5 s. The controller always uses the nominal model; the
``payload`` slider hangs an unmodelled point mass (in % of m2) at the tip of the simulated arm.
The figure shows the tracking error and the applied torque. ``explorer(arm=..., reference=...,
t=..., q0=..., limit=...)`` explores another arm, trajectory, horizon or torque limit.

Examples
--------
>>> from ctrlnb.explorers.arm import compute
>>> d = compute("Slotine-Li", 100.0, 20.0, 50.0, 5.0, 0.0, False)
>>> d["result"].diverged, bool(d["rms"] < 0.05)
(False, True)
"""

from __future__ import annotations

import functools
import warnings

import numpy as np

from ctrlnb.explorers import settings_by_name, start_values

from .._validate import as_vector
from ..arm import (
    JointSinusoid,
    TwoLinkArm,
    UnstableGainsWarning,
    computed_torque,
    passivity_based,
    simulate,
    slotine_li,
)
from ..arm.plotting import tracking_layout, update_tracking
from ..arm.simulation import _check_reference
from ..errors import ControlInputError
from ..plotting import legend_band
from ..widgets import Choice, Explorer, Slider, Toggle

__all__ = ["ARM", "REFERENCE", "T", "Q0", "DQ0", "LIMIT", "CONTROLLERS", "make_controller",
           "compute", "explorer"]

ARM = TwoLinkArm()
REFERENCE = JointSinusoid(amplitude=[0.8, 0.5], omega=[1.0, 2.0], offset=[0.0, 0.3])
T = np.linspace(0.0, 5.0, 251)
Q0 = REFERENCE(0.0)[0] + np.array([0.2, -0.2])
DQ0 = np.zeros(2)
LIMIT = (25.0, 8.0)                      # the torque limits of the "saturate" toggle [N m]
CONTROLLERS = ("computed torque PD", "computed torque PID", "Slotine-Li", "passivity-based")


def make_controller(name, model, Kp, Kd, Ki, Lambda, limit=None):
    """Build one of :data:`CONTROLLERS` from the slider values (``Kd`` is K_D or K_v).

    Examples
    --------
    >>> from ctrlnb.explorers.arm import ARM, make_controller
    >>> make_controller("passivity-based", ARM, 100, 20, 50, 5).name
    'passivity-based'
    """
    if name == "computed torque PD":
        return computed_torque(model, Kp=Kp, Kd=Kd, limit=limit)
    if name == "computed torque PID":
        return computed_torque(model, Kp=Kp, Kd=Kd, Ki=Ki, limit=limit)
    if name == "Slotine-Li":
        return slotine_li(model, Lambda=Lambda, Kd=Kd, limit=limit)
    if name == "passivity-based":
        return passivity_based(model, Lambda=Lambda, Kv=Kd, limit=limit)
    raise ControlInputError(f"unknown controller {name!r}; expected one of {CONTROLLERS}")


def compute(controller: str, Kp: float, Kd: float, Ki: float, Lambda: float, payload: float,
            saturate: bool, *, arm: TwoLinkArm = ARM, reference=REFERENCE, t=T, q0=Q0,
            dq0=DQ0, limit: tuple = LIMIT) -> dict:
    """Simulate the chosen controller (no plotting).

    Parameters
    ----------
    controller : str
        One of :data:`CONTROLLERS`.
    Kp, Kd, Ki : float
        Computed-torque gains (Kd is also Slotine-Li's K_D and the passivity K_v; Ki only PID).
    Lambda : float
        Slotine-Li / passivity-based Lambda.
    payload : float
        Unmodelled tip mass in % of m2.
    saturate : bool
        Limit the torques to ``limit``.
    arm, reference, t, q0, dq0, limit
        The nominal arm (the controller's model, and the simulated arm before the payload), the
        joint reference, the output times, the initial state and the two torque limits [N m]
        (defaults :data:`ARM`, :data:`REFERENCE`, :data:`T`, :data:`Q0`, :data:`DQ0`,
        :data:`LIMIT`; :func:`explorer` checks them).

    Returns
    -------
    dict
        ``"result"`` (ArmSimResult), ``"rms"``, ``"peak_error"``, ``"peak_torque"``,
        ``"saturate"``, ``"limit"``, ``"t_end"``, ``"text"``, and ``"warning"`` if the run
        diverged or the PID gains break Routh's condition.

    Examples
    --------
    >>> from ctrlnb.explorers.arm import compute
    >>> d = compute("computed torque PID", 1.0, 1.0, 50.0, 5.0, 0.0, False)
    >>> d["warning"]
    'Routh fails: Kd Kp = 1 <= Ki = 50, the PID error dynamics are unstable.'
    """
    true_arm = arm.with_payload(payload / 100.0 * arm.m2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnstableGainsWarning)
        ctl = make_controller(controller, arm, Kp, Kd, Ki, Lambda, limit if saturate else None)
    res = simulate(true_arm, ctl, reference, t, q0, dq0, rtol=1e-6, atol=1e-8)
    data = {"result": res, "rms": res.rms_error(), "peak_error": res.peak_error(),
            "peak_torque": res.peak_torque(), "saturate": bool(saturate),
            "limit": tuple(limit), "t_end": float(t[-1]),
            "text": (f"{ctl.name}, payload {payload:g} % of m2: RMS error "
                     f"{res.rms_error():.2e} rad, peak |e| {res.peak_error():.2e} rad, "
                     f"peak |tau| {res.peak_torque():.1f} N m")}
    notes = [f"Routh fails: Kd Kp = {Kd * Kp:g} <= Ki = {Ki:g}, the PID error dynamics are "
             + ("marginal (an undamped oscillation)." if np.isclose(Kd * Kp, Ki) else "unstable.")
             for w in caught if issubclass(w.category, UnstableGainsWarning)]
    if res.diverged:                            # first: the banner is cut to one line
        notes.insert(0, f"Diverged: the run stops at t = {res.t[-1]:.3g} s.")
    if notes:
        data["warning"] = " ".join(notes)
    return data


def _setup(fig) -> dict:
    art = tracking_layout(fig, angles=False)
    ax_tau = art["axes"][-1]
    # the torque legend has the top band of its axes to itself (_update keeps it free of
    # curves): a torque pinned at its limits runs along both edges, and "best" found no free
    # place (PID with the limits on, at Kd = 2 or a 100 % payload)
    ax_tau.get_legend().set_loc("upper right")
    # the torque limits of the "saturate" toggle, dotted in each joint's colour (after the
    # legend: no entry); shown only while that joint's torque reaches them
    art["limits"] = [(ax_tau.axhline(0.0, color=f"C{j}", linestyle=":", linewidth=1.0,
                                     zorder=1, visible=False), j, sign)
                     for j in range(2) for sign in (1.0, -1.0)]
    return art


def _update(artists: dict, data: dict) -> None:
    result, limit = data["result"], data["limit"]
    update_tracking(artists, result, data["text"], t_end=data["t_end"])
    ax_tau = artists["axes"][-1]
    ax_tau.set_ylim(*legend_band(*ax_tau.get_ylim()))
    for line, j, sign in artists["limits"]:      # the limits do not enter the axis' fit
        reached = data["saturate"] and bool(np.any(sign * result.tau[:, j]
                                                   >= limit[j] * (1.0 - 1e-9)))
        if reached:
            line.set_ydata([sign * limit[j]] * 2)
        if line.get_visible() != reached:
            line.set_visible(reached)


@settings_by_name
def explorer(*, arm: TwoLinkArm | None = None, reference=None, t=None, q0=None, dq0=None,
             limit=None, **overrides) -> Explorer:
    """Controller choice, gain, Lambda and payload sliders, a saturation toggle.

    Parameters
    ----------
    arm : TwoLinkArm, optional
        The nominal arm (default :data:`ARM`), e.g. ``TwoLinkArm.uniform_rods(m2=3, l2=0.8)``.
    reference : callable, optional
        The joint reference ``ref(t) -> (qd, dqd, ddqd)`` (default :data:`REFERENCE`), e.g.
        ``ctrlnb.arm.Quintic([0, 0], [1, -0.5], duration=2)``.
    t : array_like, optional
        Output times (default :data:`T`, 0 to 5 s); a few hundred keep the sliders live.
    q0, dq0 : array_like, optional
        Initial joint angles and rates (default: the reference at ``t[0]`` plus (0.2, -0.2)
        rad, at rest).
    limit : pair of float, optional
        The torque limits of the "saturate" toggle [N m] (default :data:`LIMIT`).
    **overrides
        Start values: ``controller`` (default ``"computed torque PD"``), ``Kp`` (100),
        ``Kd`` (20), ``Ki`` (50), ``Lambda`` (5), ``payload`` (0 %), ``saturate`` (False).

    Returns
    -------
    ctrlnb.widgets.Explorer

    Examples
    --------
    >>> from ctrlnb.explorers.arm import explorer
    >>> ex = explorer()
    >>> ex.last_error is None, ex.data["result"].diverged
    (True, False)
    >>> rms = ex.data["rms"]
    >>> ex.set(payload=50.0)
    >>> bool(ex.data["rms"] > rms)
    True
    >>> ex.set(controller="computed torque PID", Kp=10.0, Kd=2.0, Ki=500.0)
    >>> ex.banner.startswith("Warning: Diverged:"), "Routh fails" in ex.banner   # verdict first
    (True, True)

    Next term's arm and trajectory:

    >>> import numpy as np
    >>> from ctrlnb.arm import Quintic, TwoLinkArm
    >>> heavy = explorer(arm=TwoLinkArm.uniform_rods(m2=3.0, l2=0.8), t=np.linspace(0, 3, 151),
    ...                  reference=Quintic([0, 0], [1.0, -0.5], duration=2.0), limit=[60, 20])
    >>> heavy.last_error, float(heavy.data["result"].t[-1]), heavy.data["limit"]
    (None, 3.0, (60.0, 20.0))
    """
    setup = _scenario(arm, reference, t, q0, dq0, limit)
    defaults = {"controller": "computed torque PD", "Kp": 100.0, "Kd": 20.0, "Ki": 50.0,
                "Lambda": 5.0, "payload": 0.0, "saturate": False}
    v = start_values(defaults, overrides)
    controls = [
        Choice("controller", CONTROLLERS, v["controller"], description="controller"),
        Slider("Kp", 10.0, 400.0, float(v["Kp"]), step=10.0, description="$K_P$ (computed torque)"),
        Slider("Kd", 2.0, 60.0, float(v["Kd"]), step=1.0, description="$K_D$ / $K_v$"),
        Slider("Ki", 0.0, 500.0, float(v["Ki"]), step=10.0, description="$K_I$ (PID)"),
        Slider("Lambda", 0.5, 20.0, float(v["Lambda"]), step=0.5,
               description=r"$\Lambda$ (Slotine-Li, passivity)"),
        Slider("payload", 0.0, 100.0, float(v["payload"]), step=5.0,
               description="unmodelled payload (% of $m_2$)"),
        Toggle("saturate", bool(v["saturate"]),
               description=f"torque limits {setup['limit'][0]:g} / {setup['limit'][1]:g} N m"),
    ]
    return Explorer(functools.partial(compute, **setup), _setup, _update, controls,
                    figsize=(9, 5), title="Two-link arm: tracking error and torque",
                    handout_combinations=[                               # Try this ...
                        {"controller": "computed torque PD", "Kp": 400.0, "Kd": 40.0,
                         "payload": 50.0},                                   # 1
                        {"controller": "computed torque PID", "Kp": 10.0, "Kd": 2.0,
                         "Ki": [0.0, 10.0, 20.0, 30.0, 40.0]},               # 2
                        # 4, with either of 3's controllers (their pictures are the same)
                        {"controller": "Slotine-Li", "payload": 50.0, "Lambda": ...},
                        {"controller": "passivity-based", "payload": 50.0, "Lambda": ...},
                        {"controller": "computed torque PD", "saturate": True, "Kp": 400.0,
                         "Kd": 40.0}],                                       # 5
                    # alone on notebook 08's page with the animation (about 1.1 MB): the
                    # prompts' settings and 7 frames per slider fit 3 MB, not the default 2.5
                    handout_bytes=3_000_000)


def _scenario(arm, reference, t, q0, dq0, limit) -> dict:
    """The explorer's arm, reference, times, initial state and limits, checked once (as
    :func:`ctrlnb.arm.simulate` would check them at every move)."""
    if arm is None and reference is None and t is None and q0 is None and dq0 is None \
            and limit is None:
        return {"arm": ARM, "reference": REFERENCE, "t": T, "q0": Q0, "dq0": DQ0,
                "limit": LIMIT}
    arm = ARM if arm is None else arm
    if not isinstance(arm, TwoLinkArm):
        raise ControlInputError(f"explorer: arm must be a TwoLinkArm; got {type(arm).__name__}."
                                " Try arm=TwoLinkArm.uniform_rods(m2=3.0).")
    reference = REFERENCE if reference is None else reference
    t = T if t is None else as_vector(t, "t", per="output time")
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ControlInputError("explorer: t must be increasing times, at least two; try "
                                "t=np.linspace(0, 5, 251).")
    if q0 is None:
        _check_reference(reference, float(t[0]))    # simulate's own check, before the call
        q0 = np.asarray(reference(t[0])[0], dtype=float) + np.array([0.2, -0.2])
    q0 = as_vector(q0, "q0", size=2, per="joint")
    dq0 = DQ0 if dq0 is None else as_vector(dq0, "dq0", size=2, per="joint")
    if limit is None:
        limit = LIMIT
    else:
        try:
            limit = computed_torque(arm, 1.0, 1.0, limit=limit).limit
        except ControlInputError:
            raise ControlInputError(
                f"explorer: limit must be the saturate toggle's two torque limits, positive "
                f"[N m], e.g. limit=[25, 8]; got {limit!r}. (None keeps {LIMIT}; the toggle "
                "switches saturation on and off.)") from None
    # one short run names a bad reference or start here, not on the figure at every move
    # (three times: two would be warned about as a MATLAB time span)
    simulate(arm, computed_torque(arm, 100.0, 20.0), reference, t[:3], q0, dq0)
    return {"arm": arm, "reference": reference, "t": t, "q0": q0, "dq0": dq0,
            "limit": limit}

"""Joint-space reference trajectories q_d(t) with their first two derivatives.

Every reference is a callable ``ref(t) -> (qd, dqd, ddqd)``: for a scalar ``t`` each is a
(2,) array, for an array of times each is (len(t), 2). The simulator inlines a reference
into its generated code when the reference provides two private hooks: the classmethod
``_symbolic_form(t)`` (the six expressions qd1, qd2, dqd1, dqd2, ddqd1, ddqd2 in ``t`` and
the list of parameter symbols) and the property ``_values`` (this instance's numbers for
those symbols), and its ``__call__`` is the one ``_symbolic_form`` describes (a subclass that
overrides ``__call__`` but not ``_symbolic_form`` is called); any other callable is called.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .._calls import explains_bad_calls
from .._validate import as_vector, finite_scalar, positive_scalar, refuse_text
from ..errors import ControlInputError
from ..references import _times

__all__ = ["JointSinusoid", "Quintic", "Hold"]


def _pair(value, name):
    if np.ndim(value) == 0:
        refuse_text(value, name)                     # float() reads "0.5" and True
        try:
            arr = np.full(2, float(value))
        except (TypeError, ValueError):
            raise ControlInputError(f"{name} must be a number or one number per joint, e.g. "
                                    f"{name}=[0.5, 0.25]; got {value!r}.") from None
    else:
        arr = as_vector(value, name, size=2, per="joint")
    if not np.all(np.isfinite(arr)):
        raise ControlInputError(f"{name} must be finite numbers; got {value!r}.")
    return tuple(float(v) for v in arr)


def _stack(columns):
    """Turn per-joint values into (2,) for a scalar time or (len(t), 2) for an array of times."""
    return np.stack(np.broadcast_arrays(*columns), axis=-1)


class JointSinusoid:
    """q_d,i(t) = offset_i + amplitude_i sin(omega_i t + phase_i), one sinusoid per joint.

    Parameters
    ----------
    amplitude : float or (2,) array_like, default 0.5
        Amplitude per joint [rad] (a scalar applies to both joints).
    omega : float or (2,) array_like, default 1.0
        Angular frequency per joint [rad/s], >= 0.
    offset : float or (2,) array_like, default 0.0
        Mean angle per joint [rad]. Keyword-only, like ``phase``: ``ctrlnb.Sinusoid``'s third
        argument is a phase, so a third positional number here would be read as one or the
        other by guesswork.
    phase : float or (2,) array_like, default 0.0
        Phase per joint [rad].

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm.references import JointSinusoid
    >>> ref = JointSinusoid(amplitude=[1.0, 0.5], omega=2.0, offset=[0.0, 1.0])
    >>> qd, dqd, ddqd = ref(0.0)
    >>> print(qd, dqd, ddqd)
    [0. 1.] [2. 1.] [0. 0.]
    >>> ref(np.linspace(0, 1, 5))[0].shape
    (5, 2)
    """

    @explains_bad_calls
    def __init__(self, amplitude=0.5, omega=1.0, *, offset=0.0, phase=0.0):
        self.amplitude = _pair(amplitude, "amplitude")
        self.omega = tuple(positive_scalar(w, "omega", allow_zero=True)
                           for w in _pair(omega, "omega"))
        self.offset = _pair(offset, "offset")
        self.phase = _pair(phase, "phase")

    def __repr__(self):
        return (f"JointSinusoid(amplitude={list(self.amplitude)}, omega={list(self.omega)}, "
                f"offset={list(self.offset)}, phase={list(self.phase)})")

    def __call__(self, t):
        """``(q_d, q_d', q_d'')`` at ``t``: each of shape (2,) for one time, (k, 2) for k."""
        t = _times(t)                 # None, text and complex times refused, not NaN or 1.0
        q, dq, ddq = [], [], []
        for a, w, c, p in zip(self.amplitude, self.omega, self.offset, self.phase, strict=True):
            s, co = np.sin(w * t + p), np.cos(w * t + p)
            q.append(c + a * s)
            dq.append(a * w * co)
            ddq.append(-a * w * w * s)
        return _stack(q), _stack(dq), _stack(ddq)

    @classmethod
    def _symbolic_form(cls, t):
        a, w, c, p = (sp.symbols(f"ref_{n}1 ref_{n}2", real=True) for n in "awcp")
        angle = [w[i] * t + p[i] for i in range(2)]
        exprs = ([c[i] + a[i] * sp.sin(angle[i]) for i in range(2)]
                 + [a[i] * w[i] * sp.cos(angle[i]) for i in range(2)]
                 + [-a[i] * w[i] ** 2 * sp.sin(angle[i]) for i in range(2)])
        return exprs, [*a, *w, *c, *p]

    @property
    def _values(self):
        return (*self.amplitude, *self.omega, *self.offset, *self.phase)


class Quintic:
    """A point-to-point move from ``q_start`` to ``q_end``, zero boundary velocity and acceleration.

    q_d(t) = q_start + (q_end - q_start) s(tau), tau = (t - t_start) / duration clipped to [0, 1],
    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (the minimum-jerk quintic). Before ``t_start`` the
    reference holds ``q_start``; after the move it holds ``q_end``.

    Parameters
    ----------
    q_start, q_end : (2,) array_like
        Start and end joint angles [rad].
    duration : float, default 2.0
        Length of the move [s], positive.
    t_start : float, default 0.0
        Time the move starts [s].

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm.references import Quintic
    >>> ref = Quintic([0.0, 0.0], [1.0, -1.0], duration=2.0)
    >>> qd, dqd, ddqd = ref(1.0)
    >>> print(qd, dqd, np.abs(ddqd))
    [ 0.5 -0.5] [ 0.9375 -0.9375] [0. 0.]
    >>> print(np.abs(ref(2.0)[1]), np.abs(ref(2.0)[2]))
    [0. 0.] [0. 0.]
    """

    @explains_bad_calls
    def __init__(self, q_start, q_end, duration=2.0, t_start=0.0):
        self.q_start = _pair(q_start, "q_start")
        self.q_end = _pair(q_end, "q_end")
        self.duration = positive_scalar(duration, "duration")
        if self.duration < 1e-6:                    # its 1 / duration^2 would overflow to NaN
            raise ControlInputError(
                f"duration must be at least 1e-6 s (a move that short needs accelerations "
                f"beyond any arm); got {self.duration:g}. For a jump, use Hold(q_end).")
        self.t_start = finite_scalar(t_start, "t_start")

    def __repr__(self):
        return (f"Quintic(q_start={list(self.q_start)}, q_end={list(self.q_end)}, "
                f"duration={self.duration}, t_start={self.t_start})")

    def _profile(self, t):
        T = self.duration
        tau = np.clip((_times(t) - self.t_start) / T, 0.0, 1.0)
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / T
        dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / T**2
        return s, ds, dds

    def __call__(self, t):
        """``(q_d, q_d', q_d'')`` at ``t``: each of shape (2,) for one time, (k, 2) for k."""
        s, ds, dds = self._profile(t)
        q, dq, ddq = [], [], []
        for a, b in zip(self.q_start, self.q_end, strict=True):
            q.append(a + (b - a) * s)
            dq.append((b - a) * ds)
            ddq.append((b - a) * dds)
        return _stack(q), _stack(dq), _stack(ddq)

    @classmethod
    def _symbolic_form(cls, t):
        a, b = sp.symbols("ref_a1 ref_a2", real=True), sp.symbols("ref_b1 ref_b2", real=True)
        T, t0 = sp.symbols("ref_T", positive=True), sp.Symbol("ref_t0", real=True)
        tau = sp.Min(sp.Max((t - t0) / T, 0), 1)
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / T
        dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / T**2
        exprs = ([a[i] + (b[i] - a[i]) * s for i in range(2)]
                 + [(b[i] - a[i]) * ds for i in range(2)]
                 + [(b[i] - a[i]) * dds for i in range(2)])
        return exprs, [*a, *b, T, t0]

    @property
    def _values(self):
        return (*self.q_start, *self.q_end, self.duration, self.t_start)


class Hold(JointSinusoid):
    """A constant set point q_d(t) = q (regulation), zero velocity and acceleration.

    Parameters
    ----------
    q : array_like, shape (2,)
        The joint angles to hold (rad).

    Examples
    --------
    >>> from ctrlnb.arm.references import Hold
    >>> print(Hold([0.5, -0.5])(3.0)[0])
    [ 0.5 -0.5]
    """

    @explains_bad_calls
    def __init__(self, q):
        super().__init__(amplitude=0.0, omega=0.0, offset=as_vector(q, "q", size=2, per="joint"))

    def __repr__(self):
        return f"Hold({list(self.offset)})"

"""Trajectory-tracking controllers for M(q) q'' + C(q, q') q' + N(q) = tau (RBE502; Spong ch. 8).

Each control law is written once, in one readable line, as a function of M, C, N and the
signals (the ``*_law`` functions below). The same function is applied to sympy matrices to
generate fast scalar code for the simulator (``lambdify(..., cse=True)``) and to print the law
in the notebook, so what is simulated is exactly what is written.

Sign conventions follow the lecture: the computed-torque law is written with q_d - q, the
Lyapunov and passivity laws with e = q - q_d.

Examples
--------
A law is plain matrix algebra, so it takes numpy arrays (here a unit-inertia arm held
0.1 rad off a still reference, with no Coriolis or gravity terms: tau = K_P (q_d - q))

>>> import numpy as np
>>> from ctrlnb.arm.controllers import computed_torque_law, slotine_li_law
>>> I, z = np.eye(2), np.zeros(2)
>>> print(computed_torque_law(I, 0 * I, z, np.array([0.1, 0.0]), z, z, z, z, z,
...                           Kp=100 * I, Kd=20 * I, Ki=0 * I))
[-10.   0.]

and sympy matrices alike, which is how the simulator's code is generated:

>>> import sympy as sp
>>> m, k, lam, q, dq = sp.symbols("m k lambda q qdot")
>>> M, Z = sp.Matrix([[m]]), sp.zeros(1, 1)
>>> slotine_li_law(M, Z, Z, sp.Matrix([q]), sp.Matrix([dq]), Z, Z, Z,
...                sp.Matrix([[lam]]), sp.Matrix([[k]]))
Matrix([[-k*(lambda*q + qdot) - lambda*m*qdot]])

The three laws' inputs are arrays or matrices, not lists: they are formulas, not entry points.
A :class:`Controller` (built by :func:`computed_torque`, :func:`slotine_li` or
:func:`passivity_based`) checks its inputs and applies its law.
"""

from __future__ import annotations

import inspect
from collections import namedtuple
from dataclasses import dataclass, field
from functools import cache, lru_cache, wraps
from types import MappingProxyType

import numpy as np
import sympy as sp

from .._calls import explains_bad_calls
from .._spectrum import _eig_rounding, _not_stable, _show
from .._validate import as_matrix, as_vector, ndim, real_array, refuse_text
from ..discrete import is_stable
from ..errors import ControlInputError, warn
from ..symbolic import as_symbol
from .model import PARAMETER_NAMES, TwoLinkArm, derive, joint_stacks

__all__ = [
    "Controller",
    "computed_torque",
    "slotine_li",
    "passivity_based",
    "computed_torque_law",
    "slotine_li_law",
    "passivity_based_law",
    "pid_error_dynamics",
    "routh_column",
    "UnstableGainsWarning",
]


class UnstableGainsWarning(UserWarning):
    """The chosen gains make the (ideal) closed-loop error dynamics unstable.

    Issued, not raised, so a student can simulate the unstable case and watch it diverge.
    """


# -- the laws (one readable line each) --------------------------------------------------------

_LAW_SHAPES = ("M and C are 2x2 matrices, N, q, q', q_d, q_d', q_d'' (and z) are 2-vectors, and "
               "each gain is a number, two numbers (the diagonal) or a 2x2 matrix")


def _symbolic(value) -> bool:
    """Whether ``value`` holds sympy symbols: a sympy object, or a NumPy array of them."""
    return isinstance(value, sp.Basic | sp.MatrixBase) or (
        isinstance(value, np.ndarray) and value.dtype == object)


def _symbolic_gain(k):
    """A gain among symbols: one number or symbol as ``k * sp.eye(2)``, two as their diagonal,
    a matrix as given."""
    if isinstance(k, sp.MatrixBase) or np.ndim(k) == 2:
        return k
    if np.ndim(k) == 0:
        return k * sp.eye(2)
    return sp.diag(*k) if len(k) == 2 else k


def law_inputs(*gains):
    """Let a law's formula take numbers as a student types them: lists become arrays, and a gain
    given as one number ``k`` or two ``[k1, k2]`` becomes ``k I`` or ``diag(k1, k2)``.

    Called with sympy objects (or arrays of them), the law runs on them as given (the
    derivations), a gain of one number or two becoming ``k * sp.eye(2)`` or ``sp.diag(k1, k2)``.
    Numbers that do not fit together raise :class:`~ctrlnb.errors.ControlInputError` naming the
    shapes, not numpy's matmul error.
    """
    def wrap(law):
        signature = inspect.signature(law)
        names = list(signature.parameters)

        @wraps(law)
        def checked(*args, **kwargs):
            values = signature.bind(*args, **kwargs).arguments    # a wrong count: TypeError
            if any(_symbolic(v) for v in values.values()):
                return law(**{name: _symbolic_gain(v) if name in gains else v
                              for name, v in values.items()})
            arrays = {}
            for name, value in values.items():
                arr = real_array(value, name)
                if name in gains and arr.ndim < 2:
                    if arr.size not in (1, 2):
                        raise ControlInputError(
                            f"{law.__name__}: {name} as a list gives the two joints' gains (the "
                            f"diagonal); got {arr.size} numbers. {_LAW_SHAPES}.")
                    arr = np.diag(np.broadcast_to(arr, (2,)).astype(float))
                arrays[name] = arr
            # numpy would broadcast a (2, 1) column among (2,) vectors into a 2 x 2 "torque"
            matrices = ("M", "C")
            vectors = {a.shape for n, a in arrays.items() if n not in gains + matrices}
            fits = (all(arrays[n].shape == (2, 2) for n in matrices if n in arrays)
                    and vectors in ({(2,)}, {(2, 1)}))
            if fits:
                try:
                    return law(**arrays)
                except ValueError:
                    pass
            shapes = ", ".join(f"{n} {arrays[n].shape}" for n in names if n in arrays)
            raise ControlInputError(
                f"{law.__name__}: the shapes do not fit ({shapes}). {_LAW_SHAPES}.") from None
        return checked
    return wrap


@explains_bad_calls
@law_inputs("Kp", "Kd", "Ki")
def computed_torque_law(M, C, N, q, dq, qd, dqd, ddqd, z, Kp, Kd, Ki):
    """Computed torque with optional integral action (``z`` = integral of q_d - q).

    tau = M(q) a_q + C(q, q') q' + N(q),
    a_q = q_d'' + K_D (q_d' - q') + K_P (q_d - q) + K_I z.

    The bare formula, on numbers (lists too) or sympy symbols alike; the gains are not
    checked here: computed_torque(arm, Kp, Kd, Ki) builds the checked controller.

    Parameters
    ----------
    M, C, N : array_like, shapes (2, 2), (2, 2) and (2,)
        The model at the current state: ``M(q)``, ``C(q, q')`` and ``N(q)``.
    q, dq : array_like, shape (2,)
        The joint angles and velocities.
    qd, dqd, ddqd : array_like, shape (2,)
        The desired angles, velocities and accelerations.
    z : array_like, shape (2,)
        The integral of ``q_d - q`` (zeros without integral action).
    Kp, Kd, Ki : array_like
        The gains: each 2x2, or one number (``k I``) or two (the diagonal).

    Returns
    -------
    tau : numpy.ndarray or sympy.Matrix, shape (2,) or (2, 1)
        The joint torques (a sympy Matrix when the inputs are symbols).

    Examples
    --------
    On the trajectory (q = q_d, q' = q_d', z = 0) it is the inverse dynamics:

    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, computed_torque_law
    >>> arm, q, dq, a = TwoLinkArm(), np.array([0.3, -0.5]), np.array([0.2, 0.1]), [1, -1]
    >>> M, C, N, K = arm.M(q), arm.C(q, dq), arm.N(q), 4 * np.eye(2)
    >>> bool(np.allclose(computed_torque_law(M, C, N, q, dq, q, dq, a, 0 * q, K, K, K),
    ...                  M @ a + C @ dq + N))
    True
    """
    a_q = ddqd + Kd @ (dqd - dq) + Kp @ (qd - q) + Ki @ z
    return M @ a_q + C @ dq + N


@explains_bad_calls
@law_inputs("Lam", "Kd")
def slotine_li_law(M, C, N, q, dq, qd, dqd, ddqd, Lam, Kd):
    """Slotine-Li (Lyapunov-based): u = M xi'' + C(q, q') xi' + N - K_D sigma.

    With e = q - q_d: xi' = q_d' - Lambda e, sigma = q' - xi' = e' + Lambda e.

    The bare formula, on numbers (lists too) or sympy symbols alike; the gains are not
    checked here: slotine_li(arm, Lambda, Kd) builds the checked controller.

    Parameters
    ----------
    M, C, N, q, dq, qd, dqd, ddqd :
        As in :func:`computed_torque_law`: the model at the current state, the joints' state
        and the desired trajectory.
    Lam, Kd : array_like
        Lambda and K_D: each 2x2, or one number (``k I``) or two (the diagonal).

    Returns
    -------
    tau : numpy.ndarray or sympy.Matrix, shape (2,) or (2, 1)
        The joint torques (a sympy Matrix when the inputs are symbols).

    Examples
    --------
    On the trajectory (e = 0, so sigma = 0) it is the inverse dynamics:

    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, slotine_li_law
    >>> arm, q, dq, a = TwoLinkArm(), np.array([0.3, -0.5]), np.array([0.2, 0.1]), [1, -1]
    >>> M, C, N, K = arm.M(q), arm.C(q, dq), arm.N(q), 4 * np.eye(2)
    >>> bool(np.allclose(slotine_li_law(M, C, N, q, dq, q, dq, a, K, K), M @ a + C @ dq + N))
    True
    """
    e, de = q - qd, dq - dqd
    dxi, ddxi, sigma = dqd - Lam @ e, ddqd - Lam @ de, de + Lam @ e
    return M @ ddxi + C @ dxi + N - Kd @ sigma


@explains_bad_calls
@law_inputs("Lam", "Kv")
def passivity_based_law(M, C, N, q, dq, qd, dqd, ddqd, Lam, Kv):
    """Passivity-based: tau = M a + C(q, q') v + N - K_v r.

    With e = q - q_d: v = q_d' - Lambda e, a = v', r = e' + Lambda e.

    The bare formula, on numbers (lists too) or sympy symbols alike; the gains are not
    checked here: passivity_based(arm, Lambda, Kv) builds the checked controller.

    Parameters
    ----------
    M, C, N, q, dq, qd, dqd, ddqd, Lam :
        As in :func:`slotine_li_law`.
    Kv : array_like
        The velocity-error gain K_v, as the gains there.

    Returns
    -------
    tau : numpy.ndarray or sympy.Matrix
        The joint torques, as :func:`slotine_li_law` returns them.

    Examples
    --------
    On the trajectory (e = 0, so r = 0) it is the inverse dynamics:

    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, passivity_based_law
    >>> arm, q, dq, a = TwoLinkArm(), np.array([0.3, -0.5]), np.array([0.2, 0.1]), [1, -1]
    >>> M, C, N, K = arm.M(q), arm.C(q, dq), arm.N(q), 4 * np.eye(2)
    >>> bool(np.allclose(passivity_based_law(M, C, N, q, dq, q, dq, a, K, K), M @ a + C @ dq + N))
    True
    """
    e, de = q - qd, dq - dqd
    v, a, r = dqd - Lam @ e, ddqd - Lam @ de, de + Lam @ e
    return M @ a + C @ v + N - Kv @ r


_LAWS = {"computed_torque": (computed_torque_law, ("Kp", "Kd", "Ki")),
         "slotine_li": (slotine_li_law, ("Lambda", "Kd")),
         "passivity_based": (passivity_based_law, ("Lambda", "Kv"))}


def _gain_symbols(name):
    return sp.Matrix(2, 2, sp.symbols(f"{name}_11 {name}_12 {name}_21 {name}_22", real=True))


@cache
def _symbolic_law(kind, zeros=frozenset()):
    """The law of ``kind`` on sympy symbols: (tau, argument symbols in code order).

    ``zeros`` names gain entries that are exactly 0 (the off-diagonal entries of diagonal
    gains, :attr:`Controller._zero_gains`): tau has 0 in their place, so code generated from it
    computes none of their products; they stay among the arguments.
    """
    if zeros:
        tau, args = _symbolic_law(kind)
        return tau.xreplace({a: sp.S.Zero for a in args[12:] if a.name in zeros}), args
    law, gain_names = _LAWS[kind]
    sym = derive()
    q, dq = sp.Matrix(sym.q), sp.Matrix(sym.dq)
    z = sp.Matrix(sp.symbols("z1 z2", real=True))
    qd = sp.Matrix(sp.symbols("qd1 qd2", real=True))
    dqd = sp.Matrix(sp.symbols("dqd1 dqd2", real=True))
    ddqd = sp.Matrix(sp.symbols("ddqd1 ddqd2", real=True))
    gains = [_gain_symbols(g) for g in gain_names]
    extra = (z,) if kind == "computed_torque" else ()
    tau = law(sym.M, sym.C, sym.N, q, dq, qd, dqd, ddqd, *extra, *gains)
    args = (list(q) + list(dq) + list(z) + list(qd) + list(dqd) + list(ddqd)
            + [s for g in gains for s in g] + [sym.params[p] for p in PARAMETER_NAMES])
    return sp.ImmutableMatrix(tau), args


@cache
def _compiled(kind, module, zeros=frozenset()):
    """The law of ``kind`` as a ``module`` ("numpy") function of all its argument symbols,
    with the gain entries named in ``zeros`` left out (see :func:`_symbolic_law`)."""
    tau, args = _symbolic_law(kind, zeros)
    return sp.lambdify(args, list(tau), modules=module, cse=True)


def _gain(value, name, *, allow_zero=False):
    """A scalar, a (2,) diagonal or a 2 x 2 gain as a symmetric positive-definite 2 x 2 array."""
    if value is None:
        raise ControlInputError(f"{name} is missing (None); give a positive gain, e.g. {name}=10, "
                                f"[10, 5] (one per joint) or [[10, 0], [0, 5]].")
    dims = ndim(value, name)                    # a ragged list is named, not numpy's error
    if dims == 0:
        K = as_matrix(value, name)[0, 0] * np.eye(2)
    elif dims == 1:
        diagonal = as_vector(value, name)
        if diagonal.size != 2:
            raise ControlInputError(
                f"{name} as a list gives the two joints' gains (the diagonal); got {diagonal.size} "
                f"numbers. Give one number, two (e.g. {name}=[10, 5]) or a 2x2 matrix "
                f"[[10, 0], [0, 5]].")
        K = np.diag(diagonal)
    else:
        K = as_matrix(value, name, rows=2, cols=2, rows_of="one per joint",
                      example="[[10, 0], [0, 5]]")
    if not np.allclose(K, K.T, rtol=1e-10, atol=1e-12):
        raise ControlInputError(
            f"{name} must be symmetric (a positive scalar, two positive diagonal entries, or a "
            f"symmetric 2x2 matrix); got {K.tolist()}. Try {name}=[[a, b], [b, c]].")
    eig = np.linalg.eigvalsh(K)
    # a singular semi-definite gain ([[2, 0.2], [0.2, 0.02]]) has an eigenvalue of about
    # -1e-18 in floating point: rounding, not a negative gain
    rounding = 1e-12 * float(np.abs(eig).max())
    if np.any(eig < -rounding) or (not allow_zero and np.any(eig <= 0)):
        need = "positive semi-definite" if allow_zero else "positive definite"
        raise ControlInputError(
            f"{name} must be {need}; its eigenvalues are {np.round(eig, 6).tolist()}. "
            f"Use positive gains, e.g. {name}=10 or {name}=[10, 5].")
    return K


def _limit(limit):
    if limit is None:
        return None
    refuse_text(limit, "limit (the torque saturation)")
    try:
        arr = np.full(2, float(limit)) if np.ndim(limit) == 0 else \
            as_vector(limit, "limit", size=2, per="joint")
    except (TypeError, ValueError):
        arr = np.full(2, np.nan)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ControlInputError(
            f"limit (the torque saturation) must be positive [N m], one number or one per joint; "
            f"got {limit!r}. Use limit=None for no saturation.")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True, eq=False)
class Controller:
    """A tracking controller: its law, the model it uses, its gains and an optional torque limit.

    Build one with :func:`computed_torque`, :func:`slotine_li` or :func:`passivity_based`.

    Attributes
    ----------
    kind : str
        ``"computed_torque"``, ``"slotine_li"`` or ``"passivity_based"``.
    model : TwoLinkArm
        The model the controller computes M, C, N from (may differ from the simulated arm).
    gains : mapping
        Gain name -> symmetric positive-definite 2 x 2 array. Both the mapping and the arrays
        are read-only: build a new controller to change a gain.
    limit : tuple of float or None
        Per-joint torque saturation |tau_i| <= limit_i [N m], or None.
    n_states : int
        Controller states appended to the arm state (2 for the PID integral, else 0).

    Examples
    --------
    >>> from ctrlnb.arm import TwoLinkArm, computed_torque, slotine_li
    >>> arm = TwoLinkArm()
    >>> pid = computed_torque(arm, Kp=100, Kd=20, Ki=200, limit=[25, 8])
    >>> pid.name, pid.n_states, pid.limit, pid.has_lyapunov
    ('computed torque PID', 2, (25.0, 8.0), False)
    >>> slotine_li(arm, Lambda=5, Kd=20).gains["Lambda"].tolist()
    [[5.0, 0.0], [0.0, 5.0]]
    >>> pid                          # doctest: +NORMALIZE_WHITESPACE
    <computed torque PID: Kp = diag(100, 100), Kd = diag(20, 20), Ki = diag(200, 200),
     limit (25, 8); model TwoLinkArm(m1=1, m2=1, l1=1, l2=1, lc1=0.5, lc2=0.5, I1=0.08333,
     I2=0.08333, g=9.81)>
    """

    kind: str
    model: TwoLinkArm
    gains: MappingProxyType
    limit: tuple | None = None
    n_states: int = 0
    _args: tuple = field(default=(), repr=False)

    def __post_init__(self):
        if self.kind not in _LAWS:
            raise ControlInputError(
                f"Controller: kind must be one of {sorted(_LAWS)}; got {self.kind!r}. Build "
                "a controller with computed_torque(arm, Kp, Kd), slotine_li(arm, Lambda, Kd) or "
                "passivity_based(arm, Lambda, Kv), which check the gains too.")
        wanted = [g for g in _LAWS[self.kind][1] if g != "Ki" or self.n_states]
        if not isinstance(self.model, TwoLinkArm) or any(g not in self.gains for g in wanted):
            raise ControlInputError(
                f"Controller({self.kind!r}, ...) needs a TwoLinkArm model and the gains "
                f"{wanted}; build it with {self.kind}(arm, ...), which checks them.")

    def __repr__(self) -> str:
        def show(K):
            if np.array_equal(K, np.diag(np.diag(K))):
                return f"diag({', '.join(f'{v:.4g}' for v in np.diag(K))})"
            return str(np.round(K, 4).tolist())
        gains = ", ".join(f"{name} = {show(K)}" for name, K in self.gains.items())
        limit = "" if self.limit is None else \
            f", limit ({', '.join(f'{v:.4g}' for v in self.limit)})"
        model = self.model
        params = ", ".join(f"{p}={v:.4g}" for p, v in zip(PARAMETER_NAMES, model.params,
                                                          strict=True))
        return f"<{self.name}: {gains}{limit}; model {type(model).__name__}({params})>"

    @property
    def name(self) -> str:
        """A short label, e.g. ``"computed torque PID"``."""
        if self.kind == "computed_torque":
            return "computed torque PID" if self.n_states else "computed torque PD"
        return {"slotine_li": "Slotine-Li", "passivity_based": "passivity-based"}[self.kind]

    @property
    def has_lyapunov(self) -> bool:
        """Whether the simulation returns V(t) and V'(t) for this controller."""
        return self.kind != "computed_torque"

    def torque(self, q, dq, qd, dqd, ddqd, z=None) -> np.ndarray:
        """The commanded torque (before saturation) for states and references, vectorised.

        Each argument is a (2,) vector or a (k, 2) stack; ``z`` is the PID integral state.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm import TwoLinkArm, computed_torque
        >>> arm = TwoLinkArm()
        >>> ctl = computed_torque(arm, Kp=100, Kd=20)
        >>> q = np.array([0.1, 0.2])
        >>> np.allclose(ctl.torque(q, [0, 0], q, [0, 0], [0, 0]), arm.N(q))
        True
        """
        extra = {} if z is None else {"z": z}          # z is checked against the same samples
        (q, dq, qd, dqd, ddqd, *z), _ = joint_stacks(q=q, dq=dq, qd=qd, dqd=dqd, ddqd=ddqd,
                                                     **extra)
        return self._torque(q, dq, qd, dqd, ddqd, z[0] if z else None)

    def _torque(self, q, dq, qd, dqd, ddqd, z):
        """:meth:`torque` on arrays it has already checked (float, (2,) or (k, 2) each)."""
        z = np.zeros_like(q) if z is None else z
        cols = np.broadcast_arrays(q, dq, z, qd, dqd, ddqd)
        flat = [c[..., i] for c in cols for i in (0, 1)]
        out = _compiled(self.kind, "numpy", self._zero_gains)(*flat, *self._args)
        return np.stack(np.broadcast_arrays(*out), -1).astype(float)

    @property
    def _zero_gains(self) -> frozenset:
        """The off-diagonal gain entries that are exactly 0: ``Kp_12``, ``Kp_21`` of a diagonal Kp.

        Only off-diagonal ones: a gain slider moved to 0 (``Ki``) keeps its cached generated
        code, instead of generating another variant of it.
        """
        names = [a.name for a in _symbolic_law(self.kind)[1][12:]]
        n_gains = len(self._args) - len(self.model.params)
        return frozenset(n for n, v in zip(names[:n_gains], self._args[:n_gains], strict=True)
                         if v == 0.0 and n[-2] != n[-1])

    def saturate(self, tau) -> np.ndarray:
        """Clip torques to the limit (no-op without one).

        Examples
        --------
        >>> from ctrlnb.arm import TwoLinkArm, computed_torque
        >>> computed_torque(TwoLinkArm(), 100, 20, limit=[10, 5]).saturate([12.0, -7.0]).tolist()
        [10.0, -5.0]
        """
        (tau,), _ = joint_stacks(tau=tau)
        return tau if self.limit is None else np.clip(tau, -np.array(self.limit),
                                                      np.array(self.limit))

    def lyapunov(self, arm: TwoLinkArm, q, dq, qd, dqd, ddqd, ddq):
        """V and V' along a trajectory of ``arm`` (stacks of shape (k, 2)); None, None if undefined.

        Slotine-Li: V = 1/2 sigma^T M sigma + e^T Lambda^T K_D e (the lecture's P = Lambda^T K_D);
        passivity-based: the storage function V = 1/2 r^T M r of the lecture's theorem (Phi = 0).
        M is the simulated arm's inertia; V' = sigma^T M sigma' + 1/2 sigma^T M' sigma (+ e^T
        (P + P^T) e') uses the arm's actual acceleration ``ddq``, so under model mismatch V may
        increase.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm import TwoLinkArm, slotine_li
        >>> arm = TwoLinkArm()
        >>> ctl = slotine_li(arm, Lambda=2, Kd=10)
        >>> q, dq, z = np.array([[0.1, 0.0]]), np.array([[0.0, 0.0]]), np.zeros((1, 2))
        >>> V, Vdot = ctl.lyapunov(arm, q, dq, z, z, z, z)   # e = (0.1, 0), e' = 0, q'' = 0
        >>> round(float(V[0]), 4)                           # 1/2 (0.2)^2 M11 + 0.1^2 * 20
        0.2533
        """
        if not self.has_lyapunov:
            return None, None
        if not isinstance(arm, TwoLinkArm):
            raise ControlInputError(f"lyapunov needs the simulated TwoLinkArm first; got "
                                    f"{type(arm).__name__}.")
        stacks = [np.atleast_2d(v) for v in joint_stacks(
            q=q, dq=dq, qd=qd, dqd=dqd, ddqd=ddqd, ddq=ddq)[0]]
        rows = max(v.shape[0] for v in stacks)      # a single joint vector holds at every sample
        q, dq, qd, dqd, ddqd, ddq = (np.broadcast_to(v, (rows, 2)) for v in stacks)
        Lam = self.gains["Lambda"]
        e, de, dde = q - qd, dq - dqd, ddq - ddqd
        s = de + e @ Lam.T
        ds = dde + de @ Lam.T
        M, Mdot = arm.M(q), arm.Mdot(q, dq)
        V = 0.5 * np.einsum("ki,kij,kj->k", s, M, s)
        Vdot = np.einsum("ki,kij,kj->k", s, M, ds) + 0.5 * np.einsum("ki,kij,kj->k", s, Mdot, s)
        if self.kind == "slotine_li":
            P = Lam.T @ self.gains["Kd"]
            V = V + np.einsum("ki,ij,kj->k", e, P, e)
            Vdot = Vdot + np.einsum("ki,ij,kj->k", e, P + P.T, de)
        return V, Vdot


def _build(kind, model, gains, limit, n_states=0):
    if not isinstance(model, TwoLinkArm):
        raise ControlInputError(
            f"model must be a TwoLinkArm (the model the controller believes in); got "
            f"{type(model).__name__}. Try model=TwoLinkArm() or arm.with_payload(0.2).")
    flat = tuple(float(v) for K in gains.values() for v in K.ravel())
    for K in gains.values():        # the simulation uses ``flat``: a changed gain would be ignored
        K.setflags(write=False)
    return Controller(kind=kind, model=model, gains=MappingProxyType(gains), limit=_limit(limit),
                      n_states=n_states, _args=flat + model.params)


def _pid_error_matrix(Kp, Kd, Ki):
    """State matrix of the exact-model PID error dynamics, state (z_r, e~, e~'), e~ = q_d - q.

    e~'' = -K_D e~' - K_P e~ - K_I z with z' = e~. Only the part of z in the range of K_I acts on
    the error (z_r = U_r^T z, U_r spanning range(K_I)); the rest of z is an integral nobody uses,
    whose eigenvalues at 0 say nothing about stability, so it is left out. For diagonal gains this
    is s^3 + K_D s^2 + K_P s + K_I per joint with K_I > 0 and s^2 + K_D s + K_P per joint with
    K_I = 0.
    """
    w, U = np.linalg.eigh(Ki)
    Ur = U[:, w > 1e-12 * max(1.0, float(np.max(np.abs(w))))]
    r = Ur.shape[1]
    return np.block([[np.zeros((r, r)), Ur.T, np.zeros((r, 2))],
                     [np.zeros((2, r + 2)), np.eye(2)],
                     [-Ki @ Ur, -Kp, -Kd]])


@explains_bad_calls
def computed_torque(model, Kp, Kd, Ki=None, limit=None) -> Controller:
    """Inverse-dynamics (computed-torque) control, PD or PID.

    tau = M(q) a_q + C(q, q') q' + N(q) with
    a_q = q_d'' + K_D (q_d' - q') + K_P (q_d - q) [+ K_I int_0^t (q_d - q) dt].

    Parameters
    ----------
    model : TwoLinkArm
        The model used to compute M, C, N (use a different arm to study model mismatch).
    Kp, Kd : float, (2,) or (2, 2) array_like
        Proportional and derivative gains, symmetric positive definite.
    Ki : float, (2,) or (2, 2) array_like, optional
        Integral gain (symmetric positive semi-definite). None or 0 gives the PD law.
    limit : float or (2,) array_like, optional
        Torque saturation [N m].

    Returns
    -------
    Controller

    Raises
    ------
    ControlInputError
        For a gain that is not symmetric positive (semi-)definite or not one number, two
        or a 2x2 matrix, a model that is not a :class:`~ctrlnb.arm.TwoLinkArm`, or a
        ``limit`` that is not positive.

    Warns
    -----
    UnstableGainsWarning
        When the PID error dynamics e''' + K_D e'' + K_P e' + K_I e = 0 are not Hurwitz (for
        scalar or diagonal gains, the Routh condition K_D K_P > K_I fails; for coupled gains the
        message lists the roots not in Re s < 0). A warning, not an error, so the unstable case
        can be simulated and seen to diverge.

    Notes
    -----
    With an exact model the loop reduces to q'' = a_q: per joint, e'' + K_D e' + K_P e = 0 (PD)
    or, with the integral, s^3 + K_D s^2 + K_P s + K_I (see :func:`pid_error_dynamics`).

    Examples
    --------
    >>> from ctrlnb.arm import TwoLinkArm
    >>> from ctrlnb.arm.controllers import computed_torque
    >>> ctl = computed_torque(TwoLinkArm(), Kp=100, Kd=20, Ki=50)
    >>> ctl.name, ctl.n_states
    ('computed torque PID', 2)
    >>> computed_torque(TwoLinkArm(), Kp=-1, Kd=20)
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: Kp must be positive definite; its eigenvalues are \
[-1.0, -1.0]. Use positive gains, e.g. Kp=10 or Kp=[10, 5].
    """
    Kp, Kd = _gain(Kp, "Kp"), _gain(Kd, "Kd")
    Ki = np.zeros((2, 2)) if Ki is None else _gain(Ki, "Ki", allow_zero=True)
    n_states = 2 if np.any(Ki != 0) else 0
    A = _pid_error_matrix(Kp, Kd, Ki) if n_states else None
    if n_states and not is_stable(A):
        if all(np.array_equal(K, np.diag(np.diag(K))) for K in (Kp, Kd, Ki)):
            test = ("they diverge, or oscillate without decaying when Kd Kp = Ki (Routh: need "
                    "Kd Kp > Ki, all positive, per joint; got "
                    f"Kd Kp = {np.round(np.diag(Kd) * np.diag(Kp), 4).tolist()}, "
                    f"Ki = {np.round(np.diag(Ki), 4).tolist()})")
        else:                       # coupled joints: no per-joint test, the roots decide
            lam, rounding = _eig_rounding(A)            # the roots is_stable found wanting
            roots = _show(lam[_not_stable(lam, rounding)])[1:-1]
            test = ("with off-diagonal gains the joints are coupled and the per-joint Routh test "
                    "Kd Kp > Ki does not apply; the roots of the error dynamics include "
                    f"{roots}, not in Re s < 0 (they diverge, or oscillate without decaying on "
                    "Re s = 0)")
        warn(
            "computed_torque: the PID error dynamics s^3 + Kd s^2 + Kp s + Ki are not stable "
            f"with these gains: {test}. Lower Ki or raise Kp or Kd.",
            UnstableGainsWarning)
    return _build("computed_torque", model, {"Kp": Kp, "Kd": Kd, "Ki": Ki}, limit, n_states)


def _lambda_kd(Lam, K, kname):
    Lam, K = _gain(Lam, "Lambda"), _gain(K, kname)
    P = Lam.T @ K
    if not np.allclose(P, P.T, rtol=1e-10, atol=1e-12):
        raise ControlInputError(
            f"Lambda^T {kname} must be symmetric for V = 1/2 s^T M s + e^T Lambda^T {kname} e "
            f"to be a Lyapunov function; got {np.round(P, 6).tolist()}. Use diagonal (or "
            f"commuting) Lambda and {kname}, e.g. Lambda=[5, 5], {kname}=[20, 10].")
    return Lam, K


@explains_bad_calls
def slotine_li(model, Lambda, Kd, limit=None) -> Controller:
    """Slotine-Li (Lyapunov-based) tracking control.

    With e = q - q_d: xi' = q_d' - Lambda e, sigma = e' + Lambda e,
    u = M(q) xi'' + C(q, q') xi' + N(q) - K_D sigma.

    Parameters
    ----------
    model : TwoLinkArm
        The model used to compute M, C, N.
    Lambda, Kd : float, (2,) or (2, 2) array_like
        Symmetric positive-definite gains with Lambda^T K_D symmetric (e.g. both diagonal).
    limit : float or (2,) array_like, optional
        Torque saturation [N m].

    Returns
    -------
    Controller
        The simulation returns V = 1/2 sigma^T M sigma + e^T Lambda^T K_D e and V'.

    Notes
    -----
    With an exact model the loop is M sigma' + C sigma + K_D sigma = 0 and, because M' - 2C is
    skew-symmetric, V' = -e'^T K_D e' - e^T Lambda^T K_D Lambda e <= 0.

    Examples
    --------
    >>> from ctrlnb.arm import TwoLinkArm
    >>> from ctrlnb.arm.controllers import slotine_li
    >>> slotine_li(TwoLinkArm(), Lambda=5, Kd=20).name
    'Slotine-Li'
    """
    Lam, Kd = _lambda_kd(Lambda, Kd, "Kd")
    return _build("slotine_li", model, {"Lambda": Lam, "Kd": Kd}, limit)


@explains_bad_calls
def passivity_based(model, Lambda, Kv, limit=None) -> Controller:
    """Passivity-based tracking control (Spong ch. 8.4; the lecture's special case Phi = 0).

    v = q_d' - Lambda e, a = v', r = e' + Lambda e, tau = M(q) a + C(q, q') v + N(q) - K_v r,
    which makes the closed loop M r' + C r + K_v r = 0.

    Parameters
    ----------
    model : TwoLinkArm
        The model used to compute M, C, N.
    Lambda, Kv : float, (2,) or (2, 2) array_like
        Symmetric positive-definite gains (Lambda^T K_v symmetric).
    limit : float or (2,) array_like, optional
        Torque saturation [N m].

    Returns
    -------
    Controller
        The simulation returns the storage function V = 1/2 r^T M r and V' (= -r^T K_v r for an
        exact model).

    Notes
    -----
    v, a, r are the Slotine-Li xi', xi'', sigma under other names, so with the same Lambda and
    K_v = K_D this law gives exactly the Slotine-Li torque (tested symbolically). What differs is
    the argument: the passivity proof uses the storage function 1/2 r^T M r, whose derivative
    -r^T K_v r is only negative semi-definite in (e, e'), and concludes e -> 0 from the stable
    filter e' = -Lambda e + r; Slotine-Li adds e^T Lambda^T K_D e to get a V' negative definite in
    (e, e').

    Examples
    --------
    >>> from ctrlnb.arm import TwoLinkArm
    >>> from ctrlnb.arm.controllers import passivity_based
    >>> passivity_based(TwoLinkArm(), Lambda=5, Kv=20).gains["Kv"].tolist()
    [[20.0, 0.0], [0.0, 20.0]]
    """
    Lam, Kv = _lambda_kd(Lambda, Kv, "Kv")
    return _build("passivity_based", model, {"Lambda": Lam, "Kv": Kv}, limit)


# -- the PID error dynamics and Routh's criterion ---------------------------------------------

PIDErrorDynamics = namedtuple("PIDErrorDynamics",
                              "equation polynomial routh condition s Kp Kd Ki")


@explains_bad_calls
def routh_column(polynomial, s):
    """First column of the Routh array of a polynomial in ``s`` (sympy).

    All entries positive (given a positive leading coefficient) <=> all roots in Re s < 0
    (for the regular case, no zero in the first column).

    Parameters
    ----------
    polynomial : sympy expression
        A polynomial in ``s`` of degree 1 or more; its coefficients may hold symbols.
    s : sympy.Symbol
        The polynomial's variable.

    Returns
    -------
    list of sympy expressions
        The first column, one entry per power of ``s`` (degree + 1 entries).

    Raises
    ------
    ControlInputError
        If ``polynomial`` is not a polynomial in ``s`` of degree 1 or more, or a zero appears
        in the first column (the special case the regular test does not decide).

    Examples
    --------
    >>> import sympy as sp
    >>> from ctrlnb.arm.controllers import routh_column
    >>> s, a, b, c = sp.symbols("s a b c", positive=True)
    >>> routh_column(s**3 + a*s**2 + b*s + c, s)
    [1, a, (a*b - c)/a, c]
    """
    s = as_symbol(s, "routh_column needs the polynomial's variable as")
    if polynomial is None or isinstance(polynomial, bytes | set | dict):
        raise ControlInputError(f"routh_column needs a polynomial in {s} (an expression, or "
                                f"its coefficients in a list); got {polynomial!r:.40}.")
    try:
        coeffs = sp.Poly(polynomial, s).all_coeffs()
    except (sp.PolynomialError, sp.GeneratorsNeeded, sp.SympifyError, AttributeError, TypeError,
            ValueError) as exc:
        raise ControlInputError(f"routh_column needs a polynomial in the symbol {s!r}; got "
                                f"{polynomial!r:.80} ({exc}).") from None
    if len(coeffs) < 2:
        raise ControlInputError(f"routh_column needs a polynomial of degree 1 or more in {s}; "
                                f"got {polynomial!r}.")
    rows = [coeffs[0::2], coeffs[1::2]]
    width = len(rows[0])
    rows = [r + [0] * (width - len(r)) for r in rows]
    while len(rows) < len(coeffs):
        above, prev = rows[-2], rows[-1]
        if sp.simplify(prev[0]) == 0:
            raise ControlInputError(
                f"the Routh array of {polynomial} has a zero in its first column (row "
                f"{len(rows) - 1}): the special case (roots on the imaginary axis, or placed "
                "symmetrically about the origin), where the regular test does not decide. "
                f"Find the roots instead, e.g. sympy.Poly(polynomial, s).nroots().")
        new = [sp.cancel((prev[0] * above[j + 1] - above[0] * prev[j + 1]) / prev[0])
               for j in range(width - 1)] + [0]
        rows.append(new)
    return [r[0] for r in rows]


@lru_cache(maxsize=1)
def pid_error_dynamics() -> PIDErrorDynamics:
    """Derive the per-joint error dynamics of computed-torque PID and its Routh condition.

    With an exact model, q'' = a_q. Writing e = q_d - q for one joint and substituting the law
    gives e'' + K_D e' + K_P e + K_I int e = 0; differentiating once and taking Laplace
    transforms gives the characteristic polynomial.

    Returns
    -------
    PIDErrorDynamics
        ``equation`` (the third-order ODE in e(t), == 0), ``polynomial`` s^3 + K_D s^2 + K_P s
        + K_I, ``routh`` (first column of the Routh array), ``condition`` (K_D > 0,
        K_D K_P > K_I, K_I > 0), and the symbols ``s, Kp, Kd, Ki``.

    Examples
    --------
    >>> from ctrlnb.arm import pid_error_dynamics
    >>> pid = pid_error_dynamics()
    >>> pid.polynomial
    Kd*s**2 + Ki + Kp*s + s**3
    >>> pid.condition
    (Kd > 0) & (Ki > 0) & (Kd*Kp - Ki > 0)
    >>> bool(pid.condition.subs({pid.Kp: 100, pid.Kd: 20, pid.Ki: 50}))
    True
    """
    t, tau, s = sp.symbols("t tau s")
    Kp, Kd, Ki = sp.symbols("Kp Kd Ki", real=True)
    e, qd = sp.Function("e"), sp.Function("q_d")
    q = qd(t) - e(t)
    a_q = (sp.diff(qd(t), t, 2) + Kd * sp.diff(qd(t) - q, t) + Kp * (qd(t) - q)
           + Ki * sp.Integral(e(tau), (tau, 0, t)))
    closed_loop = sp.expand(sp.diff(q, t, 2) - a_q)       # q'' = a_q  <=>  closed_loop = 0
    equation = sp.expand(-sp.diff(closed_loop, t))        # differentiate away the integral
    laplace = {sp.diff(e(t), t, k): s**k for k in (3, 2, 1)}
    polynomial = sp.expand(equation.subs(laplace).subs(e(t), 1))
    column = routh_column(polynomial, s)
    numerators = [sp.fraction(sp.factor(c))[0] for c in column[1:]]
    condition = sp.And(*(sp.expand(n) > 0 for n in numerators))
    return PIDErrorDynamics(equation, polynomial, column, condition, s, Kp, Kd, Ki)

"""The planar two-link (elbow) manipulator of Spong, Hutchinson and Vidyasagar, ch. 7-8.

One definition: :func:`derive` builds the Lagrangian with sympy, with every physical parameter a
symbol, and obtains

.. math:: M(q)\\ddot q + C(q, \\dot q)\\dot q + N(q) = \\tau

(M the Hessian of the kinetic energy in q', C from the Christoffel symbols of M, N the gradient
of the potential energy). Every numeric function of :class:`TwoLinkArm` is generated from those
expressions with ``sympy.lambdify(..., cse=True)``, so the numbers and the symbols cannot drift
apart. The derivation runs once per process (``functools.lru_cache``) and takes a fraction of a
second: the only simplification is the Pythagorean identity sin^2 + cos^2 = 1, applied by a
polynomial reduction rather than a general ``simplify``.

Convention (Spong's planar elbow arm): q1 is measured from the horizontal x axis, q2 is the angle
of link 2 relative to link 1, gravity acts along -y, the centre of mass of link i lies on the
link at distance lc_i from its joint, and I_i is the link's moment of inertia about that centre.
"""

from __future__ import annotations

import inspect
import math
import time
from dataclasses import dataclass, field, fields, replace
from functools import lru_cache, wraps
from types import SimpleNamespace

import numpy as np
import sympy as sp

from .._calls import explains_bad_calls, nearest_name
from .._validate import as_vector, real_array, refuse_text
from ..errors import ArgumentError, ControlInputError

__all__ = ["TwoLinkArm", "SymbolicModel", "derive", "derivation_time"]

PARAMETER_NAMES = ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g")

_AT_REST = object()  # M(q) and N(q) take no velocity: TwoLinkArm._eval puts in zeros


def joint_values(x, name: str):
    """``x`` as a (2,) joint vector or a (k, 2) stack, and whether it is a stack; or
    ControlInputError (text, wrong shape, NaN)."""
    if x is None:
        return as_vector(x, name, size=2, per="joint"), False      # "q is missing (None)"
    try:
        arr = real_array(x, name)
    except ControlInputError:
        raise ControlInputError(f"{name} must be real numbers, one per joint (2), or a stack of "
                                f"shape (k, 2); got {x!r:.60}.") from None
    if arr.ndim == 1 or arr.ndim == 0:
        return as_vector(x, name, size=2, per="joint"), False
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ControlInputError(
            f"{name} must be a joint vector of 2 numbers or a stack of shape (k, 2); "
            f"got an array of shape {arr.shape}."
            + (f" A column of 2: did you mean {name}.ravel()?" if arr.shape == (2, 1) else
               f" Its transpose is a stack: did you mean {name}.T?"
               if arr.ndim == 2 and arr.shape[0] == 2 else ""))
    if not np.all(np.isfinite(arr)):
        raise ControlInputError(f"{name} contains NaN or infinite entries; every joint value "
                                "must be a finite number.")
    return arr, True


def joint_stacks(**values) -> tuple[list[np.ndarray], bool]:
    """Each value as by :func:`joint_values`, and whether any is a stack; ControlInputError if
    two stacks differ in length.

    A single joint vector goes with a stack of any length (it holds at every sample); stacks
    must have one row per sample, so all the same number of rows.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm.model import joint_stacks
    >>> (q, tau), stacked = joint_stacks(q=np.zeros((3, 2)), tau=[1.0, 2.0])
    >>> q.shape, tau.shape, stacked
    ((3, 2), (2,), True)
    >>> joint_stacks(q=np.zeros((3, 2)), dq=np.zeros((4, 2)))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: the stacks q and dq must have the same number of rows ...
    """
    arrays, shapes = [], {}
    for name, value in values.items():
        arr, stacked = joint_values(value, name)
        arrays.append(arr)
        if stacked:
            shapes[name] = arr.shape
    if len({shape[0] for shape in shapes.values()}) > 1:
        names = list(shapes)
        listed = ", ".join(names[:-1]) + " and " + names[-1]
        given = ", ".join(f"{n} of shape {shapes[n]}" for n in names[:-1])
        raise ControlInputError(
            f"the stacks {listed} must have the same number of rows (one per sample); got "
            f"{given} and {names[-1]} of shape {shapes[names[-1]]}. Give every stack the same "
            "samples, or a single joint vector of 2 numbers to hold at every sample.")
    return arrays, bool(shapes)


@dataclass(frozen=True)
class SymbolicModel:
    """The sympy derivation of the two-link arm (the one definition every number comes from).

    Attributes
    ----------
    M, C, N : sympy.ImmutableMatrix
        Inertia matrix (2 x 2), Coriolis/centrifugal matrix in Christoffel form (2 x 2) and
        gravity vector (2 x 1), functions of ``q``, ``dq`` and ``params``.
    Mdot : sympy.ImmutableMatrix
        dM/dt = sum_i (dM/dq_i) dq_i.
    T, P : sympy.Expr
        Kinetic and potential energy.
    q, dq : tuple of sympy.Symbol
        Joint angles (q1, q2) and velocities (dq1, dq2).
    params : dict
        Parameter name (``"m1"``, ..., ``"g"``) -> sympy symbol.
    seconds : float
        Wall time the derivation took.

    Examples
    --------
    >>> import sympy as sp
    >>> from ctrlnb.arm.model import derive
    >>> sym = derive()
    >>> sp.expand(sym.T - (sym.dq[0] * (sym.M * sp.Matrix(sym.dq))[0]
    ...                    + sym.dq[1] * (sym.M * sp.Matrix(sym.dq))[1]) / 2)
    0
    """

    M: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    N: sp.ImmutableMatrix
    Mdot: sp.ImmutableMatrix
    T: sp.Expr
    P: sp.Expr
    q: tuple
    dq: tuple
    params: dict = field(repr=False)
    seconds: float = 0.0

    def subs(self, arm: TwoLinkArm) -> SymbolicModel:
        """Return the same model with the parameters of ``arm`` substituted (numbers for symbols).

        Examples
        --------
        >>> from ctrlnb.arm.model import TwoLinkArm, derive
        >>> sym = derive().subs(TwoLinkArm())
        >>> sym.M[1, 1]
        0.333333333333333
        """
        if not isinstance(arm, TwoLinkArm):
            raise ControlInputError(f"subs needs a TwoLinkArm (its numbers replace the symbols); "
                                    f"got {type(arm).__name__}.")
        values = {self.params[name]: sp.Float(getattr(arm, name)) for name in PARAMETER_NAMES}
        return replace(self, M=self.M.subs(values), C=self.C.subs(values),
                       N=self.N.subs(values), Mdot=self.Mdot.subs(values),
                       T=self.T.subs(values), P=self.P.subs(values))


def _reduce_pythagoras(expr, angles):
    """Expand and reduce ``expr`` modulo sin(a)^2 + cos(a)^2 = 1 for each angle in ``angles``.

    Replacing sin^2 by 1 - cos^2 in the expanded polynomial gives a canonical form (at most
    linear in each sine), so identities cancel exactly without a general-purpose ``simplify``.
    """
    sines = {a: sp.Dummy("s") for a in angles}
    cosines = {a: sp.Dummy("c") for a in angles}
    to_poly = {}
    for a in angles:
        to_poly[sp.sin(a)] = sines[a]
        to_poly[sp.cos(a)] = cosines[a]
    e = sp.expand(sp.expand(sp.expand_trig(expr)).xreplace(to_poly))
    e = sp.expand(e.subs({sines[a] ** 2: 1 - cosines[a] ** 2 for a in angles}))
    back = {sines[a]: sp.sin(a) for a in angles} | {cosines[a]: sp.cos(a) for a in angles}
    return e.xreplace(back)


@lru_cache(maxsize=1)
def derive() -> SymbolicModel:
    """Derive M, C, N of the two-link arm from its Lagrangian (cached: once per process).

    Returns
    -------
    SymbolicModel
        The symbolic matrices, the energies, the symbols and the derivation time.

    Notes
    -----
    With p_ci the centre of mass of link i and omega_1 = q1', omega_2 = q1' + q2',

    .. math::
        T = \\sum_i \\tfrac12 m_i |\\dot p_{ci}|^2 + \\tfrac12 I_i \\omega_i^2, \\quad
        P = g (m_1 y_{c1} + m_2 y_{c2}),

    M = d^2 T / d q'^2, N = dP/dq and c_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) q_i'.

    Examples
    --------
    >>> from ctrlnb.arm import derive
    >>> sym = derive()
    >>> sym.M[1, 1]
    I2 + lc2**2*m2
    >>> sym.N[1]
    g*lc2*m2*cos(q1 + q2)
    """
    start = time.perf_counter()
    q1, q2, dq1, dq2 = sp.symbols("q1 q2 dq1 dq2", real=True)
    p = {name: sp.Symbol(name, positive=True) for name in PARAMETER_NAMES}
    m1, m2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "I1",
                                                       "I2", "g"))
    q, dq = (q1, q2), (dq1, dq2)
    centre1 = sp.Matrix([lc1 * sp.cos(q1), lc1 * sp.sin(q1)])
    centre2 = sp.Matrix([l1 * sp.cos(q1) + lc2 * sp.cos(q1 + q2),
                         l1 * sp.sin(q1) + lc2 * sp.sin(q1 + q2)])
    v1, v2 = centre1.jacobian(q) * sp.Matrix(dq), centre2.jacobian(q) * sp.Matrix(dq)
    half = sp.Rational(1, 2)
    T = (half * m1 * v1.dot(v1) + half * m2 * v2.dot(v2)
         + half * I1 * dq1**2 + half * I2 * (dq1 + dq2) ** 2)
    P = g * (m1 * centre1[1] + m2 * centre2[1])
    M = sp.hessian(T, dq).applyfunc(lambda e: _reduce_pythagoras(e, q))
    T = _reduce_pythagoras(T, q)
    N = sp.Matrix([sp.diff(P, qi) for qi in q])
    C = sp.zeros(2, 2)
    for k in range(2):
        for j in range(2):
            C[k, j] = sp.expand(sum(
                half * (sp.diff(M[k, j], q[i]) + sp.diff(M[k, i], q[j]) - sp.diff(M[i, j], q[k]))
                * dq[i] for i in range(2)))
    Mdot = M.applyfunc(lambda e: sum(sp.diff(e, qi) * dqi for qi, dqi in zip(q, dq, strict=True)))
    return SymbolicModel(M=sp.ImmutableMatrix(M), C=sp.ImmutableMatrix(C),
                         N=sp.ImmutableMatrix(N), Mdot=sp.ImmutableMatrix(Mdot), T=T, P=P,
                         q=q, dq=dq, params=p, seconds=time.perf_counter() - start)


def derivation_time() -> dict:
    """Time the derivation and the code generation from scratch (clears the caches).

    Returns
    -------
    dict
        ``{"derive": seconds, "lambdify": seconds}``.

    Examples
    --------
    >>> from ctrlnb.arm.model import derivation_time
    >>> sorted(derivation_time())
    ['derive', 'lambdify']
    """
    derive.cache_clear()
    _numeric.cache_clear()
    start = time.perf_counter()
    derive()
    middle = time.perf_counter()
    _numeric()
    return {"derive": middle - start, "lambdify": time.perf_counter() - middle}


def _symbols():
    sym = derive()
    return sym, list(sym.q) + list(sym.dq), [sym.params[k] for k in PARAMETER_NAMES]


def _lambdify(args, exprs, modules):
    return sp.lambdify(args, exprs, modules=modules, cse=True)


@lru_cache(maxsize=1)
def _numeric() -> SimpleNamespace:
    """Generate the numeric functions from :func:`derive` with ``lambdify(..., cse=True)``.

    Argument order of every function: q1, q2, dq1, dq2, [extra], m1, m2, l1, l2, lc1, lc2, I1,
    I2, g. ``numpy`` holds versions that broadcast over arrays (the methods of
    :class:`TwoLinkArm`, results on a time grid); ``math`` holds the scalar M, C, N entries
    (``mcn``, Python floats in and out). The simulator's closed loop is generated separately
    (:mod:`ctrlnb.arm.simulation`) from the same expressions.
    """
    sym, state, params = _symbols()
    tau = sp.symbols("tau1 tau2", real=True)
    M, C, N = sym.M, sym.C, sym.N
    entries = [M[0, 0], M[0, 1], M[1, 1], C[0, 0], C[0, 1], C[1, 0], C[1, 1], N[0], N[1]]
    # Forward dynamics by Cramer's rule on the 2 x 2 inertia matrix (no simplification needed).
    rhs = sp.Matrix(tau) - C * sp.Matrix(sym.dq) - N
    det = M[0, 0] * M[1, 1] - M[0, 1] ** 2
    ddq = [(M[1, 1] * rhs[0] - M[0, 1] * rhs[1]) / det, (M[0, 0] * rhs[1] - M[0, 1] * rhs[0]) / det]
    mdot = [sym.Mdot[0, 0], sym.Mdot[0, 1], sym.Mdot[1, 1]]
    energy = [sym.T, sym.P]
    out = SimpleNamespace(math=SimpleNamespace(mcn=_lambdify(state + params, entries, "math")))
    out.numpy = SimpleNamespace(
        mcn=_lambdify(state + params, entries, "numpy"),
        forward=_lambdify(state + list(tau) + params, ddq, "numpy"),
        mdot=_lambdify(state + params, mdot, "numpy"),
        energy=_lambdify(state + params, energy, "numpy"),
    )
    return out


def _positive(name, value, *, allow_zero=False, unit=""):
    refuse_text(value, f"TwoLinkArm: {name}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ControlInputError(
            f"TwoLinkArm: {name} must be a number{unit}; got {value!r}.") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        need = "zero or positive" if allow_zero else "positive"
        raise ControlInputError(
            f"TwoLinkArm: {name} must be a finite, {need} number{unit}; got {v!r}. "
            "A physical arm has positive masses and lengths and non-negative inertias.")
    if v > 1e12:                    # m l^2 and the products in M(q)^-1 would overflow
        raise ControlInputError(
            f"TwoLinkArm: {name} = {v:g}{unit} is beyond any arm (at most 1e12); check the "
            "units (kilograms, metres).")
    return v


def _representable(method):
    """Wrap an arm method so that a result beyond floating point (torques near 1e308, or joint
    speeds beyond about 1e154, whose squares overflow) is a ControlInputError naming the method
    and the largest value given, not inf or NaN behind numpy's overflow warnings."""
    @wraps(method)
    def wrapper(self, *args, **kwargs):
        with np.errstate(over="ignore", invalid="ignore"):
            out = method(self, *args, **kwargs)
        if all(np.isfinite(part).all() for part in (out if isinstance(out, tuple) else (out,))):
            return out
        given = [*args, *kwargs.values()]
        largest = max(float(np.max(np.abs(np.asarray(v, float)))) for v in given)
        raise ControlInputError(
            f"TwoLinkArm.{method.__name__}: the result is too large for floating point "
            f"(beyond about 1.8e308) for the values given, whose largest entry is "
            f"{largest:.3g}. Check the units (radians, rad/s, N m), or whether the values "
            "come from a run that diverged.")
    return wrapper


@dataclass(frozen=True, kw_only=True)
class TwoLinkArm:
    """A planar two-link (elbow) arm with revolute joints (Spong's convention).

    The parameters are given by name (``TwoLinkArm(m1=2.0, l2=0.8)``); any left out keeps its
    default.

    Parameters
    ----------
    m1, m2 : float, default 1.0
        Link masses [kg], positive.
    l1, l2 : float, default 1.0
        Link lengths [m], positive.
    lc1, lc2 : float, default 0.5
        Distance from joint i to the centre of mass of link i [m], 0 <= lc_i <= l_i.
    I1, I2 : float, default 1/12
        Moment of inertia of link i about its centre of mass [kg m^2], >= 0 (the default is a
        uniform 1 kg, 1 m rod: m l^2 / 12). It does not follow ``m_i`` or ``l_i``: for links
        that are uniform rods of other masses or lengths use :meth:`uniform_rods`.
    g : float, default 9.81
        Gravitational acceleration along -y [m/s^2], >= 0 (0 for an arm lying on a table).

    Raises
    ------
    ControlInputError
        For a non-positive mass or length, lc_i outside [0, l_i], a negative inertia or g, or
        parameters that make M(q) singular: link 2 with no inertia about its joint
        (m2 lc2^2 + I2 = 0), or link 1 with none about its joint (m1 lc1^2 + I1 = 0) while
        I2 = 0 (singular at q2 = 0 and pi); for a value given by position or an unknown name.

    Notes
    -----
    q1 is measured from the horizontal x axis, q2 relative to link 1; joint angles in rad,
    velocities in rad/s, torques in N m. Every numeric method is generated from the symbolic
    derivation :func:`derive`; a joint vector may be a single (2,) vector or a stack (k, 2).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm.model import TwoLinkArm
    >>> arm = TwoLinkArm()
    >>> print(np.round(arm.M([0.0, 0.0]), 4))
    [[2.6667 0.8333]
     [0.8333 0.3333]]
    >>> print(np.round(arm.N([0.0, 0.0]), 4))
    [19.62   4.905]
    >>> TwoLinkArm(lc2=1.5)
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: TwoLinkArm: lc2 = 1.5 m puts the centre of mass outside \
link 2 (length l2 = 1.0 m); it must satisfy 0 <= lc2 <= l2.
    """

    m1: float = 1.0
    m2: float = 1.0
    l1: float = 1.0
    l2: float = 1.0
    lc1: float = 0.5
    lc2: float = 0.5
    I1: float = 1.0 / 12.0
    I2: float = 1.0 / 12.0
    g: float = 9.81

    def __new__(cls, *args, **kwargs):     # the dataclass __init__ is keyword-only: say so
        unknown = [k for k in kwargs if k not in PARAMETER_NAMES]
        if args or unknown:
            given = f"{len(args)} unnamed value(s) {args}" if args else f"the unknown {unknown}"
            free = [p for p in PARAMETER_NAMES if p not in kwargs]
            near = ", ".join(f"{n}= for {k}=" for k in unknown if (n := nearest_name(k, free)))
            raise ArgumentError(
                f"TwoLinkArm takes its parameters by name, e.g. TwoLinkArm(m1=1.0, l2=0.8); got "
                f"{given}.{f' Did you mean {near}?' if near else ''} The names are "
                f"{', '.join(PARAMETER_NAMES)}.")
        return super().__new__(cls)

    def __post_init__(self):
        units = {"m": " [kg]", "l": " [m]", "I": " [kg m^2]", "g": " [m/s^2]"}
        for f in fields(self):
            unit = units.get(f.name[0], "")
            allow_zero = f.name in ("lc1", "lc2", "I1", "I2", "g")
            v = _positive(f.name, getattr(self, f.name), allow_zero=allow_zero, unit=unit)
            object.__setattr__(self, f.name, v)
        for i in (1, 2):
            lc, l = getattr(self, f"lc{i}"), getattr(self, f"l{i}")
            if lc > l:
                raise ControlInputError(
                    f"TwoLinkArm: lc{i} = {lc} m puts the centre of mass outside link {i} "
                    f"(length l{i} = {l} m); it must satisfy 0 <= lc{i} <= l{i}.")
        # det M(q) = (m1 lc1^2 + I1)(m2 lc2^2 + I2) + m2 l1^2 (I2 + m2 lc2^2 sin^2 q2)
        if self.m2 * self.lc2**2 + self.I2 <= 0:
            raise ControlInputError(
                "TwoLinkArm: link 2 has no inertia about its joint (m2 lc2^2 + I2 = 0), which "
                "makes M(q) singular at every q. Give it lc2 > 0 or I2 > 0.")
        if self.m1 * self.lc1**2 + self.I1 <= 0 and self.I2 <= 0:
            raise ControlInputError(
                "TwoLinkArm: link 1 has no inertia about its joint (m1 lc1^2 + I1 = 0) and link "
                "2 none about its centre of mass (I2 = 0), which makes M(q) singular with the "
                "arm stretched out or folded (q2 = 0 or pi). Give link 1 lc1 > 0 or I1 > 0, or "
                "link 2 I2 > 0.")

    # -- parameters ----------------------------------------------------------------------------
    @property
    def params(self) -> tuple:
        """The parameters in generated-code order: (m1, m2, l1, l2, lc1, lc2, I1, I2, g)."""
        return tuple(getattr(self, name) for name in PARAMETER_NAMES)

    @classmethod
    @explains_bad_calls
    def uniform_rods(cls, m1: float = 1.0, m2: float = 1.0, l1: float = 1.0, l2: float = 1.0, *,
                     g: float = 9.81) -> TwoLinkArm:
        """An arm whose links are uniform rods: ``lc_i = l_i / 2`` and ``I_i = m_i l_i^2 / 12``.

        Parameters
        ----------
        m1, m2 : float, default 1.0
            Link masses [kg], positive.
        l1, l2 : float, default 1.0
            Link lengths [m], positive.
        g : float, default 9.81

        Returns
        -------
        TwoLinkArm

        Examples
        --------
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> TwoLinkArm.uniform_rods() == TwoLinkArm()
        True
        >>> heavy = TwoLinkArm.uniform_rods(m2=3.0, l2=0.8)
        >>> round(heavy.lc2, 4), round(heavy.I2, 4)          # 3 * 0.8^2 / 12
        (0.4, 0.16)
        """
        masses = {"m1": _positive("m1", m1, unit=" [kg]"), "m2": _positive("m2", m2, unit=" [kg]")}
        lengths = {"l1": _positive("l1", l1, unit=" [m]"), "l2": _positive("l2", l2, unit=" [m]")}
        return cls(**masses, **lengths, lc1=lengths["l1"] / 2, lc2=lengths["l2"] / 2,
                   I1=masses["m1"] * lengths["l1"] ** 2 / 12,
                   I2=masses["m2"] * lengths["l2"] ** 2 / 12, g=g)

    @explains_bad_calls
    def with_payload(self, mass: float) -> TwoLinkArm:
        """Return the arm carrying a point mass at the tip of link 2 (for model mismatch).

        Parameters
        ----------
        mass : float
            Payload [kg], >= 0.

        Returns
        -------
        TwoLinkArm
            Link 2 replaced by the composite body: m2' = m2 + mass, its centre of mass
            lc2' = (m2 lc2 + mass l2) / m2' and its inertia about that centre by the parallel-axis
            theorem, I2' = I2 + m2 (lc2 - lc2')^2 + mass (l2 - lc2')^2.

        Examples
        --------
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> heavy = TwoLinkArm().with_payload(0.5)
        >>> round(heavy.m2, 4), round(heavy.lc2, 4), round(heavy.I2, 4)
        (1.5, 0.6667, 0.1667)
        """
        mp = _positive("payload mass", mass, allow_zero=True, unit=" [kg]")
        if mp == 0.0:
            return self                    # the same arm (the formulas below round lc2, I2)
        m2 = self.m2 + mp
        # at most l2, as in exact arithmetic: rounding must not put it past the tip (lc2 = l2)
        lc2 = min((self.m2 * self.lc2 + mp * self.l2) / m2, self.l2)
        I2 = self.I2 + self.m2 * (self.lc2 - lc2) ** 2 + mp * (self.l2 - lc2) ** 2
        return replace(self, m2=m2, lc2=lc2, I2=I2)

    # -- dynamics ------------------------------------------------------------------------------
    def _eval(self, q, dq=_AT_REST, **more):
        """q, dq (zeros for M and N, which leave it out) and ``more`` joint values, broadcast
        to one shape, and whether any is a stack. A caller's dq=None is refused, not read as
        rest."""
        values = {"q": q} if dq is _AT_REST else {"q": q, "dq": dq}
        arrays, stacked = joint_stacks(**values, **more)
        if dq is _AT_REST:
            arrays.insert(1, np.zeros_like(arrays[0]))
        return (*np.broadcast_arrays(*arrays), stacked)

    def _entries(self, q, dq):
        out = _numeric().numpy.mcn(q[..., 0], q[..., 1], dq[..., 0], dq[..., 1], *self.params)
        return [np.broadcast_to(e, q.shape[:-1]).astype(float) for e in out]

    @explains_bad_calls
    def M(self, q) -> np.ndarray:
        """Inertia matrix M(q), shape (2, 2) (or (k, 2, 2) for a stack of joint vectors).

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> print(np.round(TwoLinkArm().M([0.0, np.pi / 2]), 4))
        [[1.6667 0.3333]
         [0.3333 0.3333]]
        """
        q, dq, _ = self._eval(q)
        m11, m12, m22 = self._entries(q, dq)[:3]
        return np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2)

    @explains_bad_calls
    @_representable
    def C(self, q, dq) -> np.ndarray:
        """Coriolis and centrifugal matrix C(q, q') in Christoffel-symbol form, shape (2, 2).

        With this C, dM/dt - 2C is skew-symmetric.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> print(np.round(TwoLinkArm().C([0.0, np.pi / 2], [1.0, 0.0]), 4))
        [[-0.  -0.5]
         [ 0.5  0. ]]
        """
        q, dq, _ = self._eval(q, dq)
        c11, c12, c21, c22 = self._entries(q, dq)[3:7]
        return np.stack([np.stack([c11, c12], -1), np.stack([c21, c22], -1)], -2)

    @explains_bad_calls
    def N(self, q) -> np.ndarray:
        """Gravity vector N(q) = dP/dq, shape (2,) (or (k, 2)).

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> print(np.round(TwoLinkArm().N([np.pi / 2, 0.0]), 4))
        [0. 0.]
        """
        q, dq, _ = self._eval(q)
        return np.stack(self._entries(q, dq)[7:9], -1)

    @explains_bad_calls
    @_representable
    def Mdot(self, q, dq) -> np.ndarray:
        """Time derivative of the inertia matrix along the motion, sum_i dM/dq_i q_i'.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> print(np.round(TwoLinkArm().Mdot([0.0, np.pi / 2], [0.0, 1.0]), 4))
        [[-1.  -0.5]
         [-0.5  0. ]]
        """
        q, dq, _ = self._eval(q, dq)
        out = _numeric().numpy.mdot(q[..., 0], q[..., 1], dq[..., 0], dq[..., 1], *self.params)
        a, b, c = (np.broadcast_to(e, q.shape[:-1]).astype(float) for e in out)
        return np.stack([np.stack([a, b], -1), np.stack([b, c], -1)], -2)

    @explains_bad_calls
    @_representable
    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        """Joint torques tau = M(q) q'' + C(q, q') q' + N(q) that produce the acceleration ``ddq``.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> print(np.round(TwoLinkArm().inverse_dynamics([0, 0], [0, 0], [1, 0]), 4))
        [22.2867  5.7383]
        """
        q, dq, ddq, _ = self._eval(q, dq, ddq=ddq)
        return (np.einsum("...ij,...j->...i", self.M(q), ddq)
                + np.einsum("...ij,...j->...i", self.C(q, dq), dq) + self.N(q))

    @explains_bad_calls
    @_representable
    def forward_dynamics(self, q, dq, tau) -> np.ndarray:
        """Joint accelerations q'' = M(q)^-1 (tau - C(q, q') q' - N(q)).

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> arm = TwoLinkArm()
        >>> print(np.round(arm.forward_dynamics([0, 0], [0, 0], arm.N([0, 0])), 4))
        [0. 0.]
        """
        q, dq, tau, _ = self._eval(q, dq, tau=tau)
        a, b = _numeric().numpy.forward(q[..., 0], q[..., 1], dq[..., 0], dq[..., 1],
                                        tau[..., 0], tau[..., 1], *self.params)
        return np.stack([np.broadcast_to(a, q.shape[:-1]), np.broadcast_to(b, q.shape[:-1])], -1)

    @explains_bad_calls
    @_representable
    def energy(self, q, dq) -> tuple:
        """Kinetic and potential energy (T, P) [J].

        Examples
        --------
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> T, P = TwoLinkArm().energy([0.0, 0.0], [1.0, 0.0])
        >>> round(float(T), 4), round(float(P), 4)
        (1.3333, 0.0)
        """
        q, dq, _ = self._eval(q, dq)
        T, P = _numeric().numpy.energy(q[..., 0], q[..., 1], dq[..., 0], dq[..., 1], *self.params)
        return np.broadcast_to(T, q.shape[:-1]) * 1.0, np.broadcast_to(P, q.shape[:-1]) * 1.0

    @explains_bad_calls
    def positions(self, q) -> tuple:
        """Forward kinematics: the elbow and tip positions (x, y) [m] for joint angles ``q``.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> elbow, tip = TwoLinkArm().positions([np.pi / 2, -np.pi / 2])
        >>> print(np.round(elbow, 4), np.round(tip, 4))
        [0. 1.] [1. 1.]
        """
        q, _ = joint_values(q, "q")
        a1, a12 = q[..., 0], q[..., 0] + q[..., 1]
        elbow = np.stack([self.l1 * np.cos(a1), self.l1 * np.sin(a1)], -1)
        tip = elbow + np.stack([self.l2 * np.cos(a12), self.l2 * np.sin(a12)], -1)
        return elbow, tip

    @explains_bad_calls
    def symbolic(self, numeric: bool = False) -> SymbolicModel:
        """The sympy M, C, N (and symbols) this arm's numbers come from.

        Parameters
        ----------
        numeric : bool, default False
            False: the general expressions with parameter symbols (``sym.params``); True: this
            arm's parameter values substituted.

        Returns
        -------
        SymbolicModel
            The derivation: ``M``, ``C``, ``N``, ``Mdot``, the energies and the symbols
            (``q``, ``dq``, ``params``).

        Examples
        --------
        >>> from ctrlnb.arm.model import TwoLinkArm
        >>> sym = TwoLinkArm().symbolic()
        >>> sym.C[0, 0]
        -dq2*l1*lc2*m2*sin(q2)
        """
        sym = derive()
        if not isinstance(numeric, bool | np.bool_):
            raise ControlInputError(f"numeric is True or False; got {numeric!r}.")
        return sym.subs(self) if numeric else sym


# help(), Jupyter's Shift-Tab and inspect show the keyword-only parameters, not the
# (*args, **kwargs) of the __new__ that explains a value given by position
_init = inspect.signature(TwoLinkArm.__init__)
TwoLinkArm.__signature__ = _init.replace(parameters=list(_init.parameters.values())[1:],
                                         return_annotation=inspect.Signature.empty)
del _init

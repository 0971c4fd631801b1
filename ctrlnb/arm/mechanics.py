"""The two-link arm built again with ``sympy.physics.mechanics``: an independent check of
:func:`ctrlnb.arm.derive`.

:func:`ctrlnb.arm.derive` writes the Lagrangian out by hand and takes the Christoffel form of C,
which is what the lecture's proofs use (its skew-symmetry) and which ``sympy.physics.mechanics``
does not give. Here the same arm is described the way a dynamics library describes any mechanism
-- reference frames rotating about z, points located along the links, two rigid bodies with
their mass, inertia and potential energy, a motor torque at each joint -- and sympy's
:class:`~sympy.physics.mechanics.LagrangesMethod` forms the Euler-Lagrange equations itself:

.. math:: M(q)\\,\\ddot q = f(q, \\dot q, \\tau).

The two derivations share nothing but the symbols, so :meth:`MechanicsModel.agreement` checking
``M`` and ``f = tau - C(q, q') q' - N(q)`` term by term tests the hand derivation against sympy's
(:meth:`MechanicsModel.differences` shows what differs).

To change the arm (another link, a payload at the tip, a motor's inertia), change both
:func:`ctrlnb.arm.derive` and :func:`derive_with_mechanics` -- the bodies here, the energies
there -- and ``tests/test_arm_mechanics.py`` shows whether they still agree.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import sympy as sp

from .._calls import explains_bad_calls
from ..errors import ControlInputError
from .model import SymbolicModel, _reduce_pythagoras, derive

__all__ = ["Agreement", "MechanicsModel", "derive_with_mechanics"]


class Agreement(NamedTuple):
    """Whether the two derivations agree, part by part; true only when both parts agree.

    Attributes
    ----------
    mass_matrix : bool
        ``M(q)`` of ``sympy.physics.mechanics`` equals :func:`~ctrlnb.arm.derive`'s.
    forcing : bool
        The right-hand side ``f`` equals ``tau - C(q, q') q' - N(q)``.
    """

    mass_matrix: bool
    forcing: bool

    def __bool__(self) -> bool:          # a tuple of two is always "true": say what is meant
        return self.mass_matrix and self.forcing


@dataclass(frozen=True)
class MechanicsModel:
    """The arm's equations of motion from ``sympy.physics.mechanics``, in :func:`derive`'s symbols.

    Attributes
    ----------
    mass_matrix : sympy.ImmutableMatrix
        ``M(q)`` (2 x 2) of ``M(q) q'' = f``.
    forcing : sympy.ImmutableMatrix
        ``f(q, q', tau)`` (2 x 1): the joint torques minus the velocity and gravity terms.
    tau : tuple of sympy.Symbol
        The joint torques ``tau1`` (the motor at the base, on link 1) and ``tau2`` (the motor at
        the elbow, on link 2, and its reaction on link 1).
    torques : dict
        Link number (1, 2) -> the torque about z applied to that link's body, as given to
        ``LagrangesMethod``: ``{1: tau1 - tau2, 2: tau2}``.
    q, dq : tuple of sympy.Symbol
        The same joint angles and velocities as :func:`derive` (the mechanics' functions of time
        ``q1(t)``, ``q1'(t)`` are replaced by them).
    seconds : float
        Wall time of the construction and of ``form_lagranges_equations``.

    Examples
    --------
    >>> from ctrlnb.arm import derive, derive_with_mechanics
    >>> mech = derive_with_mechanics()
    >>> mech.mass_matrix[1, 1]
    I2 + lc2**2*m2
    >>> mech.agreement(derive())
    Agreement(mass_matrix=True, forcing=True)
    """

    mass_matrix: sp.ImmutableMatrix
    forcing: sp.ImmutableMatrix
    tau: tuple
    torques: dict
    q: tuple
    dq: tuple
    seconds: float = 0.0

    @explains_bad_calls
    def agreement(self, sym: SymbolicModel) -> Agreement:
        """Compare with a :class:`~ctrlnb.arm.SymbolicModel`, exactly (no floating point).

        Parameters
        ----------
        sym : SymbolicModel
            Usually ``derive()``, with its parameters as symbols.

        Returns
        -------
        Agreement
            ``mass_matrix``: ``M`` equals ``sym.M``; ``forcing``: ``f`` equals
            ``tau - sym.C q' - sym.N``. Each difference (:meth:`differences`) is expanded and
            reduced by sin^2 + cos^2 = 1 (a canonical form of these trigonometric
            polynomials), so it is zero exactly when the two agree for every q, q' and
            parameter.

        Raises
        ------
        ControlInputError
            If ``sym`` is not a SymbolicModel, is in other joint symbols, has numbers for its
            parameters (``derive().subs(arm)``), or its M, C or N is not of the two-link arm's
            shape.

        Notes
        -----
        The equations of motion hold C only through the product C q'. So ``forcing`` checks
        C q', not C itself: a C that differs by a matrix S with S q' = 0 agrees too, though it
        is not the Christoffel form whose Mdot - 2C is skew. That property is checked apart
        (notebook 08, ``tests/test_arm_model.py``).

        Examples
        --------
        >>> from dataclasses import replace
        >>> from ctrlnb.arm import derive, derive_with_mechanics
        >>> sym = derive()
        >>> wrong = replace(sym, N=2 * sym.N)          # gravity counted twice
        >>> result = derive_with_mechanics().agreement(wrong)
        >>> result, bool(result)
        (Agreement(mass_matrix=True, forcing=False), False)
        """
        difference = self.differences(sym)
        return Agreement(mass_matrix=difference["mass_matrix"].is_zero_matrix is True,
                         forcing=difference["forcing"].is_zero_matrix is True)

    @explains_bad_calls
    def differences(self, sym: SymbolicModel) -> dict:
        """What :meth:`agreement` finds: ``M - sym.M`` and ``f - (tau - sym.C q' - sym.N)``,
        each entry reduced by sin^2 + cos^2 = 1 (zero where the two derivations agree).

        Parameters
        ----------
        sym : SymbolicModel
            As for :meth:`agreement`.

        Returns
        -------
        dict
            ``{"mass_matrix": 2 x 2 Matrix, "forcing": 2 x 1 Matrix}``.

        Examples
        --------
        >>> from dataclasses import replace
        >>> from ctrlnb.arm import derive, derive_with_mechanics
        >>> sym = derive()
        >>> derive_with_mechanics().differences(replace(sym, N=2 * sym.N))["forcing"]
        Matrix([
        [g*l1*m2*cos(q1) + g*lc1*m1*cos(q1) - g*lc2*m2*sin(q1)*sin(q2) + g*lc2*m2*cos(q1)*cos(q2)],
        [                                 -g*lc2*m2*sin(q1)*sin(q2) + g*lc2*m2*cos(q1)*cos(q2)]])
        """
        self._check(sym)
        rhs = sp.Matrix(self.tau) - sp.Matrix(sym.C) * sp.Matrix(self.dq) - sp.Matrix(sym.N)
        return {"mass_matrix": _reduced(self.mass_matrix, sym.M, self.q),
                "forcing": _reduced(self.forcing, rhs, self.q)}

    def _check(self, sym) -> None:
        """ControlInputError unless ``sym`` is a SymbolicModel of this arm, in these symbols."""
        if not isinstance(sym, SymbolicModel):
            raise ControlInputError(
                "the comparison needs the SymbolicModel of ctrlnb.arm.derive() (its M, C and N "
                f"are compared); got {type(sym).__name__}. Try mech.agreement(derive()).")
        if (tuple(sym.q), tuple(sym.dq)) != (self.q, self.dq):
            raise ControlInputError(
                f"the comparison is in the same joint symbols: this model has q = {self.q} and "
                f"dq = {self.dq}, the SymbolicModel has q = {tuple(sym.q)} and dq = "
                f"{tuple(sym.dq)}. Build both with ctrlnb.arm (derive() and "
                "derive_with_mechanics()).")
        shapes = {"M": (sp.Matrix(sym.M).shape, (2, 2)), "C": (sp.Matrix(sym.C).shape, (2, 2)),
                  "N": (sp.Matrix(sym.N).shape, (2, 1))}
        wrong = [f"{name} is {got[0]} x {got[1]}, not {want[0]} x {want[1]}"
                 for name, (got, want) in shapes.items() if got != want]
        if wrong:
            raise ControlInputError(
                f"the comparison is of the two-link arm's M (2 x 2), C (2 x 2) and N (2 x 1); "
                f"in this SymbolicModel {', '.join(wrong)}. Build it with derive().")
        parameters = set(derive().params.values())
        if not (sp.Matrix(sym.M).free_symbols | sp.Matrix(sym.N).free_symbols) & parameters:
            raise ControlInputError(
                "the comparison is of the symbolic derivation, for every value of the "
                "parameters; this SymbolicModel has numbers in their place (derive().subs(arm)"
                "). Compare derive() itself: mech.agreement(derive()).")


def _reduced(a, b, angles) -> sp.Matrix:
    return (sp.Matrix(a) - sp.Matrix(b)).applyfunc(lambda e: _reduce_pythagoras(e, angles))


@lru_cache(maxsize=1)
def derive_with_mechanics() -> MechanicsModel:
    """Build the two-link arm with ``sympy.physics.mechanics`` and form its equations of motion.

    Returns
    -------
    MechanicsModel
        The mass matrix and forcing of ``LagrangesMethod``, in the symbols of :func:`derive`
        (cached: built once per process).

    Notes
    -----
    The same arm as :func:`derive` (Spong's planar elbow arm): frame A turns by q1 about the
    inertial z axis, frame B by q2 about A's; link 1's centre is at lc1 along A's x axis, the
    elbow at l1, link 2's centre lc2 further along B's x axis. Each link is a
    ``RigidBody`` with mass m_i, central moment of inertia I_i about z and potential energy
    m_i g y_i. The base motor applies tau1 to link 1; the elbow motor applies tau2 to link 2
    and -tau2 to link 1. ``LagrangesMethod`` then gives ``mass_matrix`` and ``forcing``.

    Examples
    --------
    >>> from ctrlnb.arm import derive_with_mechanics
    >>> mech = derive_with_mechanics()
    >>> mech.forcing.free_symbols >= set(mech.tau)
    True
    """
    import sympy.physics.mechanics as me  # about 0.1 s; only this check needs it

    start = time.perf_counter()
    sym = derive()
    p = sym.params
    m1, m2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "I1",
                                                       "I2", "g"))
    q1, q2 = me.dynamicsymbols("q1 q2")
    ground = me.ReferenceFrame("N")
    link1 = ground.orientnew("A", "Axis", (q1, ground.z))
    link2 = link1.orientnew("B", "Axis", (q2, link1.z))
    base = me.Point("O")
    base.set_vel(ground, 0)
    centre1 = base.locatenew("C1", lc1 * link1.x)
    elbow = base.locatenew("E", l1 * link1.x)
    centre2 = elbow.locatenew("C2", lc2 * link2.x)
    centre1.v2pt_theory(base, ground, link1)
    elbow.v2pt_theory(base, ground, link1)
    centre2.v2pt_theory(elbow, ground, link2)
    body1 = me.RigidBody("link1", centre1, link1, m1, (me.inertia(link1, 0, 0, I1), centre1))
    body2 = me.RigidBody("link2", centre2, link2, m2, (me.inertia(link2, 0, 0, I2), centre2))
    body1.potential_energy = m1 * g * centre1.pos_from(base).dot(ground.y)
    body2.potential_energy = m2 * g * centre2.pos_from(base).dot(ground.y)
    tau = sp.symbols("tau1 tau2", real=True)
    torques = {1: tau[0] - tau[1], 2: tau[1]}
    method = me.LagrangesMethod(me.Lagrangian(ground, body1, body2), [q1, q2],
                                forcelist=[(link1, torques[1] * ground.z),
                                           (link2, torques[2] * ground.z)], frame=ground)
    method.form_lagranges_equations()
    t = me.dynamicsymbols._t
    to_plain = {q1.diff(t): sym.dq[0], q2.diff(t): sym.dq[1], q1: sym.q[0], q2: sym.q[1]}
    return MechanicsModel(mass_matrix=sp.ImmutableMatrix(me.msubs(method.mass_matrix, to_plain)),
                          forcing=sp.ImmutableMatrix(me.msubs(method.forcing, to_plain)),
                          tau=tau, torques=torques, q=tuple(sym.q),
                          dq=tuple(sym.dq), seconds=time.perf_counter() - start)

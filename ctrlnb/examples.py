"""The lectures' example systems, defined once so every notebook uses the same matrices.

Each function returns fresh NumPy arrays ``(A, B)`` exactly as the MEC 560 notes write them.
A later term's example goes here too, its docstring saying where it comes from, and its poles
under a new key of :data:`LECTURE_POLES` (docs/CONVENTIONS.md, "Explorers and lecture examples").

Examples
--------
>>> from ctrlnb.examples import double_integrator
>>> A, B = double_integrator()
>>> A.tolist(), B.ravel().tolist()
([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0])
"""

from __future__ import annotations

import numpy as np

from ._calls import explains_bad_calls, nearest_name
from ._validate import finite_scalar, positive_scalar
from .errors import ControlInputError

__all__ = [
    "double_integrator",
    "spring_mass_damper",
    "smd_with_integrator",
    "smd_with_integrator_and_actuator",
    "LECTURE_POLES",
]


class UnknownExampleError(ControlInputError, KeyError):
    """A key of :data:`LECTURE_POLES` that is not there; the message names the nearest key.

    A :class:`KeyError` too, as for any dict, so ``except KeyError`` keeps working."""

    __str__ = BaseException.__str__          # KeyError's own would print the message quoted


class _LecturePoles(dict):
    """A dict whose missing key raises :class:`UnknownExampleError` with the keys it has."""

    def __missing__(self, key):
        keys = list(self)
        near = nearest_name(key, keys) if isinstance(key, str) else None
        raise UnknownExampleError(
            f"LECTURE_POLES has no example {key!r}"
            + (f"; did you mean {near!r}?" if near else ".")
            + f" Its keys are {', '.join(repr(k) for k in keys)}, e.g. "
            f"LECTURE_POLES[{keys[0]!r}].")


#: The closed-loop poles each lecture example places (name -> poles).
LECTURE_POLES = _LecturePoles({
    "regulator": (-2.0, -3.0),
    "set_point": (-2.0, -3.0),
    "integrator": (-2.0, -3.0, -4.0),
    "sinusoid": (-2.0, -3.0),
    "sinusoid_integrator": (-2.0, -3.0, -4.0),
    "saturation": (-3.0, -4.0, -2.0),
    "actuator": (-2.0, -3.0, -4.0, -10.0),
})


@explains_bad_calls
def double_integrator() -> tuple[np.ndarray, np.ndarray]:
    """The regulator example, x'' = u, with state [x, x'].

    Returns
    -------
    A : ndarray, shape (2, 2)
    B : ndarray, shape (2, 1)

    Examples
    --------
    >>> from ctrlnb.examples import double_integrator
    >>> A, B = double_integrator()
    >>> A.shape, B.shape
    ((2, 2), (2, 1))
    """
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])


@explains_bad_calls
def spring_mass_damper(k: float = 3.0, c: float = 2.0, *,
                       m: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The spring-mass-damper m x'' + c x' + k x = u, state [x, x'], input the force u.

    The notes' example is the default: m = 1, c = 2, k = 3, that is x'' + 2 x' + 3 x = u.

    Parameters
    ----------
    k : float, optional
        Spring stiffness (the notes: 3).
    c : float, optional
        Damping coefficient (the notes: 2).
    m : float, optional
        Mass, positive (the notes: 1). Keyword only: ``spring_mass_damper(5, 1, m=2)``.

    Returns
    -------
    A : ndarray, shape (2, 2)
        ``[[0, 1], [-k/m, -c/m]]``.
    B : ndarray, shape (2, 1)
        ``[[0], [1/m]]``: the force enters divided by the mass.

    Examples
    --------
    >>> from ctrlnb.examples import spring_mass_damper
    >>> A, B = spring_mass_damper()
    >>> A.tolist()
    [[0.0, 1.0], [-3.0, -2.0]]
    >>> A, B = spring_mass_damper(k=5, c=1, m=2)
    >>> A.tolist(), B.ravel().tolist()
    ([[0.0, 1.0], [-2.5, -0.5]], [0.0, 0.5])
    """
    k = finite_scalar(k, "k (the spring stiffness)")
    c = finite_scalar(c, "c (the damping)")
    m = positive_scalar(m, "m (the mass)")
    return np.array([[0.0, 1.0], [-k / m, -c / m]]), np.array([[0.0], [1.0 / m]])


@explains_bad_calls
def smd_with_integrator() -> tuple[np.ndarray, np.ndarray]:
    """The spring-mass-damper with the error integrator, state [e_I, x1, x2] (notes' In [16]).

    Examples
    --------
    >>> from ctrlnb.examples import smd_with_integrator
    >>> A, B = smd_with_integrator()
    >>> A.tolist()
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -3.0, -2.0]]
    """
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -3.0, -2.0]])
    return A, np.array([[0.0], [0.0], [1.0]])


@explains_bad_calls
def smd_with_integrator_and_actuator(k_u: float = 5.0, lecture_typo: bool = False
                                     ) -> tuple[np.ndarray, np.ndarray]:
    """The actuator-dynamics example, state [e_I, x1, x2, u] (notes' In [33]).

    Parameters
    ----------
    k_u : float, optional
        Actuator bandwidth in u' = -k_u (u - u_c) (the notes: 5).
    lecture_typo : bool, optional
        If True, reproduce the lecture's code exactly: its third row has ``-5`` where the plant
        has stiffness ``-3`` (an erratum). Default False: the consistent plant.

    Examples
    --------
    >>> from ctrlnb.examples import smd_with_integrator_and_actuator
    >>> A, B = smd_with_integrator_and_actuator()
    >>> A[2].tolist(), B.ravel().tolist()
    ([0.0, -3.0, -2.0, 1.0], [0.0, 0.0, 0.0, 5.0])
    >>> smd_with_integrator_and_actuator(lecture_typo=True)[0][2].tolist()
    [0.0, -5.0, -2.0, 1.0]
    """
    given = k_u
    try:
        k_u = float(k_u)
    except (TypeError, ValueError):
        k_u = float("nan")
    if not (np.isfinite(k_u) and k_u > 0):
        raise ControlInputError(
            f"k_u (the actuator bandwidth) must be a positive number; got {given!r}. "
            "Try k_u = 5 as in the notes."
        )
    if not isinstance(lecture_typo, bool | np.bool_):
        raise ControlInputError(f"lecture_typo is True or False; got {lecture_typo!r}.")
    stiffness = 5.0 if lecture_typo else 3.0
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0],
                  [0.0, -stiffness, -2.0, 1.0],
                  [0.0, 0.0, 0.0, -float(k_u)]])
    return A, np.array([[0.0], [0.0], [0.0], [float(k_u)]])

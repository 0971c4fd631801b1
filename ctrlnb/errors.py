"""Errors and warnings raised by ctrlnb.

Every message is written for a student: it names the argument, says what was
expected, what was given, and what to try next.
"""

from __future__ import annotations

import os
import sys
import warnings

import numpy as np

__all__ = ["ControlInputError", "ArgumentError", "NotControllableError", "IllConditionedWarning"]


class ControlInputError(ValueError):
    """An argument has the wrong shape, type or value.

    Subclasses :class:`ValueError`, so ``except ValueError`` keeps working.
    """


class ArgumentError(ControlInputError, TypeError):
    """A call names an argument the function does not have, or leaves out one it needs.

    A :class:`TypeError`, as Python's own error for such a call is, and a ControlInputError; the
    message lists the function's arguments and the nearest name to a misspelt one.

    Examples
    --------
    >>> import ctrlnb
    >>> try:
    ...     ctrlnb.steady_state_error([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], x_ref=[4, 0])
    ... except ctrlnb.ArgumentError as err:
    ...     print(str(err).split("? ")[0] + "?")
    steady_state_error(): There is no argument 'x_ref'; did you mean x_des=?
    """


class NotControllableError(ControlInputError):
    """The pair (A, B) is not controllable, so the requested poles cannot all be placed.

    Parameters
    ----------
    message : str
        The explanation shown to the user.
    modes : array_like, optional
        The eigenvalues of ``A`` that no input reaches (the uncontrollable modes; default none).

    Attributes
    ----------
    modes : numpy.ndarray
        The uncontrollable eigenvalues of ``A``.

    Examples
    --------
    >>> from ctrlnb import NotControllableError
    >>> err = NotControllableError("not controllable", modes=[-1.0])
    >>> err.modes
    array([-1.])
    """

    def __init__(self, message: str, modes=()):
        super().__init__(message)
        self.modes = np.asarray(modes)


class IllConditionedWarning(UserWarning):
    """A computation is valid but numerically fragile (for example a badly conditioned M_A)."""


class HandoutSizeWarning(UserWarning):
    """An explorer's offline control comes out larger than its size budget (``handout_bytes``):
    what it must draw (the prompts' settings, or one control at a time at 3 frames per slider)
    does not fit. The control is still built; the message says by how much and what to change."""


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


def warn(message: str, category: type[Warning] = UserWarning) -> None:
    """``warnings.warn`` pointed at the first caller outside ctrlnb: the student's cell.

    A fixed ``stacklevel`` would point inside ctrlnb whenever one ctrlnb function calls another
    (an explorer calling ``acker``), so the frames of the package are skipped instead.

    Examples
    --------
    >>> import warnings
    >>> from ctrlnb.errors import IllConditionedWarning, warn
    >>> with warnings.catch_warnings(record=True) as seen:
    ...     warnings.simplefilter("always")
    ...     warn("cond(M_A) is large", IllConditionedWarning)
    >>> seen[0].category.__name__, seen[0].filename     # this line, not errors.py
    ('IllConditionedWarning', '<doctest ctrlnb.errors.warn[2]>')
    """
    frame, level = sys._getframe(1), 2
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, category, stacklevel=level)

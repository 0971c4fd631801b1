"""Errors and warnings raised by ctrlnb.

Every message is written for a student: it names the argument, says what was
expected, what was given, and what to try next.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ControlInputError", "NotControllableError", "IllConditionedWarning"]


class ControlInputError(ValueError):
    """An argument has the wrong shape, type or value.

    Subclasses :class:`ValueError`, so ``except ValueError`` keeps working.
    """


class NotControllableError(ControlInputError):
    """The pair (A, B) is not controllable, so the requested poles cannot all be placed.

    Parameters
    ----------
    message : str
        The explanation shown to the user.
    modes : array_like
        The eigenvalues of ``A`` that no input reaches (the uncontrollable modes).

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

"""One slider explorer per notebook, built by a factory so tests and benchmarks can use it too.

Each module ``ctrlnb.explorers.<topic>`` defines ``explorer(**overrides)``, returning a
:class:`ctrlnb.widgets.Explorer`.
:data:`REGISTRY` maps a notebook's file stem to the dotted name of its factory; :func:`get`
imports it on demand (so importing ctrlnb stays fast).
"""

from __future__ import annotations

import importlib

__all__ = ["REGISTRY", "get", "start_values"]

#: notebook stem -> "module:function" of its explorer factory
REGISTRY: dict[str, str] = {
    "01-controllability": "ctrlnb.explorers.controllability:explorer",
    "02-regulator": "ctrlnb.explorers.regulator:explorer",
    "03-set-point-error": "ctrlnb.explorers.set_point:explorer",
    "04-integral-action": "ctrlnb.explorers.integral:explorer",
    "05-sinusoid-tracking": "ctrlnb.explorers.sinusoid:explorer",
    "06-actuator-saturation": "ctrlnb.explorers.saturation:explorer",
    "07-actuator-dynamics": "ctrlnb.explorers.actuator:explorer",
    "08-two-link-tracking": "ctrlnb.explorers.arm:explorer",
}


def get(stem: str):
    """Return the explorer factory for a notebook stem such as ``"02-regulator"``.

    Examples
    --------
    >>> sorted(REGISTRY)[0]
    '01-controllability'
    """
    from ..errors import ControlInputError

    try:
        target = REGISTRY[stem]
    except KeyError:
        raise ControlInputError(
            f"no explorer for notebook {stem!r}; expected one of {sorted(REGISTRY)}."
        ) from None
    module, func = target.split(":")
    return getattr(importlib.import_module(module), func)


def start_values(defaults: dict, overrides: dict) -> dict:
    """The controls' start values: ``defaults`` updated by the ``overrides`` a caller gave.

    Shared by every ``explorer(**overrides)`` factory. An unknown name is a :class:`TypeError`,
    as for any unexpected keyword argument, with the list of valid names.

    Examples
    --------
    >>> start_values({"p1": -2.0, "p2": -3.0}, {"p2": -5.0})
    {'p1': -2.0, 'p2': -5.0}
    >>> start_values({"p1": -2.0}, {"pole": -1.0})
    Traceback (most recent call last):
    ...
    TypeError: explorer() got unknown overrides ['pole']; the controls are ['p1'].
    """
    unknown = set(overrides) - set(defaults)
    if unknown:
        raise TypeError(f"explorer() got unknown overrides {sorted(unknown)}; "
                        f"the controls are {sorted(defaults)}.")
    return {**defaults, **overrides}

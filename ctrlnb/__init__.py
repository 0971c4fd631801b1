"""ctrlnb: a course companion for state-space control and manipulator trajectory tracking.

The package follows the lectures' outline, one module per concept:

- :mod:`ctrlnb.controllability` -- controllability matrix, PBH test, output controllability,
  similarity transforms;
- :mod:`ctrlnb.energy` -- the controllability Gramian and the minimum control energy;
- :mod:`ctrlnb.placement` -- pole placement (Ackermann's formula, ``place``);
- :mod:`ctrlnb.tracking` -- set-point error, integral action, actuator dynamics;
- :mod:`ctrlnb.references` -- reference signals and saturation;
- :mod:`ctrlnb.simulate` -- exact LTI and nonlinear simulation;
- :mod:`ctrlnb.discrete` -- discrete-time systems;
- :mod:`ctrlnb.frequency` -- steady-state error of a sinusoidal reference, from the
  frequency response;
- :mod:`ctrlnb.antiwindup` -- integrator windup under saturation and anti-windup;
- :mod:`ctrlnb.symbolic` -- the same formulas on sympy symbols;
- :mod:`ctrlnb.widgets` -- live slider explorers; :mod:`ctrlnb.plotting` -- their figures;
- :mod:`ctrlnb.explorers` -- one slider explorer per notebook;
- :mod:`ctrlnb.examples` -- the lectures' example systems;
- :mod:`ctrlnb.arm` -- the two-link manipulator and its tracking controllers;
- :mod:`ctrlnb.handouts` -- offline HTML handouts of the notebooks (``make handouts``).
"""

from . import examples  # noqa: F401  (the lectures' systems: ctrlnb.examples.double_integrator())
from .errors import (
    ArgumentError,
    ControlInputError,
    HandoutSizeWarning,
    IllConditionedWarning,
    NotControllableError,
)

__version__ = "0.1.0"

__all__ = ["ControlInputError", "ArgumentError", "IllConditionedWarning", "HandoutSizeWarning",
           "NotControllableError"]

# -- controllability and placement (ctrlnb.controllability, ctrlnb.placement) --
from .controllability import (  # noqa: E402
    controllable_canonical_form,
    ctrb,
    is_controllable,
    is_output_controllable,
    obsv,
    output_ctrb,
    similarity_transform,
    uncontrollable_modes,
)
from .placement import acker, closed_loop_poles, place  # noqa: E402

__all__ += [
    "ctrb", "obsv", "uncontrollable_modes", "is_controllable", "output_ctrb",
    "is_output_controllable", "similarity_transform", "controllable_canonical_form",
    "acker", "place", "closed_loop_poles",
]

# -- tracking, references, simulation, discrete time --
from .discrete import c2d, is_stable, is_stable_discrete, simulate_discrete  # noqa: E402
from .references import Reference, Sinusoid, Step, saturate, stack  # noqa: E402
from .simulate import SimResult, simulate_feedback, simulate_lti, simulate_nonlinear  # noqa: E402
from .tracking import augment_actuator, augment_integrator, steady_state_error  # noqa: E402

__all__ += [
    "steady_state_error", "augment_integrator", "augment_actuator",
    "Reference", "Step", "Sinusoid", "stack", "saturate",
    "SimResult", "simulate_lti", "simulate_feedback", "simulate_nonlinear",
    "c2d", "is_stable", "is_stable_discrete", "simulate_discrete",
]

# -- widgets and plotting (ctrlnb.widgets, ctrlnb.plotting) --
from .plotting import eigenvalue_title, plot_poles, plot_response  # noqa: E402
from .widgets import Choice, Explorer, Slider, Toggle, discrete_settings, sweep  # noqa: E402

__all__ += [
    "Explorer", "Slider", "Toggle", "Choice", "sweep", "discrete_settings",
    "eigenvalue_title", "plot_poles", "plot_response",
]

# -- the two-link arm (ctrlnb.arm), the explorers, sympy's formulas, handouts, tools --
# Not imported here (they load sympy, ipywidgets or nbconvert), but loaded on first use, so that
# `ctrlnb.symbolic.acker(...)` works after `import ctrlnb` as the docs write it; or
# `from ctrlnb.arm import TwoLinkArm, simulate, ...`, `python -m ctrlnb.handouts build/handouts`.
_ON_FIRST_USE = ("arm", "explorers", "handouts", "symbolic", "tools")


def __getattr__(name: str):
    """``ctrlnb.arm``, ``ctrlnb.explorers``, ... imported when first named (PEP 562)."""
    if name in _ON_FIRST_USE:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    message = f"module 'ctrlnb' has no attribute {name!r}"
    if not name.startswith("__"):
        from ._calls import nearest_name

        near = nearest_name(name, [*__all__, *_ON_FIRST_USE, "examples", "widgets", "plotting"])
        message += f"; did you mean ctrlnb.{near}?" if near else ""
    raise AttributeError(message)

# -- the Gramian and minimum control energy (ctrlnb.energy) --
from .energy import gramian, minimum_energy, minimum_energy_control, steer_discrete  # noqa: E402

__all__ += ["gramian", "minimum_energy", "minimum_energy_control", "steer_discrete"]

# -- sinusoidal tracking error, anti-windup (ctrlnb.frequency, ctrlnb.antiwindup) --
from .antiwindup import response_metrics, simulate_antiwindup  # noqa: E402
from .frequency import (  # noqa: E402
    error_gain,
    error_transfer_function,
    fit_sinusoid,
    sinusoid_error,
    sinusoid_response,
)

__all__ += [
    "simulate_antiwindup", "response_metrics",
    "sinusoid_error", "error_gain", "error_transfer_function", "sinusoid_response",
    "fit_sinusoid",
]

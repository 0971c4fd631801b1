"""ctrlnb: a course companion for state-space control and manipulator trajectory tracking.

The package follows the lectures' outline, one module per concept:

- :mod:`ctrlnb.controllability` -- controllability matrix, PBH test, output controllability,
  similarity transforms;
- :mod:`ctrlnb.placement` -- pole placement (Ackermann's formula, ``place``);
- :mod:`ctrlnb.tracking` -- set-point error, integral action, actuator dynamics;
- :mod:`ctrlnb.references` -- reference signals and saturation;
- :mod:`ctrlnb.simulate` -- exact LTI and nonlinear simulation;
- :mod:`ctrlnb.discrete` -- discrete-time systems;
- :mod:`ctrlnb.symbolic` -- the same formulas on sympy symbols;
- :mod:`ctrlnb.widgets` -- live slider explorers;
- :mod:`ctrlnb.arm` -- the two-link manipulator and its tracking controllers.
"""

from .errors import ControlInputError, IllConditionedWarning, NotControllableError

__version__ = "0.1.0"

__all__ = ["ControlInputError", "IllConditionedWarning", "NotControllableError"]

# -- controllability and placement (ctrlnb.controllability, ctrlnb.placement) --

# -- tracking, references, simulation, discrete time --

"""The two-link manipulator and its trajectory-tracking controllers (RBE502; Spong ch. 8).

- :mod:`ctrlnb.arm.model` -- :class:`TwoLinkArm`, M(q), C(q, q'), N(q) from one sympy derivation;
- :mod:`ctrlnb.arm.mechanics` -- the same equations from ``sympy.physics.mechanics``, to check it;
- :mod:`ctrlnb.arm.controllers` -- computed torque (PD / PID), Slotine-Li, passivity-based;
- :mod:`ctrlnb.arm.simulation` -- fast closed-loop simulation, V(t), model-mismatch tables;
- :mod:`ctrlnb.arm.references` -- joint sinusoids, quintic point-to-point moves, set points;
- :mod:`ctrlnb.arm.plotting` -- tracking plots, V(t), the arm drawn and animated.

Examples
--------
>>> import numpy as np
>>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, slotine_li, simulate
>>> arm = TwoLinkArm()
>>> res = simulate(arm, slotine_li(arm, Lambda=5, Kd=20), JointSinusoid(),
...                np.linspace(0, 3, 301), q0=[0.3, 0.0], dq0=[0.0, 0.0])
>>> bool(np.all(np.diff(res.V) <= 1e-9))
True
"""

from .controllers import (
    Controller,
    UnstableGainsWarning,
    computed_torque,
    computed_torque_law,
    passivity_based,
    passivity_based_law,
    pid_error_dynamics,
    routh_column,
    slotine_li,
    slotine_li_law,
)
from .mechanics import Agreement, MechanicsModel, derive_with_mechanics
from .model import SymbolicModel, TwoLinkArm, derivation_time, derive
from .references import Hold, JointSinusoid, Quintic
from .simulation import ArmSimResult, compare_under_payload, simulate, table_markdown

__all__ = [
    "TwoLinkArm", "SymbolicModel", "derive", "derivation_time",
    "derive_with_mechanics", "MechanicsModel", "Agreement",
    "Controller", "computed_torque", "slotine_li", "passivity_based",
    "computed_torque_law", "slotine_li_law", "passivity_based_law",
    "pid_error_dynamics", "routh_column", "UnstableGainsWarning",
    "JointSinusoid", "Quintic", "Hold",
    "ArmSimResult", "simulate", "compare_under_payload", "table_markdown",
]

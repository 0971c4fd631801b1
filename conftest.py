"""pytest's root configuration: notebook kernels (nbval, the browser tests' JupyterLab) import
this checkout's ctrlnb, whatever the virtual environment's editable install points at (as
:func:`ctrlnb.tools.kernel_env` does for the tools). It does not import ctrlnb itself, so that a
broken package fails in its tests, not here."""

import os
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
_REST = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p != _HERE]
os.environ["PYTHONPATH"] = os.pathsep.join([_HERE, *_REST])

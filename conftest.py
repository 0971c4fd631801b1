"""pytest's root configuration: notebook kernels (nbval, the browser tests' JupyterLab) import
this checkout's ctrlnb, whatever the virtual environment's editable install points at
(:func:`ctrlnb.tools.kernel_env`)."""

import os

from ctrlnb.tools import kernel_env

os.environ["PYTHONPATH"] = kernel_env()["PYTHONPATH"]

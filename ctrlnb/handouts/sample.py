"""A two-notebook sample course exercising everything a handout page must do.

The tests build handouts from it (fast, independent of the course's own notebooks) and it shows
the conventions in one place: the navigation header, display math, an erratum in both the
Markdown and the HTML form, a plain matplotlib figure, a matplotlib ``to_jshtml`` animation and
a :class:`ctrlnb.widgets.Explorer`.

Examples
--------
>>> import tempfile
>>> paths = write_sample_notebooks(tempfile.mkdtemp())
>>> [p.name for p in paths]
['01-sample-math.ipynb', '02-sample-explorer.ipynb']
"""

from __future__ import annotations

from pathlib import Path

import nbformat

__all__ = ["SAMPLE_ERRATA", "write_sample_notebooks"]

#: (page, anchor) of each erratum the sample marks.
SAMPLE_ERRATA = (
    ("01-sample-math.html", "erratum-1-1"),
    ("02-sample-explorer.html", "erratum-2-1"),
)

_KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}

_MATH_HEADER = """\
# 01 · Sample: mathematics, figures and an animation

[index](00-index.ipynb) | [next: the explorer →](02-sample-explorer.ipynb)

This sample checks that a handout typesets the mathematics offline. It has more sentences.

The closed loop $\\dot x = (A - BK)x$ with

$$
A = \\begin{bmatrix} 0 & 1 \\\\ 0 & 0 \\end{bmatrix}, \\qquad
B = \\begin{bmatrix} 0 \\\\ 1 \\end{bmatrix}, \\qquad K = \\begin{bmatrix} 6 & 5 \\end{bmatrix}.
$$

\\begin{equation}
\\det(sI - A + BK) = s^2 + 5 s + 6
\\end{equation}
"""

_MATH_ERRATUM = """\
> **Erratum 1.1 — Discrete-time stability.** The notes test the wrong quantity.
> *Notes:* $x[k+1] = A x[k]$ is stable when $\\mathrm{Re}\\,\\lambda_i < 0$.
> *Correct:* it is stable when $|\\lambda_i| < 1$ for every eigenvalue.
"""

_PLOT = """\
import numpy as np
import matplotlib.pyplot as plt
%matplotlib inline
t = np.linspace(0, 5, 101)
plt.figure(figsize=(4, 2.5))
plt.plot(t, np.exp(-2 * t) * 3 - 2 * np.exp(-3 * t));
"""

_ANIMATION = """\
from IPython.display import HTML
from matplotlib.animation import FuncAnimation

fig, ax = plt.subplots(figsize=(3, 2), dpi=50)
(line,) = ax.plot([], [])
ax.set_xlim(0, 5)
ax.set_ylim(-1, 1)
anim = FuncAnimation(fig, lambda k: line.set_data(t[: 20 * k + 2], np.sin(3 * t[: 20 * k + 2])),
                     frames=5, interval=100)
plt.close(fig)
HTML(anim.to_jshtml())
"""

_EXPLORER_HEADER = """\
# 02 · Sample: an explorer

[← previous](01-sample-math.ipynb) | [index](../README.md)

Moving the slider swaps the figure, even offline.

<div class="erratum"><strong>Erratum 2.1 — The input term.</strong>
<em>Notes:</em> $\\hat x' = P A P^{-1} \\hat x$.<br>
<em>Correct:</em> $\\hat x' = P A P^{-1} \\hat x + P B u$.</div>
"""

_EXPLORER = """\
import numpy as np
from ctrlnb.widgets import Explorer, Slider, Toggle

t = np.linspace(0, 5, 101)

def compute(a, damped):
    return {"y": np.exp(-t if damped else 0 * t) * np.sin(a * t)}

def setup(fig):
    ax = fig.add_subplot()
    (line,) = ax.plot(t, 0 * t)
    ax.set_ylim(-1.1, 1.1)
    return {"line": line}

def update(artists, data):
    artists["line"].set_ydata(data["y"])

Explorer(compute, setup, update, [Slider("a", 0.5, 4.0, 1.0, step=0.5), Toggle("damped", True)],
         figsize=(4, 2.5), handout_frames=4, title="Sample explorer")
"""


def write_sample_notebooks(folder: str | Path) -> list[Path]:
    """Write the sample notebooks (unexecuted) into ``folder`` and return their paths.

    Parameters
    ----------
    folder : path
        Created if missing.

    Returns
    -------
    list of pathlib.Path
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    v4 = nbformat.v4
    notebooks = {
        "01-sample-math.ipynb": [
            v4.new_markdown_cell(_MATH_HEADER), v4.new_code_cell(_PLOT),
            v4.new_markdown_cell(_MATH_ERRATUM), v4.new_code_cell("print(abs(-0.5) < 1)"),
            v4.new_code_cell(_ANIMATION),
        ],
        "02-sample-explorer.ipynb": [
            v4.new_markdown_cell(_EXPLORER_HEADER), v4.new_code_cell(_EXPLORER),
        ],
    }
    paths = []
    for name, cells in notebooks.items():
        nb = v4.new_notebook(cells=cells, metadata={"kernelspec": dict(_KERNELSPEC)})
        path = folder / name
        nbformat.write(nb, path)
        paths.append(path)
    return paths

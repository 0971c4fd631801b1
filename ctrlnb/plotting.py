"""Plotting helpers every state-space notebook needs: responses, poles, lecture-style titles.

Two kinds of helper:

- for :class:`ctrlnb.widgets.Explorer` figures, artists created once and updated in place:
  :func:`response_layout` (states, control and poles axes) with :func:`update_response`,
  :class:`PolesArtist` (``set_poles``), and :func:`rescale` for lines whose data changed;
- for static figures, the lectures' MATLAB plots: :func:`plot_response`
  (``subplot(2,1,1)`` states, ``subplot(2,1,2)`` control, eigenvalues in the title, as
  :func:`eigenvalue_title` formats them) and :func:`plot_poles`.

Every helper takes the axes (or figure) to draw on and returns it or the artists it made.
Nothing here sets rcParams or calls ``plt.show()``; pyplot is imported only by the static
helpers when they have to create a figure.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from ._calls import explains_bad_calls
from ._spectrum import merge_repeated
from ._validate import (
    _shape_text,
    figure_size,
    finite_scalar,
    holds_text,
    ndim,
    real_array,
    refuse_text,
    whole_number,
)
from .errors import ControlInputError

__all__ = [
    "format_eigenvalue",
    "eigenvalue_title",
    "PolesArtist",
    "info_box",
    "plot_poles",
    "rescale",
    "response_layout",
    "update_response",
    "plot_response",
    "short_ticks",
    "value_text",
    "legend_band",
    "LEGEND_BAND",
]

UNSTABLE_COLOR = "#c62828"
_GUIDE = {"color": "0.55", "linewidth": 0.8, "zorder": 0}
_LEGEND_PLACES = ("best", "upper right", "upper left", "lower left", "lower right", "right",
                  "center left", "center right", "lower center", "upper center", "center",
                  "outside", "row", "band")


def _legend(ax, where: str, **kwargs):
    """Draw ``ax``'s legend at ``where``: a matplotlib location, ``"outside"`` (right of the
    axes, level with its top, for curves that fill the whole axes, like a sinusoid) or
    ``"row"`` (every entry side by side in one row, placed off the curves at each draw: a thin
    strip is free where three rows found no corner, as in 01's carts) or ``"band"`` (that row at
    the upper right, in the band :func:`legend_band` keeps free: 03's and 04's explorers)."""
    if where == "outside":
        return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                         **kwargs)
    if where in ("row", "band"):
        entries = len(ax.get_legend_handles_labels()[0])
        return ax.legend(loc="best" if where == "row" else "upper right", ncol=max(entries, 1),
                         handlelength=1.5, columnspacing=1.0, borderaxespad=0.3, **kwargs)
    return ax.legend(loc=where, **kwargs)


#: The top fraction of an axes that :func:`legend_band` keeps free of curves for the legend.
LEGEND_BAND = 0.2


@explains_bad_calls
def legend_band(lo: float, hi: float, band: float = LEGEND_BAND) -> tuple[float, float]:
    """y limits that show ``lo`` .. ``hi`` in the lower ``1 - band`` of an axes and leave its
    top ``band`` free for a legend.

    Where the curves can fill the whole axes at some slider value (a response diverging
    across it, a torque pinned at both limits), ``loc="best"`` finds no free place and covers
    a curve; a legend at ``"upper right"`` above these limits covers none, whatever the
    curves do, if it is one row (``legend="band"`` of :func:`response_layout`, or
    ``ax.legend(loc="upper right", ncol=<its entries>)``): a legend of two or three rows is
    taller than the band. A vertical marker across the axes should stop at ``1 - band``
    (``ax.axvline(t, ymax=1 - band)``).

    Parameters
    ----------
    lo, hi : float
        The y range the curves need (their limits with margins), ``lo < hi``.
    band : float, default 0.2
        The fraction of the axes' height kept free, in (0, 1); one row of small legend
        entries takes about 0.15 of a 2-inch axes.

    Returns
    -------
    tuple of float
        ``(lo, top)`` for ``ax.set_ylim``.

    Examples
    --------
    >>> from ctrlnb.plotting import legend_band
    >>> legend_band(0.0, 4.0)                  # 0 .. 4 fill the lower 80 % of 0 .. 5
    (0.0, 5.0)
    >>> legend_band(-1.0, 1.0, band=0.5)
    (-1.0, 3.0)
    """
    lo = finite_scalar(lo, "legend_band: lo (the curves' lowest y)")
    hi = finite_scalar(hi, "legend_band: hi (the curves' highest y)")
    band = finite_scalar(band, "legend_band: band (a fraction of the axes' height)")
    if not hi > lo:
        lo_text, hi_text = ((f"{lo:g}", f"{hi:g}") if f"{lo:g}" != f"{hi:g}" or lo == hi
                            else (repr(lo), repr(hi)))      # 1.0000001 and 1 are not "1, 1"
        raise ControlInputError(f"legend_band: hi must be above lo; got lo={lo_text}, "
                                f"hi={hi_text}. "
                                f"Pass the limits in order, e.g. legend_band(*ax.get_ylim()), "
                                f"and widen a flat range first (a band of nothing is nothing).")
    if not 0.0 < band < 1.0:
        raise ControlInputError(f"legend_band: band must be a fraction of the axes' height "
                                f"between 0 and 1; got {band:g}. Try 0.2.")
    top = hi + band / (1.0 - band) * (hi - lo)
    if not np.isfinite(top):
        raise ControlInputError(f"legend_band: the range lo={lo:g} .. hi={hi:g} is too wide "
                                "to add a band above it in floating point; the curves' limits "
                                "should be finite numbers of a plottable size.")
    return lo, top


def _check_legend(where, caller: str) -> str:
    if not isinstance(where, str) or where not in _LEGEND_PLACES:
        raise ControlInputError(
            f"{caller}: legend must be one of {', '.join(map(repr, _LEGEND_PLACES))}; got "
            f"{where!r}. Use 'outside' when the curves fill the axes (e.g. a sinusoid).")
    return where


# --------------------------------------------------------------------------- titles


@explains_bad_calls
def format_eigenvalue(z, digits: int = 4, imag_unit: str = "i") -> str:
    """Format a number the way MATLAB's ``num2str`` shows an eigenvalue.

    Parameters
    ----------
    z : complex or float
    digits : int, default 4
        Decimals kept (trailing zeros dropped). A real or imaginary part that these decimals
        would round to 0 is kept, to two significant digits, when it is more than rounding
        noise (above 1e-9 max(|z|, 1)): the real part's sign says whether the pole is stable,
        and a small complex pair stays complex.
    imag_unit : str, default "i"
        Written after the imaginary part (MATLAB writes ``i``).

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.plotting import format_eigenvalue
    >>> [format_eigenvalue(z) for z in (-2.0000000001, -1 + 2j, -0.5 - 1.25j)]
    ['-2', '-1+2i', '-0.5-1.25i']
    >>> format_eigenvalue(np.sqrt(2))
    '1.4142'
    >>> format_eigenvalue(0.00122 + 2.28j, digits=2), format_eigenvalue(1e-17 + 2j)
    ('0.0012+2.28i', '2i')
    >>> format_eigenvalue(0.003 - 0.004j, digits=2)
    '0.003-0.004i'
    """
    try:
        z = complex(z)
    except (TypeError, ValueError):
        raise ControlInputError(f"format_eigenvalue: z must be a number; got {z!r}.") from None
    digits = whole_number(digits, "digits (decimals kept)", maximum=17)
    noise = _NOISE * max(abs(z), 1.0)
    re_text, im_text = _part(z.real, digits, noise), _part(abs(z.imag), digits, noise)
    if im_text == "0":
        return re_text
    sign = "-" if z.imag < 0 else "+"
    mag = "" if im_text == "1" else im_text
    if re_text == "0":
        return f"{'-' if z.imag < 0 else ''}{mag}{imag_unit}"
    return f"{re_text}{sign}{mag}{imag_unit}"


def _part(x: float, digits: int, noise: float) -> str:
    """One part of an eigenvalue: ``digits`` decimals, or two significant digits when those
    would round it to 0 and it is more than ``noise`` (a sign that decides stability, or the
    imaginary part of a small complex pair)."""
    v = _tidy(x, digits)
    if v == 0 and abs(x) > noise:
        return f"{x:.2g}"
    return _num(v)


#: a part below _NOISE max(|z|, 1) is rounding noise: format_eigenvalue drops it. Repeated
#: poles, whose computed copies spread by eps^(1/k), are merged before (eigenvalue_title), so
#: this is the noise of simple eigenvalues: a real part of 5e-7 beside +-i is a real one
#: (an unstable loop), and is written
_NOISE = 1e-9


def _tidy(x: float, digits: int) -> float:
    v = round(float(x), digits)
    return 0.0 if v == 0 else v


def _num(x: float) -> str:
    if np.isinf(x):                          # "inf" beside an i would read "infi"
        return "\N{INFINITY}" if x > 0 else "-\N{INFINITY}"
    if not np.isfinite(x):
        return str(x)
    return f"{x:.12g}"


@explains_bad_calls
def eigenvalue_title(poles, symbol: str = r"$\lambda_A$", digits: int = 4) -> str:
    """The lecture's title, ``lambda_A are -2 and -3``, for a set of closed-loop eigenvalues.

    The MATLAB code of the notes writes ``title(['\\lambda_As are ' num2str(d(1,1)) ' and '
    num2str(d(2,2))])``; this is the same sentence for any number of eigenvalues
    ("-2, -3 and -4"), in the given order.

    Parameters
    ----------
    poles : array_like
        The eigenvalues (e.g. ``np.linalg.eigvals(A - B @ K)``).
    symbol : str, default ``"$\\lambda_A$"``
        The name written first (matplotlib renders the ``$...$`` as a Greek lambda); use
        ``"lambda_A"`` for plain text.
    digits : int, default 4
        Decimals kept in each eigenvalue.

    Returns
    -------
    str
        ``"<symbol> are <eigenvalues>"`` (``"is"`` for one eigenvalue).

    Examples
    --------
    >>> from ctrlnb import eigenvalue_title
    >>> eigenvalue_title([-2, -3], symbol="lambda_A")
    'lambda_A are -2 and -3'
    >>> eigenvalue_title([-2, -3, -4])
    '$\\\\lambda_A$ are -2, -3 and -4'
    >>> eigenvalue_title([-1 + 1j, -1 - 1j], symbol="poles")
    'poles are -1+i and -1-i'
    """
    if not isinstance(symbol, str):
        raise ControlInputError(f"eigenvalue_title: symbol is the text before 'are', e.g. "
                                f"symbol='$\\lambda$'; got {symbol!r:.40}.")
    values = _given_poles(poles, "eigenvalue_title")
    if values.size == 0:
        raise ControlInputError("eigenvalue_title: poles is empty; give at least one "
                                "eigenvalue, e.g. np.linalg.eigvals(A - B @ K).")
    words = [format_eigenvalue(z, digits) for z in _merged(values)]
    if len(words) == 1:
        return f"{symbol} is {words[0]}"
    return f"{symbol} are {', '.join(words[:-1])} and {words[-1]}"


# --------------------------------------------------------------------------- poles


def _pole_array(poles, caller: str) -> np.ndarray:
    """``poles`` as a flat complex array (one row or column too, as acker and place take
    them), or ControlInputError for None, text or True/False (which ``complex()`` would read
    as numbers), a matrix (whose entries are not its eigenvalues) and anything else that is
    not numbers."""
    values = None
    if poles is not None and not holds_text(poles) and ndim(poles, f"{caller}: poles") > 1 \
            and not (np.ndim(poles) == 2 and min(np.shape(poles)) == 1):   # a row or column:
        shape = np.shape(poles)                                          # read flat, as acker
        if len(shape) == 2:
            given = (f"a matrix of shape {_shape_text(shape)}, whose entries are not its "
                     "eigenvalues. Pass the matrix's eigenvalues instead, np.linalg.eigvals(M)")
        else:
            given = f"an array of shape {_shape_text(shape)}. Give one flat list"
        raise ControlInputError(
            f"{caller} takes the eigenvalues (poles, a flat list), e.g. "
            f"np.linalg.eigvals(A - B @ K), not the matrix; got {given}.")
    if poles is not None and not holds_text(poles):
        try:
            values = np.atleast_1d(np.asarray(poles, dtype=complex)).ravel()
        except (TypeError, ValueError):
            pass
    if values is None:
        raise ControlInputError(f"{caller}: poles must be numbers (the eigenvalues); "
                                f"got {poles!r:.60}. Try np.linalg.eigvals(A - B @ K).")
    return values


def _merged(z: np.ndarray) -> np.ndarray:
    """``z`` with each numerically repeated eigenvalue written as its copies' mean
    (:func:`ctrlnb._spectrum.merge_repeated`): a triple pole placed at -2 comes back from
    LAPACK as -2-1.6e-05i, -2+1.6e-05i and -1.99998, which a title or a plot would show as
    three different poles. Infinite ones are kept as they are."""
    z = np.asarray(z, dtype=complex).copy()
    finite = np.isfinite(z)
    if np.count_nonzero(finite) > 1:
        with np.errstate(over="ignore", invalid="ignore"):   # poles near 1.8e308: apart
            z[finite] = merge_repeated(z[finite])
    return z


def _given_poles(poles, caller: str) -> np.ndarray:
    """:func:`_pole_array` for poles a caller typed: NaN is refused (an eigenvalue never is
    NaN; it comes from a failed computation upstream). Infinity is kept: a title writes the
    infinity sign, and a pole plot leaves it out and says "(some off scale)"."""
    values = _pole_array(poles, caller)
    if np.any(np.isnan(values)):
        raise ControlInputError(f"{caller}: poles contain NaN ({values.tolist()}); an eigenvalue "
                                "is never NaN, so check the computation that produced them.")
    return values


#: a pole this close (relative to max(|pole|, 1)) to the stability boundary is drawn as on it
_ON_BOUNDARY = 1e-12

_FAR = 1e300  # poles further out (in Re or Im) are drawn at this edge: limits stay finite


def _on_scale(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The real and imaginary parts of ``z`` clipped to +-_FAR, as drawn."""
    return np.clip(z.real, -_FAR, _FAR), np.clip(z.imag, -_FAR, _FAR)


#: Poles closer than this, relative to max(1, |pole|), are one marker labelled with their
#: number: a placed double pole comes back split by rounding (about sqrt(eps) |pole|, a triple
#: one by about eps^(1/3) |pole| = 6e-6 |pole|), and no plot could show them apart.
_SAME_POLE = 1e-4


def _groups(z: np.ndarray) -> list[list]:
    """Poles that one marker shows, grouped: [first pole, how many, their indices in ``z``]."""
    groups: list[list] = []
    for k, p in enumerate(z):
        for g in groups:
            if abs(p - g[0]) <= _SAME_POLE * max(1.0, abs(g[0])):
                g[1] += 1
                g[2].append(k)
                break
        else:
            groups.append([p, 1, [k]])
    return groups


#: A pole more than this many times further from the origin than every pole nearer to it (and
#: than 1) is "far": the continuous-time view is fitted to the nearer poles and the far one is
#: drawn at the view's edge with its value. Otherwise a fast actuator's pole (notebook 07: -36
#: at K_u = 12, -165 at K_u = 50) squeezes the design poles at -2 ... -3 into one marker. The
#: pole sliders of notebooks 02-05 span at most 10 times (-10 ... -1, with the floor at 1), so
#: their poles are always drawn to scale.
_SPREAD = 12.0


def _far(z: np.ndarray) -> np.ndarray:
    """Mask of the far poles of ``z`` (see ``_SPREAD``): those beyond the first jump, in the
    sorted distances from the origin, by more than ``_SPREAD`` times."""
    far = np.zeros(z.size, dtype=bool)
    radius = np.hypot(*_on_scale(z))
    order = np.argsort(radius)
    for k in range(z.size - 1):
        if radius[order[k + 1]] > _SPREAD * max(float(radius[order[k]]), 1.0):
            far[order[k + 1:]] = True
            break
    return far


class PolesArtist:
    """Poles in the complex plane, drawn once and moved in place with :meth:`set_poles`.

    Draws the stability boundary (the imaginary axis, or the unit circle when
    ``discrete=True``) and a scatter of the poles; poles outside the stable region are
    drawn in red. Poles that one marker would hide (a double pole, within rounding) get their
    number next to it, "x2". In continuous time, a pole more than 12 times further out than all
    the poles nearer the origin (a fast actuator's, say) does not squeeze them into one dot: the
    view fits the near poles, and the far one is drawn at the view's edge as a triangle pointing
    its way, labelled with its value, "<- -165.25 (off scale)".

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    poles : array_like, optional
        The initial poles.
    discrete : bool, default False
        Discrete time: stable means ``|z| < 1`` and the unit circle is drawn.
    marker : str, default "x"
    color : color, default "C0"
        Colour of the stable poles.
    size : float, default 64
        Marker area (points^2).
    label : str, optional
        Legend label of the scatter.
    autoscale : bool, default True
        Fit the limits to the poles on every :meth:`set_poles` (keeping the boundary and
        the origin in view).
    title : str, optional
        Axes title; default "closed-loop poles". A pole further than 1e300 from the axes
        (a diverged computation) is drawn at that edge and "(some off scale)" is added.

    Attributes
    ----------
    ax : matplotlib.axes.Axes
    scatter : matplotlib.collections.PathCollection
    poles : numpy.ndarray
        The poles last set (complex).
    multiplicity, far_labels : list of matplotlib.text.Annotation
        The "x2" labels and the far poles' labels (only the visible ones are in use).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.plotting import PolesArtist
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> art = PolesArtist(ax, [-2, -3])
    >>> art.set_poles([-1 + 2j, -1 - 2j, 0.5])
    >>> print(np.asarray(art.scatter.get_offsets()))
    [[-1.   2. ]
     [-1.  -2. ]
     [ 0.5  0. ]]
    >>> art.unstable().tolist()
    [False, False, True]
    >>> art.set_poles([-3.0, -3.0 + 1e-8, -1.0])         # a double pole, split by rounding
    >>> [t.get_text() for t in art.multiplicity if t.get_visible()]
    ['×2']
    >>> art.set_poles([-165.25, -2.5 + 1.5j, -2.5 - 1.5j])     # a fast actuator's pole
    >>> [t.get_text() for t in art.far_labels if t.get_visible()], bool(ax.get_xlim()[0] > -4)
    (['← -165.25 (off scale)'], True)
    """

    @explains_bad_calls
    def __init__(self, ax, poles=(), *, discrete: bool = False, marker: str = "x",
                 color="C0", size: float = 64, label: str | None = None,
                 autoscale: bool = True, title: str | None = "closed-loop poles"):
        self.ax = ax
        self.discrete = bool(discrete)
        self.autoscale = bool(autoscale)
        self.color = color
        ax.axhline(0.0, **_GUIDE)
        if self.discrete:
            theta = np.linspace(0.0, 2.0 * np.pi, 181)
            ax.plot(np.cos(theta), np.sin(theta), linestyle="--", **_GUIDE)
            ax.set_aspect("equal", adjustable="datalim")
        else:
            ax.axvline(0.0, linestyle="--", **_GUIDE)
        self.scatter = ax.scatter([], [], marker=marker, s=size, color=color, label=label,
                                  zorder=3, linewidths=2.0)
        ax.set_xlabel("Re")
        ax.set_ylabel("Im")
        if title:
            ax.set_title(title)
        self._title, self._off_scale = title or "", False
        self._marker, self._far_drawn = self.scatter.get_paths()[0], False
        self.multiplicity: list = []        # "x2" labels, made as needed and then reused
        self.far_labels: list = []          # "<- -165.25 (off scale)" labels, likewise
        self.poles = np.zeros(0, dtype=complex)
        self.set_poles(poles)

    def unstable(self) -> np.ndarray:
        """Boolean mask of the poles outside the stable region (``Re >= 0`` or ``|z| >= 1``),
        or on its boundary to within rounding (a pair placed at +-i comes back with real parts
        of +-2e-16, which must not decide its colour)."""
        rounding = _ON_BOUNDARY * np.maximum(np.abs(self.poles), 1.0)
        if self.discrete:
            return np.abs(self.poles) >= 1.0 - rounding
        return self.poles.real >= -rounding

    def set_poles(self, poles) -> None:
        """Move the markers to ``poles`` (any number of them; non-finite ones are skipped).

        Raises
        ------
        ControlInputError
            If ``poles`` is not numbers (text, None, ...).
        """
        z = _pole_array(poles, "PolesArtist.set_poles")
        infinite = not np.all(np.isfinite(z))   # left out of the plot, and said so
        z = _merged(z[np.isfinite(z)])
        self.poles = z
        re, im = _on_scale(z)
        off_scale = bool(np.any(re != z.real) or np.any(im != z.imag) or infinite)
        if off_scale != self._off_scale:
            self._off_scale = off_scale
            self.ax.set_title(f"{self._title} (some off scale)".lstrip() if off_scale
                              else self._title)
        far = _far(z) if self.autoscale and not self.discrete else np.zeros(z.size, dtype=bool)
        if self.autoscale:
            self._fit(~far)
        x, y = re.copy(), im.copy()
        if far.any():                           # at the edge of the view fitted to the others
            (x0, x1), (y0, y1) = self.ax.get_xlim(), self.ax.get_ylim()
            inset_x, inset_y = 0.04 * (x1 - x0), 0.06 * (y1 - y0)
            x[far] = np.clip(re[far], x0 + inset_x, x1 - inset_x)
            y[far] = np.clip(im[far], y0 + inset_y, y1 - inset_y)
        self.scatter.set_offsets(np.column_stack([x, y]) if z.size else np.zeros((0, 2)))
        if far.any() or self._far_drawn:        # a triangle pointing the way a far pole lies
            self._far_drawn = bool(far.any())
            self.scatter.set_paths([_pointer(re[k], im[k], x[k], y[k]) if far[k]
                                    else self._marker for k in range(z.size)]
                                   if self._far_drawn else [self._marker])
        if z.size:
            colors = np.where(self.unstable(), UNSTABLE_COLOR, None)
            self.scatter.set_color([c if c is not None else self.color for c in colors])
        groups = _groups(re + 1j * im)          # as drawn: no overflow in the differences
        self._label(self.multiplicity, [
            ((x[g[2][0]], y[g[2][0]]), f"\N{MULTIPLICATION SIGN}{g[1]}", "left", (5, 4))
            for g in groups if g[1] > 1 and not far[g[2][0]]], self._new_label)
        far_wanted, seen = [], {}
        for g in groups:
            if far[g[2][0]]:
                xy, text, ha, (ox, oy) = _far_label(z[g[2][0]], g[1], (x[g[2][0]], y[g[2][0]]),
                                                    (re[g[2][0]], im[g[2][0]]))
                stacked = seen[xy] = seen.get(xy, -1) + 1   # -200 and -300 share one edge point
                far_wanted.append((xy, text, ha, (ox, oy - 11 * stacked)))
        self._label(self.far_labels, far_wanted, self._new_label)

    def _new_label(self):
        return self.ax.annotate("", (0.0, 0.0), xytext=(0, 0), textcoords="offset points",
                                fontsize="small", va="bottom", zorder=4, annotation_clip=False)

    @staticmethod
    def _label(pool: list, wanted: list, new) -> None:
        """Show ``wanted`` labels ((x, y), text, ha, offset) with the annotations of ``pool``,
        making more as needed and hiding the rest."""
        while len(pool) < len(wanted):
            pool.append(new())
        for k, label in enumerate(pool):
            if k < len(wanted):
                xy, text, ha, offset = wanted[k]
                label.xy = xy
                label.set_text(text)
                label.set_ha(ha)
                label.xyann = offset
                label.set_visible(True)
            elif label.get_visible():
                label.set_visible(False)

    def _fit(self, shown: np.ndarray) -> None:
        """Fit the limits to the poles of mask ``shown``, the origin and the boundary."""
        re, im = _on_scale(self.poles[shown])
        re = np.concatenate([re, [0.0], [-1.1, 1.1] if self.discrete else []])
        im = np.concatenate([np.abs(im), [1.1] if self.discrete else []])
        lo, hi = float(re.min()), float(re.max())
        span = max(hi - lo, float(im.max()) * 2 if im.size else 0.0, 1.0)
        pad = 0.15 * span
        half = max(float(im.max()) if im.size else 0.0, 0.25 * span) + pad
        self.ax.set_xlim(lo - pad, hi + pad)
        self.ax.set_ylim(-half, half)


def _direction(true: tuple, drawn: tuple) -> str:
    """Which way a far pole drawn at ``drawn`` lies: "<", ">", "^" or "v" (a marker name), along
    the coordinate it was moved further in (0.5+100i, held in by the view's inset on the
    right, lies up, not right)."""
    dx, dy = true[0] - drawn[0], true[1] - drawn[1]
    if abs(dx) >= abs(dy) and dx != 0:
        return "<" if dx < 0 else ">"
    return "^" if dy > 0 else "v"


def _pointer(re: float, im: float, x: float, y: float):
    """The marker path of a far pole at (re, im) drawn at (x, y): a triangle pointing at it."""
    from matplotlib.markers import MarkerStyle

    style = MarkerStyle(_direction((re, im), (x, y)))
    return style.get_path().transformed(style.get_transform())


_ARROWS = {"<": "\N{LEFTWARDS ARROW}", ">": "\N{RIGHTWARDS ARROW}",
           "^": "\N{UPWARDS ARROW}", "v": "\N{DOWNWARDS ARROW}"}


def _far_label(pole: complex, count: int, drawn: tuple, true: tuple) -> tuple:
    """The label of a far pole drawn at ``drawn`` instead of ``true``: (xy, text, ha, offset),
    an arrow pointing the way the pole lies, its value and, for a group, "x2"."""
    value = format_eigenvalue(pole, 2) + (f" \N{MULTIPLICATION SIGN}{count}" if count > 1
                                          else "") + " (off scale)"
    way = _direction(true, drawn)
    if way == ">":
        return drawn, f"{value} {_ARROWS[way]}", "right", (-7, 4)
    return drawn, f"{_ARROWS[way]} {value}", "left", (7, -12 if way == "^" else 4)


@explains_bad_calls
def info_box(ax, x: float = 0.98, y: float = 0.92, *, ha: str = "right", va: str = "top"):
    """An empty text box in axes coordinates, for numbers an explorer updates with ``set_text``.

    Every explorer uses the same look (small text on a translucent white box, hanging from
    ``y``, or standing on it with ``va="bottom"``), so the figures of the course read alike.
    Put it where the curves are not (look at the PNG at the default and at the sliders' ends).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x, y : float, optional
        Position of the box's anchor in axes coordinates (0..1).
    ha : {"right", "left", "center"}, optional
        Which side of the box sits at ``x``.
    va : {"top", "bottom"}, optional
        Which edge of the box sits at ``y``.

    Returns
    -------
    matplotlib.text.Text

    Examples
    --------
    >>> from ctrlnb.plotting import info_box
    >>> from matplotlib.figure import Figure
    >>> box = info_box(Figure().add_subplot(), 0.02, ha="left")
    >>> box.set_text("peak |u| = 3.6"); box.get_text(), box.get_ha()
    ('peak |u| = 3.6', 'left')
    """
    return ax.text(x, y, "", transform=ax.transAxes, ha=ha, va=va, fontsize="small",
                   bbox={"fc": "white", "ec": "0.7", "alpha": 0.85})


def plot_poles(ax=None, poles=(), *, discrete: bool = False, **kwargs):
    """Plot poles in the complex plane with the stability boundary; return the axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Default: the current pyplot axes.
    poles : array_like, optional
        The poles to mark (default none: only the stability boundary is drawn).
    discrete : bool, default False
        Draw the unit circle (discrete time) instead of the imaginary axis.
    **kwargs
        Passed to :class:`PolesArtist` (``marker``, ``color``, ``size``, ``label``, ``title``).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from ctrlnb import plot_poles
    >>> from matplotlib.figure import Figure
    >>> ax = plot_poles(Figure().add_subplot(), [0.5, 0.9 + 0.2j, 0.9 - 0.2j], discrete=True)
    >>> len(ax.collections), ax.get_xlabel()
    (1, 'Re')
    """
    if ax is not None and not hasattr(ax, "axhline"):
        raise ControlInputError(
            f"plot_poles(ax, poles): the first argument is the matplotlib axes to draw on; got "
            f"{ax!r:.40}. Call plot_poles(poles=[-1, -2]) to draw on the current axes, or "
            "plot_poles(ax, [-1, -2]).")
    poles = _given_poles(poles, "plot_poles")
    if not isinstance(discrete, bool | np.bool_):
        raise ControlInputError(f"plot_poles: discrete is True (draw the unit circle) or False "
                                f"(the imaginary axis); got {discrete!r:.40}.")
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gca()
    PolesArtist(ax, poles, discrete=discrete, **kwargs)
    return ax


# --------------------------------------------------------------------------- lines


@explains_bad_calls
def rescale(ax, mode: str = "fit", *, x: bool = True, y: bool = True):
    """Refit the limits of ``ax`` after its lines' data changed in place; return ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    mode : {"fit", "grow", "fixed"}, default "fit"
        ``"fit"``: the limits follow the data (``relim`` + ``autoscale_view``); ``"grow"``:
        they only widen, so responses stay comparable while a slider moves; ``"fixed"``:
        untouched (limits set once in ``setup``).
    x, y : bool, default True
        Which directions to rescale.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from ctrlnb.plotting import rescale
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> (line,) = ax.plot([0, 1], [0, 1])
    >>> line.set_data([0, 1], [0, 10])
    >>> bool(rescale(ax, "fit").get_ylim()[1] > 10)
    True
    >>> line.set_data([0, 1], [0, 2])
    >>> bool(rescale(ax, "grow").get_ylim()[1] > 10)
    True
    """
    if mode == "fixed":
        return ax
    if mode not in ("fit", "grow"):
        raise ControlInputError(f"rescale: mode must be 'fit', 'grow' or 'fixed'; got {mode!r}.")
    old = ax.get_xlim(), ax.get_ylim()
    ax.relim()
    ax.autoscale_view(scalex=x, scaley=y)
    if mode == "grow" and getattr(ax, "_ctrlnb_scaled", False):
        (x0, x1), (y0, y1) = old
        if x:
            nx0, nx1 = ax.get_xlim()
            ax.set_xlim(min(x0, nx0), max(x1, nx1), auto=True)
        if y:
            ny0, ny1 = ax.get_ylim()
            ax.set_ylim(min(y0, ny0), max(y1, ny1), auto=True)
    ax._ctrlnb_scaled = True
    return ax


def _columns(values, t_len: int, name: str, count: int) -> np.ndarray:
    """``values`` as a float array (t_len, count): 1-D, 2-D, scalars broadcast; inf -> nan."""
    arr = real_array(values, name)
    if arr.ndim == 0:
        arr = np.full((t_len, count), float(arr))
    elif arr.ndim == 1:
        if arr.size == count and t_len != count:  # one constant per line (a set point)
            arr = np.broadcast_to(arr, (t_len, count))
        else:
            arr = arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[0] != t_len:
        raise ControlInputError(f"{name} must have one row per time sample ({t_len}); got "
                                f"shape {arr.shape}.")
    if arr.shape[1] < count:
        raise ControlInputError(f"{name} has {arr.shape[1]} column(s) but the layout has "
                                f"{count} line(s) for it; give one column per line.")
    arr = arr[:, :count]
    return np.where(np.isfinite(arr), arr, np.nan)


def _check_figure(fig, caller: str, *, titled: bool = False) -> None:
    """ControlInputError unless ``fig`` is a matplotlib Figure (or a subfigure) to draw on;
    an Axes is told to pass its figure, and text, for a caller with a ``title`` (``titled``),
    that a title goes by name."""
    if not hasattr(fig, "add_gridspec"):
        hint = (" For an axes, pass its figure: fig=ax.figure." if hasattr(fig, "get_figure")
                else f" A title goes by name: {caller}(..., title={fig!r:.40})."
                if titled and isinstance(fig, str) else "")
        raise ControlInputError(
            f"{caller}: fig must be the matplotlib Figure to draw on (the fig an explorer's "
            f"setup(fig) receives, or plt.figure()); got {fig!r:.40}.{hint}")


@explains_bad_calls
def response_layout(fig, states: Sequence[str] = ("$x_1$", "$x_2$"),
                    controls: Sequence[str] = ("$u$",), *, references: Sequence[str] = (),
                    with_poles: bool = True, discrete: bool = False, time_label: str = "time",
                    state_label: str = "states", control_label: str = "control",
                    autoscale: str = "fit", legend: str = "upper right") -> dict:
    """Create the standard explorer layout: states over control, poles on the right.

    Meant for an :class:`~ctrlnb.widgets.Explorer`'s ``setup``; fill it with
    :func:`update_response`. Lines start empty.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    states : sequence of str, default ("$x_1$", "$x_2$")
        One label (and line) per plotted state.
    controls : sequence of str, default ("$u$",)
        One label (and line) per control signal (e.g. ``("commanded", "actual")``).
    references : sequence of str, optional
        Dashed reference lines in the states axes (e.g. ``("$x_{des}$",)``).
    with_poles : bool, default True
        Add a poles axes (a :class:`PolesArtist`) on the right.
    discrete : bool, default False
        Discrete-time poles (unit circle); the responses are drawn as steps.
    time_label, state_label, control_label : str, optional
        Axis labels (defaults ``"time"``, ``"states"`` and ``"control"``).
    autoscale : {"fit", "grow", "fixed"}, default "fit"
        How :func:`update_response` rescales the value axes (see :func:`rescale`).
    legend : str, default "upper right"
        Where the legends go: a matplotlib location (``"best"``, ``"lower right"``, ...),
        ``"outside"``, right of the axes, for curves that fill them (a tracked sinusoid),
        ``"row"``, the entries side by side, placed off the curves at each draw, or
        ``"band"``, that row at the upper right, above curves kept below it by
        :func:`legend_band` (for curves that can fill the axes at some slider value).

    Returns
    -------
    dict
        ``"fig"``, ``"ax_states"``, ``"ax_control"``, ``"ax_poles"`` (None without poles),
        ``"states"``, ``"controls"``, ``"references"`` (lists of Line2D), ``"poles"``
        (PolesArtist or None), ``"title"`` (the states axes' title Text), ``"autoscale"``.

    Examples
    --------
    >>> from ctrlnb.plotting import response_layout
    >>> from matplotlib.figure import Figure
    >>> art = response_layout(Figure(), states=("$x_1$", "$x_2$"), references=("$x_d$",))
    >>> len(art["states"]), len(art["controls"]), len(art["references"]), len(art["fig"].axes)
    (2, 1, 1, 3)
    """
    _check_figure(fig, "response_layout")
    for name, labels in (("states", states), ("controls", controls),
                         ("references", references)):
        if isinstance(labels, str):          # tuple("$x_1$") would be five lines, one a letter
            raise ControlInputError(
                f"response_layout: {name} is a list of labels, one per line; got the text "
                f"{labels!r:.40}. For one line write {name}=({labels!r:.40},), with the comma.")
    states, controls, references = tuple(states), tuple(controls), tuple(references)
    if not states:
        raise ControlInputError("response_layout: states is empty; give one label per state, "
                                "e.g. states=('$x_1$', '$x_2$').")
    if autoscale not in ("fit", "grow", "fixed"):
        raise ControlInputError(f"response_layout: autoscale must be 'fit', 'grow' or "
                                f"'fixed'; got {autoscale!r}.")
    legend = _check_legend(legend, "response_layout")
    if with_poles:
        grid = fig.add_gridspec(2, 2, width_ratios=(2.3, 1.0))
        ax_states = fig.add_subplot(grid[0, 0])
        ax_control = fig.add_subplot(grid[1, 0], sharex=ax_states)
        ax_poles = fig.add_subplot(grid[:, 1])
    else:
        ax_states, ax_control = fig.subplots(2, 1, sharex=True)
        ax_poles = None
    style = {"drawstyle": "steps-post"} if discrete else {}
    state_lines = [ax_states.plot([], [], label=s, **style)[0] for s in states]
    ref_lines = [ax_states.plot([], [], linestyle="--", color="0.3", label=r, **style)[0]
                 for r in references]
    control_lines = [ax_control.plot([], [], label=c, **style)[0] for c in controls]
    ax_states.set_ylabel(state_label)
    ax_control.set_ylabel(control_label)
    ax_control.set_xlabel(time_label)
    ax_states.tick_params(labelbottom=False)
    for ax in (ax_states, ax_control):
        ax.grid(True, alpha=0.3)
        short_ticks(ax)
    _legend(ax_states, legend, fontsize="small")
    if len(controls) > 1:
        _legend(ax_control, legend, fontsize="small")
    poles = PolesArtist(ax_poles, discrete=discrete) if with_poles else None
    return {"fig": fig, "ax_states": ax_states, "ax_control": ax_control, "ax_poles": ax_poles,
            "states": state_lines, "controls": control_lines, "references": ref_lines,
            "poles": poles, "title": ax_states.title, "autoscale": autoscale}


@explains_bad_calls
def short_ticks(ax) -> None:
    """Write large values on the y axis as short numbers times a power of ten.

    An explorer lays its figure out once, at the defaults; when a diverging response later
    needs labels like "-400000", they would run off the figure (cutting the minus signs).
    From 10^4 on, the labels become "-4" with "x10^5" above the axis; below 0.1 likewise
    ("-1.25" with "x10^-2", not the seven characters of "-0.0125"), so that no label is
    longer than the six characters the layout makes room for.

    Examples
    --------
    >>> from ctrlnb.plotting import short_ticks
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> short_ticks(ax)
    >>> ax.yaxis.get_major_formatter().get_useMathText()
    True
    """
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 4), useMathText=True)


@explains_bad_calls
def value_text(value: float, spec: str = ".3g", missing: str = "none (unstable)") -> str:
    """``format(value, spec)``, or ``missing`` for NaN: a student reads "none (unstable)",
    not "nan".

    Examples
    --------
    >>> from ctrlnb.plotting import value_text
    >>> value_text(0.51137, ".4f"), value_text(float("nan")), value_text(-1e-5, ".4f")
    ('0.5114', 'none (unstable)', '0.0000')
    """
    refuse_text(value, "value_text: value")
    if np.ndim(value) != 0:
        raise ControlInputError(f"value_text: value must be one number (NaN when there is "
                                f"none); got {value!r:.60}.")
    try:
        if bool(np.isnan(value)):
            return missing
    except (TypeError, ValueError):
        raise ControlInputError(f"value_text: value must be one number (NaN when there is "
                                f"none); got {value!r:.60}.") from None
    try:
        text = format(value, spec)
    except (TypeError, ValueError):
        raise ControlInputError(f"value_text: spec must be a format specification such as "
                                f"'.3g' or '.4f'; got {spec!r}.") from None
    # a value that rounds to zero is written without a sign: "-0.0000" reads as negative
    if text.startswith("-") and not any(c in "123456789" for c in text.split("e")[0]):
        text = text[1:]
    return text


@explains_bad_calls
def update_response(artists: dict, t, x, u=None, *, poles=None, refs=None,
                    title: str | None = None, t_end: float | None = None) -> dict:
    """Move the lines of a :func:`response_layout` to a new response; return ``artists``.

    Parameters
    ----------
    artists : dict
        What :func:`response_layout` returned.
    t : array_like, shape (N,)
    x : array_like, shape (N, n) or (N,)
        States; the first ``len(artists["states"])`` columns are drawn. Non-finite values
        (a diverged simulation) are left out of the lines and the limits.
    u : array_like, shape (N, m) or (N,), optional
        Control signals, one column per control line.
    poles : array_like, optional
        Moves the poles markers.
    refs : array_like, optional
        References, shape (N, k), or one constant per reference line (a set point).
    title : str, optional
        New title of the states axes (e.g. :func:`eigenvalue_title`).
    t_end : float, optional
        The end of the time axis (default ``t[-1]``): pass the planned horizon, so that a run
        that diverged and stopped early is seen to stop, instead of the axis shrinking to it.

    Returns
    -------
    dict
        ``artists``, the same dict, its lines now showing the new response.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import eigenvalue_title
    >>> from ctrlnb.plotting import response_layout, update_response
    >>> from matplotlib.figure import Figure
    >>> art = response_layout(Figure(), states=("$x_1$",), references=("$x_d$",))
    >>> t = np.linspace(0, 5, 6)
    >>> _ = update_response(art, t, 4 * (1 - np.exp(-t)), -t, poles=[-1], refs=[4.0],
    ...                     title=eigenvalue_title([-1]))
    >>> art["title"].get_text(), float(art["references"][0].get_ydata()[-1])
    ('$\\\\lambda_A$ is -1', 4.0)
    >>> [float(v) for v in art["ax_states"].get_xlim()]
    [0.0, 5.0]
    """
    t = real_array(t, "update_response: t").ravel()
    n = t.size
    xs = _columns(x, n, "update_response: x", len(artists["states"]))
    for k, line in enumerate(artists["states"]):
        line.set_data(t, xs[:, k])
    if u is not None and artists["controls"]:
        us = _columns(u, n, "update_response: u", len(artists["controls"]))
        for k, line in enumerate(artists["controls"]):
            line.set_data(t, us[:, k])
    if refs is not None and artists["references"]:
        rs = _columns(refs, n, "update_response: refs", len(artists["references"]))
        for k, line in enumerate(artists["references"]):
            line.set_data(t, rs[:, k])
    if poles is not None and artists.get("poles") is not None:
        artists["poles"].set_poles(_pole_array(poles, "update_response"))
    if title is not None:
        artists["title"].set_text(title)
    mode = artists.get("autoscale", "fit")
    ax_s, ax_c = artists["ax_states"], artists["ax_control"]
    for ax in (ax_s, ax_c):
        rescale(ax, mode, x=False)
    if n == 0:                                  # nothing drawn (a run stopped at once)
        return artists
    end = t[-1] if t_end is None else max(float(t_end), t[-1])
    if np.isfinite(t[0]) and np.isfinite(end) and end > t[0]:   # one sample, with a t_end, too
        ax_s.set_xlim(t[0], end)
    return artists


# --------------------------------------------------------------------------- static


def _line_labels(labels, count: int, name: str, lines: str, per: str, default):
    """``labels`` as a list of ``count`` legend entries (``default`` when None), or
    ControlInputError: for a bare string (whose letters would become the labels), or when
    there is not one label per line."""
    if labels is None:
        return default
    if isinstance(labels, str) or not isinstance(labels, Iterable):
        example = [labels] if isinstance(labels, str) and count == 1 else [
            f"line {k + 1}" for k in range(count)]
        raise ControlInputError(f"plot_response: {name} must be a list of {count} label(s), "
                                f"one per {per}; got {labels!r:.60}. Write e.g. {example}.")
    labels = list(labels)
    if len(labels) != count:
        raise ControlInputError(f"plot_response: {len(labels)} {name} for {count} {lines}; "
                                f"give one label per {per} ({count} label(s)).")
    return labels


def _refuse_other_result(res) -> None:
    """ControlInputError for a result with times but no ``x`` and ``u``: an arm simulation
    (``ArmSimResult``: ``q``, ``tau``) is named with the arm's figure and the arrays to pass."""
    kind = type(res).__name__
    if all(hasattr(res, a) for a in ("q", "tau")):
        raise ControlInputError(
            f"plot_response(res): res is an arm simulation ({kind}: t, q, tau, ...), which has "
            "no states x or control u for this figure. Draw it with the arm's own figure, "
            "ctrlnb.arm.plotting.plot_tracking(res) (the angles against the reference, the "
            "error and the torques), or pass its arrays: plot_response(res.t, res.q, res.tau, "
            "labels=['$q_1$', '$q_2$'], control_labels=[r'$\\tau_1$', r'$\\tau_2$']).")
    raise ControlInputError(
        f"plot_response(res): res ({kind}) has times t but no states x and control u, the two "
        "panels of this figure. Pass the arrays to plot: plot_response(res.t, x, u).")


@explains_bad_calls
def plot_response(t, x=None, u=None, title: str | None = None,
                  labels: Sequence[str] | None = None, *,
                  control_labels: Sequence[str] | None = None, refs=None,
                  ref_labels: Sequence[str] | None = None, poles=None, fig=None,
                  figsize: tuple[float, float] = (7, 5), xlabel: str = "time",
                  legend: str = "best"):
    """The lectures' MATLAB figure: states on top, control below, eigenvalues in the title.

    Mirrors ``subplot(2,1,1); plot(t,x); legend(...); ylabel('states'); title(...)`` and
    ``subplot(2,1,2); plot(t,u); ylabel('Control')``.

    Parameters
    ----------
    t : array_like, shape (N,), or a SimResult
        The times; or a whole simulation result (``plot_response(res)``), whose ``t``, ``x``
        and ``u`` are plotted. An arm simulation (``ctrlnb.arm.simulate``) has no ``x`` and
        ``u``: draw it with ``ctrlnb.arm.plotting.plot_tracking(res)``.
    x : array_like, shape (N, n) or (N,), optional
        The states to plot (pass ``x[:, [1]]`` to plot one of them); needed unless ``t`` is a
        SimResult.
    u : array_like, shape (N, m) or (N,), optional
        The control (several columns: e.g. commanded and actual); needed unless ``t`` is a
        SimResult.
    title : str, optional
        Title of the states plot; default :func:`eigenvalue_title` of ``poles`` if given.
    labels : sequence of str, optional
        Legend of the states; default ``$x_1$, $x_2$, ...``.
    control_labels : sequence of str, optional
        Legend of the control lines (shown when given).
    refs : array_like, optional
        Reference signals drawn dashed in the states plot, shape (N, k) or constants.
    ref_labels : sequence of str, optional
        Their legend entries; default ``$x_{des}$``.
    poles : array_like, optional
        Closed-loop eigenvalues for the default title.
    fig : matplotlib.figure.Figure, optional
        Draw into this figure; default a new pyplot figure (shown by ``%matplotlib inline``).
    figsize : (float, float), default (7, 5)
        Size of a new figure.
    xlabel : str, default "time"
    legend : str, default "best"
        Where the legends go: a matplotlib location (``"best"``, ``"lower right"``, ...),
        ``"outside"``, right of the axes, for curves that fill them (a tracked sinusoid),
        ``"row"``, the entries side by side, placed off the curves at each draw, or
        ``"band"``, that row at the upper right, above curves kept below it by
        :func:`legend_band` (for curves that can fill the axes at some slider value).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : tuple of two Axes
        ``(ax_states, ax_control)``. They share one time axis, from ``t[0]`` to ``t[-1]``
        (MATLAB's range for a time plot): ``ax_states.axis([0, 5, 0, 5])``, the notes'
        ``axis`` of the states, sets the control's times too, so the panels line up.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import plot_response
    >>> from matplotlib.figure import Figure
    >>> t = np.linspace(0, 8, 81)
    >>> x = np.column_stack([np.exp(-2 * t), -2 * np.exp(-2 * t)])
    >>> fig, (ax1, ax2) = plot_response(t, x, 4 * np.exp(-2 * t), poles=[-2, -3], fig=Figure())
    >>> ax1.get_title(), ax2.get_ylabel(), len(ax1.lines)
    ('$\\\\lambda_A$ are -2 and -3', 'Control', 2)
    >>> [float(v) for v in ax2.get_xlim()], ax1.axis([0, 5, 0, 1])[:2] == ax2.get_xlim()
    ([0.0, 8.0], True)

    A simulation result can be passed whole:

    >>> from ctrlnb import simulate_feedback
    >>> res = simulate_feedback([[0, 1], [0, 0]], [0, 1], [[6, 5]], [1, 0], t)
    >>> fig, (ax1, ax2) = plot_response(res, poles=[-2, -3], fig=Figure())
    >>> len(ax1.lines), len(ax2.lines)
    (2, 1)
    """
    legend = _check_legend(legend, "plot_response")
    if poles is not None:                      # checked before a figure is made
        _given_poles(poles, "plot_response")
    if x is None and u is None and all(hasattr(t, a) for a in ("t", "x", "u")):
        t, x, u = t.t, t.x, t.u                     # a SimResult: plot_response(res)
    elif x is None and u is None and hasattr(t, "t"):
        _refuse_other_result(t)
    for name, value in (("x", x), ("u", u)):
        if value is None:
            raise ControlInputError(
                f"plot_response(t, x, u): {name} is missing; give the "
                f"{'states' if name == 'x' else 'control'} too (res.{name} of a simulation), "
                "or pass the whole result: plot_response(res).")
    t = real_array(t, "plot_response: t").ravel()
    xs = real_array(x, "plot_response: x")
    xs = xs.reshape(-1, 1) if xs.ndim == 1 else xs
    if xs.ndim != 2 or xs.shape[0] != t.size:
        raise ControlInputError(f"plot_response: x must have one row per time sample "
                                f"({t.size}); got shape {np.shape(x)}. If x is (n, N), pass x.T.")
    us = real_array(u, "plot_response: u")
    us = us.reshape(-1, 1) if us.ndim == 1 else us
    if us.ndim != 2 or us.shape[0] != t.size:
        raise ControlInputError(f"plot_response: u must have one row per time sample "
                                f"({t.size}); got shape {np.shape(u)}. If u is (m, N), pass u.T.")
    labels = _line_labels(labels, xs.shape[1], "label(s)", "state column(s)", "column of x",
                          [f"$x_{k + 1}$" for k in range(xs.shape[1])])
    control_labels = _line_labels(control_labels, us.shape[1], "control_labels",
                                  "control column(s)", "column of u", None)
    if refs is not None:                       # checked before a figure is made
        r = real_array(refs, "plot_response: refs")
        if r.ndim == 2:
            count = r.shape[1]
        elif r.ndim == 1 and r.size != t.size:
            if r.size > xs.shape[1]:
                raise ControlInputError(
                    f"plot_response: refs has {r.size} values, neither one per time sample "
                    f"({t.size}) nor a set point per state (at most {xs.shape[1]}). Give the "
                    "reference's samples on t (e.g. r(t) for a Reference r), or the constant "
                    "set points, e.g. refs=[4.0].")
            count = r.size  # one constant per reference
        else:
            count = 1
        rs = _columns(r, t.size, "plot_response: refs", count)
        rlabels = _line_labels(ref_labels, count, "ref_labels", "reference(s)", "reference",
                               ["$x_{des}$"] * count)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figure_size(figsize, "plot_response"))
    else:
        _check_figure(fig, "plot_response", titled=True)
    ax1, ax2 = fig.subplots(2, 1)
    # one time axis for both panels, from t[0] to t[-1] as MATLAB draws it: with its own
    # margins each, and an axis([...]) for the states alone, the panels' times did not line up
    ax2.sharex(ax1)
    for k in range(xs.shape[1]):
        ax1.plot(t, xs[:, k], label=labels[k])
    if refs is not None:
        for k in range(count):
            ax1.plot(t, rs[:, k], linestyle="--", label=rlabels[k])
    _legend(ax1, legend)
    ax1.set_ylabel("states")
    ax1.set_xlabel(xlabel)
    if title is None and poles is not None:
        title = eigenvalue_title(poles)
    if title:
        ax1.set_title(title)
    for k in range(us.shape[1]):
        label = control_labels[k] if control_labels is not None else None
        ax2.plot(t, us[:, k], label=label)
    if control_labels is not None:
        _legend(ax2, legend)
    ax2.set_ylabel("Control")
    ax2.set_xlabel(xlabel)
    if t[-1] > t[0]:
        ax1.set_xlim(t[0], t[-1])
    fig.tight_layout()
    return fig, (ax1, ax2)

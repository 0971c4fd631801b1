"""Minimum control energy: how hard it is to steer a state, from the controllability Gramian.

A pair (A, B) is controllable when the controllability matrix M_A has full row rank, but rank is a
yes/no answer. The *finite-horizon controllability Gramian*

    W(T) = integral_0^T e^{A tau} B B^T e^{A^T tau} d tau

measures how far: the least input energy that steers x(0) = x0 to x(T) = xf is

    E_min = d^T W(T)^{-1} d,    d = xf - e^{A T} x0,

reached by u(t) = B^T e^{A^T (T - t)} W(T)^{-1} d. W(T) is invertible exactly when M_A has full row
rank, and as a system approaches uncontrollability the smallest eigenvalue of W(T) (and the smallest
singular value of M_A) goes to zero, so E_min grows without bound for the targets the limiting,
uncontrollable system cannot reach (for one it can reach it stays bounded, though not near its
cost in the limit: notebook 01's two carts, moving cart 1 alone, 44.4 as k -> 0 against 0.44 at
k = 0).

The discrete counterpart, :func:`steer_discrete`, solves the notes' equation
x[N] - A^N x[0] = M_A [u[N-1]; ...; u[0]] for the smallest input sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import schur, solve_sylvester

from ._calls import explains_bad_calls
from ._exponential import balance as _balance
from ._exponential import expm as _expm
from ._validate import as_vector, ndim, positive_scalar, state_pair, whole_number
from .controllability import is_controllable
from .discrete import FEWER_STEPS, MAX_STEPS
from .errors import ControlInputError, IllConditionedWarning, NotControllableError, warn
from .simulate import _time_grid

__all__ = [
    "gramian",
    "minimum_energy",
    "MinimumEnergyResult",
    "minimum_energy_control",
    "steer_discrete",
]


# Van Loan's block exponential is exact in exact arithmetic but holds e^{-A t}: over a long
# horizon a fast stable mode (A = -50, T = 2: e^{100}) swamps W in cancellation. It is used only
# over steps with ||A||_1 h <= _STEP_NORM, where e^{-A h} stays near 1; W(T) is then built by
# doubling, W(2t) = W(t) + e^{A t} W(t) e^{A^T t}, a sum of positive semi-definite terms.
_STEP_NORM = 0.5


def _outer(B: np.ndarray) -> np.ndarray:
    """B B^T; an overflow (inf) is reported by _gramian_and_exp, in words."""
    with np.errstate(over="ignore", invalid="ignore"):
        return B @ B.T


def _uniform_step(t: np.ndarray) -> float | None:
    """The step h of a uniform grid of more than two samples (to 1e-9), else None: on such a
    grid one step's exponentials carry the steering from sample to sample."""
    steps = np.diff(t)
    if t.size > 2 and np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        return float(steps[0])
    return None


def _gramian_and_exp(A: np.ndarray, BBt: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Return (W(T), e^{A T}): Van Loan (1978) over T / 2^k, then k doublings.

    A badly scaled A (states in very different units) is balanced first, ``Ab = D^-1 A D``
    with D a diagonal of powers of two (exact), when that lowers its 1-norm: the number of
    doublings k follows ||A||_1 T, and each doubles the rounding error. In the balanced units
    ``W = D W_b D`` and ``e^{A T} = D e^{Ab T} D^-1``."""
    scaled = float(np.linalg.norm(A, 1)) * T
    if not scaled < 2.0**900:
        raise ControlInputError(f"||A|| T = {scaled:.3g} is beyond double precision; use a "
                                "shorter T or rescale time.")
    found = (_balance(A) if A.shape[0] > 1 and np.all(np.isfinite(A))
             and np.all(np.isfinite(BBt)) else None)
    if found is not None:
        Ab, e = found
        with np.errstate(all="ignore"):
            BBt_b = np.ldexp(BBt, -(e[:, None] + e[None, :]))
        if np.all(np.isfinite(BBt_b)) and np.all(BBt_b[BBt != 0] != 0):  # (none lost to underflow)
            try:
                W_b, Phi_b = _gramian_and_exp_plain(Ab, BBt_b, T)
            except ControlInputError:
                pass                                 # (the unbalanced run says why, in A's units)
            else:
                with np.errstate(all="ignore"):
                    W = np.ldexp(W_b, e[:, None] + e[None, :])
                    Phi = np.ldexp(Phi_b, e[:, None] - e[None, :])
                if np.all(np.isfinite(W)) and np.all(np.isfinite(Phi)):
                    return W, Phi
    return _gramian_and_exp_plain(A, BBt, T)


def _gramian_and_exp_plain(A: np.ndarray, BBt: np.ndarray, T: float
                           ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_gramian_and_exp` without balancing."""
    n = A.shape[0]
    scaled = float(np.linalg.norm(A, 1)) * T
    k = int(np.ceil(np.log2(scaled / _STEP_NORM))) if scaled > _STEP_NORM else 0
    h = T / 2.0**k
    with np.errstate(all="ignore"):
        F = _expm(np.block([[-A, BBt], [np.zeros((n, n)), A.T]]) * h, split=n)
        Phi = F[n:, n:].T                      # e^{A h}
        W = Phi @ F[:n, n:]                    # = int_0^h e^{A s} B B^T e^{A^T s} ds
        for _ in range(k):
            W = W + Phi @ W @ Phi.T
            Phi = Phi @ Phi
    if not (np.all(np.isfinite(W)) and np.all(np.isfinite(Phi))):
        growth = float(np.max(np.linalg.eigvals(A).real)) * T
        if growth < 300 or not np.all(np.isfinite(BBt)):     # e^(AT) is fine: B is too big
            raise ControlInputError(
                f"the Gramian overflows: B B^T is too large (largest entry "
                f"{float(np.max(np.abs(BBt))):.3g}) for double precision. Rescale the input "
                "(B smaller, u in larger units).")
        raise ControlInputError(
            f"the horizon T = {T:g} is too long for this A: e^(A T) and the Gramian overflow "
            f"(the largest eigenvalue real part times T is {growth:.3g}, and the Gramian grows "
            f"like e^(2 x {growth:.3g})). Use a shorter T.")
    return 0.5 * (W + W.T), Phi


#: A mode whose growth Re(lambda) T is above this is steered backward in time (from xf), one
#: below minus this forward (from x0); one in between may go either way. Over a long horizon a
#: growing mode spreads the Gramian's eigenvalues like e^(2 growth), and a direction the target
#: needs drowns in round-off; in reversed time it decays instead.
_GROWTH = 1.0


def _cut(A: np.ndarray, T: float) -> float | None:
    """Where to split A's spectrum: None to steer every mode forward, -inf every mode backward,
    else a real part c: modes with Re(lambda) <= c forward, the others backward. A split is
    chosen in the widest gap of the growths Re(lambda) T it may fall in, so that the two groups
    are as far apart as they can be (the block-diagonalizing transform is then best
    conditioned)."""
    g = np.sort(np.linalg.eigvals(A).real) * T
    if g[-1] <= _GROWTH:
        return None
    if g[0] >= -_GROWTH:
        return -np.inf
    gaps = [(g[j + 1] - g[j], j) for j in range(g.size - 1)
            if g[j] <= _GROWTH and g[j + 1] >= -_GROWTH]
    j = max(gaps)[1]
    return 0.5 * (g[j] + g[j + 1]) / T


@dataclass(frozen=True)
class _Split:
    """A = V blockdiag(F, R) V^{-1}: F's modes (decaying, or growing at most e^_GROWTH over T)
    steered from x0 forward, R's (growing, or decaying at most that much) from xf backward,
    so that no e^{A T} of a growing mode is ever formed.

    In z = V^{-1} x the Gramian W_z(T), with its R block scaled by D = blockdiag(I, e^{-R T}),
    is ``G = D W_z D^T = [[W_F(T), C(T)], [C(T)^T, W_-R(T)]]``: the forward Gramian of (F, B_F),
    the Gramian of the time-reversed (-R, B_R), and the cross term
    ``C(t) = int_0^t e^{F (t - s)} B_F B_R^T e^{-R^T s} ds``. Every exponential in them decays
    (or grows at most e^_GROWTH), so G is as well conditioned as the problem allows, where W(T)
    itself would hold both e^{-|lambda| T} and e^{|lambda| T}.
    """

    V: np.ndarray
    Vinv: np.ndarray
    F: np.ndarray
    R: np.ndarray
    BF: np.ndarray
    BR: np.ndarray
    T: float

    @classmethod
    def of(cls, A: np.ndarray, B: np.ndarray, T: float, cut: float) -> _Split:
        S, U, k = schur(A, output="real", sort=lambda re, im: re <= cut)
        X = solve_sylvester(S[:k, :k], -S[k:, k:], -S[:k, k:])   # F X - X R = -S_12
        n = A.shape[0]
        L = np.eye(n)
        L[:k, k:] = X
        Linv = np.eye(n)
        Linv[:k, k:] = -X
        Vinv = Linv @ U.T
        Bz = Vinv @ B
        return cls(V=U @ L, Vinv=Vinv, F=S[:k, :k], R=S[k:, k:], BF=Bz[:k], BR=Bz[k:], T=T)

    def forward(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(W_F(t), e^{F t})."""
        return _gramian_and_exp(self.F, _outer(self.BF), t)

    def backward(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(W_-R(t), e^{-R t})."""
        return _gramian_and_exp(-self.R, _outer(self.BR), t)

    def cross(self, t: float) -> np.ndarray:
        """C(t), by Van Loan's block exponential (both diagonal blocks decay)."""
        k = self.F.shape[0]
        M = np.block([[self.F, self.BF @ self.BR.T],
                      [np.zeros((self.R.shape[0], k)), -self.R.T]])
        return _expm(M * t, split=k)[:k, k:]

    def gram_and_gap(self, x0: np.ndarray,
                     xf: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """(G, e, size): the energy is e^T G^{-1} e, with e = D V^{-1} (xf - e^{A T} x0) formed
        as [xf_F - e^{F T} x0_F; e^{-R T} xf_R - x0_R]; size is that of the two terms."""
        k, T = self.F.shape[0], self.T
        z0, zf = self.Vinv @ x0, self.Vinv @ xf
        W_F, eFT = self.forward(T)
        W_R, eRT = self.backward(T)
        C = self.cross(T)
        G = np.block([[W_F, C], [C.T, W_R]])
        ahead = np.concatenate([zf[:k], eRT @ zf[k:]])
        behind = np.concatenate([eFT @ z0[:k], z0[k:]])
        return 0.5 * (G + G.T), ahead - behind, _size(ahead, behind)

    def steer(self, x0: np.ndarray, xf: np.ndarray, mu: np.ndarray,
              t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x, u) at the times t for the input u(t) = B_F^T e^{F^T (T - t)} mu_F
        + B_R^T e^{-R^T t} mu_R, with mu = G^{-1} e. The F part of z is propagated from x0,
        the R part back from xf:

        z_F(t) = e^{F t} z0_F + W_F(t) e^{F^T (T - t)} mu_F + C(t) mu_R,
        z_R(t) = e^{-R (T - t)} zf_R - C(T - t)^T mu_F - W_-R(T - t) e^{-R^T t} mu_R.
        """
        k, T = self.F.shape[0], self.T
        z0, zf = self.Vinv @ x0, self.Vinv @ xf
        mF, mR = mu[:k], mu[k:]
        N = t.size
        left = np.maximum(T - t, 0.0)
        h = _uniform_step(t)
        if h is not None:
            # One step h carries everything, forward in t and forward in T - t (whose grid is
            # the same one, reversed): e^{F (t+h)} = e^{F h} e^{F t},
            # W(t+h) = W(h) + e^{F h} W(t) e^{F^T h}, C(t+h) = e^{F h} C(t) + C(h) e^{-R^T t}.
            WFh, eFh = self.forward(h)
            WRh, eRh = self.backward(h)
            Ch = self.cross(h)
            fwd = [(*self.forward(float(t[0])), self.cross(float(t[0])),
                    _expm(-self.R.T * float(t[0])))]
            bwd = [(*self.backward(float(left[-1])), self.cross(float(left[-1])),
                    _expm(self.F.T * float(left[-1])))]
            for _ in range(N - 1):
                W, e, C, E = fwd[-1]
                fwd.append((WFh + eFh @ W @ eFh.T, eFh @ e, eFh @ C + Ch @ E, E @ eRh.T))
                W, e, C, E = bwd[-1]
                bwd.append((WRh + eRh @ W @ eRh.T, eRh @ e, eFh @ C + Ch @ e.T, E @ eFh.T))
            bwd.reverse()                                     # bwd[i] is at T - t[i]
        else:
            fwd = [(*self.forward(float(ti)), self.cross(float(ti)), _expm(-self.R.T * float(ti)))
                   for ti in t]
            bwd = [(*self.backward(float(r)), self.cross(float(r)), _expm(self.F.T * float(r)))
                   for r in left]
        x = np.empty((N, self.V.shape[0]))
        u = np.empty((N, self.BF.shape[1]))
        for i in range(N):
            W_F, eF, C_t, eRt = fwd[i]                        # at t: W_F, e^{F t}, C, e^{-R^T t}
            W_R, eR, C_left, eFl = bwd[i]  # at T - t: W_-R, e^{-R .}, C, e^{F^T .}
            wF, wR = eFl @ mF, eRt @ mR
            zF = eF @ z0[:k] + W_F @ wF + C_t @ mR
            zR = eR @ zf[k:] - C_left.T @ mF - W_R @ wR
            x[i] = self.V @ np.concatenate([zF, zR])
            u[i] = self.BF.T @ wF + self.BR.T @ wR
        return x, u


@explains_bad_calls
def gramian(A, B, T) -> np.ndarray:
    """Finite-horizon controllability Gramian W(T) = int_0^T e^{A t} B B^T e^{A^T t} dt.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m)
        Input matrix.
    T : float
        Horizon (> 0). Unlike ``control.gram``, A need not be stable.

    Returns
    -------
    W : ndarray, shape (n, n)
        Symmetric positive semi-definite; positive definite exactly when (A, B) is controllable.

    Notes
    -----
    Van Loan's block exponential ``expm([[-A, B B^T], [0, A^T]] h) = [[F11, F12], [0, F22]]``
    gives ``W(h) = F22^T F12`` over a step ``h = T / 2^k`` short enough (``||A||_1 h <= 1/2``)
    that ``F11 = e^{-A h}`` stays near 1; then ``W(2t) = W(t) + e^{A t} W(t) e^{A^T t}``,
    ``k`` times. Over the whole ``T`` at once, a fast stable mode would make ``e^{-A T}``
    enormous and ``W`` pure round-off.

    Examples
    --------
    The double integrator x'' = u over T = 1: W = [[1/3, 1/2], [1/2, 1]].

    >>> import numpy as np
    >>> from ctrlnb import gramian
    >>> W = gramian([[0, 1], [0, 0]], [[0], [1]], 1.0)
    >>> np.allclose(W, [[1/3, 1/2], [1/2, 1]])
    True

    A fast stable mode over a long horizon: x' = -50 x + u gives W = (1 - e^{-200}) / 100.

    >>> float(gramian([[-50.0]], [[1.0]], 2.0)[0, 0])
    0.01
    """
    A, B = state_pair(A, B)
    T = positive_scalar(T, "T (the horizon)")
    return _gramian_and_exp(A, _outer(B), T)[0]


def _size(a: np.ndarray, b: np.ndarray) -> float:
    """|a| + |b|: the scale of a difference a - b, by which its round-off is judged."""
    return float(np.linalg.norm(a) + np.linalg.norm(b))


def _in_unit_scale(W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(W0, s)`` with ``W0 = diag(s) W diag(s)`` and ``s`` powers of two that bring W's
    positive diagonal entries near 1: the Gramian in units where every state is reached about
    equally (exact; ``s = 1`` where the diagonal is not positive).

    In badly scaled units a Gramian's eigenvalues spread from the units alone: with x2 in units
    3e7 times smaller, the lecture-style loop s^2 + 3 s + 2 has cond W(1) near 1e31, and its
    energy of 13.44 came out as inf. ``W0`` has the conditioning of the system itself.

    Examples
    --------
    >>> import numpy as np
    >>> W0, s = _in_unit_scale(np.array([[4e16, 1e8], [1e8, 1.0]]))
    >>> np.log2(s).tolist(), np.round(np.diag(W0), 4).tolist()     # s = 2^-28 and 1
    ([-28.0, 0.0], [0.5551, 1.0])
    """
    diag = np.diag(W)
    powers = np.zeros(W.shape[0], dtype=int)
    scaled = (diag > 0) & np.isfinite(diag)
    powers[scaled] = -np.rint(np.log2(diag[scaled]) / 2).astype(int)
    s = np.ldexp(1.0, powers)
    return W * s[:, None] * s[None, :], s


def _solve_gramian(W: np.ndarray, d: np.ndarray, controllable: bool) -> np.ndarray:
    """W^+ d (least squares): for a controllable pair in the units of :func:`_in_unit_scale`,
    where W^-1 d = s W0^-1 (s d) keeps the digits that bad units would cost."""
    if not controllable:
        return np.linalg.lstsq(W, d, rcond=None)[0]
    W0, s = _in_unit_scale(W)
    return s * np.linalg.lstsq(W0, s * d, rcond=None)[0]


def _energy_from(W: np.ndarray, d: np.ndarray, size: float, controllable: bool = False) -> float:
    """d^T W^+ d, or inf when d has a component where W is (numerically) singular.

    ``size`` is that of the terms d was formed from (|xf| + |e^{A T} x0|): a component beyond
    round-off of them (1e-9 of it) where W is singular means the target is unreachable, however
    small the target is in the units chosen. For a ``controllable`` pair every direction is
    reachable, and the energy is taken in the units of :func:`_in_unit_scale` first, where W
    is singular to working precision only if the system is nearly uncontrollable itself."""
    if controllable:
        W0, s = _in_unit_scale(W)
        w, V = np.linalg.eigh(W0)
        if w.min() > W.shape[0] * np.finfo(float).eps * w.max():
            return float(np.sum((V.T @ (s * d)) ** 2 / w))
    w, V = np.linalg.eigh(W)
    c = V.T @ d
    scale = max(float(w.max()), np.finfo(float).tiny)
    tol = W.shape[0] * np.finfo(float).eps * scale
    small = w <= tol
    if np.any(np.abs(c[small]) > 1e-9 * size):
        return float("inf")
    return float(np.sum(c[~small] ** 2 / w[~small]))


def _gram_and_gap(A, B, x0, xf, T, cut) -> tuple[np.ndarray, np.ndarray, float]:
    """(G, e, size) with E_min = e^T G^+ e, in the form ``cut = _cut(A, T)`` chose: forward
    (d = xf - e^{A T} x0 and W(T)), time-reversed (every mode grows over T), or split."""
    if cut is None:
        W, eAT = _gramian_and_exp(A, _outer(B), T)
        return W, xf - eAT @ x0, _size(xf, eAT @ x0)
    if cut == -np.inf:
        W_r, e_rev = _gramian_and_exp(-A, _outer(B), T)
        return W_r, e_rev @ xf - x0, _size(e_rev @ xf, x0)
    return _Split.of(A, B, T, cut).gram_and_gap(x0, xf)


def _reachable_energy(G: np.ndarray, e: np.ndarray, size: float, A, B, T: float) -> float:
    """e^T G^+ e, raising when it is infinite: NotControllableError for a target an
    uncontrollable direction separates from x0, ControlInputError when (A, B) is controllable
    but the energy is beyond double precision."""
    controllable = is_controllable(A, B)
    energy = _energy_from(G, e, size, controllable)
    if not np.isfinite(energy) and controllable:
        raise ControlInputError(
            f"(A, B) is controllable, but over T = {T:g} the Gramian is singular to working "
            "precision in a direction xf - e^(AT) x0 needs: the minimum-energy input is too "
            "large to compute (the system is nearly uncontrollable over this horizon). Try a "
            "longer T, or modes that are further apart.")
    if not np.isfinite(energy):
        raise NotControllableError(
            "xf cannot be reached from x0: the difference xf - e^{AT} x0 lies partly in a "
            "direction no input reaches (the Gramian is singular there). Check "
            "ctrlnb.uncontrollable_modes(A, B), or choose a reachable target.",
        )
    return energy


@explains_bad_calls
def minimum_energy(A, B, x0, xf, T) -> float:
    """Least input energy int_0^T |u(t)|^2 dt that steers x(0) = x0 to x(T) = xf.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    x0, xf : array_like, shape (n,)
        Initial and target state.
    T : float
        Time allowed (> 0).

    Returns
    -------
    float
        ``d^T W(T)^{-1} d`` with ``d = xf - e^{A T} x0``; ``inf`` when the target is unreachable
        (d has a component outside the range of the Gramian: an uncontrollable direction), or,
        with an :class:`~ctrlnb.errors.IllConditionedWarning`, when the pair is controllable but
        the energy is beyond double precision (nearly uncontrollable over ``T``).

    Notes
    -----
    ``W(T)`` itself is used only when no mode of A grows by more than a factor e over ``T``.
    When every mode grows (none decays by more than e), the time-reversed system
    ``y' = -A y - B v`` is steered from xf back to x0 instead: the same energy, from a Gramian
    whose modes decay. When some modes grow and others decay, A is block-diagonalized (an ordered
    Schur form and a Sylvester equation) and each group is steered in its own direction of time,
    so that no ``e^{|lambda| T}`` of a growing mode is formed. With modes at -40, 1 and 3 over
    T = 8 neither Gramian has the digits (``W(T)`` holds e^48 beside 1/80, the reversed one
    e^640): they gave 96.5 where the energy is 595.9.

    Examples
    --------
    Moving the double integrator from rest at 0 to rest at 1 in one second costs 12:

    >>> from ctrlnb import minimum_energy
    >>> round(minimum_energy([[0, 1], [0, 0]], [[0], [1]], [0, 0], [1, 0], 1.0), 6)
    12.0

    An input that reaches only the first state cannot move the second one:

    >>> minimum_energy([[-1, 0], [0, -2]], [[1], [0]], [0, 0], [0, 1], 1.0)
    inf
    """
    A, B = state_pair(A, B)
    n = A.shape[0]
    x0 = as_vector(x0, "x0", size=n)
    xf = as_vector(xf, "xf", size=n)
    T = positive_scalar(T, "T (the horizon)")
    controllable = is_controllable(A, B)
    energy = _energy_from(*_gram_and_gap(A, B, x0, xf, T, _cut(A, T)), controllable)
    if energy == float("inf") and controllable:
        warn(
            f"minimum_energy: (A, B) is controllable, but over T = {T:g} the Gramian is singular "
            "to working precision in a direction xf - e^(AT) x0 needs: the energy is too large "
            "for double precision and is returned as inf. The system is nearly uncontrollable "
            "over this horizon; try a longer T.", IllConditionedWarning)
    return energy


@dataclass(frozen=True)
class MinimumEnergyResult:
    """The minimum-energy steering of :func:`minimum_energy_control`.

    Attributes
    ----------
    t : ndarray, shape (N,)
    x : ndarray, shape (N, n)
        State along the way (exact: no numerical integration).
    u : ndarray, shape (N, m)
        The minimum-energy input u(t) = B^T e^{A^T (T - t)} W(T)^{-1} d.
    energy : float
        int_0^T |u|^2 dt = d^T W(T)^{-1} d.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    energy: float


@explains_bad_calls
def minimum_energy_control(A, B, x0, xf, T, t=None) -> MinimumEnergyResult:
    """The input of least energy from x0 to xf in time T, and the state it produces.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    x0, xf : array_like, shape (n,)
    T : float
        Time allowed (> 0).
    t : array_like, optional
        Strictly increasing sample times in [0, T] (default: 101 points from 0 to T).

    Returns
    -------
    MinimumEnergyResult

    Raises
    ------
    NotControllableError
        If xf cannot be reached from x0 (an uncontrollable direction is involved).
    ControlInputError
        If the pair is controllable but the Gramian is singular to working precision in the
        direction needed (nearly uncontrollable over ``T``: the input is too large to compute);
        or a bad argument (such as a ``t`` that is not strictly increasing).

    Notes
    -----
    With ``lam = W(T)^{-1} d``, ``u(t) = B^T e^{A^T (T - t)} lam`` and, exactly,
    ``x(t) = e^{A t} x0 + W(t) e^{A^T (T - t)} lam``. When some modes grow over ``T`` the same
    input and state are computed without ``e^{A T}`` (see :func:`minimum_energy`): the growing
    modes' part of the state is propagated back from xf, the rest forward from x0.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import minimum_energy_control
    >>> r = minimum_energy_control([[0, 1], [0, 0]], [[0], [1]], [0, 0], [1, 0], 1.0)
    >>> np.allclose(r.x[-1], [1, 0]), round(r.energy, 6)
    (True, 12.0)
    >>> print(np.round(r.u[[0, -1], 0], 6))   # u(t) = 6 - 12 t
    [ 6. -6.]
    """
    A, B = state_pair(A, B)
    n = A.shape[0]
    x0 = as_vector(x0, "x0", size=n)
    xf = as_vector(xf, "xf", size=n)
    T = positive_scalar(T, "T (the horizon)")
    # the simulators' check: a grid that is not increasing ran the uniform-step recursion
    # backwards, and x(T) came out as 1e121 instead of xf, without a word
    t = np.linspace(0.0, T, 101) if t is None else _time_grid(
        np.atleast_1d(t) if ndim(t, "t") != 2 else np.ravel(t),   # one time, or a row, too
        example=f"np.linspace(0, {T:g}, 101)")
    if t.min() < 0 or t.max() > T * (1 + 1e-12):
        raise ControlInputError(
            f"t must be sample times inside [0, T] = [0, {T:g}]; got values from "
            f"{t.min() if t.size else 'nothing'} to {t.max() if t.size else 'nothing'}."
        )
    cut = _cut(A, T)
    if cut == -np.inf:
        # Steer the time-reversed system y(s) = x(T - s), y' = -A y - B u(T - s), from xf back
        # to x0: its input v(s) = -u(T - s) has the same energy, and its Gramian is the
        # well-conditioned one when A has modes that grow over T and none that decays by more than
        # a factor e.
        back = minimum_energy_control(-A, B, xf, x0, T, np.clip(T - t[::-1], 0.0, T))
        return MinimumEnergyResult(t=t, x=back.x[::-1].copy(), u=-back.u[::-1],
                                   energy=back.energy)
    if cut is not None:                  # modes that grow and modes that decay over T
        split = _Split.of(A, B, T, cut)
        G, e, size = split.gram_and_gap(x0, xf)
        energy = _reachable_energy(G, e, size, A, B, T)
        x, u = split.steer(x0, xf, _solve_gramian(G, e, is_controllable(A, B)), t)
        return MinimumEnergyResult(t=t, x=x, u=u, energy=energy)
    W_T, d, size = _gram_and_gap(A, B, x0, xf, T, cut)
    energy = _reachable_energy(W_T, d, size, A, B, T)
    lam = _solve_gramian(W_T, d, is_controllable(A, B))
    BBt = _outer(B)
    # x(t) = e^{At} x0 + W(t) e^{A^T (T - t)} lam and u(t) = B^T e^{A^T (T - t)} lam. On a
    # uniform grid one step h carries all three: e^{A t_{k+1}} = e^{Ah} e^{A t_k},
    # W(t_{k+1}) = W(h) + e^{Ah} W(t_k) e^{A^T h} and
    # e^{A^T (T - t_k)} = e^{A^T h} e^{A^T (T - t_{k+1})}.
    h = _uniform_step(t)
    x = np.empty((t.size, n))
    back = np.empty((t.size, n))                           # e^{A^T (T - t_k)} lam
    if h is not None:
        W_h, Phi_h = _gramian_and_exp(A, BBt, h)
        back[-1] = _expm(A.T * (T - t[-1])) @ lam
        for k in range(t.size - 2, -1, -1):
            back[k] = Phi_h.T @ back[k + 1]
        W_k, Phi_k = _gramian_and_exp(A, BBt, float(t[0]))
        for k in range(t.size):
            if k:
                W_k, Phi_k = W_h + Phi_h @ W_k @ Phi_h.T, Phi_h @ Phi_k
            x[k] = Phi_k @ x0 + W_k @ back[k]
    else:
        for k, tk in enumerate(t):
            W_k, Phi_k = _gramian_and_exp(A, BBt, float(tk))
            back[k] = _expm(A.T * (T - tk)) @ lam
            x[k] = Phi_k @ x0 + W_k @ back[k]
    u = back @ B
    return MinimumEnergyResult(t=t, x=x, u=u, energy=energy)


@explains_bad_calls
def steer_discrete(A, B, x0, xf, steps: int | None = None) -> np.ndarray:
    """The smallest input sequence u[0], ..., u[N-1] taking x[k+1] = A x[k] + B u[k] to xf.

    Solves the notes' controllability equation
    ``xf - A^N x0 = [B, AB, ..., A^{N-1} B] [u[N-1]; ...; u[0]]`` in the least-norm sense.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Discrete-time state matrix.
    B : array_like, shape (n, m)
    x0, xf : array_like, shape (n,)
    steps : int, optional
        N, the number of steps (default n, the dimension: the fewest that always suffice for a
        single-input controllable pair), at most 1,000,000.

    Returns
    -------
    u : ndarray, shape (N, m)
        Row k is u[k] (time order, first input first).

    Raises
    ------
    NotControllableError
        If no input sequence of that length reaches xf.
    ControlInputError
        If (A, B) is controllable but ``[B, AB, ...]`` is so badly conditioned that it has
        lost rank in double precision (``numpy.linalg.matrix_rank``), so the inputs cannot be
        computed.

    Warns
    -----
    IllConditionedWarning
        If every target is reachable in ``steps`` steps (``[B, AB, ...]`` has full row rank)
        but the inputs found miss xf by more than 1e-9 of its size: the controllability
        matrix is so badly conditioned that rounding, about ``eps cond(M)`` of the target,
        shows (e.g. a chain of integrators sampled fast).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import steer_discrete
    >>> A, B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.5], [1.0]])
    >>> u = steer_discrete(A, B, [0, 0], [1, 0])
    >>> print(np.round(u.ravel(), 6))
    [ 1. -1.]
    >>> x = np.zeros(2)
    >>> for uk in u:
    ...     x = A @ x + B @ uk
    >>> print(np.round(x, 6))
    [1. 0.]
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    x0 = as_vector(x0, "x0", size=n)
    xf = as_vector(xf, "xf", size=n)
    steps = n if steps is None else whole_number(steps, "steps", minimum=1, maximum=MAX_STEPS,
                                                 advice=FEWER_STEPS)
    blocks = [B]
    with np.errstate(all="ignore"):
        for _ in range(steps - 1):
            blocks.append(A @ blocks[-1])
        M = np.hstack(blocks)                               # [B, AB, ..., A^{N-1} B]
        AN_x0 = np.linalg.matrix_power(A, steps) @ x0
        d = xf - AN_x0
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(d))):
        raise ControlInputError(
            f"A^k overflows within steps = {steps}: the powers of A grow beyond double "
            "precision. Use fewer steps (n, the number of states, always suffice for a "
            "controllable system).")
    try:
        stacked = np.linalg.lstsq(M, d, rcond=None)[0]      # [u[N-1]; ...; u[0]]
    except np.linalg.LinAlgError:
        raise ControlInputError(
            f"the least-squares steering over {steps} steps did not converge (the columns "
            "A^k B differ too much in size); use fewer steps.") from None
    # judged against the size of xf and A^N x0, not 1: a target of 1e-10 in an unreachable
    # direction is as unreachable as one of 1
    miss, size = float(np.linalg.norm(M @ stacked - d)), _size(xf, AN_x0)
    if miss > 1e-9 * size and np.linalg.matrix_rank(M) == n:
        # every target is reachable in N steps; the miss is the rounding of a badly
        # conditioned [B, AB, ...] (about eps cond(M) of the target), not a lost direction
        warn(
            f"steer_discrete: [B, AB, ..., A^{{N-1}} B] is badly conditioned (cond = "
            f"{np.linalg.cond(M):.2g}): the inputs reach xf only to within {miss:.2g} (the "
            f"target and A^N x0 are of size {size:.2g}). Rescale the states, or use more steps "
            "or a longer sampling period.", IllConditionedWarning)
    elif miss > 1e-9 * size and steps >= n and is_controllable(A, B):
        # controllable (the PBH test), yet [B, AB, ...] lost its rank to rounding
        raise ControlInputError(
            f"steer_discrete: (A, B) is controllable, but [B, AB, ..., A^{{N-1}} B] is too badly "
            f"conditioned (cond = {np.linalg.cond(M):.2g}: in double precision it has lost rank) "
            f"for the inputs that reach xf to be computed (the best found misses it "
            f"by {miss:.2g}). Rescale the states, or sample more slowly (a larger dt in "
            "ctrlnb.c2d), so that the columns A^k B differ more.")
    elif miss > 1e-9 * size:
        raise NotControllableError(
            f"no input sequence of {steps} steps reaches xf from x0: xf - A^N x0 is not in the "
            "range of [B, AB, ..., A^{N-1} B]. Try more steps, or check "
            "ctrlnb.uncontrollable_modes(A, B).",
        )
    return stacked.reshape(steps, m)[::-1].copy()

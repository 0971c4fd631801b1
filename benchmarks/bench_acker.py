"""Accuracy of Ackermann's formula against the exact gain in rational arithmetic.

For random integer single-input systems of order 2..10 with distinct integer poles, the exact
gain ``K = [0 ... 0 1] M_A^-1 Phi(A)`` is computed with sympy Rationals; ctrlnb.acker,
python-control's acker and scipy's place_poles (through control.place) are compared with it.
"""

from __future__ import annotations

import time
import warnings

import control
import numpy as np
import sympy as sp

import ctrlnb

EPS = np.finfo(float).eps
ORDERS = range(2, 11)
RATIO_LIMIT = 2.0


def _system(rng: np.random.Generator, n: int):
    """A controllable integer pair (A, B) (exact rank test) and n distinct integer poles."""
    while True:
        A = rng.integers(-4, 5, size=(n, n))
        B = rng.integers(-4, 5, size=(n, 1))
        As, Bs = sp.Matrix(A), sp.Matrix(B)
        cols = [Bs]
        for _ in range(n - 1):
            cols.append(As * cols[-1])
        M = sp.Matrix.hstack(*cols)
        if M.rank() == n:
            poles = rng.choice(np.arange(-2 * n, 0), size=n, replace=False)
            return A.astype(float), B.astype(float), poles.astype(float), As, M


def _exact_gain(As: sp.Matrix, M: sp.Matrix, poles: np.ndarray) -> np.ndarray:
    """K = e_n^T M^-1 Phi(A) in rational arithmetic (Phi by Horner), rounded to float once."""
    n = As.shape[0]
    s = sp.Symbol("s")
    coeffs = sp.Poly(sp.prod([s - int(p) for p in poles]), s).all_coeffs()
    Phi = sp.zeros(n, n)
    for c in coeffs:
        Phi = Phi * As + c * sp.eye(n)
    e_n = sp.zeros(n, 1)
    e_n[-1] = 1
    w = M.T.LUsolve(e_n)
    K = w.T * Phi
    return np.array([float(k) for k in K], dtype=float)


def _rel_err(K, K_exact) -> float:
    K = np.asarray(K, dtype=float).ravel()
    if K.shape != K_exact.shape or not np.all(np.isfinite(K)):
        return np.inf
    return float(np.linalg.norm(K - K_exact) / np.linalg.norm(K_exact))


def _methods():
    def ours(A, B, p):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ctrlnb.IllConditionedWarning)
            return ctrlnb.acker(A, B, p)

    return {
        "ctrlnb.acker": ours,
        "control.acker": control.acker,
        "control.place (scipy)": control.place,
    }


def run(quick: bool = False) -> str:
    """Run the benchmark and return a Markdown section (prints progress)."""
    per_order = 12 if quick else 30
    rng = np.random.default_rng(20261212)
    methods = _methods()
    rows = []
    verdicts = []
    t_start = time.perf_counter()
    for n in ORDERS:
        errs = {name: [] for name in methods}
        conds = []
        for _ in range(per_order):
            A, B, poles, As, M = _system(rng, n)
            K_exact = _exact_gain(As, M, poles)
            conds.append(np.linalg.cond(ctrlnb.ctrb(A, B)))
            for name, fn in methods.items():
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        K = fn(A, B, poles)
                except Exception:  # a failure counts as an infinite error
                    K = None
                errs[name].append(np.inf if K is None else max(_rel_err(K, K_exact), EPS))
        med = {name: float(np.median(v)) for name, v in errs.items()}
        ratio = med["ctrlnb.acker"] / med["control.acker"]
        ok = ratio <= RATIO_LIMIT
        share = float(np.mean(np.array(errs["ctrlnb.acker"]) <= np.array(errs["control.acker"])))
        verdicts.append(ok)
        rows.append((n, per_order, float(np.median(conds)), med, ratio, share, ok))
        print(f"  bench_acker: order {n:2d}: ctrlnb {med['ctrlnb.acker']:.1e}, "
              f"python-control {med['control.acker']:.1e}, place {med['control.place (scipy)']:.1e}"
              f" (ratio {ratio:.2f}, {'PASS' if ok else 'FAIL'})", flush=True)
    elapsed = time.perf_counter() - t_start

    lines = [
        "## Ackermann's formula: accuracy against the exact gain",
        "",
        f"Random controllable integer systems (entries in [-4, 4], single input, seeded), "
        f"{per_order} per order, distinct integer poles in [-2n, -1]. The exact gain "
        "K = [0 ... 0 1] M_A^-1 Phi(A) is computed in sympy Rational arithmetic; each entry is the "
        "median over the systems of ||K - K_exact|| / ||K_exact|| (floored at machine epsilon, "
        "a failure counts as infinite). For one input the gain is unique, so scipy's "
        "place_poles is compared with the same exact K. The last column but one is the share of "
        "systems on which ctrlnb's error is at most python-control's.",
        "",
        "| order n | systems | median cond(M_A) | ctrlnb.acker | python-control acker | "
        "place (scipy) | ratio ctrlnb / python-control | ctrlnb at least as accurate | goal |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for n, count, cond, med, ratio, share, ok in rows:
        lines.append(
            f"| {n} | {count} | {cond:.1e} | {med['ctrlnb.acker']:.1e} | "
            f"{med['control.acker']:.1e} | {med['control.place (scipy)']:.1e} | {ratio:.2f} | "
            f"{share:.0%} | {'PASS' if ok else 'FAIL'} |"
        )
    overall = "PASS" if all(verdicts) else "FAIL"
    lines += [
        "",
        f"Goal: ctrlnb.acker no worse than python-control's acker at any order, meaning its "
        f"median relative error is at most {RATIO_LIMIT:g}x python-control's at every order "
        "(the factor allows for rounding noise between two O(cond(M_A) eps) methods on the same "
        f"systems). **{overall}** ({sum(verdicts)}/{len(verdicts)} orders). "
        f"Run time {elapsed:.1f} s{' (quick)' if quick else ''}.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run())

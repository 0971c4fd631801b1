"""Exact LTI simulation (ctrlnb.simulate_feedback) against scipy's solve_ivp on the notes' examples.

Each case is one of the MEC 560 closed loops. The exact simulator propagates plant and exosystem
states with one matrix exponential; the baseline integrates the same right-hand side (written as
plainly as the notes' MATLAB ``sys_dyn``) with ``solve_ivp(method="RK45", t_eval=t)``, at its
default tolerances and at tight ones, and, at the tight ones, the closed loop written as its
precomputed matrices, ``x' = A_cl x + c + F w(t)`` (one product per call instead of three or
four): the goal is judged against the faster of the two tight runs. Errors are measured against
closed forms computed independently of the exact simulator and of the plain right-hand side:
the textbook exponentials for the regulator and set point, and for the sinusoid cases
``x(t) = expm(A_cl t) (x0 - P w0) + P w(t)`` with ``P`` from the Sylvester equation
``A_cl P - P S = -F`` (the phasor particular solution; the precomputed right-hand side shares
its ``F``), evaluated with one ``expm`` per sample.
"""

from __future__ import annotations

import contextlib
import ctypes
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm, solve_sylvester

from ctrlnb import Sinusoid, augment_actuator, augment_integrator, simulate_feedback, stack

GOAL = 5.0
SMD_A = np.array([[0.0, 1.0], [-3.0, -2.0]])
DI_A = np.array([[0.0, 1.0], [0.0, 0.0]])
B2 = np.array([[0.0], [1.0]])
W = 2.0


def _sinusoid_closed_form(A_cl, F, omega, x0, t):
    S = np.array([[0.0, omega], [-omega, 0.0]])
    P = solve_sylvester(A_cl, -S, -F)
    Wt = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    return np.array([expm(A_cl * tk) @ (x0 - P @ Wt[0]) for tk in t]) + Wt @ P.T


def _cases():
    cases = []

    # 1. regulator: double integrator, poles -2, -3 (K = [6, 5]), x0 = [1, 0], t = 0:0.1:8
    t = np.round(np.arange(0, 8.0 + 1e-9, 0.1), 12)
    K = np.array([[6.0, 5.0]])
    closed = np.column_stack([3 * np.exp(-2 * t) - 2 * np.exp(-3 * t),
                              -6 * np.exp(-2 * t) + 6 * np.exp(-3 * t)])
    cases.append(dict(
        name="regulator (double integrator)", t=t, x0=np.array([1.0, 0.0]), closed=closed,
        exact=lambda t=t, K=K: simulate_feedback(DI_A, B2, K, [1, 0], t),
        rhs=lambda tt, x, K=K: DI_A @ x + B2 @ (-K @ x),
        closed_loop=_closed_loop_rhs(DI_A - B2 @ K),
    ))

    # 2. set point: spring-mass-damper, K = [3, 3], x_des = [4, 0], t = 0:0.1:5
    t = np.round(np.arange(0, 5.0 + 1e-9, 0.1), 12)
    K = np.array([[3.0, 3.0]])
    x_des = np.array([4.0, 0.0])
    closed = np.column_stack([2 - 6 * np.exp(-2 * t) + 4 * np.exp(-3 * t),
                              12 * np.exp(-2 * t) - 12 * np.exp(-3 * t)])
    cases.append(dict(
        name="set point (spring-mass-damper)", t=t, x0=np.zeros(2), closed=closed,
        exact=lambda t=t, K=K: simulate_feedback(SMD_A, B2, K, [0, 0], t, x_ref=[4, 0]),
        rhs=lambda tt, x, K=K: SMD_A @ x + B2 @ (-K @ (x - x_des)),
        closed_loop=_closed_loop_rhs(SMD_A - B2 @ K, c=B2 @ K @ x_des),
    ))

    # 3. sinusoid tracking with the error integrator, K = [24, 23, 7], r = sin(2t), t = 0:0.1:25
    A3, B3, E3 = augment_integrator(SMD_A, B2)
    K3 = np.array([[24.0, 23.0, 7.0]])
    r = Sinusoid(omega=W)
    t = np.round(np.arange(0, 25.0 + 1e-9, 0.1), 12)
    L_ref = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, W]])       # [0, r, r'] on w = [sin, cos]
    F = B3 @ K3 @ L_ref + E3 @ np.array([[1.0, 0.0]])
    closed = _sinusoid_closed_form(A3 - B3 @ K3, F, W, np.zeros(3), t)
    cases.append(dict(
        name="sinusoid tracking + integrator", t=t, x0=np.zeros(3), closed=closed,
        exact=lambda t=t: simulate_feedback(A3, B3, K3, np.zeros(3), t,
                                            x_ref=stack(0, r, r.diff()), disturbance=r, E=E3),
        rhs=lambda tt, x: (A3 @ x + B3 @ (-K3 @ (x - [0, np.sin(W * tt), W * np.cos(W * tt)]))
                           + E3[:, 0] * np.sin(W * tt)),
        closed_loop=_closed_loop_rhs(A3 - B3 @ K3, F=F),
    ))

    # 4. actuator dynamics u' = -5 (u - u_c), poles -2, -3, -4, -10, with u_ss in the reference
    A4, B4 = augment_actuator(A3, B3, 5.0)
    E4 = np.vstack([E3, [[0.0]]])
    K4 = _acker(A4, B4, [-2.0, -3.0, -4.0, -10.0])
    t = np.round(np.arange(0, 20.0 + 1e-9, 0.1), 12)
    # x_ref = [0, r, r', u_ss], u_ss = r'' + 2 r' + 3 r, on w = [sin, cos]
    L_ref4 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, W], [3.0 - W ** 2, 2 * W]])
    F4 = B4 @ K4 @ L_ref4 + E4 @ np.array([[1.0, 0.0]])
    closed = _sinusoid_closed_form(A4 - B4 @ K4, F4, W, np.zeros(4), t)
    x_ref4 = stack(0, r, r.diff(), r.diff(2) + 2 * r.diff() + 3 * r)

    def rhs4(tt, x):
        sw, cw = np.sin(W * tt), np.cos(W * tt)
        ref = np.array([0.0, sw, W * cw, -W ** 2 * sw + 2 * W * cw + 3 * sw])
        return A4 @ x + B4 @ (-K4 @ (x - ref)) + E4[:, 0] * sw

    cases.append(dict(
        name="actuator dynamics + integrator", t=t, x0=np.zeros(4), closed=closed,
        exact=lambda t=t: simulate_feedback(A4, B4, K4, np.zeros(4), t, x_ref=x_ref4,
                                            disturbance=r, E=E4),
        rhs=rhs4,
        closed_loop=_closed_loop_rhs(A4 - B4 @ K4, F=F4),
    ))
    return cases


def _closed_loop_rhs(A_cl, c=None, F=None):
    """``x' = A_cl x + c + F [sin(W t), cos(W t)]``: the closed loop as precomputed matrices,
    the best-written right-hand side for solve_ivp (``c``: a constant input; ``F``: the
    sinusoid's input matrix)."""
    if F is None:
        c = np.zeros(A_cl.shape[0]) if c is None else np.asarray(c, dtype=float)
        return lambda tt, x: A_cl @ x + c
    return lambda tt, x: A_cl @ x + F @ np.array([np.sin(W * tt), np.cos(W * tt)])


def _acker(A, B, poles):
    """Ackermann's formula in plain numpy (kept local so the benchmark stands on its own)."""
    n = A.shape[0]
    M = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(n)])
    phi = np.zeros_like(A)
    for c in np.real(np.poly(poles)):
        phi = phi @ A + c * np.eye(n)
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return np.linalg.solve(M.T, e_n)[None, :] @ phi


@contextlib.contextmanager
def _single_blas_thread():
    """Run OpenBLAS on one thread while timing (what threadpoolctl does, without the package).

    The matrices here are 2x2 to 5x5, which gain nothing from threads; on a busy machine a
    multi-threaded OpenBLAS made each small ``expm`` up to 30x slower (its idle threads compete
    for the cores). Yields True if a library was found and limited.
    """
    changed = []
    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "openblas" in line.lower()}
    except OSError:
        paths = set()
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for suffix in ("64_", "", "_64_"):
            get = getattr(lib, f"scipy_openblas_get_num_threads{suffix}", None)
            put = getattr(lib, f"scipy_openblas_set_num_threads{suffix}", None)
            if get is None or put is None:
                get = getattr(lib, f"openblas_get_num_threads{suffix}", None)
                put = getattr(lib, f"openblas_set_num_threads{suffix}", None)
            if get is not None and put is not None:
                old = int(get())
                put(ctypes.c_int(1))
                changed.append((put, old))
                break
    try:
        yield bool(changed)
    finally:
        for put, old in changed:
            put(ctypes.c_int(old))


def _median_time(fn, repeats, warmup=2):
    for _ in range(warmup):  # first calls pay for imports, caches and BLAS thread start-up
        fn()
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), out


def _measure(repeats):
    rows, verdicts = [], []
    for case in _cases():
        t, x0, closed = case["t"], case["x0"], case["closed"]
        span = (t[0], t[-1])
        t_exact, res = _median_time(case["exact"], repeats)
        err_exact = float(np.max(np.abs(res.x - closed)))
        t_def, sol_def = _median_time(
            lambda f=case["rhs"], span=span, x0=x0, t=t: solve_ivp(
                f, span, x0, method="RK45", t_eval=t), repeats)
        err_def = float(np.max(np.abs(sol_def.y.T - closed)))
        t_tight, sol_tight = _median_time(
            lambda f=case["rhs"], span=span, x0=x0, t=t: solve_ivp(
                f, span, x0, method="RK45", t_eval=t, rtol=1e-10, atol=1e-12), repeats)
        err_tight = float(np.max(np.abs(sol_tight.y.T - closed)))
        t_cl, sol_cl = _median_time(
            lambda f=case["closed_loop"], span=span, x0=x0, t=t: solve_ivp(
                f, span, x0, method="RK45", t_eval=t, rtol=1e-10, atol=1e-12), repeats)
        err_cl = float(np.max(np.abs(sol_cl.y.T - closed)))
        ratio_def, ratio_tight, ratio_cl = t_def / t_exact, t_tight / t_exact, t_cl / t_exact
        ok = min(ratio_tight, ratio_cl) >= GOAL and err_exact <= min(err_tight, err_cl)
        verdicts.append(ok)
        print(f"  {case['name']}: exact {t_exact * 1e3:.2f} ms (err {err_exact:.1e}), "
              f"RK45 {t_def * 1e3:.2f} ms (err {err_def:.1e}), tight RK45 {t_tight * 1e3:.2f} ms "
              f"(err {err_tight:.1e}) -> {ratio_tight:.1f}x, with A_cl {t_cl * 1e3:.2f} ms "
              f"(err {err_cl:.1e}) -> {ratio_cl:.1f}x", flush=True)
        rows.append(f"| {case['name']} | {t.size} | {t_exact * 1e3:.2f} | {err_exact:.1e} | "
                    f"{t_def * 1e3:.2f} | {err_def:.1e} | {ratio_def:.1f}x | "
                    f"{t_tight * 1e3:.2f} | {err_tight:.1e} | {ratio_tight:.1f}x | "
                    f"{t_cl * 1e3:.2f} | {err_cl:.1e} | {ratio_cl:.1f}x | "
                    f"{'PASS' if ok else 'FAIL'} |")
    return rows, verdicts


def run(quick: bool = False) -> str:
    """Time the exact simulator and solve_ivp on the notes' examples; return a Markdown section."""
    repeats = 3 if quick else 7
    print("bench_simulate: exact LTI simulator vs solve_ivp", flush=True)
    with _single_blas_thread() as limited:
        rows, verdicts = _measure(repeats)
    overall = "PASS" if all(verdicts) else "FAIL"
    blas = ("OpenBLAS was limited to one thread while timing (the matrices are at most 5x5; "
            "unlimited, a busy machine made each small expm up to 30x slower)"
            if limited else "BLAS threads were not limited (no OpenBLAS library was found)")
    lines = [
        "## Exact LTI simulation vs solve_ivp",
        "",
        f"Median wall time of {repeats} repeats (`time.perf_counter`) of "
        "`ctrlnb.simulate_feedback` (exact: plant and reference exosystem propagated with one "
        "matrix exponential on the uniform grid; the time includes input validation) and of "
        "`scipy.integrate.solve_ivp(method='RK45', t_eval=t)` on the same closed loop, at its "
        "default tolerances (rtol 1e-3, atol 1e-6) and tight ones (rtol 1e-10, atol 1e-12), "
        "the latter also with the closed loop as precomputed matrices, x' = A_cl x + c + "
        "F w(t) (\"A_cl RK45\": one product per call where the plain right-hand side, written "
        "as the notes' MATLAB sys_dyn, does three or four). "
        "Error: max |x - x_closed| over all samples and states, against closed forms (the "
        "exponentials of the regulator and set point; for the sinusoid cases the phasor "
        "particular solution from a Sylvester equation plus expm(A_cl t) of the transient, "
        "one expm per sample, independent of the exact simulator and of the plain right-hand "
        "side; the A_cl one shares F). Ratio: solve_ivp time / exact "
        f"time. Each function is called twice before timing; {blas}.",
        "",
        "| case | samples | exact ms | exact err | RK45 ms | RK45 err | ratio | "
        "tight RK45 ms | tight err | ratio | A_cl RK45 ms | A_cl err | ratio | goal |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"Goal: the exact simulator at least {GOAL:g}x faster than solve_ivp at equal or better "
        "error, judged against the faster of the two tight runs (the default-tolerance run is "
        f"shown for scale; its error is far larger): **{overall}** ({sum(verdicts)} of "
        f"{len(verdicts)} cases).",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run())

"""Two-link arm benchmarks (issue 4).

(a) The 10 s computed-torque tracking of a joint sinusoid at rtol 1e-8, atol 1e-10:
    ``ctrlnb.arm.simulate`` against python-control's ``input_output_response`` on a
    ``control.nlsys`` running the same model (the same lambdified M, C, N), the same law (the
    same ``computed_torque_law`` function) and the same tolerances, side by side in one run.
    Each one's trajectory error is measured against a much tighter reference solution
    (DOP853, rtol = atol = 1e-12). Goal: at least 20x faster, error at most 1e-6.
(b) The symbolic derivation and code generation, from cleared caches, and the first
    simulation in a fresh process (sympy import included).
(c) The notebook's explorer: median time from a slider change (``ex.set``) to the finished
    redraw, against the floor of redrawing the same figure with precomputed data.
    Goal: at most 1.5x.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
import warnings

import numpy as np

ROOT_GOAL_SPEEDUP = 20.0
GOAL_ERROR = 1e-6
GOAL_REDRAW = 1.5


def _setup():
    from ctrlnb.arm import JointSinusoid, TwoLinkArm, computed_torque
    arm = TwoLinkArm()
    ctl = computed_torque(arm, Kp=100.0, Kd=20.0)
    ref = JointSinusoid(amplitude=[0.8, 0.5], omega=[1.0, 2.0], offset=[0.0, 0.3])
    t = np.linspace(0.0, 10.0, 1001)
    x0 = np.array([0.3, 0.0, 0.0, 0.0])
    return arm, ctl, ref, t, x0


def python_control_system(arm, ctl, ref):
    """The same closed loop as a python-control ``nlsys``: same M, C, N code, same law function."""
    import inspect

    import control as ct

    from ctrlnb.arm import JointSinusoid
    from ctrlnb.arm.controllers import computed_torque_law
    from ctrlnb.arm.model import _numeric

    # the bare formula: the input checks a student's direct call gets are no part of a simulator
    law = inspect.unwrap(computed_torque_law)
    # the reference's bare formula too: JointSinusoid.__call__ checks its time argument (about
    # half of this loop's cost per call), and ctrlnb's generated loop inlines the sinusoid
    if type(ref) is not JointSinusoid:
        raise TypeError(f"python_control_system: a JointSinusoid reference; got {ref!r}")
    amp, omega, offset, phase = (np.array(v, dtype=float) for v in
                                 (ref.amplitude, ref.omega, ref.offset, ref.phase))

    def reference(t):
        s, c = np.sin(omega * t + phase), np.cos(omega * t + phase)
        return offset + amp * s, amp * omega * c, -amp * omega * omega * s

    mcn = _numeric().math.mcn
    Kp, Kd = ctl.gains["Kp"], ctl.gains["Kd"]
    zero, no_ki = np.zeros(2), np.zeros((2, 2))
    model, plant = ctl.model.params, arm.params

    def matrices(x, params):
        m11, m12, m22, c11, c12, c21, c22, n1, n2 = mcn(x[0], x[1], x[2], x[3], *params)
        return (np.array([[m11, m12], [m12, m22]]), np.array([[c11, c12], [c21, c22]]),
                np.array([n1, n2]))

    def updfcn(t, x, u, params):
        q, dq = x[:2], x[2:]
        qd, dqd, ddqd = reference(t)
        tau = law(*matrices(x, model), q, dq, qd, dqd, ddqd, zero, Kp, Kd, no_ki)
        M, C, N = matrices(x, plant)
        return np.concatenate([dq, np.linalg.solve(M, tau - C @ dq - N)])

    return ct.nlsys(updfcn, None, inputs=0, outputs=4, states=4, name="arm_closed_loop"), updfcn


def tracking_rows(quick: bool) -> dict:
    """Time and check both simulators on the same problem."""
    import control as ct
    from scipy.integrate import solve_ivp

    from ctrlnb.arm import simulate

    arm, ctl, ref, t, x0 = _setup()
    sys_cl, updfcn = python_control_system(arm, ctl, ref)
    rtol, atol = 1e-8, 1e-10
    print("  tight reference solution (DOP853, 1e-12)", flush=True)
    tight = solve_ivp(lambda tt, x: updfcn(tt, x, None, None), (t[0], t[-1]), x0,
                      method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t).y.T

    def ours():
        res = simulate(arm, ctl, ref, t, x0[:2], x0[2:], rtol=rtol, atol=atol)
        return np.hstack([res.q, res.dq])

    def theirs(method):
        def go():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                resp = ct.input_output_response(
                    sys_cl, t, 0, X0=x0, solve_ivp_method=method,
                    solve_ivp_kwargs={"rtol": rtol, "atol": atol})
            return np.asarray(resp.states).T
        return go

    runs = {"ctrlnb.arm.simulate (odeint/LSODA)": ours,
            "control.input_output_response (RK45)": theirs("RK45"),
            "control.input_output_response (LSODA)": theirs("LSODA")}
    for fn in runs.values():    # warm-up: ctrlnb's derivation and code generation, first calls
        fn()
    times = {name: [] for name in runs}
    last = {}
    rounds = 3 if quick else 7
    for k in range(rounds):                  # interleaved, so machine load hits all alike
        print(f"  round {k + 1}/{rounds}", flush=True)
        for name, fn in runs.items():
            for _ in range(5 if fn is ours else 1):
                start = time.perf_counter()
                last[name] = fn()
                times[name].append(time.perf_counter() - start)
    return {name: (statistics.median(times[name]), float(np.max(np.abs(last[name] - tight))))
            for name in runs}


def derivation_rows(quick: bool) -> dict:
    """Derivation and lambdify times from cleared caches; cold first simulation."""
    from ctrlnb.arm import JointSinusoid
    from ctrlnb.arm import controllers as C
    from ctrlnb.arm import mechanics as ME
    from ctrlnb.arm import model as M
    from ctrlnb.arm import simulation as S

    kinds = ("computed_torque", "slotine_li", "passivity_based")

    def once():
        M.derive.cache_clear()
        M._numeric.cache_clear()
        C._symbolic_law.cache_clear()
        C._compiled.cache_clear()
        S._closed_loop_code.cache_clear()
        t0 = time.perf_counter()
        M.derive()
        t1 = time.perf_counter()
        M._numeric()
        t2 = time.perf_counter()
        for kind in kinds:
            C._compiled(kind, "numpy")
        t3 = time.perf_counter()
        for kind in kinds:
            S._closed_loop_code(kind, False, False, JointSinusoid)
        t4 = time.perf_counter()
        ME.derive_with_mechanics.cache_clear()
        if not ME.derive_with_mechanics().agreement(M.derive()):
            raise AssertionError("sympy.physics.mechanics disagrees with derive()")
        return t1 - t0, t2 - t1, t3 - t2, t4 - t3, time.perf_counter() - t4

    samples = [once() for _ in range(2 if quick else 5)]
    derive, model, laws, loops, mechanics = (statistics.median(s[i] for s in samples)
                                             for i in range(5))
    code = ("import time; t0 = time.perf_counter(); import numpy as np; "
            "from ctrlnb.arm import JointSinusoid, TwoLinkArm, computed_torque, simulate; "
            "a = TwoLinkArm(); simulate(a, computed_torque(a, 100, 20), JointSinusoid(), "
            "np.linspace(0, 10, 1001), [0, 0], [0, 0]); print(time.perf_counter() - t0)")
    cold = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                check=True).stdout.split()[-1])
    return {"derive M, C, N (sympy Lagrangian)": derive,
            "lambdify model (M, C, N, forward dynamics, Mdot, energy; cse)": model,
            "lambdify 3 laws (NumPy, for torques on the output grid; cse)": laws,
            "generate 3 closed-loop right-hand sides (cse, scalar code, sinusoid inlined)": loops,
            "the check: sympy.physics.mechanics' LagrangesMethod, compared exactly": mechanics,
            "fresh process: import + first 10 s simulation": cold}


def explorer_timing(quick: bool) -> dict:
    """Time notebook 08's explorer. An explorer that does not import fails the benchmark (as in
    bench_notebooks): the goal's row would otherwise be left out without a verdict."""
    from ctrlnb.explorers import get
    from ctrlnb.widgets import time_redraw

    ex = get("08-two-link-tracking")()
    return time_redraw(ex, repeats=2 if quick else 5)


def run(quick: bool = False) -> str:
    """Run the arm benchmarks and return a Markdown section."""
    out = ["## Two-link arm: simulation speed, accuracy, derivation, explorer", ""]
    print("  (a) computed-torque tracking", flush=True)
    rows = tracking_rows(quick)
    ours_name = "ctrlnb.arm.simulate (odeint/LSODA)"
    ours_t, ours_err = rows[ours_name]
    best_other = min(sec for name, (sec, _) in rows.items() if name != ours_name)
    out += ["(a) 10 s computed-torque tracking (Kp = 100, Kd = 20) of a joint sinusoid, "
            "rtol 1e-8, atol 1e-10, 1001 output points, exact model. python-control runs the "
            "same closed loop as a `control.nlsys` (the same lambdified M, C, N, the same "
            "`computed_torque_law` function and the same sinusoid, law and reference without "
            "the input checks of a direct call); the error is the largest deviation of (q, q') "
            "from a DOP853 solution at rtol = atol = 1e-12. The runs are interleaved (five of "
            "ctrlnb per python-control run, in rounds) so that load on a shared machine hits "
            "all alike; the goal is checked against the faster python-control method.", "",
            "| simulator | median (ms) | ratio to ctrlnb | max error vs tight |",
            "|---|---:|---:|---:|"]
    for name, (sec, err) in rows.items():
        out.append(f"| {name} | {sec * 1e3:.1f} | {sec / ours_t:.1f}x | {err:.1e} |")
    speedup = best_other / ours_t
    verdict = "PASS" if speedup >= ROOT_GOAL_SPEEDUP and ours_err <= GOAL_ERROR else "FAIL"
    out += ["", f"Goal: >= {ROOT_GOAL_SPEEDUP:g}x faster than the faster python-control run and "
            f"error <= {GOAL_ERROR:g}: {speedup:.1f}x, error {ours_err:.1e} -> **{verdict}**", ""]

    print("  (b) derivation", flush=True)
    drows = derivation_rows(quick)
    out += ["(b) Symbolic derivation and code generation (medians from cleared caches), and a "
            "fresh interpreter's import plus first simulation.", "",
            "| step | time (ms) |", "|---|---:|"]
    out += [f"| {name} | {sec * 1e3:.0f} |" for name, sec in drows.items()]
    out.append("")

    print("  (c) explorer redraw", flush=True)
    timing = explorer_timing(quick)
    ratio = timing["ratio"]
    verdict = "PASS" if ratio <= GOAL_REDRAW else "FAIL"
    out += ["(c) Notebook 08 explorer: median time from a slider change (`Explorer.set`) to "
            "the finished PNG over a sweep of every control, against the floor of `update` "
            "+ render with the same data precomputed (`ctrlnb.widgets.time_redraw`).", "",
            "| redraw median (ms) | floor median (ms) | compute median (ms) | ratio | goal "
            "| result |", "|---:|---:|---:|---:|---:|---|",
            f"| {timing['redraw'] * 1e3:.1f} | {timing['floor'] * 1e3:.1f} "
            f"| {timing['compute'] * 1e3:.1f} | {ratio:.2f} | <= {GOAL_REDRAW} "
            f"| {verdict} |", ""]
    return "\n".join(out)


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))

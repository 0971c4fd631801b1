"""The numbers in the Markdown of ``notebooks/08-two-link-tracking.ipynb``, checked against what
the notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``).

Most numbers of this notebook are the zeros and small integers of its formulas. They are measured
on ctrlnb's arm and controllers: a closed loop's residual at random states (``_law_residual``),
its error matrix by finite differences (``_error_jacobian``), the factor of ``\\dot M - 2C`` that
makes it skew (``_skew_factor``), the tight constant of the storage function's decay
(``_storage_factor``), the simulated runs' final errors.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import scipy.linalg
import sympy as sp

from ctrlnb.arm import computed_torque_law, passivity_based
from ctrlnb.explorers import arm as arm_explorer
from markdown_checks import check, comments

_RNG_SEED = 8


# --------------------------------------------------------------------------- helpers


def _skew_factor(sym) -> float:
    """The c for which ``Mdot - c C`` is skew-symmetric, solved with sympy on the derivation."""
    c = sp.Symbol("c")
    S = sym.Mdot - c * sym.C
    equations = [sp.expand(x) for x in S + S.T if sp.expand(x) != 0]
    (solution,) = sp.solve(equations, c, dict=True)
    return float(solution[c])


def _random_states(k: int = 50, seed: int = _RNG_SEED) -> dict:
    rng = np.random.default_rng(seed)
    names = ("q", "dq", "qd", "dqd", "ddqd", "z")
    return {n: rng.uniform(-np.pi, np.pi, size=(k, 2)) for n in names}


def _law_residual(arm, ctl) -> float:
    """The largest residual, at random states, of the error equation the controller's law gives
    on the exact model: computed torque e~'' + K_D e~' + K_P e~ (+ K_I int e~) with e~ = q_d - q;
    Slotine-Li and passivity M s' + C s + K s with s = e' + Lambda e (K_D or K_v)."""
    x = _random_states()
    q, dq, qd, dqd, ddqd, z = (x[n] for n in ("q", "dq", "qd", "dqd", "ddqd", "z"))
    if ctl.kind == "computed_torque":
        Ki = ctl.gains["Ki"] if ctl.n_states else np.zeros((2, 2))
        tau = ctl.torque(q, dq, qd, dqd, ddqd, z if ctl.n_states else None)
        ddq = arm.forward_dynamics(q, dq, tau)
        residual = ((ddqd - ddq) + (dqd - dq) @ ctl.gains["Kd"].T + (qd - q) @ ctl.gains["Kp"].T
                    + z @ Ki.T)
    else:
        tau = ctl.torque(q, dq, qd, dqd, ddqd)
        ddq = arm.forward_dynamics(q, dq, tau)
        K = ctl.gains["Kd" if ctl.kind == "slotine_li" else "Kv"]
        residual = _filter_residual(arm, q, dq, ddq, qd, dqd, ddqd, ctl.gains["Lambda"], K)
    return float(np.abs(residual).max())


def _filter_residual(arm, q, dq, ddq, qd, dqd, ddqd, Lam, K) -> np.ndarray:
    """M(q) r' + C(q, q') r + K r with r = e' + Lambda e, e = q - q_d (k x 2 stacks)."""
    e, de, dde = q - qd, dq - dqd, ddq - ddqd
    r, dr = de + e @ Lam.T, dde + de @ Lam.T
    return (np.einsum("kij,kj->ki", arm.M(q), dr) + np.einsum("kij,kj->ki", arm.C(q, dq), r)
            + r @ K.T)


def _phi(arm, res, Lam, Kv) -> float:
    """The largest |Phi| = |M r' + C r + K_v r| along a simulated run (the arm's own q'')."""
    ddq = arm.forward_dynamics(res.q, res.dq, res.tau)
    return float(np.abs(_filter_residual(arm, res.q, res.dq, ddq, res.qd, res.dqd, res.ddqd,
                                         Lam, Kv)).max())


def _r(res, Lam) -> np.ndarray:
    return res.de + res.e @ Lam.T


def _final(values) -> float:
    """The largest |value| at the end of a run (rows are times)."""
    return float(np.abs(values[-1]).max())


def _jacobian(f, x0, h: float = 1e-6) -> np.ndarray:
    x0 = np.asarray(x0, dtype=float)
    cols = []
    for i in range(x0.size):
        dx = np.zeros_like(x0)
        dx[i] = h
        cols.append((np.asarray(f(x0 + dx)) - np.asarray(f(x0 - dx))) / (2 * h))
    return np.stack(cols, axis=1)


def _error_jacobian(arm, ctl) -> np.ndarray:
    """The computed-torque error system, measured by finite differences about a random
    reference: state [int e~; e~; e~'] (PID) or [e~; e~'] (PD), e~ = q_d - q."""
    x = _random_states(1, seed=_RNG_SEED + 1)
    qd, dqd, ddqd = x["qd"][0], x["dqd"][0], x["ddqd"][0]

    def f(state):
        z, et, det = (state[:2], state[2:4], state[4:]) if ctl.n_states else \
            (None, state[:2], state[2:])
        q, dq = qd - et, dqd - det
        ddq = np.ravel(arm.forward_dynamics(q, dq, ctl.torque(q, dq, qd, dqd, ddqd, z)))
        return np.concatenate(([et] if ctl.n_states else []) + [det, ddqd - ddq])

    x0 = np.concatenate([x["z"][0], 0.1 * x["q"][0], 0.1 * x["dq"][0]])
    return _jacobian(f, x0 if ctl.n_states else x0[2:])


def _per_joint(J, j: int) -> np.ndarray:
    """Joint j's block of an error matrix whose state stacks one 2-vector per order."""
    idx = [j + 2 * k for k in range(J.shape[0] // 2)]
    return J[np.ix_(idx, idx)]


@functools.lru_cache(maxsize=4)
def _storage_factor_cached(arm, Lam_key, Kv_key) -> float:
    Lam, Kv = np.array(Lam_key), np.array(Kv_key)
    pb = passivity_based(arm, Lambda=Lam, Kv=Kv)
    q2 = np.linspace(-np.pi, np.pi, 721)
    q = np.stack([np.zeros_like(q2), q2], -1)
    Ms = arm.M(q)
    lam_bar = np.linalg.eigvalsh(Ms).max()
    # r along the extreme directions of r^T Kv r / r^T M r at each q (generalised eigenvectors)
    r = np.concatenate([scipy.linalg.eigh(Kv, M)[1].T for M in Ms])
    q = np.repeat(q, 2, axis=0)
    zero = np.zeros_like(q)
    ddq = arm.forward_dynamics(q, r, pb.torque(q, r, q, zero, zero))   # e = 0, so r = q'
    V, Vdot = pb.lyapunov(arm, q, r, q, zero, zero, ddq)
    return float(np.min(-Vdot * lam_bar / (np.linalg.eigvalsh(Kv).min() * V)))


def _storage_factor(arm, pb) -> float:
    """The largest c with V_p' <= -c lambda_min(K_v) / lambda_bar V_p for every state, from
    ctrlnb's V_p and V_p' of the passivity controller on the exact arm (lambda_bar over q2)."""
    key = tuple(map(tuple, pb.gains["Lambda"])), tuple(map(tuple, pb.gains["Kv"]))
    return _storage_factor_cached(arm, *key)


def _grid(control) -> np.ndarray:
    return np.arange(control.min, control.max + control.step / 2, control.step)


@functools.lru_cache(maxsize=1)
def _sliders() -> dict:
    return {c.name: c for c in arm_explorer.explorer().controls}


def _on_grid(value: float, control) -> bool:
    return bool(np.isclose(_grid(control), value).any())


def _suggested(md, phrase: str, slider: str) -> float:
    """A value the reader is asked to set: named a suggestion, and on the slider's grid."""
    md.states(phrase, "suggestion")
    value = md.given(phrase)
    control = _sliders()[slider]
    md.holds(phrase.replace("{", "").replace("}", ""), _on_grid(value, control),
             f"the {slider} slider runs {control.min:g} to {control.max:g} in steps of "
             f"{control.step:g}")
    return value


def _two_lyapunov(ns):
    run = ns.after("fig-two-lyapunov")
    return run["arm"], run["pb"], run["res_pb"], _r(run["res_pb"], run["pb"].gains["Lambda"])


# --------------------------------------------------------------------------- the checks


@check("08-740d5d3a")
def _header(md, ns):
    """The header and what you will learn."""
    md.states("ch. {8})", "notes")
    md.design(r"$\dot M - {2}C$ is skew-symmetric", _skew_factor(ns.after("e2d48915")["sym"]))
    errata = [s for s in ns.run.markdown.values() if s.startswith("> **Erratum")]
    md.holds("eight errata", len(errata) == 8, f"{len(errata)} erratum cells")


@check("08-736c2146")
def _model(md, ns):
    """Section 1, the model: the angles' convention and the Lagrangian."""
    arm = ns.after("4b45be0b")["arm"]
    q = np.array([0.3, 0.5])
    elbow, tip = arm.positions(q)
    angles = [np.arctan2(elbow[1], elbow[0]), np.arctan2(*(tip - elbow)[::-1])]
    relative = [(i + 1, j + 1) for i in range(2) for j in range(2)
                if i != j and np.isclose(angles[i] - angles[j], q[1])]
    md.design("the angle of link {2}\nrelative to link {1}", relative[0] if relative else [0, 0])
    md.holds("measured from the horizontal", bool(np.isclose(angles[0], q[0])),
             f"link 1 at {angles[0]:.3g} rad for q1 = {q[0]}")
    # m22 = m2 lc2^2 (sin^2 + cos^2 of q1 + q2) + I2 before the reduction: the factor the
    # derivation leaves is the 1 (an expression in q if it left sin^2 + cos^2 unreduced)
    p = ns["sym"].params
    unit = sp.expand((ns["sym"].M[1, 1] - p["I2"]) / (p["m2"] * p["lc2"] ** 2))
    md.design(r"\sin^2 + \cos^2 = {1}$", float(unit) if unit.is_number else np.nan)


@check("08-c36b36db")
def _spong_closed_form(md, ns):
    """Spong's closed form of M, C and N."""
    sym = ns["sym"]
    p = sym.params
    term = p["l1"] * p["lc2"] * p["m2"] * sp.cos(sym.q[1])
    md.design(r"+ {2} l_1 l_", float(sp.expand(sym.M[0, 0]).coeff(term)))
    md.design(r"-h\dot q_1 & {0}\end", float(sym.C[1, 1]))
    agree = all(sp.simplify(a - b) == sp.zeros(*a.shape) for a, b in
                ((sym.M, ns["spong_M"]), (sym.C, ns["spong_C"]), (sym.N, ns["spong_N"])))
    md.holds("The derivation agrees", agree, "a difference from the derivation")


@check("08-mechanics-derivation")
def _mechanics(md, ns):
    """The second derivation, by sympy.physics.mechanics: the torques it applies to the links,
    and that it agrees with derive()."""
    mech, sym = ns.after("mechanics-agreement")["mech"], ns["sym"]
    tau1, tau2 = mech.tau

    def links(symbol, sign) -> list:        # the links whose torque has sign * symbol; NaN: none
        return [k for k, torque in mech.torques.items()
                if sp.expand(torque).coeff(symbol) == sign] or [np.nan]

    md.design(r"base motor on link {1};", *links(tau1, 1))
    md.design(r"on link {2}, and its", *links(tau2, 1))
    md.design(r"reaction $-\tau_2$ on link {1};", *links(tau2, -1))
    # by virtual work these loads are the generalized forces tau themselves: d f / d tau = I
    jacobian = sp.Matrix(mech.forcing).jacobian(mech.tau)
    md.holds("the motors' torques", jacobian == sp.eye(2), f"d f / d tau = {jacobian}")
    agreement = mech.agreement(sym)
    md.holds("compared exactly", bool(agreement), repr(agreement))
    doubled = mech.agreement(replace(sym, N=2 * sym.N))
    md.holds("shows the check failing", doubled == (True, False), repr(doubled))


@check("08-b94721eb")
def _properties(md, ns):
    """The properties the proofs need, and the arm used from here on."""
    arm, samples, Sn = ns["arm"], ns["samples"], ns["Sn"]
    rng = np.random.default_rng(_RNG_SEED)
    dq = rng.uniform(-1, 1, size=samples.shape)
    md.greater(r"($T > {0}$ whenever", arm.energy(samples, dq)[0].min())
    md.design(r"whenever $\dot q \ne {0}$)", np.abs(arm.energy(samples, 0 * dq)[0]).max())
    factor = _skew_factor(ns["sym"])
    md.design(r"$\dot M - {2}C$ is **skew-symmetric**", factor)
    x = rng.normal(size=(100, 2))
    md.design(r"$x^T(\dot M - {2}C)x = {0}$", factor,
             float(np.abs(np.einsum("ki,ij,kj->k", x, Sn, x)).max()))
    md.design("two uniform rods, {1} kg and 1 m", arm.m1, arm.m2)
    md.design("1 kg and {1} m each", arm.l1, arm.l2)
    md.design("= {0.5}$ m,", arm.lc1, arm.lc2)
    md.design("$I_i = {1/12}$ kg", arm.I1, arm.I2)
    md.design("$g = {9.81}$ m/s", arm.g)


@check("08-cc5ec9d8")
def _computed_torque(md, ns):
    """Section 2, inverse dynamics: inner loop, outer loop and the PD gains."""
    arm, pd = ns["arm"], ns["pd"]
    zero = np.zeros((2, 2))

    def inner(v):                    # x = [q; q'], the inner loop's input a_q
        q, dq, a = v[:2], v[2:4], v[4:]
        tau = computed_torque_law(arm.M(q), arm.C(q, dq), arm.N(q), q, dq, q, dq, a, 0 * q,
                                  zero, zero, zero)
        return np.concatenate([dq, np.ravel(arm.forward_dynamics(q, dq, tau))])

    J = _jacobian(inner, [0.4, -0.7, 0.3, 0.9, 1.5, -2.0])
    A, B = J[:, :4], J[:, 4:]
    md.design(r" {0} & I \\ {0} & {0}\end", [np.abs(A[:2, :2]).max(), np.abs(A[2:, :2]).max(),
                                              np.abs(A[2:, 2:]).max()])
    md.design(r" {0} \\ I\end", np.abs(B[:2]).max())
    md.holds("decoupled double integrators",
             np.allclose(A[:2, 2:], np.eye(2)) and np.allclose(B[2:], np.eye(2)), f"A = {A}")
    md.design(r"K_P\tilde e = {0}, \qquad", _law_residual(arm, pd))
    Jpd = _error_jacobian(arm, pd)
    md.design(r" {0} & I \\ -K_P & -K_D\end", np.abs(Jpd[:2, :2]).max())
    Kp, Kd = np.diag(pd.gains["Kp"]), np.diag(pd.gains["Kd"])
    md.holds("A - BK", np.allclose(Jpd, np.block([[zero, np.eye(2)], [-pd.gains["Kp"],
                                                                      -pd.gains["Kd"]]])),
             f"{Jpd}")
    for j in range(2):
        poles = np.roots([1.0, Kd[j], Kp[j]]).real
        md.design(r"$K_P = {100}$, $K_D = {20}$ both poles sit at ${-10}$",
                  [Kp[j], Kd[j], poles[0]])
        md.design(r"$K_P = {100}$, $K_D = {20}$ both poles sit at ${-10}$",
                  [Kp[j], Kd[j], poles[1]])
    md.holds("critically damped", bool(np.allclose(Kd**2, 4 * Kp)), f"K_D^2 = {Kd**2}")


@check("08-8d6ae067")
def _pd_closed_form(md, ns):
    """The PD error's closed form for the double pole."""
    pd = ns["pd"]
    Kp, Kd = np.diag(pd.gains["Kp"]), np.diag(pd.gains["Kd"])
    poles = np.concatenate([np.roots([1.0, Kd[j], Kp[j]]).real for j in range(2)])
    md.design("double pole at ${-10}$", poles)
    md.design(r"(\dot e_0 + {10} e_0)", -poles)
    md.design(r"\big)e^{{{-10}t}}$", poles)
    md.holds("the error obeys the linear equation exactly",
             bool(np.allclose(ns["res_pd"].e, ns["closed_form"], atol=1e-7)), "a difference")


@check("08-9a9815bc")
def _pid(md, ns):
    """With integral action (PID): the error equation."""
    pid_ctl = ns.after("61c7da31")["controllers"]["computed torque PID"]
    md.design(r"K_I\int\tilde e = {0}$", _law_residual(ns["arm"], pid_ctl))


@check("08-692d3663")
def _routh(md, ns):
    """The Routh conditions and the PID error matrix."""
    pid = ns["pid"]
    (kd_zero,) = sp.solve(pid.routh[1], pid.Kd)
    (ki_zero,) = sp.solve(pid.routh[3], pid.Ki)
    (kp_bound,) = sp.solve(pid.routh[2], pid.Kp)
    md.design(r"$K_D > {0}$, $K_D K_P > K_I$ and $K_I > {0}$ ($K_P > {0}$ then follows)",
             [float(kd_zero), float(ki_zero), float(kp_bound.subs(pid.Ki, ki_zero))])
    pid_ctl = ns.after("61c7da31")["controllers"]["computed torque PID"]
    J = _error_jacobian(ns["arm"], pid_ctl)
    for j in range(2):
        Z = _per_joint(J, j)
        md.design(r"{0} & {1} & {0}\\ {0} & {0} & {1}\\ -K_I & -K_P & -K_D", Z[:2].ravel())
        gains = [pid_ctl.gains[k][j, j] for k in ("Ki", "Kp", "Kd")]
        md.holds("-K_I & -K_P & -K_D", bool(np.allclose(Z[2], -np.array(gains))),
                 f"last row {Z[2]}")


@check("08-ab5b0868")
def _payload(md, ns):
    """Why integrate: the unmodelled payload."""
    arm, heavy = ns["arm"], ns["heavy"]
    md.design("unmodelled {0.3} kg payload", heavy.m2 - arm.m2)
    md.design("tip ({30} % of", 100 * (heavy.m2 - arm.m2) / arm.m2)
    res = ns["res_pd_heavy"]
    q = res.q[-1]
    e_tilde = -res.e[-1]
    balance = arm.M(q) @ ns["pd"].gains["Kp"] @ e_tilde - (heavy.N(q) - arm.N(q))
    md.holds("must balance the difference", bool(np.abs(balance).max() < 1e-3 * 20),
             f"off by {balance}")
    md.holds("The integral removes it", _final(ns["res_pid_heavy"].e) < 1e-4,
             f"final PID error {ns['res_pid_heavy'].e[-1]}")


@check("08-4da2fe68")
def _slotine_li(md, ns):
    """Section 3, Lyapunov-based control (Slotine-Li) and its proof."""
    arm, sl, res = ns["arm"], ns["sl"], ns["res_sl"]
    Lam, Kd = sl.gains["Lambda"], sl.gains["Kd"]
    md.greater("$K_D = K_D^T > {0}$ a constant", np.linalg.eigvalsh(Kd).min())
    residual = _law_residual(arm, sl)
    md.design(r"K_D\sigma = {0}$:", residual)
    md.design(r"C(q, \dot q)\sigma + K_D\sigma = {0}.$$", residual)
    md.exact(r"if $\sigma \to {0}$ then $e \to {0}$", [_final(_r(res, Lam)), _final(res.e)])
    P = Lam.T @ Kd
    rng = np.random.default_rng(_RNG_SEED)
    e, de = rng.normal(size=(2, 20, 2))
    ratio = (np.einsum("ki,ij,kj->k", de, P, e) + np.einsum("ki,ij,kj->k", e, P, de)) \
        / np.einsum("ki,ij,kj->k", e, P, de)           # d/dt (e^T P e) / (e^T P e')
    md.design(r"\tfrac12\sigma^T\dot M\sigma + {2}e^T P\dot e", ratio)
    md.design(r"\tfrac12\sigma^T(\dot M - {2}C)\sigma", _skew_factor(ns["sym"]))
    md.design(r"K_D\sigma + {2}e^T\Lambda^T K_D\dot e", ratio)
    md.below_about(r"\Lambda e \le {0},$$", res.Vdot.max())


@check("08-46b0c291")
def _passivity(md, ns):
    """Section 4, passivity-based control and how it relates to Slotine-Li."""
    arm, pb, res, r = ns["arm"], ns["pb"], ns["res_pb"], ns["r"]
    md.greater("$K_v = K_v^T > {0}$, if", np.linalg.eigvalsh(pb.gains["Kv"]).min())
    md.exact(r"for all $T$, then $r \to {0}$ (provided", _final(r))
    md.greater(r"\int_0^T r^T\Phi\,dt \ge {0}$,", res.V.min())     # Phi = 0, beta = 0
    md.design(r"(\dot M - {2}C) r", _skew_factor(ns["sym"]))
    md.below_about(r"-r^T K_v r \le {0}.$$", res.Vdot.max())
    phi = _phi(arm, res, pb.gains["Lambda"], pb.gains["Kv"])
    md.design(r"The special case $\Phi = {0}$:", phi)
    md.design("C r + K_v r = {0}.$$", _law_residual(arm, pb))
    md.design(r"{2}\lambda", _storage_factor(arm, pb))
    md.exact("so $r \\to {0}$ exponentially, and\n$e \\to {0}$ exponentially",
             [_final(r), _final(res.e)])
    md.holds("the same torque", bool(np.allclose(res.q, ns["res_sl"].q)),
             "Slotine-Li and passivity-based runs differ")


@check("08-48257e41")
def _mismatch_setup(md, ns):
    """Section 5, model mismatch: the runs."""
    payloads = [100 * row["payload"] for row in ns["rows"]]
    md.design("point mass of {0} to {50} %", [min(payloads), max(payloads)])
    t0 = ns["t10"][0]
    md.design(r"($q({0}) = q_d({0})$, $\dot q({0}) = \dot q_d({0})$)", [t0] * 4)
    qd, dqd, _ = ns["ref"](t0)
    md.holds("The run starts on the reference",
             bool(np.allclose(ns["qd0"], qd) and np.allclose(ns["dqd0"], dqd)), "another start")


@check("08-4b19fd9a")
def _mismatch_results(md, ns):
    """The table's reading, and section 6, torque saturation."""
    rows = ns["rows"]
    by = {}
    for row in rows:
        by.setdefault(row["controller"], {})[row["payload"]] = row
    fractions = sorted(by["computed torque PD"])
    md.design("With the exact model ({0} %)", 100 * fractions[0])
    md.holds("tracks perfectly", max(by[c][fractions[0]]["rms_error"] for c in by) < 1e-6,
             "an error at 0 %")
    loaded = fractions[1:]
    cut = [100 * (1 - by["computed torque PID"][f]["rms_error"]
                  / by["computed torque PD"][f]["rms_error"]) for f in loaded]
    md.exact("by\n{40}–{47} %", [min(cut), max(cut)])
    md.states("[Try this](#Try-this) {6})", "course")
    for key in ("rms_error", "peak_error"):
        md.holds("less than half the PD's RMS and peak error",
                 all(by["Slotine-Li"][f][key] < 0.5 * by["computed torque PD"][f][key]
                     for f in loaded), f"Slotine-Li's {key}")
    md.holds("identical to passivity-based",
             all(by["Slotine-Li"][f] | {"controller": ""} == by["passivity-based"][f]
                 | {"controller": ""} for f in fractions), "different rows")
    per_mass = [by[c][f]["rms_error"] / f for c in by for f in loaded]
    md.holds("roughly in proportion to it",
             all(max(v) < 1.25 * min(v) for v in
                 ([by[c][f]["rms_error"] / f for f in loaded] for c in by)), f"{per_mass}")
    md.holds("The peak torques barely differ",
             all(max(by[c][f]["peak_torque"] for c in by)
                 < 1.05 * min(by[c][f]["peak_torque"] for c in by) for f in fractions),
             "peak torques apart by 5 % or more")
    limited = ns["limited"]
    peaks = np.abs(limited.tau).max(axis=0)
    order = np.argsort(-peaks)
    md.design("limits of {25} N m (joint {1}) and {8} N m\n(joint {2})",
              [peaks[order[0]], order[0] + 1, peaks[order[1]], order[1] + 1])
    md.holds("with and without limits",
             bool(np.all(np.abs(limited.tau_command).max(axis=0) > peaks)),
             "a joint never reaches its limit")


@check("08-d00e66e6")
def _animation(md, ns):
    """Section 7, the animation."""
    arm, heavy = ns["arm"], ns["heavy"]
    md.design("unmodelled {30} % payload", 100 * (heavy.m2 - arm.m2) / arm.m2)
    md.states("quintic move of section {2}", "course")


@check("08-94b01668")
def _errata_intro(md, ns):
    """The Errata heading."""
    md.states("Spong ch. {8};", "notes")


@check("08-ae1aa0de")
def _erratum_pid_order(md, ns):
    """Erratum 8.2, the PID error equation's order and labels."""
    md.states(r"\frac{{{1}}}{{s^3", "notes")
    arm, res = ns["arm"], ns["res"]
    Kp_, Kd_, Ki_ = ns["Kp_"], ns["Kd_"], ns["Ki_"]
    ddq = arm.forward_dynamics(res.q, res.dq, res.tau)
    # e~'' + K_D e~' + K_P e~ + K_I int e~ along the simulated arm (e~ = -e); the third- and
    # fourth-order equations are its first and second derivatives
    second = (res.ddqd - ddq) - Kd_ * res.de - Kp_ * res.e + Ki_ * res.z
    third = np.gradient(second, res.t, axis=0)
    md.design(r"K_I\tilde e = {0}$, characteristic", np.abs(third).max())
    md.design(r" = {0}$, true but redundant", np.abs(np.gradient(third, res.t, axis=0)).max())
    md.states("(derived by sympy in section {2})", "course")
    pid = ns["pid"]
    (e_t,) = [f for f in pid.equation.atoms(sp.Function) if f.args]
    t = e_t.args[0]
    fourth = sp.diff(pid.equation, t).subs(e_t, sp.exp(pid.s * t)).doit()
    fourth = sp.simplify(fourth / sp.exp(pid.s * t))
    gains = {pid.Kp: Kp_, pid.Kd: Kd_, pid.Ki: Ki_}
    roots4 = np.roots([float(c) for c in sp.Poly(fourth.subs(gains), pid.s).all_coeffs()])
    roots3 = np.roots([float(c) for c in sp.Poly(pid.polynomial.subs(gains),
                                                 pid.s).all_coeffs()])
    extra = [x for x in roots4 if np.abs(roots3 - x).min() > 1e-6]
    md.design("its extra root $s = {0}$", np.abs(extra).max() if extra else np.nan)
    md.design("$p$, {3} as 4)", sp.degree(pid.polynomial, pid.s))
    md.states("3 as {4})", "notes")
    md.design("$K_P = {100}$, $K_D = {20}$, $K_I = {200}$ the correct", [Kp_, Kd_, Ki_])
    correct = sorted(roots3, key=lambda x: abs(x.imag))
    md.close(r"poles ${-13.8}$ and ${-3.1} \pm {2.2}j$",
             [correct[0].real, correct[1].real, abs(correct[1].imag)])
    md.close(r"poles ${-13.8}$ and ${-3.1} \pm {2.2}j$",
             [correct[0].real, correct[2].real, abs(correct[2].imag)])
    swapped = np.roots([float(c) for c in sp.Poly(
        pid.polynomial.subs({pid.Kp: Kd_, pid.Kd: Kp_, pid.Ki: Ki_}), pid.s).all_coeffs()])
    swapped = sorted(swapped, key=lambda x: abs(x.imag))
    md.close(r"has ${-99.8}$ and ${-0.09} \pm {1.41}j$",
             [swapped[0].real, swapped[1].real, abs(swapped[1].imag)])
    x0 = ns["x0"]
    joints = [j + 1 for j in range(2) if np.isclose(x0[1], -res.e[0, j])]
    md.design("predicts joint {1}'s error", joints[0] if len(joints) == 1 else np.nan)
    gaps = {}
    for name, (a2, a1) in {"correct": (Kd_, Kp_), "swapped": (Kp_, Kd_)}.items():
        A = np.array([[0, 1, 0], [0, 0, 1], [-Ki_, -a1, -a2]])
        predicted = np.array([scipy.linalg.expm(A * tk) @ x0 for tk in res.t])[:, 1]
        gaps[name] = np.max(np.abs(predicted + res.e[:, 0]))
    md.holds("that the arm does not show", gaps["swapped"] > 0.01 > 100 * gaps["correct"],
             f"prediction gaps {gaps}")


@check("08-8aaccbd7")
def _erratum_pid_matrix(md, ns):
    """Erratum 8.3, the sign of -K_I in the error matrix."""
    md.states(r" {0} & {1} & {0} \\ {0} & {0} & {1} \\ k_", "notes")
    pid_ctl = ns.after("61c7da31")["controllers"]["computed torque PID"]
    J = _error_jacobian(ns["arm"], pid_ctl)
    for j in range(2):
        md.design(r" {0} & {1} & {0} \\ {0} & {0} & {1} \\ -K_I", _per_joint(J, j)[:2].ravel())
    md.holds("always has a positive real", bool(np.linalg.eigvals(ns["A"]).real.max() > 0),
             f"eigenvalues {np.linalg.eigvals(ns['A'])}")


@check("08-c22c95ea")
def _erratum_commuting_gains(md, ns):
    """Erratum 8.4, Lambda^T K_D symmetric."""
    md.states(r"\Lambda^T K_D > {0}$. $\Rightarrow", "notes")
    P = ns["P"]
    md.holds("need not even be positive definite",
             bool(np.linalg.eigvalsh((P + P.T) / 2).min() < 0), "a positive definite part")


@check("08-797e8fb8")
def _erratum_vdot_zero(md, ns):
    """Erratum 8.5, V' = 0 does not mean e = 0."""
    res, Lam, Kd = ns["res"], ns["Lam"], ns["Kd"]
    r = _r(res, Lam)
    vdot = np.abs(res.Vdot).max()
    md.design(r"$\dot V = {0}$ does not mean", vdot)
    md.greater("does not mean $e = {0}$.", np.abs(res.e[0]).max())
    md.states("e = {0}, e = {0}", "notes")
    md.below_about(r"K_v r \le {0}$ and", res.Vdot.max())
    md.exact(r"and $\dot V = {0}$ iff $r = {0}", [vdot, np.abs(r).max()])
    md.states(r"\Rightarrow e = {0},\ \dot e = {0}$.", "notes")
    md.exact(r"r = \dot e + \Lambda e = {0}$ only says", np.abs(r).max())
    # limits: the run's last values are about 1e-9, on either side of exact's "equal" bound
    # with the rounding of the integrator, so they are claimed as design's 1e-6
    md.design(r"and $e \to {0}$ follows in two steps", _final(res.e))
    md.design(r"$r \to {0}$ (the", _final(r))
    md.design(r"for $\Phi = {0}$ exponentially", _phi(ns["arm"], res, Lam, Kd))
    md.design("loop on $r = {0}$ with", np.abs(r[0]).max())
    md.greater(r"with $e \neq {0}$:", np.abs(res.e[0]).max())
    md.design("e({0})$.", res.t[0])
    decay = np.array([scipy.linalg.expm(-Lam * tk) @ res.e[0] for tk in res.t])
    md.holds("it decays as", bool(np.allclose(res.e, decay, atol=1e-7)), "another decay")


@check("08-5e17c516")
def _erratum_final_value(md, ns):
    """Erratum 8.6, the final-value theorem needs sE(s)."""
    s, w, E_pid = ns["s"], ns["w"], ns["E_pid"]
    md.design("so the PID's error goes to ${0}$ and", float(sp.limit(s * E_pid, s, 0)),
             expm=ns["z10"][1])
    # the disturbance input b of z' = A z + b w that gives the notebook's E(s)
    A = sp.Matrix(ns["A_pid"]).applyfunc(sp.nsimplify)
    gains = {ns["kp"]: -A[2, 1], ns["kd"]: -A[2, 2], ns["ki"]: -A[2, 0]}
    b = sp.Matrix(sp.symbols("b0:3"))
    Z = (s * sp.eye(3) - A).LUsolve(b) * w / s
    numerator = sp.numer(sp.together(Z[1] - E_pid.subs(gains)))
    (solution,) = sp.solve(sp.Poly(numerator, s).all_coeffs(), list(b), dict=True)
    md.design(r"$\dot z = A z + [{0};\ {0};\ w]$", [float(solution[b[0]]), float(solution[b[1]])])
    md.holds("solved exactly with the matrix exponential", solution[b[2]] == 1,
             f"b = {solution}")


@check("08-d1f732ae")
def _erratum_barbalat(md, ns):
    """Erratum 8.7, the passivity theorem needs more than V' <= 0."""
    arm, pb, res_pb, r = _two_lyapunov(ns)
    md.below_about(r"more than $\dot V \le {0}$ to conclude", res_pb.Vdot.max())
    md.exact(r"to conclude $r \to {0}$.**", _final(r))
    md.states(r"for all $T > {0}$ and for some $\beta \ge {0}$, then as $t \to \infty$, "
              r"$r(t) \to {0}$" + '", proved by "' + r"$\dot V = -r^T K_v r \le {0}$" + '".',
              "notes")
    bumps, k_b, h_b, t_b, work = ns["bumps"], ns["k_b"], ns["h_b"], ns["t_b"], ns["work"]
    beta = md.given(r"holds with $\beta = {1}$ for every")
    md.holds("The hypothesis holds", bool(work.max() <= beta), f"sup int r Phi = {work.max()}")
    r_T = bumps(t_b[1:])[0]                           # r at the nodes T of ``work``
    md.greater(r"*Correct:* $V \ge {0}$ with", np.min(0.5 * r_T**2 + beta - work))
    md.design(r"\le V({0})$ is finite", res_pb.t[np.argmax(res_pb.V)])
    heights = bumps(k_b.astype(float))[0]
    md.greater("does not make $r$ go to {0}.", heights.min())
    md.design(r"the controller uses, $\Phi = {0}$",
             _phi(arm, res_pb, pb.gains["Lambda"], pb.gains["Kv"]))
    md.design(r"{2}\lambda", _storage_factor(arm, pb))
    md.exact(r"so $r \to {0}$ **exponentially**, and then $e \to {0}$ exponentially",
             [_final(r), _final(res_pb.e)])
    # the example: Phi = M r' + (C + K_v) r, fitted on the notebook's Phi
    (m_fit, k_fit), *_ = np.linalg.lstsq(np.stack([ns["r_mid_dot"], ns["r_mid"]], 1), ns["Phi"],
                                         rcond=None)
    md.design("case $M = {1}$, $C", m_fit)
    md.states("$C = {0}$, $K_v", "convention")        # 1-D, no Coriolis: not separable from K_v
    md.design("$K_v = {1}$: $r$", k_fit)
    md.design(r"unit bumps at $t = {1}, {2}, {3}, \dots$", k_b[:3])
    md.holds("unit bumps", bool(np.allclose(heights, 1)), f"heights {heights}")
    md.design("$h_k = {2}^", h_b[:-1] / h_b[1:])
    md.design("yet $r(k) = {1}$ for every", heights)
    md.design(r"slopes $\pm {1}/h_k$", np.abs(bumps(k_b - h_b / 2)[1]) * h_b,
             falling=np.abs(bumps(k_b + h_b / 2)[1]) * h_b)
    md.design("the first {12} bumps", len(k_b))


@check("08-b1cbb099")
def _erratum_feedforward(md, ns):
    """Erratum 8.8, the outer loop needs q_d''."""
    amp_fitted, amp_predicted = ns["amp_fitted"], ns["amp_predicted"]
    md.greater("which no longer goes to {0}.", amp_fitted)
    md.holds("it settles to the amplitude", bool(np.allclose(amp_fitted, amp_predicted,
                                                             rtol=0.02)),
             f"fitted {amp_fitted}, predicted {amp_predicted}")
    md.states("Below: section {2}'s run", "course")


@check("08-5c015203")
def _note_garbled_ocr(md, ns):
    """The note on the garbled OCR."""
    md.states("Spong ch. {8} there", "notes")
    md.states(r" -\Lambda & {0} \\ {0} & -\Lambda\end", "notes")
    md.exact(r"with $r \to {0}$;", _final(_two_lyapunov(ns)[3]))


@check("08-a6b0f515")
def _explore(md, ns):
    """The Explore section: what the explorer simulates."""
    T, Q0, ref = arm_explorer.T, arm_explorer.Q0, arm_explorer.REFERENCE
    md.design("over {5} s", T[-1])
    md.states("sections {2}–{4}", "course")
    md.design("starting {0.2} rad off", np.abs(Q0 - ref(T[0])[0]))
    md.holds("the sinusoid of sections",
             bool(np.allclose(np.concatenate(ref(T)), np.concatenate(ns["ref"](T)))),
             "another reference")


@check("08-d4123aa7")
def _try_this_and_summary(md, ns):
    """Try this, and the Summary."""
    sliders = _sliders()
    pid = ns["pid"]
    second = sp.cancel(pid.polynomial.subs(pid.Ki, 0) / pid.s)        # s^2 + K_D s + K_P
    disc = sp.discriminant(second, pid.s)
    md.design("($K_D^2 = {4}K_P$)", float(-sp.expand(disc).coeff(pid.Kp)))
    # the error's modes at the explorer's default gains: s^2 + K_D s + K_P
    md.design("the error is $e^{{{-10}t}}$-shaped",
              np.roots([1.0, sliders["Kd"].value, sliders["Kp"].value]).real)
    disc_f = sp.lambdify((pid.Kp, pid.Kd), disc)
    critical = [(kp, kd) for kp in _grid(sliders["Kp"]) for kd in _grid(sliders["Kd"])
                if abs(disc_f(kp, kd)) < 1e-9]
    md.design("$K_P = {100}, K_D = {20}$ and\n   $K_P = {400}, K_D = {40}$",
              np.ravel(critical) if len(critical) == 2 else np.zeros(4))
    md.holds("two critically damped settings", len(critical) == 2, f"settings {critical}")
    payload = _suggested(md, "Now add a {50} % payload", "payload")
    kp_pd, kd_pd = critical[0] if critical else (np.nan, np.nan)   # the first setting above
    loaded = arm_explorer.compute("computed torque PD", kp_pd, kd_pd, 0.0, 5.0, payload, False)
    md.holds("the error no longer goes to zero", _final(loaded["result"].e) > 1e-3,
             f"final error {loaded['result'].e[-1]}")
    md.design("moves in steps of {10}:", sliders["Ki"].step)
    kp = _suggested(md, "try $K_P = {10}$", "Kp")
    kd = _suggested(md, "$K_D = {2}$).", "Kd")
    banners = [(ki, arm_explorer.compute("computed torque PID", kp, kd, ki, 5.0, 0.0, False)
                .get("warning", "")) for ki in _grid(sliders["Ki"])[:5]]
    failing = [(ki, text) for ki, text in banners if "Routh fails" in text]
    md.design("$K_I = K_D K_P = {20}$", failing[0][0] if failing else np.nan)
    md.holds("marginal", bool(failing) and "marginal" in failing[0][1], f"banners {banners}")
    md.states("without looking at section {4}", "course")
    md.states("in addition (section {4})", "course")
    runs = [arm_explorer.compute(name, 100.0, 20.0, 50.0, 5.0, 25.0, False)["result"]
            for name in ("Slotine-Li", "passivity-based")]
    md.holds("give identical pictures", bool(np.allclose(runs[0].q, runs[1].q)
                                             and np.allclose(runs[0].tau, runs[1].tau)),
             "different runs")
    T = arm_explorer.T
    t0 = T[0]
    md.design("$t = {0}$, and why", t0)
    md.design(r"$\dot e({0}) = -\dot q_d({0}) \ne", [t0, t0])
    start = runs[0]
    md.greater(r"\ne {0}$: both", np.abs(start.de[0]).min())
    md.holds("The arm starts at rest", bool(np.allclose(start.dq[0], 0)
                                            and np.allclose(start.de[0], -start.dqd[0])),
             f"q'(0) = {start.dq[0]}")
    md.design(r"$\sigma({0}) = \dot e({0}) + \Lambda e({0})$", [t0] * 3)
    md.design(r"$\ddot\xi({0}) = \ddot q_d({0}) - \Lambda\dot e({0})$", [t0] * 3)
    _suggested(md, "Switch the torque limits on with $K_P = {400}$", "Kp")
    _suggested(md, "$K_D = {40}$: which joint", "Kd")
    md.states("In the table of section {5}", "course")
    # the Summary
    md.design(r"makes $\dot M - {2}C$", _skew_factor(ns.after("e2d48915")["sym"]))
    md.design(r"K_P\tilde e = {0}$ exactly", _law_residual(ns["arm"], ns["pd"]))
    arm, pb, res_pb, r = _two_lyapunov(ns)
    md.design(r"{2}\lambda", _storage_factor(arm, pb))
    labels = {"8.1": "recap", "8.2": "$K_P s$", "8.3": "$-K_I$", "8.4": "diagonal $K_D$",
              "8.5": "$e = 0$", "8.6": "sE(s)$", "8.7": "bounded", "8.8": "q_d$"}
    for label, before in labels.items():
        md.states(f"{before} ({{{label}}})", "course")
    missing = [x for x in labels if not any(s.startswith(f"> **Erratum {x} ")
                                            for s in ns.run.markdown.values())]
    md.holds("Errata:", not missing, f"no Erratum {missing}")
    r0 = ns.after("09f3395a")
    md.design(r"(8.4); $\dot V = {0}$", np.abs(r0["res"].Vdot).max())
    md.greater("does not mean $e = {0}$ (8.5)", np.abs(r0["res"].e[0]).max())
    md.exact(r"$r \to {0}$ needs more", _final(r))
    md.below_about(r"more than $\dot V \le {0}$, e.g.", res_pb.Vdot.max())
    rows = ns.after("61c7da31")["rows"]
    loaded = sorted({row["payload"] for row in rows} - {0})       # the table's payloads
    worst = {f: sorted((row["rms_error"], row["controller"]) for row in rows
                       if row["payload"] == f) for f in loaded}
    md.holds("Slotine–Li least, PD most",
             bool(worst) and all(v[0][1] in ("Slotine-Li", "passivity-based")
                                 and v[-1][1] == "computed torque PD" for v in worst.values()),
             f"{worst}")
    sat = ns.after("fig-torque-limits")
    md.holds("do not\n  destroy it", _final(sat["limited"].e) < 1e-6
             and sat["limited"].rms_error() > sat["free"].rms_error(), "no convergence")


# --------------------------------------------------------------------------- code comments


@comments("08-4b45be0b")
def _comments_inertia_samples(md, ns):
    """Cell 4b45be0b, the inertia matrices at random configurations."""
    arm, samples, Ms = ns["arm"], ns["samples"], ns["Ms"]
    md.design("# {200} inertia matrices", len(Ms), samples=len(samples))
    md.design("shape ({200}, {2}, {2})", Ms.shape)
    md.holds("inertia matrices", all(np.allclose(Ms[k], arm.M(samples[k])) for k in (0, -1)),
             "other matrices")


@comments("08-fig-computed-torque")
def _comments_pd_start(md, ns):
    """Cell fig-computed-torque, the PD run's start off the reference."""
    md.design("# start {0.2} rad off", np.abs(ns["q0"] - ns["ref"](0.0)[0]),
              simulated=np.abs(ns["res_pd"].e[0]))


@comments("08-24fe5929")
def _comments_pid_initial_state(md, ns):
    """Cell 24fe5929, the third-order models' initial state."""
    res, x0 = ns["res"], ns["x0"]
    qd0, dqd0, _ = ns["ref"](res.t[0])
    joints = [j for j in range(2) if np.allclose(x0[1:], [qd0[j] - res.q[0, j],
                                                          dqd0[j] - res.dq[0, j]])]
    md.holds("[int e~, e~, e~']", x0[0] == 0 and len(joints) == 1, f"x0 = {x0}")
    md.design("of joint {1},", joints[0] + 1 if len(joints) == 1 else np.nan)


@comments("08-09f3395a")
def _comments_start_on_r_zero(md, ns):
    """Cell 09f3395a, the passivity-based run started on r = 0."""
    res = ns["res"]
    md.design("# r({0}) = e'({0}) + Lam e({0})", [res.t[0]] * 3)
    md.design("Lam e(0) = {0}", np.abs(_r(res, ns["Lam"])[0]).max())


@comments("08-96fdbe63")
def _comments_pid_zero_state(md, ns):
    """Cell 96fdbe63, the PID error system solved with the matrix exponential."""
    A_pid, z10 = ns["A_pid"], ns["z10"]
    (call,) = ns.run.calls("96fdbe63", None, ("expm",))["expm"]
    T = call.args[0][A_pid != 0] / A_pid[A_pid != 0]
    md.design("# z({10}) from", T)
    T = float(T.mean())
    # the cell's z(T) = A^-1 (e^{AT} - I) b w: the b w it passes, and its z10 is that solve's
    # result and nothing more (from z(0) = 0; a term e^{AT} z(0) would be ~1e-12 here: no
    # tolerance on z10's value could tell it, so the cell's own computation is read)
    solves = [c for c in ns.run.calls("96fdbe63", np.linalg, ("solve",))["solve"]
              if np.array_equal(c.args[0], A_pid)]
    (solve,) = solves if len(solves) == 1 else [None]
    rhs = np.full(3, np.nan) if solve is None else np.asarray(solve.args[1], dtype=float)
    bw = np.linalg.solve(scipy.linalg.expm(A_pid * T) - np.eye(3), rhs)
    free = np.inf if solve is None else np.abs(z10 - solve.result).max()
    md.design("from {0}, w", free)
    md.holds("from 0, w", free == 0.0 and np.allclose(bw[:2], 0),
             f"z10 - A^-1 (e^(AT) - I) b w = {free}, b w = {bw}")
    md.design("from 0, w = {1}", bw[2], final_int_e=z10[0] * -A_pid[2, 0])
    # z(T) from z(0) = 0 once more, by the exponential of [[A, b w], [0, 0]] (Van Loan)
    big = np.block([[A_pid, bw[:, None]], [np.zeros((1, 4))]])
    from_zero = (scipy.linalg.expm(big * T) @ [0.0, 0.0, 0.0, 1.0])[:3]
    md.holds("# z(10) from 0", np.allclose(from_zero, z10, atol=1e-12),
             f"from 0: {from_zero}, the cell: {z10}")


@comments("08-b4c9cd85")
def _comments_bumps(md, ns):
    """Cell b4c9cd85, Erratum 8.7's train of bumps and Phi = r' + r."""
    bumps, k_b, h_b, t_b = ns["bumps"], ns["k_b"], ns["h_b"], ns["t_b"]
    md.design("height {1},", bumps(k_b.astype(float))[0])
    edges = bumps(np.concatenate([k_b - h_b, k_b + h_b]))[0]
    md.holds("half-width h_k, at t = k", np.abs(edges).max() < 1e-12, f"r at k +- h_k: {edges}")
    # Phi = M r' + (C + K_v) r, fitted on the cell's Phi (as for the Markdown, Erratum 8.7)
    (m_fit, k_fit), *_ = np.linalg.lstsq(np.stack([ns["r_mid_dot"], ns["r_mid"]], 1), ns["Phi"],
                                         rcond=None)
    md.design("# M = {1}, C", m_fit)
    md.states("C = {0}, K_v", "convention")          # 1-D, no Coriolis: not separable from K_v
    md.design("K_v = {1}: r'", k_fit)
    md.design("node T after {0}", t_b[0])
    md.holds("at every node T after", len(ns["work"]) == len(t_b) - 1,
             f"{len(ns['work'])} values, {len(t_b)} nodes")


@comments("08-b6696119")
def _comments_without_feedforward(md, ns):
    """Cell b6696119, the outer loop without q_d'': the predicted amplitude's gains."""
    pd, a_r, w_r = ns["pd"], ns["a_r"], ns["w_r"]
    Kp, Kd = np.diag(pd.gains["Kp"]), np.diag(pd.gains["Kd"])
    md.design("# K_P = {100},", Kp)
    md.design("K_D = {20}", Kd)
    md.holds("K_P = 100, K_D = 20", bool(np.allclose(
        ns["amp_predicted"], a_r * w_r**2 / np.abs(Kp - w_r**2 + 1j * w_r * Kd))),
        f"amp_predicted {ns['amp_predicted']}")
    ref = ns["ref"]
    md.holds("# ref's amplitudes and omegas", np.allclose(a_r, ref.amplitude)
             and np.allclose(w_r, ref.omega), f"a_r {a_r}, w_r {w_r}")

"""Tests for ctrlnb.energy: the finite-horizon Gramian, minimum energy and steering."""

import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad_vec, simpson
from scipy.linalg import expm, solve_continuous_lyapunov

from ctrlnb import ControlInputError, NotControllableError, ctrb
from ctrlnb.energy import gramian, minimum_energy, minimum_energy_control, steer_discrete
from ctrlnb.simulate import simulate_lti

DI_A = np.array([[0.0, 1.0], [0.0, 0.0]])
DI_B = np.array([[0.0], [1.0]])


def test_gramian_double_integrator_closed_form():
    for T in (0.5, 1.0, 3.0):
        W = gramian(DI_A, DI_B, T)
        assert np.allclose(W, [[T**3 / 3, T**2 / 2], [T**2 / 2, T]])


@pytest.mark.parametrize("b", [1e4, 1e10])
def test_gramian_of_a_large_b_is_its_closed_form(b):
    # x' = -x + b u: W(1) = b^2 (1 - e^-2) / 2. Van Loan's block [[-A, B B^T], [0, A^T]] was
    # squared as often as B B^T's size asked, which lost e^{-A h}: 2.3x too small for 1e10
    assert gramian([[-1.0]], [[b]], 1.0)[0, 0] == pytest.approx(b * b * (1 - np.exp(-2)) / 2,
                                                              rel=1e-12, abs=0)


def test_gramian_matches_quadrature_for_unstable_A():
    A = np.array([[0.3, 1.0], [-2.0, 0.5]])
    B = np.array([[1.0], [0.5]])
    T = 1.7
    ref, _ = quad_vec(lambda s: expm(A * s) @ B @ B.T @ expm(A.T * s), 0.0, T, epsabs=1e-12)
    assert np.allclose(gramian(A, B, T), ref, atol=1e-10)


# A fast stable mode over a long horizon: Van Loan's exponential over the whole T holds e^{-A T}
# (e^{100} here) and, before the doubling, returned W ~ -1e70 for the K_u = 50 actuator.
STIFF = [
    (np.array([[-50.0]]), np.array([[1.0]]), 2.0),
    (np.array([[0.0, 1.0, 0.0], [-3.0, -2.0, 1.0], [0.0, 0.0, -50.0]]),
     np.array([[0.0], [0.0], [50.0]]), 2.0),                         # plant + actuator K_u = 50
    (np.diag([-400.0, -1.0]), np.array([[1.0], [1.0]]), 3.0),         # e^{1200} overflowed
]


@pytest.mark.parametrize("A, B, T", STIFF)
def test_gramian_with_a_fast_stable_mode_matches_the_lyapunov_closed_form(A, B, T):
    # For stable A: W(T) = W_inf - e^{AT} W_inf e^{A^T T}, A W_inf + W_inf A^T + B B^T = 0.
    W_inf = solve_continuous_lyapunov(A, -B @ B.T)
    ref = W_inf - expm(A * T) @ W_inf @ expm(A.T * T)
    W = gramian(A, B, T)
    assert np.allclose(W, ref, rtol=1e-10, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(W) > 0)


def test_steering_with_a_fast_actuator_reaches_the_target():
    A, B, T = STIFF[1]
    t = np.linspace(0.0, T, 4001)
    res = minimum_energy_control(A, B, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], T, t)
    assert np.isfinite(res.energy) and res.energy > 0
    assert np.allclose(res.x[-1], 0.0, atol=1e-9)
    assert np.trapezoid(res.u[:, 0] ** 2, t) == pytest.approx(res.energy, rel=1e-5)
    # An independent simulation of the sampled input (interpolated between samples, so it is
    # only as good as the grid: u has a 1/50 s component near T).
    sim = simulate_lti(A, B, [1.0, 0.0, 0.0], t, u=res.u)
    assert np.allclose(sim.x, res.x, atol=1e-4)
    idx = np.unique(np.concatenate([np.arange(0, t.size, 7), [t.size - 1]]))
    ragged = minimum_energy_control(A, B, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], T, t[idx])
    assert np.allclose(ragged.x, res.x[idx], atol=1e-10)      # the non-uniform path agrees


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-60.0, -0.1), min_size=2, max_size=4, unique=True),
       st.floats(0.5, 20.0))
def test_gramian_of_stable_diagonal_systems_is_the_closed_form(rates, T):
    # x_i' = a_i x_i + u: W_ij = (e^{(a_i + a_j) T} - 1) / (a_i + a_j), exactly.
    a = np.array(rates)
    A, B = np.diag(a), np.ones((a.size, 1))
    s = a[:, None] + a[None, :]
    ref = np.expm1(s * T) / s
    assert np.allclose(gramian(A, B, T), ref, rtol=1e-11, atol=0.0)


def test_minimum_energy_double_integrator_rest_to_rest():
    # u = 6 - 12 t moves x'' = u from 0 to 1 in one second, energy int u^2 = 12.
    assert minimum_energy(DI_A, DI_B, [0, 0], [1, 0], 1.0) == pytest.approx(12.0)
    # energy scales like 1 / T^3 for this target
    assert minimum_energy(DI_A, DI_B, [0, 0], [1, 0], 2.0) == pytest.approx(12.0 / 8)


def test_minimum_energy_unreachable_is_inf_and_reachable_part_is_finite():
    A, B = np.diag([-1.0, -2.0]), np.array([[1.0], [0.0]])
    assert minimum_energy(A, B, [0, 0], [0, 1], 1.0) == np.inf
    assert np.isfinite(minimum_energy(A, B, [0, 0], [1, 0], 1.0))
    with pytest.raises(NotControllableError, match="cannot be reached"):
        minimum_energy_control(A, B, [0, 0], [0, 1], 1.0)


def test_steering_reaches_target_and_its_energy_matches_the_input():
    A = np.array([[0.0, 1.0], [-3.0, -2.0]])
    B = np.array([[0.0], [1.0]])
    t = np.linspace(0.0, 2.0, 2001)
    res = minimum_energy_control(A, B, [1.0, -1.0], [0.5, 0.2], 2.0, t)
    assert np.allclose(res.x[0], [1.0, -1.0]) and np.allclose(res.x[-1], [0.5, 0.2])
    assert np.trapezoid(res.u[:, 0] ** 2, t) == pytest.approx(res.energy, rel=1e-5)
    sim = simulate_lti(A, B, [1.0, -1.0], t, u=res.u)          # an independent simulation
    assert np.allclose(sim.x, res.x, atol=1e-6)


def test_nonuniform_grid_gives_the_same_trajectory():
    A = np.array([[0.0, 1.0], [-3.0, -2.0]])
    B = np.array([[0.0], [1.0]])
    t_uni = np.linspace(0.0, 2.0, 5)
    t_non = np.array([0.0, 0.5, 0.7, 1.0, 2.0])
    a = minimum_energy_control(A, B, [1, 0], [0, 0], 2.0, t_uni)
    b = minimum_energy_control(A, B, [1, 0], [0, 0], 2.0, t_non)
    assert np.allclose(a.x[[0, 1, 2, 4]], b.x[[0, 1, 3, 4]])
    assert np.allclose(a.u[[0, 1, 2, 4]], b.u[[0, 1, 3, 4]])


def test_energy_grows_without_bound_as_coupling_vanishes():
    energies = []
    for c in (1.0, 0.1, 0.01):
        A = np.array([[-1.0, 0.0], [c, -2.0]])
        energies.append(minimum_energy(A, [[1.0], [0.0]], [0, 0], [0, 1], 2.0))
    assert energies[0] < energies[1] < energies[2]
    assert energies[2] / energies[1] == pytest.approx(100, rel=0.05)   # ~ 1 / c^2


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=4, max_size=4),
       st.lists(st.floats(-2, 2), min_size=2, max_size=2))
def test_steer_discrete_reaches_any_target_in_n_steps(a, xf):
    A = np.array(a).reshape(2, 2)
    B = np.array([[0.0], [1.0]])
    assume(np.linalg.svd(ctrb(A, B), compute_uv=False)[-1] > 1e-2)
    u = steer_discrete(A, B, [1.0, -1.0], xf)
    x = np.array([1.0, -1.0])
    for uk in u:
        x = A @ x + B @ uk
    assert u.shape == (2, 1)
    assert np.allclose(x, xf, atol=1e-8)


def test_steer_discrete_two_inputs_least_norm():
    A, B = -np.eye(2), np.eye(2)                  # M_A is 2 x 4: many solutions
    u = steer_discrete(A, B, [0, 0], [1, 2])
    assert u.shape == (2, 2)
    x = np.zeros(2)
    for uk in u:
        x = A @ x + B @ uk
    assert np.allclose(x, [1, 2])
    M = ctrb(A, B)
    stacked = u[::-1].ravel()
    assert np.allclose(stacked, np.linalg.pinv(M) @ np.array([1.0, 2.0]))


def test_steer_discrete_uncontrollable_and_bad_arguments():
    with pytest.raises(NotControllableError, match="no input sequence"):
        steer_discrete(-np.eye(2), [[1.0], [1.0]], [0, 0], [1, 0])
    with pytest.raises(ControlInputError, match="steps"):
        steer_discrete(DI_A, DI_B, [0, 0], [1, 0], steps=0)
    with pytest.raises(ControlInputError, match="T"):
        minimum_energy(DI_A, DI_B, [0, 0], [1, 0], -1.0)
    with pytest.raises(ControlInputError, match="inside"):
        minimum_energy_control(DI_A, DI_B, [0, 0], [1, 0], 1.0, t=[0.0, 2.0])


@pytest.mark.parametrize("T", [20.0, 30.0, 60.0])
def test_unstable_modes_over_a_long_horizon_keep_the_exact_energy(T):
    # x' = diag(2, 1) x + [1; 1] u from [1, 1] to rest: the energy tends to
    # x0^T W_r^{-1} x0 = 6 with W_r = [[1/4, 1/3], [1/3, 1/2]] (the reversed system's Gramian
    # for T -> oo). The forward Gramian's eigenvalues spread like e^{4T}: before, 4.0, silently.
    A, B, x0 = np.diag([2.0, 1.0]), np.array([[1.0], [1.0]]), np.array([1.0, 1.0])
    W_r = np.array([[0.25, 1 / 3], [1 / 3, 0.5]]) - expm(-A * T) @ np.array(
        [[0.25, 1 / 3], [1 / 3, 0.5]]) @ expm(-A.T * T)
    exact = x0 @ np.linalg.solve(W_r, x0)
    assert minimum_energy(A, B, x0, [0.0, 0.0], T) == pytest.approx(exact, rel=1e-9)
    t = np.linspace(0.0, T, 4001)
    res = minimum_energy_control(A, B, x0, [0.0, 0.0], T, t)
    assert np.allclose(res.x[0], x0) and np.allclose(res.x[-1], 0.0, atol=1e-9)
    assert res.energy == pytest.approx(exact, rel=1e-9)
    assert np.trapezoid(res.u[:, 0] ** 2, t) == pytest.approx(exact, rel=1e-3)


def test_a_fast_stable_mode_beside_an_unstable_one_keeps_the_forward_gramian():
    # -A would overflow (e^{1200}): the reversed problem is skipped, not an error
    A, B = np.diag([1.0, -400.0]), np.array([[1.0], [1.0]])
    W = gramian(A, B, 3.0)
    ref, _ = quad_vec(lambda s: expm(A * s) @ B @ B.T @ expm(A.T * s), 0.0, 3.0, epsabs=1e-13,
                      epsrel=1e-12, points=[0.01, 0.05])
    assert np.allclose(W, ref, rtol=1e-8, atol=1e-12)
    d = -expm(A * 3.0) @ np.array([1.0, 1.0])
    assert minimum_energy(A, B, [1.0, 1.0], [0.0, 0.0], 3.0) == pytest.approx(
        d @ np.linalg.solve(W, d), rel=1e-8)
    res = minimum_energy_control(A, B, [1.0, 1.0], [0.0, 0.0], 3.0)
    assert np.allclose(res.x[-1], 0.0, atol=1e-8)


def _exact_steering(lam, V, B, x0, xf, T, t, dps):
    """E_min, u(t) and x(t) in mpmath at `dps` digits for A = V diag(lam) V^{-1} (exact small
    integers or Gaussian integers): W(s) = V [b_i b_j int_0^s e^{(l_i + l_j) v} dv] V^T
    with b = V^{-1} B (transposes, not conjugates: A is real)."""
    import mpmath as mp

    with mp.workdps(dps):
        lam = [mp.mpc(v) for v in lam]
        V = mp.matrix([[mp.mpc(v) for v in row] for row in V])
        Vi = mp.inverse(V)
        b = Vi * mp.matrix(B.tolist())
        n, m = B.shape

        def expA(s):
            return V * mp.diag([mp.exp(li * s) for li in lam]) * Vi

        def gram(s):
            Wz = mp.matrix(n, n)
            for i in range(n):
                for j in range(n):
                    rate = lam[i] + lam[j]
                    grow = mp.expm1(rate * s) / rate if rate != 0 else s    # int_0^s e^{rate v}
                    Wz[i, j] = sum(b[i, c] * b[j, c] for c in range(m)) * grow
            return V * Wz * V.T

        x0m, xfm, Bm = mp.matrix(list(x0)), mp.matrix(list(xf)), mp.matrix(B.tolist())
        d = xfm - expA(T) * x0m
        lam_T = mp.lu_solve(gram(T), d)
        energy = float(mp.re((d.T * lam_T)[0]))
        u, x = [], []
        for s in t:
            s = mp.mpf(float(s))
            back = expA(T - s).T * lam_T
            u.append([float(mp.re(v)) for v in Bm.T * back])
            x.append([float(mp.re(v)) for v in expA(s) * x0m + gram(s) * back])
    return energy, np.array(u), np.array(x)


# Modes that decay fast beside modes that grow, over horizons where e^{|lambda| T} is far beyond
# 1e16: A = V diag(l) V^{-1} with integer entries (V unimodular). Neither W(T) (it holds
# e^{2 l T} of the growing modes beside ~1/|l| of the decaying ones) nor the reversed system's
# Gramian (the decaying modes grow in it) has the digits. Before the split, ctrlnb returned inf
# with a warning for the first (exact 136.04), 96.5 silently for the second (exact 595.95) and an
# overflow error for the last; random 3x3 systems of this kind were off by over 1e-6 in 17 of 40.
_V = [[1, 2, 0], [0, 1, 1], [1, 2, 1]]                                  # det 1
SPLIT = [
    ([-21, -1, 2], _V, [[1.0], [0.0], [2.0]], 9.0),
    ([-40, 1, 3], _V, [[0.0], [0.0], [1.0]], 8.0),
    ([-30, 1 + 2j, 1 - 2j], [[1, 0, 0], [0, 1, 1], [0, 1j, -1j]],           # a growing spiral
     [[1.0], [1.0], [0.0]], 12.0),
    ([-2, 100], [[1, 0], [0, 1]], [[1.0], [1.0]], 10.0),                    # e^{1000}
    ([-2, 2], [[1, 1], [-2, 2]], [[0.0], [1.0]], 3.0),                      # x'' = 4x
    ([-3, -1, 1], _V, [[1.0], [0.0], [2.0]], 4.0),
]


@pytest.mark.parametrize("lam, V, B, T", SPLIT)
def test_growing_and_decaying_modes_together_match_high_precision(lam, V, B, T):
    Vc = np.array(V, dtype=complex)
    A = np.real(Vc @ np.diag(lam) @ np.linalg.inv(Vc)).round()           # exact integers
    B = np.array(B)
    n = A.shape[0]
    x0, xf = np.arange(1.0, n + 1), np.array([1.0, -1.0, 2.0][:n])
    uniform = np.linspace(0.0, T, 9)                       # the one-step recurrence
    uneven = T * np.array([0.0, 0.03, 0.4, 0.5, 0.97])     # each sample on its own
    # W(T) holds e^{2 max(l) T}; Gaussian elimination on it needs about as many digits
    energy, u, x = _exact_steering(lam, V, B, x0, xf, T, np.concatenate([uniform, uneven]),
                                   dps=100 + int(max(np.real(lam)) * T))
    assert minimum_energy(A, B, x0, xf, T) == pytest.approx(energy, rel=1e-9)
    for t, rows in ((uniform, slice(0, 9)), (uneven, slice(9, None))):
        res = minimum_energy_control(A, B, x0, xf, T, t)
        assert res.energy == pytest.approx(energy, rel=1e-9)
        assert np.allclose(res.u, u[rows], rtol=1e-8, atol=1e-8 * np.abs(u).max())
        assert np.allclose(res.x, x[rows], rtol=1e-8, atol=1e-8 * np.abs(x).max())
    res = minimum_energy_control(A, B, x0, xf, T)
    assert np.allclose(res.x[0], x0) and np.allclose(res.x[-1], xf)
    fine = np.linspace(0.0, T, 20001)                       # uniform: the one-step recurrence
    u_fine = minimum_energy_control(A, B, x0, xf, T, fine).u
    assert simpson(np.sum(u_fine**2, axis=1), x=fine) == pytest.approx(energy, rel=1e-6)


@pytest.mark.parametrize("size", [1.0, 1e-3, 1e-10, 1e-100])
def test_a_small_unreachable_target_is_unreachable_in_any_units(size):
    # x2 has no input: a target of 1e-10 there was judged reached (0.0), against 1e-9 absolute
    A, B = np.diag([-1.0, -2.0]), np.array([[1.0], [0.0]])
    assert minimum_energy(A, B, [0, 0], [0, size], 1.0) == np.inf
    with pytest.raises(NotControllableError):
        minimum_energy_control(A, B, [0, 0], [1e-3 * size, size], 1.0)
    with pytest.raises(NotControllableError):
        steer_discrete(np.diag([0.5, 0.2]), B, [0, 0], [0, size])
    # ... while the same target along the input is reachable, at an energy that scales as size^2
    e = minimum_energy(A, B, [0, 0], [size, 0], 1.0)
    assert e == pytest.approx(size**2 * 2 / (1 - np.exp(-2.0)), rel=1e-12)
    u = steer_discrete(np.diag([0.5, 0.2]), B, [0, 0], [size, 0])
    x = np.zeros(2)
    for uk in u:
        x = np.diag([0.5, 0.2]) @ x + B @ uk
    assert np.allclose(x, [size, 0], rtol=1e-12, atol=0)


def test_a_marginal_uncontrollable_mode_left_where_it_is_is_not_unreachable():
    # x2' = 0 has no input; xf = x0 in that direction. e^{AT} x0 equals x0 up to round-off, and
    # the round-off must not make the target look unreachable.
    A = np.array([[-1.0, 0.3], [0.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    x0 = np.array([0.7, 1.3])
    xf = np.array([0.0, 1.3])
    assert np.isfinite(minimum_energy(A, B, x0, xf, 2.7))


def test_ragged_sample_times_are_refused_by_name():
    with pytest.raises(ControlInputError, match="t has rows of different lengths"):
        minimum_energy_control(DI_A, DI_B, [0, 0], [1, 0], 1.0, t=[[0.0, 0.5], [1.0]])


@pytest.mark.parametrize("a2, T", [(2.0, 3.0), (3.0, 2.5), (0.5, 9.0)])
def test_the_inverted_pendulum_mirror_modes_match_high_precision(a2, T):
    # x'' = a2 x: modes -a and +a, steered forward and backward. The two groups' diagonal
    # entries, -a and -(+a), agree to an ulp, and scipy's expm of the triangular cross block
    # took (e^b - e^a) / (b - a) for its superdiagonal: 1.9 % off for a2 = 2, and a
    # simulation of the returned input ended at [1.38, 0.53] instead of xf = [1, 0].
    import mpmath as mp

    A, B = np.array([[0.0, 1.0], [a2, 0.0]]), np.array([[0.0], [1.0]])
    with mp.workdps(60):
        a = mp.sqrt(mp.mpf(a2))
        lam, V = [-a, a], [[1, 1], [-a, a]]
        energy, u, x = _exact_steering(lam, V, B, [0.0, 0.0], [1.0, 0.0], T,
                                       np.linspace(0.0, T, 7), dps=60)
    assert minimum_energy(A, B, [0, 0], [1, 0], T) == pytest.approx(energy, rel=1e-10)
    res = minimum_energy_control(A, B, [0, 0], [1, 0], T, np.linspace(0.0, T, 7))
    assert np.allclose(res.u, u, rtol=1e-9, atol=1e-9 * np.abs(u).max())
    assert np.allclose(res.x, x, rtol=1e-9, atol=1e-9)
    fine = minimum_energy_control(A, B, [0, 0], [1, 0], T, np.linspace(0.0, T, 3001))
    assert np.allclose(simulate_lti(A, B, [0, 0], fine.t, u=fine.u).x[-1], [1.0, 0.0], atol=1e-5)


def test_steering_a_badly_conditioned_chain_warns_instead_of_refusing():
    # five integrators sampled every 0.01 s: cond([B, AB, ...]) ~ 2e9, so a target of 1e-3 is
    # reached only to ~5e-10; that is rounding, not an unreachable direction
    from ctrlnb import IllConditionedWarning, c2d

    A, B = np.eye(5, k=1), np.eye(5)[:, [4]]
    Ad, Bd = c2d(A, B, 0.01)
    xf = 1e-3 * np.ones(5)
    with pytest.warns(IllConditionedWarning, match="badly conditioned"):
        u = steer_discrete(Ad, Bd, np.zeros(5), xf)
    x = np.zeros(5)
    for uk in u:
        x = Ad @ x + Bd @ uk
    assert np.allclose(x, xf, rtol=1e-5, atol=0)
    with pytest.raises(NotControllableError):               # a lost direction still raises
        steer_discrete(Ad, Bd * [[1], [0], [0], [0], [0]], np.zeros(5), xf)


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_gramian_is_exactly_symmetric():
    # Returns: "Symmetric positive semi-definite": W = W^T to the last bit (eigh and
    # the energy read one triangle; an unsymmetric W would make them depend on which), also for
    # an unstable, non-normal A over several doublings
    A = np.array([[0.3, 1.0], [-2.0, 0.5]])
    for B, T in ((np.array([[1.0], [0.5]]), 1.7), (np.array([[0.0], [1.0]]), 9.0)):
        W = gramian(A, B, T)
        np.testing.assert_array_equal(W, W.T)
    W = gramian(np.diag([-50.0, 0.2, 1.0]) + np.diag([3.0, -7.0], 1), np.ones((3, 1)), 4.0)
    np.testing.assert_array_equal(W, W.T)


@pytest.mark.parametrize("scale", [1.0, 1e-12, 1e9])
def test_a_small_unreachable_component_is_unreachable_in_any_units(scale):
    # x2 of diag(-1, -2) with B = [1; 0] is never reached: any xf with x2 != 0 costs
    # infinite energy. A component of 3e-9 of the target is far above rounding (1e-16) and must
    # be reported as unreachable, whatever the units (the docstring: "however small the target
    # is in the units chosen"); the reachable part alone stays finite
    A, B = np.diag([-1.0, -2.0]), np.array([[1.0], [0.0]])
    assert minimum_energy(A, B, [0, 0], scale * np.array([1.0, 3e-9]), 1.0) == np.inf
    assert np.isfinite(minimum_energy(A, B, [0, 0], scale * np.array([1.0, 0.0]), 1.0))


def test_a_time_grid_that_is_not_increasing_is_refused():
    # an audit: a descending grid ran the uniform-step recursion backwards and returned
    # x(8) = [1, -7.7e121, -3.3e113] for the target [1, 1, 1], without a word
    A, B, x0, xf = np.diag([-40.0, 1.0, 3.0]), np.ones((3, 1)), np.zeros(3), np.ones(3)
    for t in (np.linspace(8, 0, 2001), [0.0, 4.0, 2.0, 8.0], [0.0, 4.0, 4.0, 8.0]):
        with pytest.raises(ControlInputError, match="t must be strictly increasing"):
            minimum_energy_control(A, B, x0, xf, 8, t=t)
    res = minimum_energy_control(A, B, x0, xf, 8, t=np.linspace(0, 8, 2001))
    np.testing.assert_allclose(res.x[-1], xf, atol=1e-8)
    # the message's grid lies inside [0, T], so it runs as written
    with pytest.raises(ControlInputError, match=r"Try t = np.linspace\(0, 8, 101\)\.$"):
        minimum_energy_control(A, B, x0, xf, 8, t=[0.0, 8.0, 4.0])
    # one time is a grid of one, as before (the review found it refused)
    DI, b = [[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]]
    np.testing.assert_allclose(minimum_energy_control(DI, b, [0, 0], [1, 0], 2.0, t=1.0).x[-1],
                               [0.5, 0.75])
    # a row or a column of times is still one grid
    for t in (np.linspace(0, 8, 11)[None, :], np.linspace(0, 8, 11)[:, None]):
        np.testing.assert_allclose(minimum_energy_control(A, B, x0, xf, 8, t=t).x[-1], xf,
                                   atol=1e-8)


def test_the_time_reversed_steering_input_drives_the_system_itself_to_the_target():
    # every mode grows over T (diag(2, 1), T = 3): the input comes from the reversed system's
    # v(s) = -u(T - s); u^2 hides a sign slip, a simulation of x' = A x + B u does not
    A, B, x0 = np.diag([2.0, 1.0]), np.array([[1.0], [1.0]]), np.array([1.0, 1.0])
    t = np.linspace(0.0, 3.0, 3001)
    res = minimum_energy_control(A, B, x0, [0.0, 0.0], 3.0, t)
    sim = simulate_lti(A, B, x0, t, u=res.u)              # an independent simulation
    assert np.allclose(sim.x, res.x, atol=2e-3)
    assert np.allclose(sim.x[-1], 0.0, atol=2e-3)


def test_a_target_the_free_decay_does_not_meet_is_unreachable_however_large_x0_is():
    # x2' = -50 x2 has no input: from x2(0) = 1e6 it can only be 1e6 e^{-50} ~ 2e-16 at T = 1,
    # so x2(T) = 1e-6 is unreachable. Round-off is judged against |xf| + |e^{AT} x0| (both tiny
    # there), not against |x0|, which would hide a component of 1e-6 as "rounding of 1e6"
    A, B = np.diag([-1.0, -50.0]), np.array([[1.0], [0.0]])
    assert minimum_energy(A, B, [0.0, 1e6], [0.0, 1e-6], 1.0) == np.inf
    with pytest.raises(NotControllableError):
        minimum_energy_control(A, B, [0.0, 1e6], [0.0, 1e-6], 1.0)
    assert minimum_energy(A, B, [0.0, 1e6], [0.0, 1e6 * np.exp(-50.0)], 1.0) == 0.0


@pytest.mark.parametrize("s", [1e4, 3e7, 1e8])
def test_the_minimum_energy_does_not_depend_on_the_states_units(s):
    # The same loop, s^2 + 3 s + 2, with x2 in units s times smaller (z = D x, D = diag(1, s)):
    # the input and its energy are the same. In these units cond W(1) is about s^4 from the
    # units alone; at s = 3e7 the energy came out as inf, with a warning that the system was
    # nearly uncontrollable.
    A, B = [[0, 1 / s], [-2 * s, -3]], [[0], [s]]
    reference = minimum_energy([[0, 1], [-2, -3]], [[0], [1]], [1, 0], [0, 0], 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        energy = minimum_energy(A, B, [1, 0], [0, 0], 1.0)
        steered = minimum_energy_control(A, B, [1, 0], [0, 0], 1.0)
    assert energy == pytest.approx(reference, rel=1e-12)
    assert steered.energy == energy
    np.testing.assert_allclose(steered.x[-1] / [1, s], [0, 0], atol=1e-12)


@pytest.mark.parametrize("s", [1e8, 1e12])
def test_the_gramian_in_badly_scaled_units_keeps_its_digits(s):
    # z = diag(1, s) x for s^2 + 3 s + 2: ||A||_1 = 2 s set the Gramian's doublings (27 at
    # s = 1e8, 40 at 1e12), each doubling the rounding error: the energy was 13.4406963 for
    # 13.44069611573 (1.4e-8 off) and the steered x(T) missed xf = 0 by 4e-5 of x2's scale.
    A, B = [[0, 1 / s], [-2 * s, -3]], [[0], [s]]
    exact = 13.440696115731559      # mpmath, 40 digits: d^T W(1)^-1 d, W by quadrature
    assert minimum_energy(A, B, [1, 0], [0, 0], 1.0) == pytest.approx(exact, rel=1e-12)
    steered = minimum_energy_control(A, B, [1, 0], [0, 0], 1.0)
    np.testing.assert_allclose(steered.x[-1] / [1, s], [0, 0], atol=1e-12)
    D = np.diag([1.0, s])
    np.testing.assert_allclose(gramian(A, B, 1.0), D @ gramian([[0, 1], [-2, -3]], [[0], [1]],
                                                               1.0) @ D, rtol=1e-12)

"""The noise generator's start: the stationary state of each filter cascade, drawn instead of a burn-in.

Truth: the analytic variance of a first-order section driven by white noise, b0^2 sigma^2 / (1 - a1^2); a
Monte Carlo of the state recursion; the kernel's own recursion (the state layout); and the variance of the
first samples over many seeds against the stationary variance.
"""

import numpy as np

from tdialgebra.evaluation.instrument import noises
from tdialgebra.evaluation.instrument.kernels import iir_cascade

FS = 16.0


def test_one_section_has_the_analytic_stationary_variance():
    (comp,) = noises.red_pow(1.0, 1, 5e-5, FS)
    b0, _, a1 = comp.sections[0]
    P = noises.stationary_covariance(comp.sections)
    assert abs(P[1, 1] / (b0 ** 2 / (1 - a1 ** 2)) - 1) < 1e-12
    assert abs(P[0, 1] - b0) < 1e-15 and P[0, 0] == 1.0  # cov(x[n], y[n]) = b0 var(x)


def test_the_long_cascades_solve_their_lyapunov_equation():
    for comps in (noises.red_pow(1.0, 2, 5e-5, FS), noises.clock(1.0, 1e-5, FS), noises.modulation(1.0, 5e-5, FS)):
        sec = comps[0].sections
        A, B = noises.transition(sec)
        P = noises.stationary_covariance(sec)
        assert np.max(np.abs(P - A @ P @ A.T - np.outer(B, B))) < 1e-14 * np.max(np.abs(P))
        F = noises.stationary_factor(sec)  # eigh is backward stable: error ~ n eps |P| (measured up to 4.2 n eps)
        assert np.max(np.abs(F @ F.T - P)) < 8 * P.shape[0] * np.finfo(float).eps * np.max(np.abs(P))


def test_covariance_equals_a_monte_carlo_of_the_recursion():
    """4000 independent runs of 2000 steps of v = A v + B e on a cascade with poles at 0.05 .. 8 Hz (time
    constants below 100 samples: stationary after 2000); every variance within 5 sigma of sqrt(2 / N)."""
    sec = noises.alpha(1.0, 0.05, 8.0, 1.0, FS)[0].sections
    A, B = noises.transition(sec)
    rng = np.random.default_rng(7)
    v = np.zeros((len(sec) + 1, 4000))
    for _ in range(2000):
        v = A @ v + np.outer(B, rng.standard_normal(4000))
    P = noises.stationary_covariance(sec)
    rel = np.diag(v @ v.T / 4000) / np.diag(P) - 1
    assert np.max(np.abs(rel)) < 5 * np.sqrt(2 / 4000)


def test_the_kernel_continues_the_transition_from_the_state_layout():
    """iir_cascade started from the state (x, y_1 .. y_S) laid out as the bank lays it out gives the samples of
    the recursion v[n+1] = A v[n] + B e[n+1]."""
    sec = noises.clock(1.0, 1e-3, FS)[0].sections
    A, B = noises.transition(sec)
    rng = np.random.default_rng(3)
    v = rng.standard_normal(len(sec) + 1)
    z = np.stack([v[:-1], v[1:]], axis=1)
    e = rng.standard_normal(50)
    y, _ = iir_cascade(e, np.array(sec), z)
    for n in range(50):
        v = A @ v + B * e[n]
        assert abs(y[n] - v[-1]) <= 1e-12 * max(1.0, abs(v[-1]))


def test_first_samples_are_stationary_over_seeds():
    """The red noise with f_min = 5e-5 Hz (time constant 5.5 h): its first sample's variance over 600 seeds is the
    stationary variance (a start from rest would give b0^2 sigma^2, 5e-5 of it), within 5 sigma."""
    (comp,) = noises.red_pow(1.0, 1, 5e-5, FS)
    spec = noises.NoiseSpec("probe", (comp,), dt=1.0 / FS)
    first = []
    for seed in range(600):
        bank = noises.NoiseBank([spec], seed, first=0, threads=1)
        first.append(bank.get("probe", 0, 1)[0])
    b0, _, a1 = comp.sections[0]
    var = comp.sigma ** 2 * b0 ** 2 / (1 - a1 ** 2)
    assert abs(np.var(first) / var - 1) < 5 * np.sqrt(2 / 600)

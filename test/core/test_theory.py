"""Analytic theory: the contact force with the strip inertia, critical speeds, frequencies."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from panto_ros.core.parameters import PantographParameters
from panto_ros.core.theory import (
    contact_force_coefficient,
    critical_speeds,
    natural_frequencies,
    resonance_speed_mps,
    steady_contact_force_n,
)


def test_contact_force_formula_matches_a_numerical_contact_solution() -> None:
    # Integrate the body with the strip held on the line (Eq. 7) and form P from Eq. (3)
    # with the strip acceleration x_t''; compare with 1 + eps C sin(theta) - kappa A cos(..)
    p = PantographParameters()
    sc = p.scales
    mu, kappa, eps = sc.mu, sc.kappa, sc.epsilon
    omega = sc.omega(10 / 3.6)
    beta = math.sqrt(kappa + 1)
    resp = kappa * eps / (kappa + 1 - omega ** 2)
    # start on the steady solution (A = 0): x_b = 1 + resp sin(omega t)
    sol = solve_ivp(lambda t, y: [y[1], kappa * (3.0 + eps * math.sin(omega * t))
                                  - (kappa + 1) * y[0]],
                    (0, 20), [1.0, resp * omega], rtol=1e-12, atol=1e-14, dense_output=True)
    t = np.linspace(0, 20, 2001)
    xb = sol.sol(t)[0]
    xt = 3.0 + eps * np.sin(omega * t)
    force = mu * (-eps * omega ** 2 * np.sin(omega * t)) + kappa * (xt - xb)
    predicted = 1 + eps * contact_force_coefficient(sc, omega) * np.sin(omega * t)
    np.testing.assert_allclose(force, predicted, atol=1e-9)
    # Eq. (9) as printed (omega^2 instead of mu omega^2) is off by eps (1 - mu) omega^2
    printed = 1 + kappa * (1 - omega ** 2 / kappa - kappa / (kappa + 1 - omega ** 2)) * eps \
        * np.sin(omega * t)
    assert np.abs(printed - force).max() > 10.0
    assert beta > 0


def test_critical_speed_is_where_the_steady_force_minimum_reaches_zero() -> None:
    p = PantographParameters()
    crit = critical_speeds(p).critical_speed_mps
    assert crit * 3.6 == pytest.approx(25.495, abs=1e-3)
    lo, _ = steady_contact_force_n(p, crit)
    assert lo == pytest.approx(0.0, abs=1e-9)
    assert steady_contact_force_n(p, 0.99 * crit)[0] > 0
    assert steady_contact_force_n(p, 1.01 * crit)[0] < 0


def test_bands_agree_with_a_brute_force_scan_of_the_steady_force() -> None:
    for p in (PantographParameters(), PantographParameters(pantograph_stiffness_n_per_m=25000),
              PantographParameters(corrugation_amplitude_m=0.4e-3, strip_mass_kg=6.0)):
        speeds = np.linspace(0.001, 60.0, 600001)
        lost = np.array([steady_contact_force_n(p, v)[0] < 0 for v in speeds[::100]])
        bands = critical_speeds(p).bands
        in_band = np.array([any(lo < v < hi for lo, hi in bands) for v in speeds[::100]])
        assert (lost == in_band).all()


def test_no_corrugation_means_no_loss_of_contact() -> None:
    crit = critical_speeds(PantographParameters(corrugation_amplitude_m=0.0))
    assert crit.bands == () and math.isinf(crit.critical_speed_mps)


def test_natural_frequencies_are_the_eigenvalues_of_the_model() -> None:
    p = PantographParameters()
    sc = p.scales
    M = np.diag([p.strip_mass_kg, p.body_mass_kg])
    K = np.array([[p.pantograph_stiffness_n_per_m, -p.pantograph_stiffness_n_per_m],
                  [-p.pantograph_stiffness_n_per_m,
                   p.pantograph_stiffness_n_per_m + p.suspension_stiffness_n_per_m]])
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)
    f = natural_frequencies(p)
    assert (f.flight_low_hz, f.flight_high_hz) == pytest.approx(tuple(w), rel=1e-12)
    body = math.sqrt((p.pantograph_stiffness_n_per_m + p.suspension_stiffness_n_per_m)
                     / p.body_mass_kg) / (2 * math.pi)
    assert f.contact_body_hz == pytest.approx(body, rel=1e-12)
    # the resonance speed puts the corrugation frequency V / lambda on the body frequency
    assert resonance_speed_mps(p) / p.corrugation_wavelength_m == pytest.approx(body)
    assert sc.kappa == 0.5

"""Model parameters: Table 1 defaults, validation with reasons, nondimensional groups."""

from __future__ import annotations

import math

import pytest

from panto_ros.core.parameters import PantographParameters, ParameterError


def test_defaults_are_table_1_of_the_paper() -> None:
    p = PantographParameters()
    assert (p.strip_mass_kg, p.body_mass_kg) == (10.0, 3000.0)
    assert (p.pantograph_stiffness_n_per_m, p.suspension_stiffness_n_per_m) == (15000.0, 30000.0)
    assert (p.corrugation_amplitude_m, p.corrugation_wavelength_m) == (0.25e-3, 0.20)
    assert p.suspension_preload_m == 4e-3


def test_nondimensional_groups_follow_eq_3_to_5() -> None:
    sc = PantographParameters().scales
    assert sc.mu == pytest.approx(10 / 3000)
    assert sc.kappa == pytest.approx(0.5)
    assert sc.epsilon == pytest.approx(0.0625)
    assert sc.time_s == pytest.approx(math.sqrt(0.1))
    assert sc.force_n == pytest.approx(120.0)
    assert sc.line_offset == pytest.approx(3.0)
    # omega = 2 pi V / lambda * sqrt(m_b / k_s); 40 km/h
    assert sc.omega(40 / 3.6) == pytest.approx(2 * math.pi * (40 / 3.6) / 0.2 * math.sqrt(0.1))
    assert sc.speed_mps(sc.omega(12.3)) == pytest.approx(12.3)


@pytest.mark.parametrize('name, value, fragment', [
    ('strip_mass_kg', 0.0, '(0, inf)'),
    ('body_mass_kg', -3.0, 'body_mass_kg = -3.0 kg'),
    ('pantograph_stiffness_n_per_m', math.nan, 'finite'),
    ('suspension_stiffness_n_per_m', math.inf, 'suspension_stiffness_n_per_m'),
    ('corrugation_amplitude_m', -1e-4, '[0, inf)'),
    ('corrugation_wavelength_m', 0.0, 'corrugation_wavelength_m'),
    ('suspension_preload_m', -1.0, 'suspension_preload_m'),
    ('restitution', 1.5, '[0, 1]'),
    ('restitution', -0.1, 'restitution = -0.1 1'),
])
def test_bad_values_are_refused_naming_parameter_value_and_range(
        name: str, value: float, fragment: str) -> None:
    with pytest.raises(ParameterError) as err:
        PantographParameters(**{name: value})
    assert name in str(err.value)
    assert fragment in str(err.value)


def test_non_numbers_are_refused() -> None:
    with pytest.raises(ParameterError, match='not a number'):
        PantographParameters(strip_mass_kg='heavy')  # type: ignore[arg-type]


@pytest.mark.parametrize('alpha', [0.0, 1.0])
def test_restitution_limits_are_valid(alpha: float) -> None:
    assert PantographParameters(restitution=alpha).restitution == alpha


def test_replace_validates_and_rejects_unknown_names() -> None:
    p = PantographParameters()
    assert p.replace(restitution=0.7).restitution == 0.7
    with pytest.raises(ParameterError, match='unknown'):
        p.replace(damping=1.0)
    with pytest.raises(ParameterError, match='restitution'):
        p.replace(restitution=2.0)

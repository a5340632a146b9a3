"""The golden bags in bags/ obey the physics, independently of the code that made them.

Each check is recomputed from the recorded messages with the model written out here
(Table 1 parameters from the bag's parameters.json): no penetration, contact force only
in contact and never tensile, the impact law (paper Eq. 10) and the energy it implies,
energy conserved in free flight, the paper's statements per scenario, and the monitor's
outputs consistent with the state stream.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from panto_ros.bag.reader import read_arrays

BAGS = Path(__file__).resolve().parents[2] / 'bags'
NAMES = ('steady_10kmh', 'impact_40kmh', 'ramp_critical')


def load(name: str) -> tuple[dict, dict, dict, dict, dict]:
    bag = BAGS / name
    p = json.loads((bag / 'parameters.json').read_text())['parameters']
    return (p, read_arrays(bag, '/panto/state'), read_arrays(bag, '/panto/impact'),
            read_arrays(bag, '/panto/contact_loss'), read_arrays(bag, '/panto/contact_stats'))


def energy(p: dict, s: dict) -> np.ndarray:
    rel = s['strip_displacement_m'] - s['body_displacement_m']
    return 0.5 * (p['strip_mass_kg'] * s['strip_velocity_mps'] ** 2
                  + p['body_mass_kg'] * s['body_velocity_mps'] ** 2
                  + p['pantograph_stiffness_n_per_m'] * rel ** 2
                  + p['suspension_stiffness_n_per_m'] * s['body_displacement_m'] ** 2)


@pytest.mark.parametrize('name', NAMES)
def test_bags_are_small_and_complete(name: str) -> None:
    size = sum(f.stat().st_size for f in (BAGS / name).iterdir())
    assert size < 5e6
    _, s, _, _, _ = load(name)
    seq = s['sequence']
    assert (np.diff(seq) == 1).all() and seq[0] == 0
    np.testing.assert_allclose(s['header.stamp'], seq / 1000.0, atol=1e-9)


@pytest.mark.parametrize('name', NAMES)
def test_state_stream_obeys_the_unilateral_contact(name: str) -> None:
    p, s, _, _, _ = load(name)
    d_s = p['suspension_preload_m']
    assert s['gap_m'].min() >= -1e-12 * d_s * 3
    contact = s['in_contact']
    assert (s['gap_m'][contact] == 0).all()
    assert (s['contact_force_n'][~contact] == 0).all()
    assert s['contact_force_n'].min() >= -1e-9 * 120
    np.testing.assert_allclose(s['strip_displacement_m'] - s['line_displacement_m'], s['gap_m'],
                               atol=1e-15)
    # the line follows the corrugation: x_t = a sin(theta) + (1 + kappa)/kappa d_s
    kappa = p['pantograph_stiffness_n_per_m'] / p['suspension_stiffness_n_per_m']
    line = (p['corrugation_amplitude_m'] * np.sin(s['corrugation_phase_rad'])
            + (1 + kappa) / kappa * d_s)
    np.testing.assert_allclose(s['line_displacement_m'], line, atol=1e-15)
    # the contact force in contact is Eq. (3) with x_e = x_t: m_e x_t'' + k_p (x_t - x_b)
    omega = 2 * np.pi * s['speed_mps'] / p['corrugation_wavelength_m']
    accel = -p['corrugation_amplitude_m'] * omega ** 2 * np.sin(s['corrugation_phase_rad'])
    force = (p['strip_mass_kg'] * accel + p['pantograph_stiffness_n_per_m']
             * (s['line_displacement_m'] - s['body_displacement_m']))
    np.testing.assert_allclose(s['contact_force_n'][contact], force[contact], atol=1e-9)
    np.testing.assert_allclose(s['mechanical_energy_j'], energy(p, s), rtol=1e-12)


@pytest.mark.parametrize('name', NAMES)
def test_every_impact_obeys_the_impact_law(name: str) -> None:
    p, _, i, _, _ = load(name)
    alpha, m_e = i['restitution'], p['strip_mass_kg']
    before, after, line = (i['strip_velocity_before_mps'], i['strip_velocity_after_mps'],
                           i['line_velocity_mps'])
    u = line - before
    np.testing.assert_allclose(i['approach_velocity_mps'], u, atol=1e-15)
    assert (u >= 0).all()
    law = np.where(i['chatter_end'], line, -alpha * before + (1 + alpha) * line)
    np.testing.assert_allclose(after, law, atol=1e-14)
    np.testing.assert_allclose(i['impulse_ns'], m_e * (after - before), atol=1e-13)
    loss = 0.5 * m_e * u ** 2 * np.where(i['chatter_end'], 1.0, 1.0 - alpha ** 2)
    np.testing.assert_allclose(i['energy_loss_j'], loss, atol=1e-15)
    assert (np.diff(i['header.stamp']) >= 0).all()
    assert (i['impact_index'] == np.arange(len(u))).all()


@pytest.mark.parametrize('name', NAMES)
def test_energy_is_constant_during_free_flight(name: str) -> None:
    p, s, i, _, _ = load(name)
    e, t = s['mechanical_energy_j'], s['header.stamp']
    flight = ~s['in_contact']
    edges = np.concatenate([[-1.0], i['header.stamp'], [np.inf]])
    bins = np.searchsorted(edges, t, side='right')   # samples between the same two impacts
    spread = 0.0
    for k in np.unique(bins[flight]):
        sel = flight & (bins == k)
        if sel.sum() >= 2:
            spread = max(spread, float(np.ptp(e[sel]) / e[sel].mean()))
    assert spread < 1e-9


def test_10_kmh_impacts_die_out_and_the_mean_force_is_the_preload() -> None:
    _, s, i, losses, stats = load('steady_10kmh')
    assert len(i['header.stamp']) >= 2 and i['header.stamp'].max() < 0.05
    late = s['header.stamp'] > 1.0
    assert s['in_contact'][late].all()
    assert s['contact_force_n'][late].mean() == pytest.approx(120.0, abs=0.5)
    last = stats['header.stamp'] > 1.5
    assert (stats['loss_of_contact_percent'][last] == 0).all()
    np.testing.assert_allclose(stats['mean_force_n'][last], 120.0, atol=1.0)
    # each flight ends with an impact; the initial-state impact at t = 0 ends none
    assert len(losses['header.stamp']) == int((i['cause'] != 2).sum())


def test_40_kmh_one_impact_per_corrugation_period() -> None:
    p, s, i, losses, stats = load('impact_40kmh')
    v = 40 / 3.6
    period = p['corrugation_wavelength_m'] / v
    t = i['header.stamp']
    np.testing.assert_allclose(np.diff(t[t > 1.0]), period, rtol=2e-3)
    assert not s['in_contact'][s['header.stamp'] > 0.1].any()
    last = stats['header.stamp'] > 1.5
    np.testing.assert_allclose(stats['loss_of_contact_percent'][last], 100.0)
    np.testing.assert_allclose(stats['impact_rate_hz'][last], 1 / period, rtol=0.03)


def test_ramp_impacts_start_at_the_analytic_critical_speed() -> None:
    p, s, i, _, _ = load('ramp_critical')
    mu = p['strip_mass_kg'] / p['body_mass_kg']
    kappa = p['pantograph_stiffness_n_per_m'] / p['suspension_stiffness_n_per_m']
    eps = p['corrugation_amplitude_m'] / p['suspension_preload_m']
    T = math.sqrt(p['body_mass_kg'] / p['suspension_stiffness_n_per_m'])
    # steady loss of contact where eps |kappa - mu w^2 - kappa^2/(kappa+1-w^2)| = 1 (w > 1.3)
    w = np.linspace(2.0, 200.0, 2_000_001)
    c = eps * np.abs(kappa - mu * w ** 2 - kappa ** 2 / (kappa + 1 - w ** 2))
    crit_kmh = w[np.argmax(c > 1.0)] * p['corrugation_wavelength_m'] / (2 * np.pi * T) * 3.6
    assert crit_kmh == pytest.approx(25.495, abs=0.01)
    after = i['header.stamp'] > 0.1
    onset_kmh = i['speed_mps'][after][0] * 3.6
    assert crit_kmh <= onset_kmh < crit_kmh + 0.3
    speed_kmh = s['speed_mps'] * 3.6
    assert s['in_contact'][(s['header.stamp'] > 0.1) & (speed_kmh < crit_kmh)].all()
    assert not s['in_contact'][s['header.stamp'] > 13.0].all()


@pytest.mark.parametrize('name', NAMES)
def test_monitor_losses_match_the_state_stream(name: str) -> None:
    _, s, i, losses, _ = load(name)
    # every loss event ends at an impact and starts at the previous impact or separation
    impact_t = i['header.stamp']
    ends = losses['end']
    assert np.isin(np.round(ends, 9), np.round(impact_t, 9)).all()
    assert (losses['duration_s'] >= 0).all()
    np.testing.assert_allclose(losses['end'] - losses['start'], losses['duration_s'],
                               atol=1e-9)
    # the max gap of an event is the largest sampled gap between its start and end
    t, gap = s['header.stamp'], s['gap_m']
    for start, end, max_gap in zip(losses['start'], ends, losses['max_gap_m']):
        inside = (t >= start) & (t <= end)
        if inside.any():
            assert gap[inside].max() <= max_gap * (1 + 1e-12) + 1e-18

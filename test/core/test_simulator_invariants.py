"""Invariants of the exact integrator on many random scenarios (hypothesis).

No penetration, no tensile contact force, energy conserved in free flight, each impact
obeying the impact law (Eq. 10) and losing exactly the energy it implies, and the energy
budget closing over the whole run.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate
from panto_ros.core.schedule import SpeedPoint, SpeedSchedule

params_st = st.builds(
    PantographParameters,
    strip_mass_kg=st.floats(2.0, 40.0),
    body_mass_kg=st.floats(500.0, 6000.0),
    pantograph_stiffness_n_per_m=st.floats(3e3, 6e4),
    suspension_stiffness_n_per_m=st.floats(1e4, 1e5),
    corrugation_amplitude_m=st.floats(0.0, 1.0e-3),
    corrugation_wavelength_m=st.floats(0.05, 1.0),
    suspension_preload_m=st.floats(1e-3, 1e-2),
    restitution=st.floats(0.0, 1.0),
)


def _check(result) -> None:  # noqa: ANN001
    p = result.params
    sc = p.scales
    d = result.duration_s
    impact_t = np.array([i.t_s for i in result.impacts])
    times = np.concatenate([np.linspace(0.0, d, 4001),
                            np.clip(impact_t[:, None] + np.array([-1e-7, 1e-7]), 0, d).ravel()])
    st_ = result.sample(np.sort(times))
    length = sc.length_m
    # no penetration beyond round-off (the offset (1+kappa)/kappa sets the round-off scale)
    assert st_.gap_m.min() >= -1e-12 * length * sc.line_offset
    # no tensile contact force
    assert st_.contact_force_n.min() >= -1e-9 * sc.force_n
    assert (st_.contact_force_n[~st_.in_contact] == 0).all()
    # energy constant along each flight
    for a, b, contact in result.intervals():
        if contact or b - a < 1e-6:
            continue
        inner = impact_t[(impact_t > a) & (impact_t < b)]
        edges = np.concatenate([[a], inner, [b]])
        for lo, hi in zip(edges[:-1], edges[1:]):
            if hi - lo < 1e-6:
                continue
            e = result.sample(np.linspace(lo, hi, 7)[1:-1]).mechanical_energy_j
            assert np.ptp(e) <= 1e-9 * max(abs(e).max(), sc.energy_j)
    # impact law and the energy it implies
    alpha = p.restitution
    for i in result.impacts:
        u = i.line_velocity_mps - i.strip_velocity_before_mps
        vel = 1e-12 * max(sc.velocity_mps, abs(i.strip_velocity_before_mps),
                          abs(i.line_velocity_mps))
        assert abs(u - i.approach_velocity_mps) <= vel
        assert i.approach_velocity_mps >= 0
        if i.chatter_end or alpha == 0:
            expected_after, expected_loss = i.line_velocity_mps, 0.5 * p.strip_mass_kg * u * u
        else:
            expected_after = (-alpha * i.strip_velocity_before_mps
                              + (1 + alpha) * i.line_velocity_mps)
            expected_loss = 0.5 * p.strip_mass_kg * (1 - alpha ** 2) * u * u
        assert abs(i.strip_velocity_after_mps - expected_after) <= 10 * vel
        assert abs(i.energy_loss_j - expected_loss) <= 1e-12 * max(sc.energy_j, expected_loss)
        impulse = p.strip_mass_kg * (i.strip_velocity_after_mps - i.strip_velocity_before_mps)
        assert abs(i.impulse_ns - impulse) <= 1e-12 * max(sc.impulse_ns, abs(impulse)) * 10
    budget = result.energy_budget()
    assert abs(budget.residual_j) <= 1e-8 * max(sc.energy_j, budget.impact_loss_j)
    # velocity truncations below the resolvable gap are tiny next to the energy scale
    assert abs(budget.truncation_j) <= 1e-5 * sc.energy_j * (1 + len(result.impacts))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params_st, st.floats(0.0, 30.0))
def test_invariants_at_constant_speed(params: PantographParameters, speed_mps: float) -> None:
    _check(simulate(params, speed_mps, 0.4))


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params_st, st.floats(0.0, 20.0), st.floats(0.0, 20.0))
def test_invariants_with_speed_steps_and_ramps(params: PantographParameters, v1: float,
                                               v2: float) -> None:
    schedule = SpeedSchedule(v1, [SpeedPoint(0.1, v2, 'ramp'), SpeedPoint(0.2, v1, 'hold'),
                                  SpeedPoint(0.25, v2)])
    _check(simulate(params, schedule, 0.3))


def test_a_root_just_before_the_end_of_a_ramp_step_is_not_skipped() -> None:
    # found by a seeded stress run: alpha = 1, the impact lies 30 us before a ramp step and
    # the search's Newton point beyond the step (a skipped impact penetrated by 0.9 um)
    params = PantographParameters(
        strip_mass_kg=4.101900813657203, body_mass_kg=5066.388602866214,
        pantograph_stiffness_n_per_m=45696.963082511764,
        suspension_stiffness_n_per_m=28304.697525592026,
        corrugation_amplitude_m=0.0003498745866099932,
        corrugation_wavelength_m=0.7274216064411652,
        suspension_preload_m=0.004270142829162218, restitution=1.0)
    v1, v2 = 23.20193421992186, 3.3593048390204494
    schedule = SpeedSchedule(v1, [SpeedPoint(0.1, v2, 'ramp'), SpeedPoint(0.2, v1),
                                  SpeedPoint(0.25, v2)])
    _check(simulate(params, schedule, 0.3))


def test_invariants_on_the_paper_scenarios() -> None:
    for v in (10.0, 26.0, 40.0):
        _check(simulate(PantographParameters(), v / 3.6, 3.0))

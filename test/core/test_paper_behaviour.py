"""The paper's statements and the analytic theory against the simulation (defaults)."""

from __future__ import annotations

import numpy as np
import pytest

from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate
from panto_ros.core.schedule import SpeedPoint, SpeedSchedule
from panto_ros.core.theory import critical_speeds, natural_frequencies
from panto_ros.core.units import kmh_to_mps


def test_at_10_kmh_impacts_die_out_and_contact_is_restored() -> None:
    result = simulate(PantographParameters(), kmh_to_mps(10.0), 10.0)
    assert len(result.impacts) >= 2                        # there is a transient
    assert result.impacts[-1].t_s < 0.05
    assert result.final_in_contact
    a, b, contact = result.intervals()[-1]
    assert contact and a < 0.05 and b == 10.0
    # steady contact: the time-mean force is the preload k_s d_s = 120 N
    st = result.sample(np.linspace(1.0, 10.0, 90001))
    assert st.contact_force_n.mean() == pytest.approx(120.0, abs=0.5)


def test_at_40_kmh_one_impact_per_corrugation_period() -> None:
    v = kmh_to_mps(40.0)
    result = simulate(PantographParameters(), v, 30.0)
    period = 0.2 / v
    t = np.array([i.t_s for i in result.impacts if i.t_s > 5.0])
    np.testing.assert_allclose(np.diff(t), period, rtol=2e-3)
    assert len(t) == pytest.approx(25.0 / period, abs=1.5)
    assert not any(i.chatter_end for i in result.impacts)


def test_at_40_kmh_the_impacts_are_modulated_at_the_body_frequency() -> None:
    v = kmh_to_mps(40.0)
    params = PantographParameters()
    result = simulate(params, v, 40.0)
    period = 0.2 / v
    t = np.array([i.t_s for i in result.impacts if i.t_s > 5.0])
    u = np.array([i.approach_velocity_mps for i in result.impacts if i.t_s > 5.0])
    spectrum = np.abs(np.fft.rfft(u - u.mean()))
    freqs = np.fft.rfftfreq(len(u), period)
    peak = freqs[np.argmax(spectrum[1:]) + 1]
    body_hz = natural_frequencies(params).contact_body_hz
    assert peak == pytest.approx(body_hz, abs=0.05)
    assert (u.max() - u.min()) / u.mean() > 0.02            # a real modulation
    assert len(t) > 1000


@pytest.mark.parametrize('factor, persistent', [(0.94, False), (0.98, False), (0.995, False),
                                                (1.005, True), (1.03, True), (1.2, True)])
def test_impacts_persist_exactly_above_the_analytic_critical_speed(
        factor: float, persistent: bool) -> None:
    params = PantographParameters()
    v = factor * critical_speeds(params).critical_speed_mps
    result = simulate(params, v, 20.0)
    late = [i for i in result.impacts if i.t_s > 10.0]
    assert bool(late) is persistent
    assert result.final_in_contact or persistent


def test_a_deeper_corrugation_moves_the_onset_as_the_theory_says() -> None:
    params = PantographParameters(corrugation_amplitude_m=0.4e-3)
    crit = critical_speeds(params).critical_speed_mps
    assert critical_speeds(PantographParameters()).critical_speed_mps - crit > 1.0
    below = simulate(params, 0.99 * crit, 15.0)
    above = simulate(params, 1.01 * crit, 15.0)
    assert not [i for i in below.impacts if i.t_s > 8.0]
    assert [i for i in above.impacts if i.t_s > 8.0]


def test_a_ramp_through_the_critical_speed_starts_impacting_near_it() -> None:
    params = PantographParameters()
    crit_kmh = critical_speeds(params).critical_speed_mps * 3.6
    schedule = SpeedSchedule(0.0, [SpeedPoint(20.0, kmh_to_mps(40.0), 'ramp')])
    result = simulate(params, schedule, 20.0)
    later = [i for i in result.impacts if i.t_s > 0.1]
    onset_kmh = later[0].speed_mps * 3.6
    # ramp of 2 km/h per s: the first impacts come within a fraction of a km/h above the
    # steady-state critical speed (the body needs a few periods to build up)
    assert crit_kmh <= onset_kmh < crit_kmh + 0.5
    assert all(i.speed_mps * 3.6 >= crit_kmh for i in later)


def test_ramp_steps_let_the_strip_follow_the_line() -> None:
    # below the critical speed a discretised ramp must not bounce the strip at every step
    schedule = SpeedSchedule(0.0, [SpeedPoint(10.0, kmh_to_mps(20.0), 'ramp')])
    result = simulate(PantographParameters(), schedule, 10.0)
    assert not [i for i in result.impacts if i.t_s > 0.05]
    assert result.final_in_contact
    assert abs(result.energy_budget().residual_j) < 1e-9


def test_a_commanded_speed_step_in_contact_is_resolved_at_its_instant() -> None:
    for t_step in (1.0, 1.003, 1.007):
        schedule = SpeedSchedule(kmh_to_mps(10.0), [SpeedPoint(t_step, kmh_to_mps(12.0))])
        result = simulate(PantographParameters(), schedule, 2.0)
        at_step = [i for i in result.impacts if i.t_s == pytest.approx(t_step, abs=1e-12)]
        leaves = [a for a, _, c in result.intervals() if not c and a == pytest.approx(t_step)]
        assert at_step or leaves                      # an impact, or a separation, right then
        if at_step:
            assert at_step[0].cause.value == 'speed_change'

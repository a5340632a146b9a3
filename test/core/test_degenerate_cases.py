"""Degenerate inputs that must neither hang nor loop: each finishes with valid physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from panto_ros.core.parameters import PantographParameters, ParameterError
from panto_ros.core.run import simulate
from panto_ros.core.schedule import SpeedPoint, SpeedSchedule
from panto_ros.core.simulator import ImpactOscillator, InitialState, SimulationError
from panto_ros.core.theory import resonance_speed_mps
from panto_ros.core.units import kmh_to_mps


def test_plastic_impacts_stick_at_once() -> None:
    result = simulate(PantographParameters(restitution=0.0), kmh_to_mps(40.0), 2.0)
    for impact in result.impacts:
        assert impact.strip_velocity_after_mps == impact.line_velocity_mps
    # every flight ends with an impact followed by contact
    kinds = [c for _, _, c in result.intervals()]
    assert kinds[:4] == [True, False, True, False]


def test_elastic_impacts_never_restore_contact_and_lose_no_energy() -> None:
    result = simulate(PantographParameters(restitution=1.0), kmh_to_mps(10.0), 2.0)
    assert len(result.impacts) > 100 and not result.final_in_contact
    assert all(i.energy_loss_j == 0.0 for i in result.impacts)
    assert abs(result.energy_budget().residual_j) < 1e-9


def test_body_resonance_speed_does_not_hang_and_loses_contact() -> None:
    params = PantographParameters()
    v = resonance_speed_mps(params)                       # omega^2 = kappa + 1 exactly
    sc = params.scales
    assert sc.omega(v) ** 2 == pytest.approx(sc.kappa + 1.0, rel=1e-12)
    result = simulate(params, v, 200.0)
    # the secular body response grows until the contact force reaches zero
    assert any(not c for _, _, c in result.intervals()[1:])
    assert abs(result.energy_budget().residual_j) < 1e-8


def test_separation_right_after_sticking() -> None:
    # strip on a still line, body pulled far from it: the required contact force is
    # negative at once, so the strip must leave immediately (and come back later)
    osc = ImpactOscillator(PantographParameters(), 0.0,
                           InitialState(body_displacement_m=0.015), keep_history=True)
    adv = osc.advance_to(1.0)
    assert adv.transitions[0].in_contact is False
    assert adv.impacts and adv.impacts[0].t_s > 0.0


def test_zero_speed_and_zero_duration() -> None:
    r = simulate(PantographParameters(), 0.0, 1.0)
    assert r.impacts == [] and r.final_in_contact
    r0 = simulate(PantographParameters(), kmh_to_mps(40.0), 0.0)
    assert len(r0.impacts) == 1                           # the initial-state impact only


def test_speed_steps_to_and_from_zero_in_contact() -> None:
    schedule = SpeedSchedule(kmh_to_mps(10.0), [SpeedPoint(0.5, 0.0), SpeedPoint(1.0, 1.0),
                                                SpeedPoint(1.5, 0.0, 'ramp')])
    r = simulate(PantographParameters(restitution=0.0), schedule, 2.0)
    assert r.final_in_contact
    assert abs(r.energy_budget().residual_j) < 1e-9


@pytest.mark.parametrize('speed', [math.nan, -1.0, math.inf])
def test_bad_speeds_are_refused(speed: float) -> None:
    with pytest.raises(ParameterError, match='speed'):
        ImpactOscillator(PantographParameters(), speed)
    osc = ImpactOscillator(PantographParameters(), 1.0)
    with pytest.raises(ParameterError):
        osc.set_speed(speed)


def test_an_initial_state_inside_the_line_is_refused() -> None:
    with pytest.raises(ParameterError, match='penetrates'):
        ImpactOscillator(PantographParameters(), 1.0,
                         InitialState(strip_displacement_m=0.011))


def test_advancing_backwards_is_refused() -> None:
    osc = ImpactOscillator(PantographParameters(), 1.0)
    osc.advance_to(1.0)
    with pytest.raises(ValueError, match='backwards'):
        osc.advance_to(0.5)


def test_results_do_not_depend_on_how_time_is_advanced() -> None:
    params = PantographParameters()
    v = kmh_to_mps(40.0)
    whole = ImpactOscillator(params, v).advance_to(2.0).impacts
    stepped = ImpactOscillator(params, v)
    pieces = []
    for t in np.arange(1, 2001) * 1e-3:
        pieces += stepped.advance_to(float(t)).impacts
    assert [i.t_s for i in pieces] == [i.t_s for i in whole]
    assert SimulationError.__name__ == 'SimulationError'

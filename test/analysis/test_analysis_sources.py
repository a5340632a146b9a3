"""A bag, a simulate directory and a core result load into the same arrays."""

from __future__ import annotations

import numpy as np
import pytest

from panto_ros.analysis import sources as src
from panto_ros.core.output import write_result
from panto_ros.core.run import simulate
from panto_ros.core.schedule import SpeedPoint, SpeedSchedule
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import kmh_to_mps

from .analysis_helpers import PARAMS, core_result, write_bag_of


def test_a_simulate_directory_loads_the_states_impacts_and_exact_losses(tmp_path):
    result = core_result(40.0, 1.0)
    write_result(result, tmp_path, 1e-3)
    run = src.load_run(tmp_path)
    samples = result.sample_uniform(1e-3)
    for name in src.STATE_FIELDS:
        np.testing.assert_array_equal(run.states[name], getattr(samples, name))
    np.testing.assert_array_equal(run.impacts['t_s'], [i.t_s for i in result.impacts])
    np.testing.assert_array_equal(run.impacts['cause'], [i.cause.value for i in result.impacts])
    np.testing.assert_array_equal(run.losses, np.array(result.contact_losses()))
    assert run.params == PARAMS and run.params_known


def test_a_bag_loads_into_the_same_arrays_as_the_core_result(tmp_path):
    pytest.importorskip('panto_msgs.msg')
    result = core_result(40.0, 1.0)
    bag = write_bag_of(result, tmp_path / 'bag')
    run = src.load_run(bag)
    direct = src.from_result(result, 1e-3)
    np.testing.assert_allclose(run.states['t_s'], direct.states['t_s'], rtol=0, atol=1e-9)
    for name in src.STATE_FIELDS[1:]:
        np.testing.assert_array_equal(run.states[name], direct.states[name])
    for name in src.IMPACT_FIELDS[1:]:
        np.testing.assert_array_equal(run.impacts[name], direct.impacts[name])
    assert not run.params_known and run.params == PARAMS
    # losses from 1 kHz samples: each free flight between two impacts is found (at 40 km/h
    # the strip flies all period), with exact impact times as its ends
    inner = direct.losses[1:-1]
    found = {tuple(np.round(row, 9)) for row in run.losses}
    assert sum(tuple(np.round(row, 9)) in found for row in inner) >= 0.95 * len(inner)


def test_flights_are_rebuilt_from_samples_and_cut_at_impacts():
    t = np.arange(10) * 1.0
    contact = np.array([1, 1, 0, 0, 0, 1, 1, 0, 0, 1], dtype=bool)
    impacts = np.array([1.5, 3.2, 4.5, 8.5])
    flights = src.flights_from_samples(t, contact, impacts)
    # a rebound at 1.5 starts the first flight; the impact at 4.5 ends it (not 5.0)
    assert flights == [(1.5, 4.5), (7.0, 8.5)]
    losses = src.split_losses(flights, impacts)
    np.testing.assert_array_equal(losses, [[1.5, 3.2], [3.2, 4.5], [7.0, 8.5]])


def test_summarise_counts_impacts_losses_and_arcs_in_a_window():
    t = np.linspace(0.0, 1.0, 1001)
    states = {k: np.zeros_like(t) for k in src.STATE_FIELDS}
    states.update(t_s=t, in_contact=np.ones_like(t, dtype=bool))
    impacts = src._impacts_from_records([
        {k: 0.0 for k in src.IMPACT_FIELDS} | {'t_s': ti, 'approach_velocity_mps': u,
                                                'cause': 'gap_closure', 'chatter_end': False}
        for ti, u in ((0.1, 0.2), (0.6, 0.5))])
    losses = np.array([[0.100, 0.102], [0.5, 0.6]])  # 2 ms and 100 ms
    run = src.RunData(states, impacts, losses, PARAMS, True, 'synthetic')
    s = src.summarise(run)
    assert (s.n_impacts, s.n_losses, s.n_arcs) == (2, 2, 1)
    assert s.loss_of_contact_percent == pytest.approx(10.2)
    assert s.arcing_percent == pytest.approx(10.0)
    assert s.max_approach_velocity_mps == 0.5
    late = src.summarise(run, 0.55, 1.0)
    assert late.loss_of_contact_percent == pytest.approx(100 * 0.05 / 0.45)
    assert late.n_impacts == 1


def test_the_onset_in_a_ramp_is_near_the_analytic_critical_speed():
    crit = critical_speeds(PARAMS).critical_speed_mps
    schedule = SpeedSchedule(kmh_to_mps(20.0), [SpeedPoint(8.0, kmh_to_mps(40.0), 'ramp'),
                                                 SpeedPoint(10.0, kmh_to_mps(40.0))])
    run = src.from_result(simulate(PARAMS, schedule, 10.0), 1e-3)
    onset = src.ramp_onset(run)
    assert onset is not None
    # the ramp (2.5 km/h/s) is past critical before impacts have grown: onset is above it
    assert crit <= onset.speed_mps <= crit + kmh_to_mps(2.5)
    # the ramp's speed steps give tiny impacts below critical too; they are ignored
    weak = run.impacts['approach_velocity_mps'] < src.ONSET_MIN_APPROACH_MPS
    assert (run.impacts['speed_mps'][weak] < crit).any()


def test_no_onset_when_impacts_die_out():
    run = src.from_result(core_result(10.0, 1.0), 1e-3)
    assert src.ramp_onset(run) is None


def test_an_unknown_path_is_refused_with_its_name(tmp_path):
    with pytest.raises(src.SourceError, match='neither a bag'):
        src.load_run(tmp_path)
    with pytest.raises(src.SourceError, match='no such file'):
        src.load_run(tmp_path / 'missing')

"""Speed sweeps: the onset of persistent impacts, continuation, and executors that agree."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from panto_ros.analysis import sweep as S
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import kmh_to_mps, mps_to_kmh

from .analysis_helpers import PARAMS

STEP_KMH = 0.5
SETTINGS = S.SweepSettings(duration_s=10.0, settle_fraction=0.5, max_points=20)


def analytic_kmh(params: PantographParameters) -> float:
    return mps_to_kmh(critical_speeds(params).critical_speed_mps)


@pytest.mark.parametrize('params', [
    PARAMS,
    PARAMS.replace(corrugation_amplitude_m=0.4e-3),      # literature wear, 20.34 km/h
    PARAMS.replace(pantograph_stiffness_n_per_m=25000.0),  # stiffer pantograph, 25.75 km/h
], ids=['table-1', 'amplitude-0.4mm', 'stiffness-25kN'])
def test_the_sweep_finds_the_onset_within_one_step_of_the_analytic_critical_speed(params):
    crit = analytic_kmh(params)
    speeds = S.speed_grid(math.floor(crit) - 3.0, math.floor(crit) + 3.0, STEP_KMH)
    table = S.run_sweep(S.plan(speeds, params, ['independent', 'up']), SETTINGS, workers=2,
                        progress=None)
    for branch in ('independent', 'up'):
        onset = S.onset(table.points, branch)
        assert onset.speed_kmh is not None
        assert onset.speed_kmh - onset.below_kmh == STEP_KMH
        assert abs(onset.speed_kmh - crit) <= STEP_KMH, (branch, onset, crit)
    # from rest the onset brackets the steady-state (A = 0) critical speed; on the up branch
    # the undamped body keeps the oscillation it gathered below (A != 0 in Eq. 8), which
    # can move the onset down by a step
    assert S.onset(table.points, 'independent').brackets(crit)


def test_the_default_grid_brackets_the_default_critical_speed_between_25_and_25_5_kmh():
    speeds = S.speed_grid(24.0, 26.0, STEP_KMH)
    table = S.run_sweep(S.plan(speeds, PARAMS, ['independent']), SETTINGS, workers=1,
                        progress=None)
    persistent = {r['speed_kmh']: r['persistent'] for r in table.points}
    assert persistent == {24.0: False, 24.5: False, 25.0: False, 25.5: True, 26.0: True}
    assert 25.0 < analytic_kmh(PARAMS) <= 25.5


def test_a_point_record_matches_the_core_run_it_reduces():
    res, end = S.run_point(PARAMS, 40.0, SETTINGS)
    run = simulate(PARAMS, kmh_to_mps(40.0), SETTINGS.duration_s)
    late = [i for i in run.impacts if i.t_s >= SETTINGS.settle_s]
    rec = res.record
    assert rec['n_impacts'] == len(run.impacts)
    assert rec['n_impacts_settled'] == len(late) and rec['persistent']
    assert rec['impact_rate_hz'] == len(late) / 5.0
    # one impact per corrugation period at 40 km/h (paper, Figure 2(b))
    assert rec['impacts_per_period'] == pytest.approx(1.0, abs=0.01)
    assert rec['max_approach_velocity_mps'] == max(i.approach_velocity_mps for i in late)
    assert [r['approach_velocity_mps'] for r in res.impacts] == \
        [i.approach_velocity_mps for i in late[-20:]]
    assert end.strip_displacement_m == rec['final_strip_displacement_m']


def test_the_section_is_sampled_once_per_period_at_its_phase():
    v = kmh_to_mps(40.0)
    times = S.section_times_s(v, 0.2, 0.7, 1.0, 2.0, math.pi)
    np.testing.assert_allclose(np.diff(times), 0.2 / v)
    phase = np.mod(0.7 + 2 * math.pi * v / 0.2 * times, 2 * math.pi)
    np.testing.assert_allclose(phase, math.pi, atol=1e-9)
    assert 1.0 <= times[0] and times[-1] <= 2.0
    res, _ = S.run_point(PARAMS, 40.0, S.SweepSettings(2.0, 0.5, 1000))
    run = simulate(PARAMS, v, 2.0)
    ts = np.array([r['t_s'] for r in res.section])
    np.testing.assert_array_equal([r['gap_mm'] for r in res.section], run.sample(ts).gap_m * 1e3)


def test_continuation_starts_each_point_from_the_previous_final_state():
    chain = S.Chain('down', (40.0, 30.0), PARAMS)
    first, second = S.run_chain(chain, SETTINGS)
    _, end = S.run_point(PARAMS, 40.0, SETTINGS)
    again, _ = S.run_point(PARAMS, 30.0, SETTINGS, end, branch='down', step=1)
    assert second.record == again.record
    cold, _ = S.run_point(PARAMS, 30.0, SETTINGS, branch='down', step=1)
    assert cold.record != second.record
    assert [first.record['step'], second.record['step']] == [0, 1]


def test_plan_makes_one_chain_per_independent_point_and_one_per_continuation_branch():
    chains = S.plan([30.0, 10.0, 20.0], PARAMS)
    assert [c.branch for c in chains] == ['independent'] * 3 + ['up', 'down']
    assert chains[3].speeds_kmh == (10.0, 20.0, 30.0)
    assert chains[4].speeds_kmh == (30.0, 20.0, 10.0)
    two = S.plan([10.0], PARAMS, ['up'], 'restitution', [0.2, 0.5])
    assert [c.params.restitution for c in two] == [0.2, 0.5]
    with pytest.raises(ValueError, match='unknown branch'):
        S.plan([10.0], PARAMS, ['sideways'])


def test_speed_grid_includes_both_ends():
    assert S.speed_grid(0.0, 1.0, 0.25) == (0.0, 0.25, 0.5, 0.75, 1.0)
    assert len(S.speed_grid(0.0, 100.0, 0.5)) == 201


def small_plan():
    return S.plan([10.0, 30.0, 40.0], PARAMS, ['independent', 'up', 'down'],
                  'restitution', [0.2, 0.5])


SMALL = S.SweepSettings(duration_s=2.0, settle_fraction=0.5, max_points=10)


def test_the_process_pool_gives_the_same_tables_as_a_single_process(tmp_path):
    inline = S.run_sweep(small_plan(), SMALL, workers=1, progress=None)
    pooled = S.run_sweep(small_plan(), SMALL, workers=2, progress=None)
    a = S.write_tables(inline, tmp_path / 'a')
    b = S.write_tables(pooled, tmp_path / 'b')
    for kind in ('points', 'section', 'impacts'):
        assert a[kind].read_bytes() == b[kind].read_bytes()


def test_the_dask_path_gives_the_same_tables_as_the_local_path(tmp_path):
    distributed = pytest.importorskip('distributed')
    local = S.run_sweep(small_plan(), SMALL, workers=2, progress=None)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        remote = S.run_sweep(small_plan(), SMALL, scheduler=cluster.scheduler_address,
                             progress=None)
    a = S.write_tables(local, tmp_path / 'local')
    b = S.write_tables(remote, tmp_path / 'dask')
    for kind in ('points', 'section', 'impacts'):
        assert a[kind].read_bytes() == b[kind].read_bytes()
    assert len(local.points) == 2 * (3 + 3 + 3)


def test_tables_round_trip_through_csv_exactly(tmp_path):
    table = S.run_sweep(S.plan([35.0], PARAMS, ['up'], 'restitution', [0.2]), SMALL,
                        workers=1, progress=None)
    S.write_tables(table, tmp_path)
    back = S.read_tables(tmp_path)
    assert back.points == table.points
    assert back.section == table.section and back.impacts == table.impacts
    assert len(back.section) == 10


def rows(*persistent: bool, branch: str = 'independent') -> list[dict]:
    return [{'branch': branch, 'param_value': math.nan, 'speed_kmh': float(k),
             'persistent': p} for k, p in enumerate(persistent)]


def test_the_onset_is_the_start_of_the_persistent_band_that_reaches_the_top_speed():
    assert S.onset(rows(False, True, False, False, True, True)) == S.Onset(4.0, 3.0)
    assert S.onset(rows(True, True)) == S.Onset(0.0, None)
    assert S.onset(rows(True, False)) == S.Onset(None, None)
    assert S.Onset(4.0, 3.0).brackets(3.5) and not S.Onset(4.0, 3.0).brackets(3.0)


def test_coexistence_lists_speeds_where_up_and_down_disagree():
    points = rows(False, True, True, branch='up') + rows(True, True, True, branch='down')
    assert S.coexistence_kmh(points) == [0.0]


def test_the_progress_bar_counts_points_on_its_stream():
    out = io.StringIO()
    S.run_sweep(S.plan([10.0, 20.0], PARAMS, ['independent']), SMALL, workers=1,
                progress=out, label='test')
    lines = out.getvalue().splitlines()
    assert lines[-1].startswith('test [') and '2/2 points' in lines[-1]

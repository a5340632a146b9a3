"""Figures are drawn from the data: every curve on the axes is the input, converted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from panto_ros.analysis import figures as F
from panto_ros.analysis import sweep as S
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import mps_to_kmh

from .analysis_helpers import PARAMS, core_run

STRIP0_M, BODY0_M = 0.012, 0.004  # static positions of the Table 1 defaults


def line_xy(ax, label: str) -> np.ndarray:
    """(x, y) data of the line with this legend label."""
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(line.get_xydata())


def test_static_positions_are_the_table_1_equilibrium():
    assert F.static_positions_m(PARAMS) == pytest.approx((STRIP0_M, BODY0_M))


def test_time_history_plots_the_states_in_mm_relative_to_static_and_force_in_n():
    run = core_run(40.0, 1.0)
    window = (0.2, 0.4)
    fig, plotted = F.time_history(run.states, run.impacts, PARAMS, window_s=window)
    ax_x, ax_g, ax_f, ax_u = fig.axes
    t = run.states['t_s']
    m = (t >= window[0]) & (t <= window[1])
    expect = {
        'contact strip $x_e$': (run.states['strip_displacement_m'] - STRIP0_M) * 1e3,
        'line surface $x_t$': (run.states['line_displacement_m'] - STRIP0_M) * 1e3,
        'vehicle body $x_b$': (run.states['body_displacement_m'] - BODY0_M) * 1e3,
    }
    for label, y in expect.items():
        xy = line_xy(ax_x, label)
        np.testing.assert_array_equal(xy[:, 0], t[m])
        np.testing.assert_allclose(xy[:, 1], y[m], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ax_g.get_lines()[0].get_xydata()[:, 1],
                               run.states['gap_m'][m] * 1e3, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(ax_f.get_lines()[0].get_xydata()[:, 1],
                                  run.states['contact_force_n'][m])
    assert 'mm' in ax_x.get_ylabel() and 'static' in ax_x.get_ylabel()
    assert '[N]' in ax_f.get_ylabel()
    assert ax_u.get_xlim() == window
    ti = run.impacts['t_s']
    mi = (ti >= window[0]) & (ti <= window[1])
    dots = ax_u.get_lines()[0].get_xydata()
    np.testing.assert_array_equal(dots[:, 0], ti[mi])
    np.testing.assert_array_equal(dots[:, 1], run.impacts['approach_velocity_mps'][mi])
    markers = line_xy(ax_g, 'impact')
    np.testing.assert_array_equal(markers[:, 0], ti[mi])
    assert np.all(markers[:, 1] == 0.0)
    np.testing.assert_array_equal(plotted['force_n'][1], run.states['contact_force_n'][m])


def test_figure_2a_title_names_the_speed_in_kmh_and_shows_impacts_dying_out():
    run = core_run(10.0, 1.0)
    fig, plotted = F.figure_2a(run.states, run.impacts, PARAMS, (0.0, 0.25))
    assert '10 km/h' in fig._suptitle.get_text()
    times, _ = plotted['impact_velocity_mps']
    assert 0 < times.size and times.max() < 0.05
    assert plotted['gap_mm'][1][plotted['gap_mm'][0] > 0.05].max() == 0.0


def test_figure_2b_marks_each_corrugation_period_and_one_impact_falls_in_each():
    run = core_run(40.0, 3.0)
    fig, plotted = F.figure_2b(run.states, run.impacts, PARAMS, (2.0, 2.2))
    starts = plotted['period_starts_s'][0]
    period = PARAMS.corrugation_wavelength_m / (40.0 / 3.6)
    np.testing.assert_allclose(np.diff(starts), period, rtol=1e-9)
    impacts = plotted['impact_velocity_mps'][0]
    counts = np.histogram(impacts, bins=starts)[0]
    assert np.all(counts == 1)
    assert '40 km/h' in fig._suptitle.get_text()


def test_figure_2c_draws_the_long_window_without_stems():
    run = core_run(40.0, 3.0)
    fig, plotted = F.figure_2c(run.states, run.impacts, PARAMS, (0.5, 3.0))
    assert len(fig.axes[3].collections) == 0  # no stems
    assert plotted['body_mm'][0][0] >= 0.5 and plotted['body_mm'][0][-1] <= 3.0


def test_period_starts_are_where_the_phase_is_2_pi():
    v = 40.0 / 3.6
    t = np.arange(0.0, 0.2, 1e-3)
    phase = np.mod(0.3 + 2 * math.pi * v / 0.2 * t, 2 * math.pi)
    starts = F.period_starts_s(t, phase, np.full_like(t, v), 0.2)
    np.testing.assert_allclose(np.mod(0.3 + 2 * math.pi * v / 0.2 * starts + 1e-9, 2 * math.pi),
                               0.0, atol=1e-6)


def test_auto_windows_follow_the_speeds_of_the_run():
    low = core_run(10.0, 1.0)
    high = core_run(40.0, 3.0)
    assert F.auto_windows(low.states, PARAMS) == {'2a': (0.0, 0.25), '2b': None, '2c': None}
    w = F.auto_windows(high.states, PARAMS)
    assert w['2a'] is None
    assert w['2b'] == pytest.approx((3.0 - 5 * 0.2 / (40 / 3.6), 3.0))
    assert w['2c'] == (0.0, 3.0)


def test_ramp_overview_plots_speed_in_kmh_and_the_analytic_critical_speed():
    run = core_run(40.0, 0.5)
    fig, plotted = F.ramp_overview(run.states, run.impacts, PARAMS, onset_t_s=0.1)
    ax_v = fig.axes[0]
    np.testing.assert_allclose(ax_v.get_lines()[0].get_xydata()[:, 1],
                               run.states['speed_mps'] * 3.6)
    crit = mps_to_kmh(critical_speeds(PARAMS).critical_speed_mps)
    assert any(np.allclose(ln.get_ydata(), crit) for ln in ax_v.get_lines()[1:])


@pytest.fixture(scope='module')
def small_sweep() -> S.SweepTable:
    chains = S.plan([20.0, 30.0, 40.0], PARAMS, ['independent', 'up'])
    return S.run_sweep(chains, S.SweepSettings(2.0, 0.5, 20), workers=1, progress=None)


def test_bifurcation_diagram_plots_the_sweep_tables(small_sweep):
    fig, plotted = F.bifurcation_diagram(small_sweep.points, small_sweep.section,
                                         small_sweep.impacts, PARAMS, onset_kmh=30.0)
    ax_u, ax_g, ax_b = fig.axes
    for ax, rows, key in ((ax_u, small_sweep.impacts, 'approach_velocity_mps'),
                          (ax_g, small_sweep.section, 'gap_mm'),
                          (ax_b, small_sweep.section, 'body_displacement_mm')):
        for k, branch in enumerate(('independent', 'up')):
            xy = ax.get_lines()[k].get_xydata()
            mine = [r for r in rows if r['branch'] == branch]
            np.testing.assert_array_equal(xy[:, 0], [r['speed_kmh'] for r in mine])
            np.testing.assert_array_equal(xy[:, 1], [r[key] for r in mine])
    assert ax_b.get_xlabel() == 'running speed V [km/h]'
    assert 'up_section_gap_mm' in plotted


def test_loss_ratio_diagram_plots_the_point_records(small_sweep):
    fig, plotted = F.loss_ratio_diagram(small_sweep.points, PARAMS)
    rows = [r for r in small_sweep.points if r['branch'] == 'up']
    x, y = plotted['up_impacts_per_period']
    np.testing.assert_array_equal(x, [20.0, 30.0, 40.0])
    np.testing.assert_array_equal(y, [r['impacts_per_period'] for r in rows])
    ys = [ln.get_ydata() for ln in fig.axes[1].get_lines()]
    assert any(np.array_equal(v, y) for v in ys)


def test_stability_map_grid_holds_the_records_and_the_analytic_curve():
    chains = S.plan([20.0, 30.0], PARAMS, ['independent'], 'corrugation_amplitude_m',
                    [0.25e-3, 0.4e-3])
    table = S.run_sweep(chains, S.SweepSettings(1.0, 0.5, 5), workers=1, progress=None)
    fig, plotted = F.stability_map(table.points, PARAMS, 'corrugation_amplitude_m')
    speeds, grid = plotted['grid']
    np.testing.assert_array_equal(speeds, [20.0, 30.0])
    for r in table.points:
        i = [0.25e-3, 0.4e-3].index(r['param_value'])
        j = [20.0, 30.0].index(r['speed_kmh'])
        assert grid[i, j] == r['impacts_per_period']
    curve, values = plotted['critical_kmh']
    crit = mps_to_kmh(critical_speeds(PARAMS.replace(corrugation_amplitude_m=0.4e-3))
                      .critical_speed_mps)
    assert curve[-1] == pytest.approx(crit)
    assert values[-1] == 0.4e-3


def test_save_writes_png_and_svg_without_timestamps(tmp_path):
    run = core_run(10.0, 0.3)
    fig, _ = F.figure_2a(run.states, run.impacts, PARAMS)
    png, svg = F.save(fig, tmp_path / 'a')
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    text = svg.read_text()
    assert text.lstrip().startswith('<?xml') and '<dc:date>' not in text

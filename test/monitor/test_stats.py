"""Window statistics, the 20 Hz low-pass and the quality criteria on known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from panto_ros.monitor import (
    ContactLoss,
    Level,
    LowPass,
    MonitorConfig,
    Thresholds,
    WindowStatistics,
    analyse,
    assess,
)
from panto_ros.monitor.records import impact_record


def test_lowpass_steady_state_and_minus_3db_at_cutoff():
    lp = LowPass(20.0)
    assert [lp(k * 1e-3, 120.0) for k in range(100)] == pytest.approx([120.0] * 100)
    t = np.arange(0, 2.0, 1e-3)
    lp = LowPass(20.0)
    y = lp.filter_array(t, np.sin(2 * math.pi * 20.0 * t))
    amplitude = np.abs(y[1000:]).max()
    assert amplitude == pytest.approx(1 / math.sqrt(2), abs=0.02)
    lp = LowPass(20.0)
    slow = lp.filter_array(t, np.sin(2 * math.pi * 1.0 * t))
    assert np.abs(slow[1000:]).max() == pytest.approx(1.0, abs=0.01)


def test_lowpass_passes_through_when_cutoff_above_nyquist():
    lp = LowPass(800.0)
    assert [lp(k * 1e-3, float(k)) for k in range(5)] == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_constructed_window_with_known_losses():
    win = WindowStatistics(window_s=1.0, cutoff_hz=20.0, arc_min_duration_s=0.005)
    for k in range(2001):
        t = k * 1e-3
        lost = 1.5 <= t < 1.55 or 1.8 <= t < 1.803
        win.add_sample(t, 0.0 if lost else 100.0)
    win.add_loss(ContactLoss(0, 1.5, 1.55, 1e-3, 1, 0.1, 10.0, True))
    win.add_loss(ContactLoss(1, 1.8, 1.803, 1e-4, 1, 0.05, 10.0, False))
    win.add_impact(1.55, 0.1)
    win.add_impact(1.803, 0.05)
    win.add_missing(1.9, 2)
    stats = win.statistics(2.0)
    assert stats.samples == 1000 and stats.window_s == 1.0
    assert stats.loss_of_contact_percent == pytest.approx(5.3)
    assert stats.arcing_percent == pytest.approx(5.0)
    assert stats.losses == 2 and stats.arcs == 1
    assert stats.impact_rate_hz == 2.0 and stats.max_approach_velocity_mps == 0.1
    assert stats.mean_force_n == pytest.approx(100.0 * (1 - 0.053))
    assert stats.min_force_n == 0.0 and stats.max_force_n == 100.0
    assert stats.statistical_min_force_n == pytest.approx(stats.mean_force_n
                                                          - 3 * stats.std_force_n)
    assert stats.missing_samples == 2
    # an open loss counts up to the end of the window
    open_stats = win.statistics(2.0, open_loss_start_s=1.99)
    assert open_stats.loss_of_contact_percent == pytest.approx(6.3)
    assert open_stats.arcing_percent == pytest.approx(6.0)


def test_continuous_contact_at_10_kmh_after_the_transient():
    """Known answer: contact holds at 10 km/h, mean force = the static 120 N.

    The steady force oscillates +-15 N at the corrugation frequency V / lambda = 13.9 Hz;
    a 1 s window holds a non-integer number of periods, so its mean is within
    15 N / (pi * 13.9) ~ 0.35 N of 120 N: tolerance 1 N.
    """
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.core.theory import steady_contact_force_n

    params = PantographParameters()
    run = simulate(params, 10.0 / 3.6, 4.0)
    s = run.sample_uniform(1e-3)
    _, stats = analyse(s.t_s, s.in_contact, s.contact_force_n,
                       [impact_record(i) for i in run.impacts], gap_m=s.gap_m,
                       config=MonitorConfig(window_s=1.0))
    late = [st for st in stats if st.t_end_s >= 2.0]
    assert late
    lo, hi = steady_contact_force_n(params, 10.0 / 3.6)
    for st in late:
        assert st.loss_of_contact_percent == 0.0 and st.arcing_percent == 0.0
        assert st.losses == 0 and st.impact_rate_hz == 0.0
        assert st.mean_force_n == pytest.approx(120.0, abs=1.0)
        assert st.mean_force_filtered_n == pytest.approx(120.0, abs=1.0)
        assert st.min_force_n >= lo - 1.0 and st.max_force_n <= hi + 1.0
        level, summary, _ = assess(st, Thresholds())
        assert level == Level.OK, summary


def test_impact_oscillation_at_40_kmh_is_an_error():
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate

    run = simulate(PantographParameters(), 40.0 / 3.6, 2.0)
    s = run.sample_uniform(1e-3)
    _, stats = analyse(s.t_s, s.in_contact, s.contact_force_n,
                       [impact_record(i) for i in run.impacts])
    st = stats[-1]
    assert st.loss_of_contact_percent == pytest.approx(100.0)
    assert st.impact_rate_hz == pytest.approx(40 / 3.6 / 0.2, rel=0.1)   # one per period
    level, summary, checks = assess(st, Thresholds())
    assert level == Level.ERROR and 'arcing' in summary


def test_quality_levels():
    base = dict(t_end_s=1.0, window_s=1.0, samples=1000, mean_force_n=120.0, std_force_n=10.0,
                min_force_n=100.0, max_force_n=140.0, statistical_min_force_n=90.0,
                statistical_max_force_n=150.0, filter_cutoff_hz=20.0,
                mean_force_filtered_n=120.0, std_force_filtered_n=10.0,
                statistical_min_force_filtered_n=90.0, statistical_max_force_filtered_n=150.0,
                loss_of_contact_percent=0.0, arcing_percent=0.0, arc_min_duration_s=0.005,
                losses=0, arcs=0, impact_rate_hz=0.0, max_approach_velocity_mps=0.0,
                missing_samples=0)
    from panto_ros.monitor import ContactStats

    assert assess(ContactStats(**base), Thresholds())[0] == Level.OK
    wide = {**base, 'std_force_filtered_n': 45.0, 'statistical_min_force_filtered_n': -15.0}
    assert assess(ContactStats(**wide), Thresholds())[0] == Level.WARN
    missing = {**base, 'missing_samples': 1}
    assert assess(ContactStats(**missing), Thresholds())[0] == Level.ERROR
    assert assess(ContactStats(**missing), Thresholds(max_missing_samples=5))[0] == Level.OK
    empty = {**base, 'samples': 0}
    assert assess(ContactStats(**empty), Thresholds())[0] == Level.STALE

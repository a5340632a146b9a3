"""The suite over the middleware: simulator -> contact_monitor, and the monitor on a
constructed stream with known losses and a sequence gap."""

from __future__ import annotations

from typing import Any

import pytest
from conftest import spin_until

from nodes.test_simulator import make_simulator, run_to_end

pytestmark = pytest.mark.ros


class MonitorListener:
    """Collects the monitor's outputs."""

    def __init__(self, node: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        from panto_msgs.msg import ContactLossEvent, ContactStatistics
        from panto_ros.ros import qos

        self.losses: list[Any] = []
        self.stats: list[Any] = []
        self.diagnostics: list[Any] = []
        node.create_subscription(ContactLossEvent, '/panto/contact_loss', self.losses.append,
                                 qos.EVENTS)
        node.create_subscription(ContactStatistics, '/panto/contact_stats', self.stats.append,
                                 qos.REPORTS)
        node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                                 qos.REPORTS)


def _ns(stamp: Any) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


def make_monitor(ros_context: Any, add_node: Any, name: str, **params: Any) -> Any:
    from rclpy.parameter import Parameter

    from panto_ros.nodes.contact_monitor import ContactMonitorNode

    overrides = [Parameter(key, value=value) for key, value in params.items()]
    return add_node(ContactMonitorNode(f'{name}_monitor', context=ros_context,
                                       parameter_overrides=overrides))


def test_suite_at_40_kmh_as_fast_as_possible(ros_context, ros_executor, add_node, make_node,
                                             listener, unique_name):
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate

    duration = 3.0
    monitor = make_monitor(ros_context, add_node, unique_name)
    out = MonitorListener(make_node(f'{unique_name}_out'))
    # the listener and the monitor: two subscribers each of state and impacts
    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=40.0,
                         real_time_factor=0.0, duration_s=duration, min_state_subscribers=2,
                         min_impact_subscribers=2)
    run_to_end(ros_executor, sim, listener)
    assert spin_until(ros_executor, lambda: monitor.monitor.samples == 3001
                      and len(out.stats) == monitor.stats_published
                      and len(out.losses) == monitor.losses_published, 10.0)

    assert [m.sequence for m in listener.states] == list(range(3001))
    assert monitor.monitor.missing_samples == 0
    core = simulate(PantographParameters(), 40.0 / 3.6, duration)
    assert [(m.impact_index, _ns(m.header.stamp)) for m in listener.impacts] == [
        (i.index, round(i.t_s * 1e9)) for i in core.impacts]
    assert listener.clock == sorted(set(listener.clock))

    # loss events agree with the in_contact flags of the received stream ...
    events = [(_ns(e.start), _ns(e.end)) for e in out.losses]
    assert events and [e.event_index for e in out.losses] == list(range(len(events)))
    for (start, end), later in zip(events, events[1:] + [(None, None)]):
        assert start < end
        if later[0] is not None:
            assert later[0] >= end
    for m in listener.states:
        t = _ns(m.header.stamp)
        inside = any(start <= t < end for start, end in events) or t >= events[-1][1]
        if not m.in_contact:
            assert inside, t                     # every sample out of contact is in a loss
        if m.in_contact:
            assert not any(start < t < end for start, end in events), t
    # ... and with the core's losses: each one ends at an impact, exactly
    ended = [(a, b) for a, b in core.contact_losses() if b < duration]
    assert [end for _, end in events] == [round(b * 1e9) for _, b in ended]

    last = out.stats[-1]
    assert len(out.stats) == 30                  # 10 Hz of simulation time over 3 s
    assert last.loss_of_contact_percent == pytest.approx(100.0)
    assert last.missing_samples == 0 and last.samples == 1000
    assert out.diagnostics[-1].status[0].level == bytes([2])        # arcing: ERROR
    assert out.diagnostics[-1].status[1].level == bytes([0])        # stream complete


def test_monitor_statistics_at_10_kmh(ros_context, ros_executor, add_node, make_node, listener,
                                      unique_name):
    """Known answer: continuous contact after the transient, Fm = 120 N (+-1 N, see
    test/monitor/test_stats.py), no loss, diagnostics OK."""
    monitor = make_monitor(ros_context, add_node, unique_name, stats_rate_hz=2.0)
    out = MonitorListener(make_node(f'{unique_name}_out'))
    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=10.0,
                         real_time_factor=0.0, duration_s=3.0, min_state_subscribers=2,
                         min_impact_subscribers=2)
    run_to_end(ros_executor, sim, listener)
    assert spin_until(ros_executor, lambda: len(out.stats) == 6, 10.0)
    late = [s for s in out.stats if _ns(s.header.stamp) >= 2 * 10**9]
    assert len(late) == 3
    for s in late:
        assert s.loss_of_contact_percent == 0.0 and s.losses == 0
        assert s.mean_force_n == pytest.approx(120.0, abs=1.0)
        assert s.mean_force_filtered_n == pytest.approx(120.0, abs=1.0)
        assert s.statistical_min_force_filtered_n > 0.0
    assert out.diagnostics[-1].status[0].level == bytes([0])
    assert monitor.monitor.missing_samples == 0


def test_monitor_on_a_constructed_stream(ros_context, ros_executor, add_node, make_node,
                                         unique_name):
    from panto_msgs.msg import ImpactEvent, PantographState
    from panto_ros.ros import messages, qos

    monitor = make_monitor(ros_context, add_node, unique_name, stats_rate_hz=10.0)
    out = MonitorListener(make_node(f'{unique_name}_out'))
    src = make_node(f'{unique_name}_src')
    state_pub = src.create_publisher(PantographState, '/panto/state', qos.STREAM)
    impact_pub = src.create_publisher(ImpactEvent, '/panto/impact', qos.STREAM)
    assert spin_until(ros_executor, lambda: state_pub.get_subscription_count() >= 1
                      and impact_pub.get_subscription_count() >= 1, 10.0)
    # 0.5 s at 1 kHz: flight from 0.200 s to the impact at 0.2305 s (an arc), samples
    # 300..304 lost on the way
    impacts = 0
    for k in range(501):
        t = k * 1e-3
        if k == 231:
            impact_pub.publish(ImpactEvent(
                header=messages.header(0.2305), impact_index=0, approach_velocity_mps=0.05,
                strip_velocity_before_mps=0.06, strip_velocity_after_mps=0.01,
                line_velocity_mps=0.01, chatter_end=True))
            impacts = 1
        if 300 <= k < 305:
            continue
        flying = 200 <= k <= 230
        state_pub.publish(PantographState(
            header=messages.header(t), sequence=k, in_contact=not flying,
            contact_force_n=0.0 if flying else 120.0, gap_m=1e-4 if flying else 0.0,
            impact_count=impacts))
        if k % 50 == 0:
            ros_executor.spin_once(timeout_sec=0.0)
    assert spin_until(ros_executor, lambda: monitor.monitor.samples == 496
                      and len(out.stats) >= 5 and len(out.losses) == 1, 10.0)
    loss = out.losses[0]
    assert _ns(loss.start) == 200 * 10**6 and _ns(loss.end) == 230_500_000
    assert loss.duration_s == pytest.approx(0.0305) and loss.is_arc and loss.impacts == 1
    assert loss.max_gap_m == 1e-4 and loss.max_approach_velocity_mps == 0.05
    at_04 = next(s for s in out.stats if _ns(s.header.stamp) == 400 * 10**6)
    assert at_04.missing_samples == 5 and at_04.losses == 1 and at_04.arcs == 1
    assert at_04.loss_of_contact_percent == pytest.approx(100 * 0.0305 / 0.4)
    diag = next(d for d in out.diagnostics if _ns(d.header.stamp) == 400 * 10**6)
    assert diag.status[1].level == bytes([2]) and '5' in diag.status[1].message
    assert monitor.monitor.missing_samples == 5

"""``contact_monitor``: loss-of-contact events, contact statistics and /diagnostics.

Subscribes ``/panto/state`` and ``/panto/impact`` (reliable keep-all) and runs
:class:`panto_ros.monitor.ContactMonitor` on them, in simulation time taken from the
message stamps (deterministic, no use_sim_time needed). Publishes

* ``/panto/contact_loss`` (ContactLossEvent) for every loss of contact once it ended;
* ``/panto/contact_stats`` (ContactStatistics) over the last ``window_s`` every
  1 / ``stats_rate_hz`` of simulation time;
* ``/diagnostics`` (DiagnosticArray) with the statistics: a contact-quality status
  (OK/WARN/ERROR against the threshold parameters) and a state-stream status (ERROR while
  samples are missing from gaps in the sequence numbers).

A sequence number that goes back (simulator reset) restarts the monitor. All parameters
can be changed at runtime; thresholds apply at once, the others restart the statistics.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import InvalidHandle, ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from panto_msgs.msg import ContactLossEvent, ContactStatistics, ImpactEvent, PantographState
from panto_ros.monitor import ContactMonitor, Level, MonitorConfig, MonitorOutput, Thresholds
from panto_ros.monitor import assess as assess_quality
from panto_ros.ros import messages, qos
from panto_ros.ros.main import run_node
from panto_ros.ros.parameters import ParamSpec, check_all, declare, set_parameters_result

#: messages taken in one callback beyond the one the executor delivered: the executor hands
#: over one message per pass at a high fixed cost; taking what else is waiting keeps the
#: monitor up with a simulator that publishes several samples per turn
TAKE_BATCH_MAX = 1000

_DEFAULT = MonitorConfig()
_LIMITS = Thresholds()

SPECS: list[ParamSpec] = [
    ParamSpec(
        'window_s', _DEFAULT.window_s, 'sliding window of the statistics', 's', 1e-3, 3600.0
    ),
    ParamSpec(
        'stats_rate_hz',
        1.0 / _DEFAULT.stats_period_s,
        'statistics per second of simulation time',
        'Hz',
        1e-3,
        1000.0,
    ),
    ParamSpec(
        'min_loss_duration_s',
        _DEFAULT.min_loss_duration_s,
        'losses of contact shorter than this are ignored (0: report all)',
        's',
        0.0,
        1.0,
    ),
    ParamSpec(
        'arc_min_duration_s',
        _DEFAULT.arc_min_duration_s,
        'losses at least this long count as arcs (railway practice: 5 ms)',
        's',
        0.0,
        1.0,
    ),
    ParamSpec(
        'filter_cutoff_hz',
        _DEFAULT.filter_cutoff_hz,
        'low-pass cut-off of the filtered force figures (railway practice: 20 Hz)',
        'Hz',
        0.0,
        1.0e5,
    ),
    ParamSpec(
        'min_statistical_force_n',
        _LIMITS.min_statistical_force_n,
        'WARN unless the filtered Fm - 3 sigma exceeds this',
        'N',
        -1.0e6,
        1.0e6,
        runtime=True,
    ),
    ParamSpec(
        'max_std_ratio',
        _LIMITS.max_std_ratio,
        'WARN when the filtered sigma / Fm exceeds this',
        '1',
        0.0,
        100.0,
        runtime=True,
    ),
    ParamSpec(
        'max_arcing_percent',
        _LIMITS.max_arcing_percent,
        'ERROR when the arcing ratio NQ exceeds this',
        'percent',
        0.0,
        100.0,
        runtime=True,
    ),
    ParamSpec(
        'max_missing_samples',
        _LIMITS.max_missing_samples,
        'ERROR when more state samples than this are missing in the window',
        '1',
        0,
        10**9,
        runtime=True,
    ),
    ParamSpec(
        'frame_id', messages.DEFAULT_FRAME_ID, 'frame_id of the message headers', runtime=True
    ),
]
_SPEC_BY_NAME = {spec.name: spec for spec in SPECS}


def monitor_config(values: dict[str, Any]) -> MonitorConfig:
    """The MonitorConfig of a set of parameter values."""
    return MonitorConfig(
        window_s=float(values['window_s']),
        stats_period_s=1.0 / float(values['stats_rate_hz']),
        min_loss_duration_s=float(values['min_loss_duration_s']),
        arc_min_duration_s=float(values['arc_min_duration_s']),
        filter_cutoff_hz=float(values['filter_cutoff_hz']),
        thresholds=Thresholds(
            min_statistical_force_n=float(values['min_statistical_force_n']),
            max_std_ratio=float(values['max_std_ratio']),
            max_arcing_percent=float(values['max_arcing_percent']),
            max_missing_samples=int(values['max_missing_samples']),
        ),
    )


class ContactMonitorNode(Node):
    """The contact_monitor node (see the module docstring).

    Attributes:
        monitor: The pure-Python monitor fed by the subscriptions.
        losses_published: ContactLossEvent messages published so far.
        stats_published: ContactStatistics messages published so far.
    """

    def __init__(self, node_name: str = 'contact_monitor', **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._values = declare(self, SPECS)
        self.monitor = ContactMonitor(monitor_config(self._values))
        self.losses_published = 0
        self.stats_published = 0
        self._loss_pub = self.create_publisher(ContactLossEvent, '/panto/contact_loss', qos.EVENTS)
        self._stats_pub = self.create_publisher(
            ContactStatistics, '/panto/contact_stats', qos.REPORTS
        )
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', qos.REPORTS)
        self._state_sub = self.create_subscription(
            PantographState, '/panto/state', self._on_state, qos.STREAM
        )
        self._impact_sub = self.create_subscription(
            ImpactEvent, '/panto/impact', self._on_impact, qos.STREAM
        )
        self.add_post_set_parameters_callback(self._after_set_parameters)

    def output_subscriber_count(self) -> int:
        """The smallest number of matched subscriptions over the three outputs."""
        return min(pub.get_subscription_count()
                   for pub in (self._loss_pub, self._stats_pub, self._diag_pub))

    def _on_state(self, msg: PantographState) -> None:
        self._state(msg)
        for _ in range(TAKE_BATCH_MAX):
            taken = _take(self._state_sub)
            if taken is None:
                break
            self._state(taken)

    def _on_impact(self, msg: ImpactEvent) -> None:
        self._impact(msg)
        for _ in range(TAKE_BATCH_MAX):
            taken = _take(self._impact_sub)
            if taken is None:
                break
            self._impact(taken)

    def _state(self, msg: PantographState) -> None:
        out = self.monitor.add_state(messages.state_record(msg))
        if out.restarted:
            self.get_logger().info(
                f'state stream restarted at sequence {msg.sequence} (simulator reset); '
                'statistics restart'
            )
        if out.missing:
            self.get_logger().warning(
                f'{out.missing} state sample(s) missing before sequence {msg.sequence} '
                f'({self.monitor.missing_samples} in total)'
            )
        self._publish(out)

    def _impact(self, msg: ImpactEvent) -> None:
        self._publish(self.monitor.add_impact(messages.impact_record(msg)))

    def _publish(self, out: MonitorOutput) -> None:
        frame = str(self._values['frame_id'])
        for loss in out.losses:
            self._loss_pub.publish(messages.loss_message(loss, frame))
            self.losses_published += 1
        for stats in out.stats:
            self._stats_pub.publish(messages.statistics_message(stats, frame))
            self.stats_published += 1
            quality = assess_quality(stats, self.monitor.config.thresholds)
            self._diag_pub.publish(
                messages.diagnostics_message(
                    stats.t_end_s,
                    quality,
                    stats,
                    self._stream_status(stats.missing_samples),
                    self.get_name(),
                )
            )

    def _stream_status(self, missing_in_window: int) -> tuple[Level, str]:
        total = self.monitor.missing_samples
        if missing_in_window > self.monitor.config.thresholds.max_missing_samples:
            return Level.ERROR, (
                f'{missing_in_window} state samples missing in the window '
                f'({total} since the start)'
            )
        return Level.OK, f'no samples missing in the window ({total} since the start)'

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        reason = check_all(_SPEC_BY_NAME, params)
        return set_parameters_result(self, reason)

    def _after_set_parameters(self, params: list[Parameter]) -> None:
        changed = [p for p in params if p.name in _SPEC_BY_NAME]
        for param in changed:
            self._values[param.name] = param.value
        config = monitor_config(self._values)
        if all(_SPEC_BY_NAME[p.name].runtime for p in changed):
            self.monitor.config = dataclasses.replace(
                self.monitor.config, thresholds=config.thresholds
            )
        else:
            self.monitor = ContactMonitor(config)
            self.get_logger().info('monitor settings changed: statistics restart')


def _take(subscription: Any) -> Any:
    """The next waiting message of a subscription, or None (as the executor takes it)."""
    try:
        with subscription.handle:
            taken = subscription.handle.take_message(subscription.msg_type, False)
    except InvalidHandle:
        return None
    return None if taken is None else taken[0]


def main(args: list[str] | None = None) -> int:
    """Run the contact monitor until shut down."""
    return run_node('contact_monitor', ContactMonitorNode, args, errors=(ParameterException,))


if __name__ == '__main__':
    sys.exit(main())

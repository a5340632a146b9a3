"""``recorder``: writes topics to a rosbag2-layout MCAP bag, bytes as received.

Subscriptions are *raw* (``raw=True``): the CDR bytes the middleware delivers go to the
bag unchanged, with

- ``log_time`` = the rmw receive timestamp (``MessageInfo['received_timestamp']``, system
  time, ns) -- what rosbag2 stores;
- ``publish_time`` = the ``header.stamp`` (simulation time) for types whose first field
  is a ``std_msgs/Header``, read from the CDR bytes without deserialising; for other types
  the rmw source (send) timestamp, as rosbag2 does.

Topics (parameter ``topics``) are subscribed as they appear in the graph, with their
types; the default is every ``/panto/*`` topic, ``/clock`` and ``/diagnostics``. The QoS is
adapted to the publishers (reliable unless a publisher is best effort; transient local
when all publishers are, so the latched ``/panto/speed_cmd`` is received) with a deep
keep-last history so that nothing is dropped in as-fast-as-possible runs (see
:func:`panto_ros.bag.ros.adapted_subscription_qos` for why not keep-all).

SIGINT and SIGTERM stop ``main``'s spin loop; the messages the middleware received
before the signal are then taken (:meth:`Recorder.drain`), and the bag is finished (MCAP
summary, indexes, footer and the final metadata.yaml) in ``finally``, with both signals
blocked.
In a bringup, call :meth:`Recorder.close` (destroying the node closes it too).
"""

from __future__ import annotations

import datetime
import functools
import signal
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import rclpy
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidHandle, ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import MessageInfo, Subscription

from panto_ros.bag.definitions import full_definition, leading_stamp, stamp_ns, type_hash
from panto_ros.bag.errors import BagError, BagTypeError
from panto_ros.bag.metadata import QosProfile
from panto_ros.bag.ros import adapted_subscription_qos, message_class, qos_from_rclpy
from panto_ros.bag.writer import DEFAULT_CHUNK_SIZE, BagWriter, Compression, TopicHandle

__all__ = ['DEFAULT_TOPICS', 'Recorder', 'RecorderConfig', 'main', 'validate_config']

#: The default of ``topics``: entries ending with '/' are prefixes, others exact names.
DEFAULT_TOPICS = ('/panto/', '/clock', '/diagnostics')
#: How often the graph is polled for new topics [s].
DISCOVERY_PERIOD_S = 0.1
#: Longest wait of one spin of ``main`` (bounds the reaction time to a signal) [s].
SPIN_PERIOD_S = 0.05
#: At a stop, messages received before it are taken until a spin this long brings none [s]
DRAIN_IDLE_S = 0.05
#: ... or this much time has passed [s].
DRAIN_MAX_S = 5.0
#: Most messages taken in one callback beyond the one the executor delivered.
TAKE_BATCH_MAX = 1000


class RecorderConfig(NamedTuple):
    """The recorder's parameters, validated.

    Attributes:
        topics: Topic names to record; an entry ending in '/' is a prefix.
        output: Bag directory to create.
        compression: ``zstd``, ``lz4`` or ``none`` (MCAP chunk compression).
        max_bag_size_bytes: Split size [bytes]; 0 = no split.
        max_bag_duration_s: Split duration [s]; 0 = no split.
        chunk_size_bytes: Uncompressed MCAP chunk size [bytes].
    """

    topics: tuple[str, ...]
    output: str
    compression: str
    max_bag_size_bytes: int
    max_bag_duration_s: float
    chunk_size_bytes: int = DEFAULT_CHUNK_SIZE


def default_output(now: datetime.datetime | None = None) -> str:
    """A timestamped bag name like rosbag2's: ``panto_YYYY_MM_DD-HH_MM_SS``."""
    now = now or datetime.datetime.now()
    return now.strftime('panto_%Y_%m_%d-%H_%M_%S')


def validate_config(config: RecorderConfig) -> str | None:
    """Check the recorder's parameters.

    Returns:
        The reason the configuration is refused, or ``None`` when it is valid.
    """
    if not config.topics:
        return 'topics: empty list (nothing to record)'
    for name in config.topics:
        if not name.startswith('/') or any(c.isspace() for c in name) or '//' in name:
            return f'topics: {name!r} is not an absolute topic name or /prefix/'
    choices = [c.value for c in Compression]
    if config.compression not in choices:
        return f'compression: {config.compression!r} is not one of {", ".join(choices)}'
    if config.max_bag_size_bytes < 0:
        return f'max_bag_size_bytes: {config.max_bag_size_bytes} is negative (0 = no split)'
    if not config.max_bag_duration_s >= 0:
        return f'max_bag_duration_s: {config.max_bag_duration_s} is negative (0 = no split)'
    if config.chunk_size_bytes < 1024:
        return f'chunk_size_bytes: {config.chunk_size_bytes} is below 1024'
    if not config.output.strip():
        return 'output: empty bag directory name'
    return None


def _matches(name: str, patterns: Sequence[str]) -> bool:
    return any(name.startswith(p) if p.endswith('/') else name == p for p in patterns)


class _Recorded(NamedTuple):
    handle: TopicHandle
    header: bool


class Recorder(Node):
    """The recorder node. Construct, spin, then :meth:`close` (or destroy the node).

    Args:
        node_name: The node name.
        **kwargs: Passed to :class:`rclpy.node.Node` (``context``,
            ``parameter_overrides``, ...).

    Raises:
        ValueError: A parameter is invalid (the message gives the reason).
        BagError: The bag cannot be created.
    """

    def __init__(self, node_name: str = 'recorder', **kwargs: Any) -> None:
        # Set first: if construction fails, rclpy still destroys the node (close() runs).
        self._lock = threading.Lock()
        self._closed = True
        super().__init__(node_name, **kwargs)
        self.declare_parameter(
            'topics',
            list(DEFAULT_TOPICS),
            ParameterDescriptor(
                type=ParameterType.PARAMETER_STRING_ARRAY,
                description='Topics to record: absolute names, an entry ending in "/" is a '
                'prefix (default: every /panto/* topic, /clock and /diagnostics). Topics are '
                'subscribed as they appear in the graph, with their types.',
                read_only=True,
            ),
        )
        self.declare_parameter(
            'output',
            '',
            ParameterDescriptor(
                type=ParameterType.PARAMETER_STRING,
                description='Bag directory to create (must not exist). Empty: '
                'panto_YYYY_MM_DD-HH_MM_SS in the working directory.',
                read_only=True,
            ),
        )
        self.declare_parameter(
            'compression',
            Compression.ZSTD.value,
            ParameterDescriptor(
                type=ParameterType.PARAMETER_STRING,
                description='MCAP chunk compression: zstd (default), lz4 or none.',
                read_only=True,
            ),
        )
        self.declare_parameter(
            'max_bag_size_bytes',
            0,
            ParameterDescriptor(
                type=ParameterType.PARAMETER_INTEGER,
                description='Start a new .mcap file when the current one reaches this size '
                '[bytes]; 0 = never.',
                integer_range=[IntegerRange(from_value=0, to_value=2**62, step=0)],
                read_only=True,
            ),
        )
        self.declare_parameter(
            'max_bag_duration_s',
            0.0,
            ParameterDescriptor(
                type=ParameterType.PARAMETER_DOUBLE,
                description='Start a new .mcap file when the current one spans this much '
                'receive time [s]; 0 = never.',
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1e9, step=0.0)],
                read_only=True,
            ),
        )
        self.declare_parameter(
            'chunk_size_bytes',
            DEFAULT_CHUNK_SIZE,
            ParameterDescriptor(
                type=ParameterType.PARAMETER_INTEGER,
                description='Uncompressed MCAP chunk size [bytes] (rosbag2: 786432). A '
                'recorder killed with SIGKILL loses at most the chunk being filled.',
                integer_range=[IntegerRange(from_value=1024, to_value=2**31, step=0)],
                read_only=True,
            ),
        )
        self.add_on_set_parameters_callback(self._on_set_parameters)
        topics = tuple(self.get_parameter('topics').value or ())
        config = RecorderConfig(
            topics=topics,
            output=self.get_parameter('output').value or default_output(),
            compression=str(self.get_parameter('compression').value).lower(),
            max_bag_size_bytes=int(self.get_parameter('max_bag_size_bytes').value),
            max_bag_duration_s=float(self.get_parameter('max_bag_duration_s').value),
            chunk_size_bytes=int(self.get_parameter('chunk_size_bytes').value),
        )
        reason = validate_config(config)
        if reason is not None:
            raise ValueError(f'recorder: invalid parameter: {reason}')
        self.config = config
        self._patterns = config.topics
        self._recorded: dict[str, _Recorded] = {}
        self._received: dict[str, int] = {}
        self._skipped: set[str] = set()
        self._topic_subscriptions: dict[str, Subscription] = {}
        self._cutoff_ns = 2**63  # receive times after this are not recorded (see drain)
        self._first_write_ns = self._last_write_ns = 0  # monotonic, for the closing log
        self._writer = BagWriter(
            config.output,
            compression=config.compression,
            max_bag_size_bytes=config.max_bag_size_bytes,
            max_bag_duration_ns=round(config.max_bag_duration_s * 1e9),
            chunk_size=config.chunk_size_bytes,
        )
        self._writer.open()
        self._closed = False
        # One mutually exclusive group: the writer sees one callback at a time even under
        # a MultiThreadedExecutor (the lock also guards close() from another thread).
        self._group = MutuallyExclusiveCallbackGroup()
        self._discovery = self.create_timer(
            DISCOVERY_PERIOD_S,
            self._discover,
            callback_group=self._group,
            clock=Clock(clock_type=ClockType.STEADY_TIME),
        )
        self.get_logger().info(
            f'recording to {self._writer.path} ({config.compression}); topics: '
            f'{", ".join(self._patterns)}'
        )
        self._discover()

    # -- public ------------------------------------------------------------------------

    @property
    def bag_path(self) -> Path:
        """The bag directory being written."""
        return self._writer.path

    def drain(
        self, executor: Any, *, until_ns: int | None = None, max_s: float = DRAIN_MAX_S
    ) -> int:
        """Take what the middleware received before ``until_ns``; call before :meth:`close`.

        From now on, messages received (rmw receive time) after ``until_ns`` are not
        recorded. ``executor`` is spun until a round brings no message received before
        it, or ``max_s`` [s] of wall time pass. So a stop keeps every message that had
        reached the recorder's process, and nothing after.

        Args:
            executor: The executor the recorder is in.
            until_ns: Cut-off [ns since the epoch]; default now.
            max_s: Longest drain [s].

        Returns:
            The number of messages taken.
        """
        with self._lock:
            self._cutoff_ns = time.time_ns() if until_ns is None else until_ns
        start = before = sum(self.received.values())
        deadline = time.monotonic() + max_s
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=DRAIN_IDLE_S)
            now = sum(self.received.values())
            if now == before:
                break
            before = now
        return before - start

    @property
    def received(self) -> dict[str, int]:
        """Messages received (and written) so far, per topic."""
        with self._lock:
            return dict(self._received)

    def close(self) -> None:
        """Stop recording and finish the bag (summary, indexes, metadata.yaml). Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._writer.close()
            finally:
                counts = self._writer.counts
                total = sum(counts.values())
                detail = ', '.join(f'{k}: {v}' for k, v in counts.items()) or 'no topic'
                # After a shutdown the node's logger can no longer reach /rosout.
                logger = self.get_logger() if self.context.ok() else get_logger('recorder')
                span = (self._last_write_ns - self._first_write_ns) / 1e9
                logger.info(
                    f'closed bag {self._writer.path}: {total} messages ({detail}); '
                    f'written over {span:.3f} s'
                )

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close()
        super().destroy_node()

    # -- callbacks ---------------------------------------------------------------------

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        names = ', '.join(p.name for p in params)
        return SetParametersResult(
            successful=False, reason=f'{names}: fixed while recording (restart the recorder)'
        )

    def _discover(self) -> None:
        if self._closed:
            return
        for name, types in self.get_topic_names_and_types():
            if name in self._recorded or name in self._skipped:
                continue
            if not _matches(name, self._patterns):
                continue
            if len(types) != 1:
                self._skip(name, f'it has {len(types)} types ({", ".join(types)})')
                continue
            try:
                self._subscribe(name, types[0])
            except (BagTypeError, BagError) as exc:
                self._skip(name, str(exc))

    def _skip(self, name: str, why: str) -> None:
        self._skipped.add(name)
        self.get_logger().error(f'not recording {name}: {why}')

    def _subscribe(self, name: str, type_name: str) -> None:
        msg_type = message_class(type_name)
        publishers = self.get_publishers_info_by_topic(name)
        offered: list[QosProfile] = [qos_from_rclpy(p.qos_profile) for p in publishers]
        digest = next(
            (str(p.topic_type_hash) for p in publishers if str(p.topic_type_hash) != 'INVALID'),
            '',
        ) or type_hash(type_name)
        definition = full_definition(type_name)
        if definition.encoding != 'ros2msg':
            self.get_logger().warning(
                f'{name}: no .msg definition of {type_name} found (schema encoding '
                f'{definition.encoding!r})'
            )
        with self._lock:
            if self._closed:
                return
            handle = self._writer.add_topic(
                name,
                type_name,
                offered_qos_profiles=offered,
                type_description_hash=digest,
                definition=definition,
            )
            self._recorded[name] = _Recorded(handle, leading_stamp(definition).header)
            self._received[name] = 0
        qos = adapted_subscription_qos(offered)
        self._topic_subscriptions[name] = self.create_subscription(
            msg_type,
            name,
            functools.partial(self._on_message, name),
            qos,
            callback_group=self._group,
            raw=True,
        )
        self.get_logger().info(
            f'recording {name} [{type_name}] ({qos.reliability.name.lower()}, '
            f'{qos.durability.name.lower()}, {len(publishers)} publisher(s))'
        )

    def _on_message(self, name: str, data: bytes, info: MessageInfo) -> None:
        # The executor hands over one message per callback at a high fixed cost (~0.3 ms
        # in rclpy's Python executors); take whatever else is already waiting on this
        # subscription right here, the same way the executor does, up to a bound that
        # keeps the other callbacks (discovery, other topics) served.
        subscription = self._topic_subscriptions.get(name)
        with self._lock:
            if not self._record(name, data, info) or subscription is None:
                return
            for _ in range(TAKE_BATCH_MAX):
                try:
                    with subscription.handle:
                        taken = subscription.handle.take_message(subscription.msg_type, True)
                except InvalidHandle:
                    return
                if taken is None or not self._record(name, taken[0], taken[1]):
                    return

    def _record(self, name: str, data: bytes, info: MessageInfo) -> bool:
        """Write one message (lock held); False once recording has stopped."""
        received = int(info.get('received_timestamp') or 0) or time.time_ns()
        if self._closed or received > self._cutoff_ns:
            return False
        sent = int(info.get('source_timestamp') or 0) or received
        recorded = self._recorded[name]
        now = time.monotonic_ns()
        if not self._first_write_ns:
            self._first_write_ns = now
        self._last_write_ns = now
        publish = stamp_ns(data) if recorded.header else None
        self._writer.write(
            recorded.handle,
            data,
            log_ns=received,
            publish_ns=sent if publish is None else publish,
        )
        self._received[name] += 1
        return True


class _StopOnSignal:
    """SIGINT/SIGTERM set a flag instead of raising at an arbitrary point.

    rclpy's own handler shuts the context down and re-raises ``KeyboardInterrupt``
    wherever the main thread happens to be (even inside rclpy's ``Task.__init__``, which
    then prints an ignored exception at exit); the recorder instead stops its spin loop
    within one spin period and finishes the bag in order.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.time_ns = 0
        self._previous = {
            sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)
        }

    def _handle(self, signum: int, frame: object) -> None:
        del frame
        if self.signum is None:
            self.signum, self.time_ns = signum, time.time_ns()

    def restore(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT/SIGTERM; the bag is finished in ``finally``.

    Returns:
        0 on a normal stop, 2 when a parameter is refused, 1 when the bag cannot be written.
    """
    with rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO):
        stop = _StopOnSignal()
        try:
            recorder = Recorder()
        except (ValueError, ParameterException) as exc:
            get_logger('recorder').error(str(exc))
            return 2
        except BagError as exc:
            get_logger('recorder').error(f'recorder: {exc}')
            return 1
        executor = SingleThreadedExecutor()
        executor.add_node(recorder)
        try:
            while stop.signum is None:
                executor.spin_once(timeout_sec=SPIN_PERIOD_S)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            # A second signal must not tear the file being finished.
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
            stop.restore()
            try:
                if rclpy.ok():
                    recorder.drain(executor, until_ns=stop.time_ns or None)
                recorder.close()
            except BagError as exc:
                get_logger('recorder').error(str(exc))
                return 1
            finally:
                executor.shutdown(timeout_sec=1.0)
                recorder.destroy_node()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

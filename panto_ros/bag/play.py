"""Republishing a bag with its original simulation-time spacing (``panto bag play``).

Timeline. The recorder stores receive times (wall clock) as ``log_time``; in an
as-fast-as-possible run those say nothing about simulation time. The player therefore
schedules on *simulation* time: messages are taken in receive order, and each one's
playback time is the largest simulation stamp seen so far, counting its own stamp if its
type starts with a ``std_msgs/Header`` (e.g. ``/panto/state``) or a
``builtin_interfaces/Time`` (``/clock``). Messages without a stamp go out right after
the stamped message that preceded them. A bag without any stamp falls back to the
receive-time spacing. The wall delay between two messages is their playback-time
difference divided by ``rate``.

With ``clock=True`` the player publishes ``/clock`` (``rosgraph_msgs/Clock``) before each
message whose playback time advanced, and the recorded ``/clock`` is not replayed (one
clock source only).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, NamedTuple

from panto_ros.bag.definitions import leading_stamp, stamp_ns
from panto_ros.bag.errors import BagTopicError
from panto_ros.bag.reader import BagReader, RawMessage

__all__ = ['PlayItem', 'PlayStats', 'Player', 'schedule']

CLOCK_TOPIC = '/clock'


class PlayItem(NamedTuple):
    """One message to publish and when, on the playback timeline [ns]."""

    play_ns: int
    message: RawMessage


class PlayStats(NamedTuple):
    """What a playback did: messages per topic, /clock messages, timeline span [ns]."""

    counts: dict[str, int]
    clock_messages: int
    span_ns: int


def schedule(reader: BagReader, topics: Iterable[str] | None = None) -> Iterator[PlayItem]:
    """The playback timeline of a bag (see the module docstring).

    Args:
        reader: An open reader.
        topics: Only these topics; ``None`` = all.

    Yields:
        Messages in receive order with non-decreasing playback times [ns].
    """
    infos = reader.topics
    stamped = {
        name: (kind.header or kind.time)
        for name, info in infos.items()
        for kind in (leading_stamp(info.definition),)
    }
    any_stamp = any(stamped.values())
    current: int | None = None
    for message in reader.messages(topics):
        if not any_stamp:
            yield PlayItem(message.log_ns, message)
            continue
        stamp = stamp_ns(message.data) if stamped.get(message.topic) else None
        if stamp is not None:
            current = stamp if current is None else max(current, stamp)
        yield PlayItem(0 if current is None else current, message)


class Player:
    """Publishes a bag through an rclpy node.

    Args:
        node: The node to publish from.
        reader: An open reader.
        rate: Playback speed factor (2 = twice as fast); must be > 0.
        topics: Only these topics; ``None`` = all.
        clock: Publish ``/clock`` from the playback timeline (and skip the recorded one).
        sleep: Sleep function [s] (for tests).

    Raises:
        ValueError: ``rate`` is not > 0.
        BagTopicError: A topic asked for is not in the bag.
        BagTypeError: A topic's type is not installed (its publisher cannot be made).
    """

    def __init__(
        self,
        node: Any,
        reader: BagReader,
        *,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        clock: bool = False,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        from panto_ros.bag.ros import message_class, playback_qos

        if not rate > 0:
            raise ValueError(f'rate must be > 0, got {rate}')
        self._node = node
        self._reader = reader
        self._rate = rate
        self._sleep = sleep
        names = list(reader.topics) if topics is None else list(topics)
        for name in names:
            reader.topic(name)
        if clock:
            names = [n for n in names if n != CLOCK_TOPIC]
        names = [n for n in names if reader.topic(n).message_count]  # nothing to play else
        if not names:
            raise BagTopicError(f'{reader.path}: no topic to play')
        self._topics = names
        self._publishers: dict[str, Any] = {}
        for name in names:
            info = reader.topic(name)
            self._publishers[name] = node.create_publisher(
                message_class(info.type), name, playback_qos(info.offered_qos_profiles)
            )
        self._clock_publisher = None
        if clock:
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from rosgraph_msgs.msg import Clock

            self._clock_type = Clock
            self._clock_publisher = node.create_publisher(
                Clock, CLOCK_TOPIC, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
            )

    @property
    def publishers(self) -> dict[str, Any]:
        """The publishers by topic, ``/clock`` included (to wait for subscribers first)."""
        out = dict(self._publishers)
        if self._clock_publisher is not None:
            out[CLOCK_TOPIC] = self._clock_publisher
        return out

    def wait_for_delivery(self, timeout_s: float) -> bool:
        """Block until every reliable subscriber acknowledged what was published.

        Call before destroying the node, or the last messages may never leave it.

        Args:
            timeout_s: Longest wait per publisher [s].

        Returns:
            Whether everything was acknowledged in time.
        """
        from rclpy.duration import Duration

        publishers = [*self._publishers.values()]
        if self._clock_publisher is not None:
            publishers.append(self._clock_publisher)
        return all(p.wait_for_all_acked(Duration(seconds=timeout_s)) for p in publishers)

    def play(self, *, should_stop: Callable[[], bool] = lambda: False) -> PlayStats:
        """Publish every message at its time; return what was published.

        Args:
            should_stop: Polled between messages; ``True`` ends the playback early.
        """
        counts = dict.fromkeys(self._topics, 0)
        clock_messages = 0
        first: int | None = None
        last = 0
        start_wall = time.monotonic_ns()
        last_clock: int | None = None
        for play_ns, message in schedule(self._reader, self._topics):
            if should_stop():
                break
            if first is None:
                first = play_ns
            last = play_ns
            due = start_wall + round((play_ns - first) / self._rate)
            delay = due - time.monotonic_ns()
            if delay > 0:
                self._sleep(delay / 1e9)
            if self._clock_publisher is not None and play_ns != last_clock:
                sec, nsec = divmod(play_ns, 1_000_000_000)
                clock = self._clock_type()
                clock.clock.sec = sec
                clock.clock.nanosec = nsec
                self._clock_publisher.publish(clock)
                clock_messages += 1
                last_clock = play_ns
            self._publishers[message.topic].publish(message.data)
            counts[message.topic] += 1
        return PlayStats(counts, clock_messages, 0 if first is None else last - first)

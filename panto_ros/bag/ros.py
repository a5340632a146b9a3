"""What the bag layer needs from rclpy: QoS conversions and message classes.

Imported by the recorder node and the player only (the rest of :mod:`panto_ros.bag`
works without rclpy).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from panto_ros.bag.definitions import split_type
from panto_ros.bag.errors import BagTypeError
from panto_ros.bag.metadata import INFINITE_DURATION, QosProfile

__all__ = [
    'RECORDER_DEPTH',
    'adapted_subscription_qos',
    'message_class',
    'playback_qos',
    'qos_from_rclpy',
]

#: History depth of the recorder's subscriptions [messages] (about 2 s of backlog at the
#: recorder's measured intake; memory is only taken by a backlog, not reserved).
RECORDER_DEPTH = 100_000
# Durations at or beyond this many seconds are "infinite" whatever the rmw reports
# (Fast DDS: 0x7fffffff s; rmw: RMW_DURATION_INFINITE = 9223372036.854775807 s).
_INFINITE_S = 0x7FFFFFFF


def _duration(value: Duration) -> tuple[int, int]:
    ns = value.nanoseconds
    if ns >= _INFINITE_S * 10**9:
        return INFINITE_DURATION
    return ns // 10**9, ns % 10**9


def _policy_name(value: Any) -> str:
    return str(getattr(value, 'name', value)).lower()


def qos_from_rclpy(profile: QoSProfile) -> QosProfile:
    """An rclpy profile (e.g. a publisher's, from the graph) as a bag QoS record."""
    return QosProfile(
        history=_policy_name(profile.history),
        depth=int(profile.depth),
        reliability=_policy_name(profile.reliability),
        durability=_policy_name(profile.durability),
        deadline=_duration(profile.deadline),
        lifespan=_duration(profile.lifespan),
        liveliness=_policy_name(profile.liveliness),
        liveliness_lease_duration=_duration(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def adapted_subscription_qos(offered: Sequence[QosProfile]) -> QoSProfile:
    """The recorder's subscription QoS for a topic, adapted to its publishers (as rosbag2).

    Reliable unless a publisher is best effort (a reliable reader would not match it);
    transient local when every publisher is (so the latched command is received); and a
    *deep keep-last* history (:data:`RECORDER_DEPTH`), measured better than keep-all for
    "nothing dropped" (``bench/bench_recorder.py``): Fast DDS caps a keep-all reader at
    5000 unread samples and then rejects samples, which are only repaired after the next
    heartbeat (~3 s stalls); during such a stall a keep-last *publisher* overwrites what
    was not acknowledged yet, i.e. loses it. A deep reader history acknowledges at once, so
    the publisher's history never holds much; only a recorder more than RECORDER_DEPTH
    messages behind would lose the oldest, which the sequence numbers would show.

    Args:
        offered: The publishers' profiles (may be empty).

    Returns:
        The profile to subscribe with.
    """
    best_effort = any(p.reliability == 'best_effort' for p in offered)
    latched = bool(offered) and all(p.durability == 'transient_local' for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=RECORDER_DEPTH,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


#: smallest history depth of the player's writers [messages]
PLAYBACK_DEPTH = 100_000


def playback_qos(offered: Sequence[QosProfile]) -> QoSProfile:
    """The player's publisher QoS: the recorded publisher's, or rosbag2's fallback.

    rosbag2 plays a topic recorded without QoS with depth 10, reliable, volatile. Here the
    history is always keep-last with a depth of at least ``PLAYBACK_DEPTH``: a short
    history would overwrite samples a slow reader has not taken yet (seen: a replay into
    the monitor lost 17 samples under load with depth 10), and keep-all would make
    ``publish`` fail once Fast DDS's writer resource limit is reached.
    """
    if not offered:
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=PLAYBACK_DEPTH,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.VOLATILE,
        )
    first = offered[0]
    reliability = (
        ReliabilityPolicy.BEST_EFFORT
        if first.reliability == 'best_effort'
        else ReliabilityPolicy.RELIABLE
    )
    durability = (
        DurabilityPolicy.TRANSIENT_LOCAL
        if first.durability == 'transient_local'
        else DurabilityPolicy.VOLATILE
    )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(int(first.depth), PLAYBACK_DEPTH),
        reliability=reliability,
        durability=durability,
        liveliness=LivelinessPolicy.AUTOMATIC,
    )


def message_class(type_name: str) -> type:
    """The Python class of a message type, e.g. ``panto_msgs/msg/PantographState``.

    Raises:
        BagTypeError: The name is invalid or the interface package is not installed.
    """
    try:
        package, namespace, name = split_type(type_name)
        module = importlib.import_module(f'{package}.{namespace}')
        return getattr(module, name)  # type: ignore[no-any-return]
    except (ValueError, ImportError, AttributeError) as exc:
        raise BagTypeError(
            f'message type {type_name!r} is not installed in this environment ({exc})'
        ) from exc

"""Helpers of the node tests."""

from __future__ import annotations

from typing import Any


class Listener:
    """Collects /panto/state, /panto/impact and /clock (reliable keep-all)."""

    def __init__(self, node: Any) -> None:
        from rosgraph_msgs.msg import Clock

        from panto_msgs.msg import ImpactEvent, PantographState
        from panto_ros.ros import qos

        self.states: list[Any] = []
        self.impacts: list[Any] = []
        self.clock: list[int] = []
        node.create_subscription(PantographState, '/panto/state', self.states.append,
                                 qos.STREAM)
        node.create_subscription(ImpactEvent, '/panto/impact', self.impacts.append, qos.STREAM)
        node.create_subscription(
            Clock, '/clock', lambda m: self.clock.append(m.clock.sec * 10**9 + m.clock.nanosec),
            qos.CLOCK)

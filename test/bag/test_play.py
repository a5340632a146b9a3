"""Playback: the simulation-time timeline, and republishing over the middleware."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from panto_ros.bag import open_bag
from panto_ros.bag.play import Player, schedule

from .helpers import ROOT, write_sample_bag


def test_timeline_follows_simulation_stamps(tmp_path: Path) -> None:
    bag = write_sample_bag(tmp_path / 'b', states=200, impacts=5, strings=10)
    with open_bag(bag.path) as reader:
        items = list(schedule(reader))
    assert len(items) == sum(bag.counts.values())
    times = [i.play_ns for i in items]
    assert times == sorted(times)
    states = [i.play_ns for i in items if i.message.topic == '/panto/state']
    assert states == bag.state_stamps_ns  # 1 ms apart in sim time, 20 us in receive time
    # a message without a stamp goes out with the stamped one before it
    chatter = [i for i in items if i.message.topic == '/chatter']
    assert [c.play_ns for c in chatter] == bag.state_stamps_ns[:10]


def test_player_paces_by_rate(tmp_path: Path) -> None:
    bag = write_sample_bag(tmp_path / 'b', states=101, impacts=0, strings=0)

    class FakeNode:
        def create_publisher(self, msg_type: Any, topic: str, qos: Any) -> Any:
            del msg_type, qos
            sent = published.setdefault(topic, [])

            class Pub:
                def publish(self, data: bytes) -> None:
                    sent.append(data)

            return Pub()

    published: dict[str, list[bytes]] = {}
    with open_bag(bag.path) as reader:
        player = Player(FakeNode(), reader, rate=4.0, topics=['/panto/state'])
        start = time.monotonic()
        stats = player.play()
        elapsed = time.monotonic() - start
    assert stats.counts == {'/panto/state': 101}
    assert stats.span_ns == 100_000_000  # 0.1 s of simulation time
    assert 0.02 <= elapsed < 0.5  # 0.1 s / rate 4 = 25 ms
    assert published['/panto/state'] == bag.state_data
    with pytest.raises(ValueError, match='rate must be > 0'):
        Player(FakeNode(), open_bag(bag.path), rate=0)


@pytest.mark.ros
@pytest.mark.slow
def test_cli_play_republishes_with_clock(make_node: Any, unique_name: str, tmp_path: Path) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from panto_msgs.msg import PantographState

    prefix = f'/{unique_name}'
    bag = write_sample_bag(tmp_path / 'b', states=300, impacts=0, strings=0, prefix=prefix)
    node = make_node(f'{unique_name}_sub')
    states: list[Any] = []
    clocks: list[Any] = []
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(PantographState, f'{prefix}/panto/state', states.append, qos)
    node.create_subscription(Clock, '/clock', clocks.append, qos)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'panto_ros.cli', 'bag', 'play', str(bag.path), '--rate', '3']
        + ['--clock', '--wait-for-subscribers', '30'],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    executor = node.executor
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
    stdout, stderr = proc.communicate(timeout=30)
    end = time.monotonic() + 5
    while len(states) < 300 and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)
    assert proc.returncode == 0, stderr
    assert 'played 300 messages over 0.299 s of bag time (rate 3)' in stdout
    assert [m.sequence for m in states] == list(range(300))
    assert len(clocks) == 300  # one per new stamp
    stamps = [c.clock.sec * 10**9 + c.clock.nanosec for c in clocks]
    assert stamps == sorted(stamps) and stamps[-1] == bag.state_stamps_ns[-1]

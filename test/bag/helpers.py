"""Helpers of the bag tests: CDR samples made by rclpy's serializer, small bags, CLI runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any, NamedTuple

ROOT = Path(__file__).resolve().parents[2]


def serialize(msg: Any) -> bytes:
    """CDR bytes of a message, as the middleware would send them (rclpy's serializer)."""
    from rclpy.serialization import serialize_message

    return bytes(serialize_message(msg))


def state_msg(i: int, t_ns: int) -> Any:
    """A PantographState with sequence ``i`` stamped at ``t_ns`` [ns] (simulation time)."""
    from panto_msgs.msg import PantographState

    msg = PantographState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    msg.header.frame_id = 'panto'
    msg.sequence = i
    msg.speed_mps = 40 / 3.6
    msg.strip_displacement_m = 0.012 + 1e-6 * i
    msg.gap_m = 1e-7 * (i % 7)
    msg.contact_force_n = 120.0 - i * 0.01
    msg.in_contact = i % 7 == 0
    msg.impact_count = i // 10
    return msg


def impact_msg(i: int, t_ns: int) -> Any:
    """An ImpactEvent number ``i`` at ``t_ns`` [ns]."""
    from panto_msgs.msg import ImpactEvent

    msg = ImpactEvent()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    msg.header.frame_id = 'panto'
    msg.impact_index = i
    msg.approach_velocity_mps = 0.01 * (i + 1)
    msg.cause = ImpactEvent.CAUSE_GAP_CLOSURE
    return msg


class SampleBag(NamedTuple):
    """A bag written by :func:`write_sample_bag` and what went into it."""

    path: Path
    counts: dict[str, int]
    state_stamps_ns: list[int]
    log_ns: list[int]
    #: The CDR bytes written for each state (rclpy leaves CDR padding bytes unset, so
    #: serializing the same message twice need not give the same bytes).
    state_data: list[bytes]


#: Receive-time origin of the sample bags [ns since the epoch].
T0_NS = 1_765_000_000_000_000_000


def write_sample_bag(
    path: Path,
    *,
    states: int = 500,
    impacts: int = 20,
    strings: int = 30,
    prefix: str = '',
    **options: Any,
) -> SampleBag:
    """A bag with /panto/state (1 kHz sim time), /panto/impact and /chatter (std_msgs).

    ``prefix`` is put before every topic name (e.g. a unique one for playback tests).
    """
    from std_msgs.msg import String

    from panto_ros.bag import BagWriter, QosProfile

    reliable = QosProfile(history='keep_last', depth=1000)
    stamps: list[int] = []
    logs: list[int] = []
    datas: list[bytes] = []
    with BagWriter(path, **options) as writer:
        state = writer.add_topic(
            f'{prefix}/panto/state',
            'panto_msgs/msg/PantographState',
            offered_qos_profiles=[reliable],
        )
        impact = writer.add_topic(
            f'{prefix}/panto/impact',
            'panto_msgs/msg/ImpactEvent',
            offered_qos_profiles=[reliable],
        )
        chatter = writer.add_topic(f'{prefix}/chatter', 'std_msgs/msg/String')
        every = max(1, states // max(1, impacts))
        impact_at = set(list(range(0, states, every))[:impacts])
        for i in range(states):
            stamp = i * 1_000_000
            log = T0_NS + i * 20_000
            stamps.append(stamp)
            logs.append(log)
            datas.append(serialize(state_msg(i, stamp)))
            writer.write(state, datas[-1], log_ns=log, publish_ns=stamp)
            if i in impact_at:
                data = serialize(impact_msg(i, stamp))
                writer.write(impact, data, log_ns=log + 1, publish_ns=stamp)
            if i < strings:
                writer.write(chatter, serialize(String(data=f'hello {i}')), log_ns=log + 2)
    counts = dict(writer.counts)
    return SampleBag(path, counts, stamps, logs, datas)


class CliResult(NamedTuple):
    """Exit code and output of a ``panto`` run."""

    returncode: int
    stdout: str
    stderr: str


def run_panto(*args: str, timeout: float = 60.0) -> CliResult:
    """Run ``panto ARGS`` in a subprocess (same interpreter and environment)."""
    proc = subprocess.run(
        [sys.executable, '-m', 'panto_ros.cli', *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=dict(os.environ),
        cwd=ROOT,
        check=False,
    )
    return CliResult(proc.returncode, proc.stdout, proc.stderr)

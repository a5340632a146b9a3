"""Recording throughput of the recorder node, with zero loss (a benchmark, not a test).

A publisher node in this process blasts ``--states`` PantographState messages stamped at
1 kHz simulation time, plus one ImpactEvent every ``--impact-every`` states (about the
impact rate at 40 km/h: one per corrugation period, 11.1 m/s / 0.2 m = 56 Hz), as fast as
rclpy publishes them, reliable keep-all. The recorder runs as its own process
(``python -m panto_ros.nodes.recorder``), as it would under ``ros2 run``. Once every
message is acknowledged the recorder is stopped with SIGINT and the bag is read back.

Reported per chunk compression: messages/s and MB/s of CDR payload written by the
recorder (first to last write, from its closing log line), the arrival rate at its DDS
reader (receive times in the bag), the publisher's own rate, the bag size, and the loss:
counts in the bag against counts sent, and gaps in the sequence numbers.

Run: ``tools/run.sh python bench/bench_recorder.py [--states N]``; the output recorded in
the repository is ``docs/bench_recorder.txt``.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Any, NamedTuple

ROOT = Path(__file__).resolve().parents[1]


class Result(NamedTuple):
    compression: str
    sent: dict[str, int]
    in_bag: dict[str, int]
    gaps: int
    payload_bytes: int
    bag_bytes: int
    publish_s: float
    arrival_s: float
    written_s: float
    stalls: int


def _state(msg_type: Any, i: int) -> Any:
    msg = msg_type()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(i * 1_000_000, 1_000_000_000)
    msg.header.frame_id = 'panto'
    msg.sequence = i
    msg.speed_mps = 40 / 3.6
    msg.strip_displacement_m = 0.012
    msg.contact_force_n = 120.0
    msg.in_contact = True
    return msg


def _publish(publisher: Any, msg: Any) -> int:
    """Publish, waiting while the keep-all history is full; return the number of stalls.

    A reliable keep-all writer whose reader lags raises ``RCLError`` ("cannot publish
    data") once its history is full for longer than its blocking time: the message was
    not sent, so it is sent again after a short pause (back-pressure, not loss).
    """
    from rclpy.impl.implementation_singleton import rclpy_implementation

    rcl_error = rclpy_implementation.RCLError

    stalls = 0
    while True:
        try:
            publisher.publish(msg)
            return stalls
        except rcl_error:
            stalls += 1
            time.sleep(0.001)


def run_once(compression: str, states: int, impact_every: int, workdir: Path) -> Result:
    """Record one blast and read it back."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from panto_msgs.msg import ImpactEvent, PantographState
    from panto_ros.bag import open_bag, read_arrays

    tag = uuid.uuid4().hex[:8]
    state_topic, impact_topic = f'/bench_{tag}/panto/state', f'/bench_{tag}/panto/impact'
    out = workdir / f'bench_{compression}'
    recorder = subprocess.Popen(
        [sys.executable, '-m', 'panto_ros.nodes.recorder', '--ros-args']
        + ['-p', f'output:={out}', '-p', f"topics:=['{state_topic}', '{impact_topic}']"]
        + ['-p', f'compression:={compression}'],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )
    context = rclpy.Context()
    rclpy.init(context=context)
    stalls = 0
    try:
        node = rclpy.create_node(f'bench_pub_{tag}', context=context)
        pub_state = node.create_publisher(PantographState, state_topic, qos)
        pub_impact = node.create_publisher(ImpactEvent, impact_topic, qos)
        deadline = time.monotonic() + 60
        while not (pub_state.get_subscription_count() and pub_impact.get_subscription_count()):
            if time.monotonic() > deadline or recorder.poll() is not None:
                recorder.kill()
                _, log = recorder.communicate()
                raise RuntimeError(f'recorder did not subscribe within 60 s:\n{log}')
            time.sleep(0.02)
        messages = [_state(PantographState, i) for i in range(states)]
        impact = ImpactEvent()
        impact.header.frame_id = 'panto'
        sent_impacts = 0
        start = time.perf_counter()
        for i, msg in enumerate(messages):
            stalls += _publish(pub_state, msg)
            if i % impact_every == 0:
                impact.header.stamp = msg.header.stamp
                impact.impact_index = sent_impacts
                stalls += _publish(pub_impact, impact)
                sent_impacts += 1
        publish_s = time.perf_counter() - start
        for pub in (pub_state, pub_impact):
            if not pub.wait_for_all_acked(Duration(seconds=120)):
                raise RuntimeError('messages not acknowledged within 120 s')
        time.sleep(0.5)
        node.destroy_node()
    except BaseException:
        recorder.kill()
        recorder.communicate()
        raise
    finally:
        rclpy.shutdown(context=context)
    recorder.send_signal(signal.SIGINT)
    _, log = recorder.communicate(timeout=120)
    if recorder.returncode != 0:
        raise RuntimeError(f'recorder exited with {recorder.returncode}:\n{log}')
    match = re.search(r'written over ([0-9.]+) s', log)
    if match is None:
        raise RuntimeError(f'no closing line in the recorder log:\n{log}')
    written_s = float(match[1])

    with open_bag(out) as reader:
        in_bag = {
            'state': reader.topics[state_topic].message_count,
            'impact': reader.topics[impact_topic].message_count,
        }
        log_ns = [m.log_ns for m in reader.messages()]
        payload = sum(len(m.data) for m in reader.messages())
        sequence = read_arrays(reader, state_topic, fields=['sequence'])['sequence']
        bag_bytes = reader.size
    gaps = int(states - len(set(sequence.tolist()) & set(range(states))))
    return Result(
        compression=compression,
        sent={'state': states, 'impact': sent_impacts},
        in_bag=in_bag,
        gaps=gaps,
        payload_bytes=payload,
        bag_bytes=bag_bytes,
        publish_s=publish_s,
        arrival_s=(max(log_ns) - min(log_ns)) / 1e9,
        written_s=written_s,
        stalls=stalls,
    )


def main() -> int:
    """Run the benchmark and print its report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--states', type=int, default=100_000, help='PantographState count')
    parser.add_argument('--impact-every', type=int, default=18, help='states per impact')
    parser.add_argument(
        '--compression', nargs='+', default=['zstd', 'lz4', 'none'], help='to compare'
    )
    parser.add_argument(
        '--warmup',
        type=int,
        default=5000,
        help='states of a first, uncompressed run (the first run of a process stalls ~3 s '
        'in DDS; shown, not compared)',
    )
    args = parser.parse_args()
    print(f'# bench_recorder: {args.states} PantographState (1 kHz sim time) + 1 ImpactEvent')
    print(
        f'# every {args.impact_every} states, as fast as possible; publisher reliable keep-all, '
        'recorder in its own process.'
    )
    print(
        f'# {platform.python_implementation()} {platform.python_version()}, '
        f'{os.cpu_count()} CPUs, {platform.machine()}, rmw '
        f'{os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp (default)")}'
    )
    header = (
        f'{"compression":<11} {"sent":>14} {"in bag":>14} {"lost":>5} {"gaps":>5} '
        f'{"record msg/s":>12} {"record MB/s":>11} {"arrive msg/s":>12} '
        f'{"publish msg/s":>13} {"bag MB":>7} '
        f'{"ratio":>6} {"stalls":>6}'
    )
    print(header)
    with tempfile.TemporaryDirectory(prefix='bench_recorder_') as tmp:
        runs = [('warm-up', 'none', args.warmup)] if args.warmup else []
        runs += [(c, c, args.states) for c in args.compression]
        for label, compression, states in runs:
            workdir = Path(tmp) / label
            workdir.mkdir()
            r = run_once(compression, states, args.impact_every, workdir)._replace(
                compression=label
            )
            sent = sum(r.sent.values())
            got = sum(r.in_bag.values())
            sent_text = f'{r.sent["state"]}+{r.sent["impact"]}'
            bag_text = f'{r.in_bag["state"]}+{r.in_bag["impact"]}'
            print(
                f'{r.compression:<11} {sent_text:>14} {bag_text:>14} {sent - got:>5} '
                f'{r.gaps:>5} {got / r.written_s:>12.0f} '
                f'{r.payload_bytes / r.written_s / 1e6:>11.2f} {got / r.arrival_s:>12.0f} '
                f'{sent / r.publish_s:>13.0f} '
                f'{r.bag_bytes / 1e6:>7.2f} {r.payload_bytes / r.bag_bytes:>6.2f} '
                f'{r.stalls:>6}',
                flush=True,
            )
    print('# record = messages in the bag / time from the first to the last write by the')
    print('# recorder (its own log); arrive = the same over the span of rmw receive times')
    print('# (arrival at the DDS reader, before the recorder takes them); MB = 1e6 bytes of')
    print('# CDR payload; ratio = payload bytes / bag file bytes; lost = sent - in bag;')
    print('# gaps = state sequence numbers missing from the bag; stalls = publishes refused')
    print('# by the full keep-all history (about 100 ms each) and retried, i.e. back-pressure')
    print('# from a recorder slower than the publisher; publish msg/s includes the stalls.')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""The recorder node over the real middleware: counts, stamps, signals, SIGKILL.

Publishers are real rclpy nodes in the test process; the recorder runs in-process in the
test's executor, or as a subprocess (``python -m panto_ros.nodes.recorder``) for the
signal tests. Topic names are unique per test (the session has its own DDS domain).
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from panto_ros.bag import BagWarning, open_bag, read_arrays
from panto_ros.bag.metadata import load_metadata

from .helpers import ROOT, impact_msg, run_panto, state_msg

pytestmark = pytest.mark.ros

MATCH_TIMEOUT_S = 30.0


def _reliable(depth: int = 1000, *, latched: bool = False) -> Any:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def _wait_matched(publishers: list[Any], executor: Any = None) -> None:
    deadline = time.monotonic() + MATCH_TIMEOUT_S
    while not all(p.get_subscription_count() for p in publishers):
        if time.monotonic() > deadline:
            raise AssertionError('the recorder did not subscribe in time')
        if executor is not None:
            executor.spin_once(timeout_sec=0.02)
        else:
            time.sleep(0.02)


def _start_recorder(out: Path, topics: list[str], *params: str) -> subprocess.Popen[str]:
    listed = ', '.join(f"'{t}'" for t in topics)
    args = ['-p', f'output:={out}', '-p', f'topics:=[{listed}]']
    for param in params:
        args += ['-p', param]
    return subprocess.Popen(
        [sys.executable, '-m', 'panto_ros.nodes.recorder', '--ros-args', *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


_CLOSED_RE = re.compile(r'closed bag .*: (\d+) messages \((.*)\); written over')


def _logged_counts(stderr: str) -> dict[str, int]:
    match = _CLOSED_RE.search(stderr)
    if match is None:
        raise AssertionError(f'no "closed bag" line in the recorder log:\n{stderr}')
    return {k: int(v) for k, v in (item.rsplit(': ', 1) for item in match[2].split(', '))}


def test_in_process_recording_matches_what_was_sent(
    make_node: Any, ros_context: Any, ros_executor: Any, unique_name: str, tmp_path: Path
) -> None:
    from std_msgs.msg import String

    from panto_msgs.msg import ImpactEvent, PantographState, SpeedCommand
    from panto_ros.nodes.recorder import Recorder

    base = f'/{unique_name}'
    node = make_node(f'{unique_name}_pub')
    command = node.create_publisher(SpeedCommand, f'{base}/speed_cmd', _reliable(1, latched=True))
    latched = SpeedCommand(target_speed_mps=40 / 3.6)
    command.publish(latched)  # before the recorder exists: must arrive through durability
    state = node.create_publisher(PantographState, f'{base}/state', _reliable())
    impact = node.create_publisher(ImpactEvent, f'{base}/impact', _reliable())
    chatter = node.create_publisher(String, f'{base}/chatter', _reliable())

    recorder = Recorder(
        f'{unique_name}_recorder',
        context=ros_context,
        parameter_overrides=_overrides(tmp_path / 'bag', [f'{base}/']),
    )
    ros_executor.add_node(recorder)
    try:
        _wait_matched([command, state, impact, chatter], ros_executor)
        n_state, n_impact, n_chatter = 400, 25, 10
        for i in range(n_state):
            state.publish(state_msg(i, i * 1_000_000))
            if i % 16 == 0 and i // 16 < n_impact:
                impact.publish(impact_msg(i // 16, i * 1_000_000))
            if i < n_chatter:
                chatter.publish(String(data=f'hi {i}'))
            if i % 50 == 0:
                ros_executor.spin_once(timeout_sec=0.0)
        expected = {
            f'{base}/speed_cmd': 1,
            f'{base}/state': n_state,
            f'{base}/impact': n_impact,
            f'{base}/chatter': n_chatter,
        }
        deadline = time.monotonic() + 20
        while recorder.received != expected and time.monotonic() < deadline:
            ros_executor.spin_once(timeout_sec=0.05)
        assert recorder.received == expected
    finally:
        ros_executor.remove_node(recorder)
        recorder.destroy_node()  # closes the bag

    bag = tmp_path / 'bag'
    from rosbags.highlevel import AnyReader

    decoded: dict[str, int] = {}
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            decoded[connection.topic] = decoded.get(connection.topic, 0) + 1
            if connection.topic.endswith('/speed_cmd'):
                assert msg.target_speed_mps == pytest.approx(40 / 3.6)
    assert decoded == expected

    from mcap.reader import make_reader

    with (bag / 'bag_0.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    topics = {c.id: c.topic for c in summary.channels.values()}
    assert {topics[k]: v for k, v in summary.statistics.channel_message_counts.items()} == expected
    meta = load_metadata(bag)
    assert {t.topic_metadata.name: t.message_count for t in meta.topics_with_message_count} == (
        expected
    )
    qos = {t.topic_metadata.name: t.topic_metadata for t in meta.topics_with_message_count}
    assert qos[f'{base}/speed_cmd'].offered_qos_profiles[0].durability == 'transient_local'
    assert qos[f'{base}/state'].type_description_hash.startswith('RIHS01_')

    arrays = read_arrays(bag, f'{base}/state')
    assert list(arrays['sequence']) == list(range(n_state))
    # publish_time = header stamp (simulation time); log_time = receive time (wall clock)
    assert list(arrays['publish_time_ns']) == [i * 1_000_000 for i in range(n_state)]
    assert abs(int(arrays['log_time_ns'][0]) - time.time_ns()) < 600 * 10**9
    strings = read_arrays(bag, f'{base}/chatter')
    assert strings['publish_time_ns'][0] > 10**18  # no header: the send time


def _overrides(out: Path, topics: list[str], **extra: Any) -> list[Any]:
    from rclpy.parameter import Parameter

    params = [Parameter('output', value=str(out)), Parameter('topics', value=topics)]
    params += [Parameter(k, value=v) for k, v in extra.items()]
    return params


def test_invalid_parameter_refused_with_reason(ros_context: Any, tmp_path: Path) -> None:
    from panto_ros.nodes.recorder import Recorder

    with pytest.raises(ValueError, match="compression: 'brotli' is not one of none, lz4, zstd"):
        Recorder(
            'bad_recorder',
            context=ros_context,
            parameter_overrides=_overrides(tmp_path / 'b', ['/x'], compression='brotli'),
        )
    assert not (tmp_path / 'b').exists()


@pytest.mark.slow
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_mid_run_keeps_every_received_message(
    make_node: Any, unique_name: str, tmp_path: Path, signum: int
) -> None:
    from panto_msgs.msg import ImpactEvent, PantographState

    base = f'/{unique_name}'
    out = tmp_path / 'bag'
    proc = _start_recorder(out, [f'{base}/state', f'{base}/impact'])
    try:
        node = make_node(f'{unique_name}_pub')
        state = node.create_publisher(PantographState, f'{base}/state', _reliable())
        impact = node.create_publisher(ImpactEvent, f'{base}/impact', _reliable())
        _wait_matched([state, impact])
        # A burst that is over before the signal: every message must be in the bag.
        n_impacts = 300
        for i in range(n_impacts):
            impact.publish(impact_msg(i, i * 1_000_000))
        # A stream still running when the signal arrives.
        sent = [0]
        stop = threading.Event()

        def stream() -> None:
            while not stop.is_set():
                state.publish(state_msg(sent[0], sent[0] * 1_000_000))
                sent[0] += 1
                time.sleep(0.002)

        thread = threading.Thread(target=stream)
        thread.start()
        time.sleep(2.0)
        sent_before_signal = sent[0]
        proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=30)
        stop.set()
        thread.join()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, stderr
    assert 'Traceback' not in stderr
    logged = _logged_counts(stderr)

    with open_bag(out) as reader:
        assert reader.complete and reader.problems == ()
        counts = {n: t.message_count for n, t in reader.topics.items()}
    assert counts == logged  # everything received is in the bag
    assert counts[f'{base}/impact'] == n_impacts  # the finished burst, exactly
    got = counts[f'{base}/state']
    # Everything received before the signal is kept, nothing after: only messages still
    # in flight on the loopback when the signal came may be missing (they are 2 ms apart).
    assert sent_before_signal - 25 <= got <= sent[0]
    sequence = read_arrays(out, f'{base}/state', fields=['sequence'])['sequence']
    assert list(sequence) == list(range(got))  # no gap: nothing received was dropped
    meta = load_metadata(out)
    assert {t.topic_metadata.name: t.message_count for t in meta.topics_with_message_count} == (
        counts
    )


@pytest.mark.slow
def test_sigkill_leaves_a_readable_incomplete_bag(
    make_node: Any, unique_name: str, tmp_path: Path
) -> None:
    from panto_msgs.msg import PantographState

    base = f'/{unique_name}'
    out = tmp_path / 'bag'
    proc = _start_recorder(out, [f'{base}/state'], 'chunk_size_bytes:=16384')
    try:
        node = make_node(f'{unique_name}_pub')
        state = node.create_publisher(PantographState, f'{base}/state', _reliable())
        _wait_matched([state])
        n = 3000
        for i in range(n):
            state.publish(state_msg(i, i * 1_000_000))
            if i % 100 == 0:
                time.sleep(0.005)
        time.sleep(2.0)  # let the recorder take everything in
        proc.kill()
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == -signal.SIGKILL

    with pytest.warns(BagWarning, match='no summary or footer'):
        reader = open_bag(out)
    with reader:
        assert not reader.complete
        got = reader.topics[f'{base}/state'].message_count
        sequence = read_arrays(reader, f'{base}/state', fields=['sequence'])['sequence']
    # Up to the last complete chunk: at most one 16 KiB chunk (~80 states) is lost.
    assert n - 200 <= got < n
    assert list(sequence) == list(range(got))

    result = run_panto('bag', 'info', str(out))
    assert result.returncode == 1
    assert 'Traceback' not in result.stderr
    assert 'Incomplete:        yes' in result.stdout
    assert 'no summary or footer' in result.stderr
    assert f'Count: {got}' in result.stdout

"""Scenario runs recorded to bags, for golden bags and their regression tests.

``record_scenario`` runs one scenario file through ``bringup`` (a subprocess: the node
suite in one process, recording; bringup also stores the run's parameters in the bag as
``parameters.json``). ``replay_into_monitor`` plays a bag into a fresh contact monitor and
records what it publishes.
"""

from __future__ import annotations

import math
import os
import subprocess
import time
from pathlib import Path
from typing import Any

import yaml

from panto_ros.analysis.regression import IMPACT as IMPACT_TOPIC
from panto_ros.analysis.regression import LOSS, STATE, STATS
from panto_ros.bag.reader import read_arrays

#: wall-time limit of one recorded scenario run [s]
RUN_TIMEOUT_S = 600.0
#: silence of the monitor after its last expected output before the replay stops [s]
QUIET_S = 1.0
#: longest wait for the monitor to publish its last outputs after the playback [s]
WATCH_TIMEOUT_S = 60.0
#: time given to matched endpoints to finish matching before the playback starts [s]
SETTLE_S = 1.0
STATE_TOPIC = STATE
MONITOR_TOPICS = (LOSS, STATS)


def record_scenario(scenario_file: Path, bag_dir: Path, *, extra_args: list[str] = (),
                    env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``bringup --scenario FILE --record DIR``; raise CalledProcessError on failure."""
    proc = subprocess.run(
        ['bringup', '--scenario', str(scenario_file), '--record', str(bag_dir), *extra_args],
        capture_output=True, text=True, timeout=RUN_TIMEOUT_S, env=env or dict(os.environ))
    if proc.returncode != 0:
        raise subprocess.CalledProcessError(proc.returncode, proc.args, proc.stdout,
                                            proc.stderr)
    return proc


def _ros_param(name: str, value: Any) -> list[str]:
    if isinstance(value, (list, tuple)):
        text = '[' + ', '.join(f"'{v}'" if isinstance(v, str) else str(v) for v in value) + ']'
    elif isinstance(value, bool):
        text = 'true' if value else 'false'
    else:
        text = str(value)
    return ['-p', f'{name}:={text}']


def replay_into_monitor(bag: Path, scenario_file: Path, out_bag: Path, *, rate: float = 5.0,
                        env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """Play a bag's state and impacts into a fresh contact_monitor and record its outputs.

    Three processes, as a user would run them: ``recorder`` (monitor topics only),
    ``contact_monitor`` (parameters from the scenario's ``contact_monitor`` section) and
    ``panto bag play`` (which returns once every message is acknowledged). The end is
    decided by what the monitor publishes, watched here by a subscriber of our own: its
    statistics have reached the bag's last state stamp and no output came for
    ``QUIET_S``; only then are monitor and recorder stopped (the recorder keeps every
    message received before its signal). Returns the player's completed process; raises
    on failure.
    """
    import signal
    import threading

    scenario = yaml.safe_load(scenario_file.read_text())
    environ = env or dict(os.environ)
    monitor_params = scenario.get('contact_monitor') or {}
    monitor_args = ['--ros-args']
    for name, value in monitor_params.items():
        monitor_args += _ros_param(name, value)
    stats_period_s = 1.0 / float(monitor_params.get('stats_rate_hz', 10.0))
    last_stamp_s = float(read_arrays(bag, STATE_TOPIC, fields=['header.stamp'])
                         ['header.stamp'][-1])
    watch = _OutputWatch(environ)
    recorder = subprocess.Popen(
        ['recorder', '--ros-args', *_ros_param('output', str(out_bag)),
         *_ros_param('topics', list(MONITOR_TOPICS))],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=environ)
    monitor = subprocess.Popen(['contact_monitor', *monitor_args], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, text=True, env=environ)
    try:
        # the player waits for the monitor; the monitor's outputs must not start before the
        # recorder subscribed to them, so wait for the recorder to report both topics
        wanted = set(MONITOR_TOPICS)
        deadline = time.monotonic() + 30.0
        while wanted and time.monotonic() < deadline and recorder.stdout is not None:
            line = recorder.stdout.readline()
            if not line:
                break
            wanted = {t for t in wanted if f'recording {t} ' not in line}
        if wanted:
            raise RuntimeError(f'recorder did not subscribe to {sorted(wanted)}')
        # keep reading its log so that a full pipe can never block it
        threading.Thread(target=recorder.stdout.read, daemon=True).start()
        # and the monitor's writers must have found both readers (recorder and watch)
        if not watch.wait_for_graph(SETTLE_S, WATCH_TIMEOUT_S):
            raise RuntimeError('the monitor outputs were not matched to recorder and watch')
        play = subprocess.run(
            ['panto', 'bag', 'play', str(bag), '--topics', STATE_TOPIC, IMPACT_TOPIC,
             '--rate', str(rate), '--wait-for-subscribers', '20'],
            capture_output=True, text=True, timeout=RUN_TIMEOUT_S, env=environ)
        if play.returncode == 0 and not watch.wait_until_done(
                last_stamp_s - stats_period_s * (1.0 + 1e-6), QUIET_S, WATCH_TIMEOUT_S):
            raise RuntimeError(f'the monitor did not publish statistics up to '
                               f'{last_stamp_s:.3f} s (last seen {watch.last_stats_s:.3f} s)')
    finally:
        watch.close()
        for proc in (monitor, recorder):
            proc.send_signal(signal.SIGINT)
        for proc in (monitor, recorder):
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
    if play.returncode != 0:
        raise subprocess.CalledProcessError(play.returncode, play.args, play.stdout, play.stderr)
    return play


class _OutputWatch:
    """An rclpy subscriber of the monitor's outputs in a context of its own."""

    def __init__(self, environ: dict[str, str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from panto_msgs.msg import ContactLossEvent, ContactStatistics
        from panto_ros.ros import qos

        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(environ.get('ROS_DOMAIN_ID', '0')))
        self.node = rclpy.create_node('replay_output_watch', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.last_stats_s = -math.inf
        self.last_output = time.monotonic()
        self.node.create_subscription(ContactStatistics, STATS, self._on_stats, qos.REPORTS)
        self.node.create_subscription(ContactLossEvent, LOSS, self._on_loss, qos.EVENTS)

    def _on_stats(self, msg: object) -> None:
        stamp = msg.header.stamp  # type: ignore[attr-defined]
        self.last_stats_s = max(self.last_stats_s, stamp.sec + stamp.nanosec * 1e-9)
        self.last_output = time.monotonic()

    def _on_loss(self, msg: object) -> None:
        self.last_output = time.monotonic()

    def wait_for_graph(self, settle_s: float, timeout_s: float) -> bool:
        """Spin until each output topic has a publisher and two subscribers, then settle_s.

        The graph shows endpoints as discovered; the extra settle_s lets the monitor's
        writers complete matching, so that its first outputs reach every reader.
        """
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            if all(self.node.count_publishers(t) >= 1 and self.node.count_subscribers(t) >= 2
                   for t in MONITOR_TOPICS):
                end = time.monotonic() + settle_s
                while time.monotonic() < end:
                    self.executor.spin_once(timeout_sec=0.05)
                return True
        return False

    def wait_until_done(self, stats_from_s: float, quiet_s: float, timeout_s: float) -> bool:
        """Spin until statistics stamped >= stats_from_s came and then quiet_s of silence."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            if (self.last_stats_s >= stats_from_s
                    and time.monotonic() - self.last_output >= quiet_s):
                return True
        return False

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.shutdown(context=self.context)

"""Scenario runs recorded to bags, for golden bags and their regression tests.

``record_scenario`` runs one scenario file through ``bringup`` (a subprocess: the node
suite in one process, recording; bringup also stores the run's parameters in the bag as
``parameters.json``). ``replay_into_monitor`` plays a bag into a fresh contact monitor and
records what it publishes.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Any

import yaml

#: wall-time limit of one recorded scenario run [s]
RUN_TIMEOUT_S = 600.0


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
    ``panto bag play``. Returns the player's completed process; raises on failure.
    """
    import signal
    import threading
    import time

    scenario = yaml.safe_load(scenario_file.read_text())
    environ = env or dict(os.environ)
    monitor_args = ['--ros-args']
    for name, value in (scenario.get('contact_monitor') or {}).items():
        monitor_args += _ros_param(name, value)
    recorder = subprocess.Popen(
        ['recorder', '--ros-args', *_ros_param('output', str(out_bag)),
         *_ros_param('topics', ['/panto/contact_loss', '/panto/contact_stats'])],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=environ)
    monitor = subprocess.Popen(['contact_monitor', *monitor_args], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, text=True, env=environ)
    try:
        # the player waits for the monitor; the monitor's outputs must not start before the
        # recorder subscribed to them, so wait for the recorder to report both topics
        wanted = {'/panto/contact_loss', '/panto/contact_stats'}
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
        play = subprocess.run(
            ['panto', 'bag', 'play', str(bag), '--topics', '/panto/state', '/panto/impact',
             '--rate', str(rate), '--wait-for-subscribers', '20'],
            capture_output=True, text=True, timeout=RUN_TIMEOUT_S, env=environ)
        time.sleep(2.0)                      # let the monitor's last outputs reach the bag
    finally:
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

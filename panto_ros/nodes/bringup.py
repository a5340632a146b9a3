"""``bringup``: the whole suite in one process from a scenario file (no ros2 launch here).

    bringup --scenario scenarios/default.yaml [--real-time-factor F] [--duration S]
            [--record DIR] [--ros-args ...]

Creates speed_command (which publishes its programme), simulator (``autostart: false``),
contact_monitor and, when the scenario has a ``record`` section (or ``--record``), the
recorder, all in one executor (the ros2/examples ``composed.py`` pattern). It starts the
simulator once the whole speed programme has arrived and every subscriber is matched, so
the run is deterministic; it stops when the simulator's duration is reached (or on
Ctrl-C), lets the monitor and the recorder take the last messages, closes the bag and
prints a short summary. Exit status: 0 on success, 1 for a bad scenario, 2 on a timeout.

Scenario file (YAML mapping; every section optional except as noted):

* ``name``, ``description``: text.
* ``simulator``: simulator parameters (``duration_s`` > 0 needed to stop by itself).
  ``initial_speed_kmh`` defaults to the speed programme's initial speed.
* ``speed``: speed_command parameters, or ``initial_speed_kmh`` + ``schedule`` (a list of
  ``{t, speed_kmh, mode}``, as in a schedule file).
* ``contact_monitor``: contact_monitor parameters.
* ``record``: recorder parameters (e.g. ``output``); absent: no recording.

All nodes share one SingleThreadedExecutor. The simulator publishes ``batch_size`` 50
samples per turn here (unless the scenario sets it): the monitor and the recorder take
every waiting message in one callback, so they keep up. (rclpy's experimental
EventsExecutor was tried and is not used: in long runs it stopped delivering waiting
messages of a keep-all subscription.)
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.task import Future

from panto_ros.core.parameters import ParameterError
from panto_ros.core.schedule import ScheduleError

#: sections a scenario may have
SECTIONS = ('name', 'description', 'simulator', 'speed', 'contact_monitor', 'record')
#: wall time allowed for discovery and the programme to arrive [s]
START_TIMEOUT_S = 15.0
#: wall time allowed for the last messages to reach monitor and recorder [s]
DRAIN_TIMEOUT_S = 10.0
#: wall period of the predicate checks while waiting [s]
POLL_PERIOD_S = 0.01
#: simulator samples per turn in a bringup (see the simulator's batch_size)
BATCH_SIZE = 50


class ScenarioError(ValueError):
    """A malformed scenario file; the message names the file and the key."""


@dataclass
class Scenario:
    """A parsed scenario: parameter overrides per node."""

    name: str
    simulator: dict[str, Any] = field(default_factory=dict)
    speed: dict[str, Any] = field(default_factory=dict)
    contact_monitor: dict[str, Any] = field(default_factory=dict)
    record: dict[str, Any] | None = None
    description: str = ''


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file (raises ScenarioError naming the problem)."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as err:
        raise ScenarioError(f'{path}: cannot read the scenario: {err}') from err
    if not isinstance(doc, dict):
        raise ScenarioError(f'{path}: expected a mapping of sections {SECTIONS}')
    unknown = set(doc) - set(SECTIONS)
    if unknown:
        raise ScenarioError(f'{path}: unknown section(s) {sorted(unknown)}; known: {SECTIONS}')
    for key in ('simulator', 'speed', 'contact_monitor', 'record'):
        if doc.get(key) is not None and not isinstance(doc[key], dict):
            raise ScenarioError(f'{path}: section {key!r} must be a mapping of parameters')
    speed = dict(doc.get('speed') or {})
    if 'schedule' in speed:
        entries = speed.pop('schedule')
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise ScenarioError(f'{path}: speed.schedule must be a list of '
                                '{t, speed_kmh, mode} entries')
        speed['times_s'] = [_number(path, e, 't') for e in entries]
        speed['speeds_kmh'] = [_number(path, e, 'speed_kmh') for e in entries]
        speed['modes'] = [str(e.get('mode', 'hold')) for e in entries]
    simulator = dict(doc.get('simulator') or {})
    simulator.setdefault('initial_speed_kmh',
                         float(speed.get('initial_speed_kmh', speed.get('speed_kmh', 0.0))))
    return Scenario(name=str(doc.get('name', Path(path).stem)), simulator=simulator,
                    speed=speed, contact_monitor=dict(doc.get('contact_monitor') or {}),
                    record=None if doc.get('record') is None else dict(doc['record']),
                    description=str(doc.get('description', '')))


def _number(path: str | Path, entry: dict[str, Any], key: str) -> float:
    try:
        return float(entry[key])
    except (KeyError, TypeError, ValueError) as err:
        raise ScenarioError(f'{path}: speed.schedule entry {entry!r}: {key!r} must be a '
                            'number') from err


def _overrides(values: dict[str, Any]) -> list[Parameter]:
    out = []
    for name, value in values.items():
        if isinstance(value, int) and not isinstance(value, bool) and name not in (
                'batch_size', 'min_state_subscribers', 'min_impact_subscribers',
                'max_missing_samples', 'max_bag_size_bytes', 'chunk_size_bytes'):
            value = float(value)              # YAML 30 means 30.0 for a double parameter
        if isinstance(value, list) and name in ('times_s', 'speeds_kmh'):
            value = [float(v) for v in value]
        out.append(Parameter(name, value=value))
    return out


class Bringup:
    """The suite of one scenario in one executor.

    Args:
        scenario: The scenario.
        executor: An executor (default: a new SingleThreadedExecutor).
        context: rclpy context of the nodes (default: the global one).
    """

    def __init__(self, scenario: Scenario, executor: Any = None, context: Any = None) -> None:
        from panto_ros.nodes.contact_monitor import ContactMonitorNode
        from panto_ros.nodes.simulator import Simulator
        from panto_ros.nodes.speed_command import SpeedCommandNode

        self.scenario = scenario
        self.executor = executor if executor is not None else SingleThreadedExecutor(
            context=context)
        kwargs = {'context': context} if context is not None else {}
        self.nodes: list[Node] = []
        self.recorder: Any = None
        self.speed = self._add(SpeedCommandNode(
            parameter_overrides=_overrides(scenario.speed), **kwargs))
        self.monitor = self._add(ContactMonitorNode(
            parameter_overrides=_overrides(scenario.contact_monitor), **kwargs))
        subscribers = 1
        if scenario.record is not None:
            try:
                recorder_module = importlib.import_module('panto_ros.nodes.recorder')
            except ImportError as err:
                print(f'bringup: recording asked for but the recorder is not available '
                      f'({err}); running without it', file=sys.stderr)
            else:
                self.recorder = self._add(recorder_module.Recorder(
                    parameter_overrides=_overrides(scenario.record), **kwargs))
                subscribers = 2
        sim_values = {'batch_size': BATCH_SIZE, **scenario.simulator,
                      'autostart': False, 'min_state_subscribers': subscribers,
                      'min_impact_subscribers': subscribers}
        self.simulator = self._add(Simulator(parameter_overrides=_overrides(sim_values),
                                             **kwargs))
        self._subscribers = subscribers

    def _add(self, node: Any) -> Any:
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float) -> bool:
        """Spin until predicate() or timeout_s [s] of wall time (inf: no timeout).

        A 10 ms wall timer checks the predicate and completes a future, so that the
        executor spins in its own loop.
        """
        if predicate():
            return True
        done: Future = Future()

        def check() -> None:
            if predicate() and not done.done():
                done.set_result(True)

        timer = self.speed.create_timer(POLL_PERIOD_S, check)
        try:
            self.executor.spin_until_future_complete(
                done, timeout_sec=None if math.isinf(timeout_s) else timeout_s)
        finally:
            self.speed.destroy_timer(timer)
        return bool(predicate())

    def ready(self) -> bool:
        """Programme received and every subscriber of the run matched."""
        sim = self.simulator
        return (sim.commands_received >= len(self.speed.commands)
                and sim._state_pub.get_subscription_count() >= self._subscribers
                and sim._impact_pub.get_subscription_count() >= self._subscribers
                and (self.recorder is None or self.monitor.output_subscriber_count() >= 1))

    def run(self) -> dict[str, Any]:
        """Start, run to the duration (or forever if 0), drain; returns the summary."""
        if not self.spin_until(self.ready, START_TIMEOUT_S):
            raise TimeoutError(f'the suite did not come up within {START_TIMEOUT_S:g} s '
                               '(programme or subscriptions missing)')
        self.simulator.start()
        self.executor.spin_until_future_complete(self.simulator.done)
        result = dict(self.simulator.done.result())
        result['state_subscribers'] = self.simulator._state_pub.get_subscription_count()
        samples = result['samples']

        def drained() -> bool:
            recorded = (self.recorder is None
                        or self.recorder.received.get('/panto/state', 0) >= samples)
            return self.monitor.monitor.samples >= samples and recorded

        result['drained'] = self.spin_until(drained, DRAIN_TIMEOUT_S)
        mon = self.monitor.monitor
        stats = mon.statistics() if mon.samples else None
        result.update({
            'scenario': self.scenario.name, 'monitor_samples': mon.samples,
            'missing_samples': mon.missing_samples, 'contact_losses': mon.detector.count,
            'stats': stats})
        if self.recorder is not None:
            result['bag'] = str(self.recorder.bag_path)
            result['recorded'] = dict(self.recorder.received)
        return result

    def close(self) -> None:
        """Close the bag (writing parameters.json into it) and destroy the nodes."""
        if self.recorder is not None:
            self.recorder.close()
            self._write_parameters(Path(self.recorder.bag_path) / 'parameters.json')
        for node in reversed(self.nodes):
            self.executor.remove_node(node)
            node.destroy_node()
        self.nodes.clear()

    def _write_parameters(self, path: Path) -> None:
        """The run's model parameters and programme, for analysis of the bag."""
        cfg = self.simulator._config
        doc = {'scenario': self.scenario.name, 'parameters': cfg.params.as_dict(),
               'initial_speed_kmh': self.scenario.simulator.get('initial_speed_kmh', 0.0),
               'publish_rate_hz': cfg.rate_hz, 'duration_s': cfg.duration_s,
               'speed': self.scenario.speed,
               'speed_commands': [list(c) for c in self.speed.commands]}
        try:
            path.write_text(json.dumps(doc, indent=2) + '\n', encoding='utf-8')
        except OSError as err:
            print(f'bringup: cannot write {path}: {err}', file=sys.stderr)


def format_summary(result: dict[str, Any]) -> str:
    """A few lines for the terminal."""
    lines = [
        f"scenario {result['scenario']}: {result['samples']} state samples, "
        f"{result['impacts']} impacts, {result['sim_time_s']:g} s simulated in "
        f"{result['wall_time_s']:.2f} s wall ({result['real_time_factor']:.1f}x real time)",
        f"monitor: {result['monitor_samples']} samples, {result['missing_samples']} missing, "
        f"{result['contact_losses']} contact losses",
    ]
    stats = result.get('stats')
    if stats is not None:
        lines.append(
            f'last {stats.window_s:g} s: Fm {stats.mean_force_n:.1f} N, sigma '
            f'{stats.std_force_n:.1f} N, loss of contact {stats.loss_of_contact_percent:.2f} %,'
            f' arcing {stats.arcing_percent:.2f} %, {stats.impact_rate_hz:.1f} impacts/s')
    if 'bag' in result:
        lines.append(f"bag: {result['bag']} ({result['recorded'].get('/panto/state', 0)} "
                     'state messages)')
    expected = 2 if 'bag' in result else 1
    if result.get('state_subscribers', expected) > expected:
        lines.append(f"note: {result['state_subscribers']} /panto/state subscribers (other "
                     'processes on this ROS_DOMAIN_ID?); the simulator waits for all of them')
    if not result.get('drained', True):
        lines.append('warning: not every message reached the monitor/recorder in time')
    return '\n'.join(lines)


def _default_scenario() -> str:
    local = Path('scenarios/default.yaml')
    if local.is_file():
        return str(local)
    try:
        from ament_index_python.packages import get_package_share_directory

        return str(Path(get_package_share_directory('panto_ros')) / 'scenarios'
                   / 'default.yaml')
    except (ImportError, LookupError, ValueError):
        return str(local)


def main(args: list[str] | None = None) -> int:
    """Entry point: ``bringup --scenario FILE [options] [--ros-args ...]``."""
    argv = sys.argv[1:] if args is None else list(args)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    own = argv[:len(argv) - len(ros_args)]
    parser = argparse.ArgumentParser(prog='bringup', description=__doc__.split('\n\n')[0])
    parser.add_argument('--scenario', default=None, help='scenario YAML file')
    parser.add_argument('--real-time-factor', type=float, default=None)
    parser.add_argument('--duration', type=float, default=None, help='simulated time [s]')
    parser.add_argument('--record', default=None, help='record to this bag directory')
    parser.add_argument('--executor', choices=['events', 'single'], default=None,
                        help='accepted for compatibility; the suite always runs in one '
                        'SingleThreadedExecutor (see the module docstring)')
    opts = parser.parse_args(own)
    try:
        scenario = load_scenario(opts.scenario or _default_scenario())
    except ScenarioError as err:
        print(f'bringup: {err}', file=sys.stderr)
        return 1
    if opts.executor == 'events':
        print('bringup: --executor events is not used (see docs/nodes.md); running in a '
              'SingleThreadedExecutor', file=sys.stderr)
    if opts.real_time_factor is not None:
        scenario.simulator['real_time_factor'] = opts.real_time_factor
    if opts.duration is not None:
        scenario.simulator['duration_s'] = opts.duration
    if opts.record is not None:
        scenario.record = {**(scenario.record or {}), 'output': opts.record}
    try:
        with rclpy.init(args=['bringup', *ros_args]):
            bringup = Bringup(scenario)
            try:
                print(format_summary(bringup.run()))
            finally:
                bringup.close()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, ParameterException, ScheduleError, ValueError) as err:
        print(f'bringup: {scenario.name}: {err}', file=sys.stderr)
        return 1
    except TimeoutError as err:
        print(f'bringup: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""``speed_command``: sets the running speed V of the simulator (km/h at the edges).

Programmes, in order of precedence:

* ``schedule_file``: a YAML schedule (see ``load_schedule``);
* ``times_s`` / ``speeds_kmh`` / ``modes``: the same schedule as parallel arrays (a step
  sequence when all modes are ``hold``; ``ramp`` ramps linearly from the previous point);
* ``speed_kmh``: one constant speed from ``start_s``, stepped or, with
  ``ramp_rate_kmh_per_s`` > 0, ramped from the simulator's current speed.

The programme is published once at start as SpeedCommand messages (SI), reliable +
transient local, so a simulator started later still receives all of it; each command
names the simulation time it applies at. A schedule starts with its initial speed at
t = 0, so the simulator follows it exactly as ``core.run.simulate`` does. Setting
``speed_kmh`` at runtime sends a command for "now". A malformed schedule is refused with
the file, line and entry: at start the node exits with status 1; at runtime the parameter
change is refused with that reason.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

import yaml
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from panto_msgs.msg import SpeedCommand
from panto_ros.core.schedule import ScheduleError, SpeedSchedule
from panto_ros.core.units import kmh_to_mps
from panto_ros.ros import messages, qos
from panto_ros.ros.main import run_node
from panto_ros.ros.parameters import ParamSpec, check_all, declare, set_parameters_result

#: fastest speed accepted [km/h] (as the simulator)
MAX_SPEED_KMH = 400.0

#: (apply_at [s], target [m/s], ramp rate [m/s^2]): one SpeedCommand
Command = tuple[float, float, float]

SPECS: list[ParamSpec] = [
    ParamSpec('speed_kmh', 0.0, 'constant running speed (also settable at runtime: applies now)',
              'km/h', 0.0, MAX_SPEED_KMH, runtime=True),
    ParamSpec('start_s', 0.0, 'simulation time at which speed_kmh applies', 's', 0.0, 1.0e7),
    ParamSpec('ramp_rate_kmh_per_s', 0.0,
              'ramp rate towards speed_kmh; 0 = step', 'km/h/s', 0.0, 72.0, runtime=True),
    ParamSpec('schedule_file', '', 'YAML schedule file (list of {t, speed_kmh, mode})'),
    ParamSpec('initial_speed_kmh', 0.0, 'speed of a schedule before its first entry', 'km/h',
              0.0, MAX_SPEED_KMH),
    ParamSpec('times_s', [], 'schedule entry times', 's', array_of=float),
    ParamSpec('speeds_kmh', [], 'schedule entry speeds', 'km/h', array_of=float),
    ParamSpec('modes', [], "schedule entry modes: 'hold' (step) or 'ramp'; empty: all hold",
              array_of=str),
]
_SPEC_BY_NAME = {spec.name: spec for spec in SPECS}


def _entry_lines(text: str) -> list[int]:
    """1-based line of each schedule entry in a YAML document (best effort)."""
    try:
        node = yaml.compose(text)
    except yaml.YAMLError:
        return []
    if isinstance(node, yaml.MappingNode):
        node = next((v for k, v in node.value if getattr(k, 'value', None) == 'schedule'), None)
    if isinstance(node, yaml.SequenceNode):
        return [item.start_mark.line + 1 for item in node.value]
    return []


def parse_schedule(text: str, where: str = '<schedule>',
                   initial_speed_kmh: float = 0.0) -> SpeedSchedule:
    """A SpeedSchedule from YAML text.

    The document is a list of entries ``{t: s, speed_kmh: km/h, mode: hold|ramp}`` or a
    mapping ``{initial_speed_kmh: km/h, schedule: [entries]}``.

    Raises:
        ScheduleError: Naming ``where``, the line and the entry at fault.
    """
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ScheduleError(f'{where}: not valid YAML: {err}') from err
    initial = initial_speed_kmh
    if isinstance(doc, dict):
        unknown = set(doc) - {'schedule', 'initial_speed_kmh'}
        if unknown:
            raise ScheduleError(f'{where}: unknown key(s) {sorted(unknown)} '
                                "(expected 'schedule', 'initial_speed_kmh')")
        initial = doc.get('initial_speed_kmh', initial)
        doc = doc.get('schedule')
    if not isinstance(doc, list):
        raise ScheduleError(f'{where}: expected a list of {{t, speed_kmh, mode}} entries, '
                            f'got {type(doc).__name__}')
    try:
        kmh = float(initial)
    except (TypeError, ValueError) as err:
        raise ScheduleError(f'{where}: initial_speed_kmh {initial!r} is not a number') from err
    try:
        schedule = SpeedSchedule.from_entries(doc, kmh)
    except (ScheduleError, ValueError) as err:
        lines = _entry_lines(text)
        match = re.search(r'schedule entry (\d+)', str(err))
        line = ''
        if match and int(match[1]) < len(lines):
            line = f':{lines[int(match[1])]}'
        raise ScheduleError(f'{where}{line}: {err}') from err
    for i, point in enumerate(schedule.points):
        if point.speed_mps > kmh_to_mps(MAX_SPEED_KMH):
            raise ScheduleError(f'{where}: schedule entry {i}: speed above the maximum '
                                f'{MAX_SPEED_KMH:g} km/h')
    return schedule


def load_schedule(path: str | Path, initial_speed_kmh: float = 0.0) -> SpeedSchedule:
    """A SpeedSchedule from a YAML file (see ``parse_schedule``)."""
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as err:
        raise ScheduleError(f'{path}: cannot read the schedule file: {err}') from err
    return parse_schedule(text, str(path), initial_speed_kmh)


def schedule_commands(schedule: SpeedSchedule) -> list[Command]:
    """The SpeedCommands that make the simulator follow ``schedule``.

    The initial speed at t = 0, then per entry: 'hold' -> a step at its time; 'ramp' -> a
    ramp from the previous entry's time at the rate that reaches the target at its time
    (the simulator discretises it with core ``ramp_at_rate``, as ``SpeedSchedule.changes``
    does).
    """
    commands: list[Command] = [(0.0, schedule.initial_speed_mps, 0.0)]
    t_prev, v_prev = 0.0, schedule.initial_speed_mps
    for point in schedule.points:
        duration = point.t_s - t_prev
        if point.mode == 'ramp' and duration > 0.0 and point.speed_mps != v_prev:
            commands.append((t_prev, point.speed_mps, abs(point.speed_mps - v_prev) / duration))
        else:
            commands.append((point.t_s, point.speed_mps, 0.0))
        t_prev, v_prev = point.t_s, point.speed_mps
    return commands


def programme(values: dict[str, Any]) -> list[Command]:
    """The commands a set of parameter values asks for (raises ScheduleError)."""
    if values['schedule_file']:
        return schedule_commands(load_schedule(values['schedule_file'],
                                               values['initial_speed_kmh']))
    times, speeds, modes = values['times_s'], values['speeds_kmh'], values['modes']
    if times or speeds or modes:
        if len(times) != len(speeds) or (modes and len(modes) != len(times)):
            raise ScheduleError(
                f'times_s ({len(times)}), speeds_kmh ({len(speeds)}) and modes '
                f'({len(modes)}) must have the same length (modes may be empty: all hold)')
        entries = [{'t': t, 'speed_kmh': v, 'mode': modes[i] if modes else 'hold'}
                   for i, (t, v) in enumerate(zip(times, speeds))]
        return schedule_commands(parse_schedule(yaml.safe_dump(entries), 'parameters',
                                                values['initial_speed_kmh']))
    return [(float(values['start_s']), kmh_to_mps(values['speed_kmh']),
             kmh_to_mps(values['ramp_rate_kmh_per_s']))]


class SpeedCommandNode(Node):
    """The speed_command node (see the module docstring).

    Attributes:
        commands: The programme published at start: (apply_at [s], m/s, m/s^2).
    """

    def __init__(self, node_name: str = 'speed_command', **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._values = declare(self, SPECS)
        self.commands = programme(self._values)
        if len(self.commands) > qos.COMMAND_HISTORY_DEPTH:
            raise ScheduleError(f'{len(self.commands)} commands exceed the transient-local '
                                f'history of {qos.COMMAND_HISTORY_DEPTH}')
        self._pub = self.create_publisher(SpeedCommand, '/panto/speed_cmd', qos.COMMANDS)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        for apply_at, target, rate in self.commands:
            self._pub.publish(messages.speed_command(0.0, target, apply_at, rate))
        self.get_logger().info(f'published {len(self.commands)} speed command(s): ' + ', '.join(
            f'{target * 3.6:g} km/h at {apply_at:g} s' + (f' (ramp {rate:g} m/s^2)' if rate
                                                          else '')
            for apply_at, target, rate in self.commands[:5])
            + (' ...' if len(self.commands) > 5 else ''))

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        reason = check_all(_SPEC_BY_NAME, params)
        if reason is None and any(p.name == 'schedule_file' for p in params):
            values = {**getattr(self, '_values', {}), **{p.name: p.value for p in params}}
            if values.get('schedule_file'):
                try:
                    load_schedule(values['schedule_file'], values.get('initial_speed_kmh', 0.0))
                except ScheduleError as err:
                    reason = str(err)
        return set_parameters_result(self, reason)

    def _after_set_parameters(self, params: list[Parameter]) -> None:
        for param in params:
            self._values[param.name] = param.value
        if any(p.name == 'speed_kmh' for p in params):
            target = kmh_to_mps(self._values['speed_kmh'])
            rate = kmh_to_mps(self._values['ramp_rate_kmh_per_s'])
            self._pub.publish(messages.speed_command(0.0, target, 0.0, rate))
            self.get_logger().info(f'speed command: {self._values["speed_kmh"]:g} km/h now')
        elif any(p.name == 'schedule_file' for p in params) and self._values['schedule_file']:
            self.commands = programme(self._values)
            for apply_at, target, rate in self.commands:
                self._pub.publish(messages.speed_command(0.0, target, apply_at, rate))
            self.get_logger().info(f'published {len(self.commands)} speed command(s) from '
                                   f'{self._values["schedule_file"]}')


def main(args: list[str] | None = None) -> int:
    """Publish the speed programme and keep serving it to late joiners until shut down."""
    return run_node('speed_command', SpeedCommandNode, args,
                    errors=(ParameterException, ScheduleError))


if __name__ == '__main__':
    sys.exit(main())

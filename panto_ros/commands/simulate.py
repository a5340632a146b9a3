"""``panto simulate``: run a scenario on the core simulator, without ROS."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from panto_ros.core.output import write_result
from panto_ros.core.parameters import PARAMETER_RANGES, PantographParameters, ParameterError
from panto_ros.core.run import simulate
from panto_ros.core.schedule import ScheduleError, SpeedSchedule
from panto_ros.core.units import kmh_to_mps


def add_parameter_options(parser: argparse.ArgumentParser) -> None:
    """One ``--<name>`` option per Table 1 parameter (SI; defaults from the paper)."""
    defaults = PantographParameters()
    for name, (_, _, _, _, unit) in PARAMETER_RANGES.items():
        if name == 'restitution':
            continue
        parser.add_argument(f'--{name.replace("_", "-")}', dest=name, type=float,
                            default=getattr(defaults, name), metavar=unit,
                            help=f'{name} [{unit}] (default {getattr(defaults, name):g})')
    parser.add_argument('--restitution', type=float, default=defaults.restitution,
                        help=f'coefficient of restitution alpha, 0..1 (default '
                             f'{defaults.restitution:g}, see docs/restitution.md)')


def parameters_from(args: argparse.Namespace) -> PantographParameters:
    """PantographParameters from parsed options (validated)."""
    return PantographParameters(**{name: getattr(args, name) for name in PARAMETER_RANGES})


def main(argv: list[str]) -> int:
    """Entry point of ``panto simulate``."""
    parser = argparse.ArgumentParser(
        prog='panto simulate', description='Run a scenario on the exact impact-oscillation '
        'simulator (no ROS) and write impacts.csv, states.csv, intervals.csv, summary.json.')
    parser.add_argument('--speed-kmh', type=float, default=40.0,
                        help='constant running speed [km/h] (default 40)')
    parser.add_argument('--schedule', type=Path, default=None,
                        help='YAML speed schedule instead of --speed-kmh: a list of '
                             '{t: s, speed_kmh: km/h, mode: hold|ramp}')
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    parser.add_argument('--sample-rate-hz', type=float, default=1000.0,
                        help='rate of the sampled states in states.csv [Hz]; 0 = none')
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    add_parameter_options(parser)
    args = parser.parse_args(argv)
    try:
        params = parameters_from(args)
        if args.schedule is not None:
            import yaml
            try:
                entries = yaml.safe_load(args.schedule.read_text())
            except (OSError, yaml.YAMLError) as err:
                raise ScheduleError(f'{args.schedule}: {err}') from err
            if isinstance(entries, dict):
                initial = float(entries.get('initial_speed_kmh', 0.0))
                entries = entries.get('schedule', [])
            else:
                initial = 0.0
            if not isinstance(entries, list):
                raise ScheduleError(f'{args.schedule}: expected a list of schedule entries')
            schedule = SpeedSchedule.from_entries(entries, initial)
        else:
            schedule = SpeedSchedule.constant(kmh_to_mps(args.speed_kmh))
        if not args.duration >= 0.0 or args.duration == float('inf'):
            raise ParameterError(f'--duration {args.duration!r} s must be finite and >= 0')
        if not 0.0 <= args.sample_rate_hz < float('inf'):
            raise ParameterError(f'--sample-rate-hz {args.sample_rate_hz!r} must be >= 0')
        result = simulate(params, schedule, args.duration)
    except (ParameterError, ScheduleError) as err:
        print(f'panto simulate: {err}', file=sys.stderr)
        return 2
    dt = 1.0 / args.sample_rate_hz if args.sample_rate_hz > 0 else 0.0
    paths = write_result(result, args.out, dt, {'speed_kmh': args.speed_kmh
                                                 if args.schedule is None else None})
    summary = json.loads(paths['summary'].read_text())
    print(json.dumps({k: summary[k] for k in ('n_impacts', 'n_contact_losses',
                                              'final_in_contact', 'critical_speed_kmh')}))
    for kind, path in paths.items():
        print(f'{kind}: {path}')
    return 0

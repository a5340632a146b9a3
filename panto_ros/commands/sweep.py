"""``panto sweep``: speed sweep on the core -- bifurcation diagram, loss ratio, stability map."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from panto_ros.commands.simulate import add_parameter_options, parameters_from
from panto_ros.core.parameters import PARAMETER_RANGES, PantographParameters, ParameterError

if TYPE_CHECKING:
    from panto_ros.analysis.sweep import SweepTable


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(',') if x.strip()]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f'{text!r}: expected comma-separated numbers') from err


def build_parser() -> argparse.ArgumentParser:
    """The options of ``panto sweep``."""
    parser = argparse.ArgumentParser(
        prog='panto sweep',
        description='Sweep the running speed on the exact core simulator (no ROS). Each point '
                    'simulates --duration s at constant speed; impacts after the settling time '
                    'count as persistent. Branches: independent (every point from rest, all in '
                    "parallel), up and down (continuation from the previous point's final "
                    'state; they expose coexisting responses). Writes points.csv, section.csv, '
                    'impacts.csv, sweep.json and the diagrams (PNG, SVG) to --out.')
    parser.add_argument('--from-kmh', type=float, default=0.0, help='lowest speed (default 0)')
    parser.add_argument('--to-kmh', type=float, default=100.0, help='highest speed (default 100)')
    parser.add_argument('--step-kmh', type=float, default=0.5, help='speed step (default 0.5)')
    parser.add_argument('--duration', type=float, default=20.0,
                        help='simulated time per point [s] (default 20)')
    parser.add_argument('--settle-fraction', type=float, default=0.5,
                        help='fraction of each point discarded as transient (default 0.5)')
    parser.add_argument('--branches', default='independent,up,down',
                        help='comma-separated: independent, up, down (default all three)')
    parser.add_argument('--param', default='', choices=['', *PARAMETER_RANGES],
                        metavar='NAME', help='second parameter for a stability map (a '
                        'parameter name, SI, e.g. pantograph_stiffness_n_per_m, restitution)')
    parser.add_argument('--values', type=_floats, default=[],
                        help='values of --param, comma-separated (SI)')
    parser.add_argument('--max-points', type=int, default=200,
                        help='Poincare-section samples and impacts kept per point (default 200)')
    parser.add_argument('--workers', type=int, default=None,
                        help='local worker processes (default: all cores; 1 = in this process)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help='run on this Dask distributed scheduler (tcp://host:8786) instead')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar on stderr')
    parser.add_argument('--no-figures', action='store_true', help='tables and sweep.json only')
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    add_parameter_options(parser)
    return parser


def main(argv: list[str]) -> int:
    """Entry point of ``panto sweep``."""
    args = build_parser().parse_args(argv)
    from panto_ros.analysis import sweep as S

    try:
        params = parameters_from(args)
        if bool(args.param) != bool(args.values):
            raise ValueError('--param and --values go together')
        speeds = S.speed_grid(args.from_kmh, args.to_kmh, args.step_kmh)
        settings = S.SweepSettings(args.duration, args.settle_fraction, args.max_points)
        branches = [b.strip() for b in args.branches.split(',') if b.strip()]
        chains = S.plan(speeds, params, branches, args.param, args.values)
    except (ParameterError, ValueError) as err:
        print(f'panto sweep: {err}', file=sys.stderr)
        return 2
    start = time.monotonic()
    table = S.run_sweep(chains, settings, workers=args.workers, scheduler=args.scheduler,
                        progress=None if args.no_progress else sys.stderr)
    wall = time.monotonic() - start
    paths = S.write_tables(table, args.out)
    summary = {**S.summary(table, params, settings, args.param), 'wall_time_s': wall,
               'speeds_kmh': [speeds[0], speeds[-1], args.step_kmh], 'branches': branches,
               'executor': args.scheduler or f'local x{args.workers or "all cores"}'}
    paths['summary'] = args.out / 'sweep.json'
    paths['summary'].write_text(json.dumps(summary, indent=2, allow_nan=False,
                                           default=str) + '\n')
    if not args.no_figures:
        paths.update(write_figures(table, summary, params, args.param, args.out))
    for entry in summary['by_value']:
        label = '' if not args.param else f'{args.param} = {entry["param_value"]:g}: '
        crit = entry['critical_speed_kmh']
        line = f'{label}analytic critical speed {crit:.3f} km/h' if crit is not None else \
            f'{label}no analytic critical speed'
        for b in branches:
            o, lo = entry.get(f'onset_{b}_kmh'), entry.get(f'onset_{b}_below_kmh')
            line += (f'; {b}: onset {o:g} km/h (none at {lo:g})' if o is not None and lo is not
                     None else f'; {b}: onset {o} km/h')
        if entry['coexistence_kmh']:
            line += f'; up/down differ at {entry["coexistence_kmh"]} km/h'
        print(line)
    print(f'{len(table.points)} points in {wall:.1f} s wall time')
    for kind, path in paths.items():
        print(f'{kind}: {path}')
    return 0


def write_figures(table: SweepTable, summary: dict[str, Any], params: PantographParameters,
                  param_name: str, out: Path) -> dict[str, Path]:
    """The sweep's diagrams as PNG and SVG; kind -> PNG path."""
    from panto_ros.analysis import figures as F

    first = summary['by_value'][0] if summary['by_value'] else {}
    onset = first.get('onset_independent_kmh', first.get('onset_up_kmh'))
    paths: dict[str, Path] = {}
    if not param_name:
        fig, _ = F.bifurcation_diagram(table.points, table.section, table.impacts, params,
                                       onset_kmh=onset)
        paths['bifurcation'] = F.save(fig, out / 'bifurcation')[0]
        fig, _ = F.loss_ratio_diagram(table.points, params, onset_kmh=onset)
        paths['loss_ratio'] = F.save(fig, out / 'loss_ratio')[0]
    else:
        fig, _ = F.stability_map(table.points, params, param_name)
        paths['stability_map'] = F.save(fig, out / 'stability_map')[0]
    return paths

"""``panto plot``: Figure-2 style plots (PNG and SVG) from a bag or a simulate result."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from panto_ros.commands.simulate import add_parameter_options, parameters_from
from panto_ros.core.parameters import ParameterError

KINDS = ('overview', '2a', '2b', '2c')


def _window(text: str) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in text.split(':'))
    except ValueError as err:
        raise argparse.ArgumentTypeError(f'{text!r}: expected START:END in seconds') from err
    if not a < b:
        raise argparse.ArgumentTypeError(f'{text!r}: START must be before END')
    return a, b


def main(argv: list[str]) -> int:
    """Entry point of ``panto plot``."""
    parser = argparse.ArgumentParser(
        prog='panto plot',
        description="Plots of the paper's Figure 2 kind from a bag (rosbag2 directory or "
                    '.mcap) or a `panto simulate` directory: (a) impacts dying out below the '
                    'critical speed, (b) impacts synchronised with the corrugation (short '
                    'time scale), (c) amplitude modulation (long time scale), and an overview '
                    'of the whole run. Displacements in mm relative to static, force in N.')
    parser.add_argument('source', type=Path, help='bag or simulate directory')
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    parser.add_argument('--kinds', default=','.join(KINDS),
                        help=f'comma-separated subset of {",".join(KINDS)} (default all)')
    for kind, what in (('2a', 'first 0.25 s if the run starts below the critical speed'),
                       ('2b', 'last 5 corrugation periods'),
                       ('2c', 'last 10 s at the final speed')):
        parser.add_argument(f'--window-{kind}', type=_window, default=None, metavar='A:B',
                            help=f'time window [s] of ({kind[1]}) (default: {what})')
    parser.add_argument('--use-stored-parameters', action=argparse.BooleanOptionalAction,
                        default=True, help='take the model parameters from the source when '
                        'it has them (default); otherwise from the options below')
    add_parameter_options(parser)
    args = parser.parse_args(argv)
    kinds = [k.strip() for k in args.kinds.split(',') if k.strip()]
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        print(f'panto plot: unknown kind(s) {bad}; choose from {list(KINDS)}', file=sys.stderr)
        return 2
    from panto_ros.analysis import figures as F
    from panto_ros.analysis.sources import SourceError, load_run, ramp_onset

    try:
        params = parameters_from(args)
        run = load_run(args.source, None if args.use_stored_parameters else params)
    except (ParameterError, SourceError) as err:
        print(f'panto plot: {err}', file=sys.stderr)
        return 2
    if not run.params_known and args.use_stored_parameters:
        run = dataclasses.replace(run, params=params)
        print('panto plot: the source stores no parameters; using the options '
              '(Table 1 defaults unless given)', file=sys.stderr)
    windows = F.auto_windows(run.states, run.params)
    for kind in ('2a', '2b', '2c'):
        given = getattr(args, f'window_{kind}')
        if given is not None:
            windows[kind] = given
    written: list[Path] = []
    if 'overview' in kinds:
        onset = ramp_onset(run)
        fig, _ = F.ramp_overview(run.states, run.impacts, run.params,
                                 onset_t_s=onset.t_s if onset else None,
                                 min_approach_mps=onset.min_approach_mps if onset else 1e-3,
                                 title=f'Run overview: {run.origin}')
        written += F.save(fig, args.out / 'overview')
    makers = {'2a': F.figure_2a, '2b': F.figure_2b, '2c': F.figure_2c}
    for kind in ('2a', '2b', '2c'):
        if kind not in kinds:
            continue
        if windows[kind] is None:
            print(f'panto plot: no default window for ({kind[1]}) in this run (it does not '
                  f'{"start below" if kind == "2a" else "end above"} the critical speed); '
                  f'give --window-{kind}', file=sys.stderr)
            continue
        fig, _ = makers[kind](run.states, run.impacts, run.params, windows[kind])
        written += F.save(fig, args.out / f'figure{kind}')
    for path in written:
        print(path)
    return 0

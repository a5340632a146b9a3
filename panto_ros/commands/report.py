"""``panto report``: a self-contained HTML report of runs (bags, simulate dirs) and sweeps."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from panto_ros.commands.simulate import add_parameter_options, parameters_from
from panto_ros.core.parameters import PantographParameters, ParameterError


def main(argv: list[str]) -> int:
    """Entry point of ``panto report``."""
    parser = argparse.ArgumentParser(
        prog='panto report',
        description='Self-contained HTML report (figures embedded): for each source, its '
                    'parameters, summary numbers (impacts, loss-of-contact ratio, onset '
                    'against the analytic critical speed) and figures. A source is a bag, a '
                    '`panto simulate` directory or a `panto sweep` directory.')
    parser.add_argument('sources', type=Path, nargs='+', help='bags, simulate or sweep dirs')
    parser.add_argument('--out', type=Path, required=True, help='HTML file to write')
    parser.add_argument('--title', default='panto_ros report')
    add_parameter_options(parser)
    args = parser.parse_args(argv)
    from panto_ros.analysis import report as R
    from panto_ros.analysis.sources import SourceError, load_run
    from panto_ros.analysis.sweep import read_tables

    try:
        params = parameters_from(args)
        sections = []
        for src in args.sources:
            if (src / 'points.csv').is_file():
                summary = json.loads((src / 'sweep.json').read_text())
                sweep_params = PantographParameters(**summary['parameters'])
                sections.append(R.sweep_section(read_tables(src), summary, sweep_params,
                                                f'Speed sweep: {src}'))
            else:
                run = load_run(src)
                if not run.params_known:
                    run = dataclasses.replace(run, params=params)
                sections.append(R.run_section(run, f'Run: {src}'))
    except (ParameterError, SourceError, OSError, ValueError, KeyError) as err:
        print(f'panto report: {err}', file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(R.render_html(args.title, sections))
    print(args.out)
    return 0

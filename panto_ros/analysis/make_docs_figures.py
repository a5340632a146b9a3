"""Regenerate the committed figures of README / docs/analysis.md from the current code.

``tools/run.sh python -m panto_ros.analysis.make_docs_figures`` (or ``make figures``)
writes to ``docs/figures/``:

* ``figure2a.png`` -- 10 km/h, first 0.25 s: impacts die out (paper Figure 2(a));
* ``figure2b.png`` -- 40 km/h, 10.0-10.1 s: one impact per corrugation period (2(b));
* ``figure2c.png`` -- 40 km/h, 0-10 s: slow amplitude modulation (2(c));
* ``bifurcation.png``, ``loss_ratio.png`` -- sweep 0-100 km/h, step 0.5 km/h, 10 s per
  point, independent + up + down branches;
* ``stability_map.png`` -- loss of contact over corrugation amplitude 0.05-0.5 mm and
  0-70 km/h (step 1 km/h, 10 s per point).

All on the Table 1 defaults (restitution: the core's default). PNG only (the SVGs of the
dense plots are megabytes); ``panto plot`` / ``panto sweep`` write both formats. About
a minute on two cores.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from panto_ros.analysis import figures as F
from panto_ros.analysis import sweep as S
from panto_ros.analysis.sources import from_result
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate
from panto_ros.core.units import kmh_to_mps

DOCS = Path(__file__).resolve().parents[2] / 'docs' / 'figures'


def main(argv: list[str] | None = None) -> int:
    """Write the figures; prints each path."""
    parser = argparse.ArgumentParser(prog='python -m panto_ros.analysis.make_docs_figures',
                                     description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=DOCS)
    parser.add_argument('--quick', action='store_true',
                        help='coarse sweeps (2 km/h, 4 s) for a try-out; do not commit those')
    parser.add_argument('--workers', type=int, default=None)
    args = parser.parse_args(argv)
    params = PantographParameters()
    written: list[Path] = []
    png = ('png',)
    low = from_result(simulate(params, kmh_to_mps(10.0), 1.0), 2e-4)
    fig, _ = F.figure_2a(low.states, low.impacts, params, (0.0, 0.25))
    written += F.save(fig, args.out / 'figure2a', formats=png)
    high = from_result(simulate(params, kmh_to_mps(40.0), 10.2), 2e-4)
    fig, _ = F.figure_2b(high.states, high.impacts, params, (10.0, 10.1))
    written += F.save(fig, args.out / 'figure2b', formats=png)
    fig, _ = F.figure_2c(high.states, high.impacts, params, (0.0, 10.0))
    written += F.save(fig, args.out / 'figure2c', formats=png)
    step, duration = (2.0, 4.0) if args.quick else (0.5, 10.0)
    settings = S.SweepSettings(duration, 0.5, 200)
    table = S.run_sweep(S.plan(S.speed_grid(0.0, 100.0, step), params), settings,
                        workers=args.workers, label='speed sweep')
    summary = S.summary(table, params, settings)
    onset = summary['by_value'][0]['onset_independent_kmh']
    fig, _ = F.bifurcation_diagram(table.points, table.section, table.impacts, params,
                                   onset_kmh=onset)
    written += F.save(fig, args.out / 'bifurcation', formats=png)
    fig, _ = F.loss_ratio_diagram(table.points, params, onset_kmh=onset)
    written += F.save(fig, args.out / 'loss_ratio', formats=png)
    amplitudes = [0.05e-3, 0.1e-3, 0.15e-3, 0.2e-3, 0.25e-3, 0.3e-3, 0.35e-3, 0.4e-3,
                  0.45e-3, 0.5e-3]
    chains = S.plan(S.speed_grid(0.0, 70.0, 2 * step), params, ['independent'],
                    'corrugation_amplitude_m', amplitudes)
    grid = S.run_sweep(chains, S.SweepSettings(duration, 0.5, 0), workers=args.workers,
                       label='stability map')
    fig, _ = F.stability_map(grid.points, params, 'corrugation_amplitude_m',
                             quantity='loss_of_contact_percent')
    written += F.save(fig, args.out / 'stability_map', formats=png)
    for path in written:
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())

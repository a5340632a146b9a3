"""Wall time of the speed sweep and its scaling from 1 to 2 workers (a benchmark, not a test).

The sweep of DESIGN.md section 6: 0-100 km/h at 0.5 km/h steps (201 speeds), 20 s
simulated per point at constant speed on the Table 1 defaults, settling half. Timed:

1. the independent branch (every point from rest) in this process (1 worker) and on a
   local process pool of 2 workers -- the scaling from 1 to 2;
2. the up + down continuation branches (two sequential chains of 201 points) on 2 workers;
3. the full default ``panto sweep`` (independent + up + down) on 2 workers.

Also reported: simulated seconds per wall second, and whether the
1- and 2-worker tables are identical. The machine is shared, so the load average before
and after is printed too; the numbers are only as good as the machine was quiet.

Run: ``tools/run.sh python bench/bench_sweep.py [--step-kmh 0.5] [--duration 20]``; the
output recorded in the repository is ``docs/bench_sweep.txt``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from panto_ros.analysis import sweep as S
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import mps_to_kmh


def timed(chains: list[S.Chain], settings: S.SweepSettings,
          workers: int) -> tuple[float, S.SweepTable]:
    """Wall time [s] and tables of one run of the chains."""
    start = time.perf_counter()
    table = S.run_sweep(chains, settings, workers=workers, progress=None)
    return time.perf_counter() - start, table


def main() -> None:
    """Run the benchmark and print the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--from-kmh', type=float, default=0.0)
    parser.add_argument('--to-kmh', type=float, default=100.0)
    parser.add_argument('--step-kmh', type=float, default=0.5)
    parser.add_argument('--duration', type=float, default=20.0)
    args = parser.parse_args()
    params = PantographParameters()
    speeds = S.speed_grid(args.from_kmh, args.to_kmh, args.step_kmh)
    settings = S.SweepSettings(args.duration, 0.5, 200)
    print('bench_sweep: speed sweep wall time and scaling (panto_ros.analysis.sweep)')
    print(f'machine: {platform.machine()}, {os.cpu_count()} cores, Python '
          f'{platform.python_version()}, load average before {os.getloadavg()[0]:.2f}')
    print(f'sweep: {speeds[0]:g}-{speeds[-1]:g} km/h step {args.step_kmh:g} km/h '
          f'({len(speeds)} speeds), {args.duration:g} s simulated per point, settling '
          f'{settings.settle_s:g} s, restitution {params.restitution:g}')
    print()
    independent = S.plan(speeds, params, ['independent'])
    sim_s = len(speeds) * args.duration
    t1, tab1 = timed(independent, settings, 1)
    t2, tab2 = timed(independent, settings, 2)
    same = S.same_tables(tab1, tab2)
    print('independent branch (every point from rest):')
    print(f'  1 worker  (in process) : {t1:7.2f} s wall, {sim_s / t1:7.0f} simulated s per s')
    print(f'  2 workers (processes)  : {t2:7.2f} s wall, {sim_s / t2:7.0f} simulated s per s')
    print(f'  speed-up 1 -> 2 workers: {t1 / t2:.2f}x (parallel efficiency '
          f'{100 * t1 / t2 / 2:.0f} %); tables identical: {same}')
    chains = S.plan(speeds, params, ['up', 'down'])
    tc, _ = timed(chains, settings, 2)
    print('up + down continuation branches (2 chains of '
          f'{len(speeds)} points, 2 workers): {tc:7.2f} s wall')
    full = S.plan(speeds, params)
    tf, tabf = timed(full, settings, 2)
    print(f'full default sweep (independent + up + down, {len(tabf.points)} points, '
          f'2 workers): {tf:7.2f} s wall')
    print()
    summary = S.summary(tabf, params, settings)['by_value'][0]
    crit = mps_to_kmh(critical_speeds(params).critical_speed_mps)
    print(f'analytic critical speed {crit:.3f} km/h; observed onset: independent '
          f'{summary["onset_independent_kmh"]} km/h (none at '
          f'{summary["onset_independent_below_kmh"]}), up {summary["onset_up_kmh"]}, down '
          f'{summary["onset_down_kmh"]} km/h; up/down differ at '
          f'{len(summary["coexistence_kmh"])} speeds')
    print(f'load average after {os.getloadavg()[0]:.2f}')


if __name__ == '__main__':
    main()

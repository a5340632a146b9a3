"""The main job (``make demo`` = ``python -m panto_ros.demo``).

1. The whole node suite (``bringup``: speed_command, simulator, contact_monitor, recorder
   in one process) runs the default scenario -- a ramp from standstill through the
   critical speed to 40 km/h over 20 s, then 40 km/h to 30 s, as fast as possible --
   recorded to a bag; then the 10 km/h scenario for 1 s, also recorded.
2. Plots of the paper's Figure 2 kind and a run overview are drawn from the bags.
3. A coarse speed sweep on the core (0-60 km/h, 0.5 km/h, 10 s per point, independent +
   up + down branches, all cores).
4. A self-contained HTML report of the bags and the sweep.
5. A summary: analytic critical speed against the onset observed in the ramp and in the
   sweep, impacts, loss-of-contact ratios, the monitor's own figures, and a check of the
   bag against the same scenario run on the core.

Outputs go to ``out/demo/`` (replaced on each run); every file written is listed at the
end. If the ROS part fails, the demo says so, analyses the scenario run on the core
instead (labelled as such), and exits with status 1.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from panto_ros.analysis import figures as F
from panto_ros.analysis import report as R
from panto_ros.analysis import sweep as S
from panto_ros.analysis.sources import (
    RunData,
    SourceError,
    from_result,
    load_bag,
    ramp_onset,
    summarise,
)
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate
from panto_ros.core.schedule import SpeedSchedule
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import mps_to_kmh

ROOT = Path(__file__).resolve().parents[1]
#: wall-time limit of one bringup run [s]
BRINGUP_TIMEOUT_S = 150.0


@dataclass(frozen=True)
class ScenarioRun:
    """What the demo needs of a scenario file: its schedule, duration and parameters."""

    path: Path
    name: str
    schedule: SpeedSchedule
    duration_s: float
    params: PantographParameters


def read_scenario(path: Path, duration_s: float | None = None) -> ScenarioRun:
    """The speed programme, duration [s] and model parameters of a bringup scenario file."""
    doc = yaml.safe_load(path.read_text(encoding='utf-8')) or {}
    sim = doc.get('simulator') or {}
    speed = doc.get('speed') or {}
    names = set(PantographParameters().as_dict())
    params = PantographParameters(**{k: float(v) for k, v in sim.items() if k in names})
    if 'schedule' in speed:
        schedule = SpeedSchedule.from_entries(speed['schedule'],
                                              float(speed.get('initial_speed_kmh', 0.0)))
    else:
        kmh = float(speed.get('speed_kmh', sim.get('initial_speed_kmh', 0.0)))
        schedule = SpeedSchedule.from_entries([], kmh)
    return ScenarioRun(path, str(doc.get('name', path.stem)), schedule,
                       float(duration_s if duration_s is not None else sim['duration_s']),
                       params)


def run_bringup(scenario: Path, bag: Path, log: Path, extra: list[str]) -> tuple[int, str]:
    """Run the node suite as a subprocess, recording to ``bag``; (exit code, its stdout)."""
    cmd = [sys.executable, '-m', 'panto_ros.nodes.bringup', '--scenario', str(scenario),
           '--record', str(bag), *extra]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=BRINGUP_TIMEOUT_S,
                              cwd=ROOT, env=dict(os.environ), check=False)
    except subprocess.TimeoutExpired as err:
        log.write_text(f'$ {" ".join(cmd)}\ntimed out after {BRINGUP_TIMEOUT_S:g} s\n'
                       f'{err.stdout or ""}{err.stderr or ""}')
        return 124, ''
    log.write_text(f'$ {" ".join(cmd)}\nexit {proc.returncode}\n--- stdout\n{proc.stdout}'
                   f'--- stderr\n{proc.stderr}')
    return proc.returncode, proc.stdout


def obtain_run(scenario: ScenarioRun, out: Path, tag: str, extra: list[str],
               notes: list[str]) -> tuple[RunData, bool]:
    """The scenario's run from a bag of the node suite, else from the core (flagged)."""
    bag = out / f'bag_{tag}'
    code, stdout = run_bringup(scenario.path, bag, out / f'bringup_{tag}.log', extra)
    if code == 0:
        try:
            run = load_bag(bag, scenario.params)
            if len(run.states['t_s']):
                print(f'[{tag}] node suite (bringup) output:')
                print('    ' + stdout.strip().replace('\n', '\n    '))
                return run, True
            notes.append(f'{bag}: no /panto/state messages')
        except SourceError as err:
            notes.append(f'{bag}: {err}')
    notes.append(f'bringup of {scenario.path.name} failed (exit {code}, log '
                 f'{out / f"bringup_{tag}.log"}); the {tag} analysis below uses the same '
                 'scenario run on the core simulator, NOT the ROS node suite')
    print(f'[{tag}] WARNING: {notes[-1]}')
    result = simulate(scenario.params, scenario.schedule, scenario.duration_s)
    return from_result(result, 1e-3, f'core simulation of {scenario.path.name}'), False


def main(argv: list[str] | None = None) -> int:
    """Run the demo; 0 if every part ran (ROS included), 1 otherwise."""
    parser = argparse.ArgumentParser(prog='python -m panto_ros.demo',
                                     description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo')
    parser.add_argument('--sweep-step-kmh', type=float, default=0.5)
    parser.add_argument('--sweep-duration', type=float, default=10.0)
    parser.add_argument('--executor', choices=['events', 'single'], default=None,
                        help="bringup's executor (default: the scenario's)")
    args = parser.parse_args(argv)
    start = time.monotonic()
    out: Path = args.out
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    notes: list[str] = []
    scen_dir = ROOT / 'scenarios'
    missing = [p for p in (scen_dir / 'default.yaml', scen_dir / 'steady_10kmh.yaml')
               if not p.is_file()]
    if missing:
        print(f'demo: scenario file(s) missing: {", ".join(map(str, missing))}',
              file=sys.stderr)
        return 1
    ramp = read_scenario(scen_dir / 'default.yaml')
    low = read_scenario(scen_dir / 'steady_10kmh.yaml', duration_s=1.0)
    params = ramp.params
    (out / 'parameters.json').write_text(json.dumps(
        {'parameters': params.as_dict(), 'scenario': str(ramp.path)}, indent=2) + '\n')
    written: dict[str, Path] = {'parameters': out / 'parameters.json'}

    print(f'== 1. node suite on {ramp.path.relative_to(ROOT)} (recorded)')
    executor = ['--executor', args.executor] if args.executor else []
    ramp_run, ramp_ros = obtain_run(ramp, out, 'default', executor, notes)
    low_run, low_ros = obtain_run(low, out, 'steady_10kmh',
                                  ['--real-time-factor', '0', '--duration', '1', *executor],
                                  notes)
    for tag, ok in (('default', ramp_ros), ('steady_10kmh', low_ros)):
        for name in (f'bag_{tag}', f'bringup_{tag}.log'):
            if (out / name).exists() and (ok or name.endswith('.log')):
                written[name] = out / name
    reference = simulate(params, ramp.schedule, ramp.duration_s)

    print('== 2. plots from the bags' if ramp_ros and low_ros else
          '== 2. plots (from the core runs where the node suite failed)')
    plots = out / 'plots'
    onset = ramp_onset(ramp_run)
    fig, _ = F.ramp_overview(ramp_run.states, ramp_run.impacts, params,
                             onset_t_s=onset.t_s if onset else None,
                             min_approach_mps=onset.min_approach_mps if onset else 1e-3,
                             title=f'{ramp.name}: {ramp_run.origin}')
    written['overview'] = F.save(fig, plots / 'overview')[0]
    fig, _ = F.figure_2a(low_run.states, low_run.impacts, params, (0.0, 0.25))
    written['figure2a'] = F.save(fig, plots / 'figure2a')[0]
    windows = F.auto_windows(ramp_run.states, params)
    for kind, maker in (('2b', F.figure_2b), ('2c', F.figure_2c)):
        if windows[kind] is not None:
            fig, _ = maker(ramp_run.states, ramp_run.impacts, params, windows[kind])
            written[f'figure{kind}'] = F.save(fig, plots / f'figure{kind}')[0]

    print(f'== 3. coarse speed sweep on the core (0-60 km/h, {args.sweep_step_kmh:g} km/h, '
          f'{args.sweep_duration:g} s per point)')
    settings = S.SweepSettings(args.sweep_duration, 0.5, 200)
    speeds = S.speed_grid(0.0, 60.0, args.sweep_step_kmh)
    t_sweep = time.monotonic()
    table = S.run_sweep(S.plan(speeds, params), settings, label='sweep')
    sweep_wall = time.monotonic() - t_sweep
    sweep_dir = out / 'sweep'
    written.update({f'sweep_{k}': v for k, v in S.write_tables(table, sweep_dir).items()})
    summary = S.summary(table, params, settings)
    (sweep_dir / 'sweep.json').write_text(json.dumps(
        {**summary, 'wall_time_s': sweep_wall}, indent=2, default=str) + '\n')
    written['sweep_summary'] = sweep_dir / 'sweep.json'
    by = summary['by_value'][0]
    fig, _ = F.bifurcation_diagram(table.points, table.section, table.impacts, params,
                                   onset_kmh=by['onset_independent_kmh'])
    written['bifurcation'] = F.save(fig, sweep_dir / 'bifurcation')[0]
    fig, _ = F.loss_ratio_diagram(table.points, params, onset_kmh=by['onset_independent_kmh'])
    written['loss_ratio'] = F.save(fig, sweep_dir / 'loss_ratio')[0]

    print('== 4. report')
    sections = [R.run_section(ramp_run, f'Default scenario ({ramp_run.origin})'),
                R.run_section(low_run, f'10 km/h scenario ({low_run.origin})'),
                R.sweep_section(table, summary, params, 'Coarse speed sweep (core)')]
    report = out / 'report.html'
    report.write_text(R.render_html('panto_ros demo report', sections,
                                    ' / '.join(notes)))
    written['report'] = report

    print_summary(ramp_run, ramp_ros, reference, params, by, args.sweep_step_kmh, notes)
    print('\nfiles:')
    for kind, path in written.items():
        print(f'  {kind:<22} {_rel(path)}')
    for extra in sorted(plots.glob('*.svg')) + sorted(sweep_dir.glob('*.svg')):
        print(f'  {"(svg)":<22} {_rel(extra)}')
    ok = ramp_ros and low_ros
    print(f'\ndemo {"complete" if ok else "INCOMPLETE (see the warnings above)"} in '
          f'{time.monotonic() - start:.1f} s wall')
    return 0 if ok else 1


def print_summary(run: RunData, from_ros: bool, reference: Any, params: PantographParameters,
                  sweep_entry: dict[str, Any], step_kmh: float, notes: list[str]) -> None:
    """The closing summary: every number printed here was computed in this run."""
    crit = mps_to_kmh(critical_speeds(params).critical_speed_mps)
    onset = ramp_onset(run)
    whole = summarise(run)
    hold = summarise(run, final_hold_start_s(run), run.t_end_s)
    src = 'bag of the node suite' if from_ros else 'core simulation (ROS part failed)'
    print('\n== summary')
    print(f'source of the ramp analysis: {src}: {run.origin}')
    print(f'analytic critical speed (steady state, A = 0):     {crit:8.3f} km/h')
    if onset is not None:
        print(f'observed onset of persistent impacts in the ramp:  '
              f'{mps_to_kmh(onset.speed_mps):8.3f} km/h at t = {onset.t_s:.3f} s '
              f'(impacts >= {onset.min_approach_mps * 1e3:g} mm/s, no pause >= '
              f'{onset.quiet_s:g} s to the end)')
    else:
        print('observed onset of persistent impacts in the ramp:  none (impacts do not last)')
    o, lo = sweep_entry['onset_independent_kmh'], sweep_entry['onset_independent_below_kmh']
    print(f'sweep (core, from rest, step {step_kmh:g} km/h):      onset {o} km/h, none at '
          f'{lo} km/h; up {sweep_entry["onset_up_kmh"]}, down {sweep_entry["onset_down_kmh"]}'
          f' km/h; up/down differ at {sweep_entry["coexistence_kmh"] or "no"} km/h')
    v_hold = float(run.states['speed_mps'][-1])
    print(f'impacts in the run: {whole.n_impacts} ({hold.n_impacts} in the final hold at '
          f'{mps_to_kmh(v_hold):g} km/h, {hold.t_start_s:g}-{hold.t_end_s:g} s: '
          f'{hold.impact_rate_hz:.1f}/s against a corrugation frequency of '
          f'{v_hold / params.corrugation_wavelength_m:.1f} Hz); max approach velocity '
          f'{whole.max_approach_velocity_mps:.3f} m/s')
    print(f'loss-of-contact ratio: whole run {whole.loss_of_contact_percent:.2f} % '
          f'(arcs >= 5 ms: {whole.arcing_percent:.2f} %), final hold '
          f'{hold.loss_of_contact_percent:.2f} % (arcs {hold.arcing_percent:.2f} %)')
    stats = run.extra.get('last_contact_stats')
    if stats:
        print(f'contact monitor, last window ({stats.get("window_s", 0):g} s): loss of contact '
              f'{stats.get("loss_of_contact_percent", float("nan")):.2f} %, arcing '
              f'{stats.get("arcing_percent", float("nan")):.2f} %, '
              f'{stats.get("impact_rate_hz", float("nan")):.1f} impacts/s, Fm '
              f'{stats.get("mean_force_n", float("nan")):.1f} N')
    if from_ros:
        n_ref = len(reference.impacts)
        print(f'check against the core run of the same scenario: {n_ref} impacts '
              f'({"same" if n_ref == whole.n_impacts else "DIFFERENT"} count as the bag)')
    for note in notes:
        print(f'note: {note}')


def _rel(path: Path) -> Path:
    return path.relative_to(ROOT) if path.is_relative_to(ROOT) else path


def final_hold_start_s(run: RunData) -> float:
    """Start [s] of the last stretch of constant speed in a run."""
    t, v = run.states['t_s'], run.states['speed_mps']
    changed = (v != v[-1]).nonzero()[0]
    return float(t[changed[-1] + 1]) if changed.size else float(t[0])


if __name__ == '__main__':
    sys.exit(main())

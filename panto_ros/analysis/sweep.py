"""Speed sweeps on the core simulator: one point -> one record, chains, executors, tables.

A sweep is a list of :class:`Chain` s. A chain runs speeds in order; its ``branch`` says how
each point starts:

* ``independent``: every point from the static state at rest (a chain of one point, so
  they all run in parallel);
* ``up`` / ``down``: continuation -- each point starts from the final state of the previous
  (ascending / descending speeds), which exposes coexisting responses (hysteresis).

Each point simulates ``duration_s`` at a constant speed; everything after the settling
time ``settle_fraction * duration_s`` counts as settled. *Persistent impacts* at a speed =
at least one impact in the settled part. Per point the sweep keeps a record (impact rate,
impacts per corrugation period, loss-of-contact ratio over all losses and over arcs >= 5
ms, approach velocities, Poincare-section gap statistics, final state), the Poincare
section (gap, strip velocity and body displacement once per corrugation period at a fixed
corrugation phase, stroboscopic, after settling) and the settled impacts' approach
velocities (both capped to the last ``max_points`` of each point).

Chains run inline (1 worker), on a local process pool (``workers`` processes, default all
cores), or on a Dask distributed cluster (``scheduler`` address). The core is
deterministic, so all three give the same tables.
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import ARC_MIN_DURATION_S, simulate
from panto_ros.core.simulator import InitialState
from panto_ros.core.theory import critical_speeds
from panto_ros.core.units import kmh_to_mps, mps_to_kmh

BRANCHES = ('independent', 'up', 'down')
Row = dict[str, Any]

#: points.csv columns -> type ('f' float, 'i' int, 'b' bool, 's' text)
POINT_COLUMNS: dict[str, str] = {
    'branch': 's', 'param_name': 's', 'param_value': 'f', 'step': 'i', 'speed_kmh': 'f',
    'duration_s': 'f', 'settle_s': 'f', 'n_impacts': 'i', 'n_impacts_settled': 'i',
    'persistent': 'b', 'impact_rate_hz': 'f', 'impacts_per_period': 'f',
    'loss_of_contact_percent': 'f', 'arcing_percent': 'f', 'n_losses_settled': 'i',
    'max_approach_velocity_mps': 'f', 'mean_approach_velocity_mps': 'f',
    'section_gap_min_mm': 'f', 'section_gap_max_mm': 'f', 'final_in_contact': 'b',
    'final_strip_displacement_m': 'f', 'final_strip_velocity_mps': 'f',
    'final_body_displacement_m': 'f', 'final_body_velocity_mps': 'f',
    'final_corrugation_phase_rad': 'f',
}
SECTION_COLUMNS: dict[str, str] = {
    'branch': 's', 'param_name': 's', 'param_value': 'f', 'speed_kmh': 'f', 't_s': 'f',
    'gap_mm': 'f', 'strip_velocity_mps': 'f', 'body_displacement_mm': 'f'}
IMPACT_COLUMNS: dict[str, str] = {
    'branch': 's', 'param_name': 's', 'param_value': 'f', 'speed_kmh': 'f', 't_s': 'f',
    'approach_velocity_mps': 'f'}


@dataclass(frozen=True, slots=True)
class SweepSettings:
    """How each point is run: simulated time [s], settling fraction, points kept, and the
    corrugation phase [rad] of the stroboscopic Poincare section (default pi: mid-period,
    where the strip is in flight in the impacting responses; at phase 0 it is often back in
    contact after the impacts, so the gap there is 0 and says little)."""

    duration_s: float = 20.0
    settle_fraction: float = 0.5
    max_points: int = 200
    section_phase_rad: float = math.pi

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ValueError(f'duration_s = {self.duration_s!r} must be finite and > 0')
        if not 0.0 <= self.settle_fraction < 1.0:
            raise ValueError(f'settle_fraction = {self.settle_fraction!r} must be in [0, 1)')
        if self.max_points < 0:
            raise ValueError(f'max_points = {self.max_points!r} must be >= 0')

    @property
    def settle_s(self) -> float:
        """Settling time [s]."""
        return self.settle_fraction * self.duration_s


@dataclass(frozen=True, slots=True)
class Chain:
    """Speeds [km/h] run in order on one parameter set; see the module docstring."""

    branch: str
    speeds_kmh: tuple[float, ...]
    params: PantographParameters
    param_name: str = ''
    param_value: float = math.nan


@dataclass(slots=True)
class PointResult:
    """One point: its record and its rows of the section and impact tables."""

    record: Row
    section: list[Row]
    impacts: list[Row]


@dataclass
class SweepTable:
    """The three tables of a sweep (rows in chain order, then point order)."""

    points: list[Row] = field(default_factory=list)
    section: list[Row] = field(default_factory=list)
    impacts: list[Row] = field(default_factory=list)

    def extend(self, results: Iterable[PointResult]) -> None:
        """Append the rows of some point results."""
        for res in results:
            self.points.append(res.record)
            self.section += res.section
            self.impacts += res.impacts


def speed_grid(start_kmh: float, stop_kmh: float, step_kmh: float) -> tuple[float, ...]:
    """start, start + step, ... up to stop inclusive [km/h], rounded to 1e-9 km/h."""
    if not (step_kmh > 0.0 and math.isfinite(step_kmh)):
        raise ValueError(f'step {step_kmh!r} km/h must be finite and > 0')
    if not (0.0 <= start_kmh <= stop_kmh and math.isfinite(stop_kmh)):
        raise ValueError(f'need 0 <= start ({start_kmh!r}) <= stop ({stop_kmh!r}) km/h')
    n = int(math.floor((stop_kmh - start_kmh) / step_kmh + 1e-9))
    return tuple(round(start_kmh + k * step_kmh, 9) for k in range(n + 1))


def final_state(result: Any) -> InitialState:
    """The state at the end of a run, as the initial state of the next (continuation)."""
    st = result.sample([result.duration_s])
    return InitialState(float(st.strip_displacement_m[0]), float(st.strip_velocity_mps[0]),
                        float(st.body_displacement_m[0]), float(st.body_velocity_mps[0]),
                        float(st.corrugation_phase_rad[0]))


def section_times_s(speed_mps: float, wavelength_m: float, phase0_rad: float, t_from_s: float,
                    t_to_s: float, section_phase_rad: float = 0.0) -> np.ndarray:
    """Times [s] in [t_from, t_to] where the corrugation phase, starting at phase0 [rad] at
    t = 0 at constant speed, equals section_phase mod 2 pi. At rest: just t_to."""
    if speed_mps <= 0.0:
        return np.array([t_to_s])
    rate = 2.0 * math.pi * speed_mps / wavelength_m
    offset = phase0_rad - section_phase_rad
    k0 = math.ceil((offset + rate * t_from_s) / (2.0 * math.pi) - 1e-12)
    k1 = math.floor((offset + rate * t_to_s) / (2.0 * math.pi) + 1e-12)
    k = np.arange(k0, k1 + 1, dtype=float)
    return np.clip((2.0 * math.pi * k - offset) / rate, t_from_s, t_to_s)


def run_point(params: PantographParameters, speed_kmh: float, settings: SweepSettings,
              initial: InitialState | None = None, *, branch: str = 'independent',
              param_name: str = '', param_value: float = math.nan,
              step: int = 0) -> tuple[PointResult, InitialState]:
    """Simulate one speed [km/h] and reduce it to rows; also returns the final state."""
    v = kmh_to_mps(speed_kmh)
    T, settle = settings.duration_s, settings.settle_s
    result = simulate(params, v, T, initial)
    span = T - settle
    t_imp = np.array([i.t_s for i in result.impacts])
    u_imp = np.array([i.approach_velocity_mps for i in result.impacts])
    late = t_imp >= settle if t_imp.size else np.zeros(0, dtype=bool)
    losses = np.array(result.contact_losses(), dtype=float).reshape(-1, 2)
    lo, hi = np.clip(losses[:, 0], settle, T), np.clip(losses[:, 1], settle, T)
    dur = hi - lo
    inside = dur > 0.0
    arcs = inside & (losses[:, 1] - losses[:, 0] >= ARC_MIN_DURATION_S)
    phase0 = initial.corrugation_phase_rad if initial is not None else 0.0
    ts = section_times_s(v, params.corrugation_wavelength_m, phase0, settle, T,
                         settings.section_phase_rad)
    ts = ts[-settings.max_points:] if settings.max_points else ts[:0]
    st = result.sample(ts)
    body0 = params.suspension_preload_m
    rate = float(late.sum()) / span if span > 0 else 0.0
    freq = v / params.corrugation_wavelength_m
    end = final_state(result)
    gaps_mm = st.gap_m * 1e3
    key = {'branch': branch, 'param_name': param_name, 'param_value': float(param_value)}
    record: Row = {
        **key, 'step': step, 'speed_kmh': float(speed_kmh), 'duration_s': T,
        'settle_s': settle, 'n_impacts': int(t_imp.size), 'n_impacts_settled': int(late.sum()),
        'persistent': bool(late.any()), 'impact_rate_hz': rate,
        'impacts_per_period': rate / freq if freq > 0 else 0.0,
        'loss_of_contact_percent': 100.0 * float(dur[inside].sum()) / span if span else 0.0,
        'arcing_percent': 100.0 * float(dur[arcs].sum()) / span if span else 0.0,
        'n_losses_settled': int(inside.sum()),
        'max_approach_velocity_mps': float(u_imp[late].max()) if late.any() else 0.0,
        'mean_approach_velocity_mps': float(u_imp[late].mean()) if late.any() else 0.0,
        'section_gap_min_mm': float(gaps_mm.min()) if gaps_mm.size else 0.0,
        'section_gap_max_mm': float(gaps_mm.max()) if gaps_mm.size else 0.0,
        'final_in_contact': bool(result.final_in_contact),
        'final_strip_displacement_m': end.strip_displacement_m,
        'final_strip_velocity_mps': end.strip_velocity_mps,
        'final_body_displacement_m': end.body_displacement_m,
        'final_body_velocity_mps': end.body_velocity_mps,
        'final_corrugation_phase_rad': end.corrugation_phase_rad,
    }
    section = [{**key, 'speed_kmh': float(speed_kmh), 't_s': float(t), 'gap_mm': float(g),
                'strip_velocity_mps': float(sv), 'body_displacement_mm': float((xb - body0) * 1e3)}
               for t, g, sv, xb in zip(ts, gaps_mm, st.strip_velocity_mps, st.body_displacement_m)]
    keep = np.flatnonzero(late)
    keep = keep[-settings.max_points:] if settings.max_points else keep[:0]
    impacts = [{**key, 'speed_kmh': float(speed_kmh), 't_s': float(t_imp[i]),
                'approach_velocity_mps': float(u_imp[i])} for i in keep]
    return PointResult(record, section, impacts), end


def run_chain(chain: Chain, settings: SweepSettings) -> list[PointResult]:
    """Run a chain's speeds in order, continuing from each final state unless independent."""
    out: list[PointResult] = []
    state: InitialState | None = None
    for step, speed in enumerate(chain.speeds_kmh):
        res, end = run_point(chain.params, speed, settings,
                             None if chain.branch == 'independent' else state,
                             branch=chain.branch, param_name=chain.param_name,
                             param_value=chain.param_value, step=step)
        out.append(res)
        state = end
    return out


def plan(speeds_kmh: Sequence[float], params: PantographParameters,
         branches: Sequence[str] = BRANCHES, param_name: str = '',
         param_values: Sequence[float] = ()) -> list[Chain]:
    """The chains of a sweep over speeds, for one parameter set or over ``param_values``."""
    unknown = [b for b in branches if b not in BRANCHES]
    if unknown:
        raise ValueError(f'unknown branch(es) {unknown}; choose from {list(BRANCHES)}')
    speeds = tuple(sorted(float(v) for v in speeds_kmh))
    if param_name:
        sets = [(float(v), params.replace(**{param_name: float(v)})) for v in param_values]
    else:
        sets = [(math.nan, params)]
    chains: list[Chain] = []
    for value, p in sets:
        for b in branches:
            if b == 'independent':
                chains += [Chain(b, (s,), p, param_name, value) for s in speeds]
            else:
                chains.append(Chain(b, speeds if b == 'up' else speeds[::-1], p, param_name,
                                    value))
    return chains


class Progress:
    """A progress bar of points done on a stream (stderr): redrawn in place on a terminal,
    otherwise one line per 10 %."""

    def __init__(self, total: int, stream: IO[str] | None = None, label: str = 'sweep') -> None:
        self.total, self.done, self.label = total, 0, label
        self.stream = stream
        self.start = time.monotonic()
        self._tty = bool(stream is not None and getattr(stream, 'isatty', lambda: False)())
        self._next_decile = 1

    def update(self, n: int) -> None:
        """Count n more points done and redraw."""
        self.done += n
        if self.stream is None:
            return
        frac = self.done / self.total if self.total else 1.0
        if not self._tty and frac * 10 < self._next_decile and self.done < self.total:
            return
        self._next_decile = int(frac * 10) + 1
        elapsed = time.monotonic() - self.start
        eta = elapsed / frac - elapsed if frac > 0 else math.inf
        bar = '#' * int(30 * frac) + '-' * (30 - int(30 * frac))
        text = (f'{self.label} [{bar}] {self.done}/{self.total} points, {elapsed:6.1f} s'
                f' elapsed, ~{eta:5.1f} s left')
        self.stream.write(('\r' + text) if self._tty else text + '\n')
        if self._tty and self.done >= self.total:
            self.stream.write('\n')
        self.stream.flush()


def _order(chains: Sequence[Chain]) -> list[int]:
    """Submit long chains first (better packing on few workers)."""
    return sorted(range(len(chains)), key=lambda i: -len(chains[i].speeds_kmh))


def run_sweep(chains: Sequence[Chain], settings: SweepSettings, *, workers: int | None = None,
              scheduler: str | None = None, progress: IO[str] | None = sys.stderr,
              label: str = 'sweep') -> SweepTable:
    """Run chains inline (workers == 1), on a local process pool, or on a Dask cluster.

    Args:
        chains: From :func:`plan`.
        settings: How each point runs.
        workers: Local processes (default: all cores); ignored with ``scheduler``.
        scheduler: Address of a Dask distributed scheduler (``tcp://host:8786``).
        progress: Stream for the progress bar (None: silent).
        label: Text in front of the bar.

    Returns:
        The tables, rows in chain order whatever the completion order.
    """
    bar = Progress(sum(len(c.speeds_kmh) for c in chains), progress, label)
    results: list[list[PointResult] | None] = [None] * len(chains)

    def done(i: int, res: list[PointResult]) -> None:
        results[i] = res
        bar.update(len(res))

    if scheduler is not None:
        _run_dask(chains, settings, scheduler, done)
    else:
        n = workers or os.cpu_count() or 1
        if n <= 1 or len(chains) <= 1:
            for i in _order(chains):
                done(i, run_chain(chains[i], settings))
        else:
            _run_pool(chains, settings, n, done)
    table = SweepTable()
    for res in results:
        table.extend(res or [])
    return table


def _run_pool(chains: Sequence[Chain], settings: SweepSettings, workers: int,
              done: Callable[[int, list[PointResult]], None]) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # fork: workers inherit the loaded core, and callers' scripts need no __main__ guard
    # (spawn would re-import them); nothing here runs threads before the fork
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context('fork' if 'fork' in methods else 'spawn')
    with ProcessPoolExecutor(max_workers=min(workers, len(chains)), mp_context=ctx) as pool:
        futures = {pool.submit(run_chain, chains[i], settings): i for i in _order(chains)}
        for fut in as_completed(futures):
            done(futures[fut], fut.result())


def _run_dask(chains: Sequence[Chain], settings: SweepSettings, scheduler: str,
              done: Callable[[int, list[PointResult]], None]) -> None:
    from distributed import Client, as_completed

    with Client(scheduler, set_as_default=False) as client:
        index: dict[str, int] = {}
        futures = []
        for i in _order(chains):
            fut = client.submit(run_chain, chains[i], settings, pure=False, key=f'chain-{i}')
            index[fut.key] = i
            futures.append(fut)
        for fut in as_completed(futures, loop=client.loop):
            done(index[fut.key], fut.result())
            fut.release()


@dataclass(frozen=True, slots=True)
class Onset:
    """Observed onset of persistent impacts in a sweep [km/h].

    ``speed_kmh``: the lowest swept speed from which every higher swept speed shows
    persistent impacts (None if the highest does not); ``below_kmh``: the swept speed just
    below it (None if it is the lowest), so the true onset lies in (below, speed].
    """

    speed_kmh: float | None
    below_kmh: float | None

    def brackets(self, speed_kmh: float) -> bool:
        """Whether the given speed [km/h] lies in (below_kmh, speed_kmh]."""
        if self.speed_kmh is None:
            return False
        low = -math.inf if self.below_kmh is None else self.below_kmh
        return low < speed_kmh <= self.speed_kmh


def onset(points: Sequence[Mapping[str, Any]], branch: str = 'independent',
          param_value: float | None = None) -> Onset:
    """Observed onset on one branch (and one value of the second parameter)."""
    rows = [r for r in points if r['branch'] == branch and (
        param_value is None or _same(float(r['param_value']), param_value))]
    rows.sort(key=lambda r: float(r['speed_kmh']))
    if not rows or not rows[-1]['persistent']:
        return Onset(None, None)
    k = len(rows) - 1
    while k > 0 and rows[k - 1]['persistent']:
        k -= 1
    below = float(rows[k - 1]['speed_kmh']) if k > 0 else None
    return Onset(float(rows[k]['speed_kmh']), below)


def param_values(points: Sequence[Mapping[str, Any]]) -> list[float]:
    """The distinct second-parameter values of a sweep, sorted (NaN = none, once)."""
    values = {float(r['param_value']) for r in points if not math.isnan(float(r['param_value']))}
    nan = any(math.isnan(float(r['param_value'])) for r in points)
    return sorted(values) + ([math.nan] if nan else [])


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def coexistence_kmh(points: Sequence[Mapping[str, Any]],
                    param_value: float | None = None) -> list[float]:
    """Speeds [km/h] where the up- and down-sweeps disagree on persistent impacts."""
    up = {float(r['speed_kmh']): bool(r['persistent']) for r in points
          if r['branch'] == 'up' and (param_value is None
                                      or _same(float(r['param_value']), param_value))}
    down = {float(r['speed_kmh']): bool(r['persistent']) for r in points
            if r['branch'] == 'down' and (param_value is None
                                          or _same(float(r['param_value']), param_value))}
    return sorted(v for v in up.keys() & down.keys() if up[v] != down[v])


def summary(table: SweepTable, params: PantographParameters, settings: SweepSettings,
            param_name: str = '') -> dict[str, Any]:
    """Analytic critical speed and observed onsets per branch (and parameter value)."""
    values = param_values(table.points)
    out: list[dict[str, Any]] = []
    for value in values:
        p = params.replace(**{param_name: value}) if param_name else params
        crit = mps_to_kmh(critical_speeds(p).critical_speed_mps)
        entry: dict[str, Any] = {'param_value': None if math.isnan(value) else value,
                                 'critical_speed_kmh': crit if math.isfinite(crit) else None}
        for b in BRANCHES:
            if any(r['branch'] == b for r in table.points):
                o = onset(table.points, b, value)
                entry[f'onset_{b}_kmh'] = o.speed_kmh
                entry[f'onset_{b}_below_kmh'] = o.below_kmh
                entry[f'onset_{b}_brackets_critical'] = o.brackets(crit)
        entry['coexistence_kmh'] = coexistence_kmh(table.points, value)
        out.append(entry)
    return {'param_name': param_name or None, 'duration_s': settings.duration_s,
            'settle_s': settings.settle_s, 'n_points': len(table.points),
            'parameters': params.as_dict(), 'by_value': out}


def _fmt(value: Any, kind: str) -> str:
    if kind == 'b':
        return '1' if value else '0'
    if kind == 'f':
        return repr(float(value))
    return str(value)


def _parse(text: str, kind: str) -> Any:
    if kind == 'b':
        return text == '1'
    if kind == 'i':
        return int(text)
    if kind == 'f':
        return float(text)
    return text


def csv_text(rows: Sequence[Mapping[str, Any]], columns: Mapping[str, str]) -> str:
    """Rows as CSV text with the given columns (floats as repr: exact round trip)."""
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(columns)
    for r in rows:
        writer.writerow([_fmt(r[c], k) for c, k in columns.items()])
    return buf.getvalue()


def same_tables(a: SweepTable, b: SweepTable) -> bool:
    """Whether two sweeps wrote the same CSV text (NaN equals NaN, floats bit for bit)."""
    return all(csv_text(getattr(a, name), cols) == csv_text(getattr(b, name), cols)
               for name, cols in (('points', POINT_COLUMNS), ('section', SECTION_COLUMNS),
                                  ('impacts', IMPACT_COLUMNS)))


def write_table(rows: Sequence[Mapping[str, Any]], columns: Mapping[str, str], path: Path) -> Path:
    """Write rows as CSV with the given columns (floats as repr: exact round trip)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(csv_text(rows, columns), newline='')
    return path


def read_table(path: Path, columns: Mapping[str, str]) -> list[Row]:
    """Read a CSV written by :func:`write_table` back into typed rows."""
    with path.open(newline='') as fh:
        reader = csv.DictReader(fh)
        return [{c: _parse(r[c], columns.get(c, 's')) for c in reader.fieldnames or ()}
                for r in reader]


def write_tables(table: SweepTable, out_dir: Path) -> dict[str, Path]:
    """points.csv, section.csv, impacts.csv (and .parquet copies if pyarrow is installed)."""
    paths = {
        'points': write_table(table.points, POINT_COLUMNS, out_dir / 'points.csv'),
        'section': write_table(table.section, SECTION_COLUMNS, out_dir / 'section.csv'),
        'impacts': write_table(table.impacts, IMPACT_COLUMNS, out_dir / 'impacts.csv'),
    }
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return paths
    for name, rows, cols in (('points', table.points, POINT_COLUMNS),
                             ('section', table.section, SECTION_COLUMNS),
                             ('impacts', table.impacts, IMPACT_COLUMNS)):
        pq.write_table(pa.table({c: [r[c] for r in rows] for c in cols}),
                       out_dir / f'{name}.parquet')
        paths[f'{name}_parquet'] = out_dir / f'{name}.parquet'
    return paths


def read_tables(out_dir: Path) -> SweepTable:
    """Read the CSV tables of a sweep directory."""
    return SweepTable(read_table(out_dir / 'points.csv', POINT_COLUMNS),
                      read_table(out_dir / 'section.csv', SECTION_COLUMNS),
                      read_table(out_dir / 'impacts.csv', IMPACT_COLUMNS))

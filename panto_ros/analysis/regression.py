"""Bag-based regression: compare a run's bag with a golden bag, as readable differences.

``compare_bags(golden, candidate)`` returns one line per difference (empty: the runs
agree within ``Tolerances``). It compares what a regression must pin down:

* the impacts on ``/panto/impact``: count, then time, approach velocity and strip
  velocities of each, in order;
* the sampled states on ``/panto/state``: sequence numbers and stamps, then every
  physical field (max abs difference per field, with where it occurs);
* the monitor's outputs: ``/panto/contact_loss`` events (start, end, impacts, max gap)
  and ``/panto/contact_stats`` (force statistics, loss and arcing percentages, rates).

The simulation is deterministic, so runs of the same code on one machine agree bit for
bit; the default tolerances leave room for last-bit differences (a stamp's nanosecond
flipping, a vectorised libm elsewhere) and are far below any physical change (a 1 %
change of one parameter moves impacts by milliseconds).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from panto_ros.analysis.sources import IMPACT_TOPIC as IMPACT
from panto_ros.analysis.sources import STATE_TOPIC as STATE
from panto_ros.analysis.sources import STATS_TOPIC as STATS
from panto_ros.bag.reader import BagReader, read_arrays

LOSS = '/panto/contact_loss'

STATE_FIELDS = ('speed_mps', 'strip_displacement_m', 'strip_velocity_mps',
                'body_displacement_m', 'body_velocity_mps', 'line_displacement_m',
                'line_velocity_mps', 'gap_m', 'contact_force_n', 'mechanical_energy_j')
IMPACT_FIELDS = ('approach_velocity_mps', 'strip_velocity_before_mps',
                 'strip_velocity_after_mps', 'line_velocity_mps', 'impulse_ns')
LOSS_FIELDS = ('start', 'end', 'duration_s', 'max_gap_m', 'impacts')
STATS_FIELDS = ('mean_force_n', 'std_force_n', 'min_force_n', 'max_force_n',
                'statistical_min_force_n', 'mean_force_filtered_n', 'loss_of_contact_percent',
                'arcing_percent', 'losses', 'arcs', 'impact_rate_hz',
                'max_approach_velocity_mps', 'missing_samples')


@dataclass(frozen=True, slots=True)
class Tolerances:
    """Allowed differences: times in s, the rest relative to each field's own scale.

    Stamps carry whole nanoseconds, so a round-off-level change of an event time can move
    its stamp by one nanosecond: the time tolerance is 1.5 ns.
    """

    time_s: float = 1.5e-9
    relative: float = 1e-7
    max_listed: int = 5


def _scale(a: np.ndarray, b: np.ndarray) -> float:
    both = np.concatenate([np.abs(a), np.abs(b)]).astype(float)
    return float(both.max()) if both.size else 0.0


def _compare_fields(topic: str, golden: dict[str, np.ndarray], new: dict[str, np.ndarray],
                    fields: tuple[str, ...], t: np.ndarray, tol: Tolerances,
                    time_fields: tuple[str, ...] = ()) -> list[str]:
    out: list[str] = []
    for name in fields:
        if name not in golden or name not in new:
            out.append(f'{topic}: field {name!r} missing in the '
                       f'{"golden" if name not in golden else "candidate"} bag')
            continue
        a = np.asarray(golden[name], dtype=float)
        b = np.asarray(new[name], dtype=float)
        diff = np.abs(a - b)
        limit = tol.time_s if name in time_fields else tol.relative * max(_scale(a, b), 1e-300)
        bad = np.flatnonzero(~(diff <= limit))
        if bad.size:
            i = int(bad[np.argmax(diff[bad])])
            out.append(f'{topic}: {name} differs in {bad.size} of {a.size} messages; worst at '
                       f't = {t[i]:.6f} s: golden {a[i]!r}, candidate {b[i]!r} '
                       f'(|diff| {diff[i]:.3e} > {limit:.1e})')
    return out


def _read(bag: Path, topic: str) -> dict[str, np.ndarray] | None:
    with BagReader(bag) as reader:
        if topic not in reader.topics:
            return None
        return read_arrays(reader, topic)


def compare_impacts(golden: dict[str, np.ndarray], new: dict[str, np.ndarray],
                    tol: Tolerances) -> list[str]:
    """Differences between two impact streams (count first, then each impact)."""
    ta, tb = golden['header.stamp'], new['header.stamp']
    out: list[str] = []
    if len(ta) != len(tb):
        out.append(f'{IMPACT}: {len(ta)} impacts in the golden bag, {len(tb)} in the candidate')
    n = min(len(ta), len(tb))
    late = np.flatnonzero(~(np.abs(ta[:n] - tb[:n]) <= tol.time_s))
    for i in late[:tol.max_listed]:
        out.append(f'{IMPACT}: impact {i} at t = {ta[i]:.9f} s in the golden bag, '
                   f'{tb[i]:.9f} s in the candidate (diff {tb[i] - ta[i]:+.3e} s)')
    if late.size > tol.max_listed:
        out.append(f'{IMPACT}: ... {late.size - tol.max_listed} more impacts at other times')
    head = {k: v[:n] for k, v in golden.items()}
    tail = {k: v[:n] for k, v in new.items()}
    return out + _compare_fields(IMPACT, head, tail, IMPACT_FIELDS, ta[:n], tol)


def compare_states(golden: dict[str, np.ndarray], new: dict[str, np.ndarray],
                   tol: Tolerances) -> list[str]:
    """Differences between two state streams (sampling first, then the physics)."""
    out: list[str] = []
    if len(golden['sequence']) != len(new['sequence']):
        out.append(f'{STATE}: {len(golden["sequence"])} samples in the golden bag, '
                   f'{len(new["sequence"])} in the candidate')
    n = min(len(golden['sequence']), len(new['sequence']))
    if not np.array_equal(golden['sequence'][:n], new['sequence'][:n]):
        out.append(f'{STATE}: sequence numbers differ')
    if not np.array_equal(golden['header.stamp'][:n], new['header.stamp'][:n]):
        out.append(f'{STATE}: sample times differ')
    if not np.array_equal(golden['in_contact'][:n], new['in_contact'][:n]):
        k = int(np.argmax(golden['in_contact'][:n] != new['in_contact'][:n]))
        out.append(f'{STATE}: in_contact differs first at t = {golden["header.stamp"][k]:.6f} s '
                   f'(golden {bool(golden["in_contact"][k])})')
    head = {k: v[:n] for k, v in golden.items()}
    tail = {k: v[:n] for k, v in new.items()}
    return out + _compare_fields(STATE, head, tail, STATE_FIELDS, golden['header.stamp'][:n],
                                 tol)


def compare_monitor(golden_bag: Path, candidate_bag: Path, tol: Tolerances) -> list[str]:
    """Differences between the monitor outputs (contact losses and statistics)."""
    out: list[str] = []
    for topic, fields, times in ((LOSS, LOSS_FIELDS, ('start', 'end')),
                                 (STATS, STATS_FIELDS, ())):
        a, b = _read(golden_bag, topic), _read(candidate_bag, topic)
        if a is None or b is None:
            if a is not b:
                out.append(f'{topic}: only in the {"golden" if b is None else "candidate"} bag')
            continue
        if len(a['header.stamp']) != len(b['header.stamp']):
            out.append(f'{topic}: {len(a["header.stamp"])} messages in the golden bag, '
                       f'{len(b["header.stamp"])} in the candidate')
        n = min(len(a['header.stamp']), len(b['header.stamp']))
        head = {k: v[:n] for k, v in a.items()}
        tail = {k: v[:n] for k, v in b.items()}
        out += _compare_fields(topic, head, tail, ('header.stamp', *fields),
                               a['header.stamp'][:n], tol, ('header.stamp', *times))
    return out


def compare_bags(golden: Path, candidate: Path, tol: Tolerances = Tolerances(),
                 monitor: bool = True) -> list[str]:
    """All differences between a golden bag and a candidate bag (empty: they agree)."""
    out: list[str] = []
    for topic, compare in ((IMPACT, compare_impacts), (STATE, compare_states)):
        a, b = _read(golden, topic), _read(candidate, topic)
        if a is None or b is None:
            out.append(f'{topic}: missing in the {"golden" if a is None else "candidate"} bag')
            continue
        out += compare(a, b, tol)
    if monitor:
        out += compare_monitor(golden, candidate, tol)
    return out

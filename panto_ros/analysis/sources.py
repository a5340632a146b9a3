"""Load a run -- a bag, a ``panto simulate`` directory or a core result -- into one shape.

Whatever the origin, a :class:`RunData` holds SI arrays named like the core's
``StateSamples`` fields (``t_s``, ``strip_displacement_m``, ``gap_m``, ``contact_force_n``,
``in_contact``, ...) and like the ``Impact`` fields (``t_s``, ``approach_velocity_mps``,
``speed_mps``, ``cause`` as text, ``chatter_end``), plus the losses of contact as
(start, end) rows [s]. Figures, summaries and reports take only this.

Losses of contact follow the core's definition (``SimulationResult.contact_losses``): a
free flight of the strip, from leaving the line (separation or impact rebound) to its next
touch (an impact). From a simulate directory they are exact (``intervals.csv`` split at the
impacts); from a bag they are rebuilt from the sampled ``in_contact`` flags, split at the
exact impact times, so flights shorter than the sample period can be missed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from panto_ros.core.parameters import PantographParameters, ParameterError
from panto_ros.core.run import ARC_MIN_DURATION_S, SimulationResult

#: ImpactEvent.CAUSE_* constants -> the core's ImpactCause values
CAUSE_NAMES: dict[int, str] = {0: 'gap_closure', 1: 'speed_change', 2: 'initial_state'}
STATE_TOPIC = '/panto/state'
IMPACT_TOPIC = '/panto/impact'
STATS_TOPIC = '/panto/contact_stats'
STATE_FIELDS = ('t_s', 'speed_mps', 'strip_displacement_m', 'strip_velocity_mps',
                'body_displacement_m', 'body_velocity_mps', 'line_displacement_m',
                'line_velocity_mps', 'gap_m', 'contact_force_n', 'in_contact',
                'corrugation_phase_rad')
IMPACT_FIELDS = ('t_s', 'approach_velocity_mps', 'strip_velocity_before_mps',
                 'strip_velocity_after_mps', 'line_velocity_mps', 'impulse_ns', 'speed_mps',
                 'cause', 'chatter_end')


class SourceError(ValueError):
    """A path is neither a bag nor a simulate directory, or lacks what analysis needs."""


@dataclass(frozen=True)
class RunData:
    """One run as arrays (SI).

    Attributes:
        states: Sampled states, arrays of equal length keyed by ``STATE_FIELDS``.
        impacts: Impacts, arrays of equal length keyed by ``IMPACT_FIELDS``.
        losses: Losses of contact, shape (n, 2): start, end [s].
        params: Model parameters used to draw static positions and analytic speeds.
        params_known: Whether ``params`` came from the run itself (else defaults/user).
        origin: Where the data came from (a path or a description).
        extra: Origin-specific extras (e.g. the monitor's last contact statistics).
    """

    states: dict[str, np.ndarray]
    impacts: dict[str, np.ndarray]
    losses: np.ndarray
    params: PantographParameters
    params_known: bool
    origin: str
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def t_start_s(self) -> float:
        """First sample time [s]."""
        return float(self.states['t_s'][0]) if len(self.states['t_s']) else 0.0

    @property
    def t_end_s(self) -> float:
        """Last sample time [s]."""
        return float(self.states['t_s'][-1]) if len(self.states['t_s']) else 0.0


def split_losses(flights: Sequence[tuple[float, float]],
                 impact_times_s: np.ndarray) -> np.ndarray:
    """Cut free-flight stretches at the impacts inside them: (n, 2) loss rows [s]."""
    times = np.sort(np.asarray(impact_times_s, dtype=float))
    rows: list[tuple[float, float]] = []
    for a, b in flights:
        inner = times[(times > a) & (times < b)].tolist()
        edges = [a, *inner, b]
        rows += list(zip(edges[:-1], edges[1:]))
    return np.array(rows, dtype=float).reshape(-1, 2)


def flights_from_samples(t_s: np.ndarray, in_contact: np.ndarray,
                         impact_times_s: np.ndarray) -> list[tuple[float, float]]:
    """Free-flight stretches [s] rebuilt from sampled contact flags.

    A stretch of samples out of contact starts at its first sample, or earlier at the
    last impact since the previous in-contact sample (a rebound starts a flight); it ends
    at the last impact before the next in-contact sample, else at that sample, else at
    the last sample.
    """
    t = np.asarray(t_s, dtype=float)
    free = ~np.asarray(in_contact, dtype=bool)
    imp = np.sort(np.asarray(impact_times_s, dtype=float))
    if not free.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], free.astype(np.int8), [0]))))
    out: list[tuple[float, float]] = []
    for first, stop in zip(edges[0::2], edges[1::2]):
        before = t[first - 1] if first > 0 else -math.inf
        start = float(t[first])
        hits = imp[(imp > before) & (imp <= start)]
        if hits.size:
            start = float(hits[0])
        after = t[stop] if stop < len(t) else math.inf
        last_free = float(t[stop - 1])
        hits = imp[(imp > last_free) & (imp <= after)]
        if hits.size:
            end = float(hits[-1])
        else:
            end = float(after) if math.isfinite(after) else last_free
        out.append((start, end))
    return out


def from_result(result: SimulationResult, sample_dt_s: float = 1e-3,
                origin: str = 'core simulation') -> RunData:
    """A core result as RunData, states sampled every ``sample_dt_s`` [s], losses exact."""
    samples = result.sample_uniform(sample_dt_s).as_dict()
    states = {k: np.asarray(samples[k]) for k in STATE_FIELDS}
    impacts = _impacts_from_records([
        {'t_s': i.t_s, 'approach_velocity_mps': i.approach_velocity_mps,
         'strip_velocity_before_mps': i.strip_velocity_before_mps,
         'strip_velocity_after_mps': i.strip_velocity_after_mps,
         'line_velocity_mps': i.line_velocity_mps, 'impulse_ns': i.impulse_ns,
         'speed_mps': i.speed_mps, 'cause': i.cause.value, 'chatter_end': i.chatter_end}
        for i in result.impacts])
    losses = np.array(result.contact_losses(), dtype=float).reshape(-1, 2)
    return RunData(states, impacts, losses, result.params, True, origin,
                   {'duration_s': result.duration_s})


def _impacts_from_records(records: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name in IMPACT_FIELDS:
        values = [r[name] for r in records]
        if name == 'cause':
            out[name] = np.array(values, dtype='<U16').reshape(-1)
        elif name == 'chatter_end':
            out[name] = np.array(values, dtype=bool).reshape(-1)
        else:
            out[name] = np.array(values, dtype=float).reshape(-1)
    return out


def load_simulate_dir(path: Path, params: PantographParameters | None = None) -> RunData:
    """Read a ``panto simulate`` output directory (see ``panto_ros.core.output``)."""
    from panto_ros.core.output import load_result

    try:
        data = load_result(path)
    except (OSError, ValueError, KeyError, StopIteration) as err:
        raise SourceError(f'{path}: not a readable panto simulate directory: {err}') from err
    st = data['states']
    if len(st.get('t_s', ())) == 0:
        raise SourceError(f'{path}: states.csv has no samples (simulate with a sample rate > 0)')
    states = {k: np.asarray(st[k]) for k in STATE_FIELDS}
    states['in_contact'] = states['in_contact'].astype(bool)
    im = data['impacts']
    impacts = {k: np.asarray(im[k]) for k in IMPACT_FIELDS}
    iv = data['intervals']
    flights = [(float(a), float(b)) for a, b, c in
               zip(iv['start_s'], iv['end_s'], iv['in_contact']) if not c]
    losses = split_losses(flights, impacts['t_s'])
    known = params is None and 'parameters' in data['summary']
    if params is None:
        params = _params_from_dict(data['summary'].get('parameters'), path)
    return RunData(states, impacts, losses, params, known, str(path),
                   {'summary': data['summary'],
                    'duration_s': float(data['summary'].get('duration_s', states['t_s'][-1]))})


def _params_from_dict(values: Mapping[str, float] | None, where: Path) -> PantographParameters:
    if not values:
        return PantographParameters()
    try:
        return PantographParameters(**values)
    except (TypeError, ParameterError) as err:
        raise SourceError(f'{where}: bad parameters in summary.json: {err}') from err


def params_from_bag(bag: Path) -> PantographParameters | None:
    """Model parameters stored next to a bag by the bringup (``parameters.json``), if any."""
    for candidate in (bag / 'parameters.json', bag.parent / 'parameters.json'):
        if candidate.is_file():
            try:
                values = json.loads(candidate.read_text())
            except (OSError, ValueError):
                return None
            if isinstance(values, dict):
                values = values.get('parameters', values)
                names = set(PantographParameters().as_dict())
                try:
                    return PantographParameters(**{k: float(v) for k, v in values.items()
                                                   if k in names})
                except (TypeError, ValueError):
                    return None
    return None


def load_bag(path: Path, params: PantographParameters | None = None) -> RunData:
    """Read /panto/state and /panto/impact (and /panto/contact_stats if present) of a bag."""
    from panto_ros.bag.errors import BagError
    from panto_ros.bag.reader import open_bag, read_arrays

    try:
        with open_bag(path, warn=False) as reader:
            topics = reader.topics
            if STATE_TOPIC not in topics:
                raise SourceError(f'{path}: the bag has no {STATE_TOPIC} '
                                  f'(topics: {", ".join(sorted(topics)) or "none"})')
            raw = read_arrays(reader, STATE_TOPIC)
            imp = read_arrays(reader, IMPACT_TOPIC) if IMPACT_TOPIC in topics else None
            stats = read_arrays(reader, STATS_TOPIC) if STATS_TOPIC in topics else None
            complete, problems = reader.complete, reader.problems
    except BagError as err:
        raise SourceError(f'{path}: {err}') from err
    order = np.argsort(raw['header.stamp'], kind='stable')
    states = {'t_s': np.asarray(raw['header.stamp'], dtype=float)[order]}
    for name in STATE_FIELDS[1:]:
        states[name] = np.asarray(raw[name])[order]
    states['in_contact'] = states['in_contact'].astype(bool)
    if imp is not None and len(imp['header.stamp']):
        order = np.argsort(imp['header.stamp'], kind='stable')
        impacts = {'t_s': np.asarray(imp['header.stamp'], dtype=float)[order]}
        for name in IMPACT_FIELDS[1:]:
            if name == 'cause':
                impacts[name] = np.array([CAUSE_NAMES.get(int(c), str(int(c)))
                                          for c in imp['cause'][order]], dtype='<U16')
            else:
                impacts[name] = np.asarray(imp[name])[order].astype(
                    bool if name == 'chatter_end' else float)
    else:
        impacts = _impacts_from_records([])
    flights = flights_from_samples(states['t_s'], states['in_contact'], impacts['t_s'])
    losses = split_losses(flights, impacts['t_s'])
    stored = params_from_bag(path)
    known = params is None and stored is not None
    chosen = params or stored or PantographParameters()
    extra: dict[str, Any] = {'bag_complete': complete, 'bag_problems': list(problems),
                             'duration_s': float(states['t_s'][-1] - states['t_s'][0])
                             if len(states['t_s']) else 0.0}
    if stats is not None and len(stats['header.stamp']):
        extra['last_contact_stats'] = {
            k: float(np.asarray(v)[-1]) for k, v in stats.items()
            if np.asarray(v).dtype.kind in 'fiub' and np.asarray(v).ndim == 1}
    return RunData(states, impacts, losses, chosen, known, str(path), extra)


def is_bag(path: Path) -> bool:
    """A rosbag2 directory (metadata.yaml or *.mcap inside) or a bare .mcap file."""
    if path.is_file():
        return path.suffix == '.mcap'
    return (path / 'metadata.yaml').is_file() or any(path.glob('*.mcap'))


def load_run(path: Path, params: PantographParameters | None = None) -> RunData:
    """Load a bag or a simulate directory, whichever ``path`` is."""
    path = Path(path)
    if not path.exists():
        raise SourceError(f'{path}: no such file or directory')
    if path.is_dir() and (path / 'states.csv').is_file():
        return load_simulate_dir(path, params)
    if is_bag(path):
        return load_bag(path, params)
    raise SourceError(f'{path}: neither a bag (metadata.yaml / .mcap) nor a panto simulate '
                      'directory (states.csv)')


@dataclass(frozen=True, slots=True)
class RunSummary:
    """Headline numbers of one run over a time window (SI, percentages in %)."""

    t_start_s: float
    t_end_s: float
    n_impacts: int
    n_losses: int
    n_arcs: int
    loss_of_contact_percent: float
    arcing_percent: float
    max_approach_velocity_mps: float
    impact_rate_hz: float
    min_contact_force_n: float
    max_contact_force_n: float

    def as_dict(self) -> dict[str, float | int]:
        """Field name -> value."""
        return {k: getattr(self, k) for k in self.__slots__}


def summarise(run: RunData, t_start_s: float | None = None,
              t_end_s: float | None = None) -> RunSummary:
    """Impacts, losses of contact (all and >= 5 ms arcs) and forces within a window [s].

    Losses are clipped to the window; the ratios are time out of contact / window length.
    """
    a = run.t_start_s if t_start_s is None else t_start_s
    b = run.t_end_s if t_end_s is None else t_end_s
    span = max(b - a, 0.0)
    t_imp = run.impacts['t_s']
    m = (t_imp >= a) & (t_imp <= b)
    lo = np.clip(run.losses[:, 0], a, b)
    hi = np.clip(run.losses[:, 1], a, b)
    dur = hi - lo
    inside = dur > 0
    arcs = inside & (run.losses[:, 1] - run.losses[:, 0] >= ARC_MIN_DURATION_S)
    t = run.states['t_s']
    sm = (t >= a) & (t <= b)
    force = run.states['contact_force_n'][sm]
    return RunSummary(
        t_start_s=a, t_end_s=b, n_impacts=int(m.sum()), n_losses=int(inside.sum()),
        n_arcs=int(arcs.sum()),
        loss_of_contact_percent=100.0 * float(dur[inside].sum()) / span if span else 0.0,
        arcing_percent=100.0 * float(dur[arcs].sum()) / span if span else 0.0,
        max_approach_velocity_mps=float(run.impacts['approach_velocity_mps'][m].max())
        if m.any() else 0.0,
        impact_rate_hz=float(m.sum()) / span if span else 0.0,
        min_contact_force_n=float(force.min()) if force.size else math.nan,
        max_contact_force_n=float(force.max()) if force.size else math.nan)


#: impacts weaker than this [m/s] are ignored when finding the onset in a ramp: the
#: discretised ramp's speed steps give line-velocity jumps of ~3e-5 m/s (0.25 mm, 20 cm,
#: 1.5 km/h/s, 10 ms steps), which the impact law resolves as tiny impacts
ONSET_MIN_APPROACH_MPS = 1e-3
#: a pause of impacts at least this long [s] ends an episode of impact oscillation
ONSET_QUIET_S = 0.25


@dataclass(frozen=True, slots=True)
class RampOnset:
    """Where impacts became persistent in a run with varying speed.

    ``t_s`` and ``speed_mps`` are the time and running speed of the first impact of the
    last episode of impacts (approach velocity >= ``min_approach_mps``, no pause >=
    ``quiet_s``) that lasts to the end of the run.
    """

    t_s: float
    speed_mps: float
    min_approach_mps: float
    quiet_s: float


def ramp_onset(run: RunData, min_approach_mps: float = ONSET_MIN_APPROACH_MPS,
               quiet_s: float = ONSET_QUIET_S) -> RampOnset | None:
    """The onset of persistent impacts in a run, or None if impacts do not last to its end."""
    t = run.impacts['t_s']
    strong = run.impacts['approach_velocity_mps'] >= min_approach_mps
    t, v = t[strong], run.impacts['speed_mps'][strong]
    if t.size == 0 or run.t_end_s - t[-1] >= quiet_s:
        return None
    pauses = np.flatnonzero(np.diff(t) >= quiet_s)
    first = int(pauses[-1]) + 1 if pauses.size else 0
    return RampOnset(float(t[first]), float(v[first]), min_approach_mps, quiet_s)

"""The on-disk form of a simulation result (the output of ``panto simulate``).

``DIR/impacts.csv``, ``DIR/states.csv``, ``DIR/intervals.csv`` (header rows, SI units named
in the columns) and ``DIR/summary.json``. ``load_result`` reads them back as arrays, so
analysis can start from a directory as well as from a bag.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from panto_ros.core.run import SimulationResult
from panto_ros.core.simulator import StateSamples

IMPACT_COLUMNS = ('index', 't_s', 'approach_velocity_mps', 'strip_velocity_before_mps',
                  'strip_velocity_after_mps', 'line_velocity_mps', 'impulse_ns',
                  'energy_loss_j', 'speed_mps', 'cause', 'chatter_end')
INTERVAL_COLUMNS = ('start_s', 'end_s', 'in_contact')


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ('inf' if value > 0 else '-inf')
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def write_result(result: SimulationResult, out_dir: Path, sample_dt_s: float,
                 extra_summary: dict[str, Any] | None = None) -> dict[str, Path]:
    """Write a result to ``out_dir``; returns the files written by kind."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {k: out_dir / f'{k}.csv' for k in ('impacts', 'states', 'intervals')}
    with paths['impacts'].open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(IMPACT_COLUMNS)
        for i in result.impacts:
            writer.writerow([i.index, repr(i.t_s), repr(i.approach_velocity_mps),
                             repr(i.strip_velocity_before_mps), repr(i.strip_velocity_after_mps),
                             repr(i.line_velocity_mps), repr(i.impulse_ns),
                             repr(i.energy_loss_j), repr(i.speed_mps), i.cause.value,
                             int(i.chatter_end)])
    states = result.sample_uniform(sample_dt_s) if sample_dt_s > 0 else None
    with paths['states'].open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(StateSamples.FIELDS)
        if states is not None:
            cols = [states.as_dict()[name] for name in StateSamples.FIELDS]
            for row in zip(*cols):
                writer.writerow([repr(float(x)) if not isinstance(x, np.bool_) else int(x)
                                 for x in row])
    with paths['intervals'].open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(INTERVAL_COLUMNS)
        for start, end, contact in result.intervals():
            writer.writerow([repr(start), repr(end), int(contact)])
    summary = {**result.summary(), 'parameters': result.params.as_dict(),
               'sample_dt_s': sample_dt_s, **(extra_summary or {})}
    paths['summary'] = out_dir / 'summary.json'
    paths['summary'].write_text(json.dumps(_json_safe(summary), indent=2) + '\n')
    return paths


def load_result(out_dir: Path) -> dict[str, Any]:
    """Read a ``panto simulate`` directory: {'impacts': {col: array}, 'states': ..., 'summary'}."""
    out: dict[str, Any] = {}
    for kind in ('impacts', 'states', 'intervals'):
        path = out_dir / f'{kind}.csv'
        with path.open(newline='') as fh:
            reader = csv.reader(fh)
            header = next(reader)
            rows = list(reader)
        cols: dict[str, np.ndarray] = {}
        for j, name in enumerate(header):
            values = [r[j] for r in rows]
            if name == 'cause':
                cols[name] = np.array(values, dtype=str)
            elif name in ('in_contact', 'chatter_end'):
                cols[name] = np.array([v == '1' for v in values], dtype=bool)
            else:
                cols[name] = np.array(values, dtype=float)
        out[kind] = cols
    out['summary'] = json.loads((out_dir / 'summary.json').read_text())
    return out

"""Self-contained HTML reports: parameters, summary numbers and figures (PNG embedded).

A report is a list of :class:`Section` s rendered by :func:`render_html`; the section
builders below turn a run (:class:`~panto_ros.analysis.sources.RunData`) or a sweep
(tables + summary) into one. No external files, scripts or styles: the HTML opens anywhere.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from matplotlib.figure import Figure

from panto_ros.analysis import figures as F
from panto_ros.analysis.sources import RunData, ramp_onset, summarise
from panto_ros.analysis.sweep import SweepTable
from panto_ros.core.parameters import PARAMETER_RANGES, PantographParameters
from panto_ros.core.theory import critical_speeds, natural_frequencies
from panto_ros.core.units import mps_to_kmh


@dataclass
class Section:
    """A titled part of a report: text, key/value tables, figures (PNG bytes)."""

    title: str
    text: str = ''
    tables: list[tuple[str, list[tuple[str, str]]]] = field(default_factory=list)
    figures: list[tuple[str, bytes]] = field(default_factory=list)


def png_bytes(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes; closes it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format='png', dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def fmt(value: Any) -> str:
    """A number or value as short text (4 significant digits for floats)."""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return 'inf' if math.isinf(value) else ('n/a' if math.isnan(value) else f'{value:.4g}')
    return str(value)


def parameter_rows(params: PantographParameters) -> list[tuple[str, str]]:
    """Parameter table rows with units, then the nondimensional groups and analytic speeds."""
    rows = [(f'{name} [{PARAMETER_RANGES[name][4]}]', fmt(value))
            for name, value in params.as_dict().items()]
    sc = params.scales
    crit = critical_speeds(params)
    freqs = natural_frequencies(params)
    rows += [('mu, kappa, epsilon', f'{sc.mu:.4g}, {sc.kappa:.4g}, {sc.epsilon:.4g}'),
             ('analytic critical speed [km/h]', fmt(mps_to_kmh(crit.critical_speed_mps))),
             ('steady loss-of-contact bands [km/h]',
              ', '.join(f'{mps_to_kmh(lo):.4g}-{fmt(mps_to_kmh(hi))}' for lo, hi in crit.bands)
              or 'none'),
             ('body natural frequency in contact [Hz]', fmt(freqs.contact_body_hz))]
    return rows


def run_section(run: RunData, title: str = 'Run') -> Section:
    """A run: parameters, summary (whole run and its last half), onset, Figure-2 plots."""
    whole = summarise(run)
    mid = 0.5 * (run.t_start_s + run.t_end_s)
    late = summarise(run, mid, run.t_end_s)
    onset = ramp_onset(run)
    crit = mps_to_kmh(critical_speeds(run.params).critical_speed_mps)
    rows = [(k.replace('_', ' '), fmt(whole.as_dict()[k])) for k in whole.__slots__]
    late_rows = [(k.replace('_', ' '), fmt(late.as_dict()[k])) for k in late.__slots__]
    onset_rows = [('analytic critical speed [km/h]', fmt(crit)),
                  ('observed onset of persistent impacts [km/h]',
                   fmt(mps_to_kmh(onset.speed_mps)) if onset else 'none in this run'),
                  ('observed onset time [s]', fmt(onset.t_s) if onset else 'n/a')]
    sec = Section(title, text=f'Source: {run.origin}. Parameters '
                  + ('from the run.' if run.params_known else
                     'not stored with the run: the values below were assumed.'))
    sec.tables += [('Parameters', parameter_rows(run.params)),
                   ('Onset of impact oscillation', onset_rows),
                   ('Whole run', rows), ('Last half of the run', late_rows)]
    stats = run.extra.get('last_contact_stats')
    if stats:
        sec.tables.append(('Contact monitor, last window (/panto/contact_stats)',
                           [(k, fmt(v)) for k, v in stats.items()
                            if not k.startswith('header') and not k.endswith('_ns')]))
    fig, _ = F.ramp_overview(run.states, run.impacts, run.params,
                             onset_t_s=onset.t_s if onset else None,
                             min_approach_mps=onset.min_approach_mps if onset else 1e-3)
    sec.figures.append(('Overview of the run', png_bytes(fig)))
    windows = F.auto_windows(run.states, run.params)
    makers = {'2a': F.figure_2a, '2b': F.figure_2b, '2c': F.figure_2c}
    for kind, window in windows.items():
        if window is not None:
            fig, _ = makers[kind](run.states, run.impacts, run.params, window)
            sec.figures.append((f'Figure 2({kind[1]}) kind, {window[0]:.3f}-{window[1]:.3f} s',
                                png_bytes(fig)))
    return sec


def sweep_section(table: SweepTable, summary: Mapping[str, Any], params: PantographParameters,
                  title: str = 'Speed sweep') -> Section:
    """A sweep: settings, onset against the analytic critical speed, diagrams."""
    sec = Section(title, text=f'{summary["n_points"]} points, {summary["duration_s"]:g} s '
                  f'simulated each, settled after {summary["settle_s"]:g} s.')
    sec.tables.append(('Parameters', parameter_rows(params)))
    for entry in summary['by_value']:
        label = ('Onset' if summary.get('param_name') is None
                 else f'Onset at {summary["param_name"]} = {fmt(entry["param_value"])}')
        sec.tables.append((label, [(k.replace('_', ' '), fmt(v) if not isinstance(v, list)
                                    else ', '.join(fmt(x) for x in v) or 'none')
                                   for k, v in entry.items()]))
    first = summary['by_value'][0] if summary['by_value'] else {}
    onset = first.get('onset_independent_kmh', first.get('onset_up_kmh'))
    name = summary.get('param_name')
    if name is None:
        fig, _ = F.bifurcation_diagram(table.points, table.section, table.impacts, params,
                                       onset_kmh=onset)
        sec.figures.append(('Bifurcation diagram', png_bytes(fig)))
        fig, _ = F.loss_ratio_diagram(table.points, params, onset_kmh=onset)
        sec.figures.append(('Loss of contact and impact rate', png_bytes(fig)))
    else:
        fig, _ = F.stability_map(table.points, params, name)
        sec.figures.append((f'Stability map over {name}', png_bytes(fig)))
    return sec


def _table_html(caption: str, rows: Sequence[tuple[str, str]]) -> str:
    body = ''.join(f'<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>'
                   for k, v in rows)
    return f'<table><caption>{html.escape(caption)}</caption>{body}</table>'


STYLE = ('body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}'
         'table{border-collapse:collapse;margin:1em 0}caption{text-align:left;font-weight:bold}'
         'th,td{border:1px solid #ccc;padding:2px 8px;text-align:left}th{font-weight:normal;'
         'color:#555}img{max-width:100%}figure{margin:1em 0}')


def render_html(title: str, sections: Sequence[Section], note: str = '') -> str:
    """One self-contained HTML page (styles inline, figures as data: URIs)."""
    parts = [f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>{html.escape(title)}'
             f'</title><style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>']
    if note:
        parts.append(f'<p>{html.escape(note)}</p>')
    for sec in sections:
        parts.append(f'<h2>{html.escape(sec.title)}</h2>')
        if sec.text:
            parts.append(f'<p>{html.escape(sec.text)}</p>')
        parts += [_table_html(c, rows) for c, rows in sec.tables]
        for caption, png in sec.figures:
            data = base64.b64encode(png).decode('ascii')
            parts.append(f'<figure><img alt="{html.escape(caption)}" '
                         f'src="data:image/png;base64,{data}"><figcaption>'
                         f'{html.escape(caption)}</figcaption></figure>')
    parts.append('</body></html>')
    return '\n'.join(parts) + '\n'

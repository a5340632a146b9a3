"""Figures of the paper's Figure 2 kind, a ramp overview, and the sweep diagrams.

Every function takes arrays (SI, as in :mod:`panto_ros.analysis.sources` and
:mod:`panto_ros.analysis.sweep`) and returns ``(figure, plotted)``: the matplotlib Figure
and a dict naming each plotted curve as ``(x, y)`` arrays in the units on the axes, so that
tests can check the figure against the data. Displacements are drawn in mm relative to the
static equilibrium (strip and line: (1 + kappa) / kappa d_s, body: d_s), positive away
from the line as in the model; forces in N; speeds in km/h. Use the Agg backend.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from panto_ros.core.parameters import PantographParameters  # noqa: E402
from panto_ros.core.theory import critical_speeds  # noqa: E402
from panto_ros.core.units import mps_to_kmh  # noqa: E402

Plotted = dict[str, tuple[np.ndarray, np.ndarray]]
Arrays = Mapping[str, np.ndarray]

#: reproducible SVG ids and no timestamps in the files
plt.rcParams['svg.hashsalt'] = 'panto_ros'
COLORS = {'strip': 'tab:blue', 'line': 'tab:gray', 'body': 'tab:green', 'gap': 'tab:purple',
          'force': 'tab:red', 'impact': 'black', 'up': 'tab:blue', 'down': 'tab:orange',
          'independent': 'tab:green', 'critical': 'tab:red'}


def static_positions_m(params: PantographParameters) -> tuple[float, float]:
    """(strip = line mean, body) static positions [m]: (1 + kappa)/kappa d_s and d_s."""
    sc = params.scales
    return sc.line_offset * sc.length_m, sc.length_m


def _kmh(speed_mps: np.ndarray | float) -> np.ndarray:
    return np.asarray(mps_to_kmh(np.asarray(speed_mps, dtype=float)))


def speed_label(speed_mps: np.ndarray) -> str:
    """'40 km/h' or '10.0-40.0 km/h' for the speeds in a window."""
    if len(speed_mps) == 0:
        return 'no data'
    lo, hi = float(_kmh(np.min(speed_mps))), float(_kmh(np.max(speed_mps)))
    return f'{lo:.4g} km/h' if hi - lo < 1e-6 else f'{lo:.4g}-{hi:.4g} km/h'


def period_starts_s(t_s: np.ndarray, phase_rad: np.ndarray, speed_mps: np.ndarray,
                    wavelength_m: float) -> np.ndarray:
    """Times [s] where the corrugation phase passes 2 pi (start of each corrugation period).

    Found at the wraps of the sampled phase and placed exactly with the phase rate
    2 pi V / lambda of the sample before the wrap.
    """
    wraps = np.flatnonzero(np.diff(phase_rad) < -math.pi)
    rate = 2.0 * math.pi * speed_mps[wraps] / wavelength_m
    ok = rate > 0
    return t_s[wraps][ok] + (2.0 * math.pi - phase_rad[wraps][ok]) / rate[ok]


def time_history(states: Arrays, impacts: Arrays, params: PantographParameters, *,
                 window_s: tuple[float, float] | None = None, title: str = '',
                 mark_periods: bool = False, impact_markers: bool = True,
                 stems: bool = True) -> tuple[Figure, Plotted]:
    """Four stacked panels against time [s] over ``window_s``.

    1. strip, line surface and body displacement relative to static [mm];
    2. gap [mm], impacts marked on it;
    3. contact force [N] with the static force k_s d_s dashed;
    4. impact approach velocity [m/s] at each impact.

    ``mark_periods`` draws a faint vertical line at the start of every corrugation period;
    ``stems`` joins the approach-velocity dots to zero (off: dots only, free y range, which
    shows the envelope on long time scales).
    """
    t = np.asarray(states['t_s'], dtype=float)
    a, b = (float(t[0]), float(t[-1])) if window_s is None else window_s
    m = (t >= a) & (t <= b)
    tw = t[m]
    strip0, body0 = static_positions_m(params)
    ti = np.asarray(impacts['t_s'], dtype=float)
    mi = (ti >= a) & (ti <= b)
    plotted: Plotted = {
        'strip_mm': (tw, (np.asarray(states['strip_displacement_m'])[m] - strip0) * 1e3),
        'line_mm': (tw, (np.asarray(states['line_displacement_m'])[m] - strip0) * 1e3),
        'body_mm': (tw, (np.asarray(states['body_displacement_m'])[m] - body0) * 1e3),
        'gap_mm': (tw, np.asarray(states['gap_m'])[m] * 1e3),
        'force_n': (tw, np.asarray(states['contact_force_n'])[m]),
        'impact_velocity_mps': (ti[mi], np.asarray(impacts['approach_velocity_mps'])[mi]),
    }
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(9.0, 8.0),
                             gridspec_kw={'height_ratios': [3, 2, 2, 2]}, layout='constrained')
    ax_x, ax_g, ax_f, ax_u = axes
    ax_x.plot(*plotted['line_mm'], color=COLORS['line'], lw=1.0, label='line surface $x_t$')
    ax_x.plot(*plotted['strip_mm'], color=COLORS['strip'], lw=1.0, ls='--',
              label='contact strip $x_e$')
    ax_x.plot(*plotted['body_mm'], color=COLORS['body'], lw=1.2, label='vehicle body $x_b$')
    ax_x.set_ylabel('displacement\nrelative to static [mm]\n(+ away from line)')
    ax_x.legend(loc='upper right', fontsize=8, ncols=3)
    ax_g.plot(*plotted['gap_mm'], color=COLORS['gap'], lw=1.0)
    if impact_markers and mi.any():
        ax_g.plot(ti[mi], np.zeros(int(mi.sum())), 'v', color=COLORS['impact'], ms=3,
                  label='impact')
        ax_g.legend(loc='upper right', fontsize=8)
    ax_g.set_ylabel('gap $x_e - x_t$ [mm]')
    ax_f.plot(*plotted['force_n'], color=COLORS['force'], lw=1.0)
    ax_f.axhline(params.scales.force_n, color='k', ls=':', lw=0.8,
                 label=f'static {params.scales.force_n:g} N')
    ax_f.legend(loc='upper right', fontsize=8)
    ax_f.set_ylabel('contact force [N]')
    if mi.any():
        if stems:
            ax_u.vlines(ti[mi], 0.0, plotted['impact_velocity_mps'][1],
                        color=COLORS['impact'], lw=0.8)
        ax_u.plot(*plotted['impact_velocity_mps'], 'o', color=COLORS['impact'],
                  ms=2.5 if stems else 1.5)
    else:
        ax_u.text(0.5, 0.5, 'no impacts in this window', transform=ax_u.transAxes,
                  ha='center', va='center', color='0.4')
    ax_u.set_ylabel('impact approach\nvelocity [m/s]')
    ax_u.set_xlabel('time [s]')
    ax_u.set_xlim(a, b)
    if stems:
        ax_u.set_ylim(bottom=0.0)
    if mark_periods:
        starts = period_starts_s(t, np.asarray(states['corrugation_phase_rad']),
                                 np.asarray(states['speed_mps']),
                                 params.corrugation_wavelength_m)
        starts = starts[(starts >= a) & (starts <= b)]
        plotted['period_starts_s'] = (starts, np.zeros_like(starts))
        for ax in axes:
            for s in starts:
                ax.axvline(s, color='0.75', lw=0.6, zorder=0)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or f'Time history at {speed_label(np.asarray(states["speed_mps"])[m])}')
    return fig, plotted


def figure_2a(states: Arrays, impacts: Arrays, params: PantographParameters,
              window_s: tuple[float, float] = (0.0, 0.25)) -> tuple[Figure, Plotted]:
    """Figure 2(a) kind: a speed below critical, where the impacts die out."""
    t = np.asarray(states['t_s'])
    m = (t >= window_s[0]) & (t <= window_s[1])
    label = speed_label(np.asarray(states['speed_mps'])[m])
    return time_history(states, impacts, params, window_s=window_s,
                        title=f'(a) {label}: impacts die out, continuous contact is restored')


def figure_2b(states: Arrays, impacts: Arrays, params: PantographParameters,
              window_s: tuple[float, float]) -> tuple[Figure, Plotted]:
    """Figure 2(b) kind: short time scale, impacts synchronised with the corrugation.

    Faint vertical lines mark the start of each corrugation period.
    """
    t = np.asarray(states['t_s'])
    m = (t >= window_s[0]) & (t <= window_s[1])
    label = speed_label(np.asarray(states['speed_mps'])[m])
    return time_history(states, impacts, params, window_s=window_s, mark_periods=True,
                        title=f'(b) {label}, short time scale: impacts synchronised with the '
                              'corrugation (grey lines: corrugation periods)')


def figure_2c(states: Arrays, impacts: Arrays, params: PantographParameters,
              window_s: tuple[float, float]) -> tuple[Figure, Plotted]:
    """Figure 2(c) kind: long time scale, the slow amplitude modulation."""
    t = np.asarray(states['t_s'])
    m = (t >= window_s[0]) & (t <= window_s[1])
    label = speed_label(np.asarray(states['speed_mps'])[m])
    return time_history(states, impacts, params, window_s=window_s, impact_markers=False,
                        stems=False, title=f'(c) {label}, long time scale: amplitude modulation')


def auto_windows(states: Arrays, params: PantographParameters, periods_b: int = 5,
                 long_s: float = 10.0,
                 short_a_s: float = 0.25) -> dict[str, tuple[float, float] | None]:
    """Default windows [s] for the three Figure 2 kinds in a run (None: the run has none).

    * ``2a``: the first ``short_a_s`` of the run if it starts below the analytic critical
      speed (cut where the speed first reaches it);
    * ``2b``: the last ``periods_b`` corrugation periods of the run if it ends above it;
    * ``2c``: the last ``long_s`` of the final constant-speed stretch if it ends above it.
    """
    t = np.asarray(states['t_s'], dtype=float)
    v = np.asarray(states['speed_mps'], dtype=float)
    out: dict[str, tuple[float, float] | None] = {'2a': None, '2b': None, '2c': None}
    if t.size < 2:
        return out
    crit = critical_speeds(params).critical_speed_mps
    if v[0] < crit:
        above = np.flatnonzero(v >= crit)
        end = t[above[0]] if above.size else t[-1]
        out['2a'] = (float(t[0]), float(min(t[0] + short_a_s, end)))
    if v[-1] >= crit and v[-1] > 0:
        period = params.corrugation_wavelength_m / v[-1]
        out['2b'] = (float(max(t[0], t[-1] - periods_b * period)), float(t[-1]))
        changed = np.flatnonzero(v != v[-1])
        hold_start = t[changed[-1] + 1] if changed.size else t[0]
        out['2c'] = (float(max(hold_start, t[-1] - long_s)), float(t[-1]))
    return out


def ramp_overview(states: Arrays, impacts: Arrays, params: PantographParameters, *,
                  onset_t_s: float | None = None, min_approach_mps: float = 0.0,
                  title: str = '') -> tuple[Figure, Plotted]:
    """Whole run with varying speed: speed [km/h] with the analytic critical speed, impact
    approach velocity [m/s], contact force [N] and gap [mm] against time [s].

    Impacts below ``min_approach_mps`` (the ramp's speed-step impacts) are drawn in grey.
    """
    t = np.asarray(states['t_s'], dtype=float)
    ti = np.asarray(impacts['t_s'], dtype=float)
    ui = np.asarray(impacts['approach_velocity_mps'], dtype=float)
    strong = ui >= min_approach_mps
    crit = mps_to_kmh(critical_speeds(params).critical_speed_mps)
    plotted: Plotted = {
        'speed_kmh': (t, _kmh(states['speed_mps'])),
        'impact_velocity_mps': (ti[strong], ui[strong]),
        'weak_impact_velocity_mps': (ti[~strong], ui[~strong]),
        'force_n': (t, np.asarray(states['contact_force_n'])),
        'gap_mm': (t, np.asarray(states['gap_m']) * 1e3),
    }
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(9.0, 8.0), layout='constrained')
    ax_v, ax_u, ax_f, ax_g = axes
    ax_v.plot(*plotted['speed_kmh'], color='k', lw=1.2, label='running speed')
    if math.isfinite(crit):
        ax_v.axhline(crit, color=COLORS['critical'], ls='--', lw=1.0,
                     label=f'analytic critical speed {crit:.2f} km/h')
    if onset_t_s is not None:
        for ax in axes:
            ax.axvline(onset_t_s, color=COLORS['critical'], lw=0.8, alpha=0.6)
        ax_v.plot([], [], color=COLORS['critical'], lw=0.8, alpha=0.6,
                  label='observed onset of persistent impacts')
    ax_v.legend(loc='lower right', fontsize=8)
    ax_v.set_ylabel('speed [km/h]')
    ax_u.plot(*plotted['impact_velocity_mps'], '.', color=COLORS['impact'], ms=2)
    if (~strong).any():
        ax_u.plot(*plotted['weak_impact_velocity_mps'], '.', color='0.7', ms=1.5,
                  label=f'< {min_approach_mps * 1e3:g} mm/s (ramp speed steps)')
        ax_u.legend(loc='upper left', fontsize=8)
    ax_u.set_ylabel('impact approach\nvelocity [m/s]')
    # dots, not a line: single samples at 0 N (e.g. right after a ramp step's tiny impact)
    # stay single dots instead of filling the panel down to 0
    ax_f.plot(*plotted['force_n'], '.', color=COLORS['force'], ms=0.8, mew=0)
    ax_f.set_ylabel('contact force [N]\n(samples)')
    ax_g.plot(*plotted['gap_mm'], color=COLORS['gap'], lw=0.5)
    ax_g.set_ylabel('gap [mm]')
    ax_g.set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or 'Run overview')
    return fig, plotted


def _branch_rows(rows: Sequence[Mapping[str, object]], branch: str) -> list[Mapping[str, object]]:
    return [r for r in rows if r['branch'] == branch]


def _mark_speeds(axes: Sequence[Axes], params: PantographParameters,
                 onset_kmh: float | None) -> None:
    """On each speed-axis diagram: the analytic critical speed (dashed, when finite), the
    observed onset (dotted, when given) and a grid."""
    crit = mps_to_kmh(critical_speeds(params).critical_speed_mps)
    for ax in axes:
        if math.isfinite(crit):
            ax.axvline(crit, color=COLORS['critical'], ls='--', lw=1.0,
                       label=f'analytic critical speed {crit:.2f} km/h')
        if onset_kmh is not None:
            ax.axvline(onset_kmh, color='k', ls=':', lw=1.0,
                       label=f'observed onset {onset_kmh:.4g} km/h')
        ax.grid(True, alpha=0.3)


def bifurcation_diagram(points: Sequence[Mapping[str, object]],
                        section: Sequence[Mapping[str, object]],
                        impacts: Sequence[Mapping[str, object]], params: PantographParameters,
                        *, onset_kmh: float | None = None,
                        title: str = '') -> tuple[Figure, Plotted]:
    """Bifurcation diagram against running speed [km/h], one colour per sweep branch.

    1. approach velocity [m/s] of every impact after the settling time (the impact map);
    2. gap [mm] and 3. body displacement relative to static [mm] at the stroboscopic
       Poincare section (once per corrugation period at a fixed phase, after settling):
       one dot per period, so a single dot means a response locked to the corrugation and
       a vertical spread means a modulated one.

    Analytic critical speed dashed; observed onset dotted.
    """
    branches = [b for b in ('independent', 'up', 'down')
                if any(r['branch'] == b for r in points)]
    fig, (ax_u, ax_g, ax_b) = plt.subplots(3, 1, sharex=True, figsize=(9.0, 8.5),
                                           layout='constrained')
    plotted: Plotted = {}
    marker = {'independent': 'o', 'up': '^', 'down': 'v'}
    for b in branches:
        ii = _branch_rows(impacts, b)
        ss = _branch_rows(section, b)
        for ax, rows, key, name in ((ax_u, ii, 'approach_velocity_mps', 'impact_velocity_mps'),
                                    (ax_g, ss, 'gap_mm', 'section_gap_mm'),
                                    (ax_b, ss, 'body_displacement_mm', 'section_body_mm')):
            x = np.array([r['speed_kmh'] for r in rows], dtype=float)
            y = np.array([r[key] for r in rows], dtype=float)
            plotted[f'{b}_{name}'] = (x, y)
            ax.plot(x, y, marker[b], color=COLORS[b], ms=1.5, alpha=0.5, ls='none',
                    label=f'{b} sweep')
    _mark_speeds((ax_u, ax_g, ax_b), params, onset_kmh)
    ax_u.legend(loc='upper left', fontsize=8, markerscale=4)
    ax_u.set_ylabel('impact approach\nvelocity [m/s]')
    ax_g.set_ylabel('gap at section [mm]')
    ax_b.set_ylabel('body displacement\nat section [mm]\n(relative to static)')
    ax_b.set_xlabel('running speed V [km/h]')
    ax_u.set_ylim(bottom=0.0)
    fig.suptitle(title or 'Bifurcation diagram (after settling; section: once per '
                 'corrugation period)')
    return fig, plotted


def loss_ratio_diagram(points: Sequence[Mapping[str, object]], params: PantographParameters, *,
                       onset_kmh: float | None = None, title: str = '') -> tuple[Figure, Plotted]:
    """Loss-of-contact ratio [%] (all losses and arcs >= 5 ms) and impacts per corrugation
    period against running speed [km/h], after the settling time, per branch."""
    branches = [b for b in ('independent', 'up', 'down')
                if any(r['branch'] == b for r in points)]
    fig, (ax_l, ax_r) = plt.subplots(2, 1, sharex=True, figsize=(9.0, 6.5),
                                     layout='constrained')
    plotted: Plotted = {}
    style = {'independent': '-', 'up': '--', 'down': ':'}
    for b in branches:
        rows = sorted(_branch_rows(points, b), key=lambda r: float(r['speed_kmh']))
        x = np.array([r['speed_kmh'] for r in rows], dtype=float)
        loss = np.array([r['loss_of_contact_percent'] for r in rows], dtype=float)
        arc = np.array([r['arcing_percent'] for r in rows], dtype=float)
        rate = np.array([r['impacts_per_period'] for r in rows], dtype=float)
        plotted[f'{b}_loss_percent'] = (x, loss)
        plotted[f'{b}_arcing_percent'] = (x, arc)
        plotted[f'{b}_impacts_per_period'] = (x, rate)
        ax_l.plot(x, loss, style[b], color=COLORS[b], label=f'{b}: all losses')
        ax_l.plot(x, arc, style[b], color=COLORS[b], alpha=0.5, lw=0.8,
                  label=f'{b}: arcs >= 5 ms')
        ax_r.plot(x, rate, style[b], color=COLORS[b], marker='.', ms=3, label=f'{b} sweep')
    _mark_speeds((ax_l, ax_r), params, onset_kmh)
    for ax in (ax_l, ax_r):
        ax.legend(loc='upper left', fontsize=8)
    ax_l.set_ylabel('time out of contact [%]\n(after settling)')
    ax_r.set_ylabel('impacts per\ncorrugation period')
    ax_r.set_xlabel('running speed V [km/h]')
    fig.suptitle(title or 'Loss of contact and impact rate')
    return fig, plotted


def stability_map(points: Sequence[Mapping[str, object]], params: PantographParameters,
                  param_name: str, *, quantity: str = 'impacts_per_period',
                  title: str = '') -> tuple[Figure, Plotted]:
    """``quantity`` over (running speed [km/h], ``param_name`` [SI]) from independent points,
    with the analytic critical speed as a curve and persistent points outlined."""
    rows = [r for r in points if r['branch'] == 'independent' and r['param_name'] == param_name]
    speeds = np.array(sorted({float(r['speed_kmh']) for r in rows}))
    values = np.array(sorted({float(r['param_value']) for r in rows}))
    grid = np.full((values.size, speeds.size), np.nan)
    persistent = np.zeros_like(grid, dtype=bool)
    for r in rows:
        i = np.searchsorted(values, float(r['param_value']))
        j = np.searchsorted(speeds, float(r['speed_kmh']))
        grid[i, j] = float(r[quantity])
        persistent[i, j] = bool(r['persistent'])
    fine = np.linspace(values.min(), values.max(), 200) if values.size > 1 else values
    curve = np.array([mps_to_kmh(critical_speeds(params.replace(**{param_name: float(v)}))
                                 .critical_speed_mps) for v in fine])
    plotted: Plotted = {'grid': (speeds, grid), 'values': (values, values),
                        'critical_kmh': (curve, fine)}
    fig, ax = plt.subplots(figsize=(9.0, 5.5), layout='constrained')
    mesh = ax.pcolormesh(speeds, values, grid, shading='nearest', cmap='viridis')
    labels = {'loss_of_contact_percent': 'time out of contact [%]',
              'arcing_percent': 'time in arcs >= 5 ms [%]',
              'impacts_per_period': 'impacts per corrugation period'}
    fig.colorbar(mesh, ax=ax, label=labels.get(quantity, quantity.replace('_', ' '))
                 + ' (after settling)')
    jj, ii = np.meshgrid(np.arange(speeds.size), np.arange(values.size))
    ax.plot(speeds[jj[persistent]], values[ii[persistent]], 's', mfc='none', mec='w', ms=3,
            mew=0.5, label='persistent impacts')
    ax.plot(curve, fine, color=COLORS['critical'], lw=1.5, label='analytic critical speed')
    ax.set_xlim(speeds.min() - 0.5 * _step(speeds), speeds.max() + 0.5 * _step(speeds))
    ax.set_xlabel('running speed V [km/h]')
    ax.set_ylabel(param_name[:-2] + ' [mm]' if param_name.endswith('_m') else param_name)
    if param_name.endswith('_m'):
        ax.yaxis.set_major_formatter(lambda v, _: f'{v * 1e3:g}')
    ax.legend(loc='upper right', fontsize=8)
    fig.suptitle(title or f'Stability map over {param_name} and V')
    return fig, plotted


def _step(x: np.ndarray) -> float:
    return float(np.min(np.diff(x))) if x.size > 1 else 1.0


def save(fig: Figure, stem: Path, dpi: int = 110,
         formats: Sequence[str] = ('png', 'svg')) -> list[Path]:
    """Write ``stem``.png and ``stem``.svg (no timestamps), close the figure; the paths."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in formats:
        path = stem.with_name(f'{stem.name}.{ext}')
        meta = {'Software': None} if ext == 'png' else {'Date': None}
        fig.savefig(path, dpi=dpi, metadata=meta)
        paths.append(path)
    plt.close(fig)
    return paths

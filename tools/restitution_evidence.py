"""Evidence for the default coefficient of restitution (docs/restitution.md).

Runs the paper's two Figure 2 scenarios from the default initial state (static positions,
zero velocities, corrugation phase 0) for a range of alpha and measures what the paper
states: at 10 km/h the impacts die out and contact is restored; at 40 km/h one impact per
corrugation period (short time scale) with a slow, beat-like amplitude modulation (long time
scale). Writes docs/restitution_scan.csv and docs/figures/restitution_*.png.

    tools/run.sh python tools/restitution_evidence.py
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from panto_ros.core.parameters import PantographParameters  # noqa: E402
from panto_ros.core.run import simulate  # noqa: E402
from panto_ros.core.units import kmh_to_mps  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ALPHAS = [0.0, 0.05, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2, 0.22, 0.24, 0.26, 0.28, 0.3, 0.32,
          0.35, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
SETTLE_S, RUN_S = 5.0, 40.0


def slow_modulation(t: np.ndarray, u: np.ndarray, period: float) -> tuple[float, float]:
    """(peak frequency [Hz], depth) of the impact-velocity envelope below the impact rate.

    The impact velocities are resampled once per corrugation period and smoothed over 10
    periods (removing period-to-period alternation); depth = (p95 - p5) / mean.
    """
    grid = np.arange(t[0], t[-1], period)
    smooth = np.convolve(np.interp(grid, t, u), np.ones(10) / 10, 'valid')
    spectrum = np.abs(np.fft.rfft(smooth - smooth.mean()))
    freqs = np.fft.rfftfreq(len(smooth), period)
    peak = freqs[np.argmax(spectrum[1:]) + 1]
    return float(peak), float((np.percentile(smooth, 95) - np.percentile(smooth, 5))
                              / smooth.mean())


def scan_row(alpha: float) -> dict[str, float | bool]:
    """The measured Figure 2 properties for one alpha."""
    params = PantographParameters(restitution=alpha)
    low = simulate(params, kmh_to_mps(10.0), 5.0)
    v = kmh_to_mps(40.0)
    period = params.corrugation_wavelength_m / v
    high = simulate(params, v, RUN_S)
    t = np.array([i.t_s for i in high.impacts])
    u = np.array([i.approach_velocity_mps for i in high.impacts])
    keep = t > SETTLE_S
    t, u = t[keep], u[keep]
    ratio = np.diff(t) / period
    peak, depth = slow_modulation(t, u, period)
    return {
        'alpha': alpha,
        'kmh10_impacts': len(low.impacts),
        'kmh10_last_impact_s': low.impacts[-1].t_s if low.impacts else 0.0,
        'kmh10_final_in_contact': low.final_in_contact,
        'kmh40_impacts_per_period': len(t) / ((t[-1] - t[0]) / period + 1.0),
        'kmh40_interval_p1_periods': float(np.percentile(ratio, 1)),
        'kmh40_interval_p99_periods': float(np.percentile(ratio, 99)),
        'kmh40_chatter_ends': sum(1 for i in high.impacts if i.chatter_end),
        'kmh40_modulation_hz': peak,
        'kmh40_modulation_depth': depth,
    }


def figure(alpha: float, path: Path) -> None:
    """Figure 2 kind for one alpha: (a) 10 km/h, (b) 40 km/h short, (c) 40 km/h long."""
    params = PantographParameters(restitution=alpha)
    fig, axes = plt.subplots(3, 1, figsize=(9, 9))
    low = simulate(params, kmh_to_mps(10.0), 0.05)
    t = np.linspace(0, 0.05, 5001)
    axes[0].plot(t * 1e3, low.sample(t).gap_m * 1e3, lw=0.8)
    axes[0].set(xlabel='t [ms]', ylabel='gap [mm]',
                title=f'(a) 10 km/h, alpha = {alpha:g}: impacts die out, contact restored')
    high = simulate(params, kmh_to_mps(40.0), RUN_S)
    t = np.linspace(10.0, 10.2, 4001)
    axes[1].plot(t, high.sample(t).gap_m * 1e3, lw=0.8)
    it = [i.t_s for i in high.impacts if 10.0 <= i.t_s <= 10.2]
    axes[1].plot(it, np.zeros(len(it)), 'rv', ms=5, label='impacts')
    axes[1].set(xlabel='t [s]', ylabel='gap [mm]',
                title='(b) 40 km/h, short time scale: one impact per corrugation period')
    axes[1].legend(loc='upper right')
    ti = np.array([i.t_s for i in high.impacts])
    ui = np.array([i.approach_velocity_mps for i in high.impacts])
    axes[2].plot(ti, ui * 1e3, '.', ms=1.5)
    axes[2].set(xlabel='t [s]', ylabel='impact approach velocity [mm/s]',
                title='(c) 40 km/h, long time scale: slow modulation of the impacts')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main() -> None:
    rows = [scan_row(a) for a in ALPHAS]
    out = ROOT / 'docs' / 'restitution_scan.csv'
    with out.open('w', newline='') as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f'{v:.6g}' if isinstance(v, float) else v)
                             for k, v in row.items()})
    for row in rows:
        print(' '.join(f'{k}={v:.4g}' if isinstance(v, float) else f'{k}={v}'
                       for k, v in row.items()))
    for alpha in (0.2, 0.3, 0.5):
        figure(alpha, ROOT / 'docs' / 'figures' / f'restitution_{alpha:g}.png')
    print(f'wrote {out} and docs/figures/restitution_*.png')


if __name__ == '__main__':
    main()

"""Benchmark of the exact simulator core against a solve_ivp event-based baseline.

Measures, in one run and side by side on one core (CPU time, best of 3):
* simulated seconds per CPU second of panto_ros.core at 10, 26 and 40 km/h;
* the same for scipy.integrate.solve_ivp (DOP853, terminal events, restart after each
  impact; test/core/ivp_reference.py, written independently from the paper's equations),
  at tolerances tight enough to reproduce our impact times (matched accuracy);
* the event-time agreement between the two.

    tools/run.sh python bench/bench_core.py > docs/bench_core.txt
"""

from __future__ import annotations

import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'test'))

from core.ivp_reference import run_reference  # noqa: E402

from panto_ros.core.parameters import PantographParameters  # noqa: E402
from panto_ros.core.simulator import ImpactOscillator  # noqa: E402
from panto_ros.core.units import kmh_to_mps  # noqa: E402

TABLE1 = dict(m_e=10.0, m_b=3000.0, k_p=15000.0, k_s=30000.0, a=0.25e-3, lam=0.20, d_s=4e-3)


def cpu(fn, repeat: int = 3):  # noqa: ANN001, ANN201
    """(best CPU seconds, result) of fn()."""
    best, out = float('inf'), None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def ours(speed_kmh: float, horizon_s: float) -> list:  # noqa: ANN001
    osc = ImpactOscillator(PantographParameters(), kmh_to_mps(speed_kmh))
    return osc.advance_to(horizon_s).impacts


def main() -> None:
    alpha = PantographParameters().restitution
    print(
        f'panto_ros core benchmark  python {platform.python_version()}  '
        f'{platform.machine()}  restitution {alpha}'
    )
    print('CPU time, best of 3, one core. "x real time" = simulated s / CPU s.\n')
    print('1. Our solver alone (long horizons)')
    for kmh, horizon in ((10.0, 600.0), (26.0, 60.0), (40.0, 60.0)):
        secs, impacts = cpu(lambda: ours(kmh, horizon))
        print(
            f'   {kmh:5.1f} km/h  {horizon:6.0f} s simulated  {len(impacts):6d} impacts  '
            f'{secs:7.3f} CPU s  {horizon / secs:10.0f} x real time'
        )
    print('\n2. Side by side with solve_ivp (DOP853 + events) on the same horizon')
    for kmh, horizon, rtol in (
        (10.0, 5.0, 1e-12),
        (26.0, 2.0, 1e-12),
        (40.0, 2.0, 1e-12),
        (40.0, 2.0, 1e-13),
    ):
        t_ours, imp = cpu(lambda: ours(kmh, horizon))
        t_ref, ref = cpu(
            lambda: run_reference(
                **TABLE1,
                alpha=alpha,
                speed_mps=kmh_to_mps(kmh),
                t_end_s=horizon,
                rtol=rtol,
                atol=rtol * 1e-2,
                stick_below_mps=1e-6,
            ),
            repeat=1,
        )
        a = np.array([i.t_s for i in imp])
        b = np.array(ref.impact_t_s)
        n = min(len(a), len(b))
        diff = np.abs(a[:n] - b[:n])
        agree = int(np.argmax(diff > 1e-9)) if (diff > 1e-9).any() else n
        print(
            f'   {kmh:5.1f} km/h {horizon:4.0f} s rtol {rtol:.0e}: ours {len(a):5d} impacts '
            f'{t_ours:7.4f} s ({horizon / t_ours:7.0f} x rt) | solve_ivp {len(b):5d} impacts '
            f'{t_ref:7.3f} s ({horizon / t_ref:6.1f} x rt) | speed-up {t_ref / t_ours:6.1f} x '
            f'| first {agree} impact times agree to 1e-9 s (max diff there '
            f'{diff[:agree].max() if agree else 0:.1e} s)'
        )


if __name__ == '__main__':
    main()

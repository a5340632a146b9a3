"""``panto simulate`` and ``panto critical-speed``: real subprocesses, files checked."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from panto_ros.core.output import load_result

PANTO = shutil.which('panto')
pytestmark = pytest.mark.skipif(PANTO is None, reason='panto is not on PATH (source tools/env.sh)')


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([PANTO, *args], capture_output=True, text=True, timeout=120)


def test_simulate_writes_impacts_summary_and_states(tmp_path: Path) -> None:
    proc = run('simulate', '--speed-kmh', '40', '--duration', '2', '--restitution', '0.2',
               '--out', str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    with (tmp_path / 'impacts.csv').open() as fh:
        rows = list(csv.DictReader(fh))
    assert {'t_s', 'approach_velocity_mps'} <= set(rows[0])
    t = np.array([float(r['t_s']) for r in rows])
    period = 0.2 / (40 / 3.6)
    np.testing.assert_allclose(np.diff(t[5:]), period, rtol=1e-2)   # one per period
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['n_impacts'] == len(rows)
    assert summary['final_in_contact'] is False
    assert summary['n_contact_losses'] >= len(rows) - 1
    assert summary['critical_speed_kmh'] == pytest.approx(25.495, abs=1e-3)
    data = load_result(tmp_path)
    assert len(data['states']['t_s']) == 2001                       # 1 kHz, both ends
    assert data['states']['gap_m'].min() >= -1e-15


def test_simulate_below_the_critical_speed_restores_contact(tmp_path: Path) -> None:
    proc = run('simulate', '--speed-kmh', '10', '--duration', '3', '--out', str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['final_in_contact'] is True and summary['last_impact_s'] < 0.05


def test_table_1_parameters_are_options(tmp_path: Path) -> None:
    proc = run('simulate', '--speed-kmh', '30', '--duration', '1', '--corrugation-amplitude-m',
               '0', '--out', str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['parameters']['corrugation_amplitude_m'] == 0.0
    assert summary['critical_speed_kmh'] == 'inf'


@pytest.mark.parametrize('args, fragment', [
    (('--restitution', '1.5'), 'restitution = 1.5'),
    (('--strip-mass-kg', '-1'), 'strip_mass_kg = -1.0'),
    (('--speed-kmh', 'nan'), 'speed'),
    (('--duration', '-2'), 'duration'),
])
def test_bad_values_exit_2_with_a_reason(tmp_path: Path, args: tuple[str, ...],
                                         fragment: str) -> None:
    proc = run('simulate', *args, '--out', str(tmp_path / 'x'))
    assert proc.returncode == 2
    assert fragment in proc.stderr
    assert 'Traceback' not in proc.stderr
    assert not (tmp_path / 'x').exists()


def test_a_malformed_schedule_names_the_entry(tmp_path: Path) -> None:
    bad = tmp_path / 'bad.yaml'
    bad.write_text('- {t: 1, speed_kmh: 10}\n- {t: 0.5, speed_kmh: 20}\n')
    proc = run('simulate', '--schedule', str(bad), '--duration', '2', '--out', str(tmp_path))
    assert proc.returncode == 2 and 'entry 1' in proc.stderr


def test_critical_speed_json() -> None:
    proc = run('critical-speed', '--json')
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data['critical_speed_kmh'] == pytest.approx(25.495, abs=1e-3)
    assert data['natural_frequencies_hz']['contact_body'] == pytest.approx(0.6164, abs=1e-4)
    low = json.loads(run('critical-speed', '--json', '--corrugation-amplitude-m', '0.0004')
                     .stdout)
    assert low['critical_speed_kmh'] < data['critical_speed_kmh']

"""The demo's own helpers, and (slow) the whole demo end to end."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from panto_ros import demo
from panto_ros.analysis.sources import RunData
from panto_ros.core.units import kmh_to_mps

from .analysis_helpers import PARAMS

ROOT = Path(__file__).resolve().parents[2]
needs_scenarios = pytest.mark.skipif(not (ROOT / 'scenarios' / 'default.yaml').is_file(),
                                     reason='scenarios/ not in this checkout')


@needs_scenarios
def test_the_default_scenario_is_read_as_the_ramp_it_describes():
    scen = demo.read_scenario(ROOT / 'scenarios' / 'default.yaml')
    assert scen.duration_s == 30.0
    assert scen.schedule.speed_at(0.0) == pytest.approx(0.0, abs=kmh_to_mps(0.1))
    assert scen.schedule.speed_at(25.0) == pytest.approx(kmh_to_mps(40.0))
    assert scen.params == PARAMS


def test_the_final_hold_starts_at_the_last_speed_change():
    t = np.arange(10) * 1.0
    v = np.array([0, 1, 2, 3, 4, 5, 5, 5, 5, 5], dtype=float)
    states = {'t_s': t, 'speed_mps': v}
    run = RunData(states, {}, np.zeros((0, 2)), PARAMS, True, 'synthetic')
    assert demo.final_hold_start_s(run) == 5.0


@needs_scenarios
@pytest.mark.slow
def test_the_demo_lists_only_files_it_wrote_and_prints_a_summary(tmp_path, capfd):
    code = demo.main(['--out', str(tmp_path / 'demo'), '--sweep-step-kmh', '10',
                      '--sweep-duration', '2'])
    out = capfd.readouterr().out
    listed = re.findall(r'^  \S+\s+(\S+)$', out.split('\nfiles:\n')[1], flags=re.M)
    assert listed and all((ROOT / p if not Path(p).is_absolute() else Path(p)).exists()
                          for p in listed)
    assert 'analytic critical speed (steady state, A = 0):       25.495 km/h' in out
    assert 'observed onset of persistent impacts in the ramp:' in out
    assert (tmp_path / 'demo' / 'report.html').is_file()
    assert code in (0, 1)
    assert (code == 0) == ('demo complete' in out)

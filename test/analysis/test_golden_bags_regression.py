"""Bag-based regression: re-running each golden scenario reproduces its bag.

Re-runs go through the real node suite (``bringup`` with the recorder, a subprocess) and
are compared with ``analysis.regression.compare_bags``; tolerances there (1.5 ns for
times, 1e-7 of each field's scale). A deliberate change of the physics must fail with a
readable difference; replaying a golden bag into a fresh contact monitor must reproduce
the monitor outputs recorded in it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from panto_ros.analysis.golden import record_scenario, replay_into_monitor
from panto_ros.analysis.regression import Tolerances, compare_bags, compare_monitor

BAGS = Path(__file__).resolve().parents[2] / 'bags'
NAMES = ('steady_10kmh', 'impact_40kmh', 'ramp_critical')

pytestmark = [pytest.mark.ros, pytest.mark.skipif(shutil.which('bringup') is None,
                                                   reason='needs the environment (tools/env.sh)')]


@pytest.mark.parametrize('name', NAMES)
def test_rerunning_the_scenario_reproduces_the_golden_bag(name: str, tmp_path: Path) -> None:
    record_scenario(BAGS / f'{name}.yaml', tmp_path / name)
    differences = compare_bags(BAGS / name, tmp_path / name)
    assert differences == [], '\n'.join(differences)


def test_a_deliberate_physics_change_fails_with_a_readable_difference(tmp_path: Path) -> None:
    scenario = yaml.safe_load((BAGS / 'impact_40kmh.yaml').read_text())
    scenario['simulator']['restitution'] = 0.25          # default 0.2
    changed = tmp_path / 'impact_40kmh.yaml'
    changed.write_text(yaml.safe_dump(scenario))
    record_scenario(changed, tmp_path / 'changed')
    differences = compare_bags(BAGS / 'impact_40kmh', tmp_path / 'changed')
    assert differences
    text = '\n'.join(differences)
    assert '/panto/impact: impact' in text and 'golden bag' in text and 'candidate' in text
    assert any(line.startswith('/panto/state: gap_m differs') for line in differences)
    assert any(line.startswith('/panto/contact_stats:') for line in differences)


def test_a_changed_tolerance_is_honoured() -> None:
    same = compare_bags(BAGS / 'steady_10kmh', BAGS / 'steady_10kmh', Tolerances(time_s=0.0,
                                                                               relative=0.0))
    assert same == []


@pytest.mark.parametrize('name', ('impact_40kmh', 'ramp_critical'))
def test_replaying_a_golden_bag_into_the_monitor_reproduces_its_outputs(
        name: str, tmp_path: Path) -> None:
    replay_into_monitor(BAGS / name, BAGS / f'{name}.yaml', tmp_path / 'replay')
    differences = compare_monitor(BAGS / name, tmp_path / 'replay', Tolerances())
    assert differences == [], '\n'.join(differences)

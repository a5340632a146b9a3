"""bringup: the suite of a scenario in one process, deterministic, stopping by itself."""

from __future__ import annotations

from pathlib import Path

import pytest

from panto_ros.nodes.bringup import Scenario, ScenarioError, load_scenario, main

ROOT = Path(__file__).resolve().parents[2]


def test_default_scenario_file():
    scenario = load_scenario(ROOT / 'scenarios' / 'default.yaml')
    assert scenario.simulator['duration_s'] == 30.0
    assert scenario.simulator['real_time_factor'] == 0.0
    assert scenario.simulator['initial_speed_kmh'] == 0.0
    assert scenario.speed['times_s'] == [20.0, 30.0]
    assert scenario.speed['modes'] == ['ramp', 'hold']
    assert scenario.record is None
    for path in sorted((ROOT / 'scenarios').glob('*.yaml')):
        assert isinstance(load_scenario(path), Scenario)


@pytest.mark.parametrize('text, words', [
    ('simulator: {duration_s: 1.0}\nspeeed: {}\n', ['unknown section', 'speeed']),
    ('simulator: 5\n', ['simulator', 'mapping']),
    ('speed: {schedule: [{t: x, speed_kmh: 5}]}\n', ['schedule', "'t'"]),
    ('[1, 2]\n', ['mapping']),
])
def test_bad_scenarios(tmp_path, text, words):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    for word in words:
        assert word in str(info.value)
    assert main(['--scenario', str(path)]) == 1


@pytest.mark.ros
def test_bringup_runs_the_default_ramp_like_the_core(ros_context, tmp_path):
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.core.schedule import SpeedSchedule
    from panto_ros.nodes.bringup import Bringup

    scenario = load_scenario(ROOT / 'scenarios' / 'default.yaml')
    # 4 s of a steeper ramp: 0 -> 40 km/h over 2 s, so impacts start within the run
    scenario.simulator['duration_s'] = 4.0
    scenario.speed['times_s'] = [2.0, 4.0]
    scenario.record = {'output': str(tmp_path / 'bag')}
    bringup = Bringup(scenario, context=ros_context)
    try:
        result = bringup.run()
    finally:
        bringup.close()
    core = simulate(PantographParameters(), SpeedSchedule.from_entries(
        [{'t': 2.0, 'speed_kmh': 40.0, 'mode': 'ramp'}, {'t': 4.0, 'speed_kmh': 40.0}]), 4.0)
    assert result['samples'] == 4001 and result['drained']
    assert result['impacts'] == len(core.impacts) > 0
    assert result['monitor_samples'] == 4001 and result['missing_samples'] == 0
    ended = [loss for loss in core.contact_losses() if loss[1] < 4.0]
    assert result['contact_losses'] == len(ended)
    assert result['recorded']['/panto/state'] == 4001
    assert (tmp_path / 'bag' / 'metadata.yaml').is_file()
    import json

    saved = json.loads((tmp_path / 'bag' / 'parameters.json').read_text())
    assert saved['parameters'] == PantographParameters().as_dict()

"""speed_command: schedule parsing with located errors, programmes that reproduce the core
schedule, and a mid-run speed change over the middleware at the commanded time."""

from __future__ import annotations

import pytest
from conftest import spin_until

from nodes.test_simulator import make_simulator, run_to_end
from panto_ros.core.schedule import ScheduleError, SpeedPoint, SpeedSchedule
from panto_ros.nodes.speed_command import parse_schedule, schedule_commands

GOOD = """\
initial_speed_kmh: 10.0
schedule:
  - {t: 0.5, speed_kmh: 20.0, mode: hold}
  - {t: 1.0, speed_kmh: 40.0, mode: ramp}
"""


def test_parse_schedule():
    schedule = parse_schedule(GOOD)
    assert schedule.initial_speed_mps == pytest.approx(10 / 3.6)
    assert [(p.t_s, p.mode) for p in schedule.points] == [(0.5, 'hold'), (1.0, 'ramp')]
    bare = parse_schedule('- {t: 1.0, speed_kmh: 5.0}\n')
    assert bare.points == (SpeedPoint(1.0, 5.0 / 3.6, 'hold'),)


@pytest.mark.parametrize('text, words', [
    ('- {t: 1.0, speed_kmh: 5.0}\n- {t: 2.0, speed_kmh: 9.0, mode: jump}\n',
     ['s.yaml:2', 'entry 1', 'jump']),
    ('- {t: 1.0, speed_kmh: 5.0}\n- {t: 0.5, speed_kmh: 9.0}\n', ['s.yaml:2', 'entry 1']),
    ('- {t: 1.0}\n', ['s.yaml:1', 'entry 0', 'speed_kmh']),
    ('- {t: 1.0, speed_kmh: -5.0}\n', ['entry 0', '>= 0']),
    ('- {t: 1.0, speed_kmh: .nan}\n', ['entry 0']),
    ('- {t: 1.0, speed_kmh: 900.0}\n', ['entry 0', 'maximum']),
    ('- {t: 1.0, speed_kmh: 5.0, colour: red}\n', ['entry 0', 'colour']),
    ('- {t: one, speed_kmh: 5.0}\n', ['entry 0']),
    ('speed: 5\n', ['unknown key']),
    ('42\n', ['expected a list']),
    ('- [unclosed\n', ['not valid YAML']),
])
def test_malformed_schedules_name_the_entry(text, words):
    with pytest.raises(ScheduleError) as info:
        parse_schedule(text, 's.yaml')
    for word in words:
        assert word in str(info.value)


def test_schedule_commands_reproduce_the_core_schedule():
    from panto_ros.core.schedule import ramp_at_rate

    schedule = parse_schedule(GOOD)
    commands = schedule_commands(schedule)
    assert commands[0] == (0.0, schedule.initial_speed_mps, 0.0)
    assert commands[1] == (0.5, 20 / 3.6, 0.0)
    t0, target, rate = commands[2]
    assert t0 == 0.5 and target == 40 / 3.6
    steps = ramp_at_rate(t0, 20 / 3.6, target, rate)
    core = [c for c in schedule.changes() if c[0] >= 0.5][1:]
    assert len(steps) == len(core)
    for (ta, va), (tb, vb) in zip(steps, core):
        assert ta == pytest.approx(tb, abs=1e-15) and va == pytest.approx(vb, rel=1e-14)


@pytest.mark.ros
def test_speed_change_mid_run_applies_at_the_commanded_time(ros_context, ros_executor,
                                                             add_node, listener, unique_name):
    from rclpy.parameter import Parameter

    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.nodes.speed_command import SpeedCommandNode

    # the command node first: its transient-local programme reaches the later simulator
    speed = add_node(SpeedCommandNode(f'{unique_name}_speed', context=ros_context,
                                      parameter_overrides=[
                                          Parameter('initial_speed_kmh', value=10.0),
                                          Parameter('times_s', value=[0.3]),
                                          Parameter('speeds_kmh', value=[40.0])]))
    assert len(speed.commands) == 2
    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=10.0,
                         real_time_factor=0.0, duration_s=0.8, min_state_subscribers=1,
                         min_impact_subscribers=1, autostart=False)
    assert spin_until(ros_executor, lambda: sim.commands_received == 2, 10.0)
    sim.start()
    run_to_end(ros_executor, sim, listener)
    first40 = next(m for m in listener.states if abs(m.speed_mps - 40 / 3.6) < 1e-12)
    assert first40.header.stamp.sec == 0 and first40.header.stamp.nanosec == 300_000_000
    core = simulate(PantographParameters(),
                    SpeedSchedule(10 / 3.6, [SpeedPoint(0.3, 40 / 3.6)]), 0.8)
    assert [(m.impact_index, m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
             m.approach_velocity_mps) for m in listener.impacts] == [
        (i.index, round(i.t_s * 1e9), i.approach_velocity_mps) for i in core.impacts]
    assert any(m.cause == 1 for m in listener.impacts) or core.impacts


@pytest.mark.ros
def test_malformed_schedule_file(ros_context, ros_executor, add_node, tmp_path, unique_name):
    from rclpy.parameter import Parameter

    from panto_ros.nodes.speed_command import SpeedCommandNode, main

    bad = tmp_path / 'bad.yaml'
    bad.write_text('- {t: 1.0, speed_kmh: 5.0}\n- {t: 2.0, speed_kmh: fast}\n')
    from rclpy.exceptions import ParameterException

    with pytest.raises((ScheduleError, ParameterException), match=r'bad.yaml:2: schedule entry 1'):
        SpeedCommandNode(f'{unique_name}_bad', context=ros_context,
                         parameter_overrides=[Parameter('schedule_file', value=str(bad))])
    assert main(['--ros-args', '-p', f'schedule_file:={bad}']) == 1

    # at runtime: refused with the reason, the node keeps its programme
    good = tmp_path / 'good.yaml'
    good.write_text('- {t: 1.0, speed_kmh: 5.0}\n')
    node = add_node(SpeedCommandNode(f'{unique_name}_ok', context=ros_context,
                                     parameter_overrides=[
                                         Parameter('schedule_file', value=str(good))]))
    result = node.set_parameters([Parameter('schedule_file', value=str(bad))])[0]
    assert not result.successful and 'entry 1' in result.reason
    assert node.get_parameter('schedule_file').value == str(good)
    assert len(node.commands) == 2

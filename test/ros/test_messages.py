"""ros/: stamps, message building from core records, descriptors from the core ranges,
and the generic message -> plain data conversion."""

from __future__ import annotations

import math

import pytest

pytestmark = pytest.mark.ros


@pytest.mark.parametrize('t', [0.0, 1e-9, 0.3, 0.1 + 0.2, 12.099, 1234.5678901234, 3.0])
def test_stamp_round_trip(t):
    from panto_ros.ros.messages import seconds, stamp

    s = stamp(t)
    assert 0 <= s.nanosec < 10**9
    assert abs(seconds(s) - t) <= 0.5e-9 + 1e-15 * t
    assert seconds(stamp(seconds(s))) == seconds(s)
    assert seconds(stamp(0.3)) == 0.3                # ns -> s is the nearest double


def test_messages_from_core_records():
    from panto_msgs.msg import ImpactEvent
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.ros import messages

    run = simulate(PantographParameters(), 40 / 3.6, 0.1)
    s = run.sample_uniform(1e-3)
    msgs = messages.state_messages(s, 0, [0] * len(s), 'panto')
    assert [m.sequence for m in msgs] == list(range(101))
    assert msgs[50].strip_displacement_m == s.strip_displacement_m[50]
    assert msgs[50].in_contact == bool(s.in_contact[50])
    imp = run.impacts[0]
    msg = messages.impact_message(imp, 0.2)
    assert msg.cause == ImpactEvent.CAUSE_GAP_CLOSURE or imp.cause.value != 'gap_closure'
    assert msg.impulse_ns == imp.impulse_ns and msg.restitution == 0.2
    rec = messages.impact_record(msg)
    assert rec.index == imp.index and rec.approach_velocity_mps == imp.approach_velocity_mps


def test_descriptors_follow_the_core_ranges():
    from rcl_interfaces.msg import ParameterType

    from panto_ros.core.parameters import PARAMETER_RANGES
    from panto_ros.ros.parameters import model_specs

    specs = {s.name: s for s in model_specs()}
    assert set(specs) == set(PARAMETER_RANGES)
    for name, (low, high, _, _, unit) in PARAMETER_RANGES.items():
        desc = specs[name].descriptor()
        assert desc.type == ParameterType.PARAMETER_DOUBLE
        assert f'[{unit}]' in desc.description
        assert desc.floating_point_range[0].from_value == low
        if math.isfinite(high):
            assert desc.floating_point_range[0].to_value == high
    assert specs['strip_mass_kg'].check(0.0) is not None      # (0, inf): 0 refused
    assert specs['restitution'].check(1.0) is None
    assert 'type' in specs['restitution'].check('high')
    assert 'finite' in specs['restitution'].check(math.nan)


def test_to_plain_any_message():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from panto_msgs.msg import ContactStatistics, SpeedCommand
    from panto_ros.ros import messages
    from panto_ros.ros.convert import message_class, to_plain

    cmd = to_plain(messages.speed_command(1.5, 2.0, 3.25, 0.5))
    assert cmd == {'header': {'stamp': {'sec': 1, 'nanosec': 500_000_000}, 'frame_id': 'panto'},
                   'target_speed_mps': 2.0, 'apply_at': {'sec': 3, 'nanosec': 250_000_000},
                   'ramp_rate_mps2': 0.5}
    diag = DiagnosticArray(status=[DiagnosticStatus(level=b'\x02', name='n', values=[
        KeyValue(key='k', value='v')])])
    plain = to_plain(diag)
    assert plain['status'][0]['level'] == 2 and plain['status'][0]['values'] == [
        {'key': 'k', 'value': 'v'}]
    assert list(to_plain(ContactStatistics())) == list(
        ContactStatistics.get_fields_and_field_types())
    assert message_class('panto_msgs/msg/SpeedCommand') is SpeedCommand
    assert message_class('panto_msgs/SpeedCommand') is SpeedCommand
    with pytest.raises(ValueError):
        message_class('nope/msg/Nothing')

"""Speed schedules: steps, ramps with exact phase, clear errors naming the entry."""

from __future__ import annotations

import pytest

from panto_ros.core.schedule import (
    ScheduleError,
    SpeedPoint,
    SpeedSchedule,
    ramp_at_rate,
    ramp_steps,
)


def test_a_ramp_travels_exactly_the_distance_of_the_continuous_ramp() -> None:
    steps = ramp_steps(2.0, 1.0, 11.0, 1.234, step_s=0.01)
    assert steps[0][0] == 2.0 and steps[-1] == (2.0 + 1.234, 11.0)
    distance = sum(v * (t1 - t0) for (t0, v), (t1, _) in zip(steps[:-1], steps[1:]))
    assert distance == pytest.approx((1.0 + 11.0) / 2 * 1.234, rel=1e-12)
    speeds = [v for _, v in steps[:-1]]
    assert speeds == sorted(speeds) and max(speeds) < 11.0


def test_ramp_at_rate_and_its_refusals() -> None:
    steps = ramp_at_rate(0.0, 0.0, 10.0, 2.0)
    assert steps[-1] == (5.0, 10.0)
    with pytest.raises(Exception, match='ramp rate'):
        ramp_at_rate(0.0, 0.0, 10.0, 0.0)


def test_schedule_changes_and_speed_at() -> None:
    s = SpeedSchedule(0.0, [SpeedPoint(10.0, 5.0, 'ramp'), SpeedPoint(20.0, 5.0),
                            SpeedPoint(25.0, 1.0)])
    assert s.speed_at(5.0) == pytest.approx(2.5, abs=0.01)
    assert s.speed_at(21.0) == 5.0 and s.speed_at(30.0) == 1.0


@pytest.mark.parametrize('entries, fragment', [
    ([{'t': 1, 'speed_kmh': 10}, {'t': 0.5, 'speed_kmh': 20}], 'entry 1: time 0.5'),
    ([{'t': 1, 'speed_kmh': -3}], 'entry 0: speed'),
    ([{'t': 1}], "entry 0: missing key 'speed_kmh'"),
    ([{'t': 1, 'speed_kmh': 5, 'mode': 'jump'}], "entry 0: mode 'jump'"),
    ([{'t': 1, 'speed_kmh': 5, 'sped': 3}], 'entry 0: unknown key'),
    ([{'t': 'soon', 'speed_kmh': 5}], 'entry 0'),
    (['fast'], 'entry 0: expected a mapping'),
    ([{'t': float('nan'), 'speed_kmh': 5}], 'entry 0: time nan'),
])
def test_malformed_entries_are_refused_naming_the_entry(entries: list, fragment: str) -> None:
    with pytest.raises(ScheduleError) as err:
        SpeedSchedule.from_entries(entries)
    assert fragment in str(err.value)

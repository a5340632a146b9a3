"""Speed schedules: piecewise-constant speed with continuous phase, and discretised ramps.

A ramp from v0 to v1 is replaced by steps of ``ramp_step_s`` (default 10 ms, the last one
shorter), each at the speed the linear ramp has at the step's midpoint. The distance
travelled -- hence the corrugation phase -- at the end of each step is then exactly that of
the continuous ramp; the speed error is at most rate * ramp_step_s / 2. Ramp steps are
flagged as such: the integrator lets the strip follow the line through them (a continuous
ramp has no velocity jump), whereas a commanded step in contact is an impact.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import NamedTuple

from panto_ros.core.parameters import ParameterError
from panto_ros.core.units import kmh_to_mps

#: default ramp discretisation step [s]
RAMP_STEP_S = 0.01


class ScheduleError(ValueError):
    """A malformed schedule; the message names the entry."""


class SpeedChange(NamedTuple):
    """The speed becomes ``speed_mps`` at ``t_s``; ``ramp_step``: a step of a discretised ramp."""

    t_s: float
    speed_mps: float
    ramp_step: bool


@dataclass(frozen=True, slots=True)
class SpeedPoint:
    """Reach ``speed_mps`` at ``t_s``: by a step at t_s ('hold') or a linear ramp ('ramp')."""

    t_s: float
    speed_mps: float
    mode: str = 'hold'


def ramp_steps(t0_s: float, v0_mps: float, v1_mps: float, duration_s: float,
               step_s: float = RAMP_STEP_S) -> list[tuple[float, float]]:
    """(time [s], speed [m/s]) steps approximating a linear ramp v0 -> v1 over duration_s."""
    if duration_s <= 0.0:
        return [(t0_s, v1_mps)]
    n = max(1, math.ceil(duration_s / step_s - 1e-9))
    steps = []
    for k in range(n):
        a = k * step_s
        b = min((k + 1) * step_s, duration_s)
        frac = 0.5 * (a + b) / duration_s
        steps.append((t0_s + a, v0_mps + (v1_mps - v0_mps) * frac))
    steps.append((t0_s + duration_s, v1_mps))
    return steps


def ramp_at_rate(t0_s: float, v0_mps: float, v1_mps: float, rate_mps2: float,
                 step_s: float = RAMP_STEP_S) -> list[tuple[float, float]]:
    """Steps of a ramp from v0 to v1 at ``rate_mps2`` (> 0) starting at t0_s."""
    if not (math.isfinite(rate_mps2) and rate_mps2 > 0.0):
        raise ParameterError(f'ramp rate {rate_mps2!r} m/s^2 must be finite and > 0')
    return ramp_steps(t0_s, v0_mps, v1_mps, abs(v1_mps - v0_mps) / rate_mps2, step_s)


class SpeedSchedule:
    """Running speed against time: an initial speed and a sorted list of SpeedPoints."""

    def __init__(self, initial_speed_mps: float, points: Iterable[SpeedPoint] = (),
                 ramp_step_s: float = RAMP_STEP_S) -> None:
        self.initial_speed_mps = _speed(initial_speed_mps, 'initial speed')
        self.points = tuple(points)
        if not (math.isfinite(ramp_step_s) and ramp_step_s > 0.0):
            raise ScheduleError(f'ramp_step_s = {ramp_step_s!r} must be finite and > 0')
        self.ramp_step_s = float(ramp_step_s)
        last = 0.0
        for i, point in enumerate(self.points):
            where = f'schedule entry {i}'
            if point.mode not in ('hold', 'ramp'):
                raise ScheduleError(f"{where}: mode {point.mode!r} is not 'hold' or 'ramp'")
            if not (math.isfinite(point.t_s) and point.t_s >= last):
                raise ScheduleError(
                    f'{where}: time {point.t_s!r} s must be finite and not before {last} s')
            _speed(point.speed_mps, where)
            last = point.t_s

    @staticmethod
    def constant(speed_mps: float) -> SpeedSchedule:
        """A constant speed."""
        return SpeedSchedule(speed_mps)

    @staticmethod
    def from_entries(entries: Iterable[Mapping[str, object]], initial_speed_kmh: float = 0.0,
                     ramp_step_s: float = RAMP_STEP_S) -> SpeedSchedule:
        """From dicts ``{t: s, speed_kmh: km/h, mode: hold|ramp}`` (the YAML schedule form)."""
        points = []
        for i, entry in enumerate(entries):
            if not isinstance(entry, Mapping):
                raise ScheduleError(f'schedule entry {i}: expected a mapping, got {entry!r}')
            unknown = set(entry) - {'t', 'speed_kmh', 'mode'}
            if unknown:
                raise ScheduleError(f'schedule entry {i}: unknown key(s) {sorted(unknown)}')
            try:
                t = float(entry['t'])  # type: ignore[arg-type]
                v = kmh_to_mps(float(entry['speed_kmh']))  # type: ignore[arg-type]
            except KeyError as err:
                raise ScheduleError(f'schedule entry {i}: missing key {err}') from err
            except (TypeError, ValueError) as err:
                raise ScheduleError(f'schedule entry {i}: {err}') from err
            points.append(SpeedPoint(t, v, str(entry.get('mode', 'hold'))))
        return SpeedSchedule(kmh_to_mps(initial_speed_kmh), points, ramp_step_s)

    def speed_changes(self) -> list[SpeedChange]:
        """All speed changes, ramps discretised (and flagged), sorted by time."""
        out: list[SpeedChange] = []
        t_prev, v_prev = 0.0, self.initial_speed_mps
        for point in self.points:
            if point.mode == 'ramp':
                out += [SpeedChange(t, v, True) for t, v in ramp_steps(
                    t_prev, v_prev, point.speed_mps, point.t_s - t_prev, self.ramp_step_s)]
            else:
                out.append(SpeedChange(point.t_s, point.speed_mps, False))
            t_prev, v_prev = point.t_s, point.speed_mps
        return out

    def changes(self) -> list[tuple[float, float]]:
        """All (time [s], speed [m/s]) changes, ramps discretised, sorted by time."""
        return [(c.t_s, c.speed_mps) for c in self.speed_changes()]

    def speed_at(self, t_s: float) -> float:
        """Speed [m/s] in force at t_s (after the discretisation)."""
        v = self.initial_speed_mps
        for t, speed in self.changes():
            if t > t_s:
                break
            v = speed
        return v


def _speed(value: float, where: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as err:
        raise ScheduleError(f'{where}: speed {value!r} is not a number') from err
    if not (math.isfinite(v) and v >= 0.0):
        raise ScheduleError(f'{where}: speed {value!r} must be finite and >= 0')
    return v

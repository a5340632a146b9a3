"""THE one place that builds panto_msgs messages from core and monitor records (SI).

Stamps are simulation time. ``stamp`` rounds a time in seconds to the nearest nanosecond
(the resolution of builtin_interfaces/Time); ``seconds`` is its inverse.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header

from panto_msgs.msg import (
    ContactLossEvent,
    ContactStatistics,
    ImpactEvent,
    PantographState,
    SpeedCommand,
)
from panto_ros.core.simulator import Impact, ImpactCause, StateSamples
from panto_ros.monitor.quality import Check, Level
from panto_ros.monitor.records import (
    ContactLoss,
    ContactStats,
    ImpactRecord,
    StateRecord,
    rebounds,
)

#: frame_id of every panto message unless configured otherwise
DEFAULT_FRAME_ID = 'panto'

_CAUSES = {
    ImpactCause.GAP_CLOSURE: ImpactEvent.CAUSE_GAP_CLOSURE,
    ImpactCause.SPEED_CHANGE: ImpactEvent.CAUSE_SPEED_CHANGE,
    ImpactCause.INITIAL_STATE: ImpactEvent.CAUSE_INITIAL_STATE,
}


def stamp(t_s: float) -> Time:
    """builtin_interfaces/Time of a simulation time t_s [s] >= 0, rounded to 1 ns."""
    total = round(t_s * 1e9) if t_s < 9e9 else int(t_s) * 10**9
    sec, nanosec = divmod(int(total), 10**9)
    return Time(sec=sec, nanosec=nanosec)


def seconds(time: Time) -> float:
    """A builtin_interfaces/Time as seconds [s] (the double nearest to it for t < 2^53 ns)."""
    return (time.sec * 10**9 + time.nanosec) / 1e9


def header(t_s: float, frame_id: str = DEFAULT_FRAME_ID) -> Header:
    """A std_msgs/Header stamped with simulation time t_s [s]."""
    return Header(stamp=stamp(t_s), frame_id=frame_id)


def state_messages(samples: StateSamples, first_sequence: int, impact_counts: list[int],
                   frame_id: str = DEFAULT_FRAME_ID) -> list[PantographState]:
    """PantographState messages of consecutive samples.

    Args:
        samples: The samples (core dense output).
        first_sequence: Sequence number of the first sample.
        impact_counts: Impacts up to each sample's time, one per sample.
        frame_id: Header frame.
    """
    cols = {name: getattr(samples, name).tolist() for name in StateSamples.FIELDS}
    out = []
    for i, t in enumerate(cols['t_s']):
        out.append(PantographState(
            header=header(t, frame_id), sequence=first_sequence + i,
            speed_mps=cols['speed_mps'][i],
            strip_displacement_m=cols['strip_displacement_m'][i],
            strip_velocity_mps=cols['strip_velocity_mps'][i],
            body_displacement_m=cols['body_displacement_m'][i],
            body_velocity_mps=cols['body_velocity_mps'][i],
            line_displacement_m=cols['line_displacement_m'][i],
            line_velocity_mps=cols['line_velocity_mps'][i],
            gap_m=cols['gap_m'][i], contact_force_n=cols['contact_force_n'][i],
            in_contact=bool(cols['in_contact'][i]), impact_count=impact_counts[i],
            corrugation_phase_rad=cols['corrugation_phase_rad'][i],
            mechanical_energy_j=cols['mechanical_energy_j'][i]))
    return out


def impact_message(impact: Impact, restitution: float,
                   frame_id: str = DEFAULT_FRAME_ID) -> ImpactEvent:
    """ImpactEvent of a core impact (stamp = impact time rounded to 1 ns)."""
    return ImpactEvent(
        header=header(impact.t_s, frame_id), impact_index=impact.index,
        approach_velocity_mps=impact.approach_velocity_mps,
        strip_velocity_before_mps=impact.strip_velocity_before_mps,
        strip_velocity_after_mps=impact.strip_velocity_after_mps,
        line_velocity_mps=impact.line_velocity_mps, impulse_ns=impact.impulse_ns,
        energy_loss_j=impact.energy_loss_j, restitution=restitution,
        speed_mps=impact.speed_mps, chatter_end=impact.chatter_end,
        cause=_CAUSES[impact.cause])


def clock_message(t_s: float) -> Clock:
    """rosgraph_msgs/Clock at simulation time t_s [s]."""
    return Clock(clock=stamp(t_s))


def speed_command(issued_s: float, target_mps: float, apply_at_s: float,
                  ramp_rate_mps2: float = 0.0, frame_id: str = DEFAULT_FRAME_ID) -> SpeedCommand:
    """A SpeedCommand (speeds m/s, times s of simulation time)."""
    return SpeedCommand(header=header(issued_s, frame_id), target_speed_mps=target_mps,
                        apply_at=stamp(apply_at_s), ramp_rate_mps2=ramp_rate_mps2)


def state_record(msg: PantographState) -> StateRecord:
    """The monitor's view of a PantographState."""
    return StateRecord(
        t_s=seconds(msg.header.stamp), sequence=msg.sequence, in_contact=msg.in_contact,
        contact_force_n=msg.contact_force_n, gap_m=msg.gap_m, speed_mps=msg.speed_mps,
        impact_count=msg.impact_count)


def impact_record(msg: ImpactEvent) -> ImpactRecord:
    """The monitor's view of an ImpactEvent."""
    return ImpactRecord(
        index=msg.impact_index, t_s=seconds(msg.header.stamp),
        approach_velocity_mps=msg.approach_velocity_mps,
        rebound=rebounds(msg.chatter_end, msg.strip_velocity_after_mps, msg.line_velocity_mps),
        speed_mps=msg.speed_mps, gap_closure=msg.cause == ImpactEvent.CAUSE_GAP_CLOSURE)


def loss_message(loss: ContactLoss, frame_id: str = DEFAULT_FRAME_ID) -> ContactLossEvent:
    """ContactLossEvent of a detected loss (stamp = end of the loss)."""
    return ContactLossEvent(
        header=header(loss.end_s, frame_id), event_index=loss.index,
        start=stamp(loss.start_s), end=stamp(loss.end_s), duration_s=loss.duration_s,
        max_gap_m=loss.max_gap_m, impacts=loss.impacts,
        max_approach_velocity_mps=loss.max_approach_velocity_mps, speed_mps=loss.speed_mps,
        is_arc=loss.is_arc)


def statistics_message(stats: ContactStats,
                       frame_id: str = DEFAULT_FRAME_ID) -> ContactStatistics:
    """ContactStatistics of a window (stamp = end of the window)."""
    msg = ContactStatistics(header=header(stats.t_end_s, frame_id))
    for name in ContactStats.__slots__:
        if name != 't_end_s':
            setattr(msg, name, getattr(stats, name))
    return msg


def _kv(key: str, value: float | str) -> KeyValue:
    text = value if isinstance(value, str) else (
        f'{value:.6g}' if math.isfinite(value) else str(value))
    return KeyValue(key=key, value=text)


def diagnostics_message(t_s: float, quality: tuple[Level, str, list[Check]],
                        stats: ContactStats, stream: tuple[Level, str],
                        node_name: str) -> DiagnosticArray:
    """/diagnostics with two statuses: contact quality and state-stream integrity."""
    level, summary, checks = quality
    values = [_kv(f'{c.name} (limit {c.limit:.6g})', c.value) for c in checks]
    values += [_kv('window [s]', stats.window_s), _kv('samples', float(stats.samples)),
               _kv('mean force Fm [N]', stats.mean_force_n),
               _kv('loss of contact [%]', stats.loss_of_contact_percent),
               _kv('impact rate [1/s]', stats.impact_rate_hz)]
    contact = DiagnosticStatus(level=bytes([int(level)]), name=f'{node_name}: contact quality',
                               message=summary, hardware_id='pantograph', values=values)
    stream_level, stream_text = stream
    integrity = DiagnosticStatus(level=bytes([int(stream_level)]),
                                 name=f'{node_name}: state stream', message=stream_text,
                                 hardware_id='pantograph')
    return DiagnosticArray(header=Header(stamp=stamp(t_s)), status=[contact, integrity])

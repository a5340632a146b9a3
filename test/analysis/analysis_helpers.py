"""Shared runs of the analysis tests: short core simulations and a bag made from one."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

from panto_ros.analysis.sources import RunData, from_result
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import SimulationResult, simulate
from panto_ros.core.units import kmh_to_mps

PARAMS = PantographParameters()


@lru_cache(maxsize=None)
def core_result(speed_kmh: float, duration_s: float) -> SimulationResult:
    """A constant-speed run on the defaults (cached: the core is deterministic)."""
    return simulate(PARAMS, kmh_to_mps(speed_kmh), duration_s)


def core_run(speed_kmh: float, duration_s: float, dt_s: float = 5e-4) -> RunData:
    """The same run as RunData sampled every dt_s [s]."""
    return from_result(core_result(speed_kmh, duration_s), dt_s)


def write_bag_of(result: SimulationResult, path: Path, dt_s: float = 1e-3) -> Path:
    """Record a core result as the simulator node would: /panto/state and /panto/impact."""
    from rclpy.serialization import serialize_message

    from panto_msgs.msg import ImpactEvent, PantographState
    from panto_ros.bag import BagWriter, QosProfile

    causes = {'gap_closure': ImpactEvent.CAUSE_GAP_CLOSURE,
              'speed_change': ImpactEvent.CAUSE_SPEED_CHANGE,
              'initial_state': ImpactEvent.CAUSE_INITIAL_STATE}
    samples = result.sample_uniform(dt_s)
    qos = [QosProfile(history='keep_last', depth=1000)]

    def stamp(msg: Any, t: float) -> int:
        ns = round(t * 1e9)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        msg.header.frame_id = 'panto'
        return ns

    events: list[tuple[int, int, bytes]] = []
    for i in range(len(samples)):
        row = samples.row(i)
        msg = PantographState()
        ns = stamp(msg, row['t_s'])
        msg.sequence = i
        for name in ('speed_mps', 'strip_displacement_m', 'strip_velocity_mps',
                     'body_displacement_m', 'body_velocity_mps', 'line_displacement_m',
                     'line_velocity_mps', 'gap_m', 'contact_force_n', 'corrugation_phase_rad',
                     'mechanical_energy_j'):
            setattr(msg, name, float(row[name]))
        msg.in_contact = bool(row['in_contact'])
        events.append((ns, 0, bytes(serialize_message(msg))))
    for imp in result.impacts:
        msg = ImpactEvent()
        ns = stamp(msg, imp.t_s)
        msg.impact_index = imp.index
        for name in ('approach_velocity_mps', 'strip_velocity_before_mps',
                     'strip_velocity_after_mps', 'line_velocity_mps', 'impulse_ns',
                     'energy_loss_j', 'speed_mps'):
            setattr(msg, name, float(getattr(imp, name)))
        msg.restitution = result.params.restitution
        msg.chatter_end = imp.chatter_end
        msg.cause = causes[imp.cause.value]
        events.append((ns, 1, bytes(serialize_message(msg))))
    events.sort()
    with BagWriter(path) as writer:
        topics = [writer.add_topic('/panto/state', 'panto_msgs/msg/PantographState',
                                   offered_qos_profiles=qos),
                  writer.add_topic('/panto/impact', 'panto_msgs/msg/ImpactEvent',
                                   offered_qos_profiles=qos)]
        for k, (ns, kind, data) in enumerate(events):
            writer.write(topics[kind], data, log_ns=1_765_000_000_000_000_000 + k,
                         publish_ns=ns)
    return path

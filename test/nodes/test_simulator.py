"""The simulator node over the middleware: complete streams, core-exact impacts, pacing-
independent results, refused parameters and commands, reset."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from conftest import spin_until

pytestmark = pytest.mark.ros

KMH40 = 40.0 / 3.6


def _ns(t_s: float) -> int:
    return round(t_s * 1e9)


def _stamp_ns(msg: Any) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def make_simulator(ros_context: Any, add_node: Any, name: str, **params: Any) -> Any:
    """A Simulator node with parameter overrides, in the test's executor."""
    from rclpy.parameter import Parameter

    from panto_ros.nodes.simulator import Simulator

    overrides = [Parameter(key, value=value) for key, value in params.items()]
    return add_node(Simulator(f'{name}_sim', context=ros_context,
                              parameter_overrides=overrides))


def run_to_end(executor: Any, sim: Any, listener: Any, timeout_s: float = 60.0) -> None:
    """Spin until the run is done and the listener has every sample."""
    assert spin_until(executor, sim.done.done, timeout_s)
    total = sim.done.result()['samples']
    assert spin_until(executor, lambda: len(listener.states) >= total, 5.0)


def test_fast_run_at_40_kmh_matches_the_core(ros_context, ros_executor, add_node, listener,
                                              unique_name):
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.nodes.simulator import Simulator

    duration = 3.0
    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=40.0,
                         real_time_factor=0.0, duration_s=duration, min_state_subscribers=1,
                         min_impact_subscribers=1)
    assert isinstance(sim, Simulator)
    run_to_end(ros_executor, sim, listener)

    # every state sample arrived, in order, at t_k = k / 1000 exactly
    seqs = [m.sequence for m in listener.states]
    assert seqs == list(range(3001))
    assert [_stamp_ns(m) for m in listener.states] == [k * 10**6 for k in range(3001)]

    core = simulate(PantographParameters(), KMH40, duration)
    assert len(core.impacts) > 100
    assert len(listener.impacts) == len(core.impacts)
    for msg, imp in zip(listener.impacts, core.impacts):
        assert msg.impact_index == imp.index
        assert _stamp_ns(msg) == _ns(imp.t_s)           # stamps carry 1 ns resolution
        assert msg.approach_velocity_mps == imp.approach_velocity_mps
        assert msg.strip_velocity_after_mps == imp.strip_velocity_after_mps
        assert msg.impulse_ns == imp.impulse_ns
        assert msg.speed_mps == pytest.approx(imp.speed_mps, rel=1e-15)

    # sampled states equal the core's dense output
    ref = core.sample_uniform(1e-3)
    got = np.array([m.strip_displacement_m for m in listener.states])
    assert np.max(np.abs(got - ref.strip_displacement_m)) < 1e-12
    assert [m.in_contact for m in listener.states] == ref.in_contact.tolist()
    # impact_count of each sample = impacts at or before its time
    times = np.array([i.t_s for i in core.impacts])
    counts = np.searchsorted(times, ref.t_s, side='right')
    assert [m.impact_count for m in listener.states] == counts.tolist()

    # /clock: monotonic, ends at the duration
    assert spin_until(ros_executor, lambda: listener.clock and listener.clock[-1] == _ns(duration),
                      5.0)
    assert listener.clock == sorted(listener.clock) and len(set(listener.clock)) == len(
        listener.clock)
    assert listener.clock[-1] == _ns(duration)


def test_real_time_factor_does_not_change_the_results(ros_context, ros_executor, add_node,
                                                       unique_name):
    from nodes.helpers import Listener

    results = []
    for k, rtf in enumerate((0.0, 5.0)):
        node_listener = Listener(add_node(_plain_node(ros_context, f'{unique_name}_l{k}')))
        sim = make_simulator(ros_context, add_node, f'{unique_name}_{k}',
                             initial_speed_kmh=40.0, real_time_factor=rtf, duration_s=0.6,
                             min_state_subscribers=1, min_impact_subscribers=1)
        run_to_end(ros_executor, sim, node_listener)
        results.append(([(m.impact_index, _stamp_ns(m), m.approach_velocity_mps)
                         for m in node_listener.impacts],
                        [m.strip_displacement_m for m in node_listener.states],
                        sim.done.result()['wall_time_s']))
        ros_executor.remove_node(sim)
        sim.destroy_node()
    (imp_fast, st_fast, wall_fast), (imp_paced, st_paced, wall_paced) = results
    assert imp_fast and imp_fast == imp_paced
    assert st_fast == st_paced
    assert wall_paced >= 0.6 / 5.0 * 0.9          # it really was paced


def _plain_node(ros_context: Any, name: str) -> Any:
    from rclpy.node import Node

    return Node(name, context=ros_context)


def test_refused_parameters_keep_the_old_value(ros_context, ros_executor, add_node, make_node,
                                               unique_name):
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters

    sim = make_simulator(ros_context, add_node, unique_name, autostart=False)
    client_node = make_node(f'{unique_name}_client')
    name = sim.get_fully_qualified_name()
    setter = client_node.create_client(SetParameters, f'{name}/set_parameters')
    getter = client_node.create_client(GetParameters, f'{name}/get_parameters')
    assert spin_until(ros_executor, lambda: setter.service_is_ready()
                      and getter.service_is_ready(), 10.0)

    def call(client: Any, request: Any) -> Any:
        future = client.call_async(request)
        assert spin_until(ros_executor, future.done, 10.0)
        return future.result()

    def double(name: str, value: float) -> ParameterMsg:
        return ParameterMsg(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=value))

    cases = [('restitution', 1.5, 'restitution'), ('strip_mass_kg', 0.0, 'strip_mass_kg'),
             ('strip_mass_kg', -3.0, 'strip_mass_kg'), ('publish_rate_hz', math.nan, ''),
             ('initial_speed_kmh', 1000.0, 'initial_speed_kmh')]
    for pname, value, word in cases:
        result = call(setter, SetParameters.Request(parameters=[double(pname, value)]))
        assert not result.results[0].successful, (pname, value)
        assert result.results[0].reason, (pname, value)
        assert word in result.results[0].reason
    values = call(getter, GetParameters.Request(names=['restitution', 'strip_mass_kg',
                                                       'initial_speed_kmh']))
    from panto_ros.core.parameters import PantographParameters

    default = PantographParameters()
    assert [v.double_value for v in values.values] == [default.restitution, 10.0, 0.0]

    # a wrong type is refused too
    wrong = ParameterMsg(name='restitution', value=ParameterValue(
        type=ParameterType.PARAMETER_STRING, string_value='high'))
    result = call(setter, SetParameters.Request(parameters=[wrong]))
    assert not result.results[0].successful and result.results[0].reason

    # a valid change is accepted (staged until the reset)
    result = call(setter, SetParameters.Request(parameters=[double('restitution', 0.55)]))
    assert result.results[0].successful
    assert sim.get_parameter('restitution').value == 0.55


def test_invalid_parameter_at_start_is_a_clear_error(ros_context, unique_name):
    from rclpy.exceptions import ParameterException
    from rclpy.parameter import Parameter

    from panto_ros.core.parameters import ParameterError
    from panto_ros.nodes.simulator import Simulator

    with pytest.raises((ParameterException, ParameterError), match='restitution'):
        Simulator(f'{unique_name}_bad', context=ros_context,
                  parameter_overrides=[Parameter('restitution', value=2.0)])


def test_malformed_and_late_commands(ros_context, ros_executor, add_node, make_node, listener,
                                     unique_name):
    from panto_msgs.msg import SpeedCommand
    from panto_ros.ros import messages, qos

    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=10.0,
                         real_time_factor=0.0, duration_s=0.5, min_state_subscribers=1,
                         autostart=False)
    pub = make_node(f'{unique_name}_cmd').create_publisher(SpeedCommand, '/panto/speed_cmd',
                                                           qos.COMMANDS)
    assert spin_until(ros_executor, lambda: pub.get_subscription_count() >= 1, 10.0)
    bad = [messages.speed_command(0.0, math.nan, 0.1),
           messages.speed_command(0.0, -1.0, 0.1),
           messages.speed_command(0.0, 1000.0 / 3.6, 0.1),
           messages.speed_command(0.0, 20.0 / 3.6, 0.1, ramp_rate_mps2=-1.0),
           messages.speed_command(0.0, 20.0 / 3.6, 0.1, ramp_rate_mps2=math.inf)]
    for msg in bad:
        pub.publish(msg)
    pub.publish(messages.speed_command(0.0, 20.0 / 3.6, 0.2))
    assert spin_until(ros_executor, lambda: sim.commands_refused == 5
                      and sim.commands_received == 1, 10.0)
    sim.start()
    assert spin_until(ros_executor, lambda: sim.sim_time_s >= 0.3, 20.0)
    # a command for a time already passed applies at once
    now = sim._t_s
    pub.publish(messages.speed_command(0.0, 30.0 / 3.6, 0.25))
    assert spin_until(ros_executor, lambda: sim.commands_received == 2, 10.0)
    run_to_end(ros_executor, sim, listener)
    speeds = {round(m.speed_mps * 3.6, 9) for m in listener.states}
    assert speeds == {10.0, 20.0, 30.0}
    first20 = next(m for m in listener.states if round(m.speed_mps * 3.6, 9) == 20.0)
    assert _stamp_ns(first20) == _ns(0.2)
    first30 = next(m for m in listener.states if round(m.speed_mps * 3.6, 9) == 30.0)
    assert _stamp_ns(first30) >= _ns(now) - 10**6   # applied at the integrator's time
    assert [m.sequence for m in listener.states] == list(range(501))


def test_ramp_command_follows_the_core_schedule(ros_context, ros_executor, add_node, make_node,
                                                listener, unique_name):
    from panto_msgs.msg import SpeedCommand
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.core.schedule import SpeedPoint, SpeedSchedule
    from panto_ros.ros import messages, qos

    sim = make_simulator(ros_context, add_node, unique_name, real_time_factor=0.0,
                         duration_s=1.0, min_state_subscribers=1, min_impact_subscribers=1,
                         autostart=False)
    pub = make_node(f'{unique_name}_cmd').create_publisher(SpeedCommand, '/panto/speed_cmd',
                                                           qos.COMMANDS)
    assert spin_until(ros_executor, lambda: pub.get_subscription_count() >= 1, 10.0)
    # 0 -> 40 km/h from 0.1 s to 0.9 s
    pub.publish(messages.speed_command(0.0, 0.0, 0.1))
    pub.publish(messages.speed_command(0.0, KMH40, 0.1, ramp_rate_mps2=KMH40 / 0.8))
    assert spin_until(ros_executor, lambda: sim.commands_received == 2, 10.0)
    sim.start()
    run_to_end(ros_executor, sim, listener)
    schedule = SpeedSchedule(0.0, [SpeedPoint(0.1, 0.0), SpeedPoint(0.9, KMH40, 'ramp')])
    core = simulate(PantographParameters(), schedule, 1.0)
    ref = core.sample_uniform(1e-3)
    got = np.array([m.speed_mps for m in listener.states])
    bad = np.nonzero(np.abs(got - ref.speed_mps) > 1e-12)[0]
    assert not bad.size, (bad[:5], got[bad[:5]], ref.speed_mps[bad[:5]])
    assert [_stamp_ns(m) for m in listener.impacts] == [_ns(i.t_s) for i in core.impacts]


def test_reset_restarts_the_sequence(ros_context, ros_executor, add_node, make_node, listener,
                                     unique_name):
    from std_srvs.srv import Trigger

    sim = make_simulator(ros_context, add_node, unique_name, initial_speed_kmh=40.0,
                         real_time_factor=0.0, duration_s=0.2, min_state_subscribers=1)
    run_to_end(ros_executor, sim, listener)
    first = [(m.sequence, _stamp_ns(m), m.strip_displacement_m) for m in listener.states]
    from rclpy.parameter import Parameter

    assert sim.set_parameters([Parameter('duration_s', value=0.1)])[0].successful
    client = make_node(f'{unique_name}_client').create_client(
        Trigger, f'{sim.get_fully_qualified_name()}/reset')
    assert spin_until(ros_executor, client.service_is_ready, 10.0)
    future = client.call_async(Trigger.Request())
    assert spin_until(ros_executor, future.done, 10.0) and future.result().success
    assert spin_until(ros_executor, lambda: len(listener.states) >= len(first) + 101, 20.0)
    second = [(m.sequence, _stamp_ns(m), m.strip_displacement_m)
              for m in listener.states[len(first):]]
    assert second == first[:101]                 # same run again, shorter duration

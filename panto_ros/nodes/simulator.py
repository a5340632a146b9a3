"""``simulator``: the impact oscillator on ROS topics, deterministic in simulation time.

Publishes ``/panto/state`` (PantographState, sample k at t_k = k * (1 / publish_rate_hz),
computed from k, never accumulated), every impact on ``/panto/impact`` at its exact time
(always before the state sample that follows it) and ``/clock``. Listens to ``/panto/speed_cmd``:
each SpeedCommand applies at the simulation time it names (a ramp rate > 0 ramps through
``core.schedule.ramp_at_rate``, each step applied as a ramp step, as ``core.run.simulate``
does); a command for a time already passed applies at once and
is logged as late; a malformed command is refused with one log line.

Pacing: the node publishes in *turns* (callbacks of its own zero-period timer); a turn
publishes at most ``batch_size`` state samples (and the impacts before them) and
re-triggers itself, so every subscription in the same executor gets its turn in between.
``real_time_factor`` 1.0 paces the turns to the wall clock, 0 runs them back to back; in
both, the node stops after ``ACK_WINDOW`` unacknowledged samples until every reliable
subscriber acknowledged them, so no subscriber loses a sample (state and impacts are
reliable keep-all).

Determinism: the published stream depends only on the parameters and on the commands'
application times, never on the wall clock or the real-time factor, provided a command
arrives before the integrator reaches its time. The integrator runs at most one chunk
(``max(batch_size, CHUNK_SAMPLES)`` samples) ahead of what is published.

Runtime parameter changes: ``real_time_factor`` applies at once; every other parameter
is validated when set (a bad value is refused with the reason and nothing changes) and
takes effect at the next ``~/reset`` (std_srvs/Trigger), which restarts the run from the
initial state at t = 0 (sequence and impact numbers restart) and re-applies every command
received so far at the time it asked for. ``~/start`` starts a node with
``autostart: false``.
"""

from __future__ import annotations

import bisect
import math
import sys
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from panto_msgs.msg import ImpactEvent, PantographState, SpeedCommand
from panto_ros.core.parameters import PantographParameters, ParameterError
from panto_ros.core.schedule import ramp_at_rate
from panto_ros.core.simulator import Advance, Impact, ImpactOscillator, InitialState
from panto_ros.core.units import kmh_to_mps, mps_to_kmh
from panto_ros.ros import messages, qos
from panto_ros.ros.main import run_node
from panto_ros.ros.parameters import (
    ParamSpec,
    check_all,
    declare,
    model_specs,
    set_parameters_result,
)

#: fastest running speed accepted from commands and parameters [km/h]
MAX_SPEED_KMH = 400.0
#: steepest ramp accepted from commands [m/s^2] (about 2 g: no vehicle does that)
MAX_RAMP_RATE_MPS2 = 20.0
#: samples the integrator computes at once (at least batch_size) [1]
CHUNK_SAMPLES = 10
#: wall-clock period of the pacing / retry timer in as-fast-as-possible mode [s]
IDLE_PERIOD_S = 0.01
#: shortest pacing period when paced to the wall clock [s]
MIN_PACE_PERIOD_S = 0.0005

SPECS: list[ParamSpec] = [
    *model_specs(),
    ParamSpec('initial_speed_kmh', 0.0, 'running speed at t = 0', 'km/h', 0.0, MAX_SPEED_KMH),
    ParamSpec(
        'initial_strip_offset_m',
        0.0,
        'initial strip displacement from its static position (>= 0: away from the line)',
        'm',
        0.0,
        1.0,
    ),
    ParamSpec(
        'initial_strip_velocity_mps',
        0.0,
        'initial strip velocity (+: away from the line)',
        'm/s',
        -10.0,
        10.0,
    ),
    ParamSpec(
        'initial_body_offset_m',
        0.0,
        'initial body displacement from its static position',
        'm',
        -1.0,
        1.0,
    ),
    ParamSpec('initial_body_velocity_mps', 0.0, 'initial body velocity', 'm/s', -10.0, 10.0),
    ParamSpec(
        'initial_phase_rad',
        0.0,
        'corrugation phase under the strip at t = 0',
        'rad',
        0.0,
        2.0 * math.pi,
    ),
    ParamSpec(
        'publish_rate_hz',
        1000.0,
        'state samples per second of simulation time',
        'Hz',
        1.0,
        100000.0,
    ),
    ParamSpec(
        'clock_rate_hz',
        100.0,
        '/clock messages per second of simulation time (at most one per sample)',
        'Hz',
        1.0,
        100000.0,
    ),
    ParamSpec(
        'real_time_factor',
        1.0,
        'simulation seconds per wall second; 0 = as fast as possible without loss',
        '1',
        0.0,
        10000.0,
        runtime=True,
    ),
    ParamSpec(
        'duration_s',
        0.0,
        'simulated time after which the node stops; 0 = no limit',
        's',
        0.0,
        1.0e7,
    ),
    ParamSpec('frame_id', messages.DEFAULT_FRAME_ID, 'frame_id of the message headers'),
    ParamSpec(
        'batch_size',
        1,
        'state samples per turn; keep 1 with the wait-set executors (one take per '
        'subscription per wait), larger with the EventsExecutor',
        '1',
        1,
        10000,
    ),
    ParamSpec(
        'min_state_subscribers',
        0,
        'matched /panto/state subscriptions required before the run starts',
        '1',
        0,
        1000,
    ),
    ParamSpec(
        'min_impact_subscribers',
        0,
        'matched /panto/impact subscriptions required before the run starts',
        '1',
        0,
        1000,
    ),
    ParamSpec('autostart', True, 'start by itself (else wait for the ~/start service)'),
]
_SPEC_BY_NAME = {spec.name: spec for spec in SPECS}
_MODEL_NAMES = [spec.name for spec in model_specs()]


@dataclass(frozen=True, slots=True)
class SimConfig:
    """Everything a run depends on, validated, SI."""

    params: PantographParameters
    initial_speed_mps: float
    initial: InitialState | None
    rate_hz: float
    clock_every: int
    duration_s: float
    frame_id: str
    batch_size: int
    min_state_subscribers: int
    min_impact_subscribers: int
    autostart: bool

    @property
    def last_index(self) -> int | None:
        """Index of the final sample (None: no duration)."""
        if self.duration_s <= 0.0:
            return None
        k = math.floor(self.duration_s * self.rate_hz + 1e-9)
        return k if k / self.rate_hz >= self.duration_s - 1e-12 else k + 1

    def sample_time(self, k: int) -> float:
        """t_k = k * (1 / rate) [s] (as core ``sample_uniform``), except a final sample off
        the grid at exactly duration_s."""
        t = k * (1.0 / self.rate_hz)
        return min(t, self.duration_s) if self.duration_s > 0.0 else t


def build_config(values: dict[str, Any]) -> SimConfig:
    """A validated SimConfig from parameter values (raises ParameterError with the reason)."""
    params = PantographParameters(**{name: values[name] for name in _MODEL_NAMES})
    sc = params.scales
    phase = float(values['initial_phase_rad'])
    offsets = [
        values[n]
        for n in (
            'initial_strip_offset_m',
            'initial_strip_velocity_mps',
            'initial_body_offset_m',
            'initial_body_velocity_mps',
        )
    ]
    initial = None
    if any(offsets) or phase != 0.0:
        line = sc.length_m * (sc.line_offset + sc.epsilon * math.sin(phase))
        initial = InitialState(
            strip_displacement_m=line + offsets[0],
            strip_velocity_mps=offsets[1],
            body_displacement_m=sc.length_m + offsets[2],
            body_velocity_mps=offsets[3],
            corrugation_phase_rad=phase,
        )
    speed = kmh_to_mps(values['initial_speed_kmh'])
    ImpactOscillator(params, speed, initial)  # refuses impossible initial states
    rate = float(values['publish_rate_hz'])
    return SimConfig(
        params=params,
        initial_speed_mps=speed,
        initial=initial,
        rate_hz=rate,
        clock_every=max(1, round(rate / float(values['clock_rate_hz']))),
        duration_s=float(values['duration_s']),
        frame_id=str(values['frame_id']),
        batch_size=int(values['batch_size']),
        min_state_subscribers=int(values['min_state_subscribers']),
        min_impact_subscribers=int(values['min_impact_subscribers']),
        autostart=bool(values['autostart']),
    )


def command_problem(msg: SpeedCommand) -> str | None:
    """Why a SpeedCommand is refused, or None."""
    v, rate = msg.target_speed_mps, msg.ramp_rate_mps2
    if not math.isfinite(v) or v < 0.0:
        return f'target speed {v!r} m/s must be finite and >= 0'
    if v > kmh_to_mps(MAX_SPEED_KMH):
        return f'target speed {v!r} m/s is above the maximum {MAX_SPEED_KMH:g} km/h'
    if not math.isfinite(rate) or rate < 0.0:
        return f'ramp rate {rate!r} m/s^2 must be finite and >= 0'
    if rate > MAX_RAMP_RATE_MPS2:
        return f'ramp rate {rate!r} m/s^2 is above the maximum {MAX_RAMP_RATE_MPS2:g} m/s^2'
    if msg.apply_at.sec < 0 or msg.apply_at.nanosec >= 10**9:
        return f'apply_at {msg.apply_at.sec} s {msg.apply_at.nanosec} ns is not a valid time'
    return None


@dataclass(frozen=True, slots=True)
class _Command:
    """A validated command: requested time (0 = now), target [m/s], ramp rate [m/s^2]."""

    requested_s: float
    target_mps: float
    rate_mps2: float


class Simulator(Node):
    """The simulator node (see the module docstring).

    Attributes:
        done: Future completed with a summary dict when duration_s is reached.
    """

    def __init__(self, node_name: str = 'simulator', **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._declaring = True
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._values = declare(self, SPECS)
        self._declaring = False
        self._config = build_config(self._values)
        self._rtf = float(self._values['real_time_factor'])
        self._state_pub = self.create_publisher(PantographState, '/panto/state', qos.STREAM)
        self._impact_pub = self.create_publisher(ImpactEvent, '/panto/impact', qos.STREAM)
        self._clock_pub = self.create_publisher(Clock, '/clock', qos.CLOCK)
        self._command_sub = self.create_subscription(
            SpeedCommand, '/panto/speed_cmd', self._on_command, qos.COMMANDS
        )
        self._reset_srv = self.create_service(Trigger, '~/reset', self._on_reset)
        self._start_srv = self.create_service(Trigger, '~/start', self._on_start)
        # a zero-period timer, cancelled while idle: one turn per executor pass
        self._turn = self.create_timer(0.0, self._on_turn, autostart=False)
        self._pace_timer = self.create_timer(self._pace_period(), self._on_pace)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        self._received: list[_Command] = []
        self.commands_received = 0
        self.commands_refused = 0
        self._restart()

    # -- run state ---------------------------------------------------------------------

    def _restart(self) -> None:
        """(Re)start the run from the initial state at t = 0 with the current config."""
        cfg = self._config
        self._osc = ImpactOscillator(cfg.params, cfg.initial_speed_mps, cfg.initial)
        self._t_s = 0.0  # time the integrator has reached [s]
        self._last_k = cfg.last_index
        self._k_computed = 0  # next sample index to compute
        self._k_published = 0  # next sample index to publish
        self._out: deque[tuple[float, bool, Any]] = deque()  # (t, is_state, message)
        self._impacts_queued = 0
        self._pending: list[tuple[float, int, _Command]] = []
        self._ramp: deque[tuple[float, float]] = deque()
        for n, command in enumerate(self._received):
            self._pending.append((command.requested_s, n, command))
        self._pending.sort(key=lambda item: (item[0], item[1]))
        self._since_ack = 0
        self._started = False
        self.finished = False
        self.impacts_published = 0
        self.done: Future = Future()
        self._wall_start = 0.0
        self._anchor = (time.monotonic(), 0.0)
        self._turn_pending = False

    def start(self) -> None:
        """Start publishing now (regardless of autostart and subscriber counts)."""
        if not self._started and not self.finished:
            self._started = True
            self._wall_start = time.monotonic()
            self._anchor = (self._wall_start, self._next_time())
            self.get_logger().info(
                f'run started: {mps_to_kmh(self._osc.speed_mps):.3f} km/h, '
                f'{self._config.rate_hz:g} Hz, real_time_factor {self._rtf:g}, duration '
                f'{self._config.duration_s:g} s'
            )
            self._trigger()

    @property
    def sim_time_s(self) -> float:
        """Simulation time of the latest published sample [s]."""
        return self._config.sample_time(max(0, self._k_published - 1))

    def _next_time(self) -> float:
        return self._out[0][0] if self._out else self._config.sample_time(self._k_computed)

    def _ready_to_start(self) -> bool:
        cfg = self._config
        return (
            cfg.autostart
            and self._state_pub.get_subscription_count() >= cfg.min_state_subscribers
            and self._impact_pub.get_subscription_count() >= cfg.min_impact_subscribers
        )

    # -- pacing ------------------------------------------------------------------------

    def _pace_period(self) -> float:
        rtf = float(self._values['real_time_factor'])
        if rtf <= 0.0:
            return IDLE_PERIOD_S
        return min(
            IDLE_PERIOD_S, max(MIN_PACE_PERIOD_S, 1.0 / (self._values['publish_rate_hz'] * rtf))
        )

    def _trigger(self) -> None:
        if not self._turn_pending:
            self._turn_pending = True
            self._turn.reset()

    def _on_pace(self) -> None:
        if not self._started and not self.finished and self._ready_to_start():
            self.start()
        elif self._started and not self.finished:
            self._trigger()

    def _due_limit(self) -> float:
        if self._rtf <= 0.0:
            return math.inf
        wall0, sim0 = self._anchor
        return sim0 + (time.monotonic() - wall0) * self._rtf

    def _acked(self) -> bool:
        if self._since_ack < qos.ACK_WINDOW:
            return True
        zero = Duration(seconds=0)
        if self._state_pub.wait_for_all_acked(zero) and self._impact_pub.wait_for_all_acked(zero):
            self._since_ack = 0
            return True
        return False

    def _on_turn(self) -> None:
        self._turn.cancel()
        self._turn_pending = False
        if not self._started or self.finished or not self._acked():
            return
        limit = self._due_limit()
        states = 0
        while states < self._config.batch_size:
            if not self._out:
                if self._last_k is not None and self._k_computed > self._last_k:
                    break
                self._compute_chunk()
                continue
            t, is_state, msg = self._out[0]
            if t > limit:
                return  # the pace timer triggers the next turn
            self._out.popleft()
            if is_state:
                self._publish_state(msg)
                states += 1
                if self.finished:
                    return
            else:
                self._impact_pub.publish(msg)
                self.impacts_published += 1
                self._since_ack += 1
        self._trigger()

    def _publish_state(self, msg: PantographState) -> None:
        self._state_pub.publish(msg)
        self._since_ack += 1
        k = self._k_published
        self._k_published += 1
        final = self._last_k is not None and k >= self._last_k
        if k % self._config.clock_every == 0 or final:
            self._clock_pub.publish(Clock(clock=msg.header.stamp))
        if final:
            self._finish()

    def _finish(self) -> None:
        self.finished = True
        wall = time.monotonic() - self._wall_start
        sim = self.sim_time_s
        summary = {
            'samples': self._k_published,
            'impacts': self.impacts_published,
            'sim_time_s': sim,
            'wall_time_s': wall,
            'real_time_factor': sim / wall if wall > 0.0 else math.inf,
        }
        self.get_logger().info(
            f'duration reached: {summary["samples"]} samples, {summary["impacts"]} impacts, '
            f'{sim:g} s simulated in {wall:.3f} s wall ({summary["real_time_factor"]:.1f}x)'
        )
        self.done.set_result(summary)

    def wait_for_subscribers_ack(self, timeout_s: float = 5.0) -> bool:
        """Block until every reliable subscriber acknowledged all samples and impacts."""
        t = Duration(seconds=timeout_s)
        return self._state_pub.wait_for_all_acked(t) and self._impact_pub.wait_for_all_acked(t)

    # -- integration -------------------------------------------------------------------

    def _compute_chunk(self) -> None:
        """Integrate the next chunk of samples, queueing impacts and states in time order."""
        cfg = self._config
        k0 = self._k_computed
        k1 = k0 + max(cfg.batch_size, CHUNK_SAMPLES)
        if self._last_k is not None:
            k1 = min(k1, self._last_k + 1)
        times = [cfg.sample_time(k) for k in range(k0, k1)]
        t_end = times[-1]
        scale = cfg.params.scales.time_s
        i = 0
        while True:
            change = self._next_change()
            if change is None or change > t_end:
                break
            t_change = max(change, self._t_s)
            # a sample belongs after the change when its nondimensional time is not before
            # the change's: the rule of core Trajectory.sample, so both agree to the bit
            n = bisect.bisect_left(times, t_change / scale, lo=i, key=lambda t: t / scale)
            self._queue(self._advance_to(t_change), times[i:n], k0 + i)
            i = n
            self._queue_impacts(self._apply_change(t_change))
        self._queue(self._advance_to(t_end), times[i:], k0 + i)
        self._k_computed = k1

    def _advance_to(self, t_s: float) -> Advance:
        # the SI time is kept here: osc.t_s goes through the nondimensional time and may
        # differ from t_s in the last bit, which would shift ramp steps by one ulp
        self._t_s = t_s
        return self._osc.advance_to(t_s)

    def _queue(self, adv: Advance, times: list[float], k_first: int) -> None:
        impacts = adv.impacts
        if times:
            samples = adv.trajectory.sample(times)
            j = 0
            counts = []
            msgs_before: list[list[Impact]] = []
            for t in times:
                before = []
                while j < len(impacts) and impacts[j].t_s <= t:
                    before.append(impacts[j])
                    j += 1
                msgs_before.append(before)
                counts.append(self._impacts_queued + j)
            states = messages.state_messages(samples, k_first, counts, self._config.frame_id)
            for t, before, state in zip(times, msgs_before, states):
                self._queue_impacts(before)
                self._out.append((t, True, state))
            impacts = impacts[j:]
        self._queue_impacts(impacts)

    def _queue_impacts(self, impacts: list[Impact]) -> None:
        restitution = self._config.params.restitution
        for impact in impacts:
            self._out.append(
                (
                    impact.t_s,
                    False,
                    messages.impact_message(impact, restitution, self._config.frame_id),
                )
            )
        self._impacts_queued += len(impacts)

    def _next_change(self) -> float | None:
        times = []
        if self._pending:
            times.append(self._pending[0][0])
        if self._ramp:
            times.append(self._ramp[0][0])
        return min(times) if times else None

    def _apply_change(self, t_s: float) -> list[Impact]:
        """Apply the command or ramp step due at t_s (commands first; they cancel ramps)."""
        osc = self._osc
        if self._pending and self._pending[0][0] <= t_s:
            _, _, command = self._pending.pop(0)
            self._ramp.clear()
            if command.rate_mps2 > 0.0:
                steps = ramp_at_rate(t_s, osc.speed_mps, command.target_mps, command.rate_mps2)
                self._ramp.extend(steps[1:])
                return osc.set_speed(steps[0][1], ramp_step=True)
            return osc.set_speed(command.target_mps)
        _, speed = self._ramp.popleft()
        return osc.set_speed(speed, ramp_step=True)

    # -- wire inputs -------------------------------------------------------------------

    def _on_command(self, msg: SpeedCommand) -> None:
        problem = command_problem(msg)
        if problem is not None:
            self.commands_refused += 1
            self.get_logger().warning(f'speed command refused: {problem}')
            return
        requested = messages.seconds(msg.apply_at)
        command = _Command(requested, msg.target_speed_mps, msg.ramp_rate_mps2)
        self._received.append(command)
        self.commands_received += 1
        now = self._t_s
        at = max(requested, now)
        if 0.0 < requested < now:
            self.get_logger().warning(
                f'late speed command: apply_at {requested:.9f} s is before the simulation '
                f'time {now:.9f} s; applied at {now:.9f} s'
            )
        item = (at, len(self._received) - 1, command)
        bisect.insort(self._pending, item, key=lambda entry: (entry[0], entry[1]))
        self.get_logger().info(
            f'speed command: {mps_to_kmh(command.target_mps):.3f} km/h at {at:.6f} s'
            + (f', ramp {command.rate_mps2:g} m/s^2' if command.rate_mps2 > 0.0 else '')
        )

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._config = build_config(self._values)
        self._restart()
        response.success = True
        response.message = f'restarted at t = 0 with {len(self._received)} command(s) re-applied'
        self.get_logger().info(response.message)
        return response

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.finished:
            response.success, response.message = False, 'run finished; call ~/reset first'
        elif self._started:
            response.success, response.message = True, 'already running'
        else:
            self.start()
            response.success, response.message = True, 'started'
        return response

    # -- parameters --------------------------------------------------------------------

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        reason = check_all(_SPEC_BY_NAME, params)
        if reason is None and not self._declaring:
            values = dict(self._values)
            values.update({p.name: p.value for p in params if p.name in _SPEC_BY_NAME})
            try:
                build_config(values)
            except ParameterError as err:
                reason = str(err)
        return set_parameters_result(self, reason)

    def _after_set_parameters(self, params: list[Parameter]) -> None:
        for param in params:
            if param.name not in _SPEC_BY_NAME:
                continue
            self._values[param.name] = param.value
            if param.name == 'real_time_factor':
                self._rtf = float(param.value)
                self._anchor = (time.monotonic(), self._next_time())
                self._pace_timer.destroy()
                self._pace_timer = self.create_timer(self._pace_period(), self._on_pace)
                self._trigger()
            else:
                self.get_logger().info(
                    f'{param.name} = {param.value!r} staged: takes effect at the next ~/reset'
                )


def _spin_to_end(node: Simulator) -> None:
    rclpy.spin_until_future_complete(node, node.done)
    node.wait_for_subscribers_ack()


def main(args: list[str] | None = None) -> int:
    """Run the simulator until shut down or until duration_s is reached."""
    return run_node('simulator', Simulator, args,
                    errors=(ParameterException, ParameterError), spin=_spin_to_end)


if __name__ == '__main__':
    sys.exit(main())

"""Event-driven exact simulation of the impact oscillator (the product's core).

The driver loops segment -> event -> impact law, on the closed forms of ``modes``:

* free flight ends when the gap first becomes negative (impact, paper Eq. 10);
* contact ends when the contact force first becomes negative (separation);
* a speed change keeps the corrugation phase continuous; in contact the line's velocity jump
  is resolved with the impact law (line moving into the strip) or a separation (receding);
* chatter: after an impact whose rebound is too small to leave a resolvable gap (apex below
  ``ZENO_GAP``, nondim), the rest of the geometric sequence of impacts is summed up to its
  accumulation point (at most ``2 w mu / (P (1 - alpha))`` later, with w the rebound
  velocity: below 1e-7 time units for the defaults) and contact is restored. That impact is
  flagged ``chatter_end`` and carries the whole remaining loss, m_e u^2 / 2.

The integrator works in nondimensional units; everything it returns is SI.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from panto_ros.core.modes import (
    ModalBasis,
    Segment,
    contact_segment,
    flight_segment,
    required_contact_force,
)
from panto_ros.core.parameters import PantographParameters, ParameterError, Scales
from panto_ros.core.trig import first_crossing

#: apex height (nondim, unit d_s) below which a rebound counts as the tail of a chatter
ZENO_GAP = 1e-11
#: events allowed at one instant before the simulation is declared stuck
MAX_EVENTS_AT_ONE_INSTANT = 16
#: tolerance (nondim length) for "the initial state touches the line"
TOUCH_TOL = 1e-12
TWO_PI = 2.0 * math.pi


class SimulationError(RuntimeError):
    """The integrator cannot go on (this indicates a bug, not bad input)."""


class ImpactCause(str, Enum):
    """Why an impact happened."""

    GAP_CLOSURE = 'gap_closure'
    SPEED_CHANGE = 'speed_change'
    INITIAL_STATE = 'initial_state'


@dataclass(frozen=True, slots=True)
class Impact:
    """One impact, SI. Velocities positive away from the line."""

    index: int
    t_s: float
    approach_velocity_mps: float
    strip_velocity_before_mps: float
    strip_velocity_after_mps: float
    line_velocity_mps: float
    impulse_ns: float
    energy_loss_j: float
    speed_mps: float
    cause: ImpactCause
    chatter_end: bool


@dataclass(frozen=True, slots=True)
class Transition:
    """A change of mode at time t_s: ``in_contact`` is the mode entered."""

    t_s: float
    in_contact: bool


@dataclass(frozen=True, slots=True)
class InitialState:
    """Initial state in SI; None fields take the static equilibrium / zero velocity."""

    strip_displacement_m: float | None = None
    strip_velocity_mps: float = 0.0
    body_displacement_m: float | None = None
    body_velocity_mps: float = 0.0
    corrugation_phase_rad: float = 0.0


class StateSamples:
    """States at sample times, SI arrays of equal length (the dense output)."""

    FIELDS = ('t_s', 'speed_mps', 'strip_displacement_m', 'strip_velocity_mps',
              'body_displacement_m', 'body_velocity_mps', 'line_displacement_m',
              'line_velocity_mps', 'gap_m', 'contact_force_n', 'in_contact',
              'corrugation_phase_rad', 'mechanical_energy_j')

    __slots__ = FIELDS

    def __init__(self, **arrays: np.ndarray) -> None:
        for name in self.FIELDS:
            setattr(self, name, arrays[name])

    def __len__(self) -> int:
        return len(self.t_s)

    def as_dict(self) -> dict[str, np.ndarray]:
        """Field name -> array."""
        return {name: getattr(self, name) for name in self.FIELDS}

    def row(self, i: int) -> dict[str, float | bool]:
        """One sample as a dict of Python scalars."""
        return {name: getattr(self, name)[i].item() for name in self.FIELDS}


class Trajectory:
    """A contiguous run of segments with dense output; times SI."""

    def __init__(self, sc: Scales, segments: list[Segment], t_end: float) -> None:
        self._sc = sc
        self.segments = segments
        self.t_end_s = t_end * sc.time_s
        self._arrays: dict[str, np.ndarray] | None = None

    @property
    def t_start_s(self) -> float:
        """Start time of the first segment [s]."""
        return self.segments[0].t0 * self._sc.time_s

    def _pack(self) -> dict[str, np.ndarray]:
        if self._arrays is not None:
            return self._arrays
        n = len(self.segments)
        arr = {k: np.zeros((n, 3)) for k in ('w', 'ea', 'eb', 'ep', 'eq', 'ba', 'bb', 'bp', 'bq')}
        scal = {k: np.zeros(n) for k in ('t0', 'ec', 'bc', 'omega', 'theta0')}
        contact = np.zeros(n, dtype=bool)
        for i, seg in enumerate(self.segments):
            m = len(seg.strip.w)
            scal['t0'][i] = seg.t0
            scal['omega'][i] = seg.omega
            scal['theta0'][i] = seg.theta0
            scal['ec'][i] = seg.strip.c
            scal['bc'][i] = seg.body.c
            contact[i] = seg.contact
            arr['w'][i, :m] = seg.strip.w
            for key, ts in (('e', seg.strip), ('b', seg.body)):
                arr[key + 'a'][i, :m] = ts.a
                arr[key + 'b'][i, :m] = ts.b
                arr[key + 'p'][i, :m] = ts.p
                arr[key + 'q'][i, :m] = ts.q
        self._arrays = {**arr, **scal, 'contact': contact}
        return self._arrays

    def sample(self, times_s: Iterable[float] | np.ndarray) -> StateSamples:
        """Exact states at the given times [s] (vectorised; times inside the trajectory)."""
        sc = self._sc
        t_s = np.asarray(times_s, dtype=float)
        lo, hi = self.t_start_s, self.t_end_s
        if t_s.size and (t_s.min() < lo - 1e-12 * max(1.0, abs(lo))
                         or t_s.max() > hi + 1e-12 * max(1.0, abs(hi))):
            raise ValueError(f'sample times must lie in [{lo}, {hi}] s')
        A = self._pack()
        t = t_s / sc.time_s
        idx = np.clip(np.searchsorted(A['t0'], t, side='right') - 1, 0, len(A['t0']) - 1)
        s = t - A['t0'][idx]
        w = A['w'][idx]
        ph = w * s[:, None]
        cos, sin = np.cos(ph), np.sin(ph)
        s2 = s[:, None]

        def evaluate(key: str, const: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            a = A[key + 'a'][idx] + A[key + 'p'][idx] * s2
            b = A[key + 'b'][idx] + A[key + 'q'][idx] * s2
            x = const + (a * cos + b * sin).sum(axis=1)
            v = ((A[key + 'p'][idx] + w * b) * cos + (A[key + 'q'][idx] - w * a) * sin).sum(axis=1)
            return x, v

        xe, ve = evaluate('e', A['ec'][idx])
        xb, vb = evaluate('b', A['bc'][idx])
        omega = A['omega'][idx]
        theta = A['theta0'][idx] + omega * s
        xt = sc.line_offset + sc.epsilon * np.sin(theta)
        vt = sc.epsilon * omega * np.cos(theta)
        contact = A['contact'][idx]
        force = np.where(contact, sc.mu * (-sc.epsilon * omega ** 2 * np.sin(theta))
                         + sc.kappa * (xt - xb), 0.0)
        gap = np.where(contact, 0.0, xe - xt)
        energy = 0.5 * (sc.mu * ve ** 2 + vb ** 2 + sc.kappa * (xe - xb) ** 2 + xb ** 2)
        L, V = sc.length_m, sc.velocity_mps
        return StateSamples(
            t_s=t_s, speed_mps=omega * (sc.wavelength_m / (TWO_PI * sc.time_s)),
            strip_displacement_m=xe * L, strip_velocity_mps=ve * V,
            body_displacement_m=xb * L, body_velocity_mps=vb * V,
            line_displacement_m=xt * L, line_velocity_mps=vt * V,
            gap_m=gap * L, contact_force_n=force * sc.force_n, in_contact=contact,
            corrugation_phase_rad=np.mod(theta, TWO_PI),
            mechanical_energy_j=energy * sc.energy_j)


@dataclass(frozen=True, slots=True)
class Advance:
    """What one ``advance_to`` produced: new impacts, mode changes and the trajectory.

    ``truncations``: (time [s], energy change [J], kind) of the strip-velocity changes
    that are not impacts: ``'stick'`` where a relative velocity too small to resolve was set
    to zero on sticking (see ``_touch``), ``'ramp'`` where the strip followed the line
    through a ramp step (see ``set_speed``). Part of the energy bookkeeping.
    """

    impacts: list[Impact]
    transitions: list[Transition]
    trajectory: Trajectory
    truncations: list[tuple[float, float, str]]


class ImpactOscillator:
    """The stateful integrator: advance in time, change speed, read the state.

    Deterministic: the result depends only on the parameters, the initial state and the
    sequence of (time, speed) changes, never on how ``advance_to`` calls are spaced.
    """

    def __init__(self, params: PantographParameters, speed_mps: float = 0.0,
                 initial: InitialState | None = None, t_s: float = 0.0,
                 keep_history: bool = False) -> None:
        check_speed(speed_mps)
        self.params = params
        self.sc = sc = params.scales
        self._basis = ModalBasis(sc)
        self._alpha = sc.restitution
        self._impacts: list[Impact] = []
        self._transitions: list[Transition] = []
        self._truncations: list[tuple[float, float, str]] = []
        self.impact_count = 0
        self._history: list[Segment] | None = [] if keep_history else None
        self._chunk: list[Segment] = []
        self._stuck = 0
        self._t = t_s / sc.time_s
        omega = sc.omega(speed_mps)
        init = initial or InitialState()
        theta = float(init.corrugation_phase_rad)
        values = (init.strip_velocity_mps, init.body_velocity_mps, theta,
                  init.strip_displacement_m if init.strip_displacement_m is not None else 0.0,
                  init.body_displacement_m if init.body_displacement_m is not None else 0.0)
        if not all(math.isfinite(v) for v in values):
            raise ParameterError(f'initial state must be finite, got {init}')
        xe = (init.strip_displacement_m / sc.length_m if init.strip_displacement_m is not None
              else sc.line_offset + sc.epsilon * math.sin(theta))
        xb = (init.body_displacement_m / sc.length_m if init.body_displacement_m is not None
              else 1.0)
        ve = init.strip_velocity_mps / sc.velocity_mps
        vb = init.body_velocity_mps / sc.velocity_mps
        gap = xe - sc.line_offset - sc.epsilon * math.sin(theta)
        if gap < -TOUCH_TOL:
            raise ParameterError(
                f'initial strip displacement {xe * sc.length_m!r} m penetrates the line '
                f'(gap {gap * sc.length_m:.3e} m < 0)')
        if gap > TOUCH_TOL:
            self._seg = self._flight(omega, theta, xe, ve, xb, vb)
        else:
            self._seg = self._touch(omega, theta, ve, xb, vb, ImpactCause.INITIAL_STATE)
        self._certified = 0.0
        self._chunk = [self._seg]
        self._transitions.append(Transition(self._t * sc.time_s, self._seg.contact))

    # -- public API -------------------------------------------------------------------

    @property
    def t_s(self) -> float:
        """Current simulation time [s]."""
        return self._t * self.sc.time_s

    @property
    def in_contact(self) -> bool:
        """Whether the strip is currently on the line."""
        return self._seg.contact

    @property
    def speed_mps(self) -> float:
        """Current running speed [m/s]."""
        return self.sc.speed_mps(self._seg.omega)

    def advance_to(self, t_end_s: float) -> Advance:
        """Integrate exactly up to ``t_end_s`` [s]; returns what happened on the way."""
        t_end = t_end_s / self.sc.time_s
        if not t_end >= self._t:
            raise ValueError(f'cannot advance backwards: {t_end_s} s < now {self.t_s} s')
        start_t = self._t
        while True:
            seg = self._seg
            s_end = t_end - seg.t0
            root, cert = first_crossing(seg.event, self._certified, s_end)
            if root is None:
                self._certified = cert
                break
            self._event(seg, root)
        self._t = t_end
        return self._drain(start_t, t_end)

    def set_speed(self, speed_mps: float, ramp_step: bool = False) -> list[Impact]:
        """Change the running speed now (phase continuous).

        A commanded step (``ramp_step`` False) in contact resolves the line's velocity jump
        with the impact law (line moving into the strip) or a separation (receding), and
        returns the impact it causes (not reported again by ``advance_to``).

        A step of a discretised ramp stands for a continuous acceleration, whose line
        velocity has no jump: in contact the strip follows the line (it stays on it while
        the contact force allows). The small energy change is booked as a truncation. Were
        ramp steps resolved with the impact law, every 10 ms step would bounce the strip, and
        the time out of contact would not vanish as the step is refined.
        """
        check_speed(speed_mps)
        omega = self.sc.omega(speed_mps)
        seg = self._seg
        if omega == seg.omega:
            return []
        n_before = len(self._impacts)
        s = self._t - seg.t0
        xe, ve, xb, vb, theta = self._state(seg, s)
        self._close(seg)
        if not seg.contact:
            self._open(self._flight(omega, theta, xe, ve, xb, vb))
        elif ramp_step:
            sc = self.sc
            vt = sc.epsilon * omega * math.cos(theta)
            self._truncations.append(
                (self._t * sc.time_s, 0.5 * sc.mu * (vt * vt - ve * ve) * sc.energy_j, 'ramp'))
            self._open(self._touch(omega, theta, vt, xb, vb, ImpactCause.SPEED_CHANGE))
        else:
            self._open(self._touch(omega, theta, ve, xb, vb, ImpactCause.SPEED_CHANGE))
        new = self._impacts[n_before:]
        del self._impacts[n_before:]
        return new

    def state(self) -> StateSamples:
        """The current state as a one-sample StateSamples."""
        return Trajectory(self.sc, [self._seg], self._t).sample([self.t_s])

    def trajectory(self) -> Trajectory:
        """Whole history (requires ``keep_history=True``)."""
        if self._history is None:
            raise RuntimeError('ImpactOscillator was created with keep_history=False')
        return Trajectory(self.sc, [*self._history, self._seg], self._t)

    @property
    def impacts(self) -> list[Impact]:
        """Impacts not yet drained by ``advance_to`` (normally empty)."""
        return list(self._impacts)

    # -- internals --------------------------------------------------------------------

    def _drain(self, start_t: float, t_end: float) -> Advance:
        traj = Trajectory(self.sc, self._chunk, t_end)
        out = Advance(self._impacts, self._transitions, traj, self._truncations)
        self._impacts, self._transitions, self._truncations = [], [], []
        self._chunk = [self._seg]
        return out

    def _state(self, seg: Segment, s: float) -> tuple[float, float, float, float, float]:
        xe, ve = seg.strip.value_and_slope(s)
        xb, vb = seg.body.value_and_slope(s)
        return xe, ve, xb, vb, math.fmod(seg.theta0 + seg.omega * s, TWO_PI)

    def _close(self, seg: Segment) -> None:
        if self._history is not None:
            self._history.append(seg)

    def _open(self, seg: Segment) -> None:
        if seg.t0 == self._seg.t0:
            self._stuck += 1
            if self._stuck > MAX_EVENTS_AT_ONE_INSTANT:
                raise SimulationError(
                    f'{self._stuck} mode changes at t = {self.t_s!r} s without progress')
        else:
            self._stuck = 0
        if seg.contact != self._seg.contact:
            self._transitions.append(Transition(seg.t0 * self.sc.time_s, seg.contact))
        self._seg = seg
        self._chunk.append(seg)
        self._certified = 0.0

    def _flight(self, omega: float, theta: float, xe: float, ve: float, xb: float,
                vb: float) -> Segment:
        return flight_segment(self.sc, self._basis, self._t, omega, theta, xe, ve, xb, vb)

    def _contact(self, omega: float, theta: float, xb: float, vb: float) -> Segment:
        return contact_segment(self.sc, self._t, omega, theta, xb, vb)

    def _event(self, seg: Segment, root: float) -> None:
        """Handle the event ending ``seg`` at local time ``root``."""
        self._t = seg.t0 + root
        xe, ve, xb, vb, theta = self._state(seg, root)
        self._close(seg)
        if seg.contact:                       # contact force reached zero: separation
            vt = self.sc.epsilon * seg.omega * math.cos(theta)
            self._open(self._flight(seg.omega, theta, self._line_x(theta), vt, xb, vb))
        else:                                 # gap closed: impact
            self._open(self._touch(seg.omega, theta, ve, xb, vb, ImpactCause.GAP_CLOSURE))

    def _line_x(self, theta: float) -> float:
        return self.sc.line_offset + self.sc.epsilon * math.sin(theta)

    def _touch(self, omega: float, theta: float, ve: float, xb: float, vb: float,
               cause: ImpactCause) -> Segment:
        """The strip is at the line with velocity ``ve``: impact, stick or separate.

        A relative velocity too small to open a resolvable gap (apex below ZENO_GAP) counts
        as none: the strip then sticks if the line can hold it, else leaves with the line's
        velocity (the contact force decides, the gap's curvature carries it away).
        """
        sc, alpha = self.sc, self._alpha
        vt = sc.epsilon * omega * math.cos(theta)
        rel = ve - vt                                     # gap rate, < 0 approaching
        xt = self._line_x(theta)
        force = required_contact_force(sc, omega, theta, xb)
        negligible = (abs(rel) <= 1e-14 * max(abs(vt), abs(ve))
                      or rel * rel * sc.mu <= 2.0 * abs(force) * ZENO_GAP)
        if negligible:
            if force < 0.0:
                return self._flight(omega, theta, xt, ve, xb, vb)
            # sticking sets the strip velocity to the line's: book the tiny energy jump
            self._truncations.append(
                (self._t * sc.time_s, 0.5 * sc.mu * (vt * vt - ve * ve) * sc.energy_j, 'stick'))
            return self._contact(omega, theta, xb, vb)
        if rel > 0.0:                                     # receding: free flight at once
            return self._flight(omega, theta, xt, ve, xb, vb)
        approach = -rel
        rebound = alpha * approach
        chatter_end = (rebound > 0.0 and force > 0.0
                       and rebound * rebound * sc.mu < 2.0 * force * ZENO_GAP)
        after = vt if chatter_end or rebound == 0.0 else vt + rebound
        loss = 0.5 * sc.mu * approach * approach * (1.0 if chatter_end else 1.0 - alpha * alpha)
        self._record_impact(approach, ve, after, vt, omega, cause, chatter_end, loss)
        if after == vt:
            return (self._contact(omega, theta, xb, vb) if force >= 0.0
                    else self._flight(omega, theta, xt, vt, xb, vb))
        return self._flight(omega, theta, xt, after, xb, vb)

    def _record_impact(self, approach: float, before: float, after: float, vt: float,
                       omega: float, cause: ImpactCause, chatter_end: bool,
                       loss: float) -> None:
        sc = self.sc
        V = sc.velocity_mps
        self._impacts.append(Impact(
            index=self.impact_count, t_s=self._t * sc.time_s,
            approach_velocity_mps=approach * V, strip_velocity_before_mps=before * V,
            strip_velocity_after_mps=after * V, line_velocity_mps=vt * V,
            impulse_ns=sc.mu * (after - before) * sc.impulse_ns,
            energy_loss_j=loss * sc.energy_j, speed_mps=sc.speed_mps(omega),
            cause=cause, chatter_end=chatter_end))
        self.impact_count += 1


def check_speed(speed_mps: float) -> None:
    """Refuse a running speed that is not a finite number >= 0 [m/s]."""
    try:
        value = float(speed_mps)
    except (TypeError, ValueError) as err:
        raise ParameterError(f'speed {speed_mps!r} m/s is not a number') from err
    if not math.isfinite(value) or value < 0.0:
        raise ParameterError(f'speed {speed_mps!r} m/s must be finite and >= 0')


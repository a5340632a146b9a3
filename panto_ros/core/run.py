"""Batch driver: run a scenario on the integrator and collect the results (SI).

``simulate`` is what the CLI, the sweeps and the regression tests call; the ROS simulator
node drives ``ImpactOscillator`` itself, with the same schedule logic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from panto_ros.core.parameters import PantographParameters
from panto_ros.core.schedule import SpeedSchedule
from panto_ros.core.simulator import (
    Impact,
    ImpactOscillator,
    InitialState,
    StateSamples,
    Trajectory,
    Transition,
)
from panto_ros.core.theory import critical_speeds

#: railway practice counts losses of contact of at least 5 ms as arcs (EN 50317)
ARC_MIN_DURATION_S = 0.005
#: Gauss-Legendre nodes per quadrature panel of the line's work
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True, slots=True)
class EnergyBudget:
    """Energy bookkeeping of a run [J].

    final - initial = line work in contact + impact jumps + sticking truncations + the line's
    work through ramp steps (the strip following the line's velocity jump).
    """

    initial_j: float
    final_j: float
    line_work_j: float
    impact_change_j: float
    impact_loss_j: float
    truncation_j: float
    ramp_step_work_j: float

    @property
    def residual_j(self) -> float:
        """Imbalance of the budget (round-off and quadrature error only)."""
        return (self.final_j - self.initial_j - self.line_work_j - self.impact_change_j
                - self.truncation_j - self.ramp_step_work_j)


class SimulationResult:
    """Impacts, mode intervals and dense output of one run."""

    def __init__(self, params: PantographParameters, schedule: SpeedSchedule, duration_s: float,
                 impacts: list[Impact], transitions: list[Transition],
                 trajectory: Trajectory,
                 truncations: list[tuple[float, float, str]] | None = None) -> None:
        self.params = params
        self.schedule = schedule
        self.duration_s = duration_s
        self.impacts = impacts
        self.transitions = transitions
        self.trajectory = trajectory
        self.truncations = truncations or []

    def sample(self, times_s: np.ndarray) -> StateSamples:
        """Exact states at the given times [s]."""
        return self.trajectory.sample(times_s)

    def sample_uniform(self, dt_s: float) -> StateSamples:
        """Exact states every dt_s from 0 to the end (inclusive when it falls on the grid)."""
        n = int(math.floor(self.duration_s / dt_s + 1e-9)) + 1
        return self.sample(np.arange(n) * dt_s)

    def intervals(self) -> list[tuple[float, float, bool]]:
        """(start [s], end [s], in_contact) for each stretch of one mode, zero-length dropped."""
        out: list[tuple[float, float, bool]] = []
        ends = [tr.t_s for tr in self.transitions[1:]] + [self.duration_s]
        for tr, end in zip(self.transitions, ends):
            if end > tr.t_s:
                if out and out[-1][2] == tr.in_contact:
                    out[-1] = (out[-1][0], end, tr.in_contact)
                else:
                    out.append((tr.t_s, end, tr.in_contact))
        return out

    def contact_losses(self) -> list[tuple[float, float]]:
        """(start [s], end [s]) of each loss of contact: a free flight of the strip.

        A loss starts when the strip leaves the line (separation from contact, or the
        rebound of an impact) and ends when it touches the line again (the next impact) or
        at the end of the run. Each impact thus ends one loss, and a rebound starts the next.
        """
        times = np.array([i.t_s for i in self.impacts])
        out: list[tuple[float, float]] = []
        for a, b, contact in self.intervals():
            if contact:
                continue
            inner = times[(times > a) & (times < b)].tolist()
            edges = [a, *inner, b]
            out += list(zip(edges[:-1], edges[1:]))
        return out

    @property
    def final_in_contact(self) -> bool:
        """Whether the strip is on the line at the end of the run."""
        return self.intervals()[-1][2] if self.intervals() else True

    def energy_budget(self) -> EnergyBudget:
        """Energy bookkeeping with the line's work integrated by Gauss-Legendre quadrature."""
        traj = self.trajectory
        ends = [s.t0 for s in traj.segments[1:]] + [traj.t_end_s / self.params.scales.time_s]
        work = 0.0
        T = self.params.scales.time_s
        for seg, end in zip(traj.segments, ends):
            if not seg.contact or end <= seg.t0:
                continue
            a, b = seg.t0 * T, end * T
            w_max = max(seg.omega, math.sqrt(self.params.scales.kappa + 1.0)) / T
            panels = max(1, math.ceil((b - a) * w_max / (math.pi / 2.0)))
            edges = np.linspace(a, b, panels + 1)
            half = 0.5 * np.diff(edges)
            mids = 0.5 * (edges[:-1] + edges[1:])
            times = (mids[:, None] + half[:, None] * _GL_X[None, :]).ravel()
            weights = (half[:, None] * _GL_W[None, :]).ravel()
            # interior points only: the segment's own closed form, not the next one's
            st = traj.sample(np.clip(times, a, np.nextafter(b, a)))
            work += float(np.sum(weights * st.contact_force_n * st.line_velocity_mps))
        change = sum(i.impulse_ns * i.line_velocity_mps - i.energy_loss_j for i in self.impacts)
        loss = sum(i.energy_loss_j for i in self.impacts)
        start, end = traj.sample([traj.t_start_s, traj.t_end_s]).mechanical_energy_j
        # the state at t_start is after any initial impact: add that impact back
        initial_jump = sum(i.impulse_ns * i.line_velocity_mps - i.energy_loss_j
                           for i in self.impacts if i.t_s == traj.t_start_s)
        t0 = traj.t_start_s
        initial_jump += sum(e for t, e, _ in self.truncations if t == t0)
        return EnergyBudget(float(start) - initial_jump, float(end), work, change, loss,
                            sum(e for _, e, kind in self.truncations if kind == 'stick'),
                            sum(e for _, e, kind in self.truncations if kind == 'ramp'))

    def summary(self) -> dict[str, object]:
        """Headline numbers (JSON-ready)."""
        crit = critical_speeds(self.params)
        losses = self.contact_losses()
        flight_time = sum(b - a for a, b in losses)
        arcs = [(a, b) for a, b in losses if b - a >= ARC_MIN_DURATION_S]
        return {
            'duration_s': self.duration_s,
            'n_impacts': len(self.impacts),
            'n_chatter_ends': sum(1 for i in self.impacts if i.chatter_end),
            'n_contact_losses': len(losses),
            'n_arcs': len(arcs),
            'arcing_percent': 100.0 * sum(b - a for a, b in arcs) / self.duration_s
            if self.duration_s > 0 else 0.0,
            'loss_of_contact_percent': 100.0 * flight_time / self.duration_s
            if self.duration_s > 0 else 0.0,
            'final_in_contact': self.final_in_contact,
            'last_impact_s': self.impacts[-1].t_s if self.impacts else None,
            'max_approach_velocity_mps': max((i.approach_velocity_mps for i in self.impacts),
                                             default=0.0),
            'critical_speed_kmh': crit.critical_speed_mps * 3.6,
            'loss_bands_kmh': [[lo * 3.6, hi * 3.6] for lo, hi in crit.bands],
            'restitution': self.params.restitution,
        }


def simulate(params: PantographParameters, schedule: SpeedSchedule | float, duration_s: float,
             initial: InitialState | None = None) -> SimulationResult:
    """Run a scenario from t = 0 to duration_s [s]; ``schedule`` may be a constant speed [m/s]."""
    if not (math.isfinite(duration_s) and duration_s >= 0.0):
        raise ValueError(f'duration {duration_s!r} s must be finite and >= 0')
    if not isinstance(schedule, SpeedSchedule):
        schedule = SpeedSchedule.constant(schedule)
    osc = ImpactOscillator(params, schedule.initial_speed_mps, initial, keep_history=True)
    impacts: list[Impact] = []
    transitions: list[Transition] = []
    truncations: list[tuple[float, float, str]] = []
    for t, speed, ramp_step in schedule.speed_changes():
        if t > duration_s:
            break
        adv = osc.advance_to(t)
        impacts += adv.impacts
        transitions += adv.transitions
        truncations += adv.truncations
        impacts += osc.set_speed(speed, ramp_step)
    adv = osc.advance_to(duration_s)
    impacts += adv.impacts + osc.impacts
    transitions += adv.transitions
    truncations += adv.truncations
    return SimulationResult(params, schedule, duration_s, impacts, transitions, osc.trajectory(),
                            truncations)

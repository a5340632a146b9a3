"""Loss-of-contact detection from a time-ordered stream of state samples and impacts.

The detector sees the run as the simulator publishes it: state samples at the publish
rate and every impact at its exact time, merged in time order (``ContactMonitor`` does the
merging). Rules, matching the core's ``SimulationResult.contact_losses``:

* A loss starts at the first sample out of contact after a sample in contact (the
  separation itself lies between the two samples), or exactly at an impact the strip
  rebounded from.
* A loss ends exactly at the next impact, or at the first sample back in contact when the
  strip came back without an impact (grazing contact).
* An impact that arrives while the stream still showed contact proves a flight shorter
  than one sample interval; it is reported as a loss from the last sample in contact to
  the impact (an upper bound of its duration).
* Losses shorter than ``min_duration_s`` are not reported (counted in ``ignored``).
"""

from __future__ import annotations

from panto_ros.monitor.records import ContactLoss, ImpactRecord, StateRecord


class LossDetector:
    """Stateful loss-of-contact detector; feed it states and impacts in time order.

    Args:
        min_duration_s: Losses shorter than this are ignored [s].
        arc_min_duration_s: Losses at least this long are arcs [s] (railway: 5 ms).
    """

    def __init__(self, min_duration_s: float = 0.0, arc_min_duration_s: float = 0.005) -> None:
        self.min_duration_s = float(min_duration_s)
        self.arc_min_duration_s = float(arc_min_duration_s)
        self.reset()

    def reset(self) -> None:
        """Forget the run (e.g. when the simulator restarts)."""
        self.count = 0
        self.ignored = 0
        self._flying = False
        self._start_s = 0.0
        self._max_gap_m = 0.0
        self._last_contact_s: float | None = None
        self._last_t_s: float | None = None

    @property
    def open_start_s(self) -> float | None:
        """Start [s] of the loss in progress, None while in contact."""
        return self._start_s if self._flying else None

    def add_state(self, state: StateRecord) -> list[ContactLoss]:
        """Process one state sample; returns the loss it ends (grazing return), if any."""
        out: list[ContactLoss] = []
        if state.in_contact:
            if self._flying:
                out += self._close(state.t_s, 0, 0.0, state.speed_mps)
            self._last_contact_s = state.t_s
        else:
            if not self._flying:
                self._open(state.t_s)
            self._max_gap_m = max(self._max_gap_m, state.gap_m)
        self._last_t_s = state.t_s
        return out

    def add_impact(self, impact: ImpactRecord) -> list[ContactLoss]:
        """Process one impact; returns the loss it ends, if any."""
        out: list[ContactLoss] = []
        if self._flying:
            out += self._close(impact.t_s, 1, impact.approach_velocity_mps, impact.speed_mps)
        elif (impact.gap_closure and self._last_contact_s is not None
              and self._last_t_s == self._last_contact_s and impact.t_s > self._last_contact_s):
            # a flight between two samples: only the impact shows it
            self._open(self._last_contact_s)
            out += self._close(impact.t_s, 1, impact.approach_velocity_mps, impact.speed_mps)
        if impact.rebound:
            self._open(impact.t_s)
        self._last_t_s = impact.t_s
        return out

    def _open(self, t_s: float) -> None:
        self._flying = True
        self._start_s = t_s
        self._max_gap_m = 0.0

    def _close(self, t_s: float, impacts: int, approach_mps: float,
               speed_mps: float) -> list[ContactLoss]:
        self._flying = False
        duration = t_s - self._start_s
        if duration < self.min_duration_s or duration < 0.0:
            self.ignored += 1
            return []
        loss = ContactLoss(
            index=self.count, start_s=self._start_s, end_s=t_s, max_gap_m=self._max_gap_m,
            impacts=impacts, max_approach_velocity_mps=approach_mps, speed_mps=speed_mps,
            is_arc=duration >= self.arc_min_duration_s)
        self.count += 1
        return [loss]

"""The monitor as a stream processor: states and impacts in, losses and statistics out.

State samples and impacts travel on two topics, so they may arrive in either order. Each
state sample carries ``impact_count``, the number of impacts up to its time; a sample is
processed only once those impacts have arrived, so the detector always sees one
time-ordered stream, whatever the arrival order. If impacts are lost, a sample waits at
most ``max_held_samples`` samples, then is processed without them.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from panto_ros.monitor.losses import LossDetector
from panto_ros.monitor.quality import Thresholds
from panto_ros.monitor.records import ContactLoss, ContactStats, ImpactRecord, StateRecord
from panto_ros.monitor.stats import WindowStatistics


@dataclass(frozen=True, slots=True)
class MonitorConfig:
    """Settings of the monitor (the contact_monitor node's parameters).

    Attributes:
        window_s: Sliding window of the statistics [s].
        stats_period_s: Statistics are produced every stats_period_s of simulation time [s].
        min_loss_duration_s: Losses shorter than this are ignored [s] (default 0: every
            loss the stream shows; the stream cannot show a return to contact shorter than
            one sample interval anyway).
        arc_min_duration_s: Losses at least this long count as arcs [s] (railway: 5 ms).
        filter_cutoff_hz: Low-pass cut-off of the filtered figures [Hz] (railway: 20 Hz).
        thresholds: Limits of the OK/WARN/ERROR criteria.
        max_held_samples: Samples held back waiting for their impacts before giving up [1].
    """

    window_s: float = 1.0
    stats_period_s: float = 0.1
    min_loss_duration_s: float = 0.0
    arc_min_duration_s: float = 0.005
    filter_cutoff_hz: float = 20.0
    thresholds: Thresholds = field(default_factory=Thresholds)
    max_held_samples: int = 1000


class MonitorOutput(NamedTuple):
    """What one input produced."""

    losses: list[ContactLoss]
    stats: list[ContactStats]
    missing: int
    restarted: bool


_NOTHING = MonitorOutput([], [], 0, False)


class ContactMonitor:
    """Merges states and impacts in time order and feeds the detector and the window.

    Args:
        config: The monitor settings.
    """

    def __init__(self, config: MonitorConfig | None = None) -> None:
        self.config = config or MonitorConfig()
        self.detector = LossDetector(self.config.min_loss_duration_s,
                                     self.config.arc_min_duration_s)
        self.window = WindowStatistics(self.config.window_s, self.config.filter_cutoff_hz,
                                       self.config.arc_min_duration_s)
        self.reset()

    def reset(self) -> None:
        """Forget the run."""
        self.detector.reset()
        self.window.reset()
        self._held: deque[StateRecord] = deque()
        self._impacts: deque[ImpactRecord] = deque()
        self._impacts_seen = 0
        self._last_sequence: int | None = None
        self._last_t: float | None = None
        self._next_stats: int | None = None
        self.samples = 0
        self.impacts = 0
        self.missing_samples = 0
        self.restarts = 0
        self.impacts_given_up = 0

    def add_impact(self, impact: ImpactRecord) -> MonitorOutput:
        """Take one impact; may release held samples."""
        self._impacts.append(impact)
        self._impacts_seen = max(self._impacts_seen, impact.index + 1)
        return self._drain([], [], 0, False) if self._held else _NOTHING

    def add_state(self, state: StateRecord) -> MonitorOutput:
        """Take one state sample; returns what it (and anything it released) produced."""
        missing, restarted = 0, False
        if self._last_sequence is not None and (state.sequence <= self._last_sequence
                                                or (self._last_t is not None
                                                    and state.t_s < self._last_t)):
            restarts = self.restarts + 1
            # impacts of the new run may have arrived before its first sample
            early = [i for i in self._impacts
                     if i.t_s <= state.t_s and i.index < state.impact_count]
            self.reset()
            self.restarts = restarts
            restarted = True
            for impact in early:
                self._impacts.append(impact)
                self._impacts_seen = max(self._impacts_seen, impact.index + 1)
        elif self._last_sequence is not None and state.sequence > self._last_sequence + 1:
            missing = state.sequence - self._last_sequence - 1
            self.missing_samples += missing
            self.window.add_missing(state.t_s, missing)
        self._last_sequence = state.sequence
        self._last_t = state.t_s
        self._held.append(state)
        return self._drain([], [], missing, restarted)

    def _drain(self, losses: list[ContactLoss], stats: list[ContactStats], missing: int,
               restarted: bool) -> MonitorOutput:
        while self._held:
            state = self._held[0]
            if self._impacts_seen < state.impact_count:
                if len(self._held) <= self.config.max_held_samples:
                    break
                self.impacts_given_up += state.impact_count - self._impacts_seen
                self._impacts_seen = state.impact_count
            self._held.popleft()
            while self._impacts and self._impacts[0].index < state.impact_count:
                impact = self._impacts.popleft()
                self.impacts += 1
                self.window.add_impact(impact.t_s, impact.approach_velocity_mps)
                losses += self._record(self.detector.add_impact(impact))
            losses += self._record(self.detector.add_state(state))
            self.samples += 1
            self.window.add_sample(state.t_s, state.contact_force_n)
            stats += self._maybe_stats(state.t_s)
        return MonitorOutput(losses, stats, missing, restarted)

    def _record(self, losses: list[ContactLoss]) -> list[ContactLoss]:
        for loss in losses:
            self.window.add_loss(loss)
        return losses

    def _maybe_stats(self, t_s: float) -> list[ContactStats]:
        period = self.config.stats_period_s
        if not period > 0.0:
            return []
        n = math.floor(t_s / period + 1e-9)
        if self._next_stats is None:
            self._next_stats = n + 1
            return []
        if n < self._next_stats:
            return []
        self._next_stats = n + 1
        return [self.statistics(t_s)]

    def statistics(self, t_end_s: float | None = None) -> ContactStats:
        """The window statistics now (at the latest processed sample by default)."""
        t = t_end_s if t_end_s is not None else (self._last_t or 0.0)
        return self.window.statistics(t, self.detector.open_start_s)


def analyse(t_s: Sequence[float] | np.ndarray, in_contact: Sequence[bool] | np.ndarray,
            contact_force_n: Sequence[float] | np.ndarray,
            impacts: Iterable[ImpactRecord] = (), *,
            gap_m: Sequence[float] | np.ndarray | None = None,
            speed_mps: Sequence[float] | np.ndarray | None = None,
            sequence: Sequence[int] | np.ndarray | None = None,
            config: MonitorConfig | None = None) -> tuple[list[ContactLoss], list[ContactStats]]:
    """Run the monitor over arrays of a whole run (e.g. from a bag or the core).

    Args:
        t_s: Sample times [s], increasing.
        in_contact: Contact flags of the samples.
        contact_force_n: Contact forces [N].
        impacts: The run's impacts, in order.
        gap_m: Gaps [m] (zeros if omitted).
        speed_mps: Speeds [m/s] (zeros if omitted).
        sequence: Sequence numbers (0, 1, 2, ... if omitted).
        config: Monitor settings.

    Returns:
        (losses, statistics every ``config.stats_period_s``).
    """
    t = np.asarray(t_s, dtype=float)
    n = len(t)
    gaps = np.zeros(n) if gap_m is None else np.asarray(gap_m, dtype=float)
    speeds = np.zeros(n) if speed_mps is None else np.asarray(speed_mps, dtype=float)
    seqs = np.arange(n) if sequence is None else np.asarray(sequence)
    impact_list = sorted(impacts, key=lambda i: i.index)
    impact_times = np.array([i.t_s for i in impact_list])
    counts = np.searchsorted(impact_times, t, side='right') if impact_list else np.zeros(n, int)
    monitor = ContactMonitor(config)
    for impact in impact_list:
        monitor.add_impact(impact)
    losses: list[ContactLoss] = []
    stats: list[ContactStats] = []
    contact = np.asarray(in_contact, dtype=bool)
    force = np.asarray(contact_force_n, dtype=float)
    for k in range(n):
        out = monitor.add_state(StateRecord(
            float(t[k]), int(seqs[k]), bool(contact[k]), float(force[k]), float(gaps[k]),
            float(speeds[k]), int(counts[k])))
        losses += out.losses
        stats += out.stats
    return losses, stats

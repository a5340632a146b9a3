"""Sliding-window contact-quality statistics (railway practice, EN 50317/50367 style).

Figures over the window (t_end - window_s, t_end] of simulation time: mean contact force
Fm, standard deviation sigma, actual min/max, statistical min/max Fm -+ 3 sigma, the same on
the force low-passed at ``cutoff_hz`` (2nd-order Butterworth, causal, applied sample by
sample so that it is identical live and on arrays), the loss-of-contact ratio counting all
losses and counting only losses >= ``arc_min_duration_s`` (arcing ratio NQ), the losses
and arcs that ended in the window, the impact rate, the worst approach velocity and the
state samples missing from sequence gaps.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from panto_ros.monitor.records import ContactLoss, ContactStats


class LowPass:
    """2nd-order Butterworth low-pass (bilinear transform), one sample at a time.

    The filter starts in steady state on its first input (no start-up transient) and
    adopts the sample interval of the first two inputs.

    Args:
        cutoff_hz: Cut-off frequency [Hz]; 0 or a cut-off at or above Nyquist passes the
            signal through unchanged.
    """

    def __init__(self, cutoff_hz: float) -> None:
        self.cutoff_hz = float(cutoff_hz)
        self.reset()

    def reset(self) -> None:
        """Forget the state and the sample interval."""
        self._coeffs: tuple[float, float, float, float, float] | None = None
        self._passthrough = False
        self._z1 = self._z2 = 0.0
        self._prev: tuple[float, float] | None = None

    @staticmethod
    def coefficients(cutoff_hz: float, dt_s: float) -> tuple[float, float, float, float, float]:
        """(b0, b1, b2, a1, a2) of the filter for a sample interval dt_s [s]."""
        k = math.tan(math.pi * cutoff_hz * dt_s)
        norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
        b0 = k * k * norm
        return (b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm,
                (1.0 - math.sqrt(2.0) * k + k * k) * norm)

    def __call__(self, t_s: float, x: float) -> float:
        """Filter the sample x taken at t_s [s]; returns the filtered value."""
        if self._passthrough:
            return x
        if self._coeffs is None:
            if self._prev is None:
                self._prev = (t_s, x)
                return x
            t0, x0 = self._prev
            dt = t_s - t0
            if not (self.cutoff_hz > 0.0 and dt > 0.0 and self.cutoff_hz * dt < 0.5):
                self._passthrough = True
                return x
            self._coeffs = b0, b1, b2, a1, a2 = self.coefficients(self.cutoff_hz, dt)
            # steady state on x0, then filter x0 once (it was returned unfiltered)
            self._z1, self._z2 = (1.0 - b0) * x0, (b2 - a2) * x0
        b0, b1, b2, a1, a2 = self._coeffs
        y = b0 * x + self._z1
        self._z1 = b1 * x - a1 * y + self._z2
        self._z2 = b2 * x - a2 * y
        return y

    def filter_array(self, t_s: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Filter a whole array (continuing the current state)."""
        return np.array([self(float(t), float(v)) for t, v in zip(t_s, x)])


def _moments(force: np.ndarray) -> tuple[float, float]:
    if force.size == 0:
        return math.nan, math.nan
    return float(force.mean()), float(force.std())


class WindowStatistics:
    """The sliding window of samples, impacts, losses and sequence gaps.

    Args:
        window_s: Window length [s].
        cutoff_hz: Low-pass cut-off for the filtered figures [Hz] (railway: 20 Hz).
        arc_min_duration_s: Minimum duration of a loss counted as an arc [s].
    """

    def __init__(self, window_s: float = 1.0, cutoff_hz: float = 20.0,
                 arc_min_duration_s: float = 0.005) -> None:
        self.window_s = float(window_s)
        self.cutoff_hz = float(cutoff_hz)
        self.arc_min_duration_s = float(arc_min_duration_s)
        self.reset()

    def reset(self) -> None:
        """Forget everything (new run)."""
        self._lowpass = LowPass(self.cutoff_hz)
        self._samples: deque[tuple[float, float, float]] = deque()
        self._impacts: deque[tuple[float, float]] = deque()
        self._losses: deque[ContactLoss] = deque()
        self._missing: deque[tuple[float, int]] = deque()
        self._first_t: float | None = None

    def add_sample(self, t_s: float, force_n: float) -> None:
        """Add one state sample (time [s], contact force [N])."""
        if self._first_t is None:
            self._first_t = t_s
        self._samples.append((t_s, force_n, self._lowpass(t_s, force_n)))
        self._prune(t_s)

    def add_impact(self, t_s: float, approach_velocity_mps: float) -> None:
        """Add one impact (time [s], approach velocity [m/s])."""
        self._impacts.append((t_s, approach_velocity_mps))

    def add_loss(self, loss: ContactLoss) -> None:
        """Add one completed loss of contact."""
        self._losses.append(loss)

    def add_missing(self, t_s: float, count: int) -> None:
        """Record ``count`` samples missing just before time t_s [s]."""
        self._missing.append((t_s, count))

    def _prune(self, t_end: float) -> None:
        t0 = t_end - self.window_s
        while self._samples and self._samples[0][0] <= t0:
            self._samples.popleft()
        while self._impacts and self._impacts[0][0] <= t0:
            self._impacts.popleft()
        while self._losses and self._losses[0].end_s <= t0:
            self._losses.popleft()
        while self._missing and self._missing[0][0] <= t0:
            self._missing.popleft()

    def statistics(self, t_end_s: float, open_loss_start_s: float | None = None) -> ContactStats:
        """The figures over (t_end_s - window_s, t_end_s].

        Args:
            t_end_s: End of the window [s] (normally the time of the latest sample).
            open_loss_start_s: Start [s] of a loss still in progress, counted up to t_end_s.
        """
        self._prune(t_end_s)
        t0 = t_end_s - self.window_s
        covered = min(self.window_s, t_end_s - (self._first_t if self._first_t is not None
                                                else t_end_s))
        rows = np.array(self._samples, dtype=float).reshape(-1, 3)
        force, filtered = rows[:, 1], rows[:, 2]
        fm, sd = _moments(force)
        fmf, sdf = _moments(filtered)
        start = max(t0, self._first_t if self._first_t is not None else t0)
        intervals = [(loss.start_s, loss.end_s, loss.is_arc) for loss in self._losses]
        if open_loss_start_s is not None:
            intervals.append((open_loss_start_s, t_end_s,
                              t_end_s - open_loss_start_s >= self.arc_min_duration_s))
        lost = arced = 0.0
        for a, b, arc in intervals:
            overlap = max(0.0, min(b, t_end_s) - max(a, start))
            lost += overlap
            arced += overlap if arc else 0.0
        impacts = [u for t, u in self._impacts if t0 < t <= t_end_s]
        ended = [loss for loss in self._losses if t0 < loss.end_s <= t_end_s]
        ratio = 100.0 / covered if covered > 0.0 else 0.0
        return ContactStats(
            t_end_s=t_end_s, window_s=covered, samples=len(force),
            mean_force_n=fm, std_force_n=sd,
            min_force_n=float(force.min()) if force.size else math.nan,
            max_force_n=float(force.max()) if force.size else math.nan,
            statistical_min_force_n=fm - 3.0 * sd, statistical_max_force_n=fm + 3.0 * sd,
            filter_cutoff_hz=self.cutoff_hz,
            mean_force_filtered_n=fmf, std_force_filtered_n=sdf,
            statistical_min_force_filtered_n=fmf - 3.0 * sdf,
            statistical_max_force_filtered_n=fmf + 3.0 * sdf,
            loss_of_contact_percent=min(100.0, lost * ratio),
            arcing_percent=min(100.0, arced * ratio),
            arc_min_duration_s=self.arc_min_duration_s,
            losses=len(ended), arcs=sum(1 for loss in ended if loss.is_arc),
            impact_rate_hz=len(impacts) / covered if covered > 0.0 else 0.0,
            max_approach_velocity_mps=max(impacts, default=0.0),
            missing_samples=sum(n for t, n in self._missing if t0 < t <= t_end_s))

"""Contact-quality criteria: statistics + thresholds -> OK / WARN / ERROR with reasons.

Defaults follow railway practice as quoted in DESIGN.md section 4 (make them parameters,
they are not gospel): statistical minimum of the filtered force Fm - 3 sigma > 0 (WARN
otherwise), sigma <= 0.3 Fm (WARN), arcing ratio NQ <= 0.2 % (ERROR), and no missing
state samples (ERROR: the stream itself is not trustworthy then).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from panto_ros.monitor.records import ContactStats


class Level(IntEnum):
    """Diagnostic levels, numerically equal to diagnostic_msgs/DiagnosticStatus's."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True, slots=True)
class Thresholds:
    """Limits of the contact-quality criteria.

    Attributes:
        min_statistical_force_n: Fm - 3 sigma (filtered) must exceed this [N]; else WARN.
        max_std_ratio: sigma / Fm (filtered) must not exceed this [1]; else WARN.
        max_arcing_percent: Arcing ratio NQ must not exceed this [percent]; else ERROR.
        max_missing_samples: Missing samples in the window allowed [1]; more: ERROR.
    """

    min_statistical_force_n: float = 0.0
    max_std_ratio: float = 0.3
    max_arcing_percent: float = 0.2
    max_missing_samples: int = 0


@dataclass(frozen=True, slots=True)
class Check:
    """Outcome of one criterion."""

    name: str
    level: Level
    value: float
    limit: float
    message: str


def assess(stats: ContactStats, limits: Thresholds) -> tuple[Level, str, list[Check]]:
    """Apply the criteria to one statistics record.

    Returns:
        (worst level, one-line summary, the individual checks).
    """
    if stats.samples == 0:
        return Level.STALE, 'no state samples in the window', []
    fm, sd = stats.mean_force_filtered_n, stats.std_force_filtered_n
    ratio = sd / fm if fm > 0.0 else math.inf
    checks = [
        Check('statistical minimum force', Level.WARN
              if not stats.statistical_min_force_filtered_n > limits.min_statistical_force_n
              else Level.OK, stats.statistical_min_force_filtered_n,
              limits.min_statistical_force_n, 'Fm - 3 sigma (filtered) [N] > limit'),
        Check('force standard deviation ratio', Level.WARN if ratio > limits.max_std_ratio
              else Level.OK, ratio, limits.max_std_ratio, 'sigma / Fm (filtered) <= limit'),
        Check('arcing ratio', Level.ERROR if stats.arcing_percent > limits.max_arcing_percent
              else Level.OK, stats.arcing_percent, limits.max_arcing_percent,
              'NQ (losses >= arc minimum) [%] <= limit'),
        Check('missing samples', Level.ERROR
              if stats.missing_samples > limits.max_missing_samples else Level.OK,
              float(stats.missing_samples), float(limits.max_missing_samples),
              'state samples lost in the window <= limit'),
    ]
    worst = max((c.level for c in checks), default=Level.OK)
    failed = [c for c in checks if c.level != Level.OK]
    summary = ('contact quality OK' if not failed else
               '; '.join(f'{c.name} {c.value:.4g} (limit {c.limit:.4g})' for c in failed))
    return Level(worst), summary, checks

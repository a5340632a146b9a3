"""Immutable records of the monitor: what goes in (states, impacts) and what comes out."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from panto_ros.core.simulator import Impact


@dataclass(frozen=True, slots=True)
class StateRecord:
    """The part of one PantographState sample the monitor needs (SI).

    Attributes:
        t_s: Simulation time of the sample [s].
        sequence: Sample number from 0 per simulator run [1].
        in_contact: Whether the strip touches the line.
        contact_force_n: Contact force [N] (0 in free flight).
        gap_m: Gap between strip and line [m] (0 in contact).
        speed_mps: Running speed [m/s].
        impact_count: Impacts up to and including ``t_s`` since the start of the run [1].
    """

    t_s: float
    sequence: int
    in_contact: bool
    contact_force_n: float
    gap_m: float = 0.0
    speed_mps: float = 0.0
    impact_count: int = 0


@dataclass(frozen=True, slots=True)
class ImpactRecord:
    """The part of one ImpactEvent the monitor needs (SI).

    Attributes:
        index: Impact number from 0 per simulator run [1].
        t_s: Simulation time of the impact [s].
        approach_velocity_mps: Relative approach velocity [m/s], >= 0.
        rebound: True when the strip leaves the line again at once (it bounced), False
            when it sticks (chatter end, plastic impact).
        speed_mps: Running speed [m/s].
        gap_closure: True when the gap closed in free flight (not a speed step or the
            initial state in contact), i.e. the impact proves a flight before it.
    """

    index: int
    t_s: float
    approach_velocity_mps: float
    rebound: bool
    speed_mps: float = 0.0
    gap_closure: bool = True


@dataclass(frozen=True, slots=True)
class ContactLoss:
    """One loss of contact: a free flight of the strip, ended by an impact or contact.

    A loss starts when the strip leaves the line (seen at the first state sample out of
    contact, or exactly at the impact it rebounded from) and ends at the impact (exact
    time) or the state sample that shows contact again. This is the definition of
    ``SimulationResult.contact_losses`` in the core: every impact ends one loss.
    """

    index: int
    start_s: float
    end_s: float
    max_gap_m: float
    impacts: int
    max_approach_velocity_mps: float
    speed_mps: float
    is_arc: bool

    @property
    def duration_s(self) -> float:
        """end - start [s]."""
        return self.end_s - self.start_s


@dataclass(frozen=True, slots=True)
class ContactStats:
    """Contact-quality figures over a window of simulation time (fields as ContactStatistics).

    Forces in N, times in s, ratios in percent.
    """

    t_end_s: float
    window_s: float
    samples: int
    mean_force_n: float
    std_force_n: float
    min_force_n: float
    max_force_n: float
    statistical_min_force_n: float
    statistical_max_force_n: float
    filter_cutoff_hz: float
    mean_force_filtered_n: float
    std_force_filtered_n: float
    statistical_min_force_filtered_n: float
    statistical_max_force_filtered_n: float
    loss_of_contact_percent: float
    arcing_percent: float
    arc_min_duration_s: float
    losses: int
    arcs: int
    impact_rate_hz: float
    max_approach_velocity_mps: float
    missing_samples: int


def impact_record(impact: Impact) -> ImpactRecord:
    """The monitor's view of a core impact."""
    return ImpactRecord(
        index=impact.index, t_s=impact.t_s, approach_velocity_mps=impact.approach_velocity_mps,
        rebound=rebounds(impact.chatter_end, impact.strip_velocity_after_mps,
                         impact.line_velocity_mps),
        speed_mps=impact.speed_mps, gap_closure=impact.cause.value == 'gap_closure')


def rebounds(chatter_end: bool, strip_velocity_after_mps: float,
             line_velocity_mps: float) -> bool:
    """Whether an impact leaves the strip moving away from the line (it bounced)."""
    return not chatter_end and strip_velocity_after_mps > line_velocity_mps

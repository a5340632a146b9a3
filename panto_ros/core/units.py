"""Unit conversions at the edges of panto_ros: users think in km/h, messages carry SI."""

from __future__ import annotations

#: metres per second in one kilometre per hour
MPS_PER_KMH = 1000.0 / 3600.0


def kmh_to_mps(speed_kmh: float) -> float:
    """Convert a speed from km/h to m/s."""
    return speed_kmh * MPS_PER_KMH


def mps_to_kmh(speed_mps: float) -> float:
    """Convert a speed from m/s to km/h."""
    return speed_mps / MPS_PER_KMH


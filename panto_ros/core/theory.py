"""Analytic theory of the model: natural frequencies, steady contact force, critical speeds.

In steady continuous contact (A = 0 in paper Eq. 8) the contact force is

    P = 1 + epsilon C(omega) sin(theta),
    C(omega) = kappa - mu omega^2 - kappa^2 / (kappa + 1 - omega^2)
             = D(omega^2) / (kappa + 1 - omega^2),
    D(s) = mu s^2 - (kappa + mu (kappa + 1)) s + kappa

(D is the free-flight characteristic polynomial). The strip loses contact once
epsilon |C(omega)| > 1; the boundaries solve epsilon D(s) = +-(kappa + 1 - s), two
quadratics in s = omega^2, so the critical speeds are closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from panto_ros.core.modes import ModalBasis
from panto_ros.core.parameters import PantographParameters, Scales


def contact_force_coefficient(sc: Scales, omega: float) -> float:
    """C(omega): steady contact-force amplitude per unit epsilon (nondimensional)."""
    s = omega * omega
    return sc.kappa - sc.mu * s - sc.kappa ** 2 / (sc.kappa + 1.0 - s)


def steady_contact_force_n(params: PantographParameters, speed_mps: float) -> tuple[float, float]:
    """(min, max) of the steady-state contact force [N] at a speed, if contact held."""
    sc = params.scales
    amp = sc.epsilon * abs(contact_force_coefficient(sc, sc.omega(speed_mps)))
    return (1.0 - amp) * sc.force_n, (1.0 + amp) * sc.force_n


@dataclass(frozen=True, slots=True)
class CriticalSpeeds:
    """Where steady continuous contact is impossible, SI.

    ``bands``: speed intervals [m/s] of steady loss of contact (upper end may be inf).
    ``critical_speed_mps``: the onset of the band that extends to infinite speed, i.e. the
    speed above which impact oscillation persists at every speed.
    """

    bands: tuple[tuple[float, float], ...]
    critical_speed_mps: float

    @property
    def boundaries_mps(self) -> tuple[float, ...]:
        """All finite band boundaries [m/s], sorted."""
        return tuple(sorted(v for band in self.bands for v in band if math.isfinite(v)))


def _positive_roots(a: float, b: float, c: float) -> list[float]:
    """Positive real roots of a s^2 + b s + c = 0 (a may be 0), without cancellation."""
    if a == 0.0:
        return [-c / b] if b != 0.0 and -c / b > 0.0 else []
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return []
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    roots = [q / a] + ([c / q] if q != 0.0 else [])
    return [r for r in roots if r > 0.0]


def critical_speeds(params: PantographParameters) -> CriticalSpeeds:
    """Steady-state loss-of-contact bands and the critical speed for a parameter set."""
    sc = params.scales
    eps, mu, kappa = sc.epsilon, sc.mu, sc.kappa
    if eps == 0.0:
        return CriticalSpeeds((), math.inf)
    beta2 = kappa + 1.0
    lin = kappa + mu * beta2
    roots = _positive_roots(eps * mu, 1.0 - eps * lin, eps * kappa - beta2)
    roots += _positive_roots(eps * mu, -(1.0 + eps * lin), eps * kappa + beta2)
    edges = sorted(set(roots))

    def lost(s: float) -> bool:
        return eps * abs(contact_force_coefficient(sc, math.sqrt(s))) > 1.0

    points = [0.0, *edges, math.inf]
    bands: list[tuple[float, float]] = []
    for lo, hi in zip(points[:-1], points[1:]):
        mid = 2.0 * lo + 1.0 if math.isinf(hi) else 0.5 * (lo + hi)
        if lost(mid):
            v_lo, v_hi = (sc.speed_mps(math.sqrt(x)) if math.isfinite(x) else math.inf
                          for x in (lo, hi))
            if bands and bands[-1][1] == v_lo:
                bands[-1] = (bands[-1][0], v_hi)
            else:
                bands.append((v_lo, v_hi))
    last = bands[-1] if bands else None
    critical = last[0] if last is not None and math.isinf(last[1]) else math.inf
    return CriticalSpeeds(tuple(bands), critical)


@dataclass(frozen=True, slots=True)
class NaturalFrequencies:
    """Natural frequencies [Hz] of the two modes of motion."""

    contact_body_hz: float
    flight_low_hz: float
    flight_high_hz: float


def natural_frequencies(params: PantographParameters) -> NaturalFrequencies:
    """Body in contact (sqrt(kappa + 1)) and the two free-flight modes, in Hz."""
    sc = params.scales
    low, high = ModalBasis(sc).freqs
    to_hz = 1.0 / (2.0 * math.pi * sc.time_s)
    return NaturalFrequencies(math.sqrt(sc.kappa + 1.0) * to_hz, low * to_hz, high * to_hz)


def resonance_speed_mps(params: PantographParameters) -> float:
    """Speed [m/s] at which the corrugation excites the body's contact resonance.

    That is omega^2 = kappa + 1.
    """
    sc = params.scales
    return sc.speed_mps(math.sqrt(sc.kappa + 1.0))

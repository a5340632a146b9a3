"""Closed-form solutions of the two modes of the model, in nondimensional form.

Free flight (P = 0): ``mu x_e'' + kappa (x_e - x_b) = 0``, ``x_b'' - kappa x_e +
(kappa + 1) x_b = 0`` -- a linear two-degree-of-freedom system solved by its two modes.
Contact: ``x_e = x_t = epsilon sin(theta) + (1 + kappa) / kappa`` and the body obeys paper
Eq. (7), solved by Eq. (8) (with the secular particular solution at the exact resonance
omega^2 = kappa + 1). The contact force follows from Eq. (3) *with* the strip inertia:

    P = mu x_t'' + kappa (x_t - x_b)
      = 1 + epsilon (kappa - mu omega^2 - kappa^2 / (kappa + 1 - omega^2)) sin(theta)
        - kappa A cos(sqrt(kappa + 1) t + phi)

(paper Eq. 9 prints ``omega^2`` where ``mu omega^2`` belongs). All times here are local to a
segment: s = t - t0, and theta = theta0 + omega s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from panto_ros.core.parameters import Scales
from panto_ros.core.trig import TrigSum

#: |kappa + 1 - omega^2| / (kappa + 1) below which the resonant (secular) body solution is used
RESONANCE_TOL = 1e-9


@dataclass(frozen=True, slots=True)
class Segment:
    """One stretch of motion in one mode, closed form in local time s = t - t0 (nondim).

    ``strip`` and ``body`` give x_e(s) and x_b(s); the line is
    ``line_offset + epsilon sin(theta0 + omega s)``. ``event`` is the function whose first
    negative value ends the segment: the gap in flight, the contact force in contact.
    """

    t0: float
    contact: bool
    omega: float
    theta0: float
    strip: TrigSum
    body: TrigSum
    event: TrigSum


class ModalBasis:
    """Free-flight modes of a parameter set: frequencies and shapes (strip, body)."""

    __slots__ = ('freqs', 'shapes', '_inv')

    def __init__(self, sc: Scales) -> None:
        mu, kappa = sc.mu, sc.kappa
        b = kappa + mu * (kappa + 1.0)
        disc = math.sqrt(b * b - 4.0 * mu * kappa)
        # roots of mu s^2 - b s + kappa = 0, the small one computed without cancellation
        s_high = (b + disc) / (2.0 * mu)
        s_low = kappa / (mu * s_high)
        self.freqs = (math.sqrt(s_low), math.sqrt(s_high))
        self.shapes = tuple((kappa, kappa - mu * s) for s in (s_low, s_high))
        (e1, b1), (e2, b2) = self.shapes
        det = e1 * b2 - e2 * b1
        self._inv = (b2 / det, -e2 / det, -b1 / det, e1 / det)

    def coordinates(self, strip: float, body: float) -> tuple[float, float]:
        """Modal coordinates of a (strip, body) vector."""
        i11, i12, i21, i22 = self._inv
        return i11 * strip + i12 * body, i21 * strip + i22 * body


def line_sum(sc: Scales, omega: float, theta0: float, freqs: tuple[float, ...],
             slot: int) -> TrigSum:
    """The line position x_t(s) as a TrigSum on the frequency slots ``freqs``."""
    a = [0.0] * len(freqs)
    b = [0.0] * len(freqs)
    a[slot] = sc.epsilon * math.sin(theta0)
    b[slot] = sc.epsilon * math.cos(theta0)
    return TrigSum(sc.line_offset, freqs, a, b)


def flight_segment(sc: Scales, basis: ModalBasis, t0: float, omega: float, theta0: float,
                   strip_x: float, strip_v: float, body_x: float, body_v: float) -> Segment:
    """Free flight from the given state; the event function is the gap x_e - x_t."""
    w1, w2 = basis.freqs
    freqs = (w1, w2, omega)
    c1, c2 = basis.coordinates(strip_x, body_x)
    d1, d2 = basis.coordinates(strip_v, body_v)
    (e1, b1), (e2, b2) = basis.shapes
    sa, sb = d1 / w1, d2 / w2
    strip = TrigSum(0.0, freqs, (e1 * c1, e2 * c2, 0.0), (e1 * sa, e2 * sb, 0.0))
    body = TrigSum(0.0, freqs, (b1 * c1, b2 * c2, 0.0), (b1 * sa, b2 * sb, 0.0))
    eps = sc.epsilon
    gap = TrigSum(-sc.line_offset, freqs,
                  (e1 * c1, e2 * c2, -eps * math.sin(theta0)),
                  (e1 * sa, e2 * sb, -eps * math.cos(theta0)))
    return Segment(t0, False, omega, theta0, strip, body, gap)


def contact_segment(sc: Scales, t0: float, omega: float, theta0: float,
                    body_x: float, body_v: float) -> Segment:
    """Contact from the given body state; the event function is the contact force P."""
    kappa, eps, mu = sc.kappa, sc.epsilon, sc.mu
    beta2 = kappa + 1.0
    beta = math.sqrt(beta2)
    freqs = (beta, omega)
    sin0, cos0 = math.sin(theta0), math.cos(theta0)
    detuning = beta2 - omega * omega
    if abs(detuning) > RESONANCE_TOL * beta2:
        resp = kappa * eps / detuning             # forced response amplitude, Eq. (8)
        hom_a = body_x - 1.0 - resp * sin0
        hom_b = (body_v - resp * omega * cos0) / beta
        body = TrigSum(1.0, freqs, (hom_a, resp * sin0), (hom_b, resp * cos0))
    else:
        # x_b = 1 + D s cos(theta0 + beta s) + homogeneous, D = -kappa eps / (2 beta)
        amp = -kappa * eps / (2.0 * beta)
        hom_a = body_x - 1.0
        hom_b = (body_v - amp * cos0) / beta
        body = TrigSum(1.0, freqs, (hom_a, 0.0), (hom_b, 0.0),
                       (amp * cos0, 0.0), (-amp * sin0, 0.0))
    strip = line_sum(sc, omega, theta0, freqs, 1)
    # P = mu x_t'' + kappa x_t - kappa x_b (Eq. 3 with x_e = x_t)
    force = TrigSum(
        kappa * sc.line_offset - kappa * body.c, freqs,
        [-kappa * body.a[0], (kappa - mu * omega * omega) * strip.a[1] - kappa * body.a[1]],
        [-kappa * body.b[0], (kappa - mu * omega * omega) * strip.b[1] - kappa * body.b[1]],
        [-kappa * x for x in body.p], [-kappa * x for x in body.q])
    return Segment(t0, True, omega, theta0, strip, body, force)


def required_contact_force(sc: Scales, omega: float, theta: float, body_x: float) -> float:
    """Force the line must exert to keep the strip on it now: mu x_t'' + kappa (x_t - x_b)."""
    line_x = sc.line_offset + sc.epsilon * math.sin(theta)
    line_a = -sc.epsilon * omega * omega * math.sin(theta)
    return sc.mu * line_a + sc.kappa * (line_x - body_x)


def mechanical_energy(sc: Scales, strip_x: float, strip_v: float, body_x: float,
                      body_v: float) -> float:
    """Kinetic + spring potential energy, nondimensional (unit k_s d_s^2)."""
    rel = strip_x - body_x
    return 0.5 * (sc.mu * strip_v * strip_v + body_v * body_v + sc.kappa * rel * rel
                  + body_x * body_x)

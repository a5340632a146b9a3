"""An independent reference integrator for the tests: scipy's solve_ivp with events.

Written from the paper's equations (Eq. 1-2 nondimensionalised as Eq. 3-5, impact law
Eq. 10) without any panto_ros code: parameters are nondimensionalised here again, free
flight and contact are integrated numerically (DOP853), impacts and separations are
terminal events and the integration restarts after each. It cannot resolve chatter
(Zeno) or grazing, so the scenarios it is used on have neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


@dataclass
class Reference:
    """Impacts (time [s], approach velocity [m/s]) and separation times [s]."""

    impact_t_s: list[float]
    impact_u_mps: list[float]
    separation_t_s: list[float]


def run_reference(*, m_e: float, m_b: float, k_p: float, k_s: float, a: float, lam: float,
                  d_s: float, alpha: float, speed_mps: float, t_end_s: float,
                  rtol: float = 1e-12, atol: float = 1e-14, max_events: int = 100000,
                  stick_below_mps: float = 0.0) -> Reference:
    """Integrate from the static state (zero velocities, corrugation phase 0) to t_end_s.

    ``stick_below_mps`` > 0 adds a crude chatter rule: a rebound slower than that sticks
    (if the line can hold the strip), so that runs with chatter can be timed.
    """
    T = math.sqrt(m_b / k_s)
    mu, kappa, eps = m_e / m_b, k_p / k_s, a / d_s
    omega = 2.0 * math.pi * speed_mps / lam * T
    offset = (1.0 + kappa) / kappa

    def xt(t: float) -> float:
        return offset + eps * math.sin(omega * t)

    def vt(t: float) -> float:
        return eps * omega * math.cos(omega * t)

    def at(t: float) -> float:
        return -eps * omega * omega * math.sin(omega * t)

    def flight(t: float, y: np.ndarray) -> list[float]:
        xe, ve, xb, vb = y
        return [ve, -kappa * (xe - xb) / mu, vb, kappa * xe - (kappa + 1.0) * xb]

    def gap(t: float, y: np.ndarray) -> float:
        return y[0] - xt(t)

    gap.terminal = True      # type: ignore[attr-defined]
    gap.direction = -1.0     # type: ignore[attr-defined]

    def contact(t: float, y: np.ndarray) -> list[float]:
        xb, vb = y
        return [vb, kappa * xt(t) - (kappa + 1.0) * xb]

    def force(t: float, y: np.ndarray) -> float:
        return mu * at(t) + kappa * (xt(t) - y[0])

    force.terminal = True    # type: ignore[attr-defined]
    force.direction = -1.0   # type: ignore[attr-defined]

    t_end = t_end_s / T
    t, xe, ve, xb, vb = 0.0, offset, 0.0, 1.0, 0.0
    ref = Reference([], [], [])
    in_contact = False
    # the initial state touches the line with the line moving into the strip: an impact
    pending_impact, just_hit = True, True
    for _ in range(max_events):
        if pending_impact:
            u = vt(t) - ve
            ref.impact_t_s.append(t * T)
            ref.impact_u_mps.append(u * d_s / T)
            ve = -alpha * ve + (1.0 + alpha) * vt(t)
            pending_impact = False
            sticks = alpha == 0.0 or alpha * u * d_s / T < stick_below_mps
            in_contact = sticks and force(t, np.array([xb, vb])) >= 0.0
            if sticks:
                ve = vt(t)
        if t >= t_end:
            break
        if in_contact:
            sol = solve_ivp(contact, (t, t_end), [xb, vb], method='DOP853', rtol=rtol,
                            atol=atol, events=force)
            if sol.status == 1:
                t = float(sol.t_events[0][0])
                xb, vb = sol.y_events[0][0]
                xe, ve = xt(t), vt(t)
                ref.separation_t_s.append(t * T)
                in_contact = False
                continue
            break
        y0 = [xe, ve, xb, vb]
        if just_hit:
            # leave the contact point before looking for the next impact: solve_ivp would
            # otherwise find the impact it starts from again
            t_leave = min(t + 1e-9, t_end)
            y0 = solve_ivp(flight, (t, t_leave), y0, method='DOP853', rtol=rtol,
                           atol=atol).y[:, -1]
            t = t_leave
        just_hit = False
        sol = solve_ivp(flight, (t, t_end), y0, method='DOP853', rtol=rtol,
                        atol=atol, events=gap)
        if sol.status == 1:
            t = float(sol.t_events[0][0])
            xe, ve, xb, vb = sol.y_events[0][0]
            pending_impact = just_hit = True
            continue
        break
    return ref

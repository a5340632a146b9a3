"""The exact integrator agrees with an independent solve_ivp integration (ivp_reference)."""

from __future__ import annotations

import numpy as np
import pytest

from core.ivp_reference import run_reference
from panto_ros.core.parameters import PantographParameters
from panto_ros.core.run import simulate

TABLE1 = dict(m_e=10.0, m_b=3000.0, k_p=15000.0, k_s=30000.0, a=0.25e-3, lam=0.20, d_s=4e-3)


def _compare(alpha: float, speed_kmh: float, t_end_s: float, t_tol_s: float,
             rtol: float = 1e-12) -> int:
    result = simulate(PantographParameters(restitution=alpha), speed_kmh / 3.6, t_end_s)
    ref = run_reference(**TABLE1, alpha=alpha, speed_mps=speed_kmh / 3.6, t_end_s=t_end_s,
                        rtol=rtol, atol=rtol * 1e-2)
    ours_t = np.array([i.t_s for i in result.impacts])
    ours_u = np.array([i.approach_velocity_mps for i in result.impacts])
    assert not any(i.chatter_end for i in result.impacts), 'scenario must be chatter-free'
    assert len(ours_t) == len(ref.impact_t_s), (len(ours_t), len(ref.impact_t_s))
    np.testing.assert_allclose(ours_t, ref.impact_t_s, rtol=0, atol=t_tol_s)
    np.testing.assert_allclose(ours_u, ref.impact_u_mps, rtol=1e-6, atol=1e-9)
    seps = [a for a, _, contact in result.intervals() if not contact and a > 0.0]
    if alpha == 0.0:
        np.testing.assert_allclose(seps, ref.separation_t_s, rtol=0, atol=t_tol_s)
    return len(ours_t)


def test_regular_plastic_impacts_at_40_kmh_agree_with_solve_ivp() -> None:
    # alpha = 0: impact, stick, separate, once per corrugation period; both event kinds
    n = _compare(alpha=0.0, speed_kmh=40.0, t_end_s=2.0, t_tol_s=1e-9)
    assert n >= 100


def test_default_restitution_at_40_kmh_agrees_with_solve_ivp() -> None:
    # the response is sensitive to round-off (errors grow ~30x per 20 impacts), so the
    # reference needs its tightest tolerance to agree over 80 impacts
    n = _compare(alpha=0.3, speed_kmh=40.0, t_end_s=1.5, t_tol_s=1e-9, rtol=1e-13)
    assert n >= 80


def test_disagreement_is_the_reference_error_and_shrinks_as_it_is_tightened() -> None:
    result = simulate(PantographParameters(restitution=0.3), 40.0 / 3.6, 1.0)
    ours = np.array([i.t_s for i in result.impacts])
    errors = []
    for rtol in (1e-9, 1e-11, 1e-13):
        ref = run_reference(**TABLE1, alpha=0.3, speed_mps=40.0 / 3.6, t_end_s=1.0,
                            rtol=rtol, atol=rtol * 1e-2)
        assert len(ref.impact_t_s) == len(ours)
        errors.append(np.abs(ours - ref.impact_t_s).max())
    assert errors[0] > 10 * errors[1] > 100 * errors[2]


@pytest.mark.parametrize('speed_kmh', [33.0, 57.0])
def test_chaotic_looking_case_agrees_over_a_short_horizon(speed_kmh: float) -> None:
    # several impacts per period with irregular spacing; short horizon (sensitive dynamics)
    n = _compare(alpha=0.5, speed_kmh=speed_kmh, t_end_s=0.2, t_tol_s=1e-9, rtol=1e-13)
    assert n >= 10

"""Certified first-crossing search on sums of sinusoids: no missed roots, no hangs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from panto_ros.core.trig import TrigSum, first_crossing


def brute_first_negative(f: TrigSum, s_to: float, n: int = 400001) -> float | None:
    s = np.linspace(0.0, s_to, n)
    neg = np.flatnonzero(f.values(s) < 0.0)
    return float(s[neg[0]]) if neg.size else None


def test_derivative_matches_finite_differences() -> None:
    f = TrigSum(0.3, (2.0, 7.0), (0.5, -0.2), (0.1, 0.4), (0.05, 0.0), (0.0, -0.02))
    d = f.derivative()
    s = np.linspace(0.1, 3.0, 7)
    h = 1e-6
    np.testing.assert_allclose(d.values(s), (f.values(s + h) - f.values(s - h)) / (2 * h),
                               rtol=1e-7, atol=1e-8)
    v, sl = f.values_and_slopes(s)
    np.testing.assert_allclose(v, [f(x) for x in s], rtol=1e-14)
    np.testing.assert_allclose(sl, [f.value_and_slope(x)[1] for x in s], rtol=1e-13)


def test_a_dip_below_zero_between_grid_points_is_found() -> None:
    # f = c + cos(s) with c = 1 - 1e-9: the minimum -1e-9 at s = pi lies between samples,
    # every grid value is positive, only the certification finds the crossing
    c = 1.0 - 1e-9
    f = TrigSum(c, (1.0,), (1.0,), (0.0,))
    root, _ = first_crossing(f, 0.0, 10.0)
    expected = math.pi - math.acos(-c) + (math.acos(-c) - math.pi) * 0 + 0
    expected = math.acos(-c)                # first s with cos(s) = -c
    assert root is not None
    assert root == pytest.approx(expected, abs=1e-9)
    assert f(root) == pytest.approx(0.0, abs=1e-15)


def test_a_near_miss_is_not_a_crossing() -> None:
    f = TrigSum(1.0 + 1e-9, (1.0,), (1.0,), (0.0,))
    assert first_crossing(f, 0.0, 10.0) == (None, 10.0)


def test_an_exact_tangency_terminates() -> None:
    f = TrigSum(1.0, (3.0,), (1.0,), (0.0,))        # touches zero at s = pi / 3
    root, _ = first_crossing(f, 0.0, 5.0)
    assert root is None or abs(root - math.pi / 3) < 1e-6


def test_leading_taylor_term_decides_at_a_zero_start() -> None:
    # f(0) = 0, f'(0) = 0, f''(0) > 0: positive at once; the next zero is at s = 2 pi
    grows = TrigSum(1.0, (1.0,), (-1.0,), (0.0,))
    root, _ = first_crossing(grows, 0.0, 8.0)
    assert root is None or root == pytest.approx(2 * math.pi, abs=1e-6)
    # f(0) = 0 and f'(0) < 0: negative at once
    falls = TrigSum(0.0, (1.0,), (0.0,), (-1.0,))
    assert first_crossing(falls, 0.0, 1.0)[0] == 0.0
    # cubic start: f = s - sin s ~ s^3/6 > 0 (no constant term needed)
    cubic = TrigSum(0.0, (1.0,), (0.0,), (-1.0,), (0.0,), (0.0,))
    cubic = TrigSum(0.0, (1.0, 1e-3), (0.0, 0.0), (-1.0, 1e3), None, None)
    assert first_crossing(cubic, 0.0, 1.0)[0] is None


def test_secular_terms_are_bounded_and_found() -> None:
    f = TrigSum(1.0, (2.0,), (0.0,), (0.0,), (0.1,), (0.0,))   # 1 + 0.1 s cos 2s
    root, _ = first_crossing(f, 0.0, 40.0)
    expected = brute_first_negative(f, 40.0)
    assert root is not None and expected is not None
    assert root == pytest.approx(expected, abs=1e-3)
    assert f(root) == pytest.approx(0.0, abs=1e-13)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.floats(0.1, 30.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
                min_size=1, max_size=3),
       st.floats(0.05, 2.5))
def test_first_crossing_agrees_with_brute_force(terms: list[tuple[float, float, float]],
                                                 c: float) -> None:
    w, a, b = zip(*terms)
    f = TrigSum(c, w, a, b)
    if f(0.0) <= 1e-9:
        return
    s_to = 3.0
    root, cert = first_crossing(f, 0.0, s_to)
    expected = brute_first_negative(f, s_to)
    if expected is None:
        # brute force may miss a dip narrower than its grid; ours must then be a real root
        assert root is None or f(root + 1e-9) < 1e-9
    else:
        assert root is not None
        assert root <= expected + 1e-5
        assert abs(f(root)) < 1e-12
        probe = np.linspace(0.0, root, 20001)
        assert f.values(probe).min() > -1e-12       # nothing earlier
    if root is None:
        # certified up to s_to, or up to a grid point before a root that lies beyond s_to
        assert cert <= s_to
        assert expected is None or expected > cert

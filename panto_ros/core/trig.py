"""Sums of sinusoids with linearly growing amplitudes, and certified root location on them.

Both modes of the model have closed-form solutions of the form

    f(s) = c + sum_j (a_j + p_j s) cos(w_j s) + (b_j + q_j s) sin(w_j s)

in the local time s of a segment (p, q are non-zero only at the exact body resonance in
contact). The gap in free flight and the contact force in contact are such sums, so event
location reduces to: the first s > 0 at which f becomes negative.

The search never relies on a sign change at sample points alone (that misses grazing):
each interval of the sampling grid is either *certified* free of roots by a bound on the
second derivative (linear interpolation error <= max|f''| h^2 / 8), *certified monotone* by
a bound on the third derivative (then a sign change decides), or bisected. Roots are then
refined with Brent's method to a few ulps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import brentq

#: samples per period of the fastest component in the scan grid
SAMPLES_PER_PERIOD = 16
#: grid points evaluated per vectorised chunk
CHUNK = 64
#: bisection depth after which an interval is treated as a tangency at round-off level
MAX_DEPTH = 48


class TrigSum:
    """``c + sum_j (a_j + p_j s) cos(w_j s) + (b_j + q_j s) sin(w_j s)``, s >= 0."""

    __slots__ = ('c', 'w', 'a', 'b', 'p', 'q', 'secular', '_w_np', '_a_np', '_b_np')

    def __init__(self, c: float, w: Sequence[float], a: Sequence[float], b: Sequence[float],
                 p: Sequence[float] | None = None, q: Sequence[float] | None = None) -> None:
        n = len(w)
        self.c = float(c)
        self.w = tuple(float(x) for x in w)
        self.a = tuple(float(x) for x in a)
        self.b = tuple(float(x) for x in b)
        self.p = tuple(float(x) for x in p) if p is not None else (0.0,) * n
        self.q = tuple(float(x) for x in q) if q is not None else (0.0,) * n
        self.secular = any(self.p) or any(self.q)
        self._w_np = np.array(self.w)
        self._a_np = np.array(self.a)
        self._b_np = np.array(self.b)

    def __call__(self, s: float) -> float:
        """Value at one local time s (pure-Python scalar evaluation)."""
        total = self.c
        cos, sin = math.cos, math.sin
        if self.secular:
            for w, a, b, p, q in zip(self.w, self.a, self.b, self.p, self.q):
                total += (a + p * s) * cos(w * s) + (b + q * s) * sin(w * s)
        else:
            for w, a, b in zip(self.w, self.a, self.b):
                total += a * cos(w * s) + b * sin(w * s)
        return total

    def values(self, s: np.ndarray) -> np.ndarray:
        """Values at an array of local times."""
        phase = np.multiply.outer(s, self._w_np)
        if self.secular:
            amp_a = self._a_np + np.multiply.outer(s, np.array(self.p))
            amp_b = self._b_np + np.multiply.outer(s, np.array(self.q))
            return self.c + (amp_a * np.cos(phase) + amp_b * np.sin(phase)).sum(axis=-1)
        return self.c + np.cos(phase) @ self._a_np + np.sin(phase) @ self._b_np

    def derivative(self) -> TrigSum:
        """d/ds of this sum (again a TrigSum)."""
        w, a, b, p, q = self.w, self.a, self.b, self.p, self.q
        return TrigSum(
            0.0, w,
            [pj + wj * bj for wj, bj, pj in zip(w, b, p)],
            [qj - wj * aj for wj, aj, qj in zip(w, a, q)],
            [wj * qj for wj, qj in zip(w, q)],
            [-wj * pj for wj, pj in zip(w, p)],
        )

    def bound(self, s_max: float) -> float:
        """Upper bound of |f(s) - c| on 0 <= s <= s_max."""
        if not self.secular:
            return sum(math.hypot(a, b) for a, b in zip(self.a, self.b))
        return sum(math.hypot(abs(a) + abs(p) * s_max, abs(b) + abs(q) * s_max)
                   for a, b, p, q in zip(self.a, self.b, self.p, self.q))

    @property
    def max_frequency(self) -> float:
        """Largest angular frequency present (0 for a constant)."""
        return max((abs(w) for w, a, b, p, q in zip(self.w, self.a, self.b, self.p, self.q)
                    if a or b or p or q), default=0.0)


class _Search:
    """State of one first-crossing search: f and its derivatives with their bounds."""

    __slots__ = ('f', 'd1', 'd2', 'd3', 'l2', 'l3', 'scale')

    def __init__(self, f: TrigSum, s_max: float) -> None:
        self.f = f
        self.d1 = f.derivative()
        self.d2 = self.d1.derivative()
        self.d3 = self.d2.derivative()
        self.l2 = self.d2.bound(s_max)
        self.l3 = self.d3.bound(s_max)
        self.scale = abs(f.c) + f.bound(s_max)

    def interval(self, a: float, b: float, fa: float, fb: float, da: float, db: float,
                 depth: int) -> float | None:
        """First s in (a, b] with f(s) < 0, given f(a) >= 0; None if there is none."""
        width = b - a
        if min(fa, fb) - self.l2 * width * width / 8.0 > 0.0:
            return None                                     # certified positive
        if da * db > 0.0 and min(abs(da), abs(db)) > self.l3 * width * width / 8.0:
            if fb >= 0.0:                                   # monotone, both ends >= 0
                return None
            return self._refine(a, b, fa)                   # monotone, one sign change
        if depth >= MAX_DEPTH or width <= 4e-16 * max(1.0, abs(b)):
            return self._refine(a, b, fa) if fb < 0.0 else None
        mid = 0.5 * (a + b)
        fm, dm = self.f(mid), self.d1(mid)
        if fm < 0.0:
            left = self.interval(a, mid, fa, fm, da, dm, depth + 1)
            return left if left is not None else self._refine(a, mid, fa)
        left = self.interval(a, mid, fa, fm, da, dm, depth + 1)
        if left is not None:
            return left
        return self.interval(mid, b, fm, fb, dm, db, depth + 1)

    def _refine(self, a: float, b: float, fa: float) -> float:
        """Root of f in [a, b] where f(a) >= 0 > f(b), to a few ulps."""
        if fa <= 0.0:
            return a
        return brentq(self.f, a, b, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=200)


def first_crossing(f: TrigSum, s_from: float, s_to: float, step: float | None = None,
                   ) -> tuple[float | None, float]:
    """First local time in (s_from, s_to] at which ``f`` becomes negative.

    ``f(s_from) >= 0`` is the caller's promise (at s_from = 0 it may be zero to round-off,
    then the leading Taylor term decides). Returns ``(root, certified_until)``: the root, or
    None and the time up to which f is certified non-negative (``s_to``).
    """
    if s_to <= s_from:
        return None, s_from
    bound = f.bound(s_to)
    if f.c - bound > 0.0:
        return None, s_to                                   # never reaches zero
    w_max = f.max_frequency
    h = step if step is not None else (
        2.0 * math.pi / (SAMPLES_PER_PERIOD * w_max) if w_max > 0.0 else s_to - s_from)
    search = _Search(f, s_to)
    start = s_from
    if s_from == 0.0:
        lead = _leading_term(search)
        if lead is None:
            return 0.0, 0.0                                 # f goes negative at once
        start = min(lead, s_to)
    s0 = start
    while s0 < s_to:
        n = min(CHUNK, max(1, math.ceil((s_to - s0) / h)))
        grid = s0 + h * np.arange(n + 1)
        grid[-1] = min(grid[-1], s_to)
        fv = f.values(grid)
        cert = np.minimum(fv[:-1], fv[1:]) - search.l2 * np.diff(grid) ** 2 / 8.0 > 0.0
        if not cert.all():
            dv = search.d1.values(grid)
            if fv[0] < 0.0:
                fv[0] = 0.0                                 # round-off at the start
            for i in np.flatnonzero(~cert):
                root = search.interval(grid[i], grid[i + 1], fv[i], fv[i + 1], dv[i],
                                       dv[i + 1], 0)
                if root is not None:
                    return root, root
        s0 = float(grid[-1])
    return None, s_to


def _leading_term(search: _Search) -> float | None:
    """End of the initial interval in which f >= 0 is certified from its Taylor series at 0.

    f(0) is zero to round-off; the first derivative that is clearly non-zero decides: if
    negative, f goes negative at once (None); if positive, its Taylor term dominates the
    remainder bound up to the returned local time.
    """
    f = search.f
    tol = 64.0 * np.finfo(float).eps * max(search.scale, 1.0)
    f0 = f(0.0)
    if f0 > tol:
        return 0.0
    derivs = (search.d1(0.0), search.d2(0.0), search.d3(0.0))
    bounds = (search.l2, search.l3, search.d3.derivative().bound(0.0))
    w = max(f.max_frequency, 1.0)
    for k, (dk, lk) in enumerate(zip(derivs, bounds), start=1):
        if abs(dk) <= tol * w ** k:
            continue
        if dk < 0.0:
            return None
        # f(s) >= dk s^k / k! - lk s^(k+1) / (k+1)!  > 0  for s < (k+1) dk / lk
        return 0.5 * (k + 1) * dk / lk if lk > 0.0 else math.inf
    return 0.0

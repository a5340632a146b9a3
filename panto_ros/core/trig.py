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
refined by bracketed Newton steps to round-off.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import brentq

#: samples per period of the fastest component in the scan grid
SAMPLES_PER_PERIOD = 8
#: grid points evaluated per vectorised chunk
CHUNK = 256
#: bisection depth after which an interval is treated as a tangency at round-off level
MAX_DEPTH = 48
EPS = float(np.finfo(float).eps)


class TrigSum:
    """``c + sum_j (a_j + p_j s) cos(w_j s) + (b_j + q_j s) sin(w_j s)``, s >= 0."""

    __slots__ = ('c', 'w', 'a', 'b', 'p', 'q', 'secular', '_np', '_derivative')

    def __init__(self, c: float, w: Sequence[float], a: Sequence[float], b: Sequence[float],
                 p: Sequence[float] | None = None, q: Sequence[float] | None = None) -> None:
        n = len(w)
        self.c = float(c)
        self.w = tuple(w)
        self.a = tuple(a)
        self.b = tuple(b)
        self.p = tuple(p) if p is not None else (0.0,) * n
        self.q = tuple(q) if q is not None else (0.0,) * n
        self.secular = any(self.p) or any(self.q)
        self._np: tuple[np.ndarray, ...] | None = None
        self._derivative: TrigSum | None = None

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

    def value_and_slope(self, s: float) -> tuple[float, float]:
        """f(s) and f'(s) at one local time, sharing the trigonometric evaluations."""
        value, slope = self.c, 0.0
        cos, sin = math.cos, math.sin
        if not self.secular:
            for w, a, b in zip(self.w, self.a, self.b):
                cw, sw = cos(w * s), sin(w * s)
                value += a * cw + b * sw
                slope += w * (b * cw - a * sw)
            return value, slope
        for w, a, b, p, q in zip(self.w, self.a, self.b, self.p, self.q):
            cw, sw = cos(w * s), sin(w * s)
            amp_a, amp_b = a + p * s, b + q * s
            value += amp_a * cw + amp_b * sw
            slope += (p + w * amp_b) * cw + (q - w * amp_a) * sw
        return value, slope

    def _arrays(self) -> tuple[np.ndarray, ...]:
        if self._np is None:
            self._np = tuple(np.array(x, dtype=float)
                             for x in (self.w, self.a, self.b, self.p, self.q))
        return self._np

    def curvature(self, s: float) -> float:
        """f''(s) at one local time (for sums without secular terms)."""
        cos, sin = math.cos, math.sin
        return -sum(w * w * (a * cos(w * s) + b * sin(w * s))
                    for w, a, b in zip(self.w, self.a, self.b))

    def values_and_slopes(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f and f' at an array of local times, sharing the trigonometric evaluations."""
        w, a, b, p, q = self._arrays()
        phase = np.multiply.outer(s, w)
        cos, sin = np.cos(phase), np.sin(phase)
        if self.secular:
            amp_a = a + np.multiply.outer(s, p)
            amp_b = b + np.multiply.outer(s, q)
            return (self.c + (amp_a * cos + amp_b * sin).sum(axis=-1),
                    ((p + w * amp_b) * cos + (q - w * amp_a) * sin).sum(axis=-1))
        return self.c + cos @ a + sin @ b, cos @ (w * b) - sin @ (w * a)

    def values(self, s: np.ndarray) -> np.ndarray:
        """Values at an array of local times."""
        w, a, b, p, q = self._arrays()
        phase = np.multiply.outer(s, w)
        if self.secular:
            amp_a = a + np.multiply.outer(s, p)
            amp_b = b + np.multiply.outer(s, q)
            return self.c + (amp_a * np.cos(phase) + amp_b * np.sin(phase)).sum(axis=-1)
        return self.c + np.cos(phase) @ a + np.sin(phase) @ b

    def derivative(self) -> TrigSum:
        """d/ds of this sum (again a TrigSum; computed once and cached)."""
        if self._derivative is not None:
            return self._derivative
        w, a, b, p, q = self.w, self.a, self.b, self.p, self.q
        if not self.secular:
            self._derivative = TrigSum(0.0, w, [wj * bj for wj, bj in zip(w, b)],
                                       [-wj * aj for wj, aj in zip(w, a)])
            return self._derivative
        self._derivative = TrigSum(
            0.0, w,
            [pj + wj * bj for wj, bj, pj in zip(w, b, p)],
            [qj - wj * aj for wj, aj, qj in zip(w, a, q)],
            [wj * qj for wj, qj in zip(w, q)],
            [-wj * pj for wj, pj in zip(w, p)],
        )
        return self._derivative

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
    """State of one first-crossing search: f, f' and bounds of f', f'', f''', f''''.

    For a sum without secular terms the bound of the k-th derivative is
    sum_j |(a_j, b_j)| w_j^k; with secular terms the derivative sums are formed explicitly.
    """

    __slots__ = ('f', 'bounds', 'scale')

    def __init__(self, f: TrigSum, s_max: float) -> None:
        self.f = f
        if f.secular:
            d1 = f.derivative()
            d2 = d1.derivative()
            d3 = d2.derivative()
            self.bounds = (d1.bound(s_max), d2.bound(s_max), d3.bound(s_max),
                           d3.derivative().bound(s_max))
            self.scale = abs(f.c) + f.bound(s_max)
        else:
            b0 = b1 = b2 = b3 = b4 = 0.0
            for w, a, b in zip(f.w, f.a, f.b):
                w = abs(w)
                m = math.hypot(a, b)
                b0 += m
                m *= w
                b1 += m
                m *= w
                b2 += m
                m *= w
                b3 += m
                b4 += m * w
            self.bounds = (b1, b2, b3, b4)
            self.scale = abs(f.c) + b0

    def taylor_at_zero(self) -> tuple[float, float, float, float]:
        """f(0), f'(0), f''(0), f'''(0)."""
        f = self.f
        if f.secular:
            d1 = f.derivative()
            d2 = d1.derivative()
            return f(0.0), d1(0.0), d2(0.0), d2.derivative()(0.0)
        return (f.c + sum(f.a),
                sum(w * b for w, b in zip(f.w, f.b)),
                -sum(w * w * a for w, a in zip(f.w, f.a)),
                -sum(w * w * w * b for w, b in zip(f.w, f.b)))

    def interval(self, a: float, b: float, fa: float, fb: float, da: float, db: float,
                 depth: int) -> float | None:
        """First s in (a, b] with f(s) < 0, given f(a) >= 0; None if there is none."""
        width2 = (b - a) * (b - a) / 8.0
        if min(fa, fb) - self.bounds[1] * width2 > 0.0:
            return None                                     # certified positive
        if da * db > 0.0 and min(abs(da), abs(db)) > self.bounds[2] * width2:
            if fb >= 0.0:                                   # monotone, both ends >= 0
                return None
            return self._refine(a, b, fa, fb)               # monotone, one sign change
        if depth >= MAX_DEPTH or b - a <= 4e-16 * max(1.0, abs(b)):
            return self._refine(a, b, fa, fb) if fb < 0.0 else None
        if not self.f.secular:
            # the sign of f'' on [a, b], from f'' at both ends and the bound of f'''
            ca, cb = self.f.curvature(a), self.f.curvature(b)
            slack = 0.5 * self.bounds[2] * (b - a)
            if 0.5 * (ca + cb) + slack < 0.0:
                # concave: f >= min(fa, fb) on [a, b], and at most one crossing from fa >= 0
                return None if fb >= 0.0 else self._refine(a, b, fa, fb)
            if da < 0.0 < db and fb >= 0.0 and 0.5 * (ca + cb) - slack > 0.0:
                x_min, f_min = self._convex_valley(a, b, da, db)
                if f_min >= 0.0:
                    return None                             # the one minimum is >= 0
                return self._refine(a, x_min, fa, f_min)
        mid = 0.5 * (a + b)
        fm, dm = self.f.value_and_slope(mid)
        left = self.interval(a, mid, fa, fm, da, dm, depth + 1)
        if left is not None:
            return left
        if fm < 0.0:
            return self._refine(a, mid, fa, fm)
        return self.interval(mid, b, fm, fb, dm, db, depth + 1)

    def _convex_valley(self, a: float, b: float, da: float, db: float) -> tuple[float, float]:
        """(x, f(x)) at the one minimum of f on [a, b], where f is certified convex.

        With f'(a) < 0 < f'(b) and f'' > 0 on [a, b], f' is increasing: its one root is
        found by bracketed Newton steps on f'. This settles a near-tangency in a few
        evaluations instead of a deep bisection.
        """
        f = self.f
        lo, hi = a, b
        x = a - da * (b - a) / (db - da)
        for _ in range(60):
            if not lo < x < hi:
                x = 0.5 * (lo + hi)
            dx = f.value_and_slope(x)[1]
            if dx < 0.0:
                lo = x
            else:
                hi = x
            if hi - lo <= 4.0 * EPS * max(abs(hi), 1e-300):
                break
            x = x - dx / f.curvature(x)
        x = 0.5 * (lo + hi)
        return x, f(x)

    def _refine(self, a: float, b: float, fa: float, fb: float) -> float:
        """Root of f in [a, b] where f(a) >= 0 > f(b), to round-off.

        Newton steps on the closed form, safeguarded by the bracket (bisection whenever a
        step leaves it); Brent's method as a fallback if that has not converged.
        """
        if fa <= 0.0:
            return a
        f = self.f
        lo, hi = a, b
        x = a + (b - a) * fa / (fa - fb)
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        noise = 8.0 * EPS * self.scale
        for _ in range(60):
            fx, dx = f.value_and_slope(x)
            if abs(fx) <= noise:
                return x                                    # zero to round-off here
            if fx > 0.0:
                lo = x
            else:
                hi = x
            if hi - lo <= 2.0 * EPS * max(abs(hi), 1e-300):
                return hi
            x_new = x - fx / dx if dx != 0.0 else math.inf
            if not lo < x_new < hi:
                x_new = 0.5 * (lo + hi)
            x = x_new
        return float(brentq(f, lo, hi, xtol=1e-300, rtol=4.0 * EPS, maxiter=200))


def first_crossing(f: TrigSum, s_from: float, s_to: float, step: float | None = None,
                   ) -> tuple[float | None, float]:
    """First local time in (s_from, s_to] at which ``f`` becomes negative.

    ``f >= 0`` on [0, s_from] is the caller's promise (f(0) may be zero to round-off; then
    the leading Taylor term decides). Returns ``(root, certified_until)``: the root, or None
    and a time up to which f is certified non-negative (s_to, or the last grid point before
    it). The scan grid and its blocks are anchored to the segment, not to s_from or s_to,
    so a root comes out bit-identical however the search is split into calls.
    """
    if s_to <= s_from:
        return None, s_from
    if not f.secular and f.c - f.bound(0.0) > 0.0:
        return None, s_to                                   # never reaches zero
    w_max = f.max_frequency
    h = step if step is not None else (
        2.0 * math.pi / (SAMPLES_PER_PERIOD * w_max) if w_max > 0.0 else max(s_to, 1.0))
    search = _Search(f, h)                                  # bounds valid on [0, h]
    lead = _leading_term(search)
    if lead is None:
        return 0.0, 0.0                                     # f goes negative at once
    lead = min(lead, h)
    if s_to <= lead:
        return None, s_to
    if not f.secular:
        return _step_search(search, max(s_from, lead), s_to, h)
    i = max(0, math.floor((s_from - lead) / h))
    i_end = math.ceil((s_to - lead) / h)                    # interval containing s_to
    while i < i_end:
        block_end = _block_end(i)
        j = min(block_end, i_end)
        if f.secular:
            search = _Search(f, lead + h * block_end)       # bounds over a fixed block
        grid = lead + h * np.arange(i, j + 1, dtype=float)
        fv = f.values(grid)
        margin = search.bounds[1] * h * h / 8.0             # |f''| h^2 / 8
        cert = np.minimum(fv[:-1], fv[1:]) > margin
        if not cert.all():
            if i == 0:
                fv[0] = max(fv[0], 0.0)                     # round-off at the start
            g, fl = grid.tolist(), fv.tolist()
            slope = f.derivative()
            for k in np.flatnonzero(~cert).tolist():
                root = search.interval(g[k], g[k + 1], fl[k], fl[k + 1], slope(g[k]),
                                       slope(g[k + 1]), 0)
                if root is not None:
                    if root <= s_to:
                        return root, root
                    return None, max(s_from, g[k])
        i = j
    return None, s_to


def _step_search(search: _Search, s: float, s_to: float, h: float,
                 ) -> tuple[float | None, float]:
    """Certified safe stepping: from s, step to where the lower bound may first reach zero.

    With |f''| <= L2, f(s + d) >= f(s) + f'(s) d - L2 d^2 / 2 > 0 up to the positive root
    d of that quadratic, so no root is skipped; near a transversal root the steps converge
    quadratically from the left (each is a conservative Newton step). When the steps become
    tiny without f reaching round-off (a near-tangency), one grid interval of length h is
    settled by the bisecting interval search instead. Every resume point is an iterate of
    this deterministic sequence, so splitting the search into calls changes nothing.
    """
    f = search.f
    l2 = search.bounds[1]
    noise = 8.0 * EPS * search.scale
    tiny = 1e-3 * h
    while True:
        g, d = f.value_and_slope(s)
        if g <= noise and d < 0.0:
            return s + max(g, 0.0) / -d, s                  # at the root to round-off
        g = max(g, 0.0)
        if d < 0.0:
            newton = s + g / -d
            if l2 * (newton - s) < -d:
                # f' < 0 on [s, newton]: at most one root there, decided by f(newton)
                # (evaluated even beyond s_to, so the bracket never depends on s_to)
                f_newton = f(newton)
                if f_newton < 0.0:
                    root = search._refine(s, newton, g, f_newton)
                    return (root, root) if root <= s_to else (None, s)
                if newton > s_to:
                    return None, s
                s = newton
                continue
        step = (d + math.sqrt(d * d + 2.0 * l2 * g)) / l2 if l2 > 0.0 else math.inf
        if step < tiny:
            b = s + h
            fb, db = f.value_and_slope(b)
            root = search.interval(s, b, g, fb, d, db, 0)
            if root is not None:
                return (root, root) if root <= s_to else (None, s)
            if b >= s_to:
                return None, s
            s = b
            continue
        if s + step > s_to:
            return None, s
        s += step


def _block_end(i: int) -> int:
    """End index of the scan block holding grid interval i: 8, 16, 32, ... then every CHUNK.

    Small first blocks keep short flights cheap; the boundaries depend on i alone.
    """
    if i >= CHUNK:
        return (i // CHUNK + 1) * CHUNK
    end = 8
    while end <= i:
        end *= 2
    return end


def _leading_term(search: _Search) -> float | None:
    """End of the initial interval in which f >= 0 is certified from its Taylor series at 0.

    f(0) is zero to round-off; the first derivative that is clearly non-zero decides: if
    negative, f goes negative at once (None); if positive, its Taylor term dominates the
    remainder bound up to the returned local time.
    """
    f = search.f
    tol = 64.0 * EPS * max(search.scale, 1.0)
    if f(0.0) > tol:
        return 0.0
    _, *derivs = search.taylor_at_zero()
    w = max(f.max_frequency, 1.0)
    for k, (dk, lk) in enumerate(zip(derivs, search.bounds[1:]), start=1):
        if abs(dk) <= tol * w ** k:
            continue
        if dk < 0.0:
            return None
        # f(s) >= dk s^k / k! - lk s^(k+1) / (k+1)!  > 0  for s < (k+1) dk / lk
        return 0.5 * (k + 1) * dk / lk if lk > 0.0 else math.inf
    return 0.0

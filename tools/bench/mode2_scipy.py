#!/usr/bin/env python3
"""A straightforward scipy implementation of mode 2 (P2 from a_eq), the
baseline of BENCHMARKS.md: brentq over ellipk/ellipkinc (scipy takes the
PARAMETER m = k^2), section 7.1 steps i-iii, on the same 16 cases as
core/benches/model.rs. Prints microseconds per call.

    pip install scipy
    python3 tools/bench/mode2_scipy.py
"""
import math
import time

from scipy.optimize import brentq
from scipy.special import ellipk, ellipkinc

P1, B, LBAR = 5.0, 0.1, 0.5


def arm(t, s):
    k = math.cos(t / 2)
    m = math.asin(min(1.0, math.cos(s / 2) / k))
    return ellipk(k * k) - ellipkinc(m, k * k)


def mode2(alpha, a):
    target = a * math.sqrt(P1 / B)
    psi0 = brentq(lambda p: arm(p, alpha) - target, 1e-12, alpha, xtol=1e-15, rtol=1e-12)
    t1 = P1 * math.cos(psi0)

    def g(p2):
        psie = math.acos(-t1 / p2)
        return (LBAR - a) * math.sqrt(p2 / B) - arm(math.pi - psie, math.pi - alpha)

    return brentq(g, t1 * (1 + 1e-12), 1e4 * P1, xtol=1e-15, rtol=1e-12)


def forward_a(alpha, p2):
    """a_eq for a weight, by brentq on psi0 (to build the inputs)."""
    def g(p):
        psie = math.acos(max(-1.0, -P1 * math.cos(p) / p2))
        return math.sqrt(B / P1) * arm(p, alpha) + math.sqrt(B / p2) * arm(math.pi - psie, math.pi - alpha) - LBAR
    lo = 1e-12 if p2 >= P1 else math.acos(p2 / P1) + 1e-12
    psi0 = brentq(g, lo, alpha * (1 - 1e-12), xtol=1e-15)
    return math.sqrt(B / P1) * arm(psi0, alpha)


def pmin(alpha):
    t1 = P1 * math.cos(alpha)
    g = lambda p2: math.sqrt(B / p2) * arm(math.pi - math.acos(-t1 / p2), math.pi - alpha) - LBAR
    return brentq(g, t1 * (1 + 1e-12), 1e4 * P1)


def main():
    cases = []
    for deg in (10.0, 30.0, 60.0, 89.0):
        alpha = math.radians(deg)
        pm = pmin(alpha)
        for f in (1.05, 1.3, 2.0, 4.0):
            cases.append((alpha, forward_a(alpha, pm * f), pm * f))
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        for alpha, a, _ in cases:
            mode2(alpha, a)
    dt = (time.perf_counter() - t0) / (reps * len(cases))
    worst = max(abs(mode2(al, a) / p - 1) for al, a, p in cases)
    print("scipy mode 2: %.1f us per call over %d cases (worst rel. error vs its own forward %.1e)" % (dt * 1e6, len(cases), worst))


if __name__ == "__main__":
    main()

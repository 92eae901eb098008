#!/usr/bin/env python3
"""Independent reference for the sliding stiffness dF/da at the balance near
and at the horizontal, with mpmath at 60 digits.

It shares no code with core: each arm's length is the Legendre form of
eq. (215), K(k) - F(m, k), solved for its tip angle by bisection; the
balance a_eq is the root of F(a) = P1 cos psi0(a) + P2 cos psie(a) by
bisection, and dF/da is mpmath's numerical derivative of F there. The
inputs are the doubles the command line forms (90 - 89.999999 in degrees
is the double Python computes too).

    pip install mpmath
    python3 tools/reference/stiffness_edges.py

Printed (and kept in core/tests/edges.rs):
  alpha 89.999999 deg, P1 1000, B 1000, lbar 100, P2 0.0018683758134016022:
      a_eq 8.3204067480190043226e-8 m, dF/da 8.355310156088262063e-5 N/m
  alpha 90 deg, P1 1000, B 1000, lbar 100, P2 1e9:
      a_eq 99.999998585786437627 m, dF/da 1414213562.3712094307 N/m
"""
from mpmath import mp, mpf, cos, sqrt, asin, pi

mp.dps = 60


def arm(t, s):
    """int_t^s dpsi / sqrt(2 (cos t - cos psi)) = K(k) - F(m, k), k = cos(t/2)."""
    if t >= s:
        return mpf(0)
    k = cos(t / 2)
    m = asin(cos(s / 2) / k)
    return mp.ellipk(k * k) - mp.ellipf(m, k * k)


def bisect(g, lo, hi):
    glo = g(lo)
    for _ in range(400):
        mid = (lo + hi) / 2
        gm = g(mid)
        if (gm > 0) == (glo > 0):
            lo, glo = mid, gm
        else:
            hi = mid
    return (lo + hi) / 2


def case(comp_deg, p1, b, lbar, p2, a_lo, a_hi):
    comp = mpf(comp_deg) * pi / 180
    alpha = pi / 2 - comp
    p1, b, lbar, p2 = mpf(p1), mpf(b), mpf(lbar), mpf(p2)

    def force(a):
        d = bisect(lambda x: sqrt(b / p1) * arm(alpha - x, alpha) - a, mpf(0), alpha)
        e = bisect(lambda q: sqrt(b / p2) * arm(pi - (alpha + q), pi - alpha) - (lbar - a), mpf(0), pi - alpha)
        return p1 * cos(alpha - d) + p2 * cos(alpha + e)

    a0 = bisect(force, mpf(a_lo), mpf(a_hi))
    return a0, mp.diff(force, a0)


for name, args in [
    ("89.999999 deg", (90 - 89.999999, 1000, 1000, 100, 0.0018683758134016022, "1e-9", "1e-6")),
    ("90 deg, P2 1e9", (0.0, 1000, 1000, 100, 1e9, "0.1", "99.9999999999")),
]:
    a0, k = case(*args)
    print(f"{name}: a_eq {mp.nstr(a0, 20)} m, dF/da {mp.nstr(k, 20)} N/m")

#!/usr/bin/env python3
"""Independent reference table for the scale model (forward, range, S).

Generates core/tests/data/scale_reference.csv with mpmath at 40 digits. It
shares no code with core: arm lengths are the Legendre forms of eq. (215),
K(k) - F(m, k) with the library's ellipk/ellipf (PARAMETER m = k^2, converted
here), evaluated at high precision so that the cancellation core avoids
by construction is harmless; the equilibrium is found with mpmath's
bracketing root finder on psi0; S = d a_eq / d P2 by mpmath's numerical
differentiation of the whole solve.

Run from the repository root:

    pip install mpmath
    python3 tools/reference/scale_table.py

Every input is an exact binary64 value (alpha_rad is written with repr
and the solve uses that very number), so the Rust test poses the same
problem to the last bit; near the range limits the outputs are sensitive
enough to the inputs' rounding that this matters.

Rows: kind, alpha_deg, alpha_rad, p1_n, b_nm2, lbar_m, p2_n, psi0_deg, psie_deg, a_eq_m,
m1_nm, m2_nm, s_m_per_n. kind = eq (an equilibrium) or min (p2_n is the
minimum measurable weight; the other outputs are those of a_eq = 0).
"""
import math
import os

import mpmath
from mpmath import mp, mpf, cos, sin, sqrt, asin, acos, pi

mp.dps = 40

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "core", "tests", "data", "scale_reference.csv")


def arm(t, s):
    """int_t^s dpsi / sqrt(2 (cos t - cos psi)) = K(k) - F(m, k), k = cos(t/2)."""
    if t >= s:
        return mpf(0)
    k = cos(t / 2)
    m = asin(cos(s / 2) / k)
    return mp.ellipk(k * k) - mp.ellipf(m, k * k)


def bisect(g, lo, hi):
    """Root of an increasing-or-decreasing g on [lo, hi] by plain bisection
    (slow, but it never leaves the bracket)."""
    glo = g(lo)
    for _ in range(200):
        mid = (lo + hi) / 2
        gm = g(mid)
        if (gm > 0) == (glo > 0):
            lo, glo = mid, gm
        else:
            hi = mid
        if hi - lo <= abs(mid) * mpf(10) ** -(mp.dps - 2):
            break
    return (lo + hi) / 2


def psie_of(p1, p2, psi0):
    return acos(-p1 * cos(psi0) / p2)


def solve(alpha, p1, b, lbar, p2):
    """Returns psi0, psie, a_eq or None below the range."""
    if alpha == 0:
        if p2 <= p1:
            return None
        psie = acos(-p1 / p2)
        a = lbar - sqrt(b / p2) * arm(pi - psie, pi)
        return (mpf(0), psie, a) if a >= 0 else None

    def g(psi0):
        psie = psie_of(p1, p2, psi0)
        return sqrt(b / p1) * arm(psi0, alpha) + sqrt(b / p2) * arm(pi - psie, pi - alpha) - lbar

    lo = mpf(0) if p2 >= p1 else acos(p2 / p1)
    if p2 <= p1 * cos(alpha):
        return None
    if g(alpha - mpf(10) ** -35) > 0:
        return None
    # Bracket: g(hi) < 0 near psi0 = alpha, g(lo) > 0 (infinite at lo).
    hi = alpha - mpf(10) ** -35
    lo_b = lo + (alpha - lo) * mpf(10) ** -30
    while g(lo_b) < 0:
        lo_b = lo + (lo_b - lo) / 1000
    psi0 = bisect(g, lo_b, hi)
    psie = psie_of(p1, p2, psi0)
    return psi0, psie, sqrt(b / p1) * arm(psi0, alpha)


def p2_min(alpha, p1, b, lbar):
    if alpha == pi / 2:
        return None
    t1 = p1 * cos(alpha)

    def g(p2):
        psie = acos(-t1 / p2)
        return sqrt(b / p2) * arm(pi - psie, pi - alpha) - lbar

    lo = t1 * (1 + mpf(10) ** -30)
    hi = t1 * 2
    while g(hi) > 0:
        hi *= 2
    return bisect(g, lo, hi)


def moments(alpha, p1, b, p2, psi0, psie):
    m1 = sqrt(2 * b * p1 * (cos(psi0) - cos(alpha)))
    m2 = sqrt(2 * b * p2 * (cos(alpha) - cos(psie)))
    return m1, m2


def exact_alpha(alpha_deg):
    """The binary64 alpha that the Rust side uses; at 90 deg core takes the
    f64 nearest pi/2 as exactly horizontal, so the reference uses pi/2."""
    return pi / 2 if alpha_deg == 90 else mpf(math.radians(alpha_deg))


def row(kind, alpha_deg, p1, b, lbar, p2, sol, s):
    psi0, psie, a = sol
    alpha = exact_alpha(alpha_deg)
    m1, m2 = moments(alpha, p1, b, p2, psi0, psie)
    vals = [alpha_deg, p1, b, lbar, p2, mp.degrees(psi0), mp.degrees(psie), a, m1, m2, s]
    out = [mpmath.nstr(mpf(v), 20, min_fixed=-30, max_fixed=30) for v in vals]
    out.insert(1, repr(math.pi / 2 if alpha_deg == 90 else float(alpha)))
    return kind + "," + ",".join(out)


def main():
    rows = []
    alphas = [0, 5, 15, 30, 45, 60, 75, 89, 90]
    configs = [
        (5, "0.1", "0.5"),
        (2, "0.1", "0.5"),
        (1, "0.02", "0.4"),
        (5, "1.0", "0.5"),
        (10, "0.05", "0.6"),
    ]
    for alpha_deg in alphas:
        alpha = exact_alpha(alpha_deg)
        for p1, b, lbar in configs:
            p1, b, lbar = mpf(p1), mpf(float(b)), mpf(float(lbar))
            pmin = p2_min(alpha, p1, b, lbar)
            base = pmin if pmin is not None else p1 * mpf("0.05")
            if pmin is not None:
                rows.append(row("min", alpha_deg, p1, b, lbar, pmin, (alpha, pi - acos(p1 * cos(alpha) / pmin), mpf(0)), mpf(0)))
            for factor in ("1.02", "1.3", "2", "4", "15"):
                p2 = base * mpf(factor) if pmin is not None else base * mpf(factor) * 20
                p2 = mpf(float(mpmath.nstr(p2, 12)))  # a round weight, as binary64
                sol = solve(alpha, p1, b, lbar, p2)
                if sol is None:
                    continue

                def a_of(p):
                    return solve(alpha, p1, b, lbar, p)[2]

                s = mp.diff(a_of, p2)
                rows.append(row("eq", alpha_deg, p1, b, lbar, p2, sol, s))
                print(len(rows), alpha_deg, float(p2))
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as f:
        f.write("# scale reference, mpmath %s at %d digits; see tools/reference/scale_table.py\n" % (mpmath.__version__, mp.dps))
        f.write("kind,alpha_deg,alpha_rad,p1_n,b_nm2,lbar_m,p2_n,psi0_deg,psie_deg,a_eq_m,m1_nm,m2_nm,s_m_per_n\n")
        for r in rows:
            f.write(r + "\n")
    print("wrote %d rows to %s" % (len(rows), OUT))


if __name__ == "__main__":
    main()

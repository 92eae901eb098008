#!/usr/bin/env python3
"""Reference table for core's elliptic integrals and Jacobi functions.

Generates core/tests/data/elliptic_reference.csv with mpmath at 60 digits.
Run from the repository root:

    pip install mpmath
    python3 tools/reference/elliptic_table.py

Every argument is an exact binary64 value (written with repr, which round
trips); every reference value is written as a double-double (hi, lo) so the
test can measure errors below one ulp. mpmath takes the PARAMETER m = k^2;
the table uses the MODULUS k, as core does, and converts here explicitly.

Columns: func, x, k, hi, lo
  func = K     x unused (0)       K(k)
         E     x unused (0)       E(k)
         F     x = phi            F(phi, k)
         Einc  x = phi            E(phi, k)
         KmF   x = m (amplitude)  K(k) - F(m, k)
         sn, cn, dn, am   x = u   Jacobi functions of u
"""
import math
import os
import random

import mpmath
from mpmath import mp, mpf

mp.dps = 60
random.seed(20261214)

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "core", "tests", "data", "elliptic_reference.csv")


def dd(v):
    """Split an mpf into a double-double (hi, lo)."""
    hi = float(v)
    lo = float(v - mpf(hi))
    return hi, lo


def near_one(n):
    """Moduli within 1e-12 of 1 and a sweep of 1 - 10^-j."""
    ks = [1.0 - 2.0 ** -53 * i for i in (1, 2, 3, 7, 100, 1000)]
    ks += [1.0 - 10.0 ** -j for j in range(1, 16)]
    ks += [1.0 - random.uniform(0, 1e-12) for _ in range(n)]
    return ks


def moduli(n_uniform):
    ks = [0.0, 0.5, 1e-300, 1e-100, 1e-20, 1e-10, 1e-8, 1e-5, 1e-3]
    ks += [random.random() for _ in range(n_uniform)]
    ks += near_one(6)
    ks += [-0.3, -0.999]
    return ks


def K(k):
    return mp.ellipk(mpf(k) ** 2)


def amplitudes(n_random):
    h = math.pi / 2
    phis = [0.0, 1e-300, 1e-20, 1e-8, 0.5, 1.0, -1.0]
    for j in range(1, 9):
        base = j * h
        for d in (0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3):
            phis.append(base + d)
            phis.append(-(base + d))
    phis += [random.uniform(-10, 10) for _ in range(n_random)]
    return phis


def main():
    rows = []

    for k in moduli(120):
        rows.append(("K", 0.0, k, K(k) if abs(k) < 1 else None))
        rows.append(("E", 0.0, k, mp.ellipe(mpf(k) ** 2)))

    # Incomplete integrals: a grid of amplitudes x moduli.
    ks = [0.0, 1e-8, 0.3, 0.7, 0.9, 0.99, 0.999999] + near_one(3) + [random.random() for _ in range(6)]
    for k in ks:
        for phi in amplitudes(25):
            m = mpf(k) ** 2
            if k == 1.0 and abs(phi) >= math.pi / 2:
                continue
            rows.append(("F", phi, k, mp.ellipf(mpf(phi), m)))
            rows.append(("Einc", phi, k, mp.ellipe(mpf(phi), m)))

    # K - F(m, k): the arm-length integral, m near pi/2 and k near 1 above all.
    h = math.pi / 2
    for k in ks + near_one(6):
        for d in (0.0, 1e-16, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 0.3, 1.0, 1.5):
            m = h - d
            mm = mpf(k) ** 2
            if k == 1.0:
                continue
            rows.append(("KmF", m, k, mp.ellipk(mm) - mp.ellipf(mpf(m), mm)))
        for _ in range(4):
            m = random.uniform(-4, 4)
            mm = mpf(k) ** 2
            if k == 1.0:
                continue
            rows.append(("KmF", m, k, mp.ellipk(mm) - mp.ellipf(mpf(m), mm)))

    # Random regimes: uniform k, k within 1e-16..1e-1 of 1, tiny k; phi
    # uniform, next to multiples of pi/2 (up to 3 pi), and over [-12, 12].
    for _ in range(2500):
        r = random.random()
        if r < 0.3:
            k = random.random()
        elif r < 0.6:
            k = 1 - 10 ** random.uniform(-16, -1)
        else:
            k = 10 ** random.uniform(-10, 0) * random.random()
        r = random.random()
        if r < 0.4:
            phi = random.uniform(0, math.pi / 2)
        elif r < 0.7:
            phi = math.pi / 2 * random.randint(1, 6) + random.choice([-1, 1]) * 10 ** random.uniform(-16, -1)
        else:
            phi = random.uniform(-12, 12)
        m = mpf(k) ** 2
        rows.append(("F", phi, k, mp.ellipf(mpf(phi), m)))
        rows.append(("Einc", phi, k, mp.ellipe(mpf(phi), m)))
        rows.append(("KmF", phi, k, mp.ellipk(m) - mp.ellipf(mpf(phi), m)))

    # Jacobi functions for |u| up to 4K.
    for k in [0.0, 1e-10, 0.2, 0.5, 0.8, 0.95, 0.999, 1.0 - 1e-9] + near_one(2) + [random.random() for _ in range(4)]:
        kk = float(K(k))
        us = [0.0, 1e-12, 0.5, -0.5, kk, -kk, 2 * kk, 3 * kk, 4 * kk]
        us += [random.uniform(-4 * kk, 4 * kk) for _ in range(30)]
        m = mpf(k) ** 2
        for u in us:
            su = mpf(u)
            sn, cn, dn = (mp.ellipfun(f, su, m=m) for f in ("sn", "cn", "dn"))
            # am: the branch of atan2(sn, cn) next to pi u / (2K).
            guess = math.pi * u / (2 * kk)
            base = mp.atan2(sn, cn)
            am = base + 2 * mp.pi * round((guess - float(base)) / (2 * math.pi))
            for name, v in (("sn", sn), ("cn", cn), ("dn", dn), ("am", am)):
                rows.append((name, u, k, v))

    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    n = 0
    with open(OUT, "w") as f:
        f.write("# elliptic reference values, mpmath %s at %d digits; see tools/reference/elliptic_table.py\n" % (mpmath.__version__, mp.dps))
        f.write("func,x,k,hi,lo\n")
        for func, x, k, v in rows:
            if v is None:
                continue
            hi, lo = dd(v)
            f.write("%s,%r,%r,%r,%r\n" % (func, x, k, hi, lo))
            n += 1
    print("wrote %d rows to %s" % (n, OUT))


if __name__ == "__main__":
    main()

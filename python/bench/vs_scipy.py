#!/usr/bin/env python3
"""elastica_scale against a scipy implementation of the same physics, on
the same inputs: mode 2 (P2 from a_eq) over 10^5 readings and the forward
model over a 100 x 100 grid of (alpha, P2). Prints the best of 3 wall
times of each, the agreement, and a Markdown row for BENCHMARKS.md.

The scipy side is written from the notes' equations (PHYSICS.md) with
scipy.special's elliptic integrals (which take the parameter m = k^2) and
scipy.optimize.elementwise.find_root, a vectorised bracketing solver:
the fastest array form scipy offers, not a Python loop.

    python python/bench/vs_scipy.py
"""

from __future__ import annotations

import platform
import time

import numpy as np
from scipy.optimize.elementwise import find_root
from scipy.special import ellipk, ellipkinc

import elastica_scale as es

P1, B, LBAR = 5.0, 0.1, 0.5
TINY = 1e-12


def kf_left(psi0, alpha):
    """K(k1) - F(m1, k1), k1 = cos(psi0/2), sin m1 = cos(alpha/2)/k1 (215)1."""
    k = np.cos(psi0 / 2)
    m1 = np.arcsin(np.minimum(np.cos(alpha / 2) / k, 1.0))
    return ellipk(k * k) - ellipkinc(m1, k * k)


def kf_right(psie, alpha):
    """K(k2) - F(m2, k2), k2 = sin(psie/2), sin m2 = sin(alpha/2)/k2 (215)2."""
    k = np.sin(psie / 2)
    m2 = np.arcsin(np.minimum(np.sin(alpha / 2) / k, 1.0))
    return ellipk(k * k) - ellipkinc(m2, k * k)


def scipy_length(alpha, a):
    """Mode 2 (section 7.1): a_eq -> psi0 -> psie -> P2."""
    # find_root passes the still-active elements of args with x.
    psi0 = find_root(lambda x, a: kf_left(x, alpha) - a * np.sqrt(P1 / B),
                     (np.full_like(a, TINY), np.full_like(a, alpha)), args=(a,)).x

    def g(psie, psi0, a):
        p2 = -P1 * np.cos(psi0) / np.cos(psie)
        return (LBAR - a) * np.sqrt(p2 / B) - kf_right(psie, alpha)

    psie = find_root(g, (np.full_like(a, np.pi / 2 + TINY), np.full_like(a, np.pi - TINY)),
                     args=(psi0, a)).x
    return -P1 * np.cos(psi0) / np.cos(psie)


def scipy_forward(alpha, p2):
    """a_eq under P2: psi0 where both arms' lengths (215) sum to lbar, with
    psie from the axial balance (213)."""
    def h(psi0, alpha, p2):
        psie = np.arccos(np.clip(-P1 * np.cos(psi0) / p2, -1.0, 1.0))
        return (kf_left(psi0, alpha) * np.sqrt(B / P1)
                + kf_right(psie, alpha) * np.sqrt(B / p2) - LBAR)

    psi0 = find_root(h, (np.full_like(p2, TINY), alpha - 1e-15), args=(alpha, p2)).x
    return kf_left(psi0, alpha) * np.sqrt(B / P1)


def best(f, n=3):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    alpha_deg = 30.0
    a = np.linspace(0.02, 0.46, 100_000)
    t_es, p_es = best(lambda: es.invert_length(alpha_deg, P1, B, LBAR, a)["p2_n"])
    t_sp, p_sp = best(lambda: scipy_length(np.radians(alpha_deg), a))
    agree_len = np.max(np.abs(p_es - p_sp) / p_es)

    al = np.linspace(10.0, 80.0, 100)[:, None] * np.ones((1, 100))
    p2 = np.linspace(1.2 * P1, 6 * P1, 100)[None, :] * np.ones((100, 1))
    t_fes, f_es = best(lambda: es.forward(al, P1, B, LBAR, p2)["a_eq_m"])
    t_fsp, f_sp = best(lambda: scipy_forward(np.radians(al), p2))
    agree_fwd = np.max(np.abs(f_es - f_sp) / f_es)

    print(f"machine: {platform.machine()}, {platform.processor() or '?'}, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    print(f"mode 2, 1e5 readings: elastica_scale {t_es * 1e3:.1f} ms "
          f"({t_es / a.size * 1e9:.0f} ns each), scipy {t_sp * 1e3:.1f} ms; "
          f"ratio {t_sp / t_es:.1f}; agree to {agree_len:.1e} (relative)")
    print(f"forward, 100x100 grid: elastica_scale {t_fes * 1e3:.1f} ms, scipy "
          f"{t_fsp * 1e3:.1f} ms; ratio {t_fsp / t_fes:.1f}; agree to {agree_fwd:.1e}")
    print("| mode 2, 10^5 readings | {:.1f} ms | {:.1f} ms | {:.1f}x | {:.0e} |".format(
        t_es * 1e3, t_sp * 1e3, t_sp / t_es, agree_len))
    print("| forward, 100 x 100 grid | {:.1f} ms | {:.1f} ms | {:.1f}x | {:.0e} |".format(
        t_fes * 1e3, t_fsp * 1e3, t_fsp / t_fes, agree_fwd))


if __name__ == "__main__":
    main()

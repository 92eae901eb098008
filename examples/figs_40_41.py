#!/usr/bin/env python3
"""Figs. 40-41 of the lecture notes with elastica_scale and matplotlib: the
sliding length a_eq and the sensitivity S = d a_eq / d P2 against the
weight P2 for several inclinations alpha, with the rigid steelyard beside.

    pip install ./python matplotlib
    python examples/figs_40_41.py --out figs_40_41.png --csv curves.csv

The curves are those of ``elastica plot curves`` (the same weights, the
same model): ``--csv`` writes them in that command's CSV format, so that
CI checks this script's numbers against the command line's.
"""

from __future__ import annotations

import argparse

import numpy as np

import elastica_scale as es

INTERVALS = 300  # as elastica plot curves


def curves(alphas_deg, p1, b, lbar, p2_max):
    """Per inclination, (p2, a_eq, S) arrays from just above the minimum
    weight to p2_max, denser near the bottom; and the steelyard's."""
    out = []
    u = np.arange(INTERVALS + 1) / INTERVALS
    pmin = es.measuring_range(np.asarray(alphas_deg, float), p1, b, lbar)["p2_min_n"]
    for alpha, p in zip(alphas_deg, np.atleast_1d(pmin)):
        lo = p * (1.0 + 1e-6) if p > 0 else p2_max * 1e-3
        p2 = lo + (p2_max - lo) * u * u
        r = es.forward(alpha, p1, b, lbar, p2, errors="mask")
        ok = ~np.ma.getmaskarray(r["a_eq_m"])
        s = np.ma.filled(r["sensitivity_m_per_n"], 0.0)[ok]
        out.append((alpha, p2[ok], np.ma.filled(r["a_eq_m"], 0.0)[ok], s))
    grid = p2_max * np.arange(1, INTERVALS + 1) / INTERVALS
    sy = es.steelyard(0.0, p1, b, lbar, grid, errors="mask")
    ok = ~np.ma.getmaskarray(sy["steelyard_a_eq_m"])
    steelyard = (grid[ok], np.ma.filled(sy["steelyard_a_eq_m"], 0.0)[ok],
                 np.ma.filled(sy["steelyard_sensitivity_m_per_n"], 0.0)[ok])
    return out, steelyard


def write_csv(path, elastica, steelyard):
    with open(path, "w") as f:
        f.write("curve,alpha_deg,p2_n,a_eq_m,sensitivity_m_per_n\n")
        for alpha, p2, a, s in elastica:
            for row in zip(p2, a, s):
                sv = repr(float(row[2])) if row[2] > 0 else ""
                f.write(f"elastica,{alpha!r},{float(row[0])!r},{float(row[1])!r},{sv}\n")
        for row in zip(*steelyard):
            f.write(f"steelyard,,{float(row[0])!r},{float(row[1])!r},{float(row[2])!r}\n")


def draw(path, elastica, steelyard, p1, b, lbar, p2_max):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for alpha, p2, a, s in elastica:
        (line,) = left.plot(p2, a, label=f"alpha = {alpha:g} deg")
        pos = s > 0
        right.semilogy(p2[pos], s[pos], color=line.get_color(), label=f"alpha = {alpha:g} deg")
    left.plot(steelyard[0], steelyard[1], "k--", label="steelyard")
    right.semilogy(steelyard[0], steelyard[2], "k--", label="steelyard")
    left.set(xlim=(0, p2_max), ylim=(0, lbar), xlabel="weight P2 (N)", ylabel="a_eq (m)",
             title=f"Sliding length (P1 = {p1:g} N, B = {b:g} N m^2, lbar = {lbar:g} m)")
    right.set(xlim=(0, p2_max), xlabel="weight P2 (N)", ylabel="S (m/N), log scale",
              title="Sensitivity S = d a_eq / d P2")
    left.legend(loc="lower right")
    right.legend(loc="upper right")
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha-deg", default="0,30,60,90",
                    help="inclinations (deg), comma-separated (default 0,30,60,90)")
    ap.add_argument("--p1", type=float, default=5.0, help="counterweight P1 (N)")
    ap.add_argument("--b", type=float, default=0.1, help="bending stiffness B (N m^2)")
    ap.add_argument("--lbar", type=float, default=0.5, help="free length lbar (m)")
    ap.add_argument("--p2-max", type=float, help="largest weight (N); default 6 P1")
    ap.add_argument("--out", help="the picture (.png, .svg, .pdf)")
    ap.add_argument("--csv", help="the numbers, in elastica plot curves' CSV format")
    a = ap.parse_args(argv)
    alphas = [float(v) for v in a.alpha_deg.split(",")]
    p2_max = a.p2_max if a.p2_max is not None else 6.0 * a.p1
    elastica, steelyard = curves(alphas, a.p1, a.b, a.lbar, p2_max)
    if a.csv:
        write_csv(a.csv, elastica, steelyard)
    if a.out:
        draw(a.out, elastica, steelyard, a.p1, a.b, a.lbar, p2_max)
    if not (a.csv or a.out):
        ap.error("give --out and/or --csv")


if __name__ == "__main__":
    main()

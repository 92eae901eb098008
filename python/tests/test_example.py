"""examples/figs_40_41.py: its numbers are the command line's (`elastica
plot curves --out F.csv`) to 1e-12, and it draws its picture."""

import csv
import subprocess
import sys

import pytest

from conftest import REPO, run_cli

SCRIPT = REPO / "examples/figs_40_41.py"


def rows(path):
    with open(path) as f:
        return list(csv.reader(f))


@pytest.mark.parametrize("alphas,extra", [("0,30,60,90", []),
                                          ("15,45,75", ["--p2-max", "22"])])
def test_the_examples_curves_are_the_command_lines(cli, tmp_path, alphas, extra):
    mine, theirs, png = tmp_path / "py.csv", tmp_path / "cli.csv", tmp_path / "f.png"
    subprocess.run([sys.executable, str(SCRIPT), "--alpha-deg", alphas, *extra,
                    "--csv", str(mine), "--out", str(png)], check=True, timeout=300)
    out = run_cli(cli, "plot", "curves", "--alpha-deg", alphas, "--p1", "5", "--b", "0.1",
                  "--lbar", "0.5", *extra, "--out", str(theirs))
    assert out.returncode == 0, out.stderr
    a, b = rows(mine), rows(theirs)
    assert a[0] == b[0] and len(a) == len(b) and len(a) > 1000
    worst = 0.0
    for r, s in zip(a[1:], b[1:]):
        assert r[0] == s[0]
        for x, y in zip(r[1:], s[1:]):
            assert (x == "") == (y == ""), (r, s)
            if x:
                worst = max(worst, abs(float(x) - float(y)) / max(abs(float(y)), 1e-300))
    assert worst <= 1e-12, worst
    assert png.stat().st_size > 20_000

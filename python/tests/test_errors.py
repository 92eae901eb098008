"""Bad input: the command line's checks, its messages word for word, and
the exception classes."""

import math

import pytest

import elastica_scale as es
from conftest import run_cli

SCALE = ["--alpha-deg", "30", "--p1", "5", "--b", "0.1", "--lbar", "0.5"]

# (package call, the same on the command line, the class)
CASES = [
    (lambda: es.forward(30, -5, 0.1, 0.5, 8),
     ["forward", "--alpha-deg", "30", "--p1", "-5", "--b", "0.1", "--lbar", "0.5", "--p2", "8"],
     es.InvalidInput),
    (lambda: es.forward(95, 5, 0.1, 0.5, 8),
     ["forward", "--alpha-deg", "95", "--p1", "5", "--b", "0.1", "--lbar", "0.5", "--p2", "8"],
     es.InvalidInput),
    (lambda: es.forward(30, 5, 1e13, 0.5, 8),
     ["forward", "--alpha-deg", "30", "--p1", "5", "--b", "1e13", "--lbar", "0.5", "--p2", "8"],
     es.InvalidInput),
    (lambda: es.forward(30, 5, 0.1, 0.5, 1.0),
     ["forward", *SCALE, "--p2", "1"], es.OutOfRange),
    (lambda: es.forward(30, 5, 0.1, 0.5, math.nan),
     ["forward", *SCALE, "--p2", "NaN"], es.InvalidInput),
    (lambda: es.invert_angles(30, 5, 40, 120),
     ["invert", "--mode", "angles", "--alpha-deg", "30", "--p1", "5", "--psi0-deg", "40",
      "--psie-deg", "120"], es.InvalidInput),
    (lambda: es.invert_length(30, 5, 0.1, 0.5, 0.0),
     ["invert", "--mode", "length", *SCALE, "--a-eq", "0"], es.OutOfRange),
    (lambda: es.invert_length(30, 5, 0.1, 0.5, 0.3, sigma_a_eq=-1),
     ["invert", "--mode", "length", *SCALE, "--a-eq", "0.3", "--sigma-a-eq", "-1"],
     es.InvalidInput),
    (lambda: es.invert_fused(30, 5, 0.1, 0.5),
     ["invert", "--mode", "fused", *SCALE], es.InvalidInput),
    (lambda: es.invert_fused(30, 5, 0.1, 0.5, psi0_deg=8.29, psie_deg=150, a_eq=0.2782,
                             sigma_psi_deg=0.05, sigma_a_eq=1e-4),
     ["invert", *SCALE, "--psi0-deg", "8.29", "--psie-deg", "150", "--a-eq", "0.2782",
      "--sigma-psi-deg", "0.05", "--sigma-a-eq", "1e-4"], es.OutOfRange),
    (lambda: es.invert("length", 30, 5, a_eq=0.3),
     ["invert", "--mode", "length", "--alpha-deg", "30", "--p1", "5", "--a-eq", "0.3"],
     es.InvalidInput),
    (lambda: es.invert("angles", 30, 5, psi0_deg=8, psie_deg=128, a_eq=0.3, b=0.1, lbar=0.5,
                       spring_n_per_m=400),
     None, es.InvalidInput),
    (lambda: es.measuring_range(30, 5, 0.1, 0.5, s_min=0),
     ["range", *SCALE, "--s-min", "0"], es.InvalidInput),
]


@pytest.mark.parametrize("call,args,cls", CASES)
def test_errors_are_the_command_lines(cli, call, args, cls):
    with pytest.raises(cls) as e:
        call()
    assert isinstance(e.value, es.ElasticaError)
    if cls is es.InvalidInput:
        assert isinstance(e.value, ValueError) and e.value.code == 2
    if cls is es.OutOfRange:
        assert e.value.code == 3
    if args is None:
        return
    out = run_cli(cli, *args)
    assert out.returncode == e.value.code, out.stderr
    assert out.stderr.strip() == f"error: {e.value}", (out.stderr, str(e.value))


def test_inputs_that_are_not_numbers_or_options():
    with pytest.raises(es.InvalidInput, match="must be a number"):
        es.forward("thirty", 5, 0.1, 0.5, 8)
    with pytest.raises(es.InvalidInput, match="unknown mode"):
        es.invert("sideways", 30, 5, a_eq=0.3, b=0.1, lbar=0.5)
    with pytest.raises(es.InvalidInput, match="errors must be"):
        es.forward(30, 5, 0.1, 0.5, 8, errors="ignore")
    with pytest.raises(es.InvalidInput, match="points"):
        es.shape(30, 5, 0.1, 0.5, 8, points=2)
    with pytest.raises(es.InvalidInput, match=r"points \(-5\)"):
        es.shape(30, 5, 0.1, 0.5, 8, points=-5)
    with pytest.raises(es.InvalidInput, match="points"):
        es.design(30, 5, 0.1, 0.5, points=1)
    with pytest.raises(es.InvalidInput, match="p2 must be a number"):
        es.shape(30, 5, 0.1, 0.5, "heavy")


def test_the_docstrings_examples_hold():
    import doctest

    failed, tried = doctest.testmod(es.physics)
    assert tried >= 2 and failed == 0

"""The physics of the elastica arm scale on numpy arrays.

Every function takes scalars or arrays that broadcast together as numpy's
functions do, and returns a dict of the ``elastica`` command line's
``--json`` keys (units in every name: ``a_eq_m``, ``psie_deg``,
``p2_sigma_n``): Python numbers for scalar inputs, arrays of the broadcast
shape for array inputs. Each element goes through the command line's own
code, so its checks and messages are the command line's.

Units: forces in N, lengths in m, angles in degrees (as the command line
takes them), the bending stiffness B in N m^2, sensitivities in m/N.

Errors: an element the command line refuses raises :class:`InvalidInput`
(a ``ValueError``); no equilibrium, a reading out of range or a rejected
fit raises :class:`OutOfRange`. With ``errors="mask"`` a failed element is
masked instead (the keys become ``numpy.ma.MaskedArray``), so that a sweep
across the edge of the range keeps its good points. No answer is ever NaN:
a value that is absent (JSON's null) is None for a scalar and masked in an
array.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Optional, Tuple, cast

import numpy as np

from . import _elastica
from ._arrays import Result, call

ArrayLike = Any

MODES = ("angles", "length", "right-arm", "stiffness", "fused", "friction")


def forward(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
            p2: ArrayLike, *, l_star: Optional[ArrayLike] = None,
            errors: str = "raise") -> Result:
    """The equilibrium under the weight ``p2`` (``elastica forward``).

    Args:
        alpha_deg: sleeve inclination from the vertical (deg), 0 to 90.
        p1: counterweight P1 (N).
        b: bending stiffness B (N m^2), with B/(P1 lbar^2) from 1e-4 to 1e12.
        lbar: free length of the rod outside the sleeve (m).
        p2: the weight P2 (N).
        l_star: sleeve length (m); only shapes use it (default 0.1).
        errors: ``"raise"`` (default) or ``"mask"``.

    Returns:
        ``p2_n``, ``psi0_deg``, ``psie_deg``, ``theta0_deg``,
        ``theta_end_deg``, ``a_eq_m``, ``m1_nm``, ``m2_nm`` (tip-side
        moments, N m), ``sensitivity_m_per_n`` (S = d a_eq / d P2),
        ``steelyard_sensitivity_m_per_n``, ``steelyard_a_eq_m`` and
        ``sliding_stiffness_n_per_m`` (dF/da, N/m).

    Raises:
        InvalidInput: a parameter out of its domain.
        OutOfRange: P2 below the minimum measurable weight (no equilibrium).

    >>> r = forward(30, 5, 0.1, 0.5, 8)
    >>> round(r["a_eq_m"], 6)
    0.278241
    """
    return call("forward", dict(alpha_deg=alpha_deg, p1=p1, b=b, lbar=lbar, p2=p2,
                                l_star=l_star), errors)


def invert(mode: str, alpha_deg: ArrayLike, p1: ArrayLike, *,
           b: Optional[ArrayLike] = None, lbar: Optional[ArrayLike] = None,
           psi0_deg: Optional[ArrayLike] = None, psie_deg: Optional[ArrayLike] = None,
           a_eq: Optional[ArrayLike] = None, sigma_psi_deg: Optional[ArrayLike] = None,
           sigma_a_eq: Optional[ArrayLike] = None,
           spring_n_per_m: Optional[ArrayLike] = None,
           spring_rest_m: Optional[ArrayLike] = None,
           l_star: Optional[ArrayLike] = None, errors: str = "raise") -> Result:
    """The weight (or B) from readings by any mode (``elastica invert``).

    Args:
        mode: ``angles`` (mode 1: both tip angles, no B needed),
            ``length`` (mode 2: a_eq alone), ``right-arm`` (mode 3: a_eq
            and psie), ``stiffness`` (mode 4: B from a_eq and psi0),
            ``fused`` (weighted least squares over every reading given),
            ``friction`` (P2 and the force the sleeve holds; psie and a_eq).
        alpha_deg, p1, b, lbar: the scale (deg, N, N m^2, m).
        psi0_deg, psie_deg: tip angles from the upward vertical (deg).
        a_eq: the sliding length (m).
        sigma_psi_deg, sigma_a_eq: the readings' standard deviations (deg,
            m); with them the result has its sigma (``p2_sigma_n``).
        spring_n_per_m, spring_rest_m: a centring spring (N/m, m), for the
            angles, length and fused modes.
        errors: ``"raise"`` (default) or ``"mask"``.

    Returns:
        ``mode``, ``p2_n`` (or ``b_nm2`` in mode stiffness), with a sigma
        when the readings' are given, ``condition``; the fits add
        ``chi2`` and ``dof`` (and ``friction_n``, ``a_fit_m``).

    Raises:
        InvalidInput: a missing or invalid reading or parameter.
        OutOfRange: no weight: out of range, or a fit chi-square rejects.
    """
    if spring_rest_m is not None and spring_n_per_m is None:
        from .errors import InvalidInput
        raise InvalidInput("--spring-n-per-m is required with --spring-rest-m",
                           "invalid_input", 2)
    return call("invert", dict(alpha_deg=alpha_deg, p1=p1, b=b, lbar=lbar,
                               psi0_deg=psi0_deg, psie_deg=psie_deg, a_eq=a_eq,
                               sigma_psi_deg=sigma_psi_deg, sigma_a_eq=sigma_a_eq,
                               spring_n_per_m=spring_n_per_m,
                               spring_rest_m=spring_rest_m, l_star=l_star),
                errors, {"mode": mode})


def invert_angles(alpha_deg: ArrayLike, p1: ArrayLike, psi0_deg: ArrayLike,
                  psie_deg: ArrayLike, *, sigma_psi_deg: Optional[ArrayLike] = None,
                  errors: str = "raise") -> Result:
    """Mode 1: P2 (N) from both tip angles (deg) by the axial balance; B
    is not needed. See :func:`invert`."""
    return invert("angles", alpha_deg, p1, psi0_deg=psi0_deg, psie_deg=psie_deg,
                  sigma_psi_deg=sigma_psi_deg, errors=errors)


def invert_length(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
                  a_eq: ArrayLike, *, sigma_a_eq: Optional[ArrayLike] = None,
                  errors: str = "raise") -> Result:
    """Mode 2: P2 (N) from the sliding length a_eq (m) alone. See
    :func:`invert`.

    >>> round(invert_length(30, 5, 0.1, 0.5, 0.27824)["p2_n"], 5)
    7.99997
    """
    return invert("length", alpha_deg, p1, b=b, lbar=lbar, a_eq=a_eq,
                  sigma_a_eq=sigma_a_eq, errors=errors)


def invert_right_arm(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
                     a_eq: ArrayLike, psie_deg: ArrayLike, *,
                     sigma_psi_deg: Optional[ArrayLike] = None,
                     sigma_a_eq: Optional[ArrayLike] = None,
                     errors: str = "raise") -> Result:
    """Mode 3: P2 (N) from a_eq (m) and psie (deg) by the right arm alone
    (the sleeve's friction does not enter). See :func:`invert`."""
    return invert("right-arm", alpha_deg, p1, b=b, lbar=lbar, a_eq=a_eq,
                  psie_deg=psie_deg, sigma_psi_deg=sigma_psi_deg,
                  sigma_a_eq=sigma_a_eq, errors=errors)


def invert_stiffness(alpha_deg: ArrayLike, p1: ArrayLike, lbar: ArrayLike,
                     a_eq: ArrayLike, psi0_deg: ArrayLike, *,
                     sigma_psi_deg: Optional[ArrayLike] = None,
                     sigma_a_eq: Optional[ArrayLike] = None,
                     errors: str = "raise") -> Result:
    """Mode 4: the bending stiffness ``b_nm2`` (N m^2) in situ from a_eq
    (m) and psi0 (deg). See :func:`invert`."""
    return invert("stiffness", alpha_deg, p1, lbar=lbar, a_eq=a_eq,
                  psi0_deg=psi0_deg, sigma_psi_deg=sigma_psi_deg,
                  sigma_a_eq=sigma_a_eq, errors=errors)


def invert_fused(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike, *,
                 psi0_deg: Optional[ArrayLike] = None,
                 psie_deg: Optional[ArrayLike] = None,
                 a_eq: Optional[ArrayLike] = None,
                 sigma_psi_deg: Optional[ArrayLike] = None,
                 sigma_a_eq: Optional[ArrayLike] = None,
                 spring_n_per_m: Optional[ArrayLike] = None,
                 spring_rest_m: Optional[ArrayLike] = None,
                 errors: str = "raise") -> Result:
    """The fused fit: P2 (N) with its sigma (``p2_sigma_n``) from every
    reading given, weighted by their sigmas (0.1 deg and 0.1 mm when none
    are given, and then no sigma is reported), judged by chi-square. With
    a spring, the spring's force is in the balance. See :func:`invert`."""
    return invert("fused", alpha_deg, p1, b=b, lbar=lbar, psi0_deg=psi0_deg,
                  psie_deg=psie_deg, a_eq=a_eq, sigma_psi_deg=sigma_psi_deg,
                  sigma_a_eq=sigma_a_eq, spring_n_per_m=spring_n_per_m,
                  spring_rest_m=spring_rest_m, errors=errors)


def invert_friction(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
                    psie_deg: ArrayLike, a_eq: ArrayLike, *,
                    psi0_deg: Optional[ArrayLike] = None,
                    sigma_psi_deg: Optional[ArrayLike] = None,
                    sigma_a_eq: Optional[ArrayLike] = None,
                    errors: str = "raise") -> Result:
    """The friction-aware fit: P2 (N) and the axial force the sleeve holds
    (``friction_n``, N) from psie (deg) and a_eq (m), psi0 optional. See
    :func:`invert`."""
    return invert("friction", alpha_deg, p1, b=b, lbar=lbar, psi0_deg=psi0_deg,
                  psie_deg=psie_deg, a_eq=a_eq, sigma_psi_deg=sigma_psi_deg,
                  sigma_a_eq=sigma_a_eq, errors=errors)


def measuring_range(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
                    *, s_min: Optional[ArrayLike] = None,
                    errors: str = "raise") -> Result:
    """Where the scale can weigh (``elastica range``).

    Returns:
        ``p2_min_n`` (the minimum measurable weight, N; 0 on a horizontal
        sleeve), ``steelyard_crossover_n`` (None where there is none),
        ``steelyard_crossings`` (a count) and each crossing's
        ``steelyard_crossing_K_n`` and ``..._above``; with ``s_min``
        (m/N), ``p2_max_n``: the largest weight where S >= s_min.
    """
    return call("range", dict(alpha_deg=alpha_deg, p1=p1, b=b, lbar=lbar,
                              s_min=s_min), errors)


def steelyard(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
              p2: ArrayLike, *, errors: str = "raise") -> Result:
    """The rigid steelyard's sliding length ``steelyard_a_eq_m`` (m) and
    sensitivity ``steelyard_sensitivity_m_per_n`` (m/N) under ``p2`` (N):
    what the elastica is compared with (Fig. 41)."""
    return call("steelyard", dict(alpha_deg=alpha_deg, p1=p1, b=b, lbar=lbar, p2=p2),
                errors)


def design_point(alpha_deg: ArrayLike, p1: ArrayLike, b: ArrayLike, lbar: ArrayLike,
                 p2: ArrayLike, *, friction_n: ArrayLike = 2.0,
                 spring_n_per_m: Optional[ArrayLike] = None,
                 errors: str = "raise") -> Result:
    """A builder's numbers at the weight ``p2`` (N), a row of ``elastica
    design``: ``a_eq_m``, ``stiffness_n_per_m`` (dF/da), ``dforce_dp2``,
    the band the sleeve's friction ``friction_n`` (N) holds the rod in
    (``band_from_m``, ``band_to_m``, ``resting_band_m``), the spring that
    would make the balance stable (``spring_min_n_per_m``), and S without
    and with the spring ``spring_n_per_m`` (N/m; None where unstable)."""
    return call("design_point", dict(alpha_deg=alpha_deg, p1=p1, b=b, lbar=lbar,
                                     p2=p2, friction_n=friction_n,
                                     spring_n_per_m=spring_n_per_m), errors)


def _num(name: str, v: Any) -> float:
    """A scalar argument as a float, or the package's InvalidInput."""
    try:
        return float(v)
    except (TypeError, ValueError):
        from .errors import InvalidInput
        raise InvalidInput(f"{name} must be a number: {v!r}", "invalid_input", 2) from None


def _opt(name: str, v: Any) -> Optional[float]:
    return None if v is None else _num(name, v)


def design(alpha_deg: float, p1: float, b: float, lbar: float, *,
           friction_n: float = 2.0, spring_n_per_m: Optional[float] = None,
           p2_max: Optional[float] = None, points: int = 25,
           rest_at_n: Optional[float] = None) -> Dict[str, Any]:
    """``elastica design --json``: the centring spring's headline figures
    over the whole range (``spring_min_over_range_n_per_m`` and where,
    ``spring_rest_m``) and ``points`` rows (2 to 400) of
    :func:`design_point` up to ``p2_max`` (N; default 4 Pmin)."""
    text = _elastica.design(_num("alpha_deg", alpha_deg), _num("p1", p1), _num("b", b),
                            _num("lbar", lbar), _num("friction_n", friction_n),
                            _opt("spring_n_per_m", spring_n_per_m),
                            _opt("p2_max", p2_max), int(points),
                            _opt("rest_at_n", rest_at_n), None)
    return cast(Dict[str, Any], json.loads(text))


def shape(alpha_deg: float, p1: float, b: float, lbar: float, p2: float, *,
          points: int = 201, l_star: Optional[float] = None
          ) -> Tuple[np.ndarray, np.ndarray]:
    """The deformed rod under ``p2`` (N) as two arrays ``(x_m, y_m)`` of
    ``points`` points (4 to 100000): the left tip first, the sleeve's
    entry at the origin, y up (as ``elastica plot shape`` draws it)."""
    x, y = _elastica.shape(_num("alpha_deg", alpha_deg), _num("p1", p1), _num("b", b),
                           _num("lbar", lbar), _num("p2", p2), _opt("l_star", l_star),
                           int(points))
    return np.asarray(x), np.asarray(y)


__all__ = ["MODES", "forward", "invert", "invert_angles", "invert_length",
           "invert_right_arm", "invert_stiffness", "invert_fused",
           "invert_friction", "measuring_range", "steelyard", "design_point",
           "design", "shape"]

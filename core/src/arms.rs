//! The two arms described by their tips: each arm's length and shape
//! quantities for a given tip angle, carried in the variables that keep the
//! small differences exact (`delta = alpha - psi0`, `q = psie - pi/2`,
//! `eps = pi - psie`). The forward model and every inversion solve their
//! equations in these.

use crate::arm::Arm;
use crate::params::Scale;
use core::f64::consts::FRAC_PI_2;
/// Left arm for a tip angle psi0 and `delta = alpha - psi0` (alpha > 0),
/// both passed so that whichever is small is exact.
pub(crate) struct Left {
    pub arm: Arm,
    /// sin(psi0/2).
    pub sx: f64,
    pub psi0: f64,
    pub delta: f64,
    /// cos(psi0), as sin((pi/2 - alpha) + delta) near the horizontal so
    /// that alpha = 90 deg is exact.
    pub cos_psi0: f64,
}

pub(crate) fn left_arm(s: &Scale, psi0: f64, delta: f64) -> Left {
    let (arm, sx) = left_arm_sx(s, psi0, delta);
    let cos_psi0 = if psi0 > core::f64::consts::FRAC_PI_4 {
        libm::sin(s.comp_alpha + delta)
    } else {
        libm::cos(psi0)
    };
    Left {
        arm,
        sx,
        psi0,
        delta,
        cos_psi0,
    }
}

/// The arm of [`left_arm`] alone (two of its three sines).
pub(crate) fn left_arm_only(s: &Scale, psi0: f64, delta: f64) -> Arm {
    left_arm_sx(s, psi0, delta).0
}

/// The arm of [`left_arm`] and sin(psi0/2).
fn left_arm_sx(s: &Scale, psi0: f64, delta: f64) -> (Arm, f64) {
    let (sx, cx) = libm::sincos(0.5 * psi0);
    let arm = Arm {
        rho: sx / s.sa,
        cx,
        sa: s.sa,
        ca: s.ca,
        wd: libm::sin(0.5 * delta) / s.sa,
    };
    (arm, sx)
}

/// The left arm at a point of a bracket split at psi0 = alpha/2: below the
/// split the unknown is `w = sqrt(delta)`, above it psi0 itself, so both
/// psi0 and delta keep full relative precision.
pub(crate) fn left_at(s: &Scale, side: Side, v: f64) -> Left {
    let alpha = s.alpha_rad();
    match side {
        Side::Near => {
            let delta = v * v;
            left_arm(s, alpha - delta, delta)
        }
        Side::Far => left_arm(s, v, alpha - v),
    }
}

/// The left arm on the near side from `w = sqrt(delta)` with one sincos:
/// `psi0/2 = alpha/2 - delta/2` by angle addition (no cancellation worth a
/// bit: psi0 >= alpha/2 on this side). The hot path of mode 2.
pub(crate) fn left_near_fast(s: &Scale, w: f64) -> Arm {
    let (sd, cd) = libm::sincos(0.5 * w * w);
    let sx = s.sa * cd - s.ca * sd;
    let cx = s.ca * cd + s.sa * sd;
    Arm {
        rho: sx / s.sa,
        cx,
        sa: s.sa,
        ca: s.ca,
        wd: sd / s.sa,
    }
}

/// The right arm with one sincos, from `v = sqrt(q)` (near side) or from
/// eps (far side), by angle addition about precomputed angles of alpha.
/// Returns the arm and `(sin q, cos q)` (near) or `(cos eps, sin eps)` (far).
pub(crate) fn right_fast(s: &Scale, side: Side, v: f64) -> (Arm, f64, f64) {
    use core::f64::consts::FRAC_1_SQRT_2;
    let (se, ce, sd) = match side {
        Side::Near => {
            let (sq, cq) = libm::sincos(0.5 * v * v);
            let (sc, cc) = s.half_comp;
            let arm_sd = sq * cc + cq * sc;
            let a = ((cq - sq) * FRAC_1_SQRT_2, (cq + sq) * FRAC_1_SQRT_2, arm_sd);
            let arm = Arm {
                rho: a.0 / s.ca,
                cx: a.1,
                sa: s.ca,
                ca: s.sa,
                wd: a.2 / s.ca,
            };
            return (arm, 2.0 * sq * cq, (cq - sq) * (cq + sq));
        }
        Side::Far => {
            let (se, ce) = libm::sincos(0.5 * v);
            let (sf, cf) = s.far_comp;
            (se, ce, sf * ce - cf * se)
        }
    };
    let arm = Arm {
        rho: se / s.ca,
        cx: ce,
        sa: s.ca,
        ca: s.sa,
        wd: sd / s.ca,
    };
    (arm, (ce - se) * (ce + se), 2.0 * se * ce)
}

/// Which half of a split bracket a root lies in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// Near the sleeve: small delta = alpha - psi0 (or small q for the right arm).
    Near,
    /// Far from the sleeve: small psi0 (or small eps = pi - psie).
    Far,
}

/// Right arm, described by its tip.
pub(crate) struct Right {
    pub arm: Arm,
    /// q = psie - pi/2 (rad).
    pub q: f64,
    /// sin(eps/2), cos(eps/2) with eps = pi - psie.
    pub se: f64,
    pub ce: f64,
}

/// Right arm from q, the half-angle trig of eps and `psie - alpha` itself
/// (when the caller carries it exactly).
pub(crate) fn right_from_parts(
    s: &Scale,
    q: f64,
    se: f64,
    ce: f64,
    psie_minus_alpha: f64,
) -> Right {
    let wd = libm::sin(0.5 * psie_minus_alpha) / s.ca;
    Right {
        arm: Arm {
            rho: se / s.ca,
            cx: ce,
            sa: s.ca,
            ca: s.sa,
            wd,
        },
        q,
        se,
        ce,
    }
}

pub(crate) fn right_from_half_eps(s: &Scale, q: f64, se: f64, ce: f64) -> Right {
    // Left-arm form of (pi - psie, pi - alpha): sin a' = cos(alpha/2),
    // cos a' = sin(alpha/2), d' = (psie - alpha)/2 = (q + (pi/2 - alpha))/2.
    right_from_parts(s, q, se, ce, q + s.comp_alpha)
}

/// Right arm from the axial balance: `t1 = P1 cos psi0` and
/// `num = P2 - t1 > 0` formed by the caller without cancellation.
pub(crate) fn right_from_load(s: &Scale, p2: f64, t1: f64, num: f64) -> Option<Right> {
    if num <= 0.0 {
        return None;
    }
    let sum = p2 + t1;
    let se = libm::sqrt(num / (2.0 * p2));
    let ce = libm::sqrt(sum / (2.0 * p2));
    let q = libm::atan2(t1, libm::sqrt(num * sum));
    Some(right_from_half_eps(s, q, se, ce))
}

/// Right arm at a point of a bracket split at q = pi/4: on the near side
/// the unknown is `v = sqrt(q)`, q = psie - pi/2; on the far side it is
/// eps = pi - psie itself.
pub(crate) fn right_at(s: &Scale, side: Side, v: f64) -> Right {
    match side {
        Side::Near => {
            let q = v * v;
            let u = 0.25 * core::f64::consts::PI - 0.5 * q;
            let (su, cu) = libm::sincos(u);
            right_from_half_eps(s, q, su, cu)
        }
        Side::Far => {
            let h = 0.5 * v;
            let (sh, ch) = libm::sincos(h);
            right_from_half_eps(s, FRAC_PI_2 - v, sh, ch)
        }
    }
}

/// Right arm from a measured tip angle psie in [pi/2, pi].
pub(crate) fn right_from_psie(s: &Scale, psie: f64) -> Right {
    let half_eps = 0.5 * (core::f64::consts::PI - psie);
    right_from_half_eps(
        s,
        psie - FRAC_PI_2,
        libm::sin(half_eps),
        libm::cos(half_eps),
    )
}

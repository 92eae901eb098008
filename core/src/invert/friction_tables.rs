//! The friction-aware fit for the instrument's per-sample path: the same
//! estimate as [`fused_with_friction`] from two polynomial tables built once
//! per scale, with no elliptic integral and no root finding per sample.
//!
//! # Why the fit separates
//! The model of [`fused_with_friction`] has unknowns `(P2, a)`; P2 enters
//! only the right-tip prediction `psie(a, P2)`, and for every `a` some P2
//! reproduces the measured psie exactly. So at the least-squares minimum
//! the psie residual is zero and
//! * `a` minimises `((a_m - a)/sigma_a)^2 + ((psi0_m - psi0(a))/sigma_0)^2`,
//!   a one-dimensional problem in the left arm alone (Newton, two or three
//!   steps from `a_m`);
//! * `P2 = B Lambda_R(psie)^2 / (lbar - a)^2` (mode 3 at the fitted a).
//!
//! # The tables
//! * Left: `psi0(u)` with `u = a sqrt(P1/B)`, the inverse of the left arm's
//!   normalised length, on `[0, min(lbar sqrt(P1/B), U_MAX)]` in up to
//!   [`LEFT_SEGMENTS`] equal segments of width at most one, degree
//!   `LEFT_N - 1`. psi0(u) is analytic there (like `alpha / cosh u` for a
//!   small alpha: poles at distance pi/2 from the real axis).
//! * Right: `h(t) = Lambda_R / sqrt(psie - alpha)` with `t = pi - psie`, on
//!   the octaves `[2^-(k+1), 2^-k] pi/2` down to `2^-RIGHT_SEGMENTS pi/2`
//!   (psie within 7e-10 rad of pi), degree `RIGHT_N - 1`. Dividing out the
//!   square root makes the straight-arm end (psie -> alpha at 90 deg)
//!   analytic; octaves resolve the logarithm of `Lambda_R ~ ln(8/t)`.
//!
//! Both tables are interpolated at Chebyshev points from core's exact arm
//! solutions. Outside them (psie below pi/2 or within 7e-10 rad of pi,
//! or a rod so flexible that `lbar sqrt(P1/B) > U_MAX`) the fit falls back
//! to [`fused_with_friction`] itself, so the result is always core's.

use super::friction::{FrictionFit, fused_with_friction, need};
use super::fused::Readings;
use super::length::solve_left_arm;
use crate::error::{Quantity, Result};
use crate::forward::{Side, right_at};
use crate::params::Scale;
use crate::poly::{Coeffs, interpolate, value_d1, value_d2};
use core::f64::consts::{FRAC_2_PI, FRAC_PI_2, PI};

/// Points per left segment (degree + 1).
const LEFT_N: usize = 16;
/// Most segments of the left table.
const LEFT_SEGMENTS: usize = 40;
/// Widest left segment, in u.
const LEFT_WIDTH: f64 = 1.0;
/// Largest tabulated u (psi0 is below 1e-16 alpha beyond).
const U_MAX: f64 = 40.0;
/// Points per right octave (degree + 1).
const RIGHT_N: usize = 18;
/// Octaves of the right table.
const RIGHT_SEGMENTS: usize = 31;
/// Newton steps on the sliding length, at most.
const MAX_STEPS: u8 = 20;

/// The left arm's table (inline: no allocation in this crate).
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
enum LeftArm {
    /// alpha = 0: psi0 is 0 for every length.
    Flat,
    /// psi0(u) from the table.
    Table(Left),
    /// A scale whose table could not be built (a rod so short that its
    /// arm solutions fail): every fit is the exact one.
    Missing,
}

/// `psi0(u)` on equal segments of `[0, u_hi]`.
#[derive(Debug, Clone, PartialEq)]
struct Left {
    segments: usize,
    width: f64,
    u_hi: f64,
    coeffs: [Coeffs<LEFT_N>; LEFT_SEGMENTS],
}

/// psi0 (rad) and its first two derivatives in u.
struct LeftPoint {
    psi0: f64,
    d1: f64,
    d2: f64,
}

impl Left {
    fn new(s: &Scale, u_total: f64) -> Result<Self> {
        let u_hi = u_total.min(U_MAX);
        let segments = (libm::ceil(u_hi / LEFT_WIDTH) as usize).clamp(1, LEFT_SEGMENTS);
        let width = u_hi / segments as f64;
        let mut coeffs = [[0.0; LEFT_N]; LEFT_SEGMENTS];
        for (j, c) in coeffs.iter_mut().take(segments).enumerate() {
            let lo = width * j as f64;
            *c = interpolate(|u| Ok(solve_left_arm(s, u)?.psi0), lo, lo + width)?;
        }
        Ok(Left {
            segments,
            width,
            u_hi,
            coeffs,
        })
    }

    fn at(&self, u: f64) -> Option<LeftPoint> {
        if !(0.0..=self.u_hi).contains(&u) {
            return None;
        }
        let j = ((u / self.width) as usize).min(self.segments - 1);
        let half = 0.5 * self.width;
        let x = (u - self.width * j as f64 - half) / half;
        let (p, d, dd) = value_d2(&self.coeffs[j], x);
        Some(LeftPoint {
            psi0: p,
            d1: d / half,
            d2: dd / (half * half),
        })
    }
}

/// `h(t) = Lambda_R / sqrt(psie - alpha)` on octaves of t = pi - psie.
#[derive(Debug, Clone, PartialEq)]
struct Right {
    coeffs: [Coeffs<RIGHT_N>; RIGHT_SEGMENTS],
}

/// `2^k` for small integer k, exactly.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

impl Right {
    fn new(s: &Scale) -> Result<Self> {
        let mut coeffs = [[0.0; RIGHT_N]; RIGHT_SEGMENTS];
        let comp = s.comp_alpha;
        for (k, c) in coeffs.iter_mut().enumerate() {
            let lo = FRAC_PI_2 * pow2(-(k as i32) - 1);
            *c = interpolate(
                |t| {
                    let d = (FRAC_PI_2 - t) + comp;
                    Ok(right_at(s, Side::Far, t).arm.length() / libm::sqrt(d))
                },
                lo,
                2.0 * lo,
            )?;
        }
        Ok(Right { coeffs })
    }

    /// `(h, dh/dt)` at `t` in `(0, pi/2]`, or `None` below the last octave.
    fn at(&self, t: f64) -> Option<(f64, f64)> {
        let y = t * FRAC_2_PI;
        if !(y > 0.0 && y <= 1.0 + 1e-15) {
            return None;
        }
        let e = ((y.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        let k = (-e - 1).max(0);
        let c = self.coeffs.get(k as usize)?;
        // x = (t - 1.5 lo) / (0.5 lo) with lo = 2^-(k+1) pi/2.
        let scale = pow2(k + 2) * FRAC_2_PI;
        let (h, dh) = value_d1(c, t * scale - 3.0);
        Some((h, dh * scale))
    }
}

/// [`fused_with_friction`] from per-scale tables: for every reading the
/// same weight to within 1e-9 relative (typically 1e-13), at a cost of a
/// few hundred floating-point operations (issue 6: under 50,000
/// instructions on a Cortex-M4F with its software double arithmetic, see
/// BENCHMARKS.md). Build once per configuration (about 900 exact arm
/// solutions; 1.2 ms on a desktop) and keep: the tables take about 9.5 KiB.
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, axial_state};
/// use elastica_core::invert::{FrictionInverter, fused_with_friction, Observation, Readings};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let fast = FrictionInverter::new(&s);
/// let x = axial_state(&s, 8.0, 0.268)?;
/// let o = |v, sd| Some(Observation { value: v, sigma: sd });
/// let r = Readings { psi0_rad: o(x.psi0_rad + 2e-4, 1e-3), psie_rad: o(x.psie_rad, 1e-3), a_eq_m: o(0.268, 1e-4) };
/// let (f, exact) = (fast.fit(&r)?, fused_with_friction(&s, &r)?);
/// assert!((f.p2_n / exact.p2_n - 1.0).abs() < 1e-12);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionInverter {
    scale: Scale,
    /// sqrt(P1 / B) (1/m): u per metre of left arm.
    u_per_m: f64,
    left: LeftArm,
    /// `None` when it could not be built (every fit is then the exact one).
    right: Option<Right>,
}

impl FrictionInverter {
    /// Builds the tables for this scale. A table whose exact arm solutions
    /// fail (degenerate scales, such as a rod of 1e-200 m) is left out and
    /// every fit is then the exact one.
    pub fn new(s: &Scale) -> Self {
        let u_per_m = libm::sqrt(s.p1_n() / s.b_nm2());
        let u_total = s.lbar_m() * u_per_m;
        let left = if s.alpha_rad() == 0.0 {
            LeftArm::Flat
        } else if !(u_total.is_finite() && u_total > 1e-150) {
            LeftArm::Missing
        } else {
            Left::new(s, u_total).map_or(LeftArm::Missing, LeftArm::Table)
        };
        FrictionInverter {
            scale: *s,
            u_per_m,
            left,
            right: Right::new(s).ok(),
        }
    }

    /// Whether both tables were built (else [`FrictionInverter::fit`] is
    /// always the exact fit).
    pub fn has_tables(&self) -> bool {
        self.right.is_some() && self.left != LeftArm::Missing
    }

    /// The scale the tables were built for.
    pub fn scale(&self) -> &Scale {
        &self.scale
    }

    /// The fit; errors as [`fused_with_friction`].
    pub fn fit(&self, r: &Readings) -> Result<FrictionFit> {
        match self.from_tables(r) {
            Ok(Some(f)) => Ok(f),
            Ok(None) => fused_with_friction(&self.scale, r),
            Err(e) => Err(e),
        }
    }

    /// psi0 (rad), dpsi0/da (rad/m), d2psi0/da2 (rad/m^2) at length `a`.
    fn left_at(&self, a: f64) -> Option<(f64, f64, f64)> {
        match &self.left {
            LeftArm::Flat => Some((0.0, 0.0, 0.0)),
            LeftArm::Missing => None,
            LeftArm::Table(t) => {
                let p = t.at(a * self.u_per_m)?;
                let c = self.u_per_m;
                Some((p.psi0, p.d1 * c, p.d2 * c * c))
            }
        }
    }

    /// The fit from the tables alone: `Ok(None)` where they do not reach
    /// (psie below pi/2 or within 7e-10 rad of pi, u beyond the left
    /// table), where [`FrictionInverter::fit`] calls the exact fit.
    pub fn from_tables(&self, r: &Readings) -> Result<Option<FrictionFit>> {
        let s = &self.scale;
        let e = need(r.psie_rad, Quantity::Psie)?;
        let am = need(r.a_eq_m, Quantity::AEq)?;
        let l = match r.psi0_rad {
            Some(_) => Some(need(r.psi0_rad, Quantity::Psi0)?),
            None => None,
        };
        let psie = e.value;
        let lbar = s.lbar_m();
        // Readings far off the rod's travel are left to the exact fit.
        let on_travel = (0.0..=lbar).contains(&am.value);
        if !(psie >= FRAC_PI_2.max(s.alpha_rad()) && psie < PI && on_travel) {
            return Ok(None);
        }
        let t = PI - psie;
        let Some((h, dh)) = self.right.as_ref().and_then(|r| r.at(t)) else {
            return Ok(None);
        };
        let a_top = lbar * (1.0 - 1e-12);
        let wa = 1.0 / (am.sigma * am.sigma);
        // The sliding length: Newton on the left arm's half chi-square.
        let mut a = am.value.clamp(0.0, a_top);
        let mut iterations = 0u8;
        let Some(mut left) = self.left_at(a) else {
            return Ok(None);
        };
        if let Some(l) = l {
            let w0 = 1.0 / (l.sigma * l.sigma);
            let half_chi2 = |a: f64, p: f64| {
                0.5 * (wa * (am.value - a) * (am.value - a) + w0 * (l.value - p) * (l.value - p))
            };
            let mut phi = half_chi2(a, left.0);
            loop {
                iterations += 1;
                let (p, d1, d2) = left;
                let res = l.value - p;
                let grad = wa * (am.value - a) + w0 * res * d1;
                // Newton where the curvature is safely positive, else
                // Gauss-Newton; halved until the chi-square does not grow.
                let gn = wa + w0 * d1 * d1;
                let newton = gn - w0 * res * d2;
                let quadratic = newton > 1e-3 * gn;
                let mut step = grad / if quadratic { newton } else { gn };
                let mut accepted = None;
                for _ in 0..40 {
                    let next = (a + step).clamp(0.0, a_top);
                    let Some(p) = self.left_at(next) else {
                        return Ok(None);
                    };
                    let f = half_chi2(next, p.0);
                    // Steps below 1e-8 lbar are in Newton's quadratic regime,
                    // where chi-square differences are rounding and cannot
                    // rank them: taken as they are.
                    if f <= phi || (next - a).abs() <= 1e-8 * lbar {
                        accepted = Some((next, p, f));
                        break;
                    }
                    step *= 0.5;
                }
                let Some((next, p, f)) = accepted else { break };
                let moved = (next - a).abs();
                (a, left, phi) = (next, p, f);
                // After a Newton step of at most 1e-9 of the right arm the
                // error left is its square times a curvature scale: nil.
                let done = if quadratic { 1e-9 } else { 1e-14 };
                if moved <= done * (lbar - a) || iterations >= MAX_STEPS {
                    break;
                }
            }
        } else {
            iterations = 1;
        }
        // A fit at an end of the travel (an end stop) is the exact fit's.
        if a <= 0.0 || a >= a_top {
            return Ok(None);
        }
        let (psi0, dpsi0_da, _) = left;
        // The right arm at the fitted length: P2 = B d h^2 / (lbar - a)^2.
        let d = (psie - FRAC_PI_2) + s.comp_alpha;
        let arm = lbar - a;
        let p2 = s.b_nm2() * d * h * h / (arm * arm);
        // g = Lambda_R'/Lambda_R (per rad of psie) = 1/(2d) - h'/h.
        let g = 0.5 / d - dh / h;
        if !(p2.is_finite() && p2 > 0.0 && g.is_finite() && g > 0.0) {
            return Ok(None);
        }
        let dpsie_dp2 = 1.0 / (2.0 * p2 * g);
        let dpsie_da = -1.0 / (arm * g);
        // The Gauss-Newton normal matrix of (P2, a), as the exact fit forms it.
        let (j1, j2) = (dpsie_dp2 / e.sigma, dpsie_da / e.sigma);
        let mut h22 = j2 * j2 + wa;
        let mut chi2 = (am.value - a) * (am.value - a) * wa;
        if let Some(l) = l {
            let j = dpsi0_da / l.sigma;
            h22 += j * j;
            let res = (l.value - psi0) / l.sigma;
            chi2 += res * res;
        }
        let (h11, h12) = (j1 * j1, j1 * j2);
        let det = h11 * h22 - h12 * h12;
        if !(det.is_finite() && det > 0.0) {
            return Ok(None);
        }
        let (c11, c12, c22) = (h22 / det, -h12 / det, h11 / det);
        // dP2/dr_i = (c11 J1_i + c12 J2_i) / sigma_i.
        let mut k = (psie * (c11 * j1 + c12 * j2) / e.sigma).abs()
            + (am.value * (c12 / am.sigma) / am.sigma).abs();
        if let Some(l) = l {
            k += (l.value * c12 * dpsi0_da / (l.sigma * l.sigma)).abs();
        }
        // The held force and its gradient in (P2, a).
        let (sin_q, cos_q) = libm::sincos(psie - FRAC_PI_2);
        let (sin_psie, cos_psie) = (cos_q, -sin_q);
        let (sin0, cos0) = libm::sincos(psi0);
        let p1 = s.p1_n();
        let force = p1 * cos0 + p2 * cos_psie;
        let gp = cos_psie - p2 * sin_psie * dpsie_dp2;
        let ga = -p1 * sin0 * dpsi0_da - p2 * sin_psie * dpsie_da;
        let var_f = gp * gp * c11 + 2.0 * gp * ga * c12 + ga * ga * c22;
        let fit = FrictionFit {
            p2_n: p2,
            sigma_n: libm::sqrt(c11),
            friction_n: force,
            friction_sigma_n: libm::sqrt(var_f.max(0.0)),
            a_eq_m: a,
            chi2,
            dof: l.is_some() as u8,
            condition: k / p2,
            iterations,
        };
        let all = [
            fit.p2_n,
            fit.sigma_n,
            fit.friction_n,
            fit.friction_sigma_n,
            fit.chi2,
            fit.condition,
        ];
        Ok(all.iter().all(|v| v.is_finite()).then_some(fit))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// Worst |psi0 error| (rad) of the left table and worst relative error of
    /// h on a fine grid between the nodes.
    fn table_errors(s: &Scale) -> (f64, f64) {
        let inv = FrictionInverter::new(s);
        let mut worst_l = 0.0f64;
        if let LeftArm::Table(left) = &inv.left {
            for i in 0..=4000 {
                let u = left.u_hi * i as f64 / 4000.0;
                let exact = solve_left_arm(s, u).unwrap().psi0;
                let got = left.at(u).unwrap().psi0;
                worst_l = worst_l.max((got - exact).abs());
            }
        }
        let mut worst_r = 0.0f64;
        for i in 0..=4000 {
            let t = FRAC_PI_2 * libm::pow(2.0, -31.0 * i as f64 / 4000.0);
            let d = (FRAC_PI_2 - t) + s.comp_alpha;
            let exact = right_at(s, Side::Far, t).arm.length() / libm::sqrt(d);
            let (got, _) = inv.right.as_ref().unwrap().at(t).unwrap();
            worst_r = worst_r.max((got / exact - 1.0).abs());
        }
        (worst_l, worst_r)
    }

    #[test]
    fn tables_reproduce_the_exact_arms() {
        for &(alpha_deg, group) in &[
            (30.0, 0.4),
            (58.2, 1.1e-3),
            (90.0, 1e-3),
            (1e-4, 1e-3),
            (89.0, 10.0),
            (5.0, 0.01),
        ] {
            let (p1, lbar) = (0.1, 0.05);
            let s = Scale::new(
                f64::to_radians(alpha_deg),
                p1,
                group * p1 * lbar * lbar,
                lbar,
                0.1,
            )
            .unwrap();
            let (l, r) = table_errors(&s);
            std::eprintln!("alpha {alpha_deg} group {group}: left {l:e} rad, right {r:e}");
            assert!(
                l < 1e-11 && r < 1e-14,
                "alpha {alpha_deg} group {group}: left {l:e} rad, right {r:e}"
            );
        }
    }
}

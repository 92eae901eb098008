//! The friction-aware fit: P2 and the force the sleeve holds, from the
//! right-tip angle and the sliding length (and the left-tip angle when
//! read).
//!
//! Why: the frictionless equilibrium is unstable (see
//! [`crate::axial_state`]), so a real rod rests where static friction holds
//! the axial force `F(a) = P1 cos psi0 + P2 cos psie`, not at the root of
//! the balance. Friction leaves each arm's own equation intact, so the
//! model here is the two arms at a free sliding length `a`:
//! `psi0 = psi0(a)` (left arm, P1 known) and `psie = psie(a, P2)` (right
//! arm), with unknowns `(P2, a)`. Weighted least squares over
//! (psi0, psie, a_eq) by Gauss-Newton; the friction force is then
//! `F(a, P2)` with its standard deviation from the fit's covariance.
//! With two readings (psie, a_eq) the fit is exact (mode 3 plus the left
//! arm's prediction); the third reading gives one degree of freedom of
//! chi-square.

use super::fused::{Observation, Readings};
use super::right_arm::{check_psie, right_arm};
use crate::axial::axial_state;
use crate::error::{Error, Quantity, Result};
use crate::params::Scale;

/// Result of [`fused_with_friction`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionFit {
    /// Weight P2 (N).
    pub p2_n: f64,
    /// Its standard deviation (N).
    pub sigma_n: f64,
    /// Axial force the sleeve holds, positive toward a longer left arm (N):
    /// the friction needed to keep the rod where it is.
    pub friction_n: f64,
    /// Its standard deviation (N).
    pub friction_sigma_n: f64,
    /// Fitted sliding length (m).
    pub a_eq_m: f64,
    /// Chi-square of the residuals.
    pub chi2: f64,
    /// Degrees of freedom (readings - 2).
    pub dof: u8,
    /// Relative condition number of P2 with respect to the readings.
    pub condition: f64,
    /// Gauss-Newton iterations used.
    pub iterations: u8,
    /// How P2 moves with each reading (the linearised estimator's
    /// weights): `sigma_n` is the root sum of squares of each slope times
    /// its reading's sigma, so that any part of the readings' sigmas (their
    /// noise alone, say) can be carried to P2 the same way.
    pub slopes: Slopes,
}

/// dP2/d(reading) of a fit at its solution: zero for a reading the fit
/// did not use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Slopes {
    /// dP2/dpsie (N/rad).
    pub psie_n_per_rad: f64,
    /// dP2/da_eq, the measured sliding length (N/m).
    pub a_eq_n_per_m: f64,
    /// dP2/dpsi0 (N/rad).
    pub psi0_n_per_rad: f64,
}

impl Slopes {
    /// The standard deviation of P2 (N) from readings of these standard
    /// deviations (rad, m, rad), taken as independent.
    pub fn sigma_n(&self, psie_rad: f64, a_eq_m: f64, psi0_rad: f64) -> f64 {
        let (e, a, l) = (
            self.psie_n_per_rad * psie_rad,
            self.a_eq_n_per_m * a_eq_m,
            self.psi0_n_per_rad * psi0_rad,
        );
        libm::sqrt(e * e + a * a + l * l)
    }
}

impl FrictionFit {
    /// Whether every value is finite (a fit is returned only then).
    pub(super) fn is_finite(&self) -> bool {
        [
            self.p2_n,
            self.sigma_n,
            self.friction_n,
            self.friction_sigma_n,
            self.a_eq_m,
            self.chi2,
            self.condition,
        ]
        .iter()
        .all(|v| v.is_finite())
            && [
                self.slopes.psie_n_per_rad,
                self.slopes.a_eq_n_per_m,
                self.slopes.psi0_n_per_rad,
            ]
            .iter()
            .all(|v| v.is_finite())
    }
}

/// The inverse `(c11, c12, c22)` of the symmetric 2x2 normal matrix
/// `[h11, h12, h22]`, formed in the scale of its diagonal (`h_ij /
/// sqrt(h_ii h_jj)`), so that readings with tiny sigmas (weights near
/// 1e155) do not overflow the determinant; `None` when it is singular or
/// not finite.
pub(super) fn inverse_2x2([h11, h12, h22]: [f64; 3]) -> Option<(f64, f64, f64)> {
    let (s1, s2) = (libm::sqrt(h11), libm::sqrt(h22));
    if !(s1 > 0.0 && s2 > 0.0 && s1.is_finite() && s2.is_finite()) {
        return None;
    }
    let r = (h12 / s1) / s2;
    let q = 1.0 - r * r;
    if !(q > 0.0 && q.is_finite()) {
        return None;
    }
    let c11 = (1.0 / s1) / s1 / q;
    let c22 = (1.0 / s2) / s2 / q;
    let c12 = -((r / s1) / s2) / q;
    [c11, c12, c22]
        .iter()
        .all(|c| c.is_finite())
        .then_some((c11, c12, c22))
}

pub(super) fn need(o: Option<Observation>, q: Quantity) -> Result<Observation> {
    o.ok_or(Error::NoReadings)?.check(q)
}

/// Friction-aware fit of P2 and the held axial force. Needs the right-tip
/// angle and the sliding length; uses the left-tip angle when given.
/// Errors: [`Error::NoReadings`] without psie or a_eq, invalid values, and
/// the errors of mode 3 for the starting point.
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, axial_state};
/// use elastica_core::invert::{fused_with_friction, Observation, Readings};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// // The rod held by friction 1 cm off its equilibrium under 8 N:
/// let x = axial_state(&s, 8.0, 0.268)?;
/// let o = |v, sd| Some(Observation { value: v, sigma: sd });
/// let r = Readings { psi0_rad: o(x.psi0_rad, 1e-3), psie_rad: o(x.psie_rad, 1e-3), a_eq_m: o(0.268, 1e-4) };
/// let f = fused_with_friction(&s, &r)?;
/// assert!((f.p2_n - 8.0).abs() < 1e-9 && (f.friction_n - x.force_n).abs() < 1e-9);
/// # Ok(())
/// # }
/// ```
pub fn fused_with_friction(s: &Scale, r: &Readings) -> Result<FrictionFit> {
    let e = need(r.psie_rad, Quantity::Psie)?;
    let a = need(r.a_eq_m, Quantity::AEq)?;
    let l = match r.psi0_rad {
        Some(_) => Some(need(r.psi0_rad, Quantity::Psi0)?),
        None => None,
    };
    let n = 2 + l.is_some() as u8;
    let lbar = s.lbar_m();
    // Start: mode 3 at the measured readings, a as measured.
    let mut a_fit = crate::clamp(a.value, 0.0, lbar * (1.0 - 1e-12));
    let psie = check_psie(s, e.value)?;
    let mut p2 = right_arm(s, a_fit, psie)?.value;
    let mut iterations = 0u8;
    let mut last_chi2 = f64::INFINITY;
    let (mut h, mut st) = (([0.0; 3]), axial_state(s, p2, a_fit)?);
    for _ in 0..50 {
        iterations += 1;
        st = axial_state(s, p2, a_fit)?;
        // Residuals r_i/sigma_i and Jacobian rows d(pred_i)/d(P2, a)/sigma_i.
        let mut rows: [(f64, f64, f64); 3] = [(0.0, 0.0, 0.0); 3];
        rows[0] = (
            (e.value - st.psie_rad) / e.sigma,
            st.dpsie_dp2 / e.sigma,
            st.dpsie_da / e.sigma,
        );
        rows[1] = ((a.value - a_fit) / a.sigma, 0.0, 1.0 / a.sigma);
        if let Some(l) = l {
            rows[2] = (
                (l.value - st.psi0_rad) / l.sigma,
                0.0,
                st.dpsi0_da / l.sigma,
            );
        }
        let (mut h11, mut h12, mut h22, mut g1, mut g2, mut chi2) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (res, j1, j2) in rows {
            h11 += j1 * j1;
            h12 += j1 * j2;
            h22 += j2 * j2;
            g1 += j1 * res;
            g2 += j2 * res;
            chi2 += res * res;
        }
        h = [h11, h12, h22];
        let Some((c11, c12, c22)) = inverse_2x2(h) else {
            return Err(Error::Indeterminate);
        };
        let d_p2 = c11 * g1 + c12 * g2;
        let d_a = c12 * g1 + c22 * g2;
        let next_p2 = (p2 + d_p2).max(0.5 * p2);
        let next_a = crate::clamp(a_fit + d_a, 0.0, lbar * (1.0 - 1e-12));
        let small = (next_p2 - p2).abs() <= 4.0 * f64::EPSILON * p2
            && (next_a - a_fit).abs() <= 4.0 * f64::EPSILON * lbar;
        p2 = next_p2;
        a_fit = next_a;
        if small || chi2 == 0.0 || (chi2 >= last_chi2 && (d_p2.abs() < 1e-12 * p2)) {
            break;
        }
        last_chi2 = chi2;
    }
    st = axial_state(s, p2, a_fit).unwrap_or(st);
    let sq = |x: f64| x * x;
    let mut chi2 = sq((e.value - st.psie_rad) / e.sigma) + sq((a.value - a_fit) / a.sigma);
    if let Some(l) = l {
        chi2 += sq((l.value - st.psi0_rad) / l.sigma);
    }
    // dP2/dr_i = (c11 J1_i + c12 J2_i) / sigma_i for the linearised
    // estimator, with the Jacobian at the solution.
    let jac = [
        (
            e.value,
            st.dpsie_dp2 / e.sigma,
            st.dpsie_da / e.sigma,
            e.sigma,
        ),
        (a.value, 0.0, 1.0 / a.sigma, a.sigma),
        l.map_or((0.0, 0.0, 0.0, 1.0), |l| {
            (l.value, 0.0, st.dpsi0_da / l.sigma, l.sigma)
        }),
    ];
    // Covariance = H^{-1} at the solution (the last iteration's H is
    // that of the point before); sigma_F from the gradient of F(P2, a).
    let used = if l.is_some() { 3 } else { 2 };
    let h_end = jac[..used]
        .iter()
        .fold([0.0; 3], |[h11, h12, h22], (_, j1, j2, _)| {
            [h11 + j1 * j1, h12 + j1 * j2, h22 + j2 * j2]
        });
    let (c11, c12, c22) = inverse_2x2(h_end)
        .or_else(|| inverse_2x2(h))
        .ok_or(Error::Indeterminate)?;
    let k: f64 = jac
        .iter()
        .map(|(v, j1, j2, sd)| (v * (c11 * j1 + c12 * j2) / sd).abs())
        .sum();
    let slope = |(_, j1, j2, sd): (f64, f64, f64, f64)| (c11 * j1 + c12 * j2) / sd;
    let slopes = Slopes {
        psie_n_per_rad: slope(jac[0]),
        a_eq_n_per_m: slope(jac[1]),
        psi0_n_per_rad: if l.is_some() { slope(jac[2]) } else { 0.0 },
    };
    let (gp, ga) = (st.dforce_dp2, st.stiffness_n_per_m);
    let var_f = gp * gp * c11 + 2.0 * gp * ga * c12 + ga * ga * c22;
    let fit = FrictionFit {
        p2_n: p2,
        // The slopes' own sigma: sqrt(c11) where H inverts cleanly, and
        // the one consistent with the slopes where it barely does.
        sigma_n: slopes.sigma_n(e.sigma, a.sigma, l.map_or(0.0, |l| l.sigma)),
        friction_n: st.force_n,
        friction_sigma_n: libm::sqrt(var_f.max(0.0)),
        a_eq_m: a_fit,
        chi2,
        dof: n - 2,
        condition: k / p2,
        iterations,
        slopes,
    };
    if fit.is_finite() {
        Ok(fit)
    } else {
        Err(Error::NoConvergence)
    }
}

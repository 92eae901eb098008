//! The fused estimate: weighted least squares of P2 over any subset of the
//! three readings (psi0, psie, a_eq) with their standard deviations.
//!
//! Model: the frictionless equilibrium `f(P2) = (psi0, psie, a_eq)` of the
//! forward model. The estimate minimises
//! `chi2(P2) = sum_i ((r_i - f_i(P2)) / sigma_i)^2` by Gauss-Newton with a
//! step-halving line search, started from mode 2 (or mode 1) and kept
//! inside the measuring range. Its standard deviation is the Cramer-Rao
//! bound of the linearised model, `1 / sqrt(sum_i (f_i'/sigma_i)^2)`.
//! `chi2` at the minimum has `n - 1` degrees of freedom; a large value says
//! the readings disagree with the frictionless model (friction, a faulty
//! sensor, wrong parameters).
//!
//! Friction: sleeve friction breaks only the axial balance (213). With both
//! angles measured, its residual `F = P1 cos psi0 + P2 cos psie` (N) is
//! the axial force the sleeve exerts on the rod, positive toward the right
//! arm (the direction that shortens a_eq), evaluated at the readings and the
//! fused P2.

use super::angles::angles;
use super::length::length_p2;
use crate::error::{Error, Problem, Quantity, Result};
use crate::forward::{Equilibrium, derivatives, equilibrium};
use crate::params::Scale;
use crate::range::p2_min;

/// One reading with its standard deviation (same unit, > 0).
///
/// Every fit checks its observations with [`Observation::check`], once:
/// a finite value, a finite positive sigma. A struct literal is accepted
/// as it is and checked there; [`Observation::new`] checks at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The measured value (rad or m).
    pub value: f64,
    /// Its standard deviation (rad or m), > 0.
    pub sigma: f64,
}

impl Observation {
    /// A reading of quantity `q` (which names it in the error) with its
    /// standard deviation, checked.
    pub fn new(value: f64, sigma: f64, q: Quantity) -> Result<Observation> {
        Observation { value, sigma }.check(q)
    }

    /// The observation if its value is finite and its sigma finite and
    /// positive; else the error naming `q` (or the sigma).
    pub fn check(self, q: Quantity) -> Result<Observation> {
        if !self.value.is_finite() {
            return Err(Error::invalid(q, Problem::NotFinite));
        }
        if !self.sigma.is_finite() {
            return Err(Error::invalid(Quantity::Sigma, Problem::NotFinite));
        }
        if self.sigma <= 0.0 {
            return Err(Error::invalid(Quantity::Sigma, Problem::NotPositive));
        }
        Ok(self)
    }
}

/// Any subset of the three readings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Readings {
    /// Left-tip angle psi0 (rad).
    pub psi0_rad: Option<Observation>,
    /// Right-tip angle psie (rad).
    pub psie_rad: Option<Observation>,
    /// Sliding length a_eq (m).
    pub a_eq_m: Option<Observation>,
}

/// Result of [`fused`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fused {
    /// Estimated weight P2 (N).
    pub p2_n: f64,
    /// Its standard deviation (N), the Cramer-Rao bound.
    pub sigma_n: f64,
    /// Axial-balance residual = friction force estimate (N), when both
    /// angles were read.
    pub friction_n: Option<f64>,
    /// Standard deviation of the friction estimate (N).
    pub friction_sigma_n: Option<f64>,
    /// Chi-square of the residuals at the estimate.
    pub chi2: f64,
    /// Degrees of freedom of chi2 (readings - 1).
    pub dof: u8,
    /// Relative condition number of P2 with respect to the readings.
    pub condition: f64,
    /// Gauss-Newton iterations used.
    pub iterations: u8,
    /// The model equilibrium at the estimate.
    pub equilibrium: Equilibrium,
}

/// Residual vector entries (r_i - f_i)/sigma_i and Jacobian f_i'/sigma_i.
struct Lin {
    chi2: f64,
    grad: f64,
    hess: f64,
    eq: Equilibrium,
    jac: [f64; 3],
}

const MAX_ITER: u8 = 60;

fn check(o: Option<Observation>, q: Quantity) -> Result<Option<Observation>> {
    o.map(|o| o.check(q)).transpose()
}

fn linearise(s: &Scale, obs: &[Option<Observation>; 3], p2: f64) -> Result<Lin> {
    let eq = equilibrium(s, p2)?;
    let d = derivatives(s, &eq);
    let pred = [eq.psi0_rad, eq.psie_rad, eq.a_eq_m];
    let slope = [d.dpsi0_dp2, d.dpsie_dp2, d.da_dp2];
    let mut lin = Lin {
        chi2: 0.0,
        grad: 0.0,
        hess: 0.0,
        eq,
        jac: [0.0; 3],
    };
    for i in 0..3 {
        if let Some(o) = obs[i] {
            let r = (o.value - pred[i]) / o.sigma;
            let j = slope[i] / o.sigma;
            lin.chi2 += r * r;
            lin.grad += j * r;
            lin.hess += j * j;
            lin.jac[i] = j;
        }
    }
    Ok(lin)
}

/// Fused weighted least-squares estimate of P2 from any subset of the
/// readings. Errors: [`Error::NoReadings`], invalid values or sigmas,
/// [`Error::BelowRange`] when the best fit lies below the minimum
/// measurable weight, [`Error::OverRange`] when it runs off to infinity,
/// [`Error::Indeterminate`] when a single angle reading fits no weight
/// exactly (one angle need not determine P2: on flexible rods psie(P2)
/// turns near the bottom of the range).
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, equilibrium};
/// use elastica_core::invert::{fused, Observation, Readings};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let e = equilibrium(&s, 8.0)?;
/// let r = Readings {
///     psi0_rad: Some(Observation { value: e.psi0_rad, sigma: 1e-3 }),
///     psie_rad: Some(Observation { value: e.psie_rad, sigma: 1e-3 }),
///     a_eq_m: Some(Observation { value: e.a_eq_m, sigma: 1e-4 }),
/// };
/// let f = fused(&s, &r)?;
/// assert!((f.p2_n - 8.0).abs() < 1e-11 && f.chi2 < 1e-20);
/// assert!(f.friction_n.is_some_and(|x| x.abs() < 1e-12));
/// # Ok(())
/// # }
/// ```
pub fn fused(s: &Scale, readings: &Readings) -> Result<Fused> {
    // No reading is known better than its own double rounding: a sigma
    // below 2 eps |value| is taken at that floor (else the fit's rounding
    // alone would be thousands of sigmas). The value counts only up to the
    // quantity's physical size (pi, lbar), so that a reading far off the
    // rod stays far off it.
    let floor = |o: Option<Observation>, size: f64| {
        o.map(|o| Observation {
            value: o.value,
            sigma: if o.sigma.is_finite() && o.sigma > 0.0 {
                o.sigma.max(2.0 * f64::EPSILON * o.value.abs().min(size))
            } else {
                o.sigma
            },
        })
    };
    let readings = &Readings {
        psi0_rad: floor(readings.psi0_rad, core::f64::consts::PI),
        psie_rad: floor(readings.psie_rad, core::f64::consts::PI),
        a_eq_m: floor(readings.a_eq_m, s.lbar_m()),
    };
    // Sigmas so small (or large) that their weights 1/sigma^2 overflow
    // (underflow): the fit in sigmas divided by the smallest one, which
    // has the same minimum, and its sigmas and chi-square scaled back.
    let c = sigma_scale(readings);
    if c != 1.0 {
        let scaled = |o: Option<Observation>| {
            o.map(|o| Observation {
                value: o.value,
                sigma: o.sigma / c,
            })
        };
        let f = fused_unscaled(
            s,
            &Readings {
                psi0_rad: scaled(readings.psi0_rad),
                psie_rad: scaled(readings.psie_rad),
                a_eq_m: scaled(readings.a_eq_m),
            },
        )?;
        let f = Fused {
            sigma_n: f.sigma_n * c,
            friction_sigma_n: f.friction_sigma_n.map(|x| x * c),
            chi2: f.chi2 / c / c,
            ..f
        };
        // Sigmas so large that the weight's own overflows: the readings
        // do not determine it.
        let finite = f.sigma_n.is_finite() && f.friction_sigma_n.is_none_or(f64::is_finite);
        return if finite {
            Ok(f)
        } else {
            Err(Error::Indeterminate)
        };
    }
    fused_unscaled(s, readings)
}

/// The factor the sigmas are divided by in [`fused`]: 1 while every
/// valid sigma lies within 1e-100 to 1e100, else the smallest valid one
/// (invalid ones are left for [`Observation::check`] to refuse).
fn sigma_scale(r: &Readings) -> f64 {
    let smallest = [r.psi0_rad, r.psie_rad, r.a_eq_m]
        .iter()
        .flatten()
        .map(|o| o.sigma)
        .filter(|s| s.is_finite() && *s > 0.0)
        .fold(f64::INFINITY, f64::min);
    if smallest.is_finite() && !(1e-100..=1e100).contains(&smallest) {
        smallest
    } else {
        1.0
    }
}

fn fused_unscaled(s: &Scale, readings: &Readings) -> Result<Fused> {
    let obs = [
        check(readings.psi0_rad, Quantity::Psi0)?,
        check(readings.psie_rad, Quantity::Psie)?,
        check(readings.a_eq_m, Quantity::AEq)?,
    ];
    let n = obs.iter().filter(|o| o.is_some()).count() as u8;
    if n == 0 {
        return Err(Error::NoReadings);
    }
    let p1 = s.p1_n();
    let floor = p2_min(s)?.unwrap_or(0.0);
    // Lowest weight the iteration may try: just inside the range.
    let lowest = if floor > 0.0 {
        floor * (1.0 + 1e-12)
    } else {
        p1 * 1e-9
    };
    let first = gauss_newton(s, &obs, start(s, &obs).max(lowest), lowest);
    let single_angle = n == 1 && obs[2].is_none();
    let fitted = match first {
        // Accept a fit as good as the noise allows (chi2 about dof = n - 1,
        // and an exact fit for a single reading).
        Ok(r) if r.1.chi2 <= 4.0 * (n - 1) as f64 + 1e-6 => Ok(r),
        // A poor start (readings far outside the model, or a single angle
        // whose curve turns) can end at the range boundary or at a local
        // minimum: restart from the grid's local minima and keep the best.
        _ => match multistart(s, &obs, floor, lowest) {
            Ok(r) if first.as_ref().is_ok_and(|f| r.1.chi2 < f.1.chi2) || first.is_err() => Ok(r),
            _ => first,
        },
    };
    // One angle alone need not determine P2 (psie(P2) and psi0(P2) turn
    // near the bottom of the range of flexible rods): a failed or inexact
    // single-angle fit says so rather than guessing a reason.
    let (p, lin, iterations) = match fitted {
        Ok(r) if single_angle && r.1.chi2 > 1e-6 => return Err(Error::Indeterminate),
        Err(_) if single_angle => return Err(Error::Indeterminate),
        other => other?,
    };
    finish(s, &obs, n, p, lin, iterations)
}

/// Gauss-Newton with step halving from `p`, kept at or above `lowest`.
fn gauss_newton(
    s: &Scale,
    obs: &[Option<Observation>; 3],
    mut p: f64,
    lowest: f64,
) -> Result<(f64, Lin, u8)> {
    let p1 = s.p1_n();
    let mut lin = linearise(s, obs, p)?;
    let mut iterations = 0;
    while iterations < MAX_ITER {
        iterations += 1;
        if lin.hess.is_nan() || lin.hess <= 0.0 || !lin.hess.is_finite() {
            return Err(Error::NoConvergence);
        }
        let step = lin.grad / lin.hess;
        // Below the range only once the iteration stands on its bound and
        // still points down: a start within rounding of the bound (a
        // reading 1e-10 above the minimum weight) is not below it.
        if step < 0.0 && p <= lowest {
            return Err(Error::BelowRange);
        }
        // A step below 1e-8 P2 is in Gauss-Newton's quadratic regime: take it
        // as it is, since chi2 there is at rounding level and cannot rank it.
        if step.abs() <= 1e-8 * p && p + step >= lowest {
            let cand = p + step;
            lin = linearise(s, obs, cand)?;
            let moved = (cand - p).abs();
            p = cand;
            if moved <= 4.0 * f64::EPSILON * p {
                break;
            }
            continue;
        }
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let mut cand = p + t * step;
            if cand < lowest {
                cand = lowest;
            }
            if let Ok(l) = linearise(s, obs, cand) {
                if l.chi2 <= lin.chi2 {
                    accepted = Some((cand, l));
                    break;
                }
            }
            t *= 0.5;
        }
        let Some((cand, l)) = accepted else { break };
        let moved = (cand - p).abs();
        p = cand;
        lin = l;
        if p > 1e15 * p1 {
            return Err(Error::OverRange);
        }
        if moved <= 4.0 * f64::EPSILON * p {
            break;
        }
    }
    Ok((p, lin, iterations))
}

/// Restarts Gauss-Newton from the (at most four) lowest local minima of
/// chi2 on a grid that is geometric in the distance to the bottom of the
/// range (so the structure just above the minimum weight is resolved), and
/// keeps the best result.
fn multistart(
    s: &Scale,
    obs: &[Option<Observation>; 3],
    floor: f64,
    lowest: f64,
) -> Result<(f64, Lin, u8)> {
    const GEOMETRIC: usize = 160;
    const AROUND_P1: usize = 24;
    const N: usize = GEOMETRIC + AROUND_P1;
    let mut grid = [0.0; N];
    for (i, g) in grid.iter_mut().take(GEOMETRIC).enumerate() {
        let x = libm::pow(10.0, -12.0 + 18.0 * i as f64 / (GEOMETRIC - 1) as f64);
        *g = if floor > 0.0 {
            floor * (1.0 + x)
        } else {
            s.p1_n() * x * 1e3
        };
    }
    // P2 = P1 is where the left tip reaches the vertical; for flexible rods
    // the readings change sharply across it, so sample it closely.
    for j in 0..AROUND_P1 / 2 {
        let d = libm::pow(10.0, -(j as f64) - 1.0);
        grid[GEOMETRIC + 2 * j] = s.p1_n() * (1.0 - d);
        grid[GEOMETRIC + 2 * j + 1] = s.p1_n() * (1.0 + d);
    }
    for g in grid.iter_mut() {
        *g = g.max(lowest);
    }
    grid.sort_unstable_by(f64::total_cmp);
    let at = |i: usize| grid[i];
    let mut chi = [f64::INFINITY; N];
    for (i, c) in chi.iter_mut().enumerate() {
        if let Ok(l) = linearise(s, obs, at(i)) {
            *c = l.chi2;
        }
    }
    let mut minima = [(f64::INFINITY, 0usize); 4];
    for i in 0..N {
        let left = if i == 0 { f64::INFINITY } else { chi[i - 1] };
        let right = if i + 1 == N {
            f64::INFINITY
        } else {
            chi[i + 1]
        };
        if chi[i] <= left && chi[i] <= right && chi[i] < minima[3].0 {
            minima[3] = (chi[i], i);
            minima.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    let mut best: Option<(f64, Lin, u8)> = None;
    for &(_, i) in minima.iter().filter(|m| m.0.is_finite()) {
        if let Ok(r) = gauss_newton(s, obs, at(i), lowest) {
            if best.as_ref().is_none_or(|b| r.1.chi2 < b.1.chi2) {
                best = Some(r);
            }
        }
    }
    best.ok_or(Error::BelowRange)
}

fn finish(
    s: &Scale,
    obs: &[Option<Observation>; 3],
    n: u8,
    p: f64,
    lin: Lin,
    iterations: u8,
) -> Result<Fused> {
    let p1 = s.p1_n();
    let sigma = 1.0 / libm::sqrt(lin.hess);
    if !(p.is_finite() && sigma.is_finite()) {
        return Err(Error::NoConvergence);
    }
    let mut k = 0.0;
    for (o, j) in obs.iter().zip(lin.jac) {
        if let Some(o) = o {
            // dP2/dr_i = (J_i / sigma_i) / H.
            k += (o.value * j / o.sigma / lin.hess).abs();
        }
    }
    let (friction, friction_sigma) = match (obs[0], obs[1]) {
        (Some(a), Some(b)) => {
            let f = p1 * libm::cos(a.value) + p * libm::cos(b.value);
            let t0 = p1 * libm::sin(a.value) * a.sigma;
            let t1 = p * libm::sin(b.value) * b.sigma;
            let t2 = libm::cos(b.value) * sigma;
            (Some(f), Some(libm::sqrt(t0 * t0 + t1 * t1 + t2 * t2)))
        }
        _ => (None, None),
    };
    Ok(Fused {
        p2_n: p,
        sigma_n: sigma,
        friction_n: friction,
        friction_sigma_n: friction_sigma,
        chi2: lin.chi2,
        dof: n - 1,
        condition: k / p,
        iterations,
        equilibrium: lin.eq,
    })
}

/// A starting weight from the single modes, or a rough guess.
fn start(s: &Scale, obs: &[Option<Observation>; 3]) -> f64 {
    let p1 = s.p1_n();
    if let Some(a) = obs[2] {
        let lbar = s.lbar_m();
        let a = crate::clamp(a.value, 1e-12 * lbar, lbar * (1.0 - 1e-9));
        if let Ok(p) = length_p2(s, a) {
            return p;
        }
    }
    if let (Some(a), Some(b)) = (obs[0], obs[1]) {
        if let Ok(e) = angles(p1, crate::clamp(a.value, 0.0, s.alpha_rad()), b.value) {
            return e.value;
        }
    }
    if let Some(b) = obs[1] {
        let c = libm::cos(b.value);
        if c < 0.0 {
            return p1 * libm::cos(0.5 * s.alpha_rad()) / -c;
        }
    }
    2.0 * p1
}

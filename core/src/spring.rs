//! A scale with a centring spring on the rod: the spring pulls the rod
//! back toward its rest length with `-k (a - a_rest)`, so the axial
//! balance (213) becomes `F(a, P2) = k (a - a_rest)` with F the arms' net
//! force ([`crate::axial_state`]). A spring stiffer than dF/da makes that
//! balance stable (`crate::design`), and the modes that rest on the axial
//! balance, 1 (the angles) and 2 (the sliding length), and the fused fit
//! stay usable on such a build through this module. The right-arm mode and
//! the friction-aware fit do not use the balance and need no change.
//!
//! The equilibrium is found on core's exact arms: the root in a of
//! `G(a) = F(a, P2) - k (a - a_rest)` where G falls (the stable one); its
//! derivatives by implicit differentiation, `da/dP2 = (dF/dP2) / (k -
//! dF/da)`.

use crate::axial::{AxialState, axial_state};
use crate::error::{Error, Quantity, Result, positive, within};
use crate::invert::{Observation, Readings};
use crate::params::Scale;
use crate::roots::brent;
use core::f64::consts::{FRAC_PI_2, PI};

/// A scale with a centring spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringScale {
    scale: Scale,
    k: f64,
    rest: f64,
}

/// The equilibrium of a spring-stabilised rod under a weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringEquilibrium {
    /// The weight P2 (N).
    pub p2_n: f64,
    /// The sliding length a_eq where `F = k (a - a_rest)` (m).
    pub a_eq_m: f64,
    /// Left-tip angle there (rad).
    pub psi0_rad: f64,
    /// Right-tip angle there (rad).
    pub psie_rad: f64,
    /// d psi0 / d P2 (rad/N).
    pub dpsi0_dp2: f64,
    /// d psie / d P2 (rad/N).
    pub dpsie_dp2: f64,
    /// d a_eq / d P2 (m/N): the sensitivity, negative for a stable spring.
    pub da_dp2: f64,
    /// The net sliding stiffness there, dF/da - k (N/m): negative, stable.
    pub stiffness_n_per_m: f64,
}

/// The result of [`SpringScale::fused`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringFused {
    /// Estimated weight P2 (N).
    pub p2_n: f64,
    /// Its standard deviation (N), the Cramer-Rao bound.
    pub sigma_n: f64,
    /// Chi-square of the residuals at the estimate.
    pub chi2: f64,
    /// Degrees of freedom (readings - 1).
    pub dof: u8,
    /// The model equilibrium at the estimate.
    pub equilibrium: SpringEquilibrium,
}

impl SpringScale {
    /// `scale` with a spring of stiffness `k_n_per_m` (N/m, > 0) resting at
    /// `rest_m` (m, on the rod: 0 to lbar).
    pub fn new(scale: Scale, k_n_per_m: f64, rest_m: f64) -> Result<SpringScale> {
        let k = positive(k_n_per_m, Quantity::Spring)?;
        let rest = within(rest_m, 0.0, scale.lbar_m(), Quantity::AEq)?;
        Ok(SpringScale { scale, k, rest })
    }

    /// The scale without its spring.
    pub fn scale(&self) -> &Scale {
        &self.scale
    }

    /// The net force on the rod, arms and spring (N), with the arms' state.
    fn net(&self, p2: f64, a: f64) -> Result<(f64, AxialState)> {
        let x = axial_state(&self.scale, p2, a)?;
        Ok((x.force_n - self.k * (a - self.rest), x))
    }

    /// The stable equilibrium under `p2_n` (N): the root of the net force
    /// where it falls with a, nearest the spring's rest length. Errors:
    /// invalid P2; [`Error::BelowRange`] / [`Error::OverRange`] when the
    /// spring balance lies at an end of the travel (the rod on a stop);
    /// [`Error::NoConvergence`] when the spring is too soft to hold the rod
    /// anywhere near its rest.
    pub fn equilibrium(&self, p2_n: f64) -> Result<SpringEquilibrium> {
        self.equilibrium_near(p2_n, self.rest)
    }

    /// As [`SpringScale::equilibrium`], the stable balance nearest the
    /// length `near_m` (m) instead of the rest length: where a spring can
    /// hold the rod stably at two lengths under one weight, the one the
    /// rod is read at.
    pub fn equilibrium_near(&self, p2_n: f64, near_m: f64) -> Result<SpringEquilibrium> {
        let p2 = positive(p2_n, Quantity::P2)?;
        let lbar = self.scale.lbar_m();
        let (lo, hi) = (lbar * 1e-9, lbar * (1.0 - 1e-9));
        let g = |a: f64| self.net(p2, a).map(|(f, _)| f);
        // Walk out from `near` to where G changes sign from positive
        // (below) to negative (above): the stable root.
        let near = if near_m.is_finite() {
            near_m
        } else {
            self.rest
        };
        let a0 = crate::clamp(near, lo, hi);
        let g0 = g(a0)?;
        let mut step = 1e-3 * lbar;
        let bracket = loop {
            let (a_lo, a_hi) = if g0 > 0.0 {
                (a0, (a0 + step).min(hi))
            } else {
                ((a0 - step).max(lo), a0)
            };
            let (g_lo, g_hi) = (g(a_lo)?, g(a_hi)?);
            if g_lo >= 0.0 && g_hi <= 0.0 {
                break (a_lo, a_hi, g_lo, g_hi);
            }
            if a_hi >= hi && g_hi > 0.0 {
                return Err(Error::OverRange);
            }
            if a_lo <= lo && g_lo < 0.0 {
                return Err(Error::BelowRange);
            }
            if step > 2.0 * lbar {
                return Err(Error::NoConvergence);
            }
            step *= 2.0;
        };
        let (a_lo, a_hi, g_lo, g_hi) = bracket;
        let a = brent(|a| g(a).unwrap_or(f64::NAN), a_lo, a_hi, g_lo, g_hi, 1e-15)?;
        self.at(p2, a)
    }

    /// The equilibrium state and its derivatives at `(p2, a)` (a balance).
    fn at(&self, p2: f64, a: f64) -> Result<SpringEquilibrium> {
        let (_, x) = self.net(p2, a)?;
        let net_stiffness = x.stiffness_n_per_m - self.k;
        let da = -x.dforce_dp2 / net_stiffness;
        let e = SpringEquilibrium {
            p2_n: p2,
            a_eq_m: a,
            psi0_rad: x.psi0_rad,
            psie_rad: x.psie_rad,
            dpsi0_dp2: x.dpsi0_da * da,
            dpsie_dp2: x.dpsie_da * da + x.dpsie_dp2,
            da_dp2: da,
            stiffness_n_per_m: net_stiffness,
        };
        let finite = [
            e.a_eq_m,
            e.psi0_rad,
            e.psie_rad,
            e.dpsi0_dp2,
            e.dpsie_dp2,
            e.da_dp2,
        ]
        .iter()
        .all(|v| v.is_finite());
        finite.then_some(e).ok_or(Error::NoConvergence)
    }

    /// Mode 2 with the spring: the weight (N) whose stable balance is at
    /// the sliding length `a_eq_m` (m): a root in P2 of
    /// `F(a, P2) = k (a - a_rest)` where `dF/da < k`. F need not fall
    /// monotonically with P2 (where the spring tilts the balance to psie
    /// below 90 deg it does not), so the roots are found by a scan of P2 in
    /// factors of 1.25 from 1e-9 P1 to 1e9 P1, each refined by Brent's
    /// method. Errors: [`Error::BelowRange`] at a = 0 (the weight's stop)
    /// or when every weight pulls the rod shorter, [`Error::OverRange`] at
    /// lbar or when every weight is too light; [`Error::Unstable`] when
    /// the only balances at `a` are unstable; [`Error::Indeterminate`]
    /// when two weights rest stably there.
    pub fn length(&self, a_eq_m: f64) -> Result<f64> {
        let lbar = self.scale.lbar_m();
        let a = within(a_eq_m, 0.0, lbar, Quantity::AEq)?;
        if a >= lbar {
            return Err(Error::OverRange);
        }
        if a == 0.0 {
            return Err(Error::BelowRange);
        }
        let target = self.k * (a - self.rest);
        let p1 = self.scale.p1_n();
        let h = |z: f64| {
            axial_state(&self.scale, libm::exp(z), a).map_or(f64::NAN, |x| x.force_n - target)
        };
        let (z_lo, z_hi) = (libm::log(p1 * 1e-9), libm::log(p1 * 1e9));
        let (mut stable, mut unstable, mut found) = (0u32, 0u32, None);
        let mut first = f64::NAN;
        let mut last = f64::NAN;
        let mut root_error = None;
        each_root(
            h,
            z_lo,
            z_hi,
            libm::log(1.25),
            |zr| {
                let p2 = libm::exp(zr);
                match axial_state(&self.scale, p2, a) {
                    Ok(x) if p2.is_finite() => {
                        if x.stiffness_n_per_m < self.k {
                            stable += 1;
                            found = Some(p2);
                        } else {
                            unstable += 1;
                        }
                    }
                    Ok(_) => root_error = Some(Error::NoConvergence),
                    Err(e) => root_error = Some(e),
                }
            },
            |hz| {
                if hz.is_finite() {
                    if first.is_nan() {
                        first = hz;
                    }
                    last = hz;
                }
            },
        )?;
        if let Some(e) = root_error {
            return Err(e);
        }
        match (stable, found) {
            (1, Some(p2)) => Ok(p2),
            (0, _) if unstable > 0 => Err(Error::Unstable),
            (0, _) => Err(if first < 0.0 && last < 0.0 {
                // Even the lightest weight leaves the rod pushed shorter.
                Error::BelowRange
            } else if !(first.is_finite() || last.is_finite()) {
                Error::NoConvergence
            } else {
                Error::OverRange
            }),
            _ => Err(Error::Indeterminate),
        }
    }

    /// Mode 1 with the spring: the weight (N) from the tip angles (rad)
    /// and the sliding length `a_m` (m), which the spring's force needs:
    /// `P2 = (k (a - a_rest) - P1 cos psi0) / cos psie`. With the spring
    /// the right tip may rest below the horizontal (psie from alpha to
    /// pi). Errors: [`Error::Indeterminate`] with the right tip horizontal
    /// (P2 drops out of the balance), [`Error::BelowRange`] when no
    /// positive weight fits;
    /// [`Error::Unstable`] when the weight's balance at `a` is unstable.
    pub fn angles(&self, psi0_rad: f64, psie_rad: f64, a_m: f64) -> Result<f64> {
        let alpha = self.scale.alpha_rad();
        let psi0 = within(psi0_rad, 0.0, FRAC_PI_2, Quantity::Psi0)?;
        let psie = within(psie_rad, alpha, PI, Quantity::Psie)?;
        let a = within(a_m, 0.0, self.scale.lbar_m(), Quantity::AEq)?;
        let ce = libm::cos(psie);
        if ce.abs() < 1e-12 {
            return Err(Error::Indeterminate);
        }
        let p2 = (self.k * (a - self.rest) - self.scale.p1_n() * libm::cos(psi0)) / ce;
        if !p2.is_finite() {
            return Err(Error::Indeterminate);
        }
        if p2 <= 0.0 {
            // The balance would need a weight that pushes up: none on the
            // pan balances these readings.
            return Err(Error::BelowRange);
        }
        if a > 0.0 && a < self.scale.lbar_m() {
            let x = axial_state(&self.scale, p2, a)?;
            if x.stiffness_n_per_m >= self.k {
                return Err(Error::Unstable);
            }
        }
        Ok(p2)
    }

    /// The fused estimate with the spring: weighted least squares of P2 over
    /// any subset of the readings against the spring equilibrium, by
    /// Gauss-Newton from mode 2 (a_eq read) or mode 1, halving steps that do
    /// not lower chi-square. Errors as [`SpringScale::equilibrium`],
    /// [`Error::NoReadings`], invalid readings.
    pub fn fused(&self, r: &Readings) -> Result<SpringFused> {
        let obs = [
            r.psi0_rad.map(|o| o.check(Quantity::Psi0)).transpose()?,
            r.psie_rad.map(|o| o.check(Quantity::Psie)).transpose()?,
            r.a_eq_m.map(|o| o.check(Quantity::AEq)).transpose()?,
        ];
        let n = obs.iter().filter(|o| o.is_some()).count() as u8;
        if n == 0 {
            return Err(Error::NoReadings);
        }
        // The balance the rod is read at: nearest the a_eq reading.
        let near = obs[2].map_or(self.rest, |a| a.value);
        let lin = |p2: f64| -> Result<(f64, f64, f64, SpringEquilibrium)> {
            let e = self.equilibrium_near(p2, near)?;
            let pred = [e.psi0_rad, e.psie_rad, e.a_eq_m];
            let slope = [e.dpsi0_dp2, e.dpsie_dp2, e.da_dp2];
            let (mut chi2, mut grad, mut hess) = (0.0, 0.0, 0.0);
            for (o, (p, sl)) in obs.iter().zip(pred.iter().zip(slope)) {
                if let Some(Observation { value, sigma }) = o {
                    let res = (value - p) / sigma;
                    let j = sl / sigma;
                    chi2 += res * res;
                    grad += j * res;
                    hess += j * j;
                }
            }
            Ok((chi2, grad, hess, e))
        };
        // Gauss-Newton from `p2`, halving steps that do not lower
        // chi-square.
        let descend = |mut p2: f64| -> Result<(f64, f64, f64, SpringEquilibrium)> {
            let (mut chi2, mut grad, mut hess, mut e) = lin(p2)?;
            for _ in 0..60 {
                if hess.is_nan() || hess <= 0.0 {
                    return Err(Error::Indeterminate);
                }
                let mut step = grad / hess;
                let mut moved = false;
                for _ in 0..30 {
                    let next = p2 + step;
                    if next > 0.0 {
                        if let Ok(l) = lin(next) {
                            if l.0 <= chi2 {
                                (p2, chi2, grad, hess, e) = (next, l.0, l.1, l.2, l.3);
                                moved = true;
                                break;
                            }
                        }
                    }
                    step *= 0.5;
                }
                if !moved || step.abs() <= 1e-14 * p2 {
                    break;
                }
            }
            Ok((p2, chi2, hess, e))
        };
        let p1 = self.scale.p1_n();
        // The start from the single modes (mode 2's stable root, mode 1
        // with the length or the rest length), else P1.
        let start = match (obs[0], obs[1], obs[2]) {
            (_, _, Some(a)) => self
                .length(a.value)
                .or_else(|_| match (obs[0], obs[1]) {
                    (Some(l), Some(e)) => self.angles(l.value, e.value, a.value),
                    _ => Err(Error::NoReadings),
                })
                .unwrap_or(p1),
            (Some(l), Some(e), None) => self.angles(l.value, e.value, self.rest).unwrap_or(p1),
            _ => p1,
        };
        let mut best = descend(start);
        // A start that ends where chi-square rejects the fit may sit in a
        // local minimum (or where no balance is): restart from weights
        // spread over the range and keep the best.
        let good = |b: &Result<(f64, f64, f64, SpringEquilibrium)>| {
            b.as_ref()
                .is_ok_and(|b| crate::invert::verdict::fit_accepted(b.1, n - 1))
        };
        if !good(&best) {
            for k in -6..=6 {
                let trial = descend(p1 * libm::pow(4.0, k as f64));
                let better = match (&trial, &best) {
                    (Ok(t), Ok(b)) => t.1 < b.1,
                    (Ok(_), Err(_)) => true,
                    _ => false,
                };
                if better {
                    best = trial;
                }
            }
        }
        let (p2, chi2, hess, e) = best?;
        Ok(SpringFused {
            p2_n: p2,
            sigma_n: 1.0 / libm::sqrt(hess),
            chi2,
            dof: n - 1,
            equilibrium: e,
        })
    }
}

/// Calls `root` with every root of `h` on `[z_lo, z_hi]` found on a grid
/// of step `dz`: each sign change, refined by Brent's method, and each
/// pair of roots so close that they fall in one cell (a local extremum of
/// `h` between samples of one sign that crosses zero, found by golden
/// section), which a sign-change scan alone would miss. `sample` sees
/// every value of the grid.
fn each_root(
    h: impl Fn(f64) -> f64,
    z_lo: f64,
    z_hi: f64,
    dz: f64,
    mut root: impl FnMut(f64),
    mut sample: impl FnMut(f64),
) -> Result<()> {
    let same = |x: f64, y: f64| x.is_finite() && y.is_finite() && (x > 0.0) == (y > 0.0);
    let mut prev: Option<(f64, f64)> = None;
    let (mut z, mut hz) = (z_lo, h(z_lo));
    sample(hz);
    while z < z_hi {
        let zn = (z + dz).min(z_hi);
        let hn = h(zn);
        sample(hn);
        if hz.is_finite() && hn.is_finite() && (hz > 0.0) != (hn > 0.0) {
            root(brent(&h, z, zn, hz, hn, 1e-15)?);
        } else if let Some((zp, hp)) = prev {
            // zp, z, zn of one sign with |h| smallest at z: does h reach
            // zero between them?
            if same(hp, hz) && same(hz, hn) && hz.abs() < hp.abs() && hz.abs() <= hn.abs() {
                let sg = if hz > 0.0 { 1.0 } else { -1.0 };
                let (zm, fm) = crate::roots::golden_min(|x| sg * h(x), zp, zn, 1e-13 * (zn - zp));
                let hm = sg * fm;
                if hm.is_finite() && (hm > 0.0) != (sg > 0.0) {
                    root(brent(&h, zp, zm, hp, hm, 1e-15)?);
                    root(brent(&h, zm, zn, hm, hn, 1e-15)?);
                }
            }
        }
        prev = Some((z, hz));
        (z, hz) = (zn, hn);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spring() -> SpringScale {
        let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap();
        let e = crate::equilibrium(&s, 6.0).unwrap();
        SpringScale::new(s, 150.0, e.a_eq_m).unwrap()
    }

    #[test]
    fn the_equilibrium_balances_the_spring_and_is_stable() {
        let sp = spring();
        for p2 in [5.0, 6.0, 6.4, 8.0] {
            let e = sp.equilibrium(p2).unwrap();
            let x = axial_state(sp.scale(), p2, e.a_eq_m).unwrap();
            assert!(
                (x.force_n - 150.0 * (e.a_eq_m - sp.rest)).abs() < 1e-9,
                "{p2}: {e:?}"
            );
            assert!(e.stiffness_n_per_m < 0.0, "stable: {e:?}");
            assert!(
                e.da_dp2 < 0.0,
                "a heavier weight shortens the left arm: {e:?}"
            );
            // Derivatives against central differences of the equilibrium.
            let h = 1e-5;
            let (u, d) = (
                sp.equilibrium(p2 + h).unwrap(),
                sp.equilibrium(p2 - h).unwrap(),
            );
            let fd = |f: fn(&SpringEquilibrium) -> f64| (f(&u) - f(&d)) / (2.0 * h);
            for (got, want) in [
                (e.da_dp2, fd(|e| e.a_eq_m)),
                (e.dpsi0_dp2, fd(|e| e.psi0_rad)),
                (e.dpsie_dp2, fd(|e| e.psie_rad)),
            ] {
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs().max(1e-6),
                    "{p2}: {got} vs {want}"
                );
            }
        }
        // At the rest weight the spring is slack: the free balance.
        let free = crate::equilibrium(sp.scale(), 6.0).unwrap();
        assert!((sp.equilibrium(6.0).unwrap().a_eq_m - free.a_eq_m).abs() < 1e-9);
    }

    #[test]
    fn modes_one_two_and_fused_read_the_weight_back() {
        let sp = spring();
        for p2 in [5.0, 6.2, 7.5] {
            let e = sp.equilibrium(p2).unwrap();
            assert!(
                (sp.length(e.a_eq_m).unwrap() - p2).abs() < 1e-9 * p2,
                "mode 2 at {p2}"
            );
            let m1 = sp.angles(e.psi0_rad, e.psie_rad, e.a_eq_m).unwrap();
            assert!((m1 - p2).abs() < 1e-9 * p2, "mode 1 at {p2}: {m1}");
            let obs = |v: f64, s: f64| Some(Observation { value: v, sigma: s });
            let r = Readings {
                psi0_rad: obs(e.psi0_rad, 1e-3),
                psie_rad: obs(e.psie_rad, 1e-3),
                a_eq_m: obs(e.a_eq_m, 1e-4),
            };
            let f = sp.fused(&r).unwrap();
            assert!((f.p2_n - p2).abs() < 1e-8 * p2 && f.chi2 < 1e-12, "{f:?}");
            assert_eq!(f.dof, 2);
            // The frictionless model would read these same readings wrong:
            // the spring's force is not in it.
            let free = crate::invert::length_p2(sp.scale(), e.a_eq_m).unwrap();
            if (p2 - 6.0).abs() > 0.1 {
                assert!((free - p2).abs() > 0.01, "{p2}: {free}");
            }
        }
        assert!(SpringScale::new(*spring().scale(), 0.0, 0.2).is_err());
        assert!(SpringScale::new(*spring().scale(), 10.0, 0.6).is_err());
        assert_eq!(spring().fused(&Readings::default()), Err(Error::NoReadings));
    }
}

//! The deformed shape of the whole rod, as points for plotting, written
//! into a caller's buffer (no allocation).
//!
//! Closed form per arm (tip at arc length 0, `c = sqrt(B/P)`, `u = sigma/c`,
//! `phi = am(K - u, k)`): the offset from the tip along the arm is
//! `(+-2 k c cos phi, c [u - 2 (E(k) - E(phi, k))])`, with `k = cos(psi0/2)`
//! for the left arm (walked from its tip toward the sleeve) and
//! `k = sin(psie/2)` for the right arm (walked from its tip back toward the
//! sleeve, x negated). At alpha = 0 the left arm hangs straight.
//!
//! Coordinates (m): origin at the sleeve end where the left arm enters,
//! x to the right, y up; the sleeve axis points along `(sin alpha, cos alpha)`
//! and its other end is at `l* (sin alpha, cos alpha)`.

use crate::elliptic::{ellip_e, ellip_e_inc, ellip_k, jacobi};
use crate::error::{Error, Problem, Quantity, Result};
use crate::forward::Equilibrium;
use crate::params::Scale;

/// A point of the rod (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Point {
    /// Horizontal coordinate, to the right (m).
    pub x_m: f64,
    /// Vertical coordinate, up (m).
    pub y_m: f64,
}

/// Offset from the tip of an arm at arc length `sigma` (m) from its tip.
fn arm_offset(k: f64, c: f64, sigma: f64, kk: f64, ee: f64) -> Result<(f64, f64)> {
    let u = sigma / c;
    let j = jacobi(kk - u, k).map_err(|_| Error::NoConvergence)?;
    let e_phi = ellip_e_inc(j.am, k).map_err(|_| Error::NoConvergence)?;
    Ok((2.0 * k * c * j.cn, c * (u - 2.0 * (ee - e_phi))))
}

fn complete(k: f64) -> Result<(f64, f64)> {
    let kk = ellip_k(k).map_err(|_| Error::NoConvergence)?;
    let ee = ellip_e(k).map_err(|_| Error::NoConvergence)?;
    if !kk.is_finite() {
        return Err(Error::NoConvergence);
    }
    Ok((kk, ee))
}

/// Fills `out` with points from the left tip through the sleeve to the
/// right tip and returns how many were written (all of `out`). The left
/// arm gets a share of the points proportional to its length (at least 2),
/// and so does the right arm; the sleeve is the straight segment between
/// them. `out` must hold at least 4 points.
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, equilibrium, shape::{rod_shape, Point}};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let e = equilibrium(&s, 8.0)?;
/// let mut pts = [Point::default(); 64];
/// let n = rod_shape(&s, &e, &mut pts)?;
/// assert_eq!(n, 64);
/// # Ok(())
/// # }
/// ```
pub fn rod_shape(s: &Scale, e: &Equilibrium, out: &mut [Point]) -> Result<usize> {
    let n = out.len();
    if n < 4 {
        return Err(Error::invalid(Quantity::Buffer, Problem::OutOfRange));
    }
    let lbar = s.lbar_m();
    let a = e.a_eq_m;
    let nl = ((n as f64 * a / lbar) as usize).clamp(2, n - 2);
    let nr = n - nl;
    let (left, right) = out.split_at_mut(nl);

    // Left arm: tip at index 0, sleeve entry (the origin) at nl - 1.
    let c1 = libm::sqrt(s.b_nm2() / s.p1_n());
    let k1 = libm::cos(0.5 * e.psi0_rad);
    let straight = s.alpha_rad() == 0.0 || e.delta == 0.0;
    let lk = if straight { (0.0, 0.0) } else { complete(k1)? };
    let end = if straight {
        (0.0, a)
    } else {
        arm_offset(k1, c1, a, lk.0, lk.1)?
    };
    for (i, p) in left.iter_mut().enumerate() {
        let sigma = a * i as f64 / (nl - 1) as f64;
        let o = if straight {
            (0.0, sigma)
        } else {
            arm_offset(k1, c1, sigma, lk.0, lk.1)?
        };
        *p = Point {
            x_m: o.0 - end.0,
            y_m: o.1 - end.1,
        };
    }

    // Right arm: sleeve exit at index 0 of `right`, tip at the last index.
    let lr = lbar - a;
    let c2 = libm::sqrt(s.b_nm2() / e.p2_n);
    let k2 = libm::sin(0.5 * e.psie_rad);
    let rk = complete(k2)?;
    let exit = (
        s.l_star_m() * libm::sin(s.alpha_rad()),
        s.l_star_m() * libm::cos(s.alpha_rad()),
    );
    let back = arm_offset(k2, c2, lr, rk.0, rk.1)?;
    let tip = (exit.0 + back.0, exit.1 - back.1);
    for (i, p) in right.iter_mut().enumerate() {
        let sigma = lr * (1.0 - i as f64 / (nr - 1) as f64);
        let o = arm_offset(k2, c2, sigma, rk.0, rk.1)?;
        *p = Point {
            x_m: tip.0 - o.0,
            y_m: tip.1 + o.1,
        };
    }
    // Only parameters whose lengths overflow f64 can get here.
    if out
        .iter()
        .any(|p| !(p.x_m.is_finite() && p.y_m.is_finite()))
    {
        return Err(Error::NoConvergence);
    }
    Ok(n)
}

//! The calibration fit: B, the tip encoders' zero offsets and the sleeve's
//! inclination alpha from plateaus of known loads, by weighted least
//! squares on the forward model (`axial_state` at each plateau's measured
//! sliding length), with the parameters' standard deviations from the
//! covariance at the solution (scaled up by chi2/dof when the residuals are
//! wider than the plateaus' sigmas say).
//!
//! The standard deviation of B it gives, relative to B, is what the
//! instrument takes as `b_rel_sigma`: every weighing shares that error of
//! the calibration done.
//!
//! Fixed capacity, no allocation: at most [`MAX_PLATEAUS`] plateaus and the
//! four parameters.

use crate::error::{Problem, Quantity, Result};
use crate::{Error, Scale, axial_state};

/// The most plateaus a fit takes.
pub const MAX_PLATEAUS: usize = 16;

/// Which parameter, by its place in [`CalFit::theta`].
pub const B: usize = 0;
/// The left-tip encoder's zero offset.
pub const PSI0_OFFSET: usize = 1;
/// The right-tip encoder's zero offset.
pub const PSIE_OFFSET: usize = 2;
/// The sleeve's inclination.
pub const ALPHA: usize = 3;

/// One plateau of a known load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plateau {
    /// The whole load on the pan, the pan's own weight included (N).
    pub p2_n: f64,
    /// Mean raw left-tip angle, before the offset (rad).
    pub psi0_rad: f64,
    /// Mean raw right-tip angle, before the offset (rad).
    pub psie_rad: f64,
    /// Standard deviation of either mean (rad).
    pub sigma_rad: f64,
    /// Sliding length (m).
    pub a_m: f64,
}

impl Plateau {
    /// A plateau from its rows `(psi0_rad, psie_rad, a_m)` (the raw
    /// angles, each row a new encoder sample): their means, and the sigma
    /// of the mean from the right tip's scatter and a code's quantisation
    /// `code_rad` (rad). `None` for no row or a value not finite.
    pub fn from_rows<I: IntoIterator<Item = (f64, f64, f64)>>(
        p2_n: f64,
        rows: I,
        code_rad: f64,
    ) -> Option<Plateau> {
        let (mut n, mut s0, mut se, mut sa, mut see) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut first_e = None;
        for (p0, pe, a) in rows {
            // Sums about the first value, so that the variance keeps its
            // digits (angles of radians, scatter of 1e-5).
            let d = pe - *first_e.get_or_insert(pe);
            n += 1.0;
            s0 += p0;
            se += d;
            sa += a;
            see += d * d;
        }
        let e0 = first_e?;
        let mean_d = se / n;
        let var = ((see - n * mean_d * mean_d) / (n - 1.0).max(1.0)).max(0.0);
        // The scatter averages down; the quantisation the noise is too
        // small to dither does not (its first harmonic, damped by
        // exp(-2 pi^2 s^2/q^2) for a noise s, is what stays of q^2/12).
        let q = code_rad;
        let noise2 = (var - q * q / 12.0).max(0.0);
        let pi2 = core::f64::consts::PI * core::f64::consts::PI;
        let dither = if q > 0.0 {
            libm::exp(-2.0 * pi2 * noise2 / (q * q))
        } else {
            0.0
        };
        let sigma = libm::sqrt(var / n + q * q / 12.0 * dither * dither);
        let p = Plateau {
            p2_n,
            psi0_rad: s0 / n,
            psie_rad: e0 + mean_d,
            sigma_rad: sigma,
            a_m: sa / n,
        };
        [p.p2_n, p.psi0_rad, p.psie_rad, p.sigma_rad, p.a_m]
            .iter()
            .all(|v| v.is_finite())
            .then_some(p)
    }
}

/// The instrument the fit starts from, and what it keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// The sleeve's inclination (rad).
    pub alpha_rad: f64,
    /// The counterweight (N).
    pub p1_n: f64,
    /// Bending stiffness (N m^2).
    pub b_nm2: f64,
    /// Rod length (m).
    pub lbar_m: f64,
    /// The left-tip encoder's zero offset (rad).
    pub psi0_offset_rad: f64,
    /// The right-tip encoder's zero offset (rad).
    pub psie_offset_rad: f64,
}

/// Which parameters are fitted (the others keep their start).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Free {
    /// B.
    pub b: bool,
    /// Both encoders' offsets.
    pub offsets: bool,
    /// alpha (nearly degenerate with the offsets: four loads or more).
    pub alpha: bool,
}

/// The fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalFit {
    /// B (N m^2), the offsets (rad) and alpha (rad), by [`B`],
    /// [`PSI0_OFFSET`], [`PSIE_OFFSET`], [`ALPHA`].
    pub theta: [f64; 4],
    /// Their standard deviations (0 for one not fitted).
    pub sigma: [f64; 4],
    /// The correlations of their errors (1 on the diagonal of a fitted
    /// one, 0 for one not fitted).
    pub corr: [[f64; 4]; 4],
    /// Chi-square of the residuals.
    pub chi2: f64,
    /// Degrees of freedom (at least 1).
    pub dof: f64,
    /// Residuals (rad): psi0 then psie of each plateau.
    pub residuals: [f64; 2 * MAX_PLATEAUS],
    /// Plateaus fitted.
    pub n: usize,
}

impl CalFit {
    /// B's standard deviation relative to B: the instrument's
    /// `b_rel_sigma` after this calibration.
    pub fn b_rel_sigma(&self) -> f64 {
        self.sigma[B] / self.theta[B]
    }

    /// The residuals of the plateaus fitted.
    pub fn residuals(&self) -> &[f64] {
        &self.residuals[..2 * self.n]
    }
}

fn residuals(
    st: &Start,
    p: &[Plateau],
    th: &[f64; 4],
    out: &mut [f64; 2 * MAX_PLATEAUS],
) -> Result<()> {
    let s = Scale::new(th[ALPHA], st.p1_n, th[B], st.lbar_m, 0.1)?;
    for (i, pl) in p.iter().enumerate() {
        let x = axial_state(&s, pl.p2_n, crate::clamp(pl.a_m, 0.0, st.lbar_m))?;
        out[2 * i] = pl.psi0_rad - th[PSI0_OFFSET] - x.psi0_rad;
        out[2 * i + 1] = pl.psie_rad - th[PSIE_OFFSET] - x.psie_rad;
    }
    Ok(())
}

/// Solves the (at most 4x4) system `m x = v` by Gauss-Jordan with
/// partial pivoting; `None` when it is singular.
fn solve<const N: usize>(mut m: [[f64; N]; N], mut v: [f64; N], n: usize) -> Option<[f64; N]> {
    for c in 0..n {
        let mut piv = c;
        for r in c + 1..n {
            if m[r][c].abs() > m[piv][c].abs() {
                piv = r;
            }
        }
        m.swap(c, piv);
        v.swap(c, piv);
        // A NaN pivot is as singular as a tiny one.
        if m[c][c].is_nan() || m[c][c].abs() < 1e-300 {
            return None;
        }
        let pivot_row = m[c];
        for r in 0..n {
            if r != c {
                let f = m[r][c] / pivot_row[c];
                for k in 0..n {
                    m[r][k] -= f * pivot_row[k];
                }
                v[r] -= f * v[c];
            }
        }
    }
    let mut x = [0.0; N];
    for i in 0..n {
        x[i] = v[i] / m[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Fits the free parameters to the plateaus. Errors: too few or too many
/// plateaus, or a value out of its domain ([`Error::Invalid`]); plateaus
/// that do not determine the free parameters ([`Error::Indeterminate`]);
/// a fit that does not settle ([`Error::NoConvergence`]); the forward
/// model's errors on the way.
pub fn fit(st: &Start, p: &[Plateau], free: Free) -> Result<CalFit> {
    let mut idx = [0usize; 4];
    let mut nf = 0;
    for (k, on) in [
        (B, free.b),
        (PSI0_OFFSET, free.offsets),
        (PSIE_OFFSET, free.offsets),
        (ALPHA, free.alpha),
    ] {
        if on {
            idx[nf] = k;
            nf += 1;
        }
    }
    let need = if free.alpha { 4 } else { 2 };
    if p.len() < need || p.len() > MAX_PLATEAUS || nf == 0 {
        // The plateaus are the input buffer: too few to fit, or more than it holds.
        return Err(Error::invalid(Quantity::Buffer, Problem::OutOfRange));
    }
    if p.iter()
        .any(|pl| !(pl.sigma_rad > 0.0 && pl.sigma_rad.is_finite()))
    {
        return Err(Error::invalid(Quantity::Sigma, Problem::NotPositive));
    }
    let m = 2 * p.len();
    let sig = |i: usize| p[i / 2].sigma_rad;
    let mut th = [
        st.b_nm2,
        st.psi0_offset_rad,
        st.psie_offset_rad,
        st.alpha_rad,
    ];
    let (mut r0, mut r1) = ([0.0; 2 * MAX_PLATEAUS], [0.0; 2 * MAX_PLATEAUS]);
    let mut jac = [[0.0f64; 4]; 2 * MAX_PLATEAUS];
    let mut settled = false;
    for _ in 0..30 {
        residuals(st, p, &th, &mut r0)?;
        for c in 0..nf {
            let k = idx[c];
            let h = if k == B { 1e-6 * th[B] } else { 1e-7 };
            let mut t2 = th;
            t2[k] += h;
            residuals(st, p, &t2, &mut r1)?;
            for i in 0..m {
                jac[i][c] = (r1[i] - r0[i]) / h / sig(i);
            }
        }
        let (mut ata, mut atr) = ([[0.0; 4]; 4], [0.0; 4]);
        for i in 0..m {
            for x in 0..nf {
                atr[x] -= jac[i][x] * r0[i] / sig(i);
                for y in 0..nf {
                    ata[x][y] += jac[i][x] * jac[i][y];
                }
            }
        }
        let step = solve(ata, atr, nf).ok_or(Error::Indeterminate)?;
        let mut small = true;
        for c in 0..nf {
            let k = idx[c];
            // B stays positive: at most halve it per step.
            th[k] = if k == B {
                (th[k] + step[c]).max(0.5 * th[k])
            } else {
                th[k] + step[c]
            };
            small &= step[c].abs() <= 1e-12 * th[k].abs().max(1e-9);
        }
        if small {
            settled = true;
            break;
        }
    }
    let mut r = [0.0; 2 * MAX_PLATEAUS];
    residuals(st, p, &th, &mut r)?;
    let chi2: f64 = (0..m).map(|i| (r[i] / sig(i)) * (r[i] / sig(i))).sum();
    let dof = (m as f64 - nf as f64).max(1.0);
    if !settled && !chi2.is_finite() {
        return Err(Error::NoConvergence);
    }
    // Covariance from the Jacobian at the solution, scaled by chi2/dof if
    // larger.
    let mut ata = [[0.0; 4]; 4];
    for row in jac.iter().take(m) {
        for x in 0..nf {
            for y in 0..nf {
                ata[x][y] += row[x] * row[y];
            }
        }
    }
    let scale = (chi2 / dof).max(1.0);
    let mut cov = [[0.0; 4]; 4];
    for c in 0..nf {
        let mut e = [0.0; 4];
        e[c] = 1.0;
        let x = solve(ata, e, nf).ok_or(Error::Indeterminate)?;
        for d in 0..nf {
            cov[idx[c]][idx[d]] = x[d] * scale;
        }
    }
    let mut sigma = [0.0; 4];
    for k in 0..4 {
        sigma[k] = libm::sqrt(cov[k][k].max(0.0));
    }
    let mut corr = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            if sigma[i] > 0.0 && sigma[j] > 0.0 {
                corr[i][j] = crate::clamp(cov[i][j] / (sigma[i] * sigma[j]), -1.0, 1.0);
            }
        }
    }
    let f = CalFit {
        theta: th,
        sigma,
        corr,
        chi2,
        dof,
        residuals: r,
        n: p.len(),
    };
    (f.theta.iter().chain(&f.sigma).all(|v| v.is_finite()) && f.chi2.is_finite())
        .then_some(f)
        .ok_or(Error::NoConvergence)
}

//! Polynomial approximation on an interval, for the per-sample tables of
//! [`crate::invert::FrictionInverter`].
//!
//! A function is interpolated at the `N` Chebyshev points of the first kind
//! of `[lo, hi]` (near-minimax, Lebesgue constant below 3 for `N <= 24`)
//! and stored as the monomial coefficients of the interpolant in the mapped
//! variable `x = (t - mid) / half` in `[-1, 1]`, so that one evaluation is
//! Horner's rule: two multiply-adds per degree, three with the first
//! derivative, five with the second. The monomial form is stable here
//! because every table segment lies at least one half-width away from the
//! nearest singularity of its function, so the coefficients decay
//! geometrically and no evaluation cancels.

#[cfg(test)]
use crate::error::Result;

/// Monomial coefficients `c[0] + c[1] x + ... + c[N-1] x^(N-1)`.
pub(crate) type Coeffs<const N: usize> = [f64; N];

/// The `j`-th of the `N` Chebyshev points of the first kind of `[lo, hi]`.
pub(crate) fn node<const N: usize>(j: usize, lo: f64, hi: f64) -> f64 {
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    mid + half * libm::cos(core::f64::consts::PI * (j as f64 + 0.5) / N as f64)
}

/// Interpolates `f` on `[lo, hi]` at the Chebyshev points and returns the
/// interpolant's monomial coefficients in `x = (t - mid) / half` (the
/// tables are built a point at a time with [`node`] and [`coefficients`]).
#[cfg(test)]
pub(crate) fn interpolate<const N: usize>(
    mut f: impl FnMut(f64) -> Result<f64>,
    lo: f64,
    hi: f64,
) -> Result<Coeffs<N>> {
    let mut values = [0.0; N];
    for (j, v) in values.iter_mut().enumerate() {
        *v = f(node::<N>(j, lo, hi))?;
    }
    Ok(coefficients(&values))
}

/// `cos(pi m / (2N))` for any `m`, from the first quadrant's `quarter[i] =
/// cos(pi i / (2N))`, `i < N` (the others by symmetry; cos(pi/2) is 0).
fn cos_quarter(quarter: &[f64], n: usize, m: usize) -> f64 {
    let q = m % (4 * n);
    let c = |i: usize| quarter.get(i).copied().unwrap_or(0.0);
    match q / n {
        0 => c(q),
        1 => -c(2 * n - q),
        2 => -c(q - 2 * n),
        _ => c(4 * n - q),
    }
}

/// `cos(pi i / (2N))` for `i < N`: the angles [`coefficients`] takes its
/// cosines from.
#[cfg(test)]
pub(crate) fn quarter_cosines<const N: usize>() -> [f64; N] {
    let mut quarter = [0.0; N];
    for (i, q) in quarter.iter_mut().enumerate() {
        *q = libm::cos(core::f64::consts::PI * i as f64 / (2 * N) as f64);
    }
    quarter
}

/// The monomial coefficients of the interpolant through `values` at the
/// Chebyshev points ([`node`]), in `x = (t - mid) / half`: the whole
/// of a [`Convert`].
#[cfg(test)]
pub(crate) fn coefficients<const N: usize>(values: &[f64; N]) -> Coeffs<N> {
    let quarter = quarter_cosines::<N>();
    let mut job = Convert::<N>::new(N);
    loop {
        if let Some(()) = job.step(&quarter, values, N) {
            let mut out = [0.0; N];
            out.copy_from_slice(job.coefficients());
            return out;
        }
    }
}

/// [`coefficients`] in bounded pieces, for an interpolant of `n <= M`
/// points (a table built one piece per 1 kHz tick): each
/// [`Convert::step`] does at most `rows` Chebyshev coefficients' sums or
/// `rows` terms of the change to monomials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Convert<const M: usize> {
    n: usize,
    /// Rows done in the phase.
    row: usize,
    /// Summing the Chebyshev coefficients (else: the change to monomials).
    summing: bool,
    cheb: [f64; M],
    prev: [f64; M],
    cur: [f64; M],
    out: [f64; M],
}

impl<const M: usize> Convert<M> {
    /// A conversion of `n` values (at most `M`).
    pub(crate) fn new(n: usize) -> Self {
        let mut c = Convert {
            n: n.min(M),
            row: 0,
            summing: true,
            cheb: [0.0; M],
            prev: [0.0; M],
            cur: [0.0; M],
            out: [0.0; M],
        };
        if let Some(p) = c.prev.first_mut() {
            *p = 1.0;
        }
        if let Some(p) = c.cur.get_mut(1).filter(|_| c.n > 1) {
            *p = 1.0;
        }
        c
    }

    /// The monomial coefficients once [`Convert::step`] said done.
    pub(crate) fn coefficients(&self) -> &[f64] {
        self.out.get(..self.n).unwrap_or(&[])
    }

    /// Does up to `rows` rows; `Some` when the coefficients are done.
    /// `quarter` is [`quarter_cosines`] for `n`, `values` the values at the
    /// Chebyshev points.
    pub(crate) fn step(&mut self, quarter: &[f64], values: &[f64], rows: usize) -> Option<()> {
        let n = self.n;
        let end = (self.row + rows).min(n);
        if self.summing {
            // Chebyshev coefficients a_k = (2/N) sum_j v_j cos(k theta_j),
            // a_0 halved. k theta_j = pi k (2j + 1) / (2N) takes only 4N
            // distinct angles modulo 2 pi: each cosine is one of
            // cos(pi m / (2N)), m < 4N, evaluated once per table.
            for k in self.row..end {
                let mut a = 0.0;
                for (j, v) in values.iter().take(n).enumerate() {
                    a += v * cos_quarter(quarter, n, k * (2 * j + 1));
                }
                a *= 2.0 / n as f64;
                if k == 0 {
                    a *= 0.5;
                }
                if let Some(c) = self.cheb.get_mut(k) {
                    *c = a;
                }
            }
            self.row = end;
            if end == n {
                self.summing = false;
                self.row = 0;
            }
            return None;
        }
        // sum_k a_k T_k(x) in monomials, T_{k+1} = 2 x T_k - T_{k-1}.
        for k in self.row..end {
            let a = self.cheb.get(k).copied().unwrap_or(0.0);
            let t = if k == 0 { &self.prev } else { &self.cur };
            for (o, c) in self.out.iter_mut().zip(t.iter()).take(n) {
                *o += a * c;
            }
            if k >= 1 {
                let mut next = [0.0; M];
                for (i, x) in next.iter_mut().enumerate().take(n) {
                    let up = if i > 0 { 2.0 * self.cur[i - 1] } else { 0.0 };
                    *x = up - self.prev[i];
                }
                self.prev = self.cur;
                self.cur = next;
            }
        }
        self.row = end;
        (end == n).then_some(())
    }
}

/// The coefficients of the `order`-th derivative (per unit of x) in single
/// precision, for slopes that only steer an iteration or feed a standard
/// deviation: `M` of them, `M <= N - order`.
pub(crate) fn derivative_f32<const N: usize, const M: usize>(
    c: &Coeffs<N>,
    order: usize,
) -> [f32; M] {
    let mut out = [0.0f32; M];
    for (i, o) in out.iter_mut().enumerate() {
        let k = i + order;
        let factor: f64 = (i + 1..=k).map(|j| j as f64).product();
        *o = c.get(k).map_or(0.0, |v| (v * factor) as f32);
    }
    out
}

/// A single-precision polynomial at `x` (one hardware multiply-add per
/// degree on a Cortex-M4F).
pub(crate) fn value_f32<const M: usize>(c: &[f32; M], x: f32) -> f32 {
    c.iter().rev().fold(0.0, |p, &a| p * x + a)
}

/// The polynomial at `x`.
pub(crate) fn value<const N: usize>(c: &Coeffs<N>, x: f64) -> f64 {
    c.iter().rev().fold(0.0, |p, &a| p * x + a)
}

/// The polynomial and its first derivative (per unit of x) at `x`.
pub(crate) fn value_d1<const N: usize>(c: &Coeffs<N>, x: f64) -> (f64, f64) {
    let (mut p, mut d) = (0.0, 0.0);
    for &a in c.iter().rev() {
        d = d * x + p;
        p = p * x + a;
    }
    (p, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_polynomial_of_its_degree_exactly() {
        // 3 - 2t + t^3 on [1, 3]: x = t - 2, so 3 - 2(x+2) + (x+2)^3
        // = 7 + 10x + 6x^2 + x^3.
        let c: Coeffs<4> = interpolate(|t| Ok(3.0 - 2.0 * t + t * t * t), 1.0, 3.0).unwrap();
        for (got, want) in c.iter().zip([7.0, 10.0, 6.0, 1.0]) {
            assert!((got - want).abs() < 1e-13, "{c:?}");
        }
        let (p, d) = value_d1(&c, 0.5);
        let dd = 12.0 + 3.0;
        assert!((p - (7.0 + 5.0 + 1.5 + 0.125)).abs() < 1e-13);
        assert!((d - (10.0 + 6.0 + 0.75)).abs() < 1e-13);
        assert_eq!(value(&c, 0.5), p);
        let d1: [f32; 3] = derivative_f32(&c, 1);
        let d2: [f32; 2] = derivative_f32(&c, 2);
        assert!((value_f32(&d1, 0.5) as f64 - d).abs() < 1e-5);
        assert!((value_f32(&d2, 0.5) as f64 - dd).abs() < 1e-5);
    }

    #[test]
    fn approximates_exp_to_rounding_on_a_unit_interval() {
        let c: Coeffs<16> = interpolate(|t| Ok(libm::exp(t)), 0.0, 1.0).unwrap();
        let mut worst = 0.0f64;
        for i in 0..=200 {
            let t = i as f64 / 200.0;
            let x = (t - 0.5) / 0.5;
            worst = worst.max((value(&c, x) / libm::exp(t) - 1.0).abs());
            let (_, d) = value_d1(&c, x);
            assert!(
                (d * 2.0 / libm::exp(t) - 1.0).abs() < 1e-12,
                "{t} {:e}",
                d * 2.0 / libm::exp(t) - 1.0
            );
        }
        // Interpolation plus the change to monomials: a few tens of ulp.
        assert!(worst < 1e-14, "{worst:e}");
    }
}

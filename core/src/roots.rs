//! Bracketed scalar root finding (Brent's method), without allocation.

use crate::error::{Error, Result};

/// Finds a root of `f` in `[a, b]` given `f(a)` and `f(b)` of opposite signs
/// (either may be infinite). Brent's method (inverse quadratic
/// interpolation, secant, bisection; R. P. Brent, "Algorithms for
/// minimization without derivatives", 1973, ch. 4), falling back to
/// bisection whenever a bracket value is infinite. Converges to an interval
/// of width `2 eps |x| + tiny` (about two ulp), where `tiny` is an absolute
/// floor given by the caller in the units of x.
pub(crate) fn brent<F: FnMut(f64) -> f64>(
    mut f: F,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tiny: f64,
) -> Result<f64> {
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.is_nan() || fb.is_nan() || (fa > 0.0) == (fb > 0.0) {
        return Err(Error::NoConvergence);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = f64::EPSILON * b.abs() + 0.5 * tiny;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        let finite = fa.is_finite() && fb.is_finite() && fc.is_finite();
        if finite && e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol {
            d
        } else if m > 0.0 {
            tol
        } else {
            -tol
        };
        fb = f(b);
        if fb.is_nan() {
            return Err(Error::NoConvergence);
        }
    }
    Err(Error::NoConvergence)
}

/// Safeguarded Newton (Numerical Recipes' `rtsafe`): Newton steps from
/// `x0` with the analytic derivative, kept inside the bracket `[lo, hi]`
/// (on which `f` is increasing, `f(lo) <= 0 <= f(hi)`), and a bisection step
/// whenever Newton would leave it, converge slower than bisection (the step
/// fails to halve the one before last) or meet a non-finite slope. `fdf`
/// returns `(f(x), f'(x))`; `first` may carry `fdf(x0)` when the caller has
/// it already. Converges when the step falls below two ulp of x (quadratic
/// convergence makes the next step negligible) or the bracket closes.
pub(crate) fn newton_increasing<F: FnMut(f64) -> (f64, f64)>(
    fdf: F,
    lo: f64,
    hi: f64,
    x0: f64,
    first: Option<(f64, f64)>,
) -> Result<f64> {
    newton_accepting(fdf, lo, hi, x0, first, 0.0)
}

/// [`newton_increasing`], which also returns a Newton step without
/// evaluating at its end when the step is below `accept_rel |x|`: with
/// quadratic convergence the error after such a step is of order
/// `accept_rel^2`, so `accept_rel = 1e-9` keeps full precision. Meant for a
/// start taken from an accurate table. The search run to its end.
pub(crate) fn newton_accepting<F: FnMut(f64) -> (f64, f64)>(
    mut fdf: F,
    lo: f64,
    hi: f64,
    x0: f64,
    first: Option<(f64, f64)>,
    accept_rel: f64,
) -> Result<f64> {
    let mut n = Newton::new(lo, hi, x0, first.is_some(), accept_rel);
    let mut fd = match first {
        Some(v) if n.x() == x0 => v,
        _ => fdf(n.x()),
    };
    loop {
        if let Some(r) = n.feed(fd) {
            return r;
        }
        fd = fdf(n.x());
    }
}

/// The search of [`newton_accepting`] one evaluation at a time, for work
/// that must fit a bounded time slice (the instrument's table build runs
/// one evaluation per 1 kHz tick): [`Newton::x`] says where to evaluate,
/// [`Newton::feed`] takes `(f, f')` there and says whether it is done.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Newton {
    lo: f64,
    hi: f64,
    x: f64,
    dx: f64,
    dx_old: f64,
    accept_rel: f64,
    /// Evaluations left before giving up.
    left: u8,
    /// The slope last fed.
    slope: f64,
}

impl Newton {
    /// A search on `[lo, hi]` from `x0`, or from the midpoint when `x0` is
    /// outside the bracket or on its lower end with no value there
    /// (`known_at_x0`: the caller holds `f(x0)` already).
    pub(crate) fn new(lo: f64, hi: f64, x0: f64, known_at_x0: bool, accept_rel: f64) -> Newton {
        let x = if x0 >= lo && x0 <= hi && (x0 > lo || known_at_x0) {
            x0
        } else {
            0.5 * (lo + hi)
        };
        Newton {
            lo,
            hi,
            x,
            dx: hi - lo,
            dx_old: hi - lo,
            accept_rel,
            left: 100,
            slope: f64::NAN,
        }
    }

    /// Where to evaluate next.
    pub(crate) fn x(&self) -> f64 {
        self.x
    }

    /// The slope `f'` last fed (NaN before the first): at the end, the
    /// slope at the root's last evaluation.
    pub(crate) fn slope(&self) -> f64 {
        self.slope
    }

    /// Takes `(f(x), f'(x))` at [`Newton::x`]: `Some` with the root (or
    /// the failure) when done, `None` to evaluate at the new `x`.
    pub(crate) fn feed(&mut self, (f, d): (f64, f64)) -> Option<Result<f64>> {
        let x = self.x;
        if f.is_nan() || self.left == 0 {
            return Some(Err(Error::NoConvergence));
        }
        self.left -= 1;
        self.slope = d;
        if f == 0.0 {
            return Some(Ok(x));
        }
        if f < 0.0 {
            self.lo = x;
        } else {
            self.hi = x;
        }
        let (lo, hi) = (self.lo, self.hi);
        let newton = x - f / d;
        // A Newton correction below two ulp: done (it may round back onto x,
        // which must not be mistaken for a step out of the bracket).
        let tol = (2.0 * f64::EPSILON).max(self.accept_rel) * x.abs();
        if d.is_finite() && d > 0.0 && (f / d).abs() <= tol {
            return Some(Ok(crate::clamp(newton, lo, hi)));
        }
        let ok = d.is_finite()
            && d > 0.0
            && newton > lo
            && newton < hi
            && (2.0 * f).abs() <= (self.dx_old * d).abs();
        self.dx_old = self.dx;
        if ok {
            self.dx = f / d;
            self.x = newton;
        } else {
            self.dx = 0.5 * (hi - lo);
            self.x = lo + self.dx;
        }
        let x = self.x;
        if self.dx.abs() <= 2.0 * f64::EPSILON * x.abs() || hi - lo <= 2.0 * f64::EPSILON * x.abs()
        {
            return Some(Ok(x));
        }
        None
    }
}

/// The minimum of `f` on `[a, b]` by golden-section search, until the
/// bracket is narrower than `width`: where, and the value there (`f` is
/// assumed unimodal on the bracket; elsewhere the lowest value it met
/// near the end). At most 200 steps.
pub(crate) fn golden_min<F: Fn(f64) -> f64>(
    f: F,
    mut a: f64,
    mut b: f64,
    width: f64,
) -> (f64, f64) {
    let g = 0.5 * (libm::sqrt(5.0) - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if b - a <= width {
            break;
        }
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    if fc <= fd { (c, fc) } else { (d, fd) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_with_infinite_end() {
        let r = brent(
            |x| libm::log(x) + 1.0,
            0.0,
            3.0,
            f64::NEG_INFINITY,
            libm::log(3.0) + 1.0,
            0.0,
        )
        .unwrap();
        assert!((r - libm::exp(-1.0)).abs() < 1e-15);
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 0.0).unwrap();
        assert!((r - core::f64::consts::SQRT_2).abs() < 4e-16);
    }

    #[test]
    fn newton_finds_roots_and_survives_bad_slopes() {
        let r = newton_increasing(|x| (x * x * x - 2.0, 3.0 * x * x), 0.0, 2.0, 0.0, None).unwrap();
        assert!((r - libm::cbrt(2.0)).abs() < 4e-16);
        // An infinite slope at the start and a flat region: bisection carries it.
        let r = newton_increasing(
            |x| (libm::sqrt(x) - 0.5, 0.5 / libm::sqrt(x)),
            0.0,
            1.0,
            0.0,
            None,
        )
        .unwrap();
        assert!((r - 0.25).abs() < 1e-16);
    }

    #[test]
    fn rejects_a_bracket_without_sign_change() {
        assert_eq!(
            brent(|x| x, 1.0, 2.0, 1.0, 2.0, 0.0),
            Err(Error::NoConvergence)
        );
    }
}

//! Inverse tables for starting points: a monotone function sampled with its
//! slope at uniform nodes, inverted by cubic Hermite interpolation.
//!
//! Only a starting point comes from a table; the exact solver finishes, so
//! a table can make a solve faster but never less accurate.

/// Nodes per table.
pub(crate) const NODES: usize = 64;

/// `x(y)` for an increasing `y(x)`, from `NODES` samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct InverseTable {
    y: [f64; NODES],
    x: [f64; NODES],
    /// dx/dy at the nodes.
    dxdy: [f64; NODES],
}

impl InverseTable {
    /// Samples `f(x) = (y, dy/dx)` at `NODES` points of `[x0, x1]`, uniform
    /// in `u = (x - x0)/(x1 - x0)` if `dense_at_end` is false, else at
    /// `u = 1 - (1 - i/(N-1))^2` (dense next to x1, where the far-side
    /// branches curve). Returns `None` if the samples are not finite and
    /// strictly increasing.
    pub(crate) fn build(
        f: impl Fn(f64) -> (f64, f64),
        x0: f64,
        x1: f64,
        dense_at_end: bool,
    ) -> Option<Self> {
        let mut t = InverseTable {
            y: [0.0; NODES],
            x: [0.0; NODES],
            dxdy: [0.0; NODES],
        };
        for i in 0..NODES {
            let r = i as f64 / (NODES - 1) as f64;
            let u = if dense_at_end {
                1.0 - (1.0 - r) * (1.0 - r)
            } else {
                r
            };
            let x = if i == NODES - 1 {
                x1
            } else {
                x0 + (x1 - x0) * u
            };
            let (y, d) = f(x);
            if !(y.is_finite() && d.is_finite() && d > 0.0) || (i > 0 && y <= t.y[i - 1]) {
                return None;
            }
            t.x[i] = x;
            t.y[i] = y;
            t.dxdy[i] = 1.0 / d;
        }
        Some(t)
    }

    /// The sample at the upper end, `(y, dy/dx)` at `x1`.
    pub(crate) fn last(&self) -> (f64, f64) {
        (self.y[NODES - 1], 1.0 / self.dxdy[NODES - 1])
    }

    /// The interpolated `x(y)`, or `None` outside the sampled range.
    pub(crate) fn guess(&self, y: f64) -> Option<f64> {
        if !(y >= self.y[0] && y <= self.y[NODES - 1]) {
            return None;
        }
        // Binary search for the interval [y_i, y_{i+1}] holding y.
        let (mut lo, mut hi) = (0, NODES - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.y[mid] <= y { lo = mid } else { hi = mid }
        }
        let h = self.y[hi] - self.y[lo];
        let t = (y - self.y[lo]) / h;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        Some(
            h00 * self.x[lo] + h10 * h * self.dxdy[lo] + h01 * self.x[hi] + h11 * h * self.dxdy[hi],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_a_smooth_function_closely() {
        let t = InverseTable::build(|x| (libm::sinh(x), libm::cosh(x)), 0.0, 2.0, false).unwrap();
        for i in 0..100 {
            let x = 2.0 * i as f64 / 99.0;
            let g = t.guess(libm::sinh(x)).unwrap();
            assert!((g - x).abs() < 1e-7, "{x}: {g}");
        }
        assert_eq!(t.guess(-1.0), None);
        assert!(InverseTable::build(|x| (-x, -1.0), 0.0, 1.0, true).is_none());
    }
}

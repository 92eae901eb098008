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
//!   analytic; octaves resolve the logarithm of `Lambda_R ~ ln(8/t)`. One
//!   more segment reaches below a right angle, psie from max(alpha, pi/4)
//!   to pi/2 (`t` to `min(3 pi/4, pi - alpha)`): a stiff rod reads its
//!   lightest loads there (1.55 rad at 6 N on the `stiff-coarse` set), and
//!   a spring's balance may lie there. h is analytic across it (the
//!   square root divided out at psie = alpha; the nearest singularities,
//!   t = 0 and psie = 0, at least 1.5 half-widths away: 1e-13 at 18 points).
//!
//! Both tables are interpolated at Chebyshev points from core's exact arm
//! solutions. Outside them (psie below max(alpha, pi/4) or within 7e-10
//! rad of pi, or a rod so flexible that `lbar sqrt(P1/B) > U_MAX`) the fit
//! falls back to [`fused_with_friction`] itself, so the result is always
//! core's.

use super::balance::{BalanceSearch, NetAt};
use super::friction::{FrictionFit, Slopes, fused_with_friction, need};
use super::fused::{Observation, Readings};
use super::length::{ACCEPT_REL, LeftSolve};
use crate::arms::Side as Branch;
use crate::arms::{Side, right_at};
use crate::error::{Error, Quantity, Result};
use crate::params::Scale;
use crate::poly::{Coeffs, Convert, derivative_f32, node, value, value_d1, value_f32};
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

/// What the left table holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LeftArm {
    /// Not built, or a scale whose table could not be built (a rod so
    /// short that its arm solutions fail): every fit is the exact one.
    /// First, so that [`FrictionInverter::EMPTY`] is all zero bits.
    Missing,
    /// alpha = 0: psi0 is 0 for every length.
    Flat,
    /// psi0(u) from the table.
    Table,
}

/// `psi0(u)` on equal segments of `[0, u_hi]`, evaluated at a length `a`
/// (m) with `u = a sqrt(P1/B)`.
#[derive(Debug, Clone, PartialEq)]
struct Left {
    segments: usize,
    /// dx/da: 2 / (segment width in u) times sqrt(P1/B) (1/m).
    per_m: f64,
    /// The same in single precision, for the steering derivatives.
    per_m_f32: f32,
    /// The last tabulated length (m).
    a_hi: f64,
    coeffs: [Coeffs<LEFT_N>; LEFT_SEGMENTS],
    /// The second and third derivatives' coefficients (they only steer
    /// Newton and predict its error).
    second: [[f32; LEFT_N - 2]; LEFT_SEGMENTS],
    third: [[f32; LEFT_N - 3]; LEFT_SEGMENTS],
}

/// psi0 (rad) and its first three derivatives in a (rad/m^k).
struct LeftPoint {
    psi0: f64,
    d1: f64,
    d2: f64,
    d3: f64,
}

impl Left {
    /// All zero (no segment).
    const EMPTY: Left = Left {
        segments: 0,
        per_m: 0.0,
        per_m_f32: 0.0,
        a_hi: 0.0,
        coeffs: [[0.0; LEFT_N]; LEFT_SEGMENTS],
        second: [[0.0; LEFT_N - 2]; LEFT_SEGMENTS],
        third: [[0.0; LEFT_N - 3]; LEFT_SEGMENTS],
    };

    /// The segments a table of `u_total` (capped at [`U_MAX`]) takes, and
    /// their width in u.
    fn plan(u_total: f64) -> (usize, f64) {
        let u_hi = u_total.min(U_MAX);
        let segments = (libm::ceil(u_hi / LEFT_WIDTH) as usize).clamp(1, LEFT_SEGMENTS);
        (segments, u_hi / segments as f64)
    }

    /// The normalised length at Chebyshev point `i` of segment `j` (of
    /// `width` in u), whose left arm is the node's value.
    fn node_target(j: usize, width: f64, i: usize) -> f64 {
        let lo = width * j as f64;
        node::<LEFT_N>(i, lo, lo + width)
    }

    /// Stores segment `j` from its coefficients, in place (no 9 KiB
    /// temporaries on the stack); the table is not usable until
    /// [`Left::finish`].
    fn store_segment(&mut self, j: usize, coeffs: &[f64]) {
        if let (Some(c), Some(c2), Some(c3)) = (
            self.coeffs.get_mut(j),
            self.second.get_mut(j),
            self.third.get_mut(j),
        ) {
            c.iter_mut().zip(coeffs).for_each(|(c, v)| *c = *v);
            *c2 = derivative_f32(c, 2);
            *c3 = derivative_f32(c, 3);
        }
    }

    /// Makes the filled table usable.
    fn finish(&mut self, u_per_m: f64, segments: usize, width: f64) {
        self.per_m = 2.0 / width * u_per_m;
        self.per_m_f32 = self.per_m as f32;
        self.a_hi = width * segments as f64 / u_per_m;
        self.segments = segments;
    }

    fn at(&self, a: f64) -> Option<LeftPoint> {
        if self.segments == 0 || !(0.0..=self.a_hi).contains(&a) {
            return None;
        }
        // x = (u - lo) 2/width - 1 on segment j = floor(u / width).
        let y = a * self.per_m;
        let j = ((0.5 * y) as usize).min(self.segments - 1);
        let x = y - (2 * j + 1) as f64;
        let (p, d) = value_d1(&self.coeffs[j], x);
        let (xs, k) = (x as f32, self.per_m_f32);
        let dd = value_f32(&self.second[j], xs) * k * k;
        let ddd = value_f32(&self.third[j], xs) * k * k * k;
        Some(LeftPoint {
            psi0: p,
            d1: d * self.per_m,
            d2: dd as f64,
            d3: ddd as f64,
        })
    }
}

/// `h(t) = Lambda_R / sqrt(psie - alpha)` on octaves of t = pi - psie.
#[derive(Debug, Clone, PartialEq)]
struct Right {
    /// The octaves, then the segment below pi/2 ([`Right::t_max`]).
    coeffs: [Coeffs<RIGHT_N>; RIGHT_SEGMENTS + 1],
    /// dh/dx (it only enters the standard deviations).
    slope: [[f32; RIGHT_N - 1]; RIGHT_SEGMENTS + 1],
    /// The largest tabulated t (rad): pi/2, or with the segment below
    /// pi/2, `min(3 pi/4, pi - alpha)`.
    t_max: f64,
}

/// Why the right table gives no arm at a length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    /// An arm too short to bend its tip past the table's lowest tip.
    Short,
    /// An arm bent to within 7e-10 rad of pi.
    Long,
    /// No table (or a value it does not hold).
    NoTable,
}

/// The longest left arm a fit may take (m): just short of the whole rod.
pub(super) fn travel_top(lbar: f64) -> f64 {
    lbar * (1.0 - 1e-12)
}

/// `2^k` for small integer k, exactly.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

impl Right {
    /// All zero.
    const EMPTY: Right = Right {
        coeffs: [[0.0; RIGHT_N]; RIGHT_SEGMENTS + 1],
        slope: [[0.0; RIGHT_N - 1]; RIGHT_SEGMENTS + 1],
        t_max: 0.0,
    };

    /// The end of the segment below pi/2 for a sleeve at `alpha_rad`: the
    /// right tip from max(alpha, pi/4) to pi/2 (a stiff rod's lightest
    /// loads, a spring's balance), `None` when alpha is pi/2.
    fn below_end(alpha_rad: f64) -> Option<f64> {
        let t = (PI - alpha_rad).min(0.75 * PI);
        (t > FRAC_PI_2 * (1.0 + 1e-9)).then_some(t)
    }

    /// The segment `k` spans in t (rad): an octave, or for `k =
    /// RIGHT_SEGMENTS` the one below pi/2 (to `below`).
    fn span(k: usize, below: f64) -> (f64, f64) {
        if k < RIGHT_SEGMENTS {
            let lo = FRAC_PI_2 * pow2(-(k as i32) - 1);
            (lo, 2.0 * lo)
        } else {
            (FRAC_PI_2, below)
        }
    }

    /// The value at Chebyshev point `i` of segment `k` ([`Right::span`]).
    fn node_value(s: &Scale, k: usize, i: usize) -> f64 {
        let (lo, hi) = Self::span(k, Self::below_end(s.alpha_rad()).unwrap_or(FRAC_PI_2));
        let t = node::<RIGHT_N>(i, lo, hi);
        let d = (FRAC_PI_2 - t) + s.comp_alpha;
        right_at(s, Side::Far, t).arm.length() / libm::sqrt(d)
    }

    /// Stores octave `k` from its coefficients.
    fn store_octave(&mut self, k: usize, coeffs: &[f64]) {
        if let (Some(c), Some(c1)) = (self.coeffs.get_mut(k), self.slope.get_mut(k)) {
            c.iter_mut().zip(coeffs).for_each(|(c, v)| *c = *v);
            *c1 = derivative_f32(c, 1);
        }
    }

    /// `(h, dh/dt)` at `t` in `(0, t_max]`, or `None` outside.
    fn at(&self, t: f64) -> Option<(f64, f64)> {
        let y = t * FRAC_2_PI;
        if y > 1.0 + 1e-15 && t <= self.t_max * (1.0 + 1e-15) {
            // Below pi/2: x = (t - mid) / half on [pi/2, t_max].
            let half = 0.5 * (self.t_max - FRAC_PI_2);
            let x = (t - (FRAC_PI_2 + half)) / half;
            let c = self.coeffs.get(RIGHT_SEGMENTS)?;
            let dh = value_f32(&self.slope[RIGHT_SEGMENTS], x as f32) as f64;
            return Some((value(c, x), dh / half));
        }
        if !(y > 0.0 && y <= 1.0 + 1e-15) {
            return None;
        }
        let e = ((y.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        let k = (-e - 1).max(0);
        let c = self.coeffs.get(k as usize)?;
        // x = (t - 1.5 lo) / (0.5 lo) with lo = 2^-(k+1) pi/2.
        let scale = pow2(k + 2) * FRAC_2_PI;
        let x = t * scale - 3.0;
        let dh = value_f32(&self.slope[k as usize], x as f32) as f64;
        Some((value(c, x), dh * scale))
    }
}

/// [`fused_with_friction`] from per-scale tables: for every reading the
/// same weight to within 1e-9 relative (2e-11 by construction of the
/// stopping rule, plus eps times the condition number, which bounds the
/// exact fit itself), the standard deviations to 1e-5 relative (their
/// slopes are single precision), at a cost of a few hundred floating-point
/// operations:
/// 27,000-38,000 instructions on a Cortex-M4F with its software double
/// arithmetic against 3.55 million for the exact fit (BENCHMARKS.md).
/// Build once per configuration (about 1,200 steps of half an arm
/// evaluation: 0.3 ms on a desktop, 35 million instructions on the M4F)
/// and keep: the tables take about 16.6 KiB (9.2 KiB left, 6.8 KiB right).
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
/// assert!((f.p2_n / exact.p2_n - 1.0).abs() < 1e-9);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionInverter {
    scale: Scale,
    /// sqrt(P1 / B) (1/m): u per metre of left arm.
    u_per_m: f64,
    left_arm: LeftArm,
    left: Left,
    /// False when it could not be built (every fit is then the exact one).
    right_ok: bool,
    right: Right,
    /// A build under way: the next step, and the left table's plan
    /// (segments, width in u; 0 segments when it is not to be tabulated).
    build: Option<Build>,
}

/// An incremental build: segment `next` of `left_segments` left segments
/// then [`RIGHT_SEGMENTS`] right octaves. Each step does one arm
/// evaluation (a Newton step of a left node, a right node) or a few rows
/// of a segment's coefficients, so that no step takes more than about
/// 45,000 instructions on a Cortex-M4F (BENCHMARKS.md).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Build {
    next: usize,
    /// The next point of the segment; its values so far.
    point: usize,
    values: [f64; RIGHT_N],
    left_segments: usize,
    left_width: f64,
    /// A left segment failed: the left table is left out.
    left_failed: bool,
    right_failed: bool,
    /// The left arm at the split of its branches: its value, then its
    /// slope.
    at_mid: Option<(f64, Option<f64>)>,
    /// The left node being solved.
    solve: Option<LeftSolve>,
    /// The last left node solved (its branch, unknown, slope and target):
    /// the next one's start.
    near: Option<((Branch, f64, f64), f64)>,
    /// The segment's coefficients under way.
    convert: Option<Convert<RIGHT_N>>,
}

/// `cos(pi i / (2 N))`, `i < N`, for the left and the right segments'
/// coefficients ([`crate::poly::quarter_cosines`], written out so that no
/// build step evaluates them; a test holds them to it bit for bit).
const QUARTER_LEFT: [f64; LEFT_N] = [
    1.0,
    0.9951847266721969,
    0.9807852804032304,
    0.9569403357322088,
    0.9238795325112867,
    0.881921264348355,
    0.8314696123025452,
    0.773010453362737,
    core::f64::consts::FRAC_1_SQRT_2,
    0.6343932841636455,
    0.5555702330196023,
    0.4713967368259978,
    0.38268343236508984,
    0.29028467725446233,
    0.19509032201612833,
    0.09801714032956077,
];
const QUARTER_RIGHT: [f64; RIGHT_N] = [
    1.0,
    0.9961946980917455,
    0.984807753012208,
    0.9659258262890683,
    0.9396926207859084,
    0.9063077870366499,
    0.8660254037844387,
    0.8191520442889918,
    0.766044443118978,
    core::f64::consts::FRAC_1_SQRT_2,
    0.6427876096865394,
    0.5735764363510462,
    0.5000000000000001,
    0.42261826174069944,
    0.3420201433256688,
    0.25881904510252096,
    0.17364817766693041,
    0.08715574274765814,
];

/// Rows of a segment's coefficients per build step.
const CONVERT_ROWS: usize = 4;

impl FrictionInverter {
    /// Builds the tables for this scale. A table whose exact arm solutions
    /// fail (degenerate scales, such as a rod of 1e-200 m) is left out and
    /// every fit is then the exact one.
    pub fn new(s: &Scale) -> Self {
        let mut f = Self::without_tables(s);
        f.rebuild(s);
        f
    }

    /// Storage for tables, all zero bits (so a `static` of it lies in .bss
    /// and is never built on a stack): no tables and no scale. Fill it
    /// with [`FrictionInverter::rebuild`] before use; until then every fit
    /// is refused by the exact fit's checks of its zero scale.
    pub const EMPTY: FrictionInverter = FrictionInverter::without_tables(&Scale::ZERO);

    /// No tables yet (every fit is the exact one) until
    /// [`FrictionInverter::rebuild`].
    pub const fn without_tables(s: &Scale) -> Self {
        FrictionInverter {
            scale: *s,
            u_per_m: 0.0,
            left_arm: LeftArm::Missing,
            left: Left::EMPTY,
            right_ok: false,
            right: Right::EMPTY,
            build: None,
        }
    }

    /// Rebuilds the tables in place for another scale: what an instrument
    /// calls on a configuration change, so that the 16 KiB of tables are
    /// never a temporary on its stack. The same as [`FrictionInverter::start_build`]
    /// and every [`FrictionInverter::build_step`] at once.
    pub fn rebuild(&mut self, s: &Scale) {
        self.start_build(s);
        while self.build_step() {}
    }

    /// Starts building the tables for `s` in steps: until the last
    /// [`FrictionInverter::build_step`], [`FrictionInverter::building`] is
    /// true and there are no tables (every fit would be the exact one, so
    /// an instrument does not weigh meanwhile). Each step interpolates one
    /// segment: about 1/70 of the build, a million instructions on a
    /// Cortex-M4F, so that an instrument keeps serving its link between
    /// steps.
    pub fn start_build(&mut self, s: &Scale) {
        self.scale = *s;
        self.u_per_m = libm::sqrt(s.p1_n() / s.b_nm2());
        let u_total = s.lbar_m() * self.u_per_m;
        self.right_ok = false;
        let tabulate = s.alpha_rad() != 0.0 && u_total.is_finite() && u_total > 1e-150;
        self.left_arm = if s.alpha_rad() == 0.0 {
            LeftArm::Flat
        } else {
            LeftArm::Missing
        };
        self.left.segments = 0;
        let (left_segments, left_width) = if tabulate {
            Left::plan(u_total)
        } else {
            (0, 0.0)
        };
        self.build = Some(Build {
            next: 0,
            point: 0,
            values: [0.0; RIGHT_N],
            left_segments,
            left_width,
            left_failed: false,
            right_failed: false,
            at_mid: None,
            solve: None,
            near: None,
            convert: None,
        });
    }

    /// Whether a build is under way.
    pub fn building(&self) -> bool {
        self.build.is_some()
    }

    /// Does the next step of a build (one arm evaluation, or a few rows
    /// of one segment's coefficients); `true` while steps remain.
    pub fn build_step(&mut self) -> bool {
        let Some(mut b) = self.build else {
            return false;
        };
        let s = self.scale;
        let left = b.next < b.left_segments;
        let (n, failed) = if left {
            (LEFT_N, b.left_failed)
        } else {
            (RIGHT_N, b.right_failed)
        };
        if failed {
            // A failed table: skip the rest of its segments.
            b.point = n;
        }
        if b.point < n {
            let v = if left {
                match self.left_node_step(&mut b) {
                    Some(v) => v,
                    None => {
                        self.build = Some(b);
                        return true;
                    }
                }
            } else {
                Some(Right::node_value(&s, b.next - b.left_segments, b.point))
            };
            match (v, b.values.get_mut(b.point)) {
                (Some(v), Some(slot)) if v.is_finite() => *slot = v,
                _ if left => b.left_failed = true,
                _ => b.right_failed = true,
            }
            b.point += 1;
            self.build = Some(b);
            return true;
        }
        if !failed {
            let quarter: &[f64] = if left { &QUARTER_LEFT } else { &QUARTER_RIGHT };
            let conv = b.convert.get_or_insert(Convert::new(n));
            let values = b.values.get(..n).unwrap_or(&[]);
            if conv.step(quarter, values, CONVERT_ROWS).is_none() {
                self.build = Some(b);
                return true;
            }
            if left {
                self.left.store_segment(b.next, conv.coefficients());
            } else {
                self.right
                    .store_octave(b.next - b.left_segments, conv.coefficients());
            }
        }
        b.convert = None;
        b.next += 1;
        b.point = 0;
        let below = Right::below_end(s.alpha_rad()).is_some() as usize;
        if b.next < b.left_segments + RIGHT_SEGMENTS + below {
            self.build = Some(b);
            return true;
        }
        if b.left_segments > 0 && !b.left_failed {
            self.left
                .finish(self.u_per_m, b.left_segments, b.left_width);
            self.left_arm = LeftArm::Table;
        }
        self.right_ok = !b.right_failed;
        self.right.t_max = Right::below_end(s.alpha_rad()).unwrap_or(FRAC_PI_2);
        self.build = None;
        false
    }

    /// One evaluation toward the left node `b.point` of segment `b.next`:
    /// `Some` with its psi0 (rad; `None` inside when it has no solution)
    /// once solved, `None` while its search goes on.
    fn left_node_step(&self, b: &mut Build) -> Option<Option<f64>> {
        let s = &self.scale;
        let at_mid = match b.at_mid {
            Some((v, Some(d))) => (v, d),
            // The first steps: the split between the branches.
            half => {
                b.at_mid = Some(LeftSolve::at_split_half(s, half.map(|h| h.0)));
                return None;
            }
        };
        let near = b.near;
        let target = Left::node_target(b.next, b.left_width, b.point);
        let solve = b.solve.take().unwrap_or_else(|| {
            // From the last node's solution, to first order: a step or two
            // of Newton's, and the last taken without evaluating its end.
            let guess = |side| {
                let (from, t) = near.filter(|((n, ..), _)| *n == side)?;
                Some((LeftSolve::predict(from, t, target), ACCEPT_REL))
            };
            LeftSolve::start(s, target, || at_mid, guess)
        });
        match solve.half_step(s) {
            LeftSolve::Solved {
                psi0,
                side,
                x,
                dlambda_dx,
            } => {
                b.near = Some(((side, x, dlambda_dx), target));
                Some(Some(psi0))
            }
            LeftSolve::Failed => Some(None),
            more => {
                b.solve = Some(more);
                None
            }
        }
    }

    /// Whether both tables were built (else [`FrictionInverter::fit`] is
    /// always the exact fit).
    pub fn has_tables(&self) -> bool {
        self.right_ok && self.left_arm != LeftArm::Missing
    }

    /// The scale the tables were built for.
    pub fn scale(&self) -> &Scale {
        &self.scale
    }

    /// The fit; errors as [`fused_with_friction`].
    pub fn fit(&self, r: &Readings) -> Result<FrictionFit> {
        self.fit_near(r, None)
    }

    /// The fit, with the Newton iteration on the sliding length started
    /// at `a_start_m` (m), typically the previous sample's fitted length:
    /// the same minimum, usually in one table evaluation instead of two.
    /// A start more than 10 sigma from the a_eq reading is ignored.
    pub fn fit_near(&self, r: &Readings, a_start_m: Option<f64>) -> Result<FrictionFit> {
        let start = a_start_m.map_or(Start::Cold, Start::Near);
        match self.tables_from(r, start, u16::MAX) {
            Ok(Some(Bounded::Fit(f))) => Ok(f),
            // Unbounded (at most 20 steps of 40 halvings), it finishes.
            Ok(Some(Bounded::Unfinished(_))) => Err(Error::NoConvergence),
            Ok(None) => fused_with_friction(&self.scale, r),
            Err(e) => Err(e),
        }
    }

    /// The fit from the tables within `evaluations` of the left table (at
    /// least two: the start's and one step's), for a caller whose time is bounded (the instrument's
    /// 1 kHz tick; an evaluation is about 7,000 instructions on a
    /// Cortex-M4F): the fit, or where the Newton iteration on the sliding
    /// length stands after them ([`Bounded::Unfinished`]), to go on from
    /// with [`Start::Resume`] on the next readings. `Ok(None)` where
    /// [`FrictionInverter::from_tables`] gives it. The same minimum as
    /// [`FrictionInverter::fit_near`] when it finishes.
    pub fn fit_bounded(
        &self,
        r: &Readings,
        start: Start,
        evaluations: u16,
    ) -> Result<Option<Bounded>> {
        self.tables_from(r, start, evaluations.max(2))
    }

    /// psi0 (rad) and its first three derivatives in a (per m^k) at `a`.
    fn left_at(&self, a: f64) -> Option<LeftPoint> {
        match self.left_arm {
            LeftArm::Flat => Some(LeftPoint {
                psi0: 0.0,
                d1: 0.0,
                d2: 0.0,
                d3: 0.0,
            }),
            LeftArm::Missing => None,
            LeftArm::Table => self.left.at(a),
        }
    }

    /// The left-tip angle (rad) of the quasi-static left arm at sliding
    /// length `a_m` (m), from the left table; `None` where it does not
    /// reach (or was not built).
    pub fn psi0_at(&self, a_m: f64) -> Option<f64> {
        self.left_at(a_m).map(|p| p.psi0)
    }

    /// The right arm under `p2_n` (N) at sliding length `a_m` (m): its tip
    /// angle psie (rad) and `g = Lambda_R'/Lambda_R` there (per rad), by
    /// safeguarded Newton on the right table (`ln Lambda_R` grows with
    /// psie). `Err(Short)` for an arm too short to bend its tip past the table's lowest tip
    /// (psie below the table), `Err(Long)` for one bent to within 7e-10
    /// rad of pi, `Err(NoTable)` without tables.
    fn right_arm_at(
        &self,
        p2_n: f64,
        a_m: f64,
        start: Option<f64>,
    ) -> core::result::Result<(f64, f64), Reach> {
        let s = &self.scale;
        if !self.right_ok {
            return Err(Reach::NoTable);
        }
        let target = libm::log((s.lbar_m() - a_m) * libm::sqrt(p2_n / s.b_nm2()));
        let lambda = |psie: f64| {
            let (h, dh) = self.right.at(PI - psie)?;
            let d = (psie - FRAC_PI_2) + s.comp_alpha;
            let g = 0.5 / d - dh / h;
            Some((libm::log(libm::sqrt(d) * h), g))
        };
        // Just inside the last octave (t = pi - psie rounds down there).
        let (mut lo, mut hi) = (PI - self.right.t_max, PI - 1.01 * FRAC_PI_2 * pow2(-31));
        let at = |x: f64| lambda(x).ok_or(Reach::NoTable);
        // From a nearby arm's tip (the previous step of a search): plain
        // Newton, a few steps, then the safeguarded search if it strays.
        if let Some(mut psie) = start.filter(|x| *x > lo && *x < hi) {
            for _ in 0..8 {
                let Ok((l, g)) = at(psie) else { break };
                let next = psie - (l - target) / g;
                if !(next > lo && next < hi && next.is_finite()) {
                    break;
                }
                if (next - psie).abs() <= 1e-13 {
                    return Ok((next, at(next)?.1));
                }
                psie = next;
            }
        }
        if at(lo)?.0 > target {
            return Err(Reach::Short);
        }
        if at(hi)?.0 < target {
            return Err(Reach::Long);
        }
        let mut psie = 0.5 * (lo + hi);
        for _ in 0..80 {
            let (l, g) = at(psie)?;
            let r = l - target;
            if r > 0.0 {
                hi = psie
            } else {
                lo = psie
            }
            let mut next = psie - r / g;
            if !(next > lo && next < hi && next.is_finite()) {
                next = 0.5 * (lo + hi);
            }
            if (next - psie).abs() <= 1e-13 {
                return Ok((next, at(next)?.1));
            }
            psie = next;
        }
        Err(Reach::NoTable)
    }

    /// The net axial force (N, positive toward a longer left arm) and its
    /// slope dF/da (N/m) under `p2_n` at sliding length `a_m`, from the
    /// tables. `None` where they do not reach.
    pub fn axial_force(&self, p2_n: f64, a_m: f64) -> Option<(f64, f64)> {
        self.axial_force_from(p2_n, a_m, None)
            .map(|(f, k, _)| (f, k))
    }

    /// [`FrictionInverter::axial_force`] with the right tip searched from
    /// `psie_start` (rad); the tip found too.
    fn axial_force_from(
        &self,
        p2_n: f64,
        a_m: f64,
        psie_start: Option<f64>,
    ) -> Option<(f64, f64, f64)> {
        let s = &self.scale;
        let lbar = s.lbar_m();
        if !(p2_n > 0.0 && a_m >= 0.0 && a_m < travel_top(lbar)) {
            return None;
        }
        let left = self.left_at(a_m)?;
        let (psie, g) = self.right_arm_at(p2_n, a_m, psie_start).ok()?;
        let p1 = s.p1_n();
        let (sin0, cos0) = libm::sincos(left.psi0);
        let (sin_e, cos_e) = libm::sincos(psie);
        let force = p1 * cos0 + p2_n * cos_e;
        let slope = -p1 * sin0 * left.d1 + p2_n * sin_e / ((lbar - a_m) * g);
        (force.is_finite() && slope.is_finite()).then_some((force, slope, psie))
    }

    /// The frictionless balance under `p2_n` (N): the sliding length (m)
    /// nearest `a_start_m` (the rod's length now) where the axial force,
    /// less a centring spring's `k (a - a_rest)` (`spring`: stiffness N/m
    /// and rest length m; `(0, 0)` for none), vanishes, with the slope of
    /// that net force there (N/m; positive: unstable). Found by stepping
    /// out from the start in doubling strides to a sign change, then
    /// Newton's method kept inside the bracket. `None` when there is no
    /// balance on the travel (a weight below the minimum) or the tables do
    /// not reach.
    pub fn balance(&self, p2_n: f64, a_start_m: f64, spring: (f64, f64)) -> Option<(f64, f64)> {
        self.balance_from(p2_n, a_start_m, spring, None)
    }

    /// [`FrictionInverter::balance`] with the right tip at the start
    /// length known (`psie_start_rad`, the reading): the search then
    /// starts at its answer's arm. The whole of a [`BalanceSearch`].
    pub fn balance_from(
        &self,
        p2_n: f64,
        a_start_m: f64,
        spring: (f64, f64),
        psie_start_rad: Option<f64>,
    ) -> Option<(f64, f64)> {
        let mut search = BalanceSearch::new(self, p2_n, a_start_m, spring, psie_start_rad);
        loop {
            if let Some(r) = search.step(self) {
                return r;
            }
        }
    }

    /// The span of the right table in `t = pi - psie` (rad).
    pub(super) fn right_span(&self) -> (f64, f64) {
        // Just inside the last octave (t rounds down there), and the
        // table's lowest tip (no table: an empty span).
        let lo = 1.01 * FRAC_PI_2 * pow2(-31);
        (lo, self.right.t_max.max(lo))
    }

    /// The right tip (rad) under `p2_n` (N) at sliding length `a_m` (m),
    /// by a search on the right table; at the table's end where the arm is
    /// shorter or longer than it reaches.
    pub(super) fn right_tip(&self, p2_n: f64, a_m: f64) -> Option<f64> {
        let (lo, hi) = self.right_span();
        match self.right_arm_at(p2_n, a_m, None) {
            Ok((psie, _)) => Some(psie),
            Err(Reach::Short) => Some(PI - hi),
            Err(Reach::Long) => Some(PI - lo),
            Err(Reach::NoTable) => None,
        }
    }

    /// The net axial force under `p2_n` (N) less a spring's `k (a -
    /// a_rest)` (`spring`), at the right tip `t = pi - psie` (rad): the
    /// right table gives the arm's length, hence the sliding length, and
    /// the left table the left arm there (no search).
    pub(super) fn net_at(&self, p2_n: f64, t: f64, (k, rest): (f64, f64)) -> NetAt {
        let s = &self.scale;
        if !self.right_ok || p2_n.is_nan() || p2_n <= 0.0 {
            return NetAt::Unknown;
        }
        let Some((h, dh)) = self.right.at(t) else {
            return NetAt::Unknown;
        };
        // psie - alpha, exact where the arm is straight.
        let d = (FRAC_PI_2 - t) + s.comp_alpha;
        if d.is_nan() || d <= 0.0 {
            return NetAt::Unknown;
        }
        let lbar = s.lbar_m();
        let ell = libm::sqrt(d) * h * libm::sqrt(s.b_nm2() / p2_n);
        let a = lbar - ell;
        if a < 0.0 {
            return NetAt::BeforeTravel;
        }
        if a >= travel_top(lbar) {
            return NetAt::PastTravel;
        }
        let Some(left) = self.left_at(a) else {
            return NetAt::Unknown;
        };
        // d ln(Lambda_R)/d psie; a grows with t as the right arm shortens.
        let g = 0.5 / d - dh / h;
        let da_dt = ell * g;
        let p1 = s.p1_n();
        let (sin0, cos0) = libm::sincos(left.psi0);
        // sin psie = sin t, cos psie = -cos t.
        let (sin_t, cos_t) = libm::sincos(t);
        let net_n = p1 * cos0 - p2_n * cos_t - k * (a - rest);
        let dn_da = -p1 * sin0 * left.d1 + p2_n * sin_t / da_dt - k;
        let dn_dt = dn_da * da_dt;
        if net_n.is_finite() && dn_da.is_finite() && dn_dt.is_finite() {
            NetAt::Force {
                net_n,
                dn_dt,
                dn_da,
                a_m: a,
                da_dt,
            }
        } else {
            NetAt::Unknown
        }
    }

    /// The fit from the tables alone: `Ok(None)` where they do not reach
    /// (psie below pi/2 or within 7e-10 rad of pi, u beyond the left
    /// table, a_eq off the travel, a fit at an end stop, a covariance that
    /// overflows), where [`FrictionInverter::fit`] calls the exact fit.
    pub fn from_tables(&self, r: &Readings) -> Result<Option<FrictionFit>> {
        Ok(match self.tables_from(r, Start::Cold, u16::MAX)? {
            Some(Bounded::Fit(f)) => Some(f),
            _ => None,
        })
    }

    /// The fitted sliding length (m), the left arm there and the Newton
    /// steps taken: Newton on the half chi-square of the a_eq reading (its
    /// weight `wa` = 1/sigma^2) and, when given with its weight, the psi0
    /// reading, from `start`, within `evaluations` of the left table
    /// (`Slide::Unfinished` where they ran out). `None` where the left
    /// table does not reach.
    fn sliding_length(
        &self,
        (am, wa): (Observation, f64),
        with_psi0: Option<(Observation, f64)>,
        start: Start,
        evaluations: u16,
    ) -> Option<Slide> {
        let lbar = self.scale.lbar_m();
        let a_top = travel_top(lbar);
        let from = match start {
            Start::Near(x) if (x - am.value).abs() <= 10.0 * am.sigma => x,
            Start::Resume(p) if p.a_eq_m.is_finite() => p.a_eq_m,
            _ => am.value,
        };
        // A resumed line search goes on halving where it stopped.
        let mut skip = match start {
            Start::Resume(p) => p.halvings.min(40),
            _ => 0,
        };
        let mut a = crate::clamp(from, 0.0, a_top);
        let mut iterations = 0u8;
        let mut left = self.left_at(a)?;
        let mut left_evals = evaluations.saturating_sub(1);
        if let Some((l, w0)) = with_psi0 {
            let half_chi2 = |a: f64, p: f64| {
                0.5 * (wa * (am.value - a) * (am.value - a) + w0 * (l.value - p) * (l.value - p))
            };
            // Half chi-square at `a`, formed only when a long step needs it.
            let mut phi = None;
            loop {
                iterations += 1;
                let LeftPoint {
                    psi0: p,
                    d1,
                    d2,
                    d3,
                } = left;
                let res = l.value - p;
                let grad = wa * (am.value - a) + w0 * res * d1;
                // Newton where the curvature is safely positive, else
                // Gauss-Newton; halved until the chi-square does not grow.
                let gn = wa + w0 * d1 * d1;
                let newton = gn - w0 * res * d2;
                let quadratic = newton > 1e-3 * gn;
                let mut step = grad / if quadratic { newton } else { gn };
                // Newton's error after this step is (phi'''/(2 phi'')) step^2
                // with phi''' = w0 (3 psi0' psi0'' - res psi0'''). When that
                // is below 1e-11 of the right arm (2e-11 of P2) and the step is short on
                // the table's scale, take the step without evaluating the
                // table again: psi0 and its slope carried to first order.
                let short = (step * self.u_per_m).abs() <= 1e-3;
                if quadratic && short {
                    let third = w0 * (3.0 * d1 * d2 - res * d3);
                    if (third * step * step).abs() <= 2e-11 * newton * (lbar - a) {
                        let next = crate::clamp(a + step, 0.0, a_top);
                        let dx = next - a;
                        a = next;
                        left = LeftPoint {
                            psi0: p + d1 * dx,
                            d1: d1 + d2 * dx,
                            d2,
                            d3,
                        };
                        break;
                    }
                }
                let first = core::mem::take(&mut skip);
                step *= pow2(-(first as i32));
                let mut accepted = None;
                for h in first..40 {
                    if left_evals == 0 {
                        return Some(Slide::Unfinished(Partial {
                            a_eq_m: a,
                            halvings: h,
                        }));
                    }
                    left_evals -= 1;
                    let next = crate::clamp(a + step, 0.0, a_top);
                    let p = self.left_at(next)?;
                    // Short Newton steps (a thousandth of the table's scale)
                    // stay where the quadratic model holds, and steps below
                    // 1e-8 lbar are where chi-square differences are rounding
                    // and cannot rank them: both taken as they are.
                    if (quadratic && short) || (next - a).abs() <= 1e-8 * lbar {
                        accepted = Some((next, p, None));
                        break;
                    }
                    let here = *phi.get_or_insert_with(|| half_chi2(a, left.psi0));
                    let f = half_chi2(next, p.psi0);
                    if f <= here {
                        accepted = Some((next, p, Some(f)));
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
            // Two readings: the fit is exact at the measured length.
            iterations = 1;
            let measured = crate::clamp(am.value, 0.0, a_top);
            if a != measured {
                if left_evals == 0 {
                    return Some(Slide::Unfinished(Partial {
                        a_eq_m: a,
                        halvings: 0,
                    }));
                }
                a = measured;
                left = self.left_at(a)?;
            }
        }
        Some(Slide::Done(a, left, iterations))
    }

    fn tables_from(&self, r: &Readings, start: Start, evaluations: u16) -> Result<Option<Bounded>> {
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
        if !(psie >= PI - self.right.t_max && psie < PI && on_travel) {
            return Ok(None);
        }
        let t = PI - psie;
        let Some((h, dh)) = self.right.at(t).filter(|_| self.right_ok) else {
            return Ok(None);
        };
        let a_top = travel_top(lbar);
        let wa = 1.0 / (am.sigma * am.sigma);
        let with_psi0 = l.map(|l| (l, 1.0 / (l.sigma * l.sigma)));
        let (a, left, iterations) =
            match self.sliding_length((am, wa), with_psi0, start, evaluations) {
                Some(Slide::Done(a, left, iterations)) => (a, left, iterations),
                Some(Slide::Unfinished(p)) => return Ok(Some(Bounded::Unfinished(p))),
                None => return Ok(None),
            };
        // A fit of the length at an end of the travel (an end stop) is the
        // exact fit's; without psi0 the length is the reading's, as there.
        if with_psi0.is_some() && (a <= 1e-12 * lbar || a >= a_top) {
            return Ok(None);
        }
        let LeftPoint {
            psi0, d1: dpsi0_da, ..
        } = left;
        // The right arm at the fitted length: P2 = B d h^2 / (lbar - a)^2.
        let d = (psie - FRAC_PI_2) + s.comp_alpha;
        let arm = lbar - a;
        let per_arm = 1.0 / arm;
        let p2 = s.b_nm2() * d * h * h * (per_arm * per_arm);
        // g = Lambda_R'/Lambda_R (per rad of psie) = 1/(2d) - h'/h.
        let g = 0.5 / d - dh / h;
        // Information on the sliding length from a_eq and psi0 (1/m^2);
        // psie carries none once P2 is free.
        let (mut info_a, mut chi2) = (wa, wa * (am.value - a) * (am.value - a));
        let mut from_l = 0.0;
        if let Some((l, w0)) = with_psi0 {
            let w0d1 = w0 * dpsi0_da;
            info_a += w0d1 * dpsi0_da;
            chi2 += w0 * (l.value - psi0) * (l.value - psi0);
            from_l = (l.value * w0d1).abs();
        }
        let var_a = 1.0 / info_a;
        if !(p2.is_finite() && p2 > 0.0 && g.is_finite() && g > 0.0 && var_a.is_finite()) {
            return Ok(None);
        }
        // The covariance of (P2, a) in closed form (the inverse of the
        // exact fit's normal matrix): with dP2/dpsie = 2 P2 g and
        // dP2/da = 2 P2 / (lbar - a),
        // var P2 = (2 P2 g sigma_e)^2 + (2 P2/(lbar - a))^2 var a,
        // cov(P2, a) = (2 P2/(lbar - a)) var a.
        let (dp_de, dp_da) = (2.0 * p2 * g, 2.0 * p2 * per_arm);
        let from_e = dp_de * e.sigma;
        let var_p2 = from_e * from_e + dp_da * dp_da * var_a;
        // The exact fit's normal matrix has determinant info_a / from_e^2;
        // where that over- or underflows the exact fit decides.
        let det = info_a / (from_e * from_e);
        if !(det.is_finite() && det > 0.0) {
            return Ok(None);
        }
        let condition =
            (psie * 2.0 * g).abs() + 2.0 * per_arm * ((am.value * wa).abs() + from_l) * var_a;
        // The held force and its gradient in (P2, a).
        let p1 = s.p1_n();
        let (cos0, cos_psie) = (libm::cos(psi0), -libm::sin(psie - FRAC_PI_2));
        let sin0 = libm::sqrt((1.0 - cos0) * (1.0 + cos0));
        let sin_psie = libm::sqrt((1.0 - cos_psie) * (1.0 + cos_psie));
        let force = p1 * cos0 + p2 * cos_psie;
        let gp = cos_psie - sin_psie / (2.0 * g);
        let ga = -p1 * sin0 * dpsi0_da + p2 * sin_psie * per_arm / g;
        let along = gp * dp_da + ga;
        let var_f = gp * gp * from_e * from_e + along * along * var_a;
        // a = var_a (wa a_eq + w0 d1 psi0 + ...) at the solution, so P2
        // moves with each reading through dP2/da.
        let slopes = Slopes {
            psie_n_per_rad: dp_de,
            a_eq_n_per_m: dp_da * var_a * wa,
            psi0_n_per_rad: with_psi0.map_or(0.0, |(_, w0)| dp_da * var_a * w0 * dpsi0_da),
        };
        let fit = FrictionFit {
            slopes,
            p2_n: p2,
            sigma_n: libm::sqrt(var_p2),
            friction_n: force,
            friction_sigma_n: libm::sqrt(var_f.max(0.0)),
            a_eq_m: a,
            chi2,
            dof: l.is_some() as u8,
            condition,
            iterations,
        };
        Ok(fit.is_finite().then_some(Bounded::Fit(fit)))
    }
}

/// Where a fit's Newton iteration on the sliding length starts
/// ([`FrictionInverter::fit_bounded`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// At the a_eq reading.
    Cold,
    /// At this length (m), typically the previous sample's fitted one;
    /// at the reading when it is more than 10 sigma from it.
    Near(f64),
    /// Where an unfinished fit stopped ([`Bounded::Unfinished`]),
    /// wherever the reading is.
    Resume(Partial),
}

/// Where an unfinished fit's iteration stands: the sliding length it
/// reached and how far its line search had shortened the step there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partial {
    a_eq_m: f64,
    halvings: u8,
}

impl Partial {
    /// The sliding length the iteration reached (m).
    pub fn a_eq_m(&self) -> f64 {
        self.a_eq_m
    }
}

/// A bounded fit's outcome ([`FrictionInverter::fit_bounded`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounded {
    /// The fit, finished.
    Fit(FrictionFit),
    /// Its table evaluations ran out: no weight yet; the iteration goes
    /// on from here with [`Start::Resume`].
    Unfinished(Partial),
}

/// Where the fit of the sliding length ended.
enum Slide {
    /// The fitted length (m), the left arm there, the Newton steps taken.
    Done(f64, LeftPoint, u8),
    /// Its evaluations ran out there.
    Unfinished(Partial),
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::invert::length::solve_left_arm;
    use crate::poly::{coefficients, quarter_cosines};

    /// The segment below pi/2 (a stiff rod's lightest loads) holds the
    /// right arm to rounding, down to max(alpha, pi/4), for every sleeve.
    #[test]
    fn the_right_table_reaches_below_a_right_angle() {
        for alpha_deg in [0.0, 10.0, 30.0, 44.0, 50.0, 80.0, 89.9, 90.0] {
            let s = Scale::new(f64::to_radians(alpha_deg), 5.0, 0.1, 0.5, 0.1).unwrap();
            let inv = FrictionInverter::new(&s);
            let t_max = inv.right.t_max;
            let want = (PI - s.alpha_rad()).min(0.75 * PI);
            if alpha_deg < 90.0 {
                assert_eq!(t_max, want, "{alpha_deg}");
            } else {
                assert_eq!(t_max, FRAC_PI_2);
            }
            let mut worst = 0.0f64;
            for i in 0..=400 {
                let t = FRAC_PI_2 + (t_max - FRAC_PI_2) * i as f64 / 400.0;
                let d = (FRAC_PI_2 - t) + s.comp_alpha;
                if d <= 0.0 {
                    continue;
                }
                let exact = right_at(&s, Side::Far, t).arm.length() / libm::sqrt(d);
                let (h, _) = inv.right.at(t).unwrap();
                worst = worst.max((h / exact - 1.0).abs());
            }
            assert!(worst < 1e-13, "alpha {alpha_deg}: {worst:e}");
            assert_eq!(inv.right.at(t_max * (1.0 + 1e-14)), None);
        }
    }

    #[test]
    fn the_written_out_cosines_are_libms() {
        assert_eq!(QUARTER_LEFT, quarter_cosines::<LEFT_N>());
        assert_eq!(QUARTER_RIGHT, quarter_cosines::<RIGHT_N>());
    }

    /// The build's warm-started node solves give the table whole solves
    /// give (to a few ulp at its nodes); its coefficients in pieces are
    /// one conversion's.
    #[test]
    fn the_stepped_build_is_the_whole_one() {
        for alpha_deg in [0.5, 30.0, 60.0, 89.0] {
            let s = Scale::new(f64::to_radians(alpha_deg), 5.0, 0.1, 0.5, 0.1).unwrap();
            let inv = FrictionInverter::new(&s);
            let (segments, width) = Left::plan(s.lbar_m() * inv.u_per_m);
            assert_eq!(inv.left.segments, segments);
            for j in 0..segments {
                let mut v = [0.0; LEFT_N];
                for (i, v) in v.iter_mut().enumerate() {
                    *v = solve_left_arm(&s, Left::node_target(j, width, i))
                        .unwrap()
                        .psi0;
                }
                // The coefficients are ill-conditioned in the last bits:
                // compare the table's values at its nodes.
                for (i, v) in v.iter().enumerate() {
                    let a = Left::node_target(j, width, i) / inv.u_per_m;
                    let got = inv.left.at(a).unwrap().psi0;
                    assert!(
                        (got / v - 1.0).abs() < 2e-15,
                        "{alpha_deg} {j} {i}: {got:e} {v:e}"
                    );
                }
            }
            let below = Right::below_end(s.alpha_rad()).is_some() as usize;
            for k in 0..RIGHT_SEGMENTS + below {
                let mut v = [0.0; RIGHT_N];
                for (i, v) in v.iter_mut().enumerate() {
                    *v = Right::node_value(&s, k, i);
                }
                assert_eq!(inv.right.coeffs[k], coefficients(&v), "{alpha_deg} {k}");
            }
        }
    }

    /// The balance from the tables against the forward model's a_eq, from
    /// starts on either side (and, a step at a time, within 40 steps from
    /// the right tip at the start); the force and its slope against core's
    /// exact axial state.
    #[test]
    fn the_balance_is_the_forward_models() {
        for alpha_deg in [0.0, 30.0, 60.0, 90.0] {
            let s = Scale::new(f64::to_radians(alpha_deg), 5.0, 0.1, 0.5, 0.1).unwrap();
            let inv = FrictionInverter::new(&s);
            for p2 in [4.7, 6.0, 8.0, 12.0, 20.0] {
                let Ok(e) = crate::equilibrium(&s, p2) else {
                    continue;
                };
                for start in [0.01, e.a_eq_m, 0.45] {
                    let (a, k) = inv.balance(p2, start, (0.0, 0.0)).unwrap_or_else(|| {
                        panic!(
                            "alpha {alpha_deg}, {p2} N from {start}: no balance (a_eq {})",
                            e.a_eq_m
                        )
                    });
                    assert!(
                        (a - e.a_eq_m).abs() < 1e-9,
                        "alpha {alpha_deg}, {p2} N from {start}: {a} vs {}",
                        e.a_eq_m
                    );
                    let exact = crate::axial_state(&s, p2, a).unwrap().stiffness_n_per_m;
                    assert!((k - exact).abs() < 1e-6 * exact, "{k} vs {exact}");
                    // The search a step at a time from the tip there (as
                    // the instrument runs it): the same balance, soon.
                    let tip = crate::axial_state(&s, p2, start).ok().map(|x| x.psie_rad);
                    let mut b = BalanceSearch::new(&inv, p2, start, (0.0, 0.0), tip);
                    let steps = (1..40).find(|_| b.step(&inv).is_some());
                    let Some(Some((a1, _))) = b.result() else {
                        panic!("alpha {alpha_deg}, {p2} N from {start}: {steps:?} steps")
                    };
                    assert!((a1 - e.a_eq_m).abs() < 1e-9, "{a1} vs {}", e.a_eq_m);
                }
                for a in [0.05, 0.2, 0.4] {
                    let x = crate::axial_state(&s, p2, a).unwrap();
                    let Some((f, k)) = inv.axial_force(p2, a) else {
                        // Only where the right arm is too short to bend
                        // past the table's lowest tip.
                        assert!(x.psie_rad < PI - inv.right.t_max + 1e-9, "{a}");
                        continue;
                    };
                    assert!(
                        (f - x.force_n).abs() < 1e-8 * p2,
                        "alpha {alpha_deg} p2 {p2} a {a}: {f} vs {} (psie exact {})",
                        x.force_n,
                        x.psie_rad
                    );
                    assert!(
                        (k - x.stiffness_n_per_m).abs() < 1e-6 * x.stiffness_n_per_m.abs().max(1.0)
                    );
                }
            }
            // With a spring stiffer than dF/da the balance is the root of
            // F(a) - k (a - a_rest), found directly, and stable.
            if let Ok(e) = crate::equilibrium(&s, 8.0) {
                // dF/da grows with a: the shifted balance needs margin.
                let k = 3.0
                    * crate::axial_state(&s, 8.0, e.a_eq_m)
                        .unwrap()
                        .stiffness_n_per_m;
                let rest = e.a_eq_m + 0.002;
                let (a, slope) = inv.balance(8.0, 0.2, (k, rest)).unwrap_or_else(|| {
                    panic!("alpha {alpha_deg}: no spring balance, a_eq {}", e.a_eq_m)
                });
                let g = |x: f64| crate::axial_state(&s, 8.0, x).unwrap().force_n - k * (x - rest);
                assert!(g(a).abs() < 1e-9, "alpha {alpha_deg}: {}", g(a));
                assert!(slope < 0.0, "stable: {slope}");
                // F > 0 beyond the free balance: the spring balance lies
                // beyond its rest length.
                assert!(a > rest, "{a}");
            }
            // Below the minimum weight there is no balance on the travel.
            if alpha_deg < 90.0 {
                let pmin = crate::range::p2_min(&s).unwrap().unwrap();
                assert_eq!(
                    inv.balance(0.9 * pmin, 0.2, (0.0, 0.0)),
                    None,
                    "alpha {alpha_deg}"
                );
            }
        }
    }

    /// Worst |psi0 error| (rad) of the left table and worst relative error of
    /// h on a fine grid between the nodes.
    fn table_errors(s: &Scale) -> (f64, f64) {
        let inv = FrictionInverter::new(s);
        let mut worst_l = 0.0f64;
        if inv.left_arm == LeftArm::Table {
            let left = &inv.left;
            for i in 0..=4000 {
                let a = left.a_hi * i as f64 / 4000.0;
                let exact = solve_left_arm(s, a * inv.u_per_m).unwrap().psi0;
                let got = left.at(a).unwrap().psi0;
                worst_l = worst_l.max((got - exact).abs());
            }
        }
        let mut worst_r = 0.0f64;
        for i in 0..=4000 {
            let t = FRAC_PI_2 * libm::pow(2.0, -31.0 * i as f64 / 4000.0);
            let d = (FRAC_PI_2 - t) + s.comp_alpha;
            let exact = right_at(s, Side::Far, t).arm.length() / libm::sqrt(d);
            let (got, _) = inv.right.at(t).unwrap();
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

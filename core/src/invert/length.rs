//! Mode 2: the weight from the sliding length a_eq alone (section 7.1,
//! steps i-iii).
//!
//! i) `a_eq sqrt(P1/B) = Lambda_L(psi0)` gives psi0 (one monotone root in
//!    `w = sqrt(alpha - psi0)`);
//! ii) the balance (213) gives `P2 = P1 cos psi0 / sin q`, `q = psie - pi/2`;
//! iii) the right arm (215)2 becomes, with that P2,
//!    `h(q) = Lambda_R(q) sqrt(sin q) - (lbar - a_eq) sqrt(P1 cos psi0 / B) = 0`,
//!    increasing from `h(0) < 0` to `+inf` at q = pi/2 (one root in
//!    `v = sqrt(q)`).

use super::table::InverseTable;
use super::{Estimate, Gradient};
use crate::arm::Arm;
use crate::arms::{
    Left, Right, Side, left_arm_only, left_at, left_near_fast, right_at, right_fast,
};
use crate::error::{Error, Problem, Quantity, Result};
use crate::forward::{derivatives, equilibrium_at};
use crate::params::Scale;
use crate::roots::{Newton, newton_accepting, newton_increasing};
use core::f64::consts::FRAC_PI_2;

/// Lower end of the logarithmic variables: ln(1e-300). An angle below
/// 1e-300 rad would mean an arm longer than ~690 sqrt(B/P), far beyond any
/// rod; the bracket stays finite so bisection always has a midpoint.
const LOG_FLOOR: f64 = -690.0;

/// Span of the far-side tables in ln(angle) below the split point.
const FAR_SPAN: f64 = 36.0;

/// Newton steps below this fraction of the unknown are taken without a
/// further evaluation when the start came from a table (see
/// [`newton_accepting`]).
pub(crate) const ACCEPT_REL: f64 = 4e-9;

// The four monotone branches, as (y, dy/dx) of their unknown. Near sides:
// y = the arm function itself; far sides: y = -(the arm function), so that
// every branch increases in its unknown.

/// Left arm, near side: `Lambda_L` against `w = sqrt(alpha - psi0)`.
fn left_near(s: &Scale, w: f64) -> (f64, f64) {
    let b = LeftBranch::at(s, Side::Near, w);
    (b.arm.length(), b.slope())
}

/// Left arm, far side: `-Lambda_L` against `z = ln(psi0)`.
fn left_far(s: &Scale, z: f64) -> (f64, f64) {
    let b = LeftBranch::at(s, Side::Far, z);
    (-b.arm.length(), b.slope())
}

/// The left arm at a branch's unknown (`w = sqrt(alpha - psi0)` near,
/// `z = ln(psi0)` far) and `dpsi0/dx` there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LeftBranch {
    arm: Arm,
    dtip_dx: f64,
}

impl LeftBranch {
    fn at(s: &Scale, side: Side, x: f64) -> Self {
        match side {
            Side::Near => LeftBranch {
                arm: left_near_fast(s, x),
                dtip_dx: -2.0 * x,
            },
            Side::Far => {
                let p = libm::exp(x);
                LeftBranch {
                    arm: left_arm_only(s, p, s.alpha_rad() - p),
                    dtip_dx: -p,
                }
            }
        }
    }

    /// The slope in the branch's unknown of [`left_near`]'s or
    /// [`left_far`]'s value (both increase).
    fn slope(&self) -> f64 {
        self.dtip_dx * self.arm.dlength_dtip()
    }
}

/// Right arm, near side: `Lambda_R sqrt(sin q)` against `v = sqrt(q)`.
fn right_near(s: &Scale, v: f64) -> (f64, f64) {
    let (arm, sin_q, cos_q) = right_fast(s, Side::Near, v);
    let (l, d) = (arm.length(), arm.dlength_dtip());
    let root = libm::sqrt(sin_q);
    let v_over_root = if v == 0.0 { 1.0 } else { v / root };
    (l * root, -2.0 * v * d * root + l * cos_q * v_over_root)
}

/// Right arm, far side: `-Lambda_R sqrt(cos eps)` against `z = ln(eps)`.
fn right_far(s: &Scale, z: f64) -> (f64, f64) {
    let e = libm::exp(z);
    let (arm, cos_e, sin_e) = right_fast(s, Side::Far, e);
    let (l, d) = (arm.length(), arm.dlength_dtip());
    let root = libm::sqrt(cos_e);
    (-l * root, e * (-d * root + l * sin_e / (2.0 * root)))
}

/// Split points of the brackets: `w = sqrt(alpha/2)` and `v = sqrt(pi/4)`.
fn splits(s: &Scale) -> (f64, f64) {
    (
        libm::sqrt(0.5 * s.alpha_rad()),
        libm::sqrt(0.25 * core::f64::consts::PI),
    )
}

/// Starting tables for mode 2 on one scale (they depend on alpha only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tables {
    left_near: Option<InverseTable>,
    left_far: Option<InverseTable>,
    right_near: Option<InverseTable>,
    right_far: Option<InverseTable>,
}

impl Tables {
    pub(crate) fn new(s: &Scale) -> Self {
        let (w_mid, v_mid) = splits(s);
        let quarter = 0.25 * core::f64::consts::PI;
        let left = s.alpha_rad() > 0.0;
        let z_left = libm::log(0.5 * s.alpha_rad());
        let z_right = libm::log(quarter);
        Tables {
            left_near: left
                .then(|| InverseTable::build(|w| left_near(s, w), 1e-6 * w_mid, w_mid, false))
                .flatten(),
            left_far: left
                .then(|| InverseTable::build(|z| left_far(s, z), z_left - FAR_SPAN, z_left, true))
                .flatten(),
            right_near: InverseTable::build(|v| right_near(s, v), 1e-6 * v_mid, v_mid, false),
            right_far: InverseTable::build(|z| right_far(s, z), z_right - FAR_SPAN, z_right, true),
        }
    }
}

/// Newton on one branch from a table guess (if any) or a default start.
fn on_branch(
    f: impl Fn(f64) -> (f64, f64),
    shift: f64,
    lo: f64,
    hi: f64,
    table: Option<&InverseTable>,
    default: (f64, Option<(f64, f64)>),
) -> Result<f64> {
    let g = |x: f64| {
        let (y, d) = f(x);
        (y - shift, d)
    };
    match table.and_then(|t| t.guess(shift)) {
        Some(x0) => newton_accepting(g, lo, hi, x0, None, ACCEPT_REL),
        None => newton_increasing(g, lo, hi, default.0, default.1.map(|(y, d)| (y - shift, d))),
    }
}

/// The left arm (alpha > 0) whose normalised length is `target`.
pub(crate) fn solve_left_arm(s: &Scale, target: f64) -> Result<Left> {
    solve_left(s, target, None)
}

/// [`solve_left_arm`] one arm evaluation at a time: the search, or its
/// end. What a table built in bounded steps holds between its steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LeftSolve {
    /// Evaluate the branch at the search's `x` and feed it.
    Search {
        /// The branch: near (in `w`) or far (in `z = ln psi0`).
        side: Side,
        /// `Lambda_L` sought.
        target: f64,
        newton: Newton,
        /// The branch's value at the search's `x` and the arm there, its
        /// slope still to come ([`LeftSolve::half_step`]).
        value: Option<(f64, LeftBranch)>,
    },
    /// Solved: the tip angle psi0 (rad), and the branch, its unknown and
    /// `dLambda_L/dx` there (a start for a nearby target:
    /// [`LeftSolve::predict`]).
    Solved {
        psi0: f64,
        side: Side,
        x: f64,
        dlambda_dx: f64,
    },
    /// No solution.
    Failed,
}

/// The left arm's length on one branch, shifted so that its root is the
/// solution: `Lambda_L - target` near, `target - Lambda_L` far.
fn left_branch_value(side: Side, target: f64, b: &LeftBranch) -> f64 {
    match side {
        Side::Near => b.arm.length() - target,
        Side::Far => target - b.arm.length(),
    }
}

impl LeftSolve {
    /// The split point's value `left_near(w_mid)` (the start of a search on
    /// the near branch, and the test of which branch holds a target).
    pub(crate) fn at_split(s: &Scale) -> (f64, f64) {
        left_near(s, splits(s).0)
    }

    /// [`LeftSolve::at_split`] in halves: its value with no slope, or
    /// with the value in hand, both.
    pub(crate) fn at_split_half(s: &Scale, value: Option<f64>) -> (f64, Option<f64>) {
        let b = LeftBranch::at(s, Side::Near, splits(s).0);
        match value {
            None => (b.arm.length(), None),
            Some(v) => (v, Some(b.slope())),
        }
    }

    /// Starts solving `Lambda_L = target` for the left arm (alpha > 0),
    /// with no evaluation of its own: `at_mid` gives
    /// [`LeftSolve::at_split`] (asked only when needed), `guess` a start
    /// on the branch that holds the target with the relative step taken
    /// without evaluating its end (a table's guess, a solved
    /// neighbour's; `None`: the default start).
    pub(crate) fn start(
        s: &Scale,
        target: f64,
        at_mid: impl FnOnce() -> (f64, f64),
        guess: impl FnOnce(Side) -> Option<(f64, f64)>,
    ) -> Self {
        let alpha = s.alpha_rad();
        if target == 0.0 {
            return Self::ended(s, Side::Near, Ok(0.0), f64::NAN);
        }
        if target.is_nan() {
            return LeftSolve::Failed;
        }
        if target < 1e-100 {
            // So short an arm bends as a parabola to all digits (its
            // relative correction is of order target^2), and Newton on w
            // would meet w^2 underflowing.
            let w = target * libm::sqrt(0.5 * libm::sin(alpha));
            return Self::ended(s, Side::Near, Ok(w), f64::NAN);
        }
        let (w_mid, _) = splits(s);
        let at_mid = at_mid();
        let side = if at_mid.0 >= target {
            Side::Near
        } else {
            Side::Far
        };
        let newton = match (side, guess(side)) {
            (Side::Near, Some((w0, accept))) => Newton::new(0.0, w_mid, w0, false, accept),
            (Side::Near, None) => {
                // A short arm bends like a parabola, Lambda ~ w sqrt(2 /
                // sin alpha): the default start, unless that lies beyond
                // the split point.
                let w0 = target * libm::sqrt(0.5 * libm::sin(alpha));
                if w0 < w_mid {
                    Newton::new(0.0, w_mid, w0, false, 0.0)
                } else {
                    let n = Newton::new(0.0, w_mid, w_mid, true, 0.0);
                    return Self::feed(s, side, target, n, (at_mid.0 - target, at_mid.1));
                }
            }
            // Lambda_L grows like -ln(psi0) as psi0 -> 0: nearly linear in z.
            (Side::Far, g) => {
                let z_hi = libm::log(0.5 * alpha);
                let (z0, accept) = g.unwrap_or((z_hi - 1.0, 0.0));
                Newton::new(LOG_FLOOR, z_hi, z0, false, accept)
            }
        };
        LeftSolve::Search {
            side,
            target,
            newton,
            value: None,
        }
    }

    /// One evaluation of the search, the branch's value and slope
    /// (nothing once it has ended).
    pub(crate) fn step(self, s: &Scale) -> Self {
        let LeftSolve::Search {
            side,
            target,
            newton,
            value,
        } = self
        else {
            return self;
        };
        let (v, b) = value.unwrap_or_else(|| {
            let b = LeftBranch::at(s, side, newton.x());
            (left_branch_value(side, target, &b), b)
        });
        Self::feed(s, side, target, newton, (v, b.slope()))
    }

    /// Half an evaluation: the branch's value (its R_F), or, with the
    /// value in hand, its slope (its R_D) and the Newton step. For work cut
    /// into the smallest pieces (a table built one piece per 1 kHz tick);
    /// two half steps are one [`LeftSolve::step`].
    pub(crate) fn half_step(self, s: &Scale) -> Self {
        match self {
            LeftSolve::Search {
                side,
                target,
                newton,
                value: None,
            } => LeftSolve::Search {
                side,
                target,
                newton,
                value: Some({
                    let b = LeftBranch::at(s, side, newton.x());
                    (left_branch_value(side, target, &b), b)
                }),
            },
            _ => self.step(s),
        }
    }

    fn feed(s: &Scale, side: Side, target: f64, mut newton: Newton, fd: (f64, f64)) -> Self {
        match newton.feed(fd) {
            None => LeftSolve::Search {
                side,
                target,
                newton,
                value: None,
            },
            Some(r) => Self::ended(s, side, r, newton.slope()),
        }
    }

    /// The start for the target `to` from a solution `(side, x,
    /// dlambda_dx)` of `from`: first order in the change.
    pub(crate) fn predict((_, x, dlambda_dx): (Side, f64, f64), from: f64, to: f64) -> f64 {
        let step = (to - from) / dlambda_dx;
        if step.is_finite() { x + step } else { x }
    }

    fn ended(s: &Scale, side: Side, r: Result<f64>, slope: f64) -> Self {
        match r {
            // The arm's psi0 (left_at's) without the rest of its trigonometry.
            Ok(x) => LeftSolve::Solved {
                psi0: match side {
                    Side::Near => s.alpha_rad() - x * x,
                    Side::Far => libm::exp(x),
                },
                side,
                x,
                // The branch's value is Lambda_L - target near, its
                // negative far.
                dlambda_dx: match side {
                    Side::Near => slope,
                    Side::Far => -slope,
                },
            },
            Err(_) => LeftSolve::Failed,
        }
    }

    /// The arm at a branch's unknown, with its trigonometry.
    fn arm(s: &Scale, side: Side, x: f64) -> Left {
        match side {
            Side::Near => left_at(s, Side::Near, x),
            Side::Far => left_at(s, Side::Far, libm::exp(x)),
        }
    }
}

/// Solves `Lambda_L = target` for the left arm (alpha > 0), in the
/// variable that keeps psi0 and delta exact (see [`left_at`]), by
/// safeguarded Newton with the analytic slope, started from the tables'
/// guess when given.
fn solve_left(s: &Scale, target: f64, t: Option<&Tables>) -> Result<Left> {
    let at_mid = || {
        // The near table's last node is the split point itself.
        t.and_then(|t| t.left_near.as_ref())
            .map_or_else(|| LeftSolve::at_split(s), |t| t.last())
    };
    let guess = |side| {
        let g = match side {
            Side::Near => t.and_then(|t| t.left_near.as_ref())?.guess(target),
            Side::Far => t.and_then(|t| t.left_far.as_ref())?.guess(-target),
        };
        g.map(|x| (x, ACCEPT_REL))
    };
    let mut solve = LeftSolve::start(s, target, at_mid, guess);
    loop {
        match solve {
            LeftSolve::Search { .. } => solve = solve.step(s),
            LeftSolve::Solved { side, x, .. } => return Ok(LeftSolve::arm(s, side, x)),
            LeftSolve::Failed => return Err(Error::NoConvergence),
        }
    }
}

/// Solves `Lambda_R(q) sqrt(sin q) = target` for q = psie - pi/2 and
/// returns `(q, sin q, arm)`, split at q = pi/4 (see [`right_at`]), by
/// safeguarded Newton with the analytic slope.
pub(crate) fn solve_right_q(s: &Scale, target: f64) -> Result<(f64, f64, Right)> {
    solve_right(s, target, None)
}

fn solve_right(s: &Scale, target: f64, t: Option<&Tables>) -> Result<(f64, f64, Right)> {
    if s.is_horizontal() && target < 1e-20 {
        // On a horizontal sleeve a right arm this short bends as a
        // parabola to all digits: Lambda_R sqrt(sin q) = sqrt(2) q (1 +
        // O(q)), and Newton on v = sqrt(q) would meet v^2 underflowing
        // (a_eq of 1e-60 m weighs 1e-59 N there).
        let q = target * core::f64::consts::FRAC_1_SQRT_2;
        return Ok((q, libm::sin(q), right_at(s, Side::Near, libm::sqrt(q))));
    }
    let (_, v_mid) = splits(s);
    let at_mid = t
        .and_then(|t| t.right_near.as_ref())
        .map_or_else(|| right_near(s, v_mid), |t| t.last());
    if at_mid.0 >= target {
        let table = t.and_then(|t| t.right_near.as_ref());
        let v = on_branch(
            |v| right_near(s, v),
            target,
            0.0,
            v_mid,
            table,
            (v_mid, Some(at_mid)),
        )?;
        let q = v * v;
        Ok((q, libm::sin(q), right_at(s, Side::Near, v)))
    } else {
        // Far side: eps = pi/2 - q, solved in z = ln(eps).
        let z_hi = libm::log(0.25 * core::f64::consts::PI);
        let table = t.and_then(|t| t.right_far.as_ref());
        let z = on_branch(
            |z| right_far(s, z),
            -target,
            LOG_FLOOR,
            z_hi,
            table,
            (z_hi - 1.0, None),
        )?;
        let e = libm::exp(z);
        Ok((FRAC_PI_2 - e, libm::cos(e), right_at(s, Side::Far, e)))
    }
}

/// Checks a sliding length: in [0, lbar); lbar itself is over range.
pub(crate) fn check_a_eq(s: &Scale, a_eq_m: f64) -> Result<f64> {
    if !a_eq_m.is_finite() {
        return Err(Error::invalid(Quantity::AEq, Problem::NotFinite));
    }
    if a_eq_m < 0.0 || a_eq_m > s.lbar_m() {
        return Err(Error::invalid(Quantity::AEq, Problem::OutOfRange));
    }
    if a_eq_m == s.lbar_m() {
        return Err(Error::OverRange);
    }
    Ok(a_eq_m)
}

/// A sliding length for mode 2: as [`check_a_eq`], and a_eq = 0 is the
/// rod against the weight's end stop, [`Error::BelowRange`]: its balance
/// would be the minimum weight, but a rod at the stop is held by it, not
/// weighed (a = lbar, the other stop, is [`Error::OverRange`]).
fn check_mode2_a(s: &Scale, a_eq_m: f64) -> Result<f64> {
    let a = check_a_eq(s, a_eq_m)?;
    if a == 0.0 {
        return Err(Error::BelowRange);
    }
    Ok(a)
}

/// Steps i-iii: returns P2 and the two arms (left: `None` at alpha = 0).
fn solve(s: &Scale, a: f64, t: Option<&Tables>) -> Result<(f64, Option<Left>, Right)> {
    let p1 = s.p1_n();
    let b = s.b_nm2();
    let (left, t1) = if s.alpha_rad() == 0.0 {
        (None, p1)
    } else {
        let l = solve_left(s, a * libm::sqrt(p1 / b), t)?;
        let t1 = p1 * l.cos_psi0;
        (Some(l), t1)
    };
    let (q, sin_q, right) = solve_right(s, (s.lbar_m() - a) * libm::sqrt(t1 / b), t)?;
    let p2 = t1 / sin_q;
    if !p2.is_finite() || q == 0.0 {
        return Err(Error::OverRange);
    }
    Ok((p2, left, right))
}

/// The weight P2 (N) from the sliding length `a_eq_m` (m), fast path
/// without gradient. See [`length`].
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, invert::length_p2};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let p2 = length_p2(&s, 0.278_240_709_009_155)?;
/// assert!((p2 - 8.0).abs() < 1e-10);
/// # Ok(())
/// # }
/// ```
pub fn length_p2(s: &Scale, a_eq_m: f64) -> Result<f64> {
    let a = check_mode2_a(s, a_eq_m)?;
    solve(s, a, None).map(|(p2, _, _)| p2)
}

/// Mode 2: P2 (N) from the sliding length `a_eq_m` (m), with
/// `dP2/da_eq = 1/S` and condition number `a_eq / (P2 S)`.
///
/// Needs P1, B, alpha and lbar; rests on the axial balance (no friction).
/// a_eq = 0 (the rod against the weight's end stop) is
/// [`Error::BelowRange`]; a_eq = lbar is [`Error::OverRange`].
pub fn length(s: &Scale, a_eq_m: f64) -> Result<Estimate> {
    let a = check_mode2_a(s, a_eq_m)?;
    let (p2, left, right) = solve(s, a, None)?;
    let e = equilibrium_at(s, p2, left, right)?;
    let sens = derivatives(s, &e).da_dp2;
    let g = if sens > 0.0 {
        1.0 / sens
    } else {
        f64::INFINITY
    };
    Ok(Estimate::new(
        p2,
        Gradient {
            a_eq: g,
            ..Gradient::default()
        },
        [0.0, 0.0, a],
    ))
}

/// Mode 2 for many readings on one scale: per-scale starting tables
/// (4 x 64 nodes, built once in about 260 arm evaluations) make each
/// inversion one or two exact Newton steps per root. Same results as
/// [`length_p2`] to the last few ulp, several times faster; meant for the
/// instrument's per-sample path.
///
/// ```
/// # fn main() -> Result<(), elastica_core::Error> {
/// use elastica_core::{Scale, invert::LengthInverter};
/// let s = Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1)?;
/// let inv = LengthInverter::new(&s);
/// assert!((inv.p2(0.278_240_709_009_155)? - 8.0).abs() < 1e-10);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthInverter {
    scale: Scale,
    tables: Tables,
}

impl LengthInverter {
    /// Builds the tables for this scale.
    pub fn new(s: &Scale) -> Self {
        LengthInverter {
            scale: *s,
            tables: Tables::new(s),
        }
    }

    /// The scale the tables were built for.
    pub fn scale(&self) -> &Scale {
        &self.scale
    }

    /// P2 (N) from the sliding length `a_eq_m` (m); errors as [`length`].
    pub fn p2(&self, a_eq_m: f64) -> Result<f64> {
        let a = check_mode2_a(&self.scale, a_eq_m)?;
        solve(&self.scale, a, Some(&self.tables)).map(|(p2, _, _)| p2)
    }
}

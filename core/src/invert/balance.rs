//! The frictionless balance of a weight on the weighing tables, found one
//! table evaluation at a time ([`BalanceSearch`]), so that an instrument
//! can advance it in the idle time of its 1 kHz loop.
//!
//! # The search variable
//! The search runs on the right tip, in `t = pi - psie` (rad), not on the
//! sliding length: for a tip angle the right table gives the arm's
//! normalised length `Lambda_R(t)` at once, hence the sliding length
//! `a(t) = lbar - Lambda_R(t) sqrt(B/P2)`, and the left table the left arm
//! there. One evaluation is two table lookups and a sine and cosine, where
//! a search on `a` would solve for the right tip at every length. `a(t)`
//! grows with `t` (a straighter right arm is shorter), so the net force
//! `F(a) - k (a - a_rest)` keeps its sense of variation, and without a
//! spring it increases with `t` as it does with `a` (PHYSICS.md).

use super::friction_tables::FrictionInverter;
use crate::roots::Newton;

/// What the tables say at one right-tip angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum NetAt {
    /// The net force there (N), its slopes dN/dt (N/rad) and dN/da (N/m),
    /// and the sliding length (m) with da/dt (m/rad).
    Force {
        net_n: f64,
        dn_dt: f64,
        dn_da: f64,
        a_m: f64,
        da_dt: f64,
    },
    /// The arm this tip gives is longer than the rod (`a < 0`).
    BeforeTravel,
    /// It leaves no room for the left arm (`a` at the end of the travel).
    PastTravel,
    /// The tables do not reach.
    Unknown,
}

/// The balance search, one evaluation of the tables per
/// [`BalanceSearch::step`]: [`FrictionInverter::balance_from`] is this
/// search run to its end. Without a spring, safeguarded Newton on the net
/// force over the right table's span, with the ends beyond the travel
/// taken as infinite forces of their sign; with one, damped Newton from
/// the start (steps of at most a tenth of the rod, halved where the
/// tables do not reach), for the balance nearest the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceSearch {
    p2_n: f64,
    /// Spring stiffness (N/m) and rest length (m).
    spring: (f64, f64),
    stage: Stage,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// Find the right tip at the start length (no tip given): one cold
    /// search on the right table.
    Tip { a0_m: f64 },
    /// Without a spring: the bracketed search.
    Free(Newton),
    /// Without a spring: its answer, to be evaluated.
    FreeEnd(f64),
    /// With a spring: at `t`, `at` there once evaluated; the step under way
    /// and how often it was halved.
    Spring {
        t: f64,
        at: Option<Point>,
        step: Option<(f64, u8)>,
        steps_left: u8,
    },
    /// Done: the balance (m) and dN/da there (N/m), or none.
    Done(Option<(f64, f64)>),
}

/// Whether a balance at `a_m` lies inside the travel of a rod of `lbar_m`
/// (not closed on an end: no balance there).
fn inside(a_m: f64, lbar_m: f64) -> bool {
    a_m > 1e-9 * lbar_m && a_m < lbar_m * (1.0 - 1e-9)
}

/// Newton steps of the spring search, at most.
const SPRING_STEPS: u8 = 60;
/// Halvings of one spring step, at most.
const HALVINGS: u8 = 30;

impl BalanceSearch {
    /// A search for the balance under `p2_n` (N) nearest `a_start_m` (m),
    /// with a centring spring `spring` (stiffness N/m, rest length m; `(0,
    /// 0)` for none), from the right tip `psie_start_rad` (rad) when known
    /// (the reading at the start), else found first.
    pub fn new(
        inv: &FrictionInverter,
        p2_n: f64,
        a_start_m: f64,
        spring: (f64, f64),
        psie_start_rad: Option<f64>,
    ) -> Self {
        let lbar = inv.scale().lbar_m();
        let a0_m = crate::clamp(a_start_m, 0.0, super::friction_tables::travel_top(lbar));
        let mut s = BalanceSearch {
            p2_n,
            spring,
            stage: Stage::Tip { a0_m },
        };
        if !(p2_n > 0.0 && p2_n.is_finite() && spring.0.is_finite() && spring.1.is_finite()) {
            s.stage = Stage::Done(None);
        } else if let Some(psie) = psie_start_rad {
            s.stage = s.start_at(inv, core::f64::consts::PI - psie);
        }
        s
    }

    /// The search from the tip `t0` (rad) at the start length.
    fn start_at(&self, inv: &FrictionInverter, t0: f64) -> Stage {
        let (lo, hi) = inv.right_span();
        if !t0.is_finite() {
            return Stage::Done(None);
        }
        let t0 = crate::clamp(t0, lo, hi);
        if self.spring.0 == 0.0 {
            Stage::Free(Newton::new(lo, hi, t0, false, 0.0))
        } else {
            Stage::Spring {
                t: t0,
                at: None,
                step: None,
                steps_left: SPRING_STEPS,
            }
        }
    }

    /// The answer once the search has ended: the balance (m) and the slope
    /// of the net force there (N/m; positive: unstable), or `Some(None)`
    /// without one.
    pub fn result(&self) -> Option<Option<(f64, f64)>> {
        match self.stage {
            Stage::Done(r) => Some(r),
            _ => None,
        }
    }

    /// One evaluation of the tables (two table lookups and a sincos; the
    /// first step without a start tip is a search on the right table).
    /// The answer when the search has ended, as [`BalanceSearch::result`].
    pub fn step(&mut self, inv: &FrictionInverter) -> Option<Option<(f64, f64)>> {
        let lbar = inv.scale().lbar_m();
        self.stage = match self.stage {
            Stage::Tip { a0_m } => match inv.right_tip(self.p2_n, a0_m) {
                Some(psie) => self.start_at(inv, core::f64::consts::PI - psie),
                None => Stage::Done(None),
            },
            Stage::Free(mut n) => {
                let fd = match inv.net_at(self.p2_n, n.x(), self.spring) {
                    NetAt::Force { net_n, dn_dt, .. } => (net_n, dn_dt),
                    NetAt::BeforeTravel => (f64::NEG_INFINITY, f64::NAN),
                    NetAt::PastTravel => (f64::INFINITY, f64::NAN),
                    NetAt::Unknown => (f64::NAN, f64::NAN),
                };
                match n.feed(fd) {
                    None => Stage::Free(n),
                    Some(Ok(t)) => Stage::FreeEnd(t),
                    Some(Err(_)) => Stage::Done(None),
                }
            }
            Stage::FreeEnd(t) => Stage::Done(match inv.net_at(self.p2_n, t, self.spring) {
                NetAt::Force { a_m, dn_da, .. } if inside(a_m, lbar) => Some((a_m, dn_da)),
                _ => None,
            }),
            Stage::Spring {
                t,
                at,
                step,
                steps_left,
            } => self.spring_step(inv, t, at, step, steps_left),
            Stage::Done(r) => Stage::Done(r),
        };
        self.result()
    }

    /// One evaluation of the damped Newton search with a spring.
    fn spring_step(
        &self,
        inv: &FrictionInverter,
        t: f64,
        at: Option<Point>,
        step: Option<(f64, u8)>,
        steps_left: u8,
    ) -> Stage {
        let lbar = inv.scale().lbar_m();
        let (lo, hi) = inv.right_span();
        let force = |t: f64| match inv.net_at(self.p2_n, t, self.spring) {
            NetAt::Force {
                net_n,
                dn_dt,
                dn_da,
                a_m,
                da_dt,
            } if dn_dt.is_finite() && dn_dt != 0.0 => Some(Point {
                net_n,
                dn_dt,
                dn_da,
                a_m,
                da_dt,
            }),
            _ => None,
        };
        let Some(p) = at else {
            // The start.
            return match force(t) {
                Some(p) => Stage::Spring {
                    t,
                    at: Some(p),
                    step: None,
                    steps_left,
                },
                None => Stage::Done(None),
            };
        };
        // A step of at most a tenth of the rod, as the local da/dt says.
        let (dt, halvings) = step.unwrap_or_else(|| {
            let limit = if p.da_dt.is_finite() && p.da_dt != 0.0 {
                (0.1 * lbar / p.da_dt).abs()
            } else {
                hi - lo
            };
            (crate::clamp(-p.net_n / p.dn_dt, -limit, limit), 0)
        });
        if !dt.is_finite() || halvings >= HALVINGS || steps_left == 0 {
            return Stage::Done(None);
        }
        let next = crate::clamp(t + dt, lo, hi);
        let Some(q) = force(next) else {
            return Stage::Spring {
                t,
                at,
                step: Some((0.5 * dt, halvings + 1)),
                steps_left,
            };
        };
        if (q.a_m - p.a_m).abs() <= 1e-12 * lbar || q.net_n == 0.0 {
            return Stage::Done(inside(q.a_m, lbar).then_some((q.a_m, q.dn_da)));
        }
        Stage::Spring {
            t: next,
            at: Some(q),
            step: None,
            steps_left: steps_left - 1,
        }
    }
}

/// The net force at one tip: N, N/rad, N/m, and the sliding length (m)
/// with its slope (m/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    net_n: f64,
    dn_dt: f64,
    dn_da: f64,
    a_m: f64,
    da_dt: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scale;

    /// Bad loads and springs end the search at once, with no balance.
    #[test]
    fn bad_input_has_no_balance() {
        let s = Scale::new(0.5, 5.0, 0.1, 0.5, 0.1).unwrap();
        let inv = FrictionInverter::new(&s);
        for (p2, k) in [
            (f64::NAN, 0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (8.0, f64::INFINITY),
        ] {
            let mut b = BalanceSearch::new(&inv, p2, 0.2, (k, 0.2), Some(2.0));
            assert_eq!(b.step(&inv), Some(None), "{p2} {k}");
        }
        let mut b = BalanceSearch::new(&inv, 8.0, 0.2, (0.0, 0.0), Some(f64::NAN));
        assert_eq!(b.step(&inv), Some(None));
        // No tables: no balance.
        let empty = FrictionInverter::without_tables(&s);
        let mut b = BalanceSearch::new(&empty, 8.0, 0.2, (0.0, 0.0), Some(2.0));
        let r = (0..200).find_map(|_| b.step(&empty));
        assert_eq!(r, Some(None));
    }
}

//! Named scenarios, reproducible from (name, seed).
//!
//! Physics to keep in mind (see `elastica_core::axial_state`): the
//! frictionless equilibrium is unstable in sliding, so a rod stays where it
//! is only while static friction holds the axial force; a weight change
//! the sleeve cannot hold makes it run to an end stop. The reference
//! instrument therefore has a sticky sleeve (2 N static, 1.5 N kinetic),
//! and weights are changed in steps it holds, except where a scenario is
//! about the opposite.

use crate::events::{EventKind, Fault, SensorId, Timeline};
use crate::params::SimParams;

/// A scenario: parameters, events and duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scenario {
    /// Its name.
    pub name: &'static str,
    /// One line on what it shows.
    pub about: &'static str,
    /// Default duration (s).
    pub duration_s: f64,
    /// The instrument.
    pub params: SimParams,
    /// What happens.
    pub timeline: Timeline,
}

/// Every scenario name, for listings.
pub const NAMES: [&str; 17] = [
    "step-load",
    "weight-sequence",
    "friction",
    "temperature-drift",
    "glitchy-encoder",
    "stuck-sensor",
    "below-range",
    "overload",
    "bump",
    "calibration",
    "homing",
    "re-centre",
    "spring",
    "index-mark",
    "routine-test",
    "stuck-flagged",
    "vibration",
];

/// The `routine-test` scenario's loads as masses (kg) at standard gravity:
/// the repeatability weight, placed and removed [`ROUTINE_REPEATS`] times,
/// then each accuracy weight once.
pub const ROUTINE_REPEAT_KG: f64 = 0.05;
/// How often the repeatability weight is placed.
pub const ROUTINE_REPEATS: usize = 10;
/// The accuracy weights (kg).
pub const ROUTINE_ACCURACY_KG: [f64; 3] = [0.02, 0.05, 0.1];
/// Seconds each load (and each empty pan between them) stays.
pub const ROUTINE_HOLD_S: f64 = 2.5;

/// The frictionless balance a_eq (m) of the reference rod under `p2_n`
/// (0.25 m if the forward model has none).
fn balance_of(p: &SimParams, p2_n: f64) -> f64 {
    let r = &p.rod;
    elastica_core::Scale::new(r.alpha_rad, r.p1_n, r.b_nm2, r.lbar_m, r.l_star_m)
        .and_then(|s| elastica_core::equilibrium(&s, p2_n))
        .map_or(0.25, |e| e.a_eq_m)
}

/// The scenario of this name, or `None`.
pub fn scenario(name: &str) -> Option<Scenario> {
    let p = SimParams::default();
    let mut t = Timeline::default();
    let (about, duration, params) = match name {
        "step-load" => {
            t.push(2.0, EventKind::SetWeight(6.5));
            (
                "empty pan (6 N), 0.5 N placed at 2 s; the sleeve holds the rod, the arms re-bend",
                6.0,
                p,
            )
        }
        "weight-sequence" => {
            // Never below the empty pan: every net weight is one a user
            // can place.
            for (i, w) in [6.2, 6.4, 6.2, 6.0, 6.3].iter().enumerate() {
                t.push(2.0 + 2.0 * i as f64, EventKind::SetWeight(*w));
            }
            (
                "on a 6 N pan, 0.2, 0.4, 0.2, 0 and 0.3 N every 2 s, each held by the sleeve",
                12.0,
                p,
            )
        }
        "friction" => {
            let mut q = p;
            q.rod.friction_static_n = 0.6;
            q.rod.friction_kinetic_n = 0.4;
            t.push(1.0, EventKind::SetWeight(6.15));
            t.push(3.0, EventKind::SetWeight(6.5));
            (
                "a slippery sleeve: 0.15 N is held, 0.5 N breaks the rod free and it runs to the end stop",
                6.0,
                q,
            )
        }
        "temperature-drift" => {
            t.push(1.0, EventKind::TempRate(0.05));
            (
                "the room warms 0.05 K/s for a minute: B falls 0.075 %, the arms sag",
                60.0,
                p,
            )
        }
        "glitchy-encoder" => {
            t.push(1.0, EventKind::SetWeight(6.3));
            t.push(2.0, EventKind::Fault(SensorId::Quad, Fault::Glitches(0.02)));
            t.push(2.0, EventKind::Fault(SensorId::Psie, Fault::Glitches(0.05)));
            t.push(4.0, EventKind::Fault(SensorId::Quad, Fault::Clear));
            t.push(4.0, EventKind::Fault(SensorId::Psie, Fault::Clear));
            (
                "bursts of invalid quadrature transitions and garbage angle codes from 2 to 4 s",
                6.0,
                p,
            )
        }
        "stuck-sensor" => {
            t.push(2.0, EventKind::Fault(SensorId::Psie, Fault::Stuck));
            t.push(3.0, EventKind::SetWeight(6.4));
            t.push(4.5, EventKind::Fault(SensorId::Psi0, Fault::Dropout));
            (
                "the right-tip encoder freezes at 2 s, a weight arrives at 3 s, the left one drops out at 4.5 s",
                6.0,
                p,
            )
        }
        "stuck-flagged" => {
            t.push(2.0, EventKind::Fault(SensorId::Psie, Fault::StuckFlagged));
            t.push(3.0, EventKind::SetWeight(6.4));
            (
                "the right-tip encoder freezes at 2 s and flags it (the AS5048A's error flag or diagnostics), a weight arrives at 3 s",
                5.0,
                p,
            )
        }
        "vibration" => {
            // A bench that shakes at 12 Hz: the rod along the sleeve by
            // 45 um (under half a count of the reference encoder: its
            // count dithers between two neighbours where it rests near a
            // cell's edge), the tips by 1e-4 rad. Loads placed on it, then
            // a knock that slides the rod (real motion, counts away).
            let mut q = p;
            q.vibration_hz = 12.0;
            q.vibration_a_m = 4.5e-5;
            q.vibration_tip_rad = 1e-4;
            t.push(2.0, EventKind::SetWeight(6.5));
            t.push(5.0, EventKind::SetWeight(7.0));
            t.push(8.0, EventKind::Bump(0.05));
            (
                "a bench vibrating at 12 Hz (45 um along the sleeve, a one-count dither; 1e-4 rad at the tips); 0.5 N at 2 s, 1 N at 5 s, a knock at 8 s",
                11.0,
                q,
            )
        }
        "below-range" => {
            t.push(1.0, EventKind::SetWeight(1.0));
            (
                "the pan is emptied to 1 N, below the minimum weight: the counterweight pulls the rod out",
                4.0,
                p,
            )
        }
        "overload" => {
            t.push(1.0, EventKind::SetWeight(40.0));
            (
                "40 N on the pan: the weight pulls the rod out to the end stop",
                4.0,
                p,
            )
        }
        "bump" => {
            t.push(2.0, EventKind::Bump(0.05));
            (
                "a 0.05 N s knock along the sleeve at 2 s: the rod jumps and friction catches it",
                5.0,
                p,
            )
        }
        "calibration" => {
            // The rod clamped (a known, fixed sliding length), a 6 N pan,
            // then 1, 2 and 5 N added, 3 s each. The true stiffness and the
            // encoders' zero offsets differ from the nominal instrument's.
            let mut q = p;
            q.rod.friction_static_n = 1e3;
            q.rod.friction_kinetic_n = 1e3;
            q.rod.b_nm2 = 0.104;
            q.psi0.offset_rad = 0.012;
            q.psie.offset_rad = -0.015;
            // The empty pan stays 6 s, so that a calibration started with the
            // device catches it.
            for (i, w) in [7.0, 8.0, 11.0].iter().enumerate() {
                t.push(6.0 + 3.0 * i as f64, EventKind::SetWeight(*w));
            }
            (
                "clamped rod; 0 (6 s), then 1, 2, 5 N added to a 6 N pan, 3 s each; B and encoder offsets off nominal",
                15.0,
                q,
            )
        }
        "homing" => {
            // The board starts with the rod mid-travel and its counter at 0:
            // no weight until homed. A hand pushes the rod to the weight's
            // end stop (its switch closes there), holds it, slides it back
            // to the balance, and a weight is placed.
            let mut q = p;
            q.quad.incremental = true;
            // 5 cm/s: a hand's pace, and one the polled decoder follows.
            let home = |to_m| EventKind::MoveRod {
                to_m,
                speed_m_per_s: 0.05,
            };
            t.push(1.0, home(0.0));
            t.push(
                8.0,
                EventKind::Recentre {
                    speed_m_per_s: 0.05,
                },
            );
            // The most flexible rod's balance is 0.26 m from the stop: the
            // hand is back by 13.3 s.
            t.push(15.0, EventKind::SetWeight(6.2));
            (
                "power-up mid-travel (an incremental counter at 0), pushed to the weight's end stop at 1 s, slid back to its balance from 8 s, 0.2 N placed at 15 s",
                18.0,
                q,
            )
        }
        "re-centre" => {
            // The slippery sleeve of `friction`: 0.5 N breaks the rod free
            // and it runs to the end stop; a hand slides it back to the new
            // balance, where friction holds it.
            let mut q = p;
            q.rod.friction_static_n = 0.6;
            q.rod.friction_kinetic_n = 0.4;
            t.push(1.0, EventKind::SetWeight(6.15));
            t.push(3.0, EventKind::SetWeight(6.5));
            t.push(
                5.0,
                EventKind::Recentre {
                    speed_m_per_s: 0.05,
                },
            );
            (
                "a slippery sleeve: 0.5 N breaks the rod free at 3 s, it runs to the end stop, and a hand slides it back to its balance at 5 s",
                12.0,
                q,
            )
        }
        "spring" => {
            // A centring spring far stiffer than dF/da over the sequence
            // (about 30 N/m), resting at the empty pan's balance, a nearly
            // frictionless sleeve and some damping: the rod settles by
            // itself at each weight's spring balance.
            let mut q = p;
            q.rod.spring_n_per_m = 150.0;
            q.rod.spring_rest_m = balance_of(&q, 6.0);
            q.rod.friction_static_n = 0.05;
            q.rod.friction_kinetic_n = 0.04;
            q.rod.damping_n_s_per_m = 10.0;
            for (i, w) in [6.2, 6.4, 6.2, 6.0, 6.3].iter().enumerate() {
                t.push(2.0 + 2.0 * i as f64, EventKind::SetWeight(*w));
            }
            (
                "a 150 N/m centring spring and an almost frictionless sleeve through the weight sequence: the rod settles by itself",
                12.0,
                q,
            )
        }
        "index-mark" => {
            // An incremental encoder with an index mark at 0.08 m, whose
            // length the instrument learned and stored before: a start
            // mid-travel, a hand slides the rod over the mark (homed
            // there, no stop needed) and back to its balance; a weight.
            let mut q = p;
            q.quad.incremental = true;
            q.quad.index_at_m = 0.08;
            // The most flexible rod starts at 0.26 m: at 0.06 m by 4.6 s.
            t.push(
                0.5,
                EventKind::MoveRod {
                    to_m: 0.06,
                    speed_m_per_s: 0.05,
                },
            );
            t.push(
                6.0,
                EventKind::Recentre {
                    speed_m_per_s: 0.05,
                },
            );
            t.push(12.0, EventKind::SetWeight(6.3));
            (
                "power-up mid-travel with an index mark at 0.08 m (its length stored): slid over the mark to 0.06 m from 0.5 s, back to the balance from 6 s, 0.3 N placed at 12 s",
                15.0,
                q,
            )
        }
        "routine-test" => {
            // A lab's routine test, placed by a scenario rather than a
            // person: the empty 6 N pan for 2 s (zeroed), the 50 g weight
            // placed and removed ten times, then 20 g, 50 g and 100 g, each
            // load and each empty pan held 2.5 s.
            let g = elastica_proto::unit::STANDARD_GRAVITY_MPS2;
            let pan = p.p2_start_n;
            let loads =
                core::iter::repeat_n(ROUTINE_REPEAT_KG, ROUTINE_REPEATS).chain(ROUTINE_ACCURACY_KG);
            let mut at = 2.0;
            for m in loads {
                t.push(at, EventKind::SetWeight(pan + m * g));
                t.push(at + ROUTINE_HOLD_S, EventKind::SetWeight(pan));
                at += 2.0 * ROUTINE_HOLD_S;
            }
            (
                "a routine test: on the 6 N pan, 50 g placed and removed 10 times, then 20 g, 50 g and 100 g, 2.5 s each (masses at standard gravity)",
                at + 1.0,
                p,
            )
        }
        _ => return None,
    };
    let name = NAMES.iter().find(|n| **n == name).copied()?;
    Some(Scenario {
        name,
        about,
        duration_s: duration,
        params,
        timeline: t,
    })
}

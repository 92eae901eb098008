//! The status of one sample, a pure function of what the stages found:
//! the faults, the reference, the motion, the range state (exactly one)
//! and whether the weighing is to be trusted. The net weight, stability
//! and zero tracking follow in `Pipeline::settle`.

use super::NEAR_BREAKAWAY_FRACTION;
use super::weigh::held_force;
use crate::pipeline::config::Config;
use crate::pipeline::length::Stop;
use crate::pipeline::status::{Range, Status};
use elastica_core::Error;
use elastica_core::invert::FrictionFit;

/// What the stages found at one tick.
#[derive(Debug, Clone, Copy)]
pub(super) struct Found<'a> {
    /// The left tip is faulty or outside its range.
    pub psi0_fault: bool,
    /// The right tip is faulty.
    pub psie_fault: bool,
    /// The length encoder is glitching.
    pub a_fault: bool,
    /// The sliding length is referenced.
    pub referenced: bool,
    /// The rod is sliding.
    pub moving: bool,
    /// The sliding length (m), referenced and on a quiet encoder.
    pub a: Option<f64>,
    /// The right tip beyond its range (over range).
    pub psie_above: bool,
    /// The right tip below its balancing range (under range).
    pub psie_below: bool,
    /// The weighing.
    pub fit: &'a Result<FrictionFit, Error>,
    /// Both the length and the right tip were read.
    pub readable: bool,
    /// The weighing tables are being built.
    pub building: bool,
    /// The weighing's fit goes on at the next sample (no weight yet).
    pub unfinished: bool,
    /// The configuration lacks calibration keys.
    pub uncalibrated: bool,
}

/// The status of the tick and the gross weight it allows.
#[derive(Debug, Clone, Copy)]
pub(super) struct Classified {
    /// Every flag but stability, zero and tare (and no_weight, which
    /// follows from the net weight).
    pub status: Status,
    /// The gross weight (N), in range and calibrated only.
    pub gross: Option<f64>,
    /// The end stop the rod rests at, if any.
    pub at_stop: Option<Stop>,
}

/// Classifies one tick under configuration `c`; `over_n` is Max + 9 e (N).
#[inline(never)]
pub(super) fn classify(f: &Found, c: &Config, over_n: f64) -> Classified {
    let mut status = Status::default();
    status.set_if(Status::FAULT_PSI0, f.psi0_fault);
    status.set_if(Status::FAULT_PSIE, f.psie_fault);
    status.set_if(Status::FAULT_A_EQ, f.a_fault);
    status.set_if(Status::UNREFERENCED, !f.referenced);
    status.set_if(Status::SLIDING, f.moving);
    let at_stop = f.a.and_then(|a| {
        if a <= c.end_margin_m {
            Some(Stop::Weight)
        } else if a >= c.lbar_m - c.end_margin_m {
            Some(Stop::Counterweight)
        } else {
            None
        }
    });
    status.set_if(Status::END_STOP, at_stop.is_some());
    let fit = f.fit.as_ref().ok();
    let gross = fit.map(|f| f.p2_n);
    // The range state: exactly one (none is known without a calibration:
    // in range, no weight).
    let range = if f.uncalibrated {
        Range::In
    } else if f.psie_above || gross.is_some_and(|g| g > over_n) {
        Range::Over
    } else if f.psie_below || at_stop == Some(Stop::Counterweight) {
        Range::Under
    } else {
        match f.fit {
            Err(Error::OverRange) => Range::Over,
            Err(Error::BelowRange) => Range::Under,
            _ => Range::In,
        }
    };
    status.set(range.bits());
    if let Some(fit) = fit.filter(|_| !f.uncalibrated) {
        let chi2_bad = fit.dof > 0 && fit.chi2 / fit.dof as f64 > c.max_chi2;
        // Friction holds a rod at rest, not a sliding one.
        let held = held_force(c, fit);
        let held_bad = at_stop.is_none()
            && !f.moving
            && fit.dof > 0
            && held.abs() - 3.0 * fit.friction_sigma_n > c.max_friction_n;
        status.set_if(Status::INCONSISTENT, chi2_bad || held_bad);
        // Held, but close to breaking away: a knock sets it running.
        let near = at_stop.is_none()
            && !f.moving
            && !held_bad
            && held.abs() > NEAR_BREAKAWAY_FRACTION * c.max_friction_n;
        status.set_if(Status::NEAR_BREAKAWAY, near);
    }
    let gross = gross.filter(|_| range == Range::In && !f.uncalibrated);
    status.set_if(Status::UNCALIBRATED, f.uncalibrated);
    if gross.is_none()
        && range == Range::In
        && f.readable
        && !f.building
        && !f.unfinished
        && !f.uncalibrated
    {
        // The readings fit no state of the scale.
        status.set(Status::INCONSISTENT);
    }
    Classified {
        status,
        gross,
        at_stop,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(p2_n: f64, a_eq_m: f64, friction_n: f64) -> Result<FrictionFit, Error> {
        Ok(FrictionFit {
            p2_n,
            sigma_n: 1e-3,
            a_eq_m,
            friction_n,
            friction_sigma_n: 1e-3,
            chi2: 0.5,
            dof: 1,
            condition: 1.0,
            iterations: 3,
            slopes: Default::default(),
        })
    }

    fn found(fit: &Result<FrictionFit, Error>) -> Found<'_> {
        Found {
            psi0_fault: false,
            psie_fault: false,
            a_fault: false,
            referenced: true,
            moving: false,
            a: Some(0.25),
            psie_above: false,
            psie_below: false,
            fit,
            readable: true,
            building: false,
            unfinished: false,
            uncalibrated: false,
        }
    }

    #[test]
    fn one_range_state_and_the_flags_that_rule_out_a_weight() {
        let c = Config::default();
        let over = c.capacity_n + 9.0 * c.scale_interval_n;
        let good = fit(6.0, 0.25, 0.1);
        let k = classify(&found(&good), &c, over);
        assert_eq!((k.gross, k.status.0), (Some(6.0), 0));
        let heavy = fit(13.0, 0.25, 0.1);
        let k = classify(&found(&heavy), &c, over);
        assert_eq!((k.gross, k.status.0), (None, Status::OVER_RANGE));
        let k = classify(
            &Found {
                a: Some(0.4995),
                ..found(&good)
            },
            &c,
            over,
        );
        assert_eq!(k.status.0, Status::UNDER_RANGE | Status::END_STOP);
        assert_eq!((k.gross, k.at_stop), (None, Some(Stop::Counterweight)));
        // Held beyond the breakaway friction, at rest off the stops.
        let held = fit(6.0, 0.25, 3.0);
        assert!(
            classify(&found(&held), &c, over)
                .status
                .has(Status::INCONSISTENT)
        );
        let near = fit(6.0, 0.25, 1.7);
        let k = classify(&found(&near), &c, over);
        assert!(k.status.has(Status::NEAR_BREAKAWAY) && !k.status.has(Status::INCONSISTENT));
        // Uncalibrated: in range, no weight, no judgement of the fit.
        let k = classify(
            &Found {
                uncalibrated: true,
                ..found(&held)
            },
            &c,
            over,
        );
        assert_eq!((k.gross, k.status.0), (None, Status::UNCALIBRATED));
        // Readings no state fits.
        let none = Err(Error::NoConvergence);
        assert!(
            classify(&found(&none), &c, over)
                .status
                .has(Status::INCONSISTENT)
        );
        let k = classify(
            &Found {
                building: true,
                ..found(&none)
            },
            &c,
            over,
        );
        assert!(
            !k.status.has(Status::INCONSISTENT),
            "the tables being built"
        );
        // A fit that goes on at the next sample: no weight, no verdict.
        let k = classify(
            &Found {
                unfinished: true,
                ..found(&none)
            },
            &c,
            over,
        );
        assert_eq!((k.gross, k.status.0), (None, 0));
    }
}

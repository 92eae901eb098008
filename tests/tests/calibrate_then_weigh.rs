//! The whole chain as a user runs it: calibrate on the clamped rod with
//! known weights (core's calibration fit, from a nominal B 3 % off and
//! offsets 0), then weigh the weight sequence with that calibration on the
//! same rod. Every reading of a run shares its calibration's error, so the
//! sigma is judged over many calibrations: no stable reading beyond 5
//! sigma, and the spread across runs of each run's mean error in units of
//! the calibration's declared sigma between 0.5 and 1.5 (neither too narrow
//! nor several times too wide).
//!
//! Why not each run's mean z of the combined sigma: that sigma also holds
//! the readings' own noise, which a run averages away, so its run means
//! spread by the calibration's share of it only (0.37 on the reference rod
//! with an honest B: B's declared sigma 2.2e-4 against a scatter of the
//! fitted B of 2.1e-4 over 20 calibrations). And the upper bound is 1.5,
//! not 1.2: where the rod rests at one length for several loads, their
//! readings share the count's quantisation as well (1/sqrt(12) count, 1.2
//! mN on the reference rod, as large as B's part), which the calibration's
//! part does not hold (1.33 on the reference rod over 40 calibrations).

use elastica_tests::calibrated::{RUN_MEAN_Z_SD, chain, dithers};
use elastica_tests::rods::RODS;
use elastica_tests::score::MAX_Z;

/// Seeds: independent calibrations.
const SEEDS: std::ops::RangeInclusive<u64> = 1..=20;

#[test]
fn calibrate_then_weigh_on_every_rod() {
    let mut failures = Vec::new();
    for rod in &RODS {
        let c = chain(rod, SEEDS);
        let s = &c.score;
        let sd = s.run_cal_z_sd();
        println!(
            "{:14} b_rel_sigma {:.2e}..{:.2e} (fitted B's error sd {:.2e}) judged {} worst |z| {:.2} run-mean z sd {:?} calibration's z sd {:?} broken {}",
            rod.name,
            c.b_rel_sigma.0,
            c.b_rel_sigma.1,
            c.b_error_sd,
            s.judged,
            s.worst_z,
            s.run_mean_z_sd(),
            sd,
            s.violations
        );
        // Encoders too quiet to dither calibrate every seed to nearly the
        // same B: their plateaus' error is the undithered quantisation of
        // one rod's angles, the same in every run, so runs on one rod
        // cannot show its spread (a lab's many instruments would); only
        // the 5 sigma bound is judged there.
        let spread_ok =
            !dithers(rod) || sd.is_some_and(|v| (RUN_MEAN_Z_SD.0..=RUN_MEAN_Z_SD.1).contains(&v));
        if !spread_ok || s.worst_z > MAX_Z || s.violations > 0 || s.judged == 0 {
            failures.push(format!(
                "{}: the calibration's run-mean z sd {sd:?} (within {RUN_MEAN_Z_SD:?}), worst |z| {:.2}, {} broken: {:#?}",
                rod.name, s.worst_z, s.violations, s.examples
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

//! The conformance suite, short version (CI): every scenario on every rod
//! and sensor set, a few seeds each, every reading scored against the
//! simulator's truth by the criteria of METROLOGY.md. The full run is the
//! `scoreboard` binary (many seeds, the table in METROLOGY.md).

use elastica_tests::rods::RODS;
use elastica_tests::score::{Score, WITHIN_3_SIGMA, run_case};

/// Seeds of the short run (the full run takes 1..=20).
const SEEDS: [u64; 2] = [101, 102];

fn conforms(name: &str) {
    let mut failures = Vec::new();
    for rod in &RODS {
        let mut s = Score::default();
        for seed in SEEDS {
            s.merge(&run_case(name, rod, seed));
        }
        println!(
            "{name:18} {:14} readings {:6} stable {:6} within 3 sigma {:.4} worst |z| {:5.2} time to stable median {:?} p95 {:?} broken {}",
            rod.name,
            s.readings,
            s.stable,
            s.within_3_fraction(),
            s.worst_z,
            s.time_to_stable_quantile(0.5),
            s.time_to_stable_quantile(0.95),
            s.violations
        );
        if !s.passes() {
            failures.push(format!(
                "{name} on {}: {} broken rules, {} plateaus late, {} never stable unexpectedly (plateaus {:?}), {:.4} within 3 sigma (at least {WITHIN_3_SIGMA}); {:#?}",
                rod.name,
                s.violations,
                s.late,
                s.missing,
                s.never_stable_at,
                s.within_3_fraction(),
                s.examples
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

macro_rules! scenario_tests {
    ($($test:ident: $name:literal,)*) => {
        $(
            #[test]
            fn $test() {
                conforms($name);
            }
        )*

        /// Every named scenario has its test here.
        #[test]
        fn every_scenario_is_covered() {
            let covered = [$($name),*];
            for n in elastica_sim::NAMES {
                assert!(covered.contains(&n), "{n} has no conformance test");
            }
        }
    };
}

scenario_tests! {
    step_load: "step-load",
    weight_sequence: "weight-sequence",
    friction: "friction",
    temperature_drift: "temperature-drift",
    glitchy_encoder: "glitchy-encoder",
    stuck_sensor: "stuck-sensor",
    below_range: "below-range",
    overload: "overload",
    bump: "bump",
    calibration: "calibration",
    homing: "homing",
    re_centre: "re-centre",
    spring: "spring",
    index_mark: "index-mark",
    routine_test: "routine-test",
}

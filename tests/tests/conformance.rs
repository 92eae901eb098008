//! The conformance suite, short version (CI): every scenario on every rod
//! and sensor set, a few seeds each, every reading scored against the
//! simulator's truth by the criteria of METROLOGY.md. The full run is the
//! `scoreboard` binary (many seeds, the table in METROLOGY.md).

use elastica_firmware::sim_source::{Counter, Replay};
use elastica_sim::trace::{params_of, parts};
use elastica_tests::rods::RODS;
use elastica_tests::score::{
    REPEAT_RATIO, Recording, Score, WITHIN_3_SIGMA, run_case, run_case_recorded,
};

/// Seeds of the short run (the full run takes 1..=20).
const SEEDS: [u64; 2] = [101, 102];

fn conforms(name: &str) {
    let mut failures = Vec::new();
    for rod in &RODS {
        let mut s = Score::default();
        let mut rec = Recording::default();
        s.merge(&run_case_recorded(name, rod, SEEDS[0], Some(&mut rec)));
        for seed in &SEEDS[1..] {
            s.merge(&run_case(name, rod, *seed));
        }
        if let Err(e) = replays_as_live(&rec, rod.counter) {
            failures.push(format!(
                "{name} on {}: the replay of its trace {e}",
                rod.name
            ));
        }
        println!(
            "{name:18} {:14} readings {:6} stable {:6} within 3 sigma {:.4} worst |z| {:5.2} time to stable median {:?} p95 {:?} broken {} repeatability observed/declared {:?}",
            rod.name,
            s.readings,
            s.stable,
            s.within_3_fraction(),
            s.worst_z,
            s.time_to_stable_quantile(0.5),
            s.time_to_stable_quantile(0.95),
            s.violations,
            s.repeat_ratio()
        );
        if let Some(why) = elastica_tests::rods::undetectable(name, rod.name) {
            println!("{name:18} {:14} not judged: {why}", rod.name);
            continue;
        }
        if !s.passes() {
            failures.push(format!(
                "{name} on {}: {} broken rules, {} plateaus late, {} never stable unexpectedly (plateaus {:?}), {:.4} within 3 sigma (at least {WITHIN_3_SIGMA}), repeatability observed/declared {:?} (within {REPEAT_RATIO:?}); {:#?}",
                rod.name,
                s.violations,
                s.late,
                s.missing,
                s.never_stable_at,
                s.within_3_fraction(),
                s.repeat_ratio(),
                s.examples
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The recorded trace, replayed as `elastica replay` does (the rod's
/// counter), gives the live run's measurements bit for bit.
fn replays_as_live(rec: &Recording, counter: Counter) -> Result<(), String> {
    let (comments, header, lines) = parts(&rec.trace);
    let params = params_of(comments).map_err(|e| format!("has a bad parameter {e:?}"))?;
    let header = header.ok_or("has no header line")?;
    let mut replay =
        Replay::new(header, &params, Some(counter)).map_err(|e| format!("cannot start: {e:?}"))?;
    let mut n = 0;
    for (i, (l, live)) in lines.zip(&rec.measurements).enumerate() {
        let (_, m) = replay.row(l).map_err(|e| format!("stops: {e}"))?;
        if m != *live {
            return Err(format!("differs at row {i}: {m:?}, live {live:?}"));
        }
        n += 1;
    }
    if n != rec.measurements.len() || n == 0 {
        return Err(format!(
            "has {n} rows for {} updates",
            rec.measurements.len()
        ));
    }
    Ok(())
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
    stuck_flagged: "stuck-flagged",
    vibration: "vibration",
}

//! Scenarios and the trace format: reproducible from (name, seed), every
//! parameter recorded, every column with its unit.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_sim::trace::{COLUMNS, VERSION, write_header, write_row};
use elastica_sim::{NAMES, Simulator, scenario};

fn trace(name: &str, seed: u64, seconds: f64) -> String {
    let sc = scenario(name).unwrap();
    let mut out = String::new();
    write_header(&mut out, name, seed, seconds, &sc.params).unwrap();
    let mut sim = Simulator::new(sc.params, sc.timeline, seed).unwrap();
    for _ in 0..(seconds * sc.params.sample_rate_hz) as usize {
        write_row(&mut out, &sim.next_sample().unwrap()).unwrap();
    }
    out
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    for name in ["step-load", "glitchy-encoder", "bump"] {
        assert_eq!(trace(name, 42, 3.0), trace(name, 42, 3.0), "{name}");
        assert_ne!(trace(name, 42, 3.0), trace(name, 43, 3.0), "{name}");
    }
}

#[test]
fn header_records_everything_and_columns_carry_units() {
    let t = trace("step-load", 7, 0.01);
    let mut lines = t.lines();
    assert_eq!(lines.next(), Some(VERSION));
    let comments: Vec<&str> = t.lines().filter(|l| l.starts_with('#')).collect();
    for key in [
        "scenario = step-load",
        "seed = 7",
        "friction_static_n",
        "psie_noise_rad",
        "quad_counts_per_m",
        "dt_s",
    ] {
        assert!(comments.iter().any(|c| c.contains(key)), "missing {key}");
    }
    let header = t.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(header.split(',').collect::<Vec<_>>(), COLUMNS.to_vec());
    let units = [
        "_s", "_code", "_valid", "_fresh", "_n", "_m", "_m_per_s", "_deg", "_nm2", "_c", "_motion",
        "_count", "quad_a", "quad_b",
    ];
    for c in COLUMNS {
        assert!(
            units.iter().any(|u| c.ends_with(u)),
            "column {c} has no unit"
        );
    }
    let rows: Vec<&str> = t.lines().filter(|l| !l.starts_with('#')).skip(1).collect();
    assert_eq!(rows.len(), 10);
    assert!(rows.iter().all(|r| r.split(',').count() == COLUMNS.len()));
}

#[test]
fn every_named_scenario_runs_and_behaves_as_described() {
    for name in NAMES {
        let sc = scenario(name).unwrap();
        assert!(!sc.about.is_empty());
        let mut sim = Simulator::new(sc.params, sc.timeline, 1).unwrap();
        let rows: Vec<_> = (0..(sc.duration_s * sc.params.sample_rate_hz) as usize)
            .map(|_| sim.next_sample().unwrap())
            .collect();
        let end = rows.last().unwrap().truth;
        let expect_end_stop = matches!(name, "friction" | "below-range" | "overload");
        if name == "calibration" {
            assert_eq!(rows[0].truth.a_m, end.a_m, "the calibration rod is clamped");
        }
        assert_eq!(
            end.motion == elastica_sim::mechanics::Motion::EndStop,
            expect_end_stop,
            "{name}: {end:?}"
        );
        if name == "below-range" {
            assert_eq!(end.a_m, sc.params.rod.lbar_m);
        }
        if name == "overload" {
            assert_eq!(end.a_m, 0.0);
        }
        if name == "homing" {
            assert_eq!(rows[0].quad_counter, 0, "counts from 0 at power-up");
            assert!(rows.iter().any(|r| r.home_switch), "reaches the home stop");
        }
        if name == "re-centre" {
            assert!(
                rows.iter()
                    .any(|r| r.truth.motion == elastica_sim::mechanics::Motion::EndStop),
                "runs to the end stop before it is re-centred"
            );
            assert_eq!(
                end.motion,
                elastica_sim::mechanics::Motion::Stuck,
                "{end:?}"
            );
        }
        if name == "spring" {
            // Settled by itself at the last weight's spring balance: the
            // net force (spring included) within the sleeve's friction.
            assert!(
                end.axial_force_n.abs() <= sc.params.rod.friction_static_n,
                "{end:?}"
            );
            assert!(end.v_m_per_s.abs() < 1e-6, "{end:?}");
        }
    }
    assert!(scenario("no-such-thing").is_none());
}

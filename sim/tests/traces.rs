//! Scenarios and the trace format: reproducible from (name, seed), every
//! parameter recorded, every column with its unit.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_sim::trace::{
    COLUMNS, Reader, TraceError, VERSION, params_of, parts, write_header, write_row,
};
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
        "_s",
        "_code",
        "_valid",
        "_fresh",
        "_n",
        "_m",
        "_m_per_s",
        "_deg",
        "_nm2",
        "_c",
        "_motion",
        "_count",
        "quad_a",
        "quad_b",
        "home_switch",
        "quad_counter",
        "quad_counter_last",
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

/// What is written reads back: every reading, the board's columns and the
/// instrument, exactly; a version 1 header still reads; a bad field is
/// named.
#[test]
fn a_trace_reads_back_as_written() {
    let sc = scenario("index-mark").unwrap();
    let mut sim = Simulator::new(sc.params, sc.timeline, 9).unwrap();
    let mut out = String::new();
    write_header(&mut out, "index-mark", 9, 3.0, &sc.params).unwrap();
    let rows: Vec<_> = (0..3000).map(|_| sim.next_sample().unwrap()).collect();
    for r in &rows {
        write_row(&mut out, r).unwrap();
    }
    assert!(
        rows.iter().any(|r| r.quad_index.is_some()),
        "the rod passes the mark"
    );
    let (comments, header, lines) = parts(&out);
    assert_eq!(params_of(comments).unwrap(), sc.params);
    let mut reader = Reader::new(header.unwrap()).unwrap();
    assert!(reader.has_counter());
    for (r, l) in rows.iter().zip(lines) {
        let s = reader.row(l).unwrap();
        assert_eq!(
            (s.t_s, s.psi0, s.psie, s.quad_a, s.quad_b, s.home_switch),
            (r.t_s, r.psi0, r.psie, r.quad_a, r.quad_b, r.home_switch)
        );
        assert_eq!(
            (
                s.quad_counter,
                s.quad_counter_last,
                s.quad_index,
                s.quad_index_fall
            ),
            (
                r.quad_counter,
                r.quad_counter_last,
                r.quad_index,
                r.quad_index_fall
            )
        );
        assert_eq!(
            (s.truth.p2_n, s.truth.a_m, s.truth.quad_count),
            (r.truth.p2_n, r.truth.a_m, r.truth.quad_count)
        );
    }
    // Version 1: no board columns; the counter is the recorded true count.
    let mut v1 = Reader::new("t_s,psi0_code,psi0_valid,psi0_fresh,psie_code,psie_valid,psie_fresh,quad_a,quad_b,true_quad_count").unwrap();
    assert!(!v1.has_counter());
    let s = v1.row("0.5,100,1,1,9000,1,0,1,0,2000").unwrap();
    assert_eq!(
        (s.quad_counter, s.home_switch, s.quad_index),
        (2000, false, None)
    );
    assert!(!s.psie.fresh && s.psie.code == 9000 && s.quad_a && !s.quad_b);
    assert_eq!(
        v1.row("0.5,100,1,1,9000,2,0,1,0,2000").unwrap_err(),
        TraceError::BadField {
            row: 1,
            column: "psie_valid"
        }
    );
    assert_eq!(
        v1.row("0.5,100,1,1,70000,1,0,1,0,2000").unwrap_err(),
        TraceError::BadField {
            row: 1,
            column: "psie_code"
        }
    );
    assert_eq!(
        v1.row("inf,100,1,1,9000,1,0,1,0,2000").unwrap_err(),
        TraceError::BadField {
            row: 1,
            column: "t_s"
        }
    );
    assert_eq!(
        Reader::new("t_s,psi0_code").unwrap_err(),
        TraceError::MissingColumn("psi0_valid")
    );
}

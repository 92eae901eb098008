//! Sensor models measured from long traces against their configured
//! values, and the quadrature edge sequence decoded back to the position.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_sim::sensors::{angle_code, code_angle};
use elastica_sim::{EventKind, Fault, Sample, SensorId, SimParams, Simulator, Timeline, scenario};

fn run(p: SimParams, t: Timeline, seed: u64, seconds: f64) -> Vec<Sample> {
    let mut sim = Simulator::new(p, t, seed).unwrap();
    (0..(seconds * p.sample_rate_hz) as usize)
        .map(|_| sim.next_sample().unwrap())
        .collect()
}

/// Wrapped difference of two angles (rad), in (-pi, pi].
fn wrap(d: f64) -> f64 {
    let t = std::f64::consts::TAU;
    d - t * (d / t).round()
}

#[test]
fn noiseless_codes_are_the_quantised_truth_with_offset() {
    let mut p = SimParams::default();
    p.psie.noise_rad = 0.0;
    p.psie.offset_rad = 0.01;
    p.psie.bits = 12;
    let rows = run(p, Timeline::default(), 5, 1.0);
    for s in rows.iter().filter(|s| s.psie.fresh) {
        assert_eq!(s.psie.code, angle_code(s.truth.psie_rad + 0.01, 12));
    }
    assert_eq!(
        rows.iter().filter(|s| s.psie.fresh).count(),
        100,
        "100 Hz for 1 s"
    );
}

#[test]
fn noise_standard_deviation_matches_configuration() {
    let p = SimParams::default();
    let rows = run(p, Timeline::default(), 11, 60.0);
    let r: Vec<f64> = rows
        .iter()
        .filter(|s| s.psi0.fresh)
        .map(|s| wrap(code_angle(s.psi0.code, 14) - s.truth.psi0_rad))
        .collect();
    let n = r.len() as f64;
    let mean = r.iter().sum::<f64>() / n;
    let sd = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // Noise and the quantisation step q (uniform: q^2/12) add in variance.
    let q = std::f64::consts::TAU / 16384.0;
    let expected = (p.psi0.noise_rad.powi(2) + q * q / 12.0).sqrt();
    assert!(n >= 5999.0);
    assert!(
        (sd / expected - 1.0).abs() < 0.05,
        "measured {sd:e}, expected {expected:e}"
    );
    assert!(mean.abs() < 4.0 * expected / n.sqrt(), "bias {mean:e}");
}

#[test]
fn angle_glitch_rate_stuck_and_dropout() {
    let p = SimParams::default();
    let mut t = Timeline::default();
    t.push(0.0, EventKind::Fault(SensorId::Psie, Fault::Glitches(0.2)));
    t.push(20.0, EventKind::Fault(SensorId::Psie, Fault::Stuck));
    t.push(22.0, EventKind::Fault(SensorId::Psie, Fault::Dropout));
    let rows = run(p, t, 17, 24.0);
    let fresh = |lo: f64, hi: f64| {
        rows.iter()
            .filter(move |s| s.psie.fresh && s.t_s >= lo && s.t_s < hi)
    };
    let far = fresh(0.0, 20.0)
        .filter(|s| wrap(code_angle(s.psie.code, 14) - s.truth.psie_rad).abs() > 0.01)
        .count();
    let n = fresh(0.0, 20.0).count() as f64;
    let expected = 0.2 * n; // a random code lands within 0.01 rad of the truth 0.3 % of the time
    assert!(
        (far as f64 - expected).abs() < 4.0 * (n * 0.2 * 0.8f64).sqrt(),
        "{far} garbage codes of {n}, expected {expected}"
    );
    let stuck: Vec<u16> = fresh(20.0, 22.0).map(|s| s.psie.code).collect();
    assert!(stuck.windows(2).all(|w| w[0] == w[1]) && stuck.len() == 200);
    assert!(fresh(22.0, 24.0).all(|s| !s.psie.valid));
    assert!(fresh(0.0, 22.0).all(|s| s.psie.valid));
}

/// x4 quadrature decoding: +-1 per valid transition, an error for a double
/// change (invalid: both lines at once).
fn decode(rows: &[Sample], start: i64) -> (Vec<i64>, usize) {
    let mut count = start;
    let mut invalid = 0;
    let mut prev = (rows[0].quad_a, rows[0].quad_b);
    let mut out = vec![count];
    let idx = |s: (bool, bool)| -> i64 {
        match s {
            (false, false) => 0,
            (true, false) => 1,
            (true, true) => 2,
            (false, true) => 3,
        }
    };
    for s in &rows[1..] {
        let now = (s.quad_a, s.quad_b);
        match (idx(now) - idx(prev)).rem_euclid(4) {
            0 => {}
            1 => count += 1,
            3 => count -= 1,
            _ => invalid += 1,
        }
        prev = now;
        out.push(count);
    }
    (out, invalid)
}

#[test]
fn quadrature_decodes_back_to_the_true_position() {
    // The knock slides the rod across many counts, slowly enough for 1 kHz.
    let sc = scenario("bump").unwrap();
    let rows = run(sc.params, sc.timeline, 2, sc.duration_s);
    let moved = rows.last().unwrap().truth.quad_count - rows[0].truth.quad_count;
    assert!(
        moved.abs() >= 5,
        "the knock should move the rod: {moved} counts"
    );
    let (counts, invalid) = decode(&rows, rows[0].truth.quad_count);
    assert_eq!(invalid, 0);
    for (s, c) in rows.iter().zip(&counts) {
        assert_eq!(*c, s.truth.quad_count, "at t = {}", s.t_s);
    }
}

#[test]
fn quadrature_glitch_rate_matches_configuration() {
    let mut p = SimParams::default();
    p.quad.counts_per_m = 1e5;
    let mut t = Timeline::default();
    t.push(0.0, EventKind::Fault(SensorId::Quad, Fault::Glitches(0.02)));
    let rows = run(p, t, 23, 10.0);
    let (_, invalid) = decode(&rows, 0);
    // Each glitch flips both lines for one sample: two invalid transitions.
    let n = rows.len() as f64;
    let expected = 2.0 * 0.02 * 0.98 * n;
    assert!(
        (invalid as f64 - expected).abs() < 5.0 * (2.0 * expected).sqrt(),
        "{invalid} invalid transitions, expected {expected}"
    );
}

#[test]
fn missed_quadrature_transitions_lose_counts() {
    // A rod sliding out fast under overload, sampled finely, with 10 % of
    // due transitions missed: the decoder sees double steps (invalid) and
    // ends short of the true travel.
    let sc = scenario("overload").unwrap();
    let mut p = sc.params;
    p.dt_s = 1e-4;
    p.sample_rate_hz = 1e4;
    let mut t = sc.timeline;
    t.push(1.0, EventKind::Fault(SensorId::Quad, Fault::Missed(0.1)));
    let rows = run(p, t, 4, 2.0);
    let clean: Vec<_> = rows.iter().take_while(|s| s.t_s < 1.0).cloned().collect();
    let (c, bad) = decode(&clean, clean[0].truth.quad_count);
    assert_eq!(
        (c.last().copied(), bad),
        (Some(clean.last().unwrap().truth.quad_count), 0)
    );
    let (counts, invalid) = decode(&rows, rows[0].truth.quad_count);
    let travel = rows.last().unwrap().truth.quad_count - rows[0].truth.quad_count;
    assert!(travel.abs() > 100, "the rod should slide: {travel}");
    assert!(invalid > 0, "missed transitions must show as invalid steps");
    assert_ne!(
        *counts.last().unwrap(),
        rows.last().unwrap().truth.quad_count
    );
}

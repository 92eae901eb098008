//! The reference inputs a real board gives, noise included: the end-stop
//! switch homes only when held closed with the rod at rest and near the
//! stop, and the index input counts only when an index is configured, and
//! then only near the mark's expected place.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_firmware::pipeline::{
    Config, HOME_SWITCH_SAMPLES, INDEX_WINDOW_COUNTS, Pipeline, RawSample,
};

fn raw(count: i32, switch: bool, index: Option<i32>) -> RawSample {
    RawSample {
        psi0: None,
        psie: None,
        quad_count: count,
        quad_invalid: 0,
        home_switch: switch,
        quad_index: index,
    }
}

/// A pipeline that homes at the weight's end stop, and its clock (ms).
fn homing(index: u8) -> (Pipeline, u32) {
    let cfg = Config {
        homing: 1,
        quad_index: index,
        ..Config::default()
    };
    (Pipeline::new(cfg).unwrap(), 0)
}

/// `n` samples at 1 kHz, the count still.
fn rest(p: &mut Pipeline, t: &mut u32, n: u32, count: i32, switch: bool) {
    for _ in 0..n {
        *t += 1;
        p.on_sample(*t, raw(count, switch, None));
    }
}

#[test]
fn the_end_stop_switch_homes_only_when_held() {
    let (mut p, mut t) = homing(0);
    rest(&mut p, &mut t, 100, 500, false);
    assert!(!p.homed());
    // A single noisy sample, then one short of the count.
    rest(&mut p, &mut t, 1, 500, true);
    rest(&mut p, &mut t, 1, 500, false);
    rest(
        &mut p,
        &mut t,
        u32::from(HOME_SWITCH_SAMPLES) - 1,
        500,
        true,
    );
    rest(&mut p, &mut t, 1, 500, false);
    assert!(!p.homed(), "noise homed the length");
    rest(&mut p, &mut t, u32::from(HOME_SWITCH_SAMPLES), 500, true);
    assert!(p.homed());
    let a0 = p.length_of(500).unwrap();
    assert!(a0.abs() < 1e-3, "homed at the weight's stop: {a0}");
    // The rod at 0.2 m (2000 counts on), at rest: a switch held closed
    // there is a fault of the switch, not the stop.
    rest(&mut p, &mut t, 100, 2500, false);
    rest(&mut p, &mut t, 200, 2500, true);
    assert_eq!(p.length_of(2500), Some(a0 + 0.2), "the reference moved");
    // Back at the stop, held: referenced there again (a count of drift).
    rest(&mut p, &mut t, 100, 501, false);
    rest(&mut p, &mut t, 100, 501, true);
    assert!(p.length_of(501).unwrap().abs() < 1e-3);
}

#[test]
fn the_index_input_counts_only_when_configured() {
    for index in [0, 1] {
        let (mut p, mut t) = homing(index);
        rest(&mut p, &mut t, 50, 500, true);
        assert!(p.homed());
        rest(&mut p, &mut t, 1, 1500, false);
        t += 1;
        p.on_sample(t, raw(1500, false, Some(1500)));
        rest(&mut p, &mut t, 100, 1500, false);
        let learned = p.take_learned_index(t);
        if index == 0 {
            assert_eq!(learned, None, "a floating input learned a mark");
            assert_eq!(p.config().index_a_m, -1.0);
        } else {
            let a = learned.expect("learned");
            assert!((a - p.length_of(1500).unwrap()).abs() < 1e-12);
        }
    }
}

#[test]
fn a_capture_far_from_the_mark_is_noise() {
    let cfg = Config {
        homing: 0,
        quad_index: 1,
        index_a_m: 0.10005,
        ..Config::default()
    };
    let mut p = Pipeline::new(cfg).unwrap();
    let mut t = 0;
    // Right from start: count 2000 is at (2000 + 1/2 - 1000) / 1e4 m.
    rest(&mut p, &mut t, 50, 2000, false);
    let a = p.length_of(2000).unwrap();
    assert!((a - 0.10005).abs() < 1e-12, "{a}");
    // A noise edge at 0.05 m: ignored.
    t += 1;
    p.on_sample(t, raw(1500, false, Some(1500)));
    assert_eq!(p.length_of(2000), Some(a));
    // The mark two counts off where it is expected: put right.
    let off = 2.0;
    assert!(off <= INDEX_WINDOW_COUNTS);
    t += 1;
    p.on_sample(t, raw(2002, false, Some(2002)));
    assert!((p.length_of(2002).unwrap() - 0.10005).abs() < 1e-12);
}

//! Zero as a weighing instrument sets it (OIML R76-1, 4.5), in the
//! conformance suite: the whole application on the simulator, each
//! behaviour with a scenario that exercises it and the simulator's truth
//! to judge it.
//!
//! - zero tracking follows a slow drift of the empty pan, at most 0.5 e/s,
//!   and never writes the store;
//! - a zero far from the adjusted zero (beyond 4 % of Max) is refused, on
//!   both protocols, and one inside is taken;
//! - the initial zero at power-up takes a load within 20 % of Max of the
//!   adjusted zero, clears the tare and is stored, and refuses one beyond.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::SimFlash;
use common::session::{Host, run, store};
use elastica_firmware::app::App;
use elastica_proto::{Decoder, Message, ZeroState, config_key as key, error_code};
use elastica_sim::{EventKind, SimParams, Simulator, Timeline, scenario};

/// The default instrument: Max 12 N, e 0.01 N, the empty pan 6 N.
const MAX_N: f64 = 12.0;
const E_N: f64 = 0.01;
const PAN_N: f64 = 6.0;

fn host() -> Host {
    Host {
        seq: 0,
        dec: Decoder::new(),
    }
}

fn params(pan_n: f64) -> SimParams {
    let mut p = scenario("step-load").unwrap().params;
    p.p2_start_n = pan_n;
    p
}

fn zero_state(app: &mut App<SimFlash>, host: &mut Host, now: u32) -> ZeroState {
    match host.reply(app, now, Message::GetZero) {
        Message::ZeroReply(z) => z,
        m => panic!("{m:?}"),
    }
}

fn set(app: &mut App<SimFlash>, host: &mut Host, now: u32, k: u8, value: f64) {
    assert_eq!(
        host.reply(app, now, Message::SetConfig { key: k, value }),
        Message::ConfigValue { key: k, value }
    );
}

/// The app and simulator after a zero on the empty pan at 2.5 s (the
/// adjusted zero), the pan then following `timeline`.
fn zeroed_on(timeline: Timeline, gain: f64) -> (App<SimFlash>, Simulator, Host) {
    let mut sim = Simulator::new(params(PAN_N), timeline, 7).unwrap();
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut h = host();
    set(&mut app, &mut h, 0, key::ZERO_TRACKING_GAIN, gain);
    run(&mut app, &mut sim, &mut h, 2500);
    assert_eq!(
        h.reply(&mut app, 2500, Message::Zero),
        Message::Ack { of: 0x04 }
    );
    (app, sim, h)
}

/// A drift of the empty pan: `steps` steps of `step_n` every `every_s`
/// from 3 s.
fn drift(step_n: f64, every_s: f64, steps: usize) -> Timeline {
    let mut t = Timeline::default();
    for i in 1..=steps {
        assert!(t.push(
            3.0 + every_s * i as f64,
            EventKind::SetWeight(PAN_N + step_n * i as f64)
        ));
    }
    t
}

#[test]
fn zero_tracking_follows_a_slow_drift_of_the_empty_pan_without_writing_the_store() {
    // 0.2 e/s: 30 steps of 0.1 e every 0.5 s, 3 e in all.
    let (app, mut sim, mut h) = zeroed_on(drift(0.1 * E_N, 0.5, 30), 0.01);
    let before = app.into_store().release();
    let mut app = App::new(store(before.clone()), 1);
    run(&mut app, &mut sim, &mut h, 17_000);
    let z = zero_state(&mut app, &mut h, 19_500);
    let truth = PAN_N + 30.0 * 0.1 * E_N;
    assert!(
        (z.zero_n - truth).abs() < E_N,
        "the zero follows the pan to within 1 e: {z:?}, truth {truth}"
    );
    assert!(z.tracking_n > 2.0 * E_N, "{z:?}");
    let frames = run(&mut app, &mut sim, &mut h, 10);
    assert!(frames.is_empty(), "no stream asked for");
    assert_eq!(
        app.into_store().release().mem,
        before.mem,
        "tracking never writes the store"
    );

    // Off (gain 0): the same drift reads as 3 e on the empty pan.
    let (mut app, mut sim, mut h) = zeroed_on(drift(0.1 * E_N, 0.5, 30), 0.0);
    run(&mut app, &mut sim, &mut h, 17_000);
    let z = zero_state(&mut app, &mut h, 19_500);
    assert_eq!(z.tracking_n, 0.0);
    assert!((z.zero_n - PAN_N).abs() < E_N, "{z:?}");
    let net = app.last().and_then(|m| m.p2_n).unwrap();
    assert!(
        (net - 30.0 * 0.1 * E_N).abs() < E_N,
        "the drift shows: {net}"
    );
}

#[test]
fn zero_tracking_is_at_most_half_an_interval_per_second() {
    // 0.8 e/s: 30 steps of 0.4 e every 0.5 s, 12 e in 15 s, each stable
    // for a while after it settles; the band (4 e) wide enough that a
    // faster tracking would follow it all.
    let (mut app, mut sim, mut h) = zeroed_on(drift(0.4 * E_N, 0.5, 30), 1.0);
    set(&mut app, &mut h, 2500, key::ZERO_TRACKING_BAND_E, 4.0);
    let t0 = 3000;
    run(&mut app, &mut sim, &mut h, t0 - 2500);
    let start = zero_state(&mut app, &mut h, t0).tracking_n;
    for s in 1..=15 {
        run(&mut app, &mut sim, &mut h, 1000);
        let z = zero_state(&mut app, &mut h, t0 + 1000 * s);
        assert!(
            (z.tracking_n - start).abs() <= 0.5 * E_N * s as f64 + 1e-12,
            "after {s} s tracking moved {} N: {z:?}",
            z.tracking_n - start
        );
    }
}

#[test]
fn a_zero_far_from_the_adjusted_zero_is_refused() {
    // 4 % of Max is 0.48 N: +0.6 N is out, +0.3 N in, -0.6 N out.
    let mut t = Timeline::default();
    t.push(3.0, EventKind::SetWeight(PAN_N + 0.6));
    t.push(6.0, EventKind::SetWeight(PAN_N + 0.3));
    t.push(9.0, EventKind::SetWeight(PAN_N - 0.6));
    let (mut app, mut sim, mut h) = zeroed_on(t, 0.01);
    let adjusted = zero_state(&mut app, &mut h, 2500).adjusted_n;
    assert!((adjusted - PAN_N).abs() < E_N, "{adjusted}");
    run(&mut app, &mut sim, &mut h, 3000);
    assert_eq!(
        h.reply(&mut app, 5500, Message::Zero),
        Message::Error {
            of: 0x04,
            code: error_code::OUT_OF_RANGE
        }
    );
    // MT-SICS: the upper limit of the zero-setting range exceeded.
    let mut tx = [0u8; 64];
    let n = app.on_bytes(5500, b"ZI\r\n", &mut tx);
    assert_eq!(&tx[..n], b"ZI +\r\n");
    let z = zero_state(&mut app, &mut h, 5500);
    assert!((z.zero_n - PAN_N).abs() < E_N, "nothing changed: {z:?}");
    run(&mut app, &mut sim, &mut h, 3000);
    assert_eq!(
        h.reply(&mut app, 8500, Message::Zero),
        Message::Ack { of: 0x04 }
    );
    let z = zero_state(&mut app, &mut h, 8500);
    assert!((z.zero_n - (PAN_N + 0.3)).abs() < E_N, "{z:?}");
    assert_eq!(
        z.adjusted_n, adjusted,
        "a later zero keeps the adjusted zero"
    );
    run(&mut app, &mut sim, &mut h, 3000);
    let n = app.on_bytes(11_500, b"ZI\r\n", &mut tx);
    assert_eq!(&tx[..n], b"ZI -\r\n");
}

/// A power-up on a pan of `pan_n` with the flash `flash`; the zero state
/// 3 s later.
fn power_up(flash: SimFlash, pan_n: f64) -> (App<SimFlash>, ZeroState) {
    let mut sim = Simulator::new(params(pan_n), Timeline::default(), 11).unwrap();
    let mut app = App::new(store(flash), 1);
    let mut h = host();
    run(&mut app, &mut sim, &mut h, 3000);
    let z = zero_state(&mut app, &mut h, 3000);
    (app, z)
}

#[test]
fn the_initial_zero_takes_a_load_within_20_percent_of_max_and_refuses_one_beyond() {
    // Adjusted and zeroed on the empty pan, the initial zero on, a tare.
    let (mut app, mut sim, mut h) = zeroed_on(Timeline::default(), 0.01);
    set(&mut app, &mut h, 2600, key::INITIAL_ZERO, 1.0);
    run(&mut app, &mut sim, &mut h, 1000);
    assert_eq!(
        h.reply(&mut app, 3600, Message::Tare),
        Message::Ack { of: 0x05 }
    );
    let flash = app.into_store().release();

    // Power-up with 0.3 N more on the pan (2.5 % of Max): taken.
    let (app, z) = power_up(flash, PAN_N + 0.3);
    assert_eq!(z.initial(), 2, "set: {z:?}");
    assert!((z.zero_n - (PAN_N + 0.3)).abs() < E_N, "{z:?}");
    assert_eq!(
        (z.flags & ZeroState::TARED, z.tare_n),
        (0, 0.0),
        "tare cleared"
    );
    assert!(
        (z.adjusted_n - PAN_N).abs() < E_N,
        "the adjusted zero stays"
    );
    // Stored as a zero command's: the next power-up (initial zero refused
    // there) finds it.
    let flash = app.into_store().release();

    // Power-up with 3 N more than the adjusted zero (25 % of Max): refused,
    // the stored zero in force.
    let (_, z) = power_up(flash, PAN_N + 0.25 * MAX_N);
    assert_eq!(z.initial(), 3, "refused: {z:?}");
    assert_ne!(z.flags & ZeroState::INITIAL_ABOVE, 0);
    assert!(
        (z.zero_n - (PAN_N + 0.3)).abs() < E_N,
        "the stored zero (the last initial zero): {z:?}"
    );
}

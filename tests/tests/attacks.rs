//! The instrument attacked as a careless or hostile client would: values
//! out of their domain, a store that fails, frames of another version and
//! malformed payloads, bursts of requests, Reset, damaged flash. Nothing may
//! cost the user the last good calibration, and every promise of
//! PROTOCOL.md holds.

mod common;
use common::{SECTOR, SimFlash};
use elastica_firmware::app::App;
use elastica_firmware::pipeline::{Config, Status, ZeroTare};
use elastica_firmware::record;
use elastica_firmware::storage::Store;
use elastica_proto::config_key as key;
use elastica_proto::error_code as code;
use elastica_proto::{Calibration, Decoder, Frame, MAX_ENCODED, Message, encode};

fn store(flash: SimFlash) -> Store<SimFlash> {
    Store::new(flash, 0, 2 * SECTOR as u32).unwrap()
}

/// A device whose store holds a good calibration and a zero.
fn calibrated() -> (SimFlash, Config, ZeroTare) {
    let good = Config {
        b_nm2: 0.0987,
        scale_interval_n: 0.02,
        ..Config::default()
    };
    let z = ZeroTare {
        zero_n: 5.99,
        tare_n: 0.0,
        zeroed: true,
        tared: false,
        adjusted_n: Some(5.99),
        tracking_n: 0.0,
    };
    let mut s = store(SimFlash::new());
    record::write(&mut s, &good, &z).unwrap();
    (s.release(), good, z)
}

/// Sends `msg` with sequence number `seq` and returns every frame back.
fn ask(app: &mut App<SimFlash>, seq: u16, msg: Message) -> Vec<Frame> {
    let mut buf = [0u8; MAX_ENCODED];
    let n = encode(&Frame { seq, msg }, &mut buf).unwrap();
    raw(app, &buf[..n])
}

/// Feeds raw bytes one at a time (as a UART) and decodes what comes back.
fn raw(app: &mut App<SimFlash>, bytes: &[u8]) -> Vec<Frame> {
    let mut dec = Decoder::new();
    let mut out = Vec::new();
    for &b in bytes {
        let mut tx = [0u8; MAX_ENCODED];
        let n = app.on_bytes(0, &[b], &mut tx);
        out.extend(
            tx[..n]
                .iter()
                .filter_map(|&b| dec.push(b))
                .map(|r| r.unwrap()),
        );
    }
    // The ticks after: a configuration change is stored and applied over
    // two, the bytes held meanwhile taken in the next.
    for t in 1..=6 {
        let mut tx = [0u8; 512];
        let n = app.poll(t, &mut tx);
        out.extend(
            tx[..n]
                .iter()
                .filter_map(|&b| dec.push(b))
                .map(|r| r.unwrap()),
        );
    }
    out
}

fn only(frames: Vec<Frame>) -> Message {
    assert_eq!(frames.len(), 1, "{frames:?}");
    frames[0].msg
}

/// Item 1 of the hardening issue: every value out of its domain is
/// refused with Error 3, and after a restart the last good calibration and
/// the zero are still there.
#[test]
fn every_refused_value_leaves_the_last_good_calibration() {
    let mut attacks: Vec<(String, Message)> = Vec::new();
    for (k, vs) in [
        (
            key::SCALE_INTERVAL_N,
            &[f64::NAN, -0.01, 0.0, f64::INFINITY][..],
        ),
        (key::STABLE_BAND_E, &[f64::NAN, -1.0, 1e300]),
        (key::MAX_FRICTION_N, &[f64::NAN, f64::INFINITY]),
        (key::B_NM2, &[1e40, f64::NAN, -0.1]),
        (key::ALPHA_RAD, &[2.0, f64::NEG_INFINITY]),
        (key::B_REL_SIGMA, &[-1e-3, 0.9]),
        (key::STABLE_WINDOW_S, &[0.0, 1e9]),
    ] {
        for &v in vs {
            attacks.push((
                format!("key {k} = {v}"),
                Message::SetConfig { key: k, value: v },
            ));
        }
    }
    let cal = Calibration {
        alpha_rad: 30f64.to_radians(),
        p1_n: 5.0,
        b_nm2: 0.1,
        lbar_m: 0.5,
        psi0_offset_rad: 0.0,
        psie_offset_rad: 0.0,
        quad_counts_per_m: 1e4,
    };
    for (what, c) in [
        (
            "NaN offset",
            Calibration {
                psi0_offset_rad: f32::NAN,
                ..cal
            },
        ),
        (
            "infinite offset",
            Calibration {
                psie_offset_rad: f32::INFINITY,
                ..cal
            },
        ),
        (
            "infinite counts",
            Calibration {
                quad_counts_per_m: f32::INFINITY,
                ..cal
            },
        ),
        (
            "zero counts",
            Calibration {
                quad_counts_per_m: 0.0,
                ..cal
            },
        ),
        ("B 1e40", Calibration { b_nm2: 1e40, ..cal }),
    ] {
        attacks.push((what.into(), Message::WriteCalibration(c)));
    }
    for (what, attack) in attacks {
        let (flash, good, z) = calibrated();
        let mut app = App::new(store(flash), 1);
        let reply = only(ask(&mut app, 9, attack));
        assert_eq!(
            reply,
            Message::Error {
                of: attack.kind(),
                code: code::OUT_OF_RANGE
            },
            "{what}"
        );
        assert_eq!(app.pipeline().config(), &good, "{what}: applied");
        // A restart finds the calibration and the zero.
        let app = App::new(store(app.into_store().release()), 1);
        assert_eq!(app.pipeline().config(), &good, "{what}: lost at restart");
        assert_eq!(app.pipeline().zero_tare(), z, "{what}: zero lost");
    }
}

/// Error 5 for a configuration: nothing applied (only Zero and Tare stay
/// in force unstored).
#[test]
fn a_configuration_the_store_refuses_is_not_applied() {
    let (mut flash, good, _) = calibrated();
    flash.budget = Some(0);
    let mut app = App::new(store(flash), 1);
    let reply = only(ask(
        &mut app,
        3,
        Message::SetConfig {
            key: key::SCALE_INTERVAL_N,
            value: 0.05,
        },
    ));
    assert_eq!(
        reply,
        Message::Error {
            of: 0x03,
            code: code::STORAGE
        }
    );
    assert_eq!(app.pipeline().config(), &good);
    assert_eq!(
        only(ask(
            &mut app,
            4,
            Message::GetConfig {
                key: key::SCALE_INTERVAL_N
            }
        )),
        Message::ConfigValue {
            key: key::SCALE_INTERVAL_N,
            value: 0.02
        }
    );
}

/// Frames of another version and malformed payloads arrive intact: each
/// gets Error 2 with its own sequence number; garbage gets nothing.
#[test]
fn frames_of_another_version_and_malformed_payloads_are_answered() {
    let mut app = App::new(store(SimFlash::new()), 1);
    let frame = |body: &[u8]| {
        let mut raw = body.to_vec();
        raw.extend_from_slice(&elastica_proto::crc32(body).to_le_bytes());
        let mut enc = vec![0u8; 80];
        let n = elastica_proto::cobs::encode(&raw, &mut enc).unwrap();
        enc.truncate(n);
        enc.push(0);
        enc
    };
    // Version 1 (an older host's) Identify, seq 0x0107.
    let v = elastica_proto::VERSION;
    let f = raw(&mut app, &frame(&[v - 1, 0x01, 0x07, 0x01]));
    assert_eq!(f.len(), 1);
    assert_eq!(
        (f[0].seq, f[0].msg),
        (
            0x0107,
            Message::Error {
                of: 0x01,
                code: code::MALFORMED
            }
        )
    );
    // GetConfig with two payload bytes instead of one; StreamStart with raw = 7.
    for (body, kind) in [
        (vec![v, 0x02, 0x09, 0x00, 5, 6], 0x02),
        (vec![v, 0x06, 0x0A, 0x00, 10, 0, 7], 0x06),
    ] {
        let f = raw(&mut app, &frame(&body));
        assert_eq!(f.len(), 1, "{body:?}");
        assert_eq!(
            f[0].msg,
            Message::Error {
                of: kind,
                code: code::MALFORMED
            }
        );
        assert_eq!(f[0].seq, u16::from_le_bytes([body[2], body[3]]));
    }
    // Garbage and a CRC error: no reply, counted.
    assert!(raw(&mut app, b"\x00garbage\x00").is_empty());
    let mut bad = frame(&[v, 0x01, 0, 0]);
    bad[2] ^= 0x40;
    assert!(raw(&mut app, &bad).is_empty());
    match only(ask(&mut app, 1, Message::LinkStats)) {
        Message::LinkStatsReply {
            rejected, dropped, ..
        } => {
            assert!(rejected >= 5, "{rejected}");
            assert_eq!(dropped, 0);
        }
        m => panic!("{m:?}"),
    }
}

/// A hundred requests in one burst get a hundred whole replies; a reply
/// that finds no room is counted, never cut.
#[test]
fn a_burst_of_requests_gets_every_reply() {
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut burst = Vec::new();
    for seq in 0..100u16 {
        let mut buf = [0u8; MAX_ENCODED];
        let n = encode(
            &Frame {
                seq,
                msg: Message::ReadCalibration,
            },
            &mut buf,
        )
        .unwrap();
        burst.extend_from_slice(&buf[..n]);
    }
    let replies = raw(&mut app, &burst);
    assert_eq!(replies.len(), 100);
    assert!(
        replies
            .iter()
            .enumerate()
            .all(|(i, f)| f.seq == i as u16 && matches!(f.msg, Message::CalibrationReply(_)))
    );
    // The whole burst at once into a buffer with room for ten replies:
    // ten whole replies, ninety counted.
    let mut tx = vec![0u8; 10 * 52];
    let n = app.on_bytes(0, &burst, &mut tx);
    let mut dec = Decoder::new();
    let whole = tx[..n]
        .iter()
        .filter_map(|&b| dec.push(b))
        .filter(|r| r.is_ok())
        .count();
    assert_eq!(dec.stats().rejected, 0, "no cut frame");
    assert_eq!(whole as u32 + app.dropped(), 100);
    assert!(app.dropped() > 0);
}

/// Reset answers, then restarts the application as at power-up: the
/// stream stops, the stored zero comes back, the board is told to restart
/// the chip.
#[test]
fn reset_restarts_the_application() {
    let (flash, good, z) = calibrated();
    let mut app = App::new(store(flash), 1);
    only(ask(
        &mut app,
        1,
        Message::StreamStart {
            rate_hz: 10,
            raw: false,
            guidance: false,
        },
    ));
    let reply = only(ask(&mut app, 2, Message::Reset));
    assert_eq!(reply, Message::Ack { of: 0x0C });
    assert!(app.take_reset() && !app.take_reset());
    match only(ask(&mut app, 3, Message::Status)) {
        Message::StatusReply { rate_hz, flags, .. } => {
            assert_eq!(rate_hz, 0, "the stream stopped");
            assert_eq!(flags & Status::ZEROED, Status::ZEROED);
        }
        m => panic!("{m:?}"),
    }
    assert_eq!(app.pipeline().config(), &good);
    assert_eq!(app.pipeline().zero_tare(), z);
}

/// A damaged slot is reported (SelfTest bit 1, the status word) while the
/// last good record stays in force; a good save mends it.
#[test]
fn a_damaged_record_is_reported_and_the_good_one_kept() {
    let (mut flash, good, _) = calibrated();
    // A later batch (the defaults again) with a bit lost in its first
    // unit: its commit no longer closes a batch of good values.
    let mut s = store(flash.clone());
    record::write(&mut s, &Config::default(), &Default::default()).unwrap();
    flash = s.release();
    let batch = 16 * (1 + record::to_items(&good, &Default::default()).len() + 1);
    flash.mem[batch + 5] ^= 0x01;
    let mut app = App::new(store(flash), 1);
    assert_eq!(app.pipeline().config(), &good, "the older good record");
    match only(ask(&mut app, 1, Message::SelfTest)) {
        Message::SelfTestReply { failed, .. } => assert_eq!(failed & 0b10, 0b10),
        m => panic!("{m:?}"),
    }
    match only(ask(&mut app, 2, Message::Status)) {
        Message::StatusReply { flags, .. } => {
            assert_eq!(flags & Status::STORE_DAMAGED, Status::STORE_DAMAGED)
        }
        m => panic!("{m:?}"),
    }
    // Storing the configuration again overwrites the damaged slot.
    only(ask(
        &mut app,
        3,
        Message::SetConfig {
            key: key::SCALE_INTERVAL_N,
            value: 0.02,
        },
    ));
    match only(ask(&mut app, 4, Message::SelfTest)) {
        Message::SelfTestReply { failed, .. } => assert_eq!(failed & 0b10, 0),
        m => panic!("{m:?}"),
    }
}

/// A change of the scale rebuilds the weighing tables a step per sample
/// (or per idle call): every request that arrives meanwhile is answered at
/// once, there is no weight until the tables stand, and then there is.
#[test]
fn no_request_waits_for_the_table_build() {
    use elastica_firmware::sim_source::raw_sample;
    use elastica_sim::{Simulator, scenario};
    let sc = scenario("step-load").unwrap();
    let mut sim = Simulator::new(sc.params, sc.timeline, 3).unwrap();
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut tx = [0u8; 256];
    let mut t = 0;
    let mut tick = |app: &mut App<SimFlash>| {
        let s = sim.next_sample().unwrap();
        t = (s.t_s * 1000.0).round() as u32;
        app.on_sample(t, raw_sample(&s), &mut tx);
        app.last().unwrap()
    };
    // The start's build: about 1,200 steps, one per sample.
    for _ in 0..3000 {
        if tick(&mut app).p2_n.is_some() {
            break;
        }
    }
    assert!(
        app.last().unwrap().p2_n.is_some(),
        "weighing before the change"
    );
    // A change of the scale (the rod's stiffness) rebuilds the tables.
    let b = app.pipeline().config().b_nm2;
    assert!(matches!(
        only(ask(
            &mut app,
            1,
            Message::SetConfig {
                key: key::B_NM2,
                value: b * (1.0 + 1e-4)
            }
        )),
        Message::ConfigValue { .. }
    ));
    let (mut answered, mut without_weight) = (0, 0);
    for i in 0..3000u16 {
        let m = tick(&mut app);
        if m.p2_n.is_none() {
            without_weight += 1;
            assert!(m.status.has(Status::NO_WEIGHT));
        }
        if i % 10 == 0 {
            // Answered in the same call, while the tables are being built.
            assert!(matches!(
                only(ask(&mut app, 100 + i, Message::Status)),
                Message::StatusReply { .. }
            ));
            answered += 1;
        }
    }
    assert_eq!(answered, 300);
    assert!(
        without_weight > 0 && without_weight < 3000,
        "{without_weight} readings without a weight"
    );
    assert!(app.last().unwrap().p2_n.is_some(), "weighing again");
    // Idle calls finish a build sooner than samples alone.
    only(ask(
        &mut app,
        9,
        Message::SetConfig {
            key: key::B_NM2,
            value: b,
        },
    ));
    // The board's idle calls between samples take the build's steps (none
    // in a tick that answered a request or weighed: one heavy job a tick).
    let mut idle = 0;
    for _ in 0..3000 {
        tick(&mut app);
        while app.background() {
            idle += 1;
        }
        if !app.pipeline().building() {
            break;
        }
    }
    assert!(idle > 100, "{idle} steps");
    // A weight within the next few samples (the next angle read).
    assert!((0..10).any(|_| tick(&mut app).p2_n.is_some()));
    // A change that keeps the scale (the display's interval) keeps the
    // tables: no build, and the weight back at the next angle read.
    only(ask(
        &mut app,
        10,
        Message::SetConfig {
            key: key::SCALE_INTERVAL_N,
            value: 0.02,
        },
    ));
    assert!(!app.pipeline().building());
    assert!((0..10).any(|_| tick(&mut app).p2_n.is_some()));
}

/// A change of several keys is applied whole or not at all: ConfigCommit
/// validates the configuration that results (cross-key checks included)
/// and refuses it with nothing applied and nothing stored; a good one is
/// stored as one batch and survives a restart whole.
#[test]
fn a_change_of_several_keys_is_all_or_nothing() {
    let (flash, good, z) = calibrated();
    let mut app = App::new(store(flash), 1);
    let stage = |app: &mut App<SimFlash>, seq, key, value| {
        only(ask(app, seq, Message::ConfigStage { key, value }))
    };
    // Staging without a change open, and a commit of nothing open.
    assert_eq!(
        stage(&mut app, 1, key::GRAVITY_MPS2, 9.79),
        Message::Error {
            of: 0x10,
            code: code::BUSY
        }
    );
    assert_eq!(
        only(ask(&mut app, 2, Message::ConfigCommit { count: 0 })),
        Message::Error {
            of: 0x11,
            code: code::BUSY
        }
    );
    let bad: [&[(u8, f64)]; 2] = [
        // Each value in its domain, the spring's rest beyond the rod.
        &[
            (key::SCALE_INTERVAL_N, 0.02),
            (key::GRAVITY_MPS2, 9.79),
            (key::SPRING_REST_M, 0.9),
        ],
        // A rod shorter than the spring's rest.
        &[(key::SPRING_REST_M, 0.45), (key::LBAR_M, 0.4)],
    ];
    for change in bad {
        let flash_before = app.into_store().release();
        let bytes = flash_before.mem.clone();
        app = App::new(store(flash_before), 1);
        assert_eq!(
            only(ask(&mut app, 3, Message::ConfigBegin)),
            Message::Ack { of: 0x0F }
        );
        for &(k, v) in change {
            assert_eq!(
                stage(&mut app, 4, k, v),
                Message::ConfigValue { key: k, value: v }
            );
        }
        assert_eq!(app.pipeline().config(), &good, "staged, not applied");
        let count = change.len() as u8;
        assert_eq!(
            only(ask(&mut app, 5, Message::ConfigCommit { count })),
            Message::Error {
                of: 0x11,
                code: code::OUT_OF_RANGE
            }
        );
        assert_eq!(app.pipeline().config(), &good);
        assert_eq!(app.pipeline().zero_tare(), z, "nothing cleared either");
        let flash = app.into_store().release();
        assert_eq!(flash.mem, bytes, "nothing stored");
        app = App::new(store(flash), 1);
        assert_eq!(app.pipeline().config(), &good);
    }
    // A value out of its key's domain is refused as it is staged (1e39
    // rad is no offset), and the change stays open with what it had.
    assert_eq!(
        only(ask(&mut app, 6, Message::ConfigBegin)),
        Message::Ack { of: 0x0F }
    );
    assert_eq!(
        stage(&mut app, 7, key::PSI0_OFFSET_RAD, 1e39),
        Message::Error {
            of: 0x10,
            code: code::OUT_OF_RANGE
        }
    );
    stage(&mut app, 8, key::GRAVITY_MPS2, 9.79);
    stage(&mut app, 9, key::PSIE_NOISE_RAD, 3e-4);
    // Another count than was staged: another client's change in between.
    assert_eq!(
        only(ask(&mut app, 10, Message::ConfigCommit { count: 3 })),
        Message::Error {
            of: 0x11,
            code: code::BUSY
        }
    );
    assert_eq!(app.pipeline().config(), &good);
    only(ask(&mut app, 11, Message::ConfigBegin));
    stage(&mut app, 12, key::GRAVITY_MPS2, 9.79);
    stage(&mut app, 13, key::PSIE_NOISE_RAD, 3e-4);
    assert_eq!(
        only(ask(&mut app, 14, Message::ConfigCommit { count: 2 })),
        Message::Ack { of: 0x11 }
    );
    let mut want = good;
    want.gravity_mps2 = 9.79;
    want.psie.noise_rad = 3e-4;
    assert_eq!(app.pipeline().config(), &want);
    assert_eq!(
        app.pipeline().zero_tare(),
        ZeroTare::default(),
        "the noise clears it"
    );
    let app = App::new(store(app.into_store().release()), 1);
    assert_eq!(app.pipeline().config(), &want, "stored whole");
}

/// A record that lacks a calibration key (here B) leaves the instrument
/// uncalibrated: no weight, `uncalibrated` in the status, never the
/// default B; setting the key ends it, and that is stored.
#[test]
fn a_record_without_b_gives_no_weight_until_b_is_set() {
    use elastica_firmware::storage::Items;
    let sc = elastica_sim::scenario("step-load").unwrap();
    let good = elastica_firmware::sim_source::config_for(&sc.params);
    let all = record::to_items(&good, &ZeroTare::default());
    let mut partial = Items::new();
    for (k, v) in all.iter().filter(|&(k, _)| k != key::B_NM2) {
        partial.set(k, v).unwrap();
    }
    let changes: Vec<(u8, f64)> = partial.iter().collect();
    let mut s = store(SimFlash::new());
    s.commit(&changes).unwrap();
    let mut app = App::new(store(s.release()), 1);
    assert!(app.pipeline().uncalibrated());
    let mut sim = elastica_sim::Simulator::new(sc.params, sc.timeline, 1).unwrap();
    let mut tx = [0u8; 4096];
    let mut weights = 0;
    let mut last = None;
    while let Ok(s) = sim.next_sample() {
        if s.t_s > 3.0 {
            break;
        }
        let raw = elastica_firmware::sim_source::raw_sample(&s);
        app.on_sample(elastica_firmware::sim_source::now_ms(&s), raw, &mut tx);
        let m = app.last().unwrap();
        weights += m.p2_n.is_some() as u32;
        last = Some(m);
    }
    assert_eq!(weights, 0, "no weight from a default B");
    let m = last.unwrap();
    assert_eq!(m.p2_n, None);
    assert!(m.status.has(Status::UNCALIBRATED) && m.status.has(Status::NO_WEIGHT));
    assert!(elastica_proto::status::is_consistent(m.status.0));
    // Setting B calibrates it; other keys alone do not.
    only(ask(
        &mut app,
        1,
        Message::SetConfig {
            key: key::GRAVITY_MPS2,
            value: 9.79,
        },
    ));
    assert!(app.pipeline().uncalibrated());
    only(ask(
        &mut app,
        2,
        Message::SetConfig {
            key: key::B_NM2,
            value: good.b_nm2,
        },
    ));
    assert!(!app.pipeline().uncalibrated());
    // And weights come (the tables rebuilt for the new B).
    let mut weights = 0;
    while let Ok(s) = sim.next_sample() {
        if s.t_s > 6.0 {
            break;
        }
        let raw = elastica_firmware::sim_source::raw_sample(&s);
        app.on_sample(elastica_firmware::sim_source::now_ms(&s), raw, &mut tx);
        weights += app.last().unwrap().p2_n.is_some() as u32;
    }
    assert!(weights > 100, "{weights} weights once calibrated");
    let app = App::new(store(app.into_store().release()), 1);
    assert!(!app.pipeline().uncalibrated(), "stored");
    assert_eq!(app.pipeline().config().b_nm2, good.b_nm2);
}

/// A magnet the board reads as bad: SelfTest fails its bit (6 for the
/// right tip) while the other passes (5); the encoder's samples, vetted
/// invalid, give a fault and no weight.
#[test]
fn a_bad_magnet_is_reported_and_gives_no_weight() {
    use elastica_firmware::drivers::as5048a::{Diagnostics, MagnetWatch};
    let sc = elastica_sim::scenario("step-load").unwrap();
    let cfg = elastica_firmware::sim_source::config_for(&sc.params);
    let mut s = store(SimFlash::new());
    record::write(&mut s, &cfg, &ZeroTare::default()).unwrap();
    let mut app = App::new(store(s.release()), 1);
    match only(ask(&mut app, 1, Message::SelfTest)) {
        Message::SelfTestReply { passed, failed } => {
            assert_eq!((passed | failed) & 0b110_0000, 0, "not read: neither bit")
        }
        m => panic!("{m:?}"),
    }
    let mut watch = MagnetWatch::new();
    let weak = Diagnostics {
        agc: 255,
        ready: true,
        cordic_overflow: false,
        field_high: false,
        field_low: true,
    };
    let mut sim = elastica_sim::Simulator::new(sc.params, sc.timeline, 1).unwrap();
    let mut tx = [0u8; 4096];
    let (mut weights, mut faulted) = (0, 0);
    while let Ok(smp) = sim.next_sample() {
        if smp.t_s > 4.0 {
            break;
        }
        let now = elastica_firmware::sim_source::now_ms(&smp);
        // The magnet is lost at 2.5 s.
        if watch.due(now) {
            watch.update::<()>(Ok(if smp.t_s < 2.5 {
                Diagnostics {
                    field_low: false,
                    agc: 60,
                    ..weak
                }
            } else {
                weak
            }));
            app.report_magnets(Some(true), watch.ok());
        }
        let mut raw = elastica_firmware::sim_source::raw_sample(&smp);
        raw.psie = raw.psie.map(|a| watch.vet(a));
        app.on_sample(now, raw, &mut tx);
        let m = app.last().unwrap();
        if smp.t_s > 3.0 {
            weights += m.p2_n.is_some() as u32;
            faulted += m.status.has(Status::FAULT_PSIE) as u32;
        }
    }
    assert_eq!(weights, 0, "a weight from an encoder without its magnet");
    assert!(faulted > 100, "{faulted}");
    match only(ask(&mut app, 2, Message::SelfTest)) {
        Message::SelfTestReply { passed, failed } => {
            assert_eq!(
                passed & 0b110_0000,
                0b010_0000,
                "the left tip's magnet passes"
            );
            assert_eq!(failed & 0b110_0000, 0b100_0000, "the right tip's fails");
        }
        m => panic!("{m:?}"),
    }
}

/// The frame of `msg` with sequence number `seq`.
fn frame_bytes(seq: u16, msg: Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_ENCODED];
    let n = encode(&Frame { seq, msg }, &mut buf).unwrap();
    buf[..n].to_vec()
}

/// The frames of the next three ticks with no sample (`App::poll`): a
/// change's store, its answer, then the bytes it held.
fn three_ticks(app: &mut App<SimFlash>) -> Vec<Frame> {
    let mut dec = Decoder::new();
    let mut tx = [0u8; 2048];
    (1..=3)
        .flat_map(|t| {
            let n = app.poll(t, &mut tx);
            tx[..n]
                .iter()
                .filter_map(|&b| dec.push(b))
                .map(|r| r.unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// A configuration change takes three ticks (validated, stored, applied
/// and answered): a request sent right behind it waits, is taken after
/// the answer and sees the change in force; replies keep the requests'
/// order. A refused change answers at once and holds nothing back.
#[test]
fn a_request_behind_a_change_sees_it_applied() {
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut burst = frame_bytes(
        1,
        Message::SetConfig {
            key: key::STABLE_BAND_E,
            value: 3.5,
        },
    );
    burst.extend(frame_bytes(
        2,
        Message::GetConfig {
            key: key::STABLE_BAND_E,
        },
    ));
    let mut tx = [0u8; 512];
    assert_eq!(app.on_bytes(0, &burst, &mut tx), 0, "nothing answered yet");
    let got = three_ticks(&mut app);
    let seen: Vec<(u16, Message)> = got.iter().map(|f| (f.seq, f.msg)).collect();
    let value = Message::ConfigValue {
        key: key::STABLE_BAND_E,
        value: 3.5,
    };
    assert_eq!(seen, [(1, value), (2, value)]);
    // Out of its domain: Error 3 in the same call, the next request too.
    let mut burst = frame_bytes(
        3,
        Message::SetConfig {
            key: key::STABLE_BAND_E,
            value: -1.0,
        },
    );
    burst.extend(frame_bytes(4, Message::Status));
    let msgs: Vec<Message> = raw(&mut app, &burst).into_iter().map(|f| f.msg).collect();
    assert_eq!(msgs.len(), 2, "{msgs:?}");
    assert_eq!(
        msgs[0],
        Message::Error {
            of: 0x03,
            code: code::OUT_OF_RANGE
        }
    );
    assert!(matches!(msgs[1], Message::StatusReply { .. }), "{msgs:?}");
}

/// Bytes beyond the 64 held while a change is under way are dropped and
/// counted (a host that waits for its replies never sends them).
#[test]
fn bytes_beyond_what_a_change_holds_are_dropped_and_counted() {
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut burst = frame_bytes(
        1,
        Message::SetConfig {
            key: key::STABLE_BAND_E,
            value: 3.5,
        },
    );
    let status = frame_bytes(2, Message::Status);
    let behind = 20;
    for _ in 0..behind {
        burst.extend(&status);
    }
    let mut tx = [0u8; 2048];
    app.on_bytes(0, &burst, &mut tx);
    let got = three_ticks(&mut app);
    let answered = got
        .iter()
        .filter(|f| matches!(f.msg, Message::StatusReply { .. }))
        .count();
    assert_eq!(answered, 64 / status.len(), "the whole frames held");
    assert!(answered < behind);
    // Requests counted: what was answered and what was dropped add up.
    assert_eq!(app.dropped() as usize, behind - answered, "counted");
    assert!(matches!(got[0].msg, Message::ConfigValue { .. }), "{got:?}");
}

/// MT-SICS lines behind a change: the one the 64 held bytes would cut is
/// dropped whole, so that nothing of it joins the next command (which was
/// answered `ES` when its first byte was held), and it is counted once.
#[test]
fn a_line_the_held_bytes_would_cut_is_dropped_whole() {
    let mut app = App::new(store(SimFlash::new()), 1);
    let mut burst = frame_bytes(
        1,
        Message::SetConfig {
            key: key::STABLE_BAND_E,
            value: 3.5,
        },
    );
    // 3 + 15 x 4 = 63 bytes fit; the 16th SI would be cut after its "S".
    burst.extend(b"S\r\n");
    for _ in 0..16 {
        burst.extend(b"SI\r\n");
    }
    let mut tx = [0u8; 4096];
    app.on_bytes(0, &burst, &mut tx);
    let mut text = Vec::new();
    for t in 1..=3 {
        let n = app.poll(t, &mut tx);
        text.extend(tx[..n].iter().filter(|&&b| b != 0 && b.is_ascii()));
    }
    // The next command, whole: answered as itself.
    let n = app.on_bytes(4, b"SI\r\n", &mut tx);
    let reply = String::from_utf8_lossy(&tx[..n]).to_string();
    assert!(reply.starts_with("S "), "{reply:?}");
    assert_eq!(app.dropped(), 1);
    let replies = String::from_utf8_lossy(&text).matches("\r\n").count();
    assert!(replies >= 16, "the 16 lines held answered: {replies}");
}

//! A full command session through the protocol encoder and decoder (no
//! serial port): identify, configure, zero, tare, stream, calibration write
//! and read back after a simulated reboot, and garbage on the link.

mod common;
use common::session::{Host, run, step_load_session, store};
use common::{SECTOR, SimFlash};
use elastica_firmware::app::App;
use elastica_firmware::pipeline::ZeroTare;
use elastica_proto::{Calibration, Decoder, Message};
use elastica_sim::{Simulator, scenario};

#[test]
fn full_session_with_reboot() {
    let sc = scenario("step-load").unwrap();
    let mut sim = Simulator::new(sc.params, sc.timeline, 5).unwrap();
    let mut app = App::new(store(SimFlash::new()), 0xE1A5);
    let mut host = Host {
        seq: 0,
        dec: Decoder::new(),
    };

    match host.reply(&mut app, 0, Message::Identify) {
        Message::IdentifyReply {
            protocol,
            device_id,
            ..
        } => assert_eq!((protocol, device_id), (elastica_proto::VERSION, 0xE1A5)),
        m => panic!("{m:?}"),
    }
    // Configure: the scale interval.
    assert_eq!(
        host.reply(
            &mut app,
            1,
            Message::SetConfig {
                key: 5,
                value: 0.02
            }
        ),
        Message::ConfigValue {
            key: 5,
            value: 0.02
        }
    );
    assert_eq!(
        host.reply(&mut app, 2, Message::GetConfig { key: 5 }),
        Message::ConfigValue {
            key: 5,
            value: 0.02
        }
    );
    assert!(matches!(
        host.reply(
            &mut app,
            2,
            Message::SetConfig {
                key: 99,
                value: 1.0
            }
        ),
        Message::Error { code: 3, .. }
    ));
    // Zero needs a stable reading: refused at once, accepted after settling.
    assert!(matches!(
        host.reply(&mut app, 3, Message::Zero),
        Message::Error { code: 4, .. }
    ));
    run(&mut app, &mut sim, &mut host, 1500);
    assert_eq!(
        host.reply(&mut app, 1500, Message::Zero),
        Message::Ack { of: 0x04 }
    );
    // Stream at 50 Hz across the weight step; count readings and gaps.
    assert_eq!(
        host.reply(
            &mut app,
            1500,
            Message::StreamStart {
                rate_hz: 50,
                raw: false,
                guidance: false
            }
        ),
        Message::Ack { of: 0x06 }
    );
    let frames = run(&mut app, &mut sim, &mut host, 4000);
    assert!(
        (195..=205).contains(&frames.len()),
        "{} readings in 4 s at 50 Hz",
        frames.len()
    );
    let seqs: Vec<u16> = frames.iter().map(|f| f.seq).collect();
    assert!(
        seqs.windows(2).all(|w| w[1] == w[0].wrapping_add(1)),
        "no gaps"
    );
    let Message::Measurement(last) = frames.last().unwrap().msg else {
        panic!()
    };
    assert!(
        (last.p2_n - 0.5).abs() < 0.05 && last.status & 1 == 1,
        "{last:?}"
    );
    assert_eq!(
        host.reply(&mut app, 5500, Message::Tare),
        Message::Ack { of: 0x05 }
    );
    assert_eq!(
        host.reply(&mut app, 5500, Message::StreamStop),
        Message::Ack { of: 0x07 }
    );
    assert!(run(&mut app, &mut sim, &mut host, 100).is_empty());
    // Calibration: write, read back, survive a reboot.
    let cal = Calibration {
        alpha_rad: 0.5,
        p1_n: 5.0,
        b_nm2: 0.0987,
        lbar_m: 0.5,
        psi0_offset_rad: 0.001,
        psie_offset_rad: -0.002,
        quad_counts_per_m: 1e4,
    };
    assert_eq!(
        host.reply(&mut app, 5600, Message::WriteCalibration(cal)),
        Message::Ack { of: 0x0A }
    );
    assert_eq!(
        host.reply(&mut app, 5600, Message::ReadCalibration),
        Message::CalibrationReply(cal)
    );
    let flash = app.into_store().release();
    let mut app = App::new(store(flash), 0xE1A5);
    assert_eq!(
        host.reply(&mut app, 0, Message::ReadCalibration),
        Message::CalibrationReply(cal)
    );
    assert_eq!(
        host.reply(&mut app, 0, Message::GetConfig { key: 5 }),
        Message::ConfigValue {
            key: 5,
            value: 0.02
        }
    );
    match host.reply(&mut app, 0, Message::SelfTest) {
        Message::SelfTestReply { passed, failed } => {
            assert_eq!((passed & 0b11, failed & 0b11), (0b11, 0))
        }
        m => panic!("{m:?}"),
    }
}

#[test]
fn garbage_on_the_link_is_rejected_and_the_session_goes_on() {
    let mut app = App::new(store(SimFlash::new()), 7);
    let mut host = Host {
        seq: 0,
        dec: Decoder::new(),
    };
    let mut tx = [0u8; 256];
    let garbage: Vec<u8> = (0..500u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .chain([0])
        .collect();
    assert_eq!(
        app.on_bytes(0, &garbage, &mut tx),
        0,
        "garbage gets no reply"
    );
    assert!(app.link_stats().rejected > 0);
    assert!(matches!(
        host.reply(&mut app, 1, Message::Identify),
        Message::IdentifyReply { .. }
    ));
    // A reply kind sent to the device is refused, an unknown kind named.
    assert!(matches!(
        host.reply(&mut app, 1, Message::Ack { of: 1 }),
        Message::Error { code: 2, .. }
    ));
    assert_eq!(
        host.reply(&mut app, 1, Message::Unknown(0x55)),
        Message::Error { of: 0x55, code: 1 }
    );
}

#[test]
fn zero_and_tare_survive_a_reboot_and_a_new_calibration_clears_them() {
    let (mut app, mut sim, mut host) = step_load_session(9);
    run(&mut app, &mut sim, &mut host, 1500);
    assert_eq!(
        host.reply(&mut app, 1500, Message::Zero),
        Message::Ack { of: 0x04 }
    );
    run(&mut app, &mut sim, &mut host, 4000);
    assert_eq!(
        host.reply(&mut app, 5500, Message::Tare),
        Message::Ack { of: 0x05 }
    );
    let before = app.pipeline().zero_tare();
    assert!(
        before.zeroed && (before.tare_n - 0.5).abs() < 0.05,
        "{before:?}"
    );
    // Reboot: the same stored zero and tare, and the first readings say
    // so; what zero tracking added lived in RAM only (OIML R76: tracking
    // never writes the store).
    let flash = app.into_store().release();
    let mut app = App::new(store(flash), 1);
    assert_eq!(
        app.pipeline().zero_tare(),
        ZeroTare {
            tracking_n: 0.0,
            ..before
        }
    );
    host.reply(
        &mut app,
        0,
        Message::StreamStart {
            rate_hz: 10,
            raw: false,
            guidance: false,
        },
    );
    let frames = run(&mut app, &mut sim, &mut host, 2000);
    let Message::Measurement(m) = frames.last().unwrap().msg else {
        panic!()
    };
    assert_eq!(m.status & (1 << 7 | 1 << 8), 1 << 7 | 1 << 8, "{m:?}");
    assert!(m.p2_n.abs() < 0.05, "tared load reads zero: {m:?}");
    // A new stiffness changes the weighing and clears them, and that is
    // stored too (a display setting keeps them: tests/tests/sics.rs).
    let b = app.pipeline().config().b_nm2 * 1.001;
    assert_eq!(
        host.reply(&mut app, 2000, Message::SetConfig { key: 3, value: b }),
        Message::ConfigValue { key: 3, value: b }
    );
    let flash = app.into_store().release();
    let app = App::new(store(flash), 1);
    assert_eq!(app.pipeline().zero_tare(), Default::default());
}

#[test]
fn a_tare_of_the_zeroed_load_still_counts_as_tared() {
    let (mut app, mut sim, mut host) = step_load_session(4);
    run(&mut app, &mut sim, &mut host, 1000);
    assert_eq!(
        host.reply(&mut app, 1000, Message::Zero),
        Message::Ack { of: 0x04 }
    );
    // A zero restarts the stability window (0.3 s).
    run(&mut app, &mut sim, &mut host, 400);
    // Same load as the zero (the step comes at 2 s): tare_n is about 0.
    assert_eq!(
        host.reply(&mut app, 1400, Message::Tare),
        Message::Ack { of: 0x05 }
    );
    let z = app.pipeline().zero_tare();
    assert!(z.tared && z.tare_n.abs() < 0.01, "{z:?}");
    run(&mut app, &mut sim, &mut host, 5);
    match host.reply(&mut app, 1405, Message::Status) {
        Message::StatusReply { flags, .. } => assert_eq!(flags & 0x180, 0x180, "{flags:#x}"),
        m => panic!("{m:?}"),
    }
}

/// A Status asked right after a tare's Ack, before any new sample, reports
/// the tare (and no stability: the tare restarts the window). The QEMU
/// end-to-end test saw the sample before the tare here.
#[test]
fn status_right_after_a_tare_reports_it() {
    let (mut app, mut sim, mut host) = step_load_session(4);
    run(&mut app, &mut sim, &mut host, 1000);
    let flags =
        |host: &mut Host, app: &mut App<SimFlash>| match host.reply(app, 1000, Message::Status) {
            Message::StatusReply { flags, .. } => flags,
            m => panic!("{m:?}"),
        };
    assert_eq!(
        flags(&mut host, &mut app) & 0x181,
        0x001,
        "stable, neither zeroed nor tared"
    );
    assert_eq!(
        host.reply(&mut app, 1000, Message::Tare),
        Message::Ack { of: 0x05 }
    );
    assert_eq!(
        flags(&mut host, &mut app) & 0x181,
        0x100,
        "tared, not yet stable again"
    );
}

/// Sets the scale interval to 0.05 N (a save in today's format) and
/// starts the application again from its flash.
fn set_scale_interval_and_restart(mut app: App<SimFlash>) -> App<SimFlash> {
    let mut host = Host {
        seq: 0,
        dec: Decoder::new(),
    };
    host.reply(
        &mut app,
        0,
        Message::SetConfig {
            key: 5,
            value: 0.05,
        },
    );
    App::new(store(app.into_store().release()), 1)
}

/// A firmware update keeps the calibration: a record of format 1
/// (firmware 0.1) is read and migrated, zero and tare included.
#[test]
fn a_record_of_firmware_0_1_keeps_its_calibration() {
    use elastica_firmware::legacy::config::V1_BYTES;
    let mut b = vec![0u8; V1_BYTES];
    let q = core::f64::consts::TAU / 16384.0;
    let sigma = (2e-4f64 * 2e-4 + q * q / 12.0).sqrt();
    let floats = [
        0.5, 5.0, 0.0987, 0.5, 0.1, 0.001, sigma, -0.002, sigma, 1e4, 0.0, 2.9e-5, 0.02, 2.0, 25.0,
        3.0, 1e-3, 2.0, 0.5, 0.01,
    ];
    for (i, v) in floats.iter().enumerate() {
        b[8 * i..8 * i + 8].copy_from_slice(&v.to_le_bytes());
    }
    b[160..166].copy_from_slice(&[50, 0, 20, 0, 30, 0]);
    b[166..170].copy_from_slice(&[14, 14, 1, 1]);
    b[170..172].copy_from_slice(&1i16.to_le_bytes());
    b[172..176].copy_from_slice(&1000i32.to_le_bytes());
    let z = ZeroTare {
        zero_n: 5.98,
        tare_n: 0.0,
        zeroed: true,
        tared: false,
        adjusted_n: Some(5.98),
        tracking_n: 0.0,
    };
    b.extend_from_slice(&5.98f64.to_le_bytes());
    b.extend_from_slice(&0f64.to_le_bytes());
    b.push(1);
    let mut old = SimFlash::new();
    common::write_legacy(&mut old, 0, 1, 1, &b);
    let app = App::new(store(old), 1);
    let c = app.pipeline().config();
    assert_eq!(
        (c.alpha_rad, c.b_nm2, c.scale_interval_n),
        (0.5, 0.0987, 0.02)
    );
    assert_eq!((c.psi0.offset_rad, c.psie.offset_rad), (0.001, -0.002));
    assert_eq!(app.pipeline().zero_tare(), z);
    // The next save writes today's format beside it, and that loads too.
    let app = set_scale_interval_and_restart(app);
    assert_eq!(app.pipeline().config().b_nm2, 0.0987);
    assert_eq!(app.pipeline().config().scale_interval_n, 0.05);
}

/// A newest record that does not decode leaves the older one in force.
#[test]
fn a_newest_record_that_does_not_decode_falls_back_to_the_older() {
    let good = common::golden_payload("format4");
    let mut flash = SimFlash::new();
    common::write_legacy(&mut flash, 0, 4, 1, &good);
    // A record that passes its CRC but holds a NaN B (written by an older,
    // laxer firmware).
    let mut bad = good.clone();
    bad[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
    common::write_legacy(&mut flash, 2 * SECTOR, 4, 2, &bad);
    let app = App::new(store(flash), 1);
    assert_eq!(app.pipeline().config().b_nm2, 0.0987, "the older record");
    assert!(app.pipeline().zero_tare().tared);
}

/// A firmware update keeps the calibration of firmware 0.3:
/// its format-3 record, bytes as that firmware wrote them (`record::encode`
/// at commit a16f68b: 26 floats, no homing or spring, then the zero and
/// tare; 239 bytes, the length of today's configuration alone), is read
/// with every value, and the next save writes today's format beside it.
#[test]
fn a_record_of_firmware_0_3_keeps_its_calibration() {
    use elastica_firmware::pipeline::ZeroTare;
    use elastica_proto::unit::Unit;
    const V3: &str = "65732d3852c1e03f0000000000001440bf7d1d386744b93f000000000000e03f9a9999999999b93ffca9f1d24d62403ffa7e6abc7493883f2d431cebe2362a3f0000000000000000b81e85eb51b88ebf2d431cebe2362a3f0000000000000000000000000088e340000000000000000000000000000000007b14ae47e17a843f0000000000002e40000000000000f03f333333333333d33f000000000000e03f00000000000039400000000000000040fca9f1d24d62503f000000000000e03f7b14ae47e17a843fe4141dc9e59f23400e1001010103d2040000802500000ad7a3703d0a1840000000000000e03f03";
    let b: Vec<u8> = (0..V3.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&V3[i..i + 2], 16).unwrap())
        .collect();
    assert_eq!(b.len(), 239);
    let mut old = SimFlash::new();
    common::write_legacy(&mut old, 0, 3, 7, &b);
    let app = App::new(store(old), 1);
    let c = *app.pipeline().config();
    assert_eq!(
        (c.b_nm2, c.capacity_n, c.gravity_mps2),
        (0.0987, 15.0, 9.8123)
    );
    assert_eq!((c.psi0.offset_rad, c.psie.offset_rad), (0.012, -0.015));
    assert_eq!((c.psie.bits, c.quad.zero_count), (16, 1234));
    assert_eq!(c.quad.counts_per_m, 40_000.0);
    assert_eq!((c.baud, c.display_unit), (9600, Unit::Newton));
    assert_eq!(
        (c.homing, c.spring_n_per_m),
        (0, 0.0),
        "the new keys' defaults"
    );
    let z = ZeroTare {
        zero_n: 6.01,
        tare_n: 0.5,
        zeroed: true,
        tared: true,
        adjusted_n: Some(6.01),
        tracking_n: 0.0,
    };
    assert_eq!(app.pipeline().zero_tare(), z);
    // The next save writes today's format; it loads with the same values
    // (a configuration change clears the zero and tare, as always).
    let app = set_scale_interval_and_restart(app);
    let d = app.pipeline().config();
    assert_eq!((d.b_nm2, d.baud, d.quad.zero_count), (0.0987, 9600, 1234));
    assert_eq!(d.scale_interval_n, 0.05);
}

/// A record of earlier firmware set to 1200 baud, a rate this firmware no
/// longer offers (it does not fit the STM32's divisor): the baud rate
/// takes its default, the calibration, zero and tare are kept.
#[test]
fn a_record_at_1200_baud_keeps_its_calibration() {
    let mut b = common::golden_payload("format4");
    let baud = 8 * 29 + 6 + 4;
    b[baud..baud + 4].copy_from_slice(&1200u32.to_le_bytes());
    let mut flash = SimFlash::new();
    common::write_legacy(&mut flash, 0, 4, 1, &b);
    let app = App::new(store(flash), 1);
    let c = app.pipeline().config();
    assert_eq!(
        (c.baud, c.b_nm2, c.psi0.offset_rad),
        (115_200, 0.0987, 0.012)
    );
    assert!(app.pipeline().zero_tare().tared);
}

/// Build says which build runs: this checkout's commit (12 hex digits, as
/// git gives it), the profile, and the board's name.
#[test]
fn build_names_the_commit_the_profile_and_the_board() {
    let mut app = App::new(store(SimFlash::new()), 7);
    let mut host = Host {
        seq: 0,
        dec: Decoder::new(),
    };
    let Message::BuildReply(b) = host.reply(&mut app, 10, Message::Build) else {
        panic!("no BuildReply");
    };
    assert_eq!(b.board_text().collect::<String>(), "unknown");
    let commit: String = b.commit_text().collect();
    let git = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    if let Some(head) = git {
        // The build script ran at this checkout's HEAD, or one before it.
        assert_eq!(commit.len(), 12, "{commit}");
        assert!(commit.bytes().all(|c| c.is_ascii_hexdigit()), "{commit}");
        let known = std::process::Command::new("git")
            .args(["cat-file", "-e", &format!("{commit}^{{commit}}")])
            .status()
            .is_ok_and(|s| s.success());
        assert!(
            known,
            "{commit} is no commit of this repository (HEAD {head})"
        );
    } else {
        assert_eq!(commit, "unknown");
    }
    let release = b.flags & elastica_proto::BuildInfo::RELEASE != 0;
    assert_eq!(release, !cfg!(debug_assertions), "{:02x}", b.flags);
    app.set_board("stm32f411-blackpill");
    let Message::BuildReply(b) = host.reply(&mut app, 20, Message::Build) else {
        panic!("no BuildReply");
    };
    assert_eq!(b.board_text().collect::<String>(), "stm32f411-blackpill");
}

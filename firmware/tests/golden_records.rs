//! Golden bytes of every stored format: flash images (two slots of 1024
//! bytes) as each firmware wrote them, read by today's firmware with
//! every value of their calibration, zero and tare.
//!
//! Formats 1 to 4 were written by the encoders of their time (the files
//! in `tests/golden/` were made with `Store::save` and `record::encode` at
//! commit 38ddad8, which still wrote all four layouts); they are frozen
//! and must load forever. The log format (5) is checked byte for byte
//! besides, so that a change of its layout cannot go unnoticed.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_firmware::app::App;
use elastica_firmware::pipeline::config::{AngleCal, LengthCal};
use elastica_firmware::pipeline::{Config, ZeroTare};
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::storage::Store;
use elastica_proto::unit::Unit;

type Flash = RamFlash<2048, 1024>;

fn image(name: &str) -> Flash {
    let path = format!("{}/tests/golden/{name}.hex", env!("CARGO_MANIFEST_DIR"));
    let h = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let h = h.trim();
    let b: Vec<u8> = (0..h.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&h[i..i + 2], 16).unwrap())
        .collect();
    Flash::from_bytes(b.try_into().expect("2048 bytes"))
}

fn app(flash: Flash) -> App<Flash> {
    App::new(Store::new(flash, 0, 1024).unwrap(), 1)
}

/// The configuration the golden records were written with (format 4
/// holds all of it; the older formats lack some fields).
fn written() -> Config {
    Config {
        alpha_rad: 0.6,
        p1_n: 4.5,
        b_nm2: 0.0987,
        b_rel_sigma: 1e-3,
        lbar_m: 0.45,
        l_star_m: 0.12,
        psi0: AngleCal {
            bits: 13,
            offset_rad: 0.012,
            direction: -1,
            noise_rad: 3e-4,
            offset_sigma_rad: 1e-4,
        },
        psie: AngleCal {
            bits: 15,
            offset_rad: -0.015,
            direction: 1,
            noise_rad: 2.5e-4,
            offset_sigma_rad: 2e-4,
        },
        quad: LengthCal {
            counts_per_m: 20_000.0,
            zero_count: -1234,
            a_at_zero_m: 0.002,
            direction: -1,
            noise_m: 1e-5,
        },
        scale_interval_n: 0.02,
        capacity_n: 10.0,
        stable_band_e: 2.0,
        stable_window_s: 0.5,
        filter_s: 0.7,
        max_chi2: 30.0,
        max_friction_n: 1.5,
        end_margin_m: 2e-3,
        zero_tracking_band_e: 0.4,
        zero_tracking_gain: 0.02,
        gravity_mps2: 9.8123,
        display_unit: Unit::Newton,
        baud: 9600,
        homing: 2,
        spring_n_per_m: 120.0,
        spring_rest_m: 0.2,
        index_a_m: 0.3,
        // No format before the log stored it: today's default.
        quad_index: 0,
        initial_zero: 0,
        calibration_gravity_mps2: 0.0,
        cal_corr: [0.0; 3],
    }
}

fn zero_tare() -> ZeroTare {
    ZeroTare {
        zero_n: 0.0123,
        tare_n: 0.5,
        zeroed: true,
        tared: true,
        adjusted_n: Some(0.0123),
        tracking_n: 0.0,
    }
}

fn check(name: &str, want: Config, zero: ZeroTare) {
    let a = app(image(name));
    assert_eq!(*a.pipeline().config(), want, "{name}");
    assert_eq!(a.pipeline().zero_tare(), zero, "{name}");
    assert!(!a.pipeline().uncalibrated(), "{name}: calibrated");
}

#[test]
fn format_4_keeps_everything() {
    check("format4", written(), zero_tare());
}

/// What each older format holds of [`written`]: the fields it lacks at
/// their defaults, each format lacking what the next one added.
fn as_format(name: &str) -> Config {
    let d = Config::default();
    match name {
        "format3-spring" => Config {
            index_a_m: -1.0,
            ..written()
        },
        "format3-homing" => Config {
            spring_n_per_m: d.spring_n_per_m,
            spring_rest_m: d.spring_rest_m,
            ..as_format("format3-spring")
        },
        "format3" => Config {
            homing: 0,
            ..as_format("format3-homing")
        },
        "format2" => Config {
            gravity_mps2: d.gravity_mps2,
            display_unit: d.display_unit,
            baud: d.baud,
            ..as_format("format3")
        },
        _ => written(),
    }
}

#[test]
fn format_3_as_main_last_wrote_it_lacks_the_index_mark() {
    check("format3-spring", as_format("format3-spring"), zero_tare());
}

#[test]
fn format_3_with_the_homing_lacks_the_spring() {
    check("format3-homing", as_format("format3-homing"), zero_tare());
}

#[test]
fn format_3_of_firmware_0_3_lacks_the_homing() {
    check("format3", as_format("format3"), zero_tare());
}

#[test]
fn format_2_of_firmware_0_2_lacks_the_display_settings() {
    check("format2", as_format("format2"), zero_tare());
}

/// Firmware 0.1 stored sigmas with the quantisation in them (now the
/// noise beside it), counted its windows in samples (today's defaults
/// then) and had no zero or tare in its record.
#[test]
fn format_1_of_firmware_0_1_keeps_its_calibration() {
    let a = app(image("format1"));
    let c = *a.pipeline().config();
    let d = Config::default();
    let w = written();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1e-9);
    assert!(close(c.psi0.noise_rad, 3e-4), "{}", c.psi0.noise_rad);
    assert!(close(c.psie.noise_rad, 2.5e-4), "{}", c.psie.noise_rad);
    assert!(close(c.quad.noise_m, 1e-5), "{}", c.quad.noise_m);
    let want = Config {
        b_rel_sigma: d.b_rel_sigma,
        psi0: AngleCal {
            noise_rad: c.psi0.noise_rad,
            offset_sigma_rad: 0.0,
            ..w.psi0
        },
        psie: AngleCal {
            noise_rad: c.psie.noise_rad,
            offset_sigma_rad: 0.0,
            ..w.psie
        },
        quad: LengthCal {
            noise_m: c.quad.noise_m,
            ..w.quad
        },
        capacity_n: d.capacity_n,
        stable_band_e: d.stable_band_e,
        stable_window_s: d.stable_window_s,
        filter_s: d.filter_s,
        gravity_mps2: d.gravity_mps2,
        display_unit: d.display_unit,
        baud: d.baud,
        homing: 0,
        spring_n_per_m: d.spring_n_per_m,
        spring_rest_m: d.spring_rest_m,
        index_a_m: -1.0,
        ..w
    };
    assert_eq!(c, want);
    assert_eq!(a.pipeline().zero_tare(), ZeroTare::default());
}

/// The log (format 5) as this firmware writes it: a first save on an
/// erased flash writes the whole record as the first batch of sector 0.
/// The bytes are checked exactly. A new key changes them (one more item):
/// keep the old file under a name of its own, with a test that it still
/// loads (as `format5-38keys.hex` below), and write the new one with
/// `ELASTICA_WRITE_GOLDEN=1`.
#[test]
fn format_5_the_log_byte_for_byte() {
    use elastica_firmware::record;
    let mut s = Store::new(Flash::new(), 0, 1024).unwrap();
    s.reload().unwrap();
    let items = record::to_items(&written(), &zero_tare());
    let changes: Vec<(u8, f64)> = items.iter().collect();
    s.commit(&changes).unwrap();
    let bytes = s.release().bytes().to_vec();
    let path = format!("{}/tests/golden/format5.hex", env!("CARGO_MANIFEST_DIR"));
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    if std::env::var_os("ELASTICA_WRITE_GOLDEN").is_some() {
        std::fs::write(&path, &hex).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(&path).unwrap().trim(),
        hex,
        "the log's layout changed"
    );
    check("format5", written(), zero_tare());
}

/// A record of earlier firmware stays in its slot until the first save,
/// which writes the log into the other slot; after that the log is read,
/// with the change and everything else.
#[test]
fn the_first_save_migrates_a_record_into_the_log() {
    use elastica_proto::Message;
    use elastica_proto::config_key as key;
    let flash = image("format4");
    let before = flash.bytes()[..1024].to_vec();
    let mut a = app(flash);
    let mut tx = [0u8; 256];
    let f = elastica_proto::Frame {
        seq: 1,
        msg: Message::SetConfig {
            key: key::STABLE_BAND_E,
            value: 3.0,
        },
    };
    let mut rx = [0u8; 64];
    let n = elastica_proto::encode(&f, &mut rx).unwrap();
    a.on_bytes(0, &rx[..n], &mut tx);
    // Validated now, stored and applied in the next two ticks.
    a.poll(1, &mut tx);
    a.poll(2, &mut tx);
    let flash = a.into_store().release();
    assert_eq!(
        flash.bytes()[..1024],
        before[..],
        "the old record's slot untouched"
    );
    let a = app(flash);
    let want = Config {
        stable_band_e: 3.0,
        ..written()
    };
    assert_eq!(*a.pipeline().config(), want);
    assert_eq!(
        a.pipeline().zero_tare(),
        zero_tare(),
        "a stability band keeps the zero and tare"
    );
}

/// The log as firmware 0.4 first wrote it, with 38 keys (before
/// `quad_index`): it loads with everything, the key it lacks (a setting)
/// at its default.
#[test]
fn format_5_of_38_keys_takes_the_default_of_a_newer_setting() {
    check("format5-38keys", written(), zero_tare());
}

/// The log of the firmware before `initial_zero` and the adjusted zero
/// (39 keys, three zero items): it loads with the setting at its default
/// and the stored zero as the adjusted zero.
#[test]
fn format_5_of_39_keys_takes_the_stored_zero_as_the_adjusted_one() {
    check("format5-39keys", written(), zero_tare());
}

/// The log as firmware 0.4 last wrote it, with 41 keys (before the
/// calibration's correlations): it loads, the correlations at 0 (the
/// offsets' and B's errors taken as independent, as then).
#[test]
fn format_5_of_41_keys_loads_without_the_correlations() {
    check("format5-41keys", written(), zero_tare());
}

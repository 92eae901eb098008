//! Round trips of every message, and a million random and mutated frames
//! thrown at the decoder: it never panics, resynchronises, and still
//! decodes every valid frame that follows the garbage.

use elastica_proto::{
    Calibration, Decoder, Frame, FrameError, MAX_ENCODED, Measurement, Message, Raw, decode, encode,
};
use proptest::prelude::*;

fn cal() -> impl Strategy<Value = Calibration> {
    (
        any::<f64>(),
        any::<f64>(),
        any::<f64>(),
        any::<f64>(),
        any::<f32>(),
        any::<f32>(),
        any::<f32>(),
    )
        .prop_map(|(a, b, c, d, e, f, g)| Calibration {
            alpha_rad: a,
            p1_n: b,
            b_nm2: c,
            lbar_m: d,
            psi0_offset_rad: e,
            psie_offset_rad: f,
            quad_counts_per_m: g,
        })
}

fn meas() -> impl Strategy<Value = Measurement> {
    (
        any::<u32>(),
        any::<f32>(),
        any::<f32>(),
        any::<f32>(),
        any::<u16>(),
    )
        .prop_map(|(t, p, s, r, st)| Measurement {
            t_ms: t,
            p2_n: p,
            sigma_n: s,
            repeat_sigma_n: r,
            status: st,
        })
}

fn message() -> impl Strategy<Value = Message> {
    prop_oneof![
        Just(Message::Identify),
        any::<u8>().prop_map(|key| Message::GetConfig { key }),
        (any::<u8>(), any::<f64>()).prop_map(|(key, value)| Message::SetConfig { key, value }),
        Just(Message::Zero),
        Just(Message::Tare),
        (any::<u16>(), any::<bool>(), any::<bool>()).prop_map(|(rate_hz, raw, guidance)| {
            Message::StreamStart {
                rate_hz,
                raw,
                guidance,
            }
        }),
        Just(Message::Home),
        Just(Message::GetZero),
        Just(Message::ClearTare),
        Just(Message::ZeroNow),
        Just(Message::TareNow),
        any::<f64>().prop_map(|tare_n| Message::PresetTare { tare_n }),
        (any::<[f64; 5]>(), 0u8..32).prop_map(|(v, flags)| Message::ZeroReply(
            elastica_proto::ZeroState {
                zero_n: v[0],
                tare_n: v[1],
                adjusted_n: v[2],
                tracking_n: v[3],
                gross_n: v[4],
                flags,
            }
        )),
        (any::<u32>(), any::<[f32; 5]>(), 0u8..4).prop_map(|(t_ms, v, flags)| Message::Guidance(
            elastica_proto::Guidance {
                t_ms,
                held_n: v[0],
                held_sigma_n: v[1],
                limit_n: v[2],
                to_balance_m: v[3],
                stiffness_n_per_m: v[4],
                flags,
            }
        )),
        Just(Message::StreamStop),
        Just(Message::Status),
        Just(Message::ReadCalibration),
        cal().prop_map(Message::WriteCalibration),
        Just(Message::SelfTest),
        Just(Message::Reset),
        Just(Message::LinkStats),
        Just(Message::Build),
        (any::<[u8; 12]>(), any::<u8>(), any::<[u8; 20]>()).prop_map(|(commit, flags, board)| {
            Message::BuildReply(elastica_proto::BuildInfo {
                commit,
                flags,
                board,
            })
        }),
        (any::<u32>(), any::<u32>(), any::<u32>()).prop_map(|(frames, rejected, dropped)| {
            Message::LinkStatsReply {
                frames,
                rejected,
                dropped,
            }
        }),
        (any::<[u8; 3]>(), any::<u8>(), any::<u64>()).prop_map(
            |(firmware, protocol, device_id)| Message::IdentifyReply {
                firmware,
                protocol,
                device_id
            }
        ),
        (any::<u8>(), any::<f64>()).prop_map(|(key, value)| Message::ConfigValue { key, value }),
        any::<u8>().prop_map(|of| Message::Ack { of }),
        (any::<u8>(), any::<u8>()).prop_map(|(of, code)| Message::Error { of, code }),
        (any::<u16>(), any::<u32>(), any::<u16>()).prop_map(|(flags, uptime_ms, rate_hz)| {
            Message::StatusReply {
                flags,
                uptime_ms,
                rate_hz,
            }
        }),
        cal().prop_map(Message::CalibrationReply),
        (any::<u8>(), any::<u8>())
            .prop_map(|(passed, failed)| Message::SelfTestReply { passed, failed }),
        meas().prop_map(Message::Measurement),
        (meas(), any::<u16>(), any::<u16>(), any::<i32>()).prop_map(|(m, a, b, c)| {
            Message::MeasurementRaw(
                m,
                Raw {
                    psi0_code: a,
                    psie_code: b,
                    quad_count: c,
                },
            )
        }),
    ]
}

/// Bitwise equality (NaN payloads must survive the trip too).
fn same(a: &Frame, b: &Frame) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn every_message_round_trips(seq in any::<u16>(), msg in message()) {
        let f = Frame { seq, msg };
        let mut buf = [0u8; MAX_ENCODED];
        let n = encode(&f, &mut buf).unwrap();
        prop_assert_eq!(buf[n - 1], 0);
        prop_assert!(buf[..n - 1].iter().all(|&b| b != 0));
        let back = decode(&buf[..n - 1]).unwrap();
        prop_assert!(same(&back, &f), "{:?} vs {:?}", back, f);
        // And through the streaming decoder, byte by byte.
        let mut d = Decoder::new();
        let mut got = None;
        for &b in &buf[..n] {
            if let Some(r) = d.push(b) { got = Some(r); }
        }
        prop_assert!(same(&got.unwrap().unwrap(), &f));
    }
}

#[test]
fn too_small_buffers_are_errors_not_panics() {
    let f = Frame {
        seq: 1,
        msg: Message::WriteCalibration(Calibration {
            alpha_rad: 0.5,
            p1_n: 5.0,
            b_nm2: 0.1,
            lbar_m: 0.5,
            psi0_offset_rad: 0.0,
            psie_offset_rad: 0.0,
            quad_counts_per_m: 1e4,
        }),
    };
    for len in 0..20 {
        let mut small = vec![0u8; len];
        assert!(encode(&f, &mut small).is_err());
    }
}

#[test]
fn unknown_kinds_are_kept_and_bad_payloads_rejected() {
    // Hand-made frame of kind 0x7E with a payload: decodes to Unknown.
    let mut raw = vec![elastica_proto::VERSION, 0x7E, 5, 0, 1, 2, 3];
    let crc = elastica_proto::crc32(&raw);
    raw.extend_from_slice(&crc.to_le_bytes());
    let mut enc = [0u8; 80];
    let n = elastica_proto::cobs::encode(&raw, &mut enc).unwrap();
    assert_eq!(
        decode(&enc[..n]),
        Ok(Frame {
            seq: 5,
            msg: Message::Unknown(0x7E)
        })
    );
    // An Ack with two payload bytes instead of one: rejected.
    let mut raw = vec![elastica_proto::VERSION, 0x83, 0, 0, 1, 2];
    let crc = elastica_proto::crc32(&raw);
    raw.extend_from_slice(&crc.to_le_bytes());
    let n = elastica_proto::cobs::encode(&raw, &mut enc).unwrap();
    assert_eq!(
        decode(&enc[..n]),
        Err(FrameError::Payload { kind: 0x83, seq: 0 })
    );
    // Another version (the first one): rejected with the version.
    let mut raw = vec![1u8, 0x01, 0, 0];
    let crc = elastica_proto::crc32(&raw);
    raw.extend_from_slice(&crc.to_le_bytes());
    let n = elastica_proto::cobs::encode(&raw, &mut enc).unwrap();
    assert_eq!(
        decode(&enc[..n]),
        Err(FrameError::Version {
            version: 1,
            kind: 1,
            seq: 0
        })
    );
}

/// A tiny deterministic generator so that the million cases are
/// reproducible and fast.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 11
    }
    fn byte(&mut self) -> u8 {
        (self.next() >> 20) as u8
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn sample_frame(r: &mut Lcg) -> Frame {
    let msgs = [
        Message::Identify,
        Message::Tare,
        Message::SetConfig {
            key: 3,
            value: 0.125,
        },
        Message::Measurement(Measurement {
            t_ms: r.next() as u32,
            p2_n: 6.5,
            sigma_n: 0.01,
            repeat_sigma_n: 0.002,
            status: 3,
        }),
        Message::MeasurementRaw(
            Measurement {
                t_ms: 7,
                p2_n: -1.0,
                sigma_n: 0.5,
                repeat_sigma_n: 0.125,
                status: 0,
            },
            Raw {
                psi0_code: 0,
                psie_code: 16383,
                quad_count: -5,
            },
        ),
        Message::Ack { of: 0x05 },
        Message::StatusReply {
            flags: 0xFFFF,
            uptime_ms: 0,
            rate_hz: 50,
        },
    ];
    Frame {
        seq: r.next() as u16,
        msg: msgs[r.below(msgs.len() as u64) as usize],
    }
}

#[test]
fn a_million_random_and_mutated_frames() {
    let mut r = Lcg(0xE1A5_71CA);
    let mut d = Decoder::new();
    let mut buf = [0u8; MAX_ENCODED];
    let (mut valid_sent, mut valid_got, mut false_accepts) = (0u32, 0u32, 0u32);
    for case in 0..1_000_000u32 {
        // Garbage: random bytes, or a valid frame with bytes flipped,
        // dropped or inserted.
        let f = sample_frame(&mut r);
        let n = encode(&f, &mut buf).unwrap();
        let mut junk: Vec<u8> = if case % 2 == 0 {
            (0..r.below(90)).map(|_| r.byte()).collect()
        } else {
            let mut v = buf[..n].to_vec();
            for _ in 0..1 + r.below(3) {
                let i = r.below(v.len() as u64) as usize;
                match r.below(3) {
                    0 => v[i] ^= 1 << r.below(8),
                    1 => {
                        v.remove(i);
                    }
                    _ => v.insert(i, r.byte()),
                }
            }
            v
        };
        junk.push(0);
        for &b in &junk {
            if let Some(Ok(got)) = d.push(b) {
                // A corrupted frame that still passes is a false accept;
                // CRC-32 makes that about 2^-32 per frame.
                if !same(&got, &f) {
                    false_accepts += 1;
                }
            }
        }
        // Then a clean frame: it must come through.
        let g = sample_frame(&mut r);
        let n = encode(&g, &mut buf).unwrap();
        valid_sent += 1;
        for &b in &buf[..n] {
            if let Some(res) = d.push(b) {
                assert!(same(
                    &res.expect("a valid frame after garbage must decode"),
                    &g
                ));
                valid_got += 1;
            }
        }
    }
    assert_eq!(valid_got, valid_sent);
    assert!(
        false_accepts <= 2,
        "{false_accepts} corrupted frames accepted"
    );
    assert!(d.stats().rejected > 400_000, "{:?}", d.stats());
}

/// One message of every kind with the bytes of its payload, each field a
/// different value, so that two swapped fields fail.
fn golden() -> Vec<(Message, Vec<u8>)> {
    let cal = Calibration {
        alpha_rad: 0.5,
        p1_n: 5.0,
        b_nm2: 0.1,
        lbar_m: 0.25,
        psi0_offset_rad: 0.125,
        psie_offset_rad: -0.25,
        quad_counts_per_m: 1e4,
    };
    let cal_bytes: Vec<u8> = [0.5f64, 5.0, 0.1, 0.25]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .chain([0.125f32, -0.25, 1e4].iter().flat_map(|v| v.to_le_bytes()))
        .collect();
    let m = elastica_proto::Measurement {
        t_ms: 0x0102_0304,
        p2_n: 1.5,
        sigma_n: 0.25,
        repeat_sigma_n: 0.0625,
        status: 0x1201,
    };
    let m_bytes: Vec<u8> = [
        &0x0102_0304u32.to_le_bytes()[..],
        &1.5f32.to_le_bytes(),
        &0.25f32.to_le_bytes(),
        &0.0625f32.to_le_bytes(),
        &0x1201u16.to_le_bytes(),
    ]
    .concat();
    let le = |parts: &[&[u8]]| parts.concat();
    vec![
        (Message::Identify, vec![]),
        (Message::GetConfig { key: 7 }, vec![7]),
        (
            Message::SetConfig {
                key: 5,
                value: 0.02,
            },
            le(&[&[5], &0.02f64.to_le_bytes()]),
        ),
        (Message::Zero, vec![]),
        (Message::Tare, vec![]),
        (
            Message::StreamStart {
                rate_hz: 0x0132,
                raw: true,
                guidance: false,
            },
            vec![0x32, 0x01, 1],
        ),
        (
            Message::StreamStart {
                rate_hz: 20,
                raw: false,
                guidance: true,
            },
            vec![20, 0, 2],
        ),
        (Message::Home, vec![]),
        (Message::StreamStop, vec![]),
        (Message::Status, vec![]),
        (Message::ReadCalibration, vec![]),
        (Message::WriteCalibration(cal), cal_bytes.clone()),
        (Message::SelfTest, vec![]),
        (Message::Reset, vec![]),
        (Message::LinkStats, vec![]),
        (Message::Build, vec![]),
        (
            Message::BuildReply(elastica_proto::BuildInfo {
                commit: *b"0123456789ab",
                flags: 3,
                board: *b"qemu-an386\0\0\0\0\0\0\0\0\0\0",
            }),
            le(&[b"0123456789ab", &[3], b"qemu-an386\0\0\0\0\0\0\0\0\0\0"]),
        ),
        (
            Message::IdentifyReply {
                firmware: [0, 2, 3],
                protocol: 1,
                device_id: 0x1122_3344_5566_7788,
            },
            le(&[&[0, 2, 3, 1], &0x1122_3344_5566_7788u64.to_le_bytes()]),
        ),
        (
            Message::ConfigValue { key: 3, value: 0.1 },
            le(&[&[3], &0.1f64.to_le_bytes()]),
        ),
        (Message::Ack { of: 0x04 }, vec![0x04]),
        (Message::Error { of: 0x03, code: 5 }, vec![0x03, 5]),
        (
            Message::StatusReply {
                flags: 0x0201,
                uptime_ms: 0x0A0B_0C0D,
                rate_hz: 20,
            },
            le(&[
                &0x0201u16.to_le_bytes(),
                &0x0A0B_0C0Du32.to_le_bytes(),
                &20u16.to_le_bytes(),
            ]),
        ),
        (Message::CalibrationReply(cal), cal_bytes),
        (
            Message::SelfTestReply {
                passed: 0x1D,
                failed: 0x02,
            },
            vec![0x1D, 0x02],
        ),
        (
            Message::LinkStatsReply {
                frames: 1,
                rejected: 0x0203,
                dropped: 0x0405_0607,
            },
            le(&[
                &1u32.to_le_bytes(),
                &0x0203u32.to_le_bytes(),
                &0x0405_0607u32.to_le_bytes(),
            ]),
        ),
        (Message::Measurement(m), m_bytes.clone()),
        (
            Message::MeasurementRaw(
                m,
                Raw {
                    psi0_code: 0x0630,
                    psie_code: 0x1998,
                    quad_count: -2,
                },
            ),
            le(&[
                &m_bytes,
                &0x0630u16.to_le_bytes(),
                &0x1998u16.to_le_bytes(),
                &(-2i32).to_le_bytes(),
            ]),
        ),
        (
            Message::Guidance(elastica_proto::Guidance {
                t_ms: 0x0102_0304,
                held_n: -0.5,
                held_sigma_n: 0.125,
                limit_n: 2.0,
                to_balance_m: 0.0125,
                stiffness_n_per_m: 56.0,
                flags: 3,
            }),
            le(&[
                &0x0102_0304u32.to_le_bytes(),
                &(-0.5f32).to_le_bytes(),
                &0.125f32.to_le_bytes(),
                &2.0f32.to_le_bytes(),
                &0.0125f32.to_le_bytes(),
                &56.0f32.to_le_bytes(),
                &[3],
            ]),
        ),
    ]
}

/// The bytes of every kind, pinned: `[version 2][kind][seq LE][payload][CRC-32 LE]`.
#[test]
fn golden_frames() {
    for (msg, payload) in golden() {
        let mut enc = [0u8; MAX_ENCODED];
        let n = encode(&Frame { seq: 0x1234, msg }, &mut enc).unwrap();
        let mut raw = [0u8; 80];
        let r = elastica_proto::cobs::decode(&enc[..n - 1], &mut raw).unwrap();
        let mut want = vec![2, msg.kind(), 0x34, 0x12];
        want.extend_from_slice(&payload);
        let crc = elastica_proto::crc32(&want);
        want.extend_from_slice(&crc.to_le_bytes());
        assert_eq!(&raw[..r], &want[..], "{msg:?}");
    }
}

/// PROTOCOL.md's message tables name every kind this crate knows, with a
/// payload of the size the golden bytes have.
#[test]
fn protocol_md_describes_every_kind() {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../PROTOCOL.md")).unwrap();
    let size = |field: &str| -> usize {
        let t = field.split_whitespace().nth(1).unwrap_or("");
        match t {
            "u8" => 1,
            "u16" => 2,
            "u32" | "i32" | "f32" => 4,
            "u64" | "f64" => 8,
            // Bytes: "u8[12]".
            t => t
                .strip_prefix("u8[")
                .and_then(|n| n.strip_suffix(']'))
                .and_then(|n| n.parse().ok())
                .unwrap_or(0),
        }
    };
    for (msg, payload) in golden() {
        let kind = format!("| 0x{:02X} | ", msg.kind());
        let row = doc
            .lines()
            .find(|l| l.starts_with(&kind))
            .unwrap_or_else(|| panic!("PROTOCOL.md has no row for {msg:?}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let described = cells[3];
        let n = if described == "-" {
            0
        } else if described.starts_with("Calibration (44 bytes)") {
            44
        } else if let Some(rest) = described.strip_prefix("as Measurement, then ") {
            16 + 2 + rest.split(", ").map(size).sum::<usize>()
        } else {
            // Fields separated by commas; "firmware major u8, minor u8" is one each.
            described
                .split(", ")
                .map(|f| {
                    let f = f.split(" (").next().unwrap_or(f);
                    size(
                        &f.split_whitespace()
                            .rev()
                            .take(2)
                            .collect::<Vec<_>>()
                            .into_iter()
                            .rev()
                            .collect::<Vec<_>>()
                            .join(" "),
                    )
                })
                .sum()
        };
        assert_eq!(n, payload.len(), "{row}");
    }
}

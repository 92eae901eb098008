//! Writes the lockstep feed of one conformance case (`elastica_firmware::feed`):
//! the simulator's samples as the board's drivers give them, one record
//! per 1 kHz tick, and a host's requests at the line's pace (115,200 baud:
//! 11 bytes a millisecond), for the emulated board to read one tick at a
//! time (`tools/qemu/ticks.sh`, `tools/qemu/run.sh`).
//!
//! ```text
//! cargo run --release -p elastica-tests --bin feed -- overload reference --out feed.bin
//! cargo run --release -p elastica-tests --bin feed -- weight-sequence reference --out feed.bin --quiet --seconds 120
//! ```
//!
//! The requests (left out with `--quiet`) exercise every kind of work a
//! host gives the instrument: Identify; a 10 Hz stream with the guidance
//! back to balance; MT-SICS `SI` every second; Status and SelfTest; a tare
//! and its clearing (each stored); a configuration change of B by 1e-4,
//! stored and its tables rebuilt, and the same undone as a staged change
//! (ConfigBegin, ConfigStage, ConfigCommit); GetConfig, GetZero and
//! LinkStats.

use elastica_firmware::feed::{self, Tick};
use elastica_firmware::sim_source::{config_for, now_ms};
use elastica_proto::config_key as key;
use elastica_proto::{Frame, Message, encode};
use elastica_tests::rig::Rig;
use elastica_tests::rods::rod;
use std::collections::VecDeque;
use std::io::Write;

/// Host bytes the line carries in one millisecond at 115,200 baud 8N1.
const BYTES_PER_MS: usize = 11;

fn usage() -> ! {
    eprintln!(
        "usage: feed SCENARIO ROD --out PATH [--seed N] [--seconds S] [--quiet]\n\
         scenarios: {}",
        elastica_sim::NAMES.join(", ")
    );
    std::process::exit(2)
}

/// A binary request's bytes.
fn frame(seq: u16, msg: Message) -> Vec<u8> {
    let mut b = [0u8; elastica_proto::MAX_ENCODED];
    let n = encode(&Frame { seq, msg }, &mut b).expect("a request fits");
    b[..n].to_vec()
}

/// The requests of a run of `duration_ms`, in time order: (when, bytes).
fn requests(duration_ms: u32, b_nm2: f64) -> Vec<(u32, Vec<u8>)> {
    let at = |f: f64| (f * duration_ms as f64) as u32;
    let mut r = vec![
        (100, frame(1, Message::Identify)),
        (
            200,
            frame(
                2,
                Message::StreamStart {
                    rate_hz: 10,
                    raw: false,
                    guidance: true,
                },
            ),
        ),
        (at(0.30), frame(3, Message::Status)),
        (at(0.32), frame(4, Message::SelfTest)),
        (at(0.35), b"TI\r\n".to_vec()),
        (
            at(0.45),
            frame(
                5,
                Message::SetConfig {
                    key: key::B_NM2,
                    value: b_nm2 * (1.0 + 1e-4),
                },
            ),
        ),
        (at(0.60), b"TAC\r\n".to_vec()),
        (at(0.70), frame(6, Message::ConfigBegin)),
        (
            at(0.70) + 5,
            frame(
                7,
                Message::ConfigStage {
                    key: key::B_NM2,
                    value: b_nm2,
                },
            ),
        ),
        (at(0.70) + 10, frame(8, Message::ConfigCommit { count: 1 })),
        (at(0.80), frame(9, Message::GetConfig { key: key::B_NM2 })),
        (at(0.81), frame(10, Message::GetZero)),
        (at(0.82), frame(11, Message::LinkStats)),
    ];
    for s in (500..duration_ms).step_by(1000) {
        r.push((s, b"SI\r\n".to_vec()));
    }
    r.sort_by_key(|(t, _)| *t);
    r
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(name), Some(rod_name)) = (args.first(), args.get(1)) else {
        usage()
    };
    let value = |f: &str| {
        args.iter()
            .position(|a| a == f)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let Some(out) = value("--out") else { usage() };
    let seed = value("--seed").and_then(|s| s.parse().ok()).unwrap_or(101);
    let quiet = args.iter().any(|a| a == "--quiet");
    let Some(sc) = elastica_sim::scenario(name) else {
        eprintln!("error: no scenario {name:?}");
        usage()
    };
    let Some(r) = rod(rod_name) else {
        eprintln!(
            "error: no rod {rod_name:?} (reference, stiff-coarse, flexible-fine, quiet-encoders, noisy-encoders)"
        );
        std::process::exit(2)
    };
    let seconds = value("--seconds")
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(sc.duration_s);
    let params = r.apply(&sc.params);
    let cfg = config_for(&params);
    let mut rig = Rig::with_counter(params, sc.timeline, seed, r.counter);
    let duration_ms = (seconds * 1000.0) as u32;

    let mut w = std::io::BufWriter::new(std::fs::File::create(&out).unwrap_or_else(|e| {
        eprintln!("error: cannot write {out}: {e}");
        std::process::exit(1)
    }));
    let items: Vec<_> = feed::items(&cfg).collect();
    w.write_all(&feed::encode_header(items.len() as u16))
        .and_then(|_| items.iter().try_for_each(|i| w.write_all(i)))
        .expect("the feed is written");
    let mut pending: VecDeque<(u32, Vec<u8>)> = if quiet {
        VecDeque::new()
    } else {
        requests(duration_ms, cfg.b_nm2).into()
    };
    let mut line: VecDeque<u8> = VecDeque::new();
    let mut ticks = 0u32;
    loop {
        let (s, raw) = rig.next_raw();
        let t_ms = now_ms(&s);
        if t_ms >= duration_ms {
            break;
        }
        while pending.front().is_some_and(|(t, _)| *t <= t_ms) {
            if let Some((_, b)) = pending.pop_front() {
                line.extend(b);
            }
        }
        let n = line.len().min(BYTES_PER_MS);
        let bytes: Vec<u8> = line.drain(..n).collect();
        let tick = Tick {
            t_ms,
            raw,
            n_bytes: n as u16,
        };
        w.write_all(&feed::encode_tick(&tick))
            .and_then(|_| w.write_all(&bytes))
            .expect("the feed is written");
        ticks += 1;
    }
    w.flush().expect("the feed is written");
    eprintln!("{out}: {name} on {rod_name}, seed {seed}, {ticks} ticks");
}

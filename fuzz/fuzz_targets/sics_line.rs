//! Any byte stream into the MT-SICS line splitter and parser, and any
//! number into the reply formatter: no panic; a text line is printable
//! ASCII of at most MAX_LINE characters; a parsed preset tare is finite
//! and not negative; every reply is one line of at most MAX_REPLY bytes.
//! Then the input's lines as MT-SICS commands to a weighing instrument
//! (built once, cloned for each input), 100 ms of samples between them:
//! every reply (S, SI, SIR, Z, T, TA, ... with a weight) is printable
//! ASCII lines closed by CR LF.
#![no_main]

#[path = "common/weighing.rs"]
mod weighing;

use elastica_proto::sics::{Command, Line, LineSplitter, MAX_LINE, MAX_REPLY, Shown, parse};
use elastica_proto::unit::Unit;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut s = LineSplitter::new();
    for &b in data {
        if let Some(Line::Text(t)) = s.push(b) {
            assert!(t.len() <= MAX_LINE);
            assert!(t.bytes().all(|c| (0x20..0x7F).contains(&c)));
            if let Ok(Command::TaPreset { value, .. }) = parse(t) {
                assert!(value.is_finite() && value >= 0.0);
            }
        }
    }
    // Numbers from the input into every unit's formatter.
    for w in data.chunks_exact(16) {
        let e = f64::from_le_bytes(w[..8].try_into().unwrap_or([0; 8]));
        let v = f64::from_le_bytes(w[8..].try_into().unwrap_or([0; 8]));
        for u in Unit::ALL {
            if let Some(sh) = Shown::new(e.abs(), u, 9.80665) {
                if let Some(r) = sh.weight("S", 'S', v) {
                    let b = r.as_bytes();
                    assert!(b.len() <= MAX_REPLY && b.ends_with(b"\r\n"));
                    assert_eq!(b.iter().filter(|&&c| c == b'\n').count(), 1);
                }
            }
        }
    }
    let mut w = weighing::weighing();
    let mut tx = [0u8; 4096];
    let mut t = w.now_ms;
    for line in data.split(|&c| c == b'\n').take(16) {
        let mut cmd = line.to_vec();
        cmd.extend_from_slice(b"\r\n");
        let mut out = Vec::new();
        for &b in &cmd {
            let n = w.app.on_bytes(t, &[b], &mut tx);
            out.extend_from_slice(&tx[..n]);
        }
        for _ in 0..10 {
            t = t.wrapping_add(10);
            let n = w.app.on_sample(t, w.sample, &mut tx);
            out.extend_from_slice(&tx[..n]);
        }
        // A line that is a binary frame in disguise is not this target's:
        // check only what is text (no frame delimiter sent).
        if !out.contains(&0) {
            for reply in out.split(|&c| c == b'\n').filter(|l| !l.is_empty()) {
                assert_eq!(reply.last(), Some(&b'\r'), "{out:?}");
                let text = &reply[..reply.len() - 1];
                assert!(text.iter().all(|c| (0x20..0x7F).contains(c)), "{out:?}");
            }
        }
    }
});

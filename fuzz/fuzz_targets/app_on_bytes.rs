//! Any byte stream into a weighing instrument (built once, cloned for
//! each input: `common/weighing.rs`), one byte at a time as a UART
//! delivers them, with its sensor sample every 16 bytes: no panic, and
//! what the device sends back is well-formed frames and, between
//! delimiters, well-formed MT-SICS lines (printable ASCII closed by CR
//! LF). A stable weight is in force from the first byte, so requests
//! reach the weighing paths: Zero, Tare, the stream with its guidance,
//! every MT-SICS weight reply, configuration changes and their store.
#![no_main]

#[path = "common/weighing.rs"]
mod weighing;

use elastica_proto::{Decoder, MAX_ENCODED};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let w = weighing::weighing();
    let mut app = w.app;
    let mut dec = Decoder::new();
    let mut run: Vec<u8> = Vec::new();
    let mut tx = [0u8; 16 * MAX_ENCODED];
    let mut check = |bytes: &[u8]| {
        for &b in bytes {
            let r = dec.push(b);
            if b != 0 {
                run.push(b);
                continue;
            }
            if let Some(Err(e)) = r {
                // Not a frame: then text lines, each printable ASCII and
                // closed by CR LF.
                assert!(run.ends_with(b"\r\n"), "the device sent a bad frame: {e:?}");
                for line in run.split(|&c| c == b'\n').filter(|l| !l.is_empty()) {
                    let (text, cr) = line.split_at(line.len() - 1);
                    assert_eq!(cr, b"\r", "{run:?}");
                    assert!(text.iter().all(|c| (0x20..0x7F).contains(c)), "{run:?}");
                }
            }
            run.clear();
        }
    };
    for (i, &b) in data.iter().enumerate() {
        let t = w.now_ms.wrapping_add(i as u32);
        let n = app.on_bytes(t, &[b], &mut tx);
        check(&tx[..n]);
        if i % 16 == 0 {
            let n = app.on_sample(t, w.sample, &mut tx);
            check(&tx[..n]);
        }
    }
});

//! Any byte stream into the application, one byte at a time as a UART
//! delivers them, with a sensor sample now and then: no panic, and what
//! the device sends back is well-formed frames and, between delimiters,
//! well-formed MT-SICS lines (printable ASCII closed by CR LF).
#![no_main]

use elastica_firmware::app::App;
use elastica_firmware::pipeline::config::CONFIG_FORMAT;
use elastica_firmware::pipeline::{AngleSample, RawSample};
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::storage::Store;
use elastica_proto::{Decoder, MAX_ENCODED};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(store) = Store::new(RamFlash::<2048, 1024>::new(), 0, 1024, CONFIG_FORMAT) else {
        return;
    };
    let mut app = App::new(store, 1);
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
        let t = i as u32;
        let n = app.on_bytes(t, &[b], &mut tx);
        check(&tx[..n]);
        if i % 16 == 0 {
            let raw = RawSample {
                psi0: Some(AngleSample {
                    code: 631,
                    valid: true,
                }),
                psie: Some(AngleSample {
                    code: 6554 + (i % 3) as u16,
                    valid: true,
                }),
                quad_count: 3000,
                quad_invalid: 0,
                home_switch: false,
                quad_index: (i % 64 == 0).then_some(3000),
            };
            let n = app.on_sample(t, raw, &mut tx);
            check(&tx[..n]);
        }
    }
});

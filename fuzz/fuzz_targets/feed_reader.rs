//! Any bytes as a lockstep feed (`elastica_firmware::feed`, what the
//! emulated board reads over semihosting): the header and its
//! configuration items, then tick records, each tick that reads fed to
//! the application as a board would (its host bytes, then its sample).
//! No panic; every record that reads writes back to the same bytes; no
//! measurement has a weight that is not finite.
#![no_main]

use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::feed::{self, HEADER_LEN, ITEM_LEN, RECORD_LEN};
use elastica_firmware::pipeline::Config;
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::storage::Store;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut at = 0;
    let mut take = |n: usize| {
        let b = data.get(at..at + n)?;
        at += n;
        Some(b)
    };
    let mut cfg = Config::default();
    if let Some(h) = take(HEADER_LEN) {
        let h: &[u8; HEADER_LEN] = h.try_into().unwrap();
        if let Ok(n) = feed::decode_header(h) {
            for _ in 0..n.min(64) {
                let Some(item) = take(ITEM_LEN) else { break };
                let _ = feed::apply_item(&mut cfg, item.try_into().unwrap());
            }
        }
    }
    let Ok(store) = Store::new(RamFlash::<4096, 2048>::new(), 0, 2048) else {
        return;
    };
    let mut app = App::with_factory(store, 1, FrictionInverter::EMPTY, cfg);
    let mut tx = [0u8; 4096];
    for _ in 0..64 {
        let Some(r) = take(RECORD_LEN) else { break };
        let r: &[u8; RECORD_LEN] = r.try_into().unwrap();
        let Ok(t) = feed::decode_tick(r) else { continue };
        assert_eq!(&feed::encode_tick(&t), r);
        let Some(bytes) = take(t.n_bytes as usize) else { break };
        app.on_bytes(t.t_ms, bytes, &mut tx);
        app.on_sample(t.t_ms, t.raw, &mut tx);
        if let Some(m) = app.last() {
            assert!(m.p2_n.is_none_or(f64::is_finite));
        }
    }
});

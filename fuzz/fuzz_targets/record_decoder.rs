//! Any stored bytes into the readers of the store, reaching the logic
//! behind them: a first byte even reads the rest as a record of earlier
//! firmware (a format number, then the payload: `legacy::decode`), odd as
//! a flash image of the log (two sectors of 1024 bytes). No panic; what
//! is accepted validates, makes a pipeline, and survives a commit and a
//! restart.
#![no_main]

use elastica_firmware::legacy;
use elastica_firmware::pipeline::{Config, Pipeline};
use elastica_firmware::ram_flash::RamFlash;
use elastica_firmware::record;
use elastica_firmware::storage::Store;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, data)) = data.split_first() else {
        return;
    };
    if pick & 1 == 0 {
        let Some((head, payload)) = data.split_first_chunk::<2>() else {
            return;
        };
        if let Some((c, z)) = legacy::decode(u16::from_le_bytes(*head), payload) {
            assert!(c.validate().is_ok());
            assert!(Pipeline::new(c).is_ok());
            // Migrated into the log's items, it reads back the same.
            let items = record::to_items(&c, &z.unwrap_or_default());
            let d = record::decode(&items, &Config::default());
            assert_eq!(d.config, c);
            assert!(d.missing.is_empty());
        }
        return;
    }
    let mut mem = [0xFFu8; 2048];
    let n = data.len().min(2048);
    mem[..n].copy_from_slice(&data[..n]);
    let Ok(mut s) = Store::new(RamFlash::<2048, 1024>::from_bytes(mem), 0, 1024) else {
        return;
    };
    if s.reload().is_err() {
        return;
    }
    let d = record::decode(s.items(), &Config::default());
    assert!(d.config.validate().is_ok());
    // A change commits and reads back after a restart, with every item
    // that was there.
    let before = s.items().clone();
    if s.commit(&[(5, 0.02)]).is_ok() {
        let mut t = Store::new(s.release(), 0, 1024).unwrap();
        t.reload().unwrap();
        assert_eq!(t.items().get(5), Some(0.02));
        assert!(!t.damaged());
        for (id, v) in before.iter().filter(|&(id, _)| id != 5) {
            assert_eq!(t.items().get(id).map(f64::to_bits), Some(v.to_bits()));
        }
    }
});

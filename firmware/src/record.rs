//! The stored record as items of the log (`crate::storage`): every key
//! of the schema (`elastica_proto::config_key`) under its own number, and
//! the zero and tare under [`ZERO_N`], [`TARE_N`], [`ZERO_FLAGS`] and
//! [`ADJUSTED_ZERO_N`] (zero tracking's part of the zero is never stored).
//!
//! Reading ([`decode`]): a setting the record lacks (or holds out of this
//! firmware's domain) takes its default; a calibration key it lacks
//! leaves the instrument uncalibrated ([`Decoded::missing`]), with no
//! default B or offset ever used for a weight; an item this firmware does
//! not know is kept by the store and written again.

use crate::pipeline::{Config, ZeroTare};
use crate::storage::{self, Items, MAX_ITEMS, Store};
use elastica_proto::config_key::KEYS;
use embedded_storage::nor_flash::NorFlash;

/// Item of the zero (N).
pub const ZERO_N: u8 = 0xF0;
/// Item of the tare (N).
pub const TARE_N: u8 = 0xF1;
/// Item of the zero's and tare's flags: bit 0 zeroed, bit 1 tared.
pub const ZERO_FLAGS: u8 = 0xF2;
/// Item of the adjusted zero (N), the centre of the zero-setting range;
/// NaN (or absent, in a record written before it) when none is known.
pub const ADJUSTED_ZERO_N: u8 = 0xF3;

// The zero's items lie beyond every key.
const _: () = assert!(KEYS.len() < ZERO_N as usize);
// A set of keys is a u64 mask.
const _: () = assert!(KEYS.len() < 64);

/// A set of configuration keys (bit `id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KeySet(pub u64);

impl KeySet {
    /// Every key of the schema.
    pub const ALL: KeySet = KeySet(((1u128 << (KEYS.len() + 1)) - 2) as u64);
    /// No key.
    pub const NONE: KeySet = KeySet(0);

    /// The set of one key.
    pub const fn of(id: u8) -> KeySet {
        if (id as usize) < 64 {
            KeySet(1 << id)
        } else {
            KeySet(0)
        }
    }
    /// Whether it holds key `id`.
    pub const fn has(self, id: u8) -> bool {
        (id as usize) < 64 && self.0 & (1 << id) != 0
    }
    /// Both sets.
    pub const fn with(self, o: KeySet) -> KeySet {
        KeySet(self.0 | o.0)
    }
    /// This set without `o`.
    pub const fn without(self, o: KeySet) -> KeySet {
        KeySet(self.0 & !o.0)
    }
    /// Whether it is empty.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// The items of the zero and tare.
pub fn zero_items(z: &ZeroTare) -> [(u8, f64); 4] {
    let flags = u8::from(z.zeroed) | u8::from(z.tared) << 1;
    [
        (ZERO_N, z.zero_n),
        (TARE_N, z.tare_n),
        (ZERO_FLAGS, flags as f64),
        (ADJUSTED_ZERO_N, z.adjusted_n.unwrap_or(f64::NAN)),
    ]
}

/// What a stored record holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decoded {
    /// The configuration: the record's values, a setting it lacks at its
    /// default, a calibration key it lacks at `fallback`'s value.
    pub config: Config,
    /// The zero and tare, if the record holds valid ones.
    pub zero: Option<ZeroTare>,
    /// The calibration keys the record lacks (or holds out of this
    /// firmware's domain): while any is missing there is no weight.
    pub missing: KeySet,
}

/// Reads the record in `items`. A calibration key it lacks takes
/// `fallback`'s value so that the pipeline has a scale, and is
/// [`Decoded::missing`]. When the values do not validate together the
/// configuration is `fallback` and every calibration key missing.
pub fn decode(items: &Items, fallback: &Config) -> Decoded {
    let mut c = Config::default();
    let mut missing = KeySet::NONE;
    for k in KEYS.iter() {
        // set_key changes nothing when the field cannot hold the value.
        let ok = items
            .get(k.id)
            .is_some_and(|v| k.accepts(v) && c.set_key(k.id, v).is_some());
        if !ok && k.calibration {
            missing = missing.with(KeySet::of(k.id));
            if let Some(v) = fallback.get_key(k.id) {
                let _ = c.set_key(k.id, v);
            }
        }
    }
    if c.validate().is_err() {
        let all_cal = KEYS
            .iter()
            .filter(|k| k.calibration)
            .fold(KeySet::NONE, |s, k| s.with(KeySet::of(k.id)));
        return Decoded {
            config: *fallback,
            zero: None,
            missing: all_cal,
        };
    }
    let zero = match (items.get(ZERO_N), items.get(TARE_N), items.get(ZERO_FLAGS)) {
        (Some(zero_n), Some(tare_n), Some(f))
            if zero_n.is_finite()
                && tare_n.is_finite()
                && (f == 0.0 || f == 1.0 || f == 2.0 || f == 3.0) =>
        {
            let f = f as u8;
            let zeroed = f & 1 != 0;
            // A record from before the adjusted zero: the stored zero is
            // the best centre of the range there is.
            let adjusted_n = match items.get(ADJUSTED_ZERO_N) {
                Some(a) if a.is_finite() => Some(a),
                Some(_) => None,
                None => zeroed.then_some(zero_n),
            };
            Some(ZeroTare {
                zero_n,
                tare_n,
                zeroed,
                tared: f & 2 != 0,
                adjusted_n,
                tracking_n: 0.0,
            })
        }
        _ => None,
    };
    Decoded {
        config: c,
        zero,
        missing,
    }
}

/// The items of `c` for the keys in `keys`, and of `z` (the zero's last).
pub fn items<'a>(
    c: &'a Config,
    keys: KeySet,
    z: &ZeroTare,
) -> impl Iterator<Item = (u8, f64)> + 'a {
    KEYS.iter()
        .filter(move |k| keys.has(k.id))
        .filter_map(move |k| Some((k.id, c.get_key(k.id)?)))
        .chain(zero_items(z))
}

/// Every item of `c` and `z`: a whole record (a test's or a migration's).
pub fn to_items(c: &Config, z: &ZeroTare) -> Items {
    let mut s = Items::new();
    for (id, v) in items(c, KeySet::ALL, z) {
        // The schema's keys and the zero's fit (MAX_ITEMS is larger).
        let _ = s.set(id, v);
    }
    s
}

/// Stores the whole record of `c` and `z` as one batch (a factory's
/// store, a test's).
pub fn write<F: NorFlash>(
    store: &mut Store<F>,
    c: &Config,
    z: &ZeroTare,
) -> Result<(), storage::Error<F::Error>> {
    let mut changes = heapless::Vec::<(u8, f64), MAX_ITEMS>::new();
    for item in to_items(c, z).iter() {
        changes.push(item).map_err(|_| storage::Error::Full)?;
    }
    store.commit(&changes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use elastica_proto::config_key as key;

    fn zeroed_and_tared() -> ZeroTare {
        ZeroTare {
            zero_n: 6.01,
            tare_n: 0.5,
            zeroed: true,
            tared: true,
            adjusted_n: Some(5.99),
            tracking_n: 0.0,
        }
    }

    #[test]
    fn round_trips() {
        let c = Config {
            b_nm2: 0.0987,
            homing: 2,
            ..Config::default()
        };
        let z = zeroed_and_tared();
        let items = to_items(&c, &z);
        assert_eq!(items.len(), KEYS.len() + 4);
        let d = decode(&items, &Config::default());
        assert_eq!((d.config, d.zero, d.missing), (c, Some(z), KeySet::NONE));
        // No adjusted zero known: stored as NaN, read back as none.
        let none = ZeroTare {
            adjusted_n: None,
            ..z
        };
        let d = decode(&to_items(&c, &none), &Config::default());
        assert_eq!(d.zero, Some(none));
        // A record from before the item: the stored zero is the adjusted one.
        let mut old = Items::new();
        for (id, v) in to_items(&c, &z).iter().filter(|i| i.0 != ADJUSTED_ZERO_N) {
            old.set(id, v).unwrap();
        }
        let d = decode(&old, &Config::default());
        assert_eq!(d.zero.and_then(|z| z.adjusted_n), Some(6.01));
    }

    /// A setting missing takes its default; a calibration key missing
    /// leaves the instrument uncalibrated; an unknown item is ignored.
    #[test]
    fn missing_keys_default_or_uncalibrate() {
        let c = Config {
            b_nm2: 0.0987,
            stable_window_s: 0.9,
            ..Config::default()
        };
        let all = to_items(&c, &ZeroTare::default());
        let without = |drop: u8| {
            let mut s = Items::new();
            for (id, v) in all.iter().filter(|&(id, _)| id != drop) {
                s.set(id, v).unwrap();
            }
            s.set(200, 1.0).unwrap();
            s
        };
        let fallback = Config {
            b_nm2: 0.5,
            ..Config::default()
        };
        let d = decode(&without(key::STABLE_WINDOW_S), &fallback);
        assert_eq!(d.config.stable_window_s, Config::default().stable_window_s);
        assert_eq!(d.config.b_nm2, 0.0987);
        assert!(d.missing.is_empty());
        let d = decode(&without(key::B_NM2), &fallback);
        assert_eq!(d.missing, KeySet::of(key::B_NM2));
        assert_eq!(d.config.stable_window_s, 0.9);
        // A value out of this firmware's domain is as good as missing.
        let mut s = without(0);
        s.set(key::PSI0_OFFSET_RAD, 1e39).unwrap();
        assert_eq!(
            decode(&s, &fallback).missing,
            KeySet::of(key::PSI0_OFFSET_RAD)
        );
        // No zero without all three of its items.
        assert_eq!(decode(&without(ZERO_FLAGS), &fallback).zero, None);
    }

    #[test]
    fn key_sets() {
        assert!(KeySet::ALL.has(1) && KeySet::ALL.has(KEYS.len() as u8));
        assert!(!KeySet::ALL.has(0) && !KeySet::ALL.has(KEYS.len() as u8 + 1));
        assert!(!KeySet::of(200).has(200));
        assert_eq!(
            KeySet::of(3).with(KeySet::of(5)).without(KeySet::of(3)),
            KeySet::of(5)
        );
    }
}

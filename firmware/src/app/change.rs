//! A configuration change over three ticks: validated in the tick its
//! request completes, stored in the next, applied and answered in the one
//! after. Together it is about 80,000 instructions on a Cortex-M4F with
//! the flash's stall (validation 26,000, the store's commit and the
//! programming of its units 33,000, the pipeline's new state 30,000), more
//! than one 1 kHz tick's budget. The bytes that arrive meanwhile wait in
//! [`Held`](super::held::Held) and are taken, in order, in the tick after the answer, so that
//! a request behind the change sees it applied.

use super::App;
use crate::pipeline::{Config, ZeroTare};
use crate::record::KeySet;
use core::borrow::BorrowMut;
use elastica_core::invert::FrictionInverter;
use elastica_proto::config_key as key;
use elastica_proto::error_code as code;
use elastica_proto::{Calibration, Frame, Message};
use embedded_storage::nor_flash::NorFlash;

/// What a change sets on the configuration in force: small, so that the
/// new configuration is made again in each of its ticks rather than kept
/// (the instrument's RAM is within 32 KiB).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Edit {
    /// SetConfig: one key.
    Set {
        /// The key.
        key: u8,
        /// Its new value.
        value: f64,
    },
    /// ConfigCommit: the staged configuration (kept in `App::pending`
    /// until the change ends).
    Staged,
    /// WriteCalibration: the calibration's fields.
    Calibration(Calibration),
}

/// A change under way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Change {
    edit: Edit,
    /// The request's frame: its sequence number and kind.
    seq: u16,
    of: u8,
    /// Stored (the next tick applies it).
    stored: bool,
    /// Begun in this tick: the sample that ends it takes no step.
    fresh: bool,
}

/// The calibration keys WriteCalibration sets.
const CALIBRATION_KEYS: [u8; 7] = [
    key::ALPHA_RAD,
    key::P1_N,
    key::B_NM2,
    key::LBAR_M,
    key::PSI0_OFFSET_RAD,
    key::PSIE_OFFSET_RAD,
    key::QUAD_COUNTS_PER_M,
];

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> App<F, T> {
    /// The configuration `edit` makes of the one in force, and the keys it
    /// sets; `None` for a key outside the schema (or no staged change).
    pub(super) fn edited(&self, edit: &Edit) -> Option<(Config, KeySet)> {
        let mut c = *self.pipeline.config();
        match *edit {
            Edit::Set { key, value } => {
                c.set_key(key, value)?;
                Some((c, KeySet::of(key)))
            }
            Edit::Staged => self.pending,
            Edit::Calibration(k) => {
                c.alpha_rad = k.alpha_rad;
                c.p1_n = k.p1_n;
                c.b_nm2 = k.b_nm2;
                c.lbar_m = k.lbar_m;
                c.psi0.offset_rad = k.psi0_offset_rad as f64;
                c.psie.offset_rad = k.psie_offset_rad as f64;
                c.quad.counts_per_m = k.quad_counts_per_m as f64;
                let keys = CALIBRATION_KEYS
                    .into_iter()
                    .fold(KeySet::NONE, |s, k| s.with(KeySet::of(k)));
                Some((c, keys))
            }
        }
    }

    /// Starts a change (the request's tick): validated now, refused at
    /// once if it does not validate; else stored and applied in the next
    /// two ticks ([`App::advance_change`]), which answer it. `None` when
    /// it goes on.
    #[inline(never)]
    pub(super) fn begin_change(&mut self, edit: Edit, seq: u16, of: u8) -> Option<Message> {
        let valid = self
            .edited(&edit)
            .is_some_and(|(c, _)| c.validate().is_ok());
        if !valid {
            if edit == Edit::Staged {
                self.pending = None;
            }
            return Some(Message::Error {
                of,
                code: code::OUT_OF_RANGE,
            });
        }
        self.change = Some(Change {
            edit,
            seq,
            of,
            stored: false,
            fresh: true,
        });
        None
    }

    /// The next step of a change under way, at the start of a tick: the
    /// store, then the new configuration in force and the answer (the
    /// bytes written into `tx` from `at`). A tick with a step is full.
    /// `sample`: the tick's sample calls, and takes no step in the tick
    /// the change began.
    #[inline(never)]
    pub(super) fn advance_change(&mut self, sample: bool, tx: &mut [u8], at: usize) -> usize {
        let Some(ch) = self.change else {
            return 0;
        };
        self.tick.request = true;
        if sample && ch.fresh {
            self.change = Some(Change { fresh: false, ..ch });
            return 0;
        }
        let ch = Change { fresh: false, ..ch };
        let Some((c, keys)) = self.edited(&ch.edit) else {
            return self.end_change(ch, code::BUSY, tx, at);
        };
        let keep = self.pipeline.config().keeps_zero_tare(&c);
        if !ch.stored {
            // The zero and tare are kept when only keys that do not clear
            // them changed (Config::keeps_zero_tare), and cleared
            // otherwise.
            let z = if keep {
                self.pipeline.zero_tare()
            } else {
                ZeroTare::default()
            };
            if !self.persist(&c, keys, &z) {
                return self.end_change(ch, code::STORAGE, tx, at);
            }
            self.change = Some(Change { stored: true, ..ch });
            return 0;
        }
        // The scale again (validated two ticks ago: a tenth of the
        // validation's work, and 104 bytes less to keep).
        let Ok(scale) = c.scale() else {
            return self.end_change(ch, code::OUT_OF_RANGE, tx, at);
        };
        let z = self.pipeline.zero_tare();
        self.pipeline.reconfigure_validated(c, scale);
        self.pipeline.set_uncalibrated(!self.missing.is_empty());
        if keep {
            self.pipeline.restore_zero_tare(z);
        }
        // The guidance of the old configuration's weighing is void.
        self.guide = None;
        self.guiding = None;
        let ok = match ch.edit {
            Edit::Set { key, value } => Message::ConfigValue { key, value },
            _ => Message::Ack { of: ch.of },
        };
        self.answer_change(ch, ok, tx, at)
    }

    /// Ends a change with an error `code`: nothing applied.
    fn end_change(&mut self, ch: Change, code: u8, tx: &mut [u8], at: usize) -> usize {
        let e = Message::Error { of: ch.of, code };
        self.answer_change(ch, e, tx, at)
    }

    /// Ends a change with `msg` as its answer.
    fn answer_change(&mut self, ch: Change, msg: Message, tx: &mut [u8], at: usize) -> usize {
        self.change = None;
        if ch.edit == Edit::Staged {
            self.pending = None;
        }
        self.send_frame(tx, at, &Frame { seq: ch.seq, msg })
    }

    /// Holds `bytes` until the change under way ends: whole requests, one
    /// beyond [`HELD`](super::held::HELD) dropped whole and counted.
    pub(super) fn hold(&mut self, bytes: &[u8]) {
        for &b in bytes {
            let n = self.held.push(b);
            self.dropped = self.dropped.wrapping_add(n);
        }
    }
}

//! The binary protocol's requests (PROTOCOL.md): each answered with one
//! reply message.

use super::change::Edit;
use super::{App, FIRMWARE};
use crate::pipeline::Status;
use crate::record::KeySet;
use core::borrow::BorrowMut;
use elastica_core::invert::FrictionInverter;
use elastica_proto::config_key as key;
use elastica_proto::error_code as code;
use elastica_proto::{Calibration, Message};
use embedded_storage::nor_flash::NorFlash;

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> App<F, T> {
    /// The zero and tare in force, as GetZero answers them.
    fn zero_state(&self) -> elastica_proto::ZeroState {
        use crate::pipeline::InitialZero;
        use elastica_proto::ZeroState as Z;
        let z = self.pipeline.zero_tare();
        let initial = match self.pipeline.initial_zero() {
            InitialZero::Off => 0,
            InitialZero::Pending => 1 << Z::INITIAL_SHIFT,
            InitialZero::Set => 2 << Z::INITIAL_SHIFT,
            InitialZero::Refused { above } => {
                (3 << Z::INITIAL_SHIFT) | if above { Z::INITIAL_ABOVE } else { 0 }
            }
        };
        Z {
            zero_n: z.zero_in_force(),
            tare_n: z.tare_n,
            adjusted_n: z.adjusted_n.unwrap_or(f64::NAN),
            tracking_n: z.tracking_n,
            gross_n: self.pipeline.gross_now().unwrap_or(f64::NAN),
            flags: (u8::from(z.zeroed) * Z::ZEROED) | (u8::from(z.tared) * Z::TARED) | initial,
        }
    }

    /// Acknowledges a zero or tare that took, once it is stored (if the
    /// store fails it is in force but lost at the next restart: Error 5).
    fn zero_or_tare(&mut self, done: Result<(), crate::pipeline::CommandError>, of: u8) -> Message {
        match done {
            Ok(()) => {}
            // A negative net weight, or a zero beyond the zero-setting
            // range: nothing taken.
            Err(
                crate::pipeline::CommandError::BadTare
                | crate::pipeline::CommandError::OutOfZeroRange { .. },
            ) => {
                return Message::Error {
                    of,
                    code: code::OUT_OF_RANGE,
                };
            }
            Err(_) => {
                return Message::Error {
                    of,
                    code: code::BUSY,
                };
            }
        }
        let (c, z) = (*self.pipeline.config(), self.pipeline.zero_tare());
        if self.persist(&c, KeySet::NONE, &z) {
            Message::Ack { of }
        } else {
            Message::Error {
                of,
                code: code::STORAGE,
            }
        }
    }

    /// SetConfig: one key changed, validated now, applied once stored
    /// (over the next two ticks: `change.rs`). `None` while under way.
    fn set_config(&mut self, key: u8, value: f64, seq: u16, of: u8) -> Option<Message> {
        self.begin_change(Edit::Set { key, value }, seq, of)
    }

    /// ConfigStage: one value into the open change, checked against its
    /// key's domain (the whole is checked at the commit).
    #[inline(never)]
    fn config_stage(&mut self, id: u8, value: f64, of: u8) -> Message {
        let err = |code| Message::Error { of, code };
        let Some((c, keys)) = self.pending.as_mut() else {
            return err(code::BUSY);
        };
        let in_domain = key::by_id(id).is_some_and(|k| k.accepts(value));
        if !in_domain || c.set_key(id, value).is_none() {
            return err(code::OUT_OF_RANGE);
        }
        *keys = keys.with(KeySet::of(id));
        Message::ConfigValue { key: id, value }
    }

    /// ConfigCommit: the open change applied whole, or nothing (over the
    /// next two ticks, `change.rs`). `None` while under way.
    fn config_commit(&mut self, count: u8, seq: u16, of: u8) -> Option<Message> {
        let staged = self.pending.map(|(_, keys)| keys.0.count_ones());
        if staged != Some(count as u32) {
            self.pending = None;
            return Some(Message::Error {
                of,
                code: code::BUSY,
            });
        }
        self.begin_change(Edit::Staged, seq, of)
    }

    /// The answer to the request `msg` of frame `seq`; `None` for a
    /// configuration change, answered when it ends (`change.rs`).
    pub(super) fn handle(&mut self, now_ms: u32, seq: u16, msg: Message) -> Option<Message> {
        let of = msg.kind();
        match msg {
            Message::SetConfig { key, value } => self.set_config(key, value, seq, of),
            Message::ConfigCommit { count } => self.config_commit(count, seq, of),
            Message::WriteCalibration(k) => self.begin_change(Edit::Calibration(k), seq, of),
            other => Some(self.answer(now_ms, other)),
        }
    }

    /// The answer to a request answered in its own tick.
    fn answer(&mut self, now_ms: u32, msg: Message) -> Message {
        let of = msg.kind();
        crate::log!("request kind {=u8:x} at {=u32} ms", of, now_ms);
        let ack = Message::Ack { of };
        let err = |code| Message::Error { of, code };
        match msg {
            Message::Identify => Message::IdentifyReply {
                firmware: FIRMWARE,
                protocol: elastica_proto::VERSION,
                device_id: self.device_id,
            },
            Message::GetConfig { key } => match self.pipeline.config().get_key(key) {
                Some(value) => Message::ConfigValue { key, value },
                None => err(code::OUT_OF_RANGE),
            },
            Message::ConfigBegin => {
                self.pending = Some((*self.pipeline.config(), KeySet::NONE));
                ack
            }
            Message::ConfigStage { key, value } => self.config_stage(key, value, of),
            Message::Zero => {
                let done = self.pipeline.zero();
                self.zero_or_tare(done, of)
            }
            Message::Tare => {
                let done = self.pipeline.tare();
                self.zero_or_tare(done, of)
            }
            Message::GetZero => Message::ZeroReply(self.zero_state()),
            Message::ZeroNow => {
                let done = self.pipeline.zero_now().map(|_| ());
                self.zero_or_tare(done, of)
            }
            Message::TareNow => {
                let done = self.pipeline.tare_now().map(|_| ());
                self.zero_or_tare(done, of)
            }
            Message::PresetTare { tare_n } => {
                let done = self.pipeline.preset_tare(tare_n);
                self.zero_or_tare(done, of)
            }
            Message::ClearTare => {
                self.pipeline.clear_tare();
                if self.persist_zero_tare() {
                    ack
                } else {
                    err(code::STORAGE)
                }
            }
            Message::StreamStart {
                rate_hz,
                raw,
                guidance,
            } => {
                if rate_hz == 0 || rate_hz > 1000 {
                    return err(code::OUT_OF_RANGE);
                }
                self.stream = Some(super::Stream {
                    rate_hz,
                    raw,
                    guidance,
                });
                self.next_stream_ms = now_ms;
                ack
            }
            Message::StreamStop => {
                self.stream = None;
                ack
            }
            Message::Status => Message::StatusReply {
                flags: self.status_now().0,
                uptime_ms: now_ms,
                rate_hz: self.stream.map_or(0, |s| s.rate_hz),
            },
            Message::ReadCalibration => {
                let c = self.pipeline.config();
                Message::CalibrationReply(Calibration {
                    alpha_rad: c.alpha_rad,
                    p1_n: c.p1_n,
                    b_nm2: c.b_nm2,
                    lbar_m: c.lbar_m,
                    psi0_offset_rad: c.psi0.offset_rad as f32,
                    psie_offset_rad: c.psie.offset_rad as f32,
                    quad_counts_per_m: c.quad.counts_per_m as f32,
                })
            }
            Message::SelfTest => {
                // Bit 0: the flash reads; 1: the stored records are intact
                // and the configuration in force validates; 2-4: no fault
                // on psi0, psie, a_eq in the latest sample; 5-6: the
                // magnets of psi0 and psie, as the board read their
                // diagnostics (neither bit when it has not).
                let s = self.last.map_or(Status::default(), |m| m.status);
                let checks = [
                    Some(self.storage_ok),
                    Some(!self.store_damaged && self.pipeline.config().validate().is_ok()),
                    Some(!s.has(Status::FAULT_PSI0)),
                    Some(!s.has(Status::FAULT_PSIE)),
                    Some(!s.has(Status::FAULT_A_EQ)),
                    self.magnets[0],
                    self.magnets[1],
                ];
                let (mut passed, mut failed) = (0u8, 0u8);
                for (i, ok) in checks.iter().enumerate() {
                    match ok {
                        Some(true) => passed |= 1 << i,
                        Some(false) => failed |= 1 << i,
                        None => {}
                    }
                }
                Message::SelfTestReply { passed, failed }
            }
            Message::Reset => {
                self.restart_pending = true;
                self.reset = true;
                ack
            }
            Message::Home => match self.pipeline.home(now_ms) {
                Ok(()) => ack,
                Err(crate::pipeline::CommandError::NotAtStop) => err(code::NOT_AT_STOP),
                // The rod not at rest yet, or the tables being built.
                Err(_) => err(code::BUSY),
            },
            Message::Build => Message::BuildReply(super::build_info(self.board)),
            Message::LinkStats => {
                let s = self.decoder.stats();
                Message::LinkStatsReply {
                    frames: s.frames,
                    rejected: s.rejected,
                    dropped: self.dropped,
                }
            }
            Message::Unknown(k) => Message::Error {
                of: k,
                code: code::UNKNOWN_KIND,
            },
            // A reply sent to the device: not a request.
            _ => err(code::MALFORMED),
        }
    }
}

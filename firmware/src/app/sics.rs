//! MT-SICS on the instrument's serial line (PROTOCOL.md, "MT-SICS"): the
//! line splitter that tells text from binary frames, and proto's
//! [`Dialogue`] (the commands of level 0 and the taring of level 1, the
//! stability wait, `SIR`'s repetition) run on the instrument itself, the
//! [`Balance`] here. Weights are the pipeline's, in the configured display
//! unit: `S` hands out exactly the stable reading the binary stream calls
//! stable, never one the instrument does not trust.

use super::App;
use crate::pipeline::{CommandError, Status};
use core::borrow::BorrowMut;
use elastica_core::invert::FrictionInverter;
use elastica_proto::sics::dialogue::{Balance, Dialogue, Reading, Refusal};
use elastica_proto::sics::{Command, Line, LineSplitter, ParseError, Reply, Shown, parse};
use embedded_storage::nor_flash::NorFlash;

pub use elastica_proto::sics::dialogue::{REPEAT_MS, STABLE_TIMEOUT_MS};

/// What a closed line was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LineEvent {
    /// A command line: the command, or why it is none (`ES`, `EL`).
    Text(Result<Command, ParseError>),
    /// Too long or not printable ASCII (`ET`).
    Garbled,
}

/// The MT-SICS session: the line splitter and the dialogue.
#[derive(Debug, Clone)]
pub(super) struct Session {
    splitter: LineSplitter,
    dialogue: Dialogue,
}

impl Session {
    pub(super) fn new() -> Self {
        Session {
            splitter: LineSplitter::new(),
            dialogue: Dialogue::new(),
        }
    }

    /// Forgets the waiting command and the repetition (the splitter keeps
    /// its place in the byte stream).
    pub(super) fn clear(&mut self) {
        self.dialogue.clear();
    }

    /// Feeds one byte; the line it closes, if any.
    pub(super) fn take_line(&mut self, b: u8) -> Option<LineEvent> {
        match self.splitter.push(b)? {
            Line::Text(t) => Some(LineEvent::Text(parse(t))),
            Line::Garbled => Some(LineEvent::Garbled),
        }
    }
}

/// The instrument as the dialogue's balance, its replies written into
/// `tx` from `at`.
struct Io<'a, F: NorFlash, T: BorrowMut<FrictionInverter>> {
    app: &'a mut App<F, T>,
    tx: &'a mut [u8],
    at: usize,
    len: usize,
}

/// A zero or tare's refusal in MT-SICS terms.
fn refusal(e: CommandError) -> Refusal {
    match e {
        CommandError::OutOfZeroRange { above: true } => Refusal::Above,
        CommandError::OutOfZeroRange { above: false } | CommandError::BadTare => Refusal::Below,
        _ => Refusal::Failed,
    }
}

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> Balance for Io<'_, F, T> {
    fn reading(&self) -> Reading {
        let status = self
            .app
            .last
            .map_or(Status(Status::NO_WEIGHT), |m| m.status);
        if status.has(Status::OVER_RANGE) {
            return Reading::Over;
        }
        if status.has(Status::UNDER_RANGE) {
            return Reading::Under;
        }
        match self.app.pipeline.net_now() {
            Some(net_n) if net_n.is_finite() => Reading::Weight {
                net_n,
                stable: self.app.pipeline.is_stable(),
            },
            _ => Reading::Absent,
        }
    }

    fn shown(&self) -> Option<Shown> {
        let c = self.app.pipeline.config();
        Shown::new(c.scale_interval_n, c.display_unit, c.gravity_mps2)
    }

    fn capacity_n(&self) -> f64 {
        self.app.pipeline.config().capacity_n
    }

    fn gravity_mps2(&self) -> f64 {
        self.app.pipeline.config().gravity_mps2
    }

    fn serial(&self) -> u64 {
        self.app.device_id
    }

    fn version(&self) -> heapless::String<16> {
        version()
    }

    fn tare_n(&self) -> f64 {
        self.app.pipeline.zero_tare().tare_n
    }

    fn zero(&mut self) -> Result<bool, Refusal> {
        let stable = self.app.pipeline.zero_now().map_err(refusal)?;
        if self.app.persist_zero_tare() {
            Ok(stable)
        } else {
            Err(Refusal::Failed)
        }
    }

    fn tare(&mut self) -> Result<bool, Refusal> {
        let stable = self.app.pipeline.tare_now().map_err(refusal)?;
        if self.app.persist_zero_tare() {
            Ok(stable)
        } else {
            Err(Refusal::Failed)
        }
    }

    fn preset_tare(&mut self, tare_n: f64) -> Result<(), Refusal> {
        self.app.pipeline.preset_tare(tare_n).map_err(refusal)?;
        if self.app.persist_zero_tare() {
            Ok(())
        } else {
            Err(Refusal::Failed)
        }
    }

    fn clear_tare(&mut self) -> bool {
        self.app.pipeline.clear_tare();
        self.app.persist_zero_tare()
    }

    fn reset(&mut self) {
        // The power-on state, the stored zero and tare kept; the binary
        // client's stream is its own and keeps running.
        self.app.restart(true);
    }

    fn send(&mut self, reply: &Reply) {
        self.len += self
            .app
            .send_text(self.tx, self.at + self.len, reply.as_bytes());
    }
}

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> App<F, T> {
    /// Stores the zero and tare in force; whether they are stored.
    pub(super) fn persist_zero_tare(&mut self) -> bool {
        let (c, z) = (*self.pipeline.config(), self.pipeline.zero_tare());
        self.persist(&c, crate::record::KeySet::NONE, &z)
    }

    /// Runs `f` on the dialogue with the instrument as its balance; the
    /// bytes written into `tx` at `at`. (The dialogue is taken out of the
    /// session meanwhile, so that the balance may borrow the whole app.)
    fn with_dialogue(
        &mut self,
        tx: &mut [u8],
        at: usize,
        f: impl FnOnce(&mut Dialogue, &mut Io<'_, F, T>),
    ) -> usize {
        let mut d = core::mem::take(&mut self.sics.dialogue);
        let mut io = Io {
            app: self,
            tx,
            at,
            len: 0,
        };
        f(&mut d, &mut io);
        let len = io.len;
        self.sics.dialogue = d;
        len
    }

    /// One closed line (`None`: garbled); the bytes written into `tx` at
    /// `at`. Whatever waited or repeated is answered or stopped first.
    pub(super) fn sics_line(
        &mut self,
        now_ms: u32,
        line: Option<Result<Command, ParseError>>,
        tx: &mut [u8],
        at: usize,
    ) -> usize {
        self.with_dialogue(tx, at, |d, io| d.on_line(io, now_ms, line))
    }

    /// After a sample: a waiting command that is done or timed out, and
    /// `SIR`'s reading when due; the bytes written into `tx` at `at`.
    pub(super) fn sics_tick(&mut self, now_ms: u32, tx: &mut [u8], at: usize) -> usize {
        self.with_dialogue(tx, at, |d, io| d.tick(io, now_ms))
    }
}

/// The firmware version as `I3` writes it (`0.6.0`).
fn version() -> heapless::String<16> {
    let mut s = heapless::String::new();
    for (i, v) in super::FIRMWARE.iter().enumerate() {
        if i > 0 {
            let _ = s.push('.');
        }
        let mut d = [0u8; 3];
        let mut n = *v;
        let mut k = 0;
        loop {
            if let Some(slot) = d.get_mut(k) {
                *slot = b'0' + n % 10;
            }
            n /= 10;
            k += 1;
            if n == 0 || k == d.len() {
                break;
            }
        }
        for j in (0..k).rev() {
            if let Some(&c) = d.get(j) {
                let _ = s.push(c as char);
            }
        }
    }
    s
}

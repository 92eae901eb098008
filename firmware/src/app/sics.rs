//! MT-SICS on the instrument's serial line (PROTOCOL.md, "MT-SICS"): the
//! commands of level 0 and the taring of level 1, each line answered by
//! one reply line (`I0` by its list, `SIR` by a reading every
//! [`REPEAT_MS`] until the next line). Weights are the pipeline's, in the
//! configured display unit: `S` hands out exactly the stable reading the
//! binary stream calls stable, never one the instrument does not trust.

use super::App;
use crate::pipeline::{CommandError, Status};
use core::borrow::BorrowMut;
use elastica_core::invert::FrictionInverter;
use elastica_proto::sics::command::IMPLEMENTED;
use elastica_proto::sics::{Command, Line, LineSplitter, ParseError, Reply, Shown, parse};
use embedded_storage::nor_flash::NorFlash;

/// How long `S`, `Z` and `T` wait for a stable reading before they answer
/// `I` (ms).
pub const STABLE_TIMEOUT_MS: u32 = 10_000;

/// Interval of `SIR`'s readings (ms).
pub const REPEAT_MS: u32 = 100;

/// The instrument type `I2` reports.
const BALANCE_TYPE: &str = "elastica-arm-scale";

/// What a closed line was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LineEvent {
    /// A command line: the command, or why it is none (`ES`, `EL`).
    Text(Result<Command, ParseError>),
    /// Too long or not printable ASCII (`ET`).
    Garbled,
}

/// A command waiting for a stable reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Waiting {
    S,
    Z,
    T,
}

impl Waiting {
    fn id(self) -> &'static str {
        match self {
            Waiting::S => "S",
            Waiting::Z => "Z",
            Waiting::T => "T",
        }
    }
}

/// The MT-SICS session: the line splitter, a command waiting for
/// stability, `SIR`'s next reading.
#[derive(Debug, Clone)]
pub(super) struct Session {
    splitter: LineSplitter,
    /// The command waiting, with its deadline (ms).
    waiting: Option<(Waiting, u32)>,
    /// When `SIR`'s next reading is due (ms).
    repeat_due: Option<u32>,
}

impl Session {
    pub(super) fn new() -> Self {
        Session {
            splitter: LineSplitter::new(),
            waiting: None,
            repeat_due: None,
        }
    }

    /// Forgets the waiting command and the repetition (the splitter keeps
    /// its place in the byte stream).
    pub(super) fn clear(&mut self) {
        self.waiting = None;
        self.repeat_due = None;
    }

    /// Feeds one byte; the line it closes, if any.
    pub(super) fn take_line(&mut self, b: u8) -> Option<LineEvent> {
        match self.splitter.push(b)? {
            Line::Text(t) => Some(LineEvent::Text(parse(t))),
            Line::Garbled => Some(LineEvent::Garbled),
        }
    }
}

/// The weight as MT-SICS sees it now.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reading {
    /// Over range (`+`).
    Over,
    /// Under range (`-`).
    Under,
    /// No weight (a fault, starting, the length unreferenced).
    Absent,
    /// A weight (N, net of the zero and tare in force now).
    Weight { net_n: f64, stable: bool },
}

fn after(now_ms: u32, t_ms: u32) -> bool {
    now_ms.wrapping_sub(t_ms) as i32 >= 0
}

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> App<F, T> {
    /// The reading now: the latest sample's range state, and its weight
    /// with the zero and tare in force (a `T` is followed by net 0).
    fn reading(&self) -> Reading {
        let status = self.last.map_or(Status(Status::NO_WEIGHT), |m| m.status);
        if status.has(Status::OVER_RANGE) {
            return Reading::Over;
        }
        if status.has(Status::UNDER_RANGE) {
            return Reading::Under;
        }
        match self.pipeline.net_now() {
            Some(net_n) if net_n.is_finite() => Reading::Weight {
                net_n,
                stable: self.pipeline.is_stable(),
            },
            _ => Reading::Absent,
        }
    }

    /// How weights are shown (the configuration is validated, so this is
    /// always some).
    fn shown(&self) -> Option<Shown> {
        let c = self.pipeline.config();
        Shown::new(c.scale_interval_n, c.display_unit, c.gravity_mps2)
    }

    /// `<id> <status> <weight> <unit>`, or `<id> I` when the weight cannot
    /// be shown.
    fn weight_reply(&self, id: &str, status: char, n: f64) -> Reply {
        self.shown()
            .and_then(|s| s.weight(id, status, n))
            .unwrap_or_else(|| Reply::status(id, 'I'))
    }

    /// The `SI` reply for a reading.
    fn si_reply(&self, r: Reading) -> Reply {
        match r {
            Reading::Over => Reply::status("S", '+'),
            Reading::Under => Reply::status("S", '-'),
            Reading::Absent => Reply::status("S", 'I'),
            Reading::Weight { net_n, stable } => {
                self.weight_reply("S", if stable { 'S' } else { 'D' }, net_n)
            }
        }
    }

    /// Stores the zero and tare in force; whether they are stored.
    pub(super) fn persist_zero_tare(&mut self) -> bool {
        let (c, z) = (*self.pipeline.config(), self.pipeline.zero_tare());
        self.persist(&c, crate::record::KeySet::NONE, &z)
    }

    /// The reply to a tare that took: its value, once it is stored.
    fn tare_reply(&mut self, id: &str, status: char) -> Reply {
        if !self.persist_zero_tare() {
            return Reply::status(id, 'I');
        }
        let tare = self.pipeline.zero_tare().tare_n;
        self.weight_reply(id, status, tare)
    }

    /// What a waiting command answers now, if it is done: `None` while it
    /// still waits.
    fn try_waiting(&mut self, w: Waiting, r: Reading) -> Option<Reply> {
        match (w, r) {
            (_, Reading::Over) => Some(Reply::status(w.id(), '+')),
            (_, Reading::Under) => Some(Reply::status(w.id(), '-')),
            (
                Waiting::S,
                Reading::Weight {
                    net_n,
                    stable: true,
                },
            ) => Some(self.weight_reply("S", 'S', net_n)),
            (Waiting::Z, Reading::Weight { stable: true, .. }) => {
                Some(match self.pipeline.zero() {
                    Ok(()) if self.persist_zero_tare() => Reply::status("Z", 'A'),
                    // Beyond the zero-setting range (MT-SICS: the upper or
                    // lower limit of the zero setting range exceeded).
                    Err(CommandError::OutOfZeroRange { above }) => {
                        Reply::status("Z", if above { '+' } else { '-' })
                    }
                    _ => Reply::status("Z", 'I'),
                })
            }
            (Waiting::T, Reading::Weight { stable: true, .. }) => {
                Some(match self.pipeline.tare() {
                    Ok(()) => self.tare_reply("T", 'S'),
                    // Below the taring range: a negative net weight.
                    Err(CommandError::BadTare) => Reply::status("T", '-'),
                    Err(_) => Reply::status("T", 'I'),
                })
            }
            _ => None,
        }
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
        let mut len = 0;
        self.sics.repeat_due = None;
        if let Some((w, _)) = self.sics.waiting.take() {
            // Another command came first: the waiting one is not done.
            len += self.send_text(tx, at, Reply::status(w.id(), 'I').as_bytes());
        }
        let cmd = match line {
            None => return len + self.send_text(tx, at + len, Reply::error("ET").as_bytes()),
            Some(Err(ParseError::Syntax)) => {
                return len + self.send_text(tx, at + len, Reply::error("ES").as_bytes());
            }
            Some(Err(ParseError::Logical)) => {
                return len + self.send_text(tx, at + len, Reply::error("EL").as_bytes());
            }
            Some(Ok(c)) => c,
        };
        if cmd == Command::I0 {
            for (i, (level, name)) in IMPLEMENTED.iter().enumerate() {
                let status = if i + 1 == IMPLEMENTED.len() { 'A' } else { 'B' };
                let r = Reply::implemented(status, *level, name);
                len += self.send_text(tx, at + len, r.as_bytes());
            }
            return len;
        }
        match self.run(now_ms, cmd) {
            Some(reply) => len + self.send_text(tx, at + len, reply.as_bytes()),
            None => len,
        }
    }

    /// Runs one command (not `I0`) and gives its reply; `None` when it
    /// waits for a stable reading (answered by [`App::sics_tick`]).
    fn run(&mut self, now_ms: u32, cmd: Command) -> Option<Reply> {
        let r = self.reading();
        let wait = |s: &mut Self, w: Waiting| {
            s.sics.waiting = Some((w, now_ms.wrapping_add(STABLE_TIMEOUT_MS)));
            None
        };
        Some(match cmd {
            Command::Reset => {
                // The power-on state, the stored zero and tare kept; the
                // binary client's stream is its own and keeps running.
                self.restart(true);
                Reply::quoted("I4", 'A', &[Reply::serial(self.device_id).as_str()])
            }
            Command::I0 => Reply::error("EL"),
            Command::I1 => Reply::quoted("I1", 'A', &["0", "1.00", "1.00", "", ""]),
            Command::I2 => {
                let cap = self.shown().and_then(|s| {
                    s.text(self.pipeline.config().capacity_n)
                        .map(|t| (t, s.unit.symbol()))
                });
                match cap {
                    Some((t, unit)) => {
                        let mut text: heapless::String<64> = heapless::String::new();
                        let _ = text.push_str(BALANCE_TYPE);
                        let _ = text.push(' ');
                        let _ = text.push_str(t.as_str());
                        let _ = text.push(' ');
                        let _ = text.push_str(unit);
                        Reply::quoted("I2", 'A', &[text.as_str()])
                    }
                    None => Reply::status("I2", 'I'),
                }
            }
            Command::I3 => Reply::quoted("I3", 'A', &[version().as_str()]),
            Command::I4 => Reply::quoted("I4", 'A', &[Reply::serial(self.device_id).as_str()]),
            Command::I5 => {
                let mut id: heapless::String<24> = heapless::String::new();
                let _ = id.push_str("EAS-");
                let _ = id.push_str(version().as_str());
                Reply::quoted("I5", 'A', &[id.as_str()])
            }
            Command::S => match self.try_waiting(Waiting::S, r) {
                Some(reply) => reply,
                None => return wait(self, Waiting::S),
            },
            Command::Si => self.si_reply(r),
            Command::Sir => {
                self.sics.repeat_due = Some(now_ms.wrapping_add(REPEAT_MS));
                self.si_reply(r)
            }
            Command::Z | Command::T => {
                let w = if cmd == Command::Z {
                    Waiting::Z
                } else {
                    Waiting::T
                };
                match self.try_waiting(w, r) {
                    Some(reply) => reply,
                    None => return wait(self, w),
                }
            }
            Command::Zi => match r {
                Reading::Over => Reply::status("ZI", '+'),
                Reading::Under => Reply::status("ZI", '-'),
                _ => match self.pipeline.zero_now() {
                    Ok(stable) if self.persist_zero_tare() => {
                        Reply::status("ZI", if stable { 'S' } else { 'D' })
                    }
                    Err(CommandError::OutOfZeroRange { above }) => {
                        Reply::status("ZI", if above { '+' } else { '-' })
                    }
                    _ => Reply::status("ZI", 'I'),
                },
            },
            Command::Ti => match r {
                Reading::Over => Reply::status("TI", '+'),
                Reading::Under => Reply::status("TI", '-'),
                _ => match self.pipeline.tare_now() {
                    Ok(stable) => self.tare_reply("TI", if stable { 'S' } else { 'D' }),
                    Err(CommandError::BadTare) => Reply::status("TI", '-'),
                    Err(_) => Reply::status("TI", 'I'),
                },
            },
            Command::TaQuery => {
                let tare = self.pipeline.zero_tare().tare_n;
                self.weight_reply("TA", 'A', tare)
            }
            Command::TaPreset { value, unit } => {
                let g = self.pipeline.config().gravity_mps2;
                match self.pipeline.preset_tare(unit.to_newtons(value, g)) {
                    Ok(()) => self.tare_reply("TA", 'A'),
                    Err(CommandError::BadTare) => Reply::error("EL"),
                    Err(_) => Reply::status("TA", 'I'),
                }
            }
            Command::Tac => {
                self.pipeline.clear_tare();
                if self.persist_zero_tare() {
                    Reply::status("TAC", 'A')
                } else {
                    Reply::status("TAC", 'I')
                }
            }
        })
    }

    /// After a sample: a waiting command that is done or timed out, and
    /// `SIR`'s reading when due; the bytes written into `tx` at `at`.
    pub(super) fn sics_tick(&mut self, now_ms: u32, tx: &mut [u8], at: usize) -> usize {
        let mut len = 0;
        if let Some((w, deadline)) = self.sics.waiting {
            let r = self.reading();
            let reply = match self.try_waiting(w, r) {
                Some(reply) => Some(reply),
                None if after(now_ms, deadline) => Some(Reply::status(w.id(), 'I')),
                None => None,
            };
            if let Some(reply) = reply {
                self.sics.waiting = None;
                len += self.send_text(tx, at, reply.as_bytes());
            }
        }
        if let Some(due) = self.sics.repeat_due {
            if after(now_ms, due) {
                self.sics.repeat_due = Some(now_ms.wrapping_add(REPEAT_MS));
                let reply = self.si_reply(self.reading());
                len += self.send_text(tx, at + len, reply.as_bytes());
            }
        }
        len
    }
}

/// The firmware version as `I3` writes it (`0.4.0`).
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

//! One MT-SICS dialogue, sans IO: a command line in, its reply lines out,
//! and what waits between lines (`S`, `Z` and `T` wait up to
//! [`STABLE_TIMEOUT_MS`] for a stable reading; `SIR` repeats `SI` every
//! [`REPEAT_MS`] until the next line). The instrument behind it is a
//! [`Balance`]: the firmware on its serial line is one, a gateway that
//! offers MT-SICS over TCP from the instrument's readings another, so the
//! dialogue is written once for both.

use super::command::IMPLEMENTED;
use super::{Command, ParseError, Reply, Shown};

/// How long `S`, `Z` and `T` wait for a stable reading before they answer
/// `I` (ms).
pub const STABLE_TIMEOUT_MS: u32 = 10_000;

/// Interval of `SIR`'s readings (ms).
pub const REPEAT_MS: u32 = 100;

/// The instrument type `I2` reports.
pub const BALANCE_TYPE: &str = "elastica-arm-scale";

/// The weight as MT-SICS sees it now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading {
    /// Over range (`+`).
    Over,
    /// Under range (`-`).
    Under,
    /// No weight (a fault, starting, the length unreferenced).
    Absent,
    /// A weight (N, net of the zero and tare in force now).
    Weight {
        /// The net weight (N).
        net_n: f64,
        /// Whether it is stable.
        stable: bool,
    },
}

/// Why a zero or tare did not take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Above its range (the zero-setting range; `+`).
    Above,
    /// Below its range (a negative net for a tare; `-`).
    Below,
    /// Not done: no weight, not stored (`I`).
    Failed,
}

/// The instrument behind a dialogue, and where its replies go.
pub trait Balance {
    /// The reading now.
    fn reading(&self) -> Reading;
    /// How weights are shown (`None`: they cannot be).
    fn shown(&self) -> Option<Shown>;
    /// The capacity Max (N).
    fn capacity_n(&self) -> f64;
    /// The local gravity (m/s^2), for a preset tare given as a mass.
    fn gravity_mps2(&self) -> f64;
    /// The serial number `I4` gives.
    fn serial(&self) -> u64;
    /// The software version `I3` gives (e.g. `0.6.0`).
    fn version(&self) -> heapless::String<16>;
    /// The tare in force (N).
    fn tare_n(&self) -> f64;
    /// Zeroes at the present weight (stored); whether it was stable.
    fn zero(&mut self) -> Result<bool, Refusal>;
    /// Tares the present load (stored); whether it was stable.
    fn tare(&mut self) -> Result<bool, Refusal>;
    /// Presets a tare (N), stored; `Below` for one it cannot take (`EL`).
    fn preset_tare(&mut self, tare_n: f64) -> Result<(), Refusal>;
    /// Clears the tare; whether it is stored.
    fn clear_tare(&mut self) -> bool;
    /// `@`: the power-on state without a new zero.
    fn reset(&mut self);
    /// Sends one reply line.
    fn send(&mut self, reply: &Reply);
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

fn after(now_ms: u32, t_ms: u32) -> bool {
    now_ms.wrapping_sub(t_ms) as i32 >= 0
}

/// One dialogue's state: a command waiting for stability with its
/// deadline, `SIR`'s next reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dialogue {
    waiting: Option<(Waiting, u32)>,
    repeat_due: Option<u32>,
}

/// `<id> <status> <weight> <unit>`, or `<id> I` when it cannot be shown.
fn weight_reply(b: &impl Balance, id: &str, status: char, n: f64) -> Reply {
    b.shown()
        .and_then(|s| s.weight(id, status, n))
        .unwrap_or_else(|| Reply::status(id, 'I'))
}

/// `SI`'s reply for a reading.
fn si_reply(b: &impl Balance, r: Reading) -> Reply {
    match r {
        Reading::Over => Reply::status("S", '+'),
        Reading::Under => Reply::status("S", '-'),
        Reading::Absent => Reply::status("S", 'I'),
        Reading::Weight { net_n, stable } => {
            weight_reply(b, "S", if stable { 'S' } else { 'D' }, net_n)
        }
    }
}

/// The status character of a refusal.
fn refused(r: Refusal) -> char {
    match r {
        Refusal::Above => '+',
        Refusal::Below => '-',
        Refusal::Failed => 'I',
    }
}

impl Dialogue {
    /// A dialogue with nothing waiting.
    pub const fn new() -> Dialogue {
        Dialogue {
            waiting: None,
            repeat_due: None,
        }
    }

    /// Forgets the waiting command and the repetition.
    pub fn clear(&mut self) {
        *self = Dialogue::new();
    }

    /// What a waiting command answers now, if it is done.
    fn try_waiting(b: &mut impl Balance, w: Waiting, r: Reading) -> Option<Reply> {
        match (w, r) {
            (_, Reading::Over) => Some(Reply::status(w.id(), '+')),
            (_, Reading::Under) => Some(Reply::status(w.id(), '-')),
            (
                Waiting::S,
                Reading::Weight {
                    net_n,
                    stable: true,
                },
            ) => Some(weight_reply(b, "S", 'S', net_n)),
            (Waiting::Z, Reading::Weight { stable: true, .. }) => Some(match b.zero() {
                Ok(_) => Reply::status("Z", 'A'),
                // Beyond the zero-setting range (MT-SICS: the upper or
                // lower limit of the zero setting range exceeded).
                Err(e) => Reply::status("Z", refused(e)),
            }),
            (Waiting::T, Reading::Weight { stable: true, .. }) => Some(match b.tare() {
                Ok(_) => weight_reply(b, "T", 'S', b.tare_n()),
                // Below the taring range: a negative net weight.
                Err(e) => Reply::status("T", refused(e)),
            }),
            _ => None,
        }
    }

    /// One closed line (`None`: garbled), at `now_ms`: whatever waited or
    /// repeated is answered or stopped first, then the line's replies.
    pub fn on_line(
        &mut self,
        b: &mut impl Balance,
        now_ms: u32,
        line: Option<Result<Command, ParseError>>,
    ) {
        self.repeat_due = None;
        if let Some((w, _)) = self.waiting.take() {
            // Another command came first: the waiting one is not done.
            b.send(&Reply::status(w.id(), 'I'));
        }
        let cmd = match line {
            None => return b.send(&Reply::error("ET")),
            Some(Err(ParseError::Syntax)) => return b.send(&Reply::error("ES")),
            Some(Err(ParseError::Logical)) => return b.send(&Reply::error("EL")),
            Some(Ok(c)) => c,
        };
        if cmd == Command::I0 {
            for (i, (level, name)) in IMPLEMENTED.iter().enumerate() {
                let status = if i + 1 == IMPLEMENTED.len() { 'A' } else { 'B' };
                b.send(&Reply::implemented(status, *level, name));
            }
            return;
        }
        if let Some(reply) = self.run(b, now_ms, cmd) {
            b.send(&reply);
        }
    }

    /// Runs one command (not `I0`); `None` when it waits.
    fn run(&mut self, b: &mut impl Balance, now_ms: u32, cmd: Command) -> Option<Reply> {
        let r = b.reading();
        let deadline = now_ms.wrapping_add(STABLE_TIMEOUT_MS);
        Some(match cmd {
            Command::Reset => {
                b.reset();
                self.clear();
                Reply::quoted("I4", 'A', &[Reply::serial(b.serial()).as_str()])
            }
            Command::I0 => Reply::error("EL"),
            Command::I1 => Reply::quoted("I1", 'A', &["0", "1.00", "1.00", "", ""]),
            Command::I2 => {
                let cap = b
                    .shown()
                    .and_then(|s| s.text(b.capacity_n()).map(|t| (t, s.unit.symbol())));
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
            Command::I3 => Reply::quoted("I3", 'A', &[b.version().as_str()]),
            Command::I4 => Reply::quoted("I4", 'A', &[Reply::serial(b.serial()).as_str()]),
            Command::I5 => {
                let mut id: heapless::String<24> = heapless::String::new();
                let _ = id.push_str("EAS-");
                let _ = id.push_str(b.version().as_str());
                Reply::quoted("I5", 'A', &[id.as_str()])
            }
            Command::S | Command::Z | Command::T => {
                let w = match cmd {
                    Command::S => Waiting::S,
                    Command::Z => Waiting::Z,
                    _ => Waiting::T,
                };
                match Self::try_waiting(b, w, r) {
                    Some(reply) => reply,
                    None => {
                        self.waiting = Some((w, deadline));
                        return None;
                    }
                }
            }
            Command::Si => si_reply(b, r),
            Command::Sir => {
                self.repeat_due = Some(now_ms.wrapping_add(REPEAT_MS));
                si_reply(b, r)
            }
            Command::Zi => match r {
                Reading::Over => Reply::status("ZI", '+'),
                Reading::Under => Reply::status("ZI", '-'),
                _ => match b.zero() {
                    Ok(stable) => Reply::status("ZI", if stable { 'S' } else { 'D' }),
                    Err(e) => Reply::status("ZI", refused(e)),
                },
            },
            Command::Ti => match r {
                Reading::Over => Reply::status("TI", '+'),
                Reading::Under => Reply::status("TI", '-'),
                _ => match b.tare() {
                    Ok(stable) => weight_reply(b, "TI", if stable { 'S' } else { 'D' }, b.tare_n()),
                    Err(e) => Reply::status("TI", refused(e)),
                },
            },
            Command::TaQuery => weight_reply(b, "TA", 'A', b.tare_n()),
            Command::TaPreset { value, unit } => {
                match b.preset_tare(unit.to_newtons(value, b.gravity_mps2())) {
                    Ok(()) => weight_reply(b, "TA", 'A', b.tare_n()),
                    Err(Refusal::Below | Refusal::Above) => Reply::error("EL"),
                    Err(Refusal::Failed) => Reply::status("TA", 'I'),
                }
            }
            Command::Tac => Reply::status("TAC", if b.clear_tare() { 'A' } else { 'I' }),
        })
    }

    /// The instrument behind the balance is lost (a gateway whose device
    /// has gone or stopped): a waiting command answers `I` now, since its
    /// deadline's clock (the instrument's) no longer runs; `SIR` says
    /// `S I` once and goes on when readings come again.
    pub fn lost(&mut self, b: &mut impl Balance) {
        if let Some((w, _)) = self.waiting.take() {
            b.send(&Reply::status(w.id(), 'I'));
        }
        if self.repeat_due.is_some() {
            b.send(&Reply::status("S", 'I'));
        }
    }

    /// After a reading at `now_ms`: a waiting command that is done or
    /// timed out, and `SIR`'s reading when due.
    pub fn tick(&mut self, b: &mut impl Balance, now_ms: u32) {
        if let Some((w, deadline)) = self.waiting {
            let r = b.reading();
            let reply = match Self::try_waiting(b, w, r) {
                Some(reply) => Some(reply),
                None if after(now_ms, deadline) => Some(Reply::status(w.id(), 'I')),
                None => None,
            };
            if let Some(reply) = reply {
                self.waiting = None;
                b.send(&reply);
            }
        }
        if let Some(due) = self.repeat_due {
            if after(now_ms, due) {
                self.repeat_due = Some(now_ms.wrapping_add(REPEAT_MS));
                let reply = si_reply(b, b.reading());
                b.send(&reply);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sics::parse;
    use crate::unit::{STANDARD_GRAVITY_MPS2, Unit};

    /// A balance whose reading the test sets, recording what it is sent.
    struct Fake {
        reading: Reading,
        tare_n: f64,
        zeroes: u32,
        sent: heapless::Vec<Reply, 32>,
    }

    impl Balance for Fake {
        fn reading(&self) -> Reading {
            self.reading
        }
        fn shown(&self) -> Option<Shown> {
            Shown::new(0.01, Unit::Gram, STANDARD_GRAVITY_MPS2)
        }
        fn capacity_n(&self) -> f64 {
            12.0
        }
        fn gravity_mps2(&self) -> f64 {
            STANDARD_GRAVITY_MPS2
        }
        fn serial(&self) -> u64 {
            0xE1A5
        }
        fn version(&self) -> heapless::String<16> {
            heapless::String::try_from("0.5.0").unwrap()
        }
        fn tare_n(&self) -> f64 {
            self.tare_n
        }
        fn zero(&mut self) -> Result<bool, Refusal> {
            self.zeroes += 1;
            Ok(true)
        }
        fn tare(&mut self) -> Result<bool, Refusal> {
            match self.reading {
                Reading::Weight { net_n, stable } if net_n >= 0.0 => {
                    self.tare_n = net_n;
                    Ok(stable)
                }
                _ => Err(Refusal::Below),
            }
        }
        fn preset_tare(&mut self, tare_n: f64) -> Result<(), Refusal> {
            self.tare_n = tare_n;
            Ok(())
        }
        fn clear_tare(&mut self) -> bool {
            self.tare_n = 0.0;
            true
        }
        fn reset(&mut self) {}
        fn send(&mut self, reply: &Reply) {
            self.sent.push(reply.clone()).unwrap();
        }
    }

    fn fake(net_n: f64, stable: bool) -> Fake {
        Fake {
            reading: Reading::Weight { net_n, stable },
            tare_n: 0.0,
            zeroes: 0,
            sent: heapless::Vec::new(),
        }
    }

    fn lines(b: &mut Fake) -> heapless::Vec<heapless::String<96>, 32> {
        let v = b
            .sent
            .iter()
            .map(|r| heapless::String::try_from(r.as_str().trim_end()).unwrap())
            .collect();
        b.sent.clear();
        v
    }

    #[test]
    fn s_waits_for_stability_and_times_out() {
        let mut d = Dialogue::new();
        let mut b = fake(0.2, false);
        d.on_line(&mut b, 0, Some(parse("S")));
        assert!(lines(&mut b).is_empty(), "S waits");
        d.tick(&mut b, 50);
        assert!(b.sent.is_empty());
        b.reading = Reading::Weight {
            net_n: 0.2,
            stable: true,
        };
        d.tick(&mut b, 100);
        assert_eq!(lines(&mut b), ["S S         20 g"]);
        // Never stable: S I after the timeout, not before.
        b.reading = Reading::Weight {
            net_n: 0.2,
            stable: false,
        };
        d.on_line(&mut b, 1000, Some(parse("S")));
        d.tick(&mut b, 1000 + STABLE_TIMEOUT_MS - 1);
        assert!(b.sent.is_empty());
        d.tick(&mut b, 1000 + STABLE_TIMEOUT_MS);
        assert_eq!(lines(&mut b), ["S I"]);
        // Another line first: the waiting one answers I, then the line.
        d.on_line(&mut b, 20_000, Some(parse("Z")));
        d.on_line(&mut b, 20_010, Some(parse("SI")));
        assert_eq!(lines(&mut b), ["Z I", "S D         20 g"]);
        assert_eq!(b.zeroes, 0);
    }

    #[test]
    fn a_lost_instrument_ends_the_wait_and_says_so_once() {
        let mut d = Dialogue::new();
        let mut b = fake(0.2, false);
        d.on_line(&mut b, 0, Some(parse("S")));
        assert!(lines(&mut b).is_empty(), "S waits");
        d.lost(&mut b);
        assert_eq!(lines(&mut b), ["S I"]);
        d.lost(&mut b);
        assert!(lines(&mut b).is_empty(), "nothing waits any more");
        b.reading = Reading::Absent;
        d.on_line(&mut b, 10, Some(parse("SIR")));
        assert_eq!(lines(&mut b), ["S I"]);
        d.lost(&mut b);
        assert_eq!(lines(&mut b), ["S I"]);
    }

    #[test]
    fn sir_repeats_until_the_next_line_and_errors_are_answered() {
        let mut d = Dialogue::new();
        let mut b = fake(0.1, true);
        d.on_line(&mut b, 0, Some(parse("SIR")));
        d.tick(&mut b, REPEAT_MS - 1);
        d.tick(&mut b, REPEAT_MS);
        d.tick(&mut b, 2 * REPEAT_MS);
        assert_eq!(lines(&mut b).len(), 3);
        d.on_line(&mut b, 250, Some(parse("T")));
        d.tick(&mut b, 400);
        assert_eq!(lines(&mut b), ["T S         10 g"]);
        d.on_line(&mut b, 500, None);
        d.on_line(&mut b, 500, Some(parse("S 1")));
        d.on_line(&mut b, 500, Some(parse("TA 1 lb")));
        assert_eq!(lines(&mut b), ["ET", "ES", "EL"]);
        d.on_line(&mut b, 600, Some(parse("I0")));
        let i0 = lines(&mut b);
        assert_eq!(i0.len(), IMPLEMENTED.len());
        assert_eq!(i0[0].as_str(), "I0 B 0 \"I0\"");
        b.reading = Reading::Over;
        d.on_line(&mut b, 700, Some(parse("ZI")));
        d.on_line(&mut b, 700, Some(parse("I2")));
        assert_eq!(
            lines(&mut b),
            ["ZI +", "I2 A \"elastica-arm-scale 1224 g\""]
        );
    }
}

//! What the live display shows, sans IO: the readings, guidance and zero
//! state in, the keys a person presses turned into requests, and every
//! line of text the view draws, so that the words are tested without a
//! terminal.

use crate::status_words::{guidance_text, status_text};
use crate::units::Shown;
use elastica_proto::unit::Unit;
use elastica_proto::{Guidance, Measurement, Message, ZeroState, status};
use std::collections::VecDeque;

/// Seconds of readings the chart keeps.
pub const CHART_S: f64 = 60.0;

/// What a key asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyAction {
    /// Send this request and say how it went.
    Request(Message, &'static str),
    /// Show the next unit.
    NextUnit,
    /// Start or stop the CSV log.
    ToggleLog,
    /// Show or hide the help.
    ToggleHelp,
    /// Leave the display.
    Quit,
}

/// The action of a key (`None`: not one of the display's).
pub fn key_action(c: char) -> Option<KeyAction> {
    Some(match c {
        'z' => KeyAction::Request(Message::Zero, "zero"),
        't' => KeyAction::Request(Message::Tare, "tare"),
        'c' => KeyAction::Request(Message::ClearTare, "clear the tare"),
        'h' => KeyAction::Request(Message::Home, "home"),
        'u' => KeyAction::NextUnit,
        'l' => KeyAction::ToggleLog,
        '?' => KeyAction::ToggleHelp,
        'q' => KeyAction::Quit,
        _ => return None,
    })
}

/// The keys, for the footer and the help.
pub const KEYS: &str = "z zero  t tare  c clear tare  h home  u unit  l log  ? help  q quit";

/// The help panel's lines.
pub const HELP: [&str; 9] = [
    "z  zero: the empty pan reads 0 (within 4 % of Max of the adjusted zero)",
    "t  tare: the load on the pan reads 0 (a container)",
    "c  clear the tare",
    "h  home: with the rod held against its home stop",
    "u  the next unit: g, kg, mg, N, mN",
    "l  start or stop logging every reading to the CSV file",
    "?  this help",
    "q  quit (the terminal is left as it was)",
    "Each key's result shows below the weight: done, or refused and why.",
];

/// The words for a refusal of `what` with error `code`.
pub fn refusal(what: &str, code: u8) -> String {
    use elastica_proto::error_code as e;
    let why = match (what, code) {
        (_, e::BUSY) if what == "home" => {
            "the rod is not at rest against the home stop yet (hold it still)"
        }
        (_, e::BUSY) => "no stable reading yet: wait for the stability mark",
        ("zero", e::OUT_OF_RANGE) => {
            "the load is beyond the zero-setting range (4 % of Max from the adjusted zero): empty the pan"
        }
        ("tare", e::OUT_OF_RANGE) => "the net weight is below zero: zero instead",
        (_, e::NOT_AT_STOP) => "not against the home stop, or the instrument does not home",
        (_, e::STORAGE) => "done, but not stored: it is lost at the next restart",
        (_, e::UNKNOWN_KIND) => "the firmware does not know this request (update it)",
        _ => "refused by the instrument",
    };
    format!("{what}: refused: {why}")
}

/// The display's state.
#[derive(Debug, Clone)]
pub struct State {
    /// How weights are shown (the unit changes with `u`).
    pub shown: Shown,
    /// The capacity Max (N).
    pub capacity_n: f64,
    /// The latest reading and its sequence number.
    pub last: Option<(u16, Measurement)>,
    /// The latest guidance.
    pub guidance: Option<Guidance>,
    /// The zero and tare in force, when the device says.
    pub zero: Option<ZeroState>,
    /// Net weights (N) of the last [`CHART_S`], by device time (s).
    pub history: VecDeque<(f64, f64)>,
    /// Device times (s) of the readings of the last second: the rate.
    recent: VecDeque<f64>,
    /// Readings lost on the link (gaps in the sequence numbers).
    pub dropped: u64,
    /// The result of the last key.
    pub message: Option<String>,
    /// The help is shown.
    pub help: bool,
    /// Where the CSV log goes, while it runs.
    pub logging: Option<String>,
}

impl State {
    /// A display for weights shown as `shown`, Max `capacity_n` (N).
    pub fn new(shown: Shown, capacity_n: f64) -> State {
        State {
            shown,
            capacity_n,
            last: None,
            guidance: None,
            zero: None,
            history: VecDeque::new(),
            recent: VecDeque::new(),
            dropped: 0,
            message: None,
            help: false,
            logging: None,
        }
    }

    /// A reading of sequence number `seq`.
    pub fn reading(&mut self, seq: u16, m: Measurement) {
        if let Some((s0, _)) = self.last {
            self.dropped += u64::from(seq.wrapping_sub(s0).wrapping_sub(1));
        }
        self.last = Some((seq, m));
        let t = m.t_ms as f64 / 1000.0;
        if let Some(w) = weight(&m) {
            self.history.push_back((t, w.0));
        }
        while self.history.front().is_some_and(|h| h.0 < t - CHART_S) {
            self.history.pop_front();
        }
        self.recent.push_back(t);
        while self.recent.front().is_some_and(|r| *r <= t - 1.0) {
            self.recent.pop_front();
        }
    }

    /// Readings per second of device time.
    pub fn rate_hz(&self) -> usize {
        self.recent.len()
    }

    /// The next unit (g, kg, mg, N, mN, g ...).
    pub fn next_unit(&mut self) {
        let all = Unit::ALL;
        let i = all.iter().position(|u| *u == self.shown.unit).unwrap_or(0);
        self.shown.unit = all[(i + 1) % all.len()];
    }

    /// The weight line in words (also what a screen reader or a test
    /// reads): `net 612 g  stable  sigma 0.36 g`.
    pub fn weight_line(&self) -> String {
        let s = &self.shown;
        match self.last.as_ref().map(|l| &l.1) {
            None => "waiting for the first reading".into(),
            Some(m) => match weight(m) {
                None => format!("no weight: {}", status::action(m.status)),
                Some((p, sd)) => format!(
                    "{} {}  {}  sigma {} {}",
                    if m.status & status::TARED != 0 {
                        "net"
                    } else {
                        "gross"
                    },
                    s.with_unit(p),
                    if m.status & status::STABLE != 0 {
                        "stable"
                    } else {
                        "settling"
                    },
                    s.sigma_text(sd),
                    s.symbol()
                ),
            },
        }
    }

    /// The big digits' text: the weight rounded to d with its sign, or
    /// dashes without one.
    pub fn big_text(&self) -> String {
        match self.last.as_ref().and_then(|l| weight(&l.1)) {
            Some((p, _)) => self.shown.signed(p),
            None => "----".into(),
        }
    }

    /// The tare and zero line: `tare 20 g  zero 612 g (adjusted 612 g)`.
    pub fn zero_line(&self) -> String {
        let s = &self.shown;
        match self.zero {
            Some(z) => {
                let adj = if z.adjusted_n.is_finite() {
                    format!(" (adjusted zero {})", s.with_unit(z.adjusted_n))
                } else {
                    String::new()
                };
                format!(
                    "tare {}  zero {}{adj}",
                    s.with_unit(z.tare_n),
                    s.with_unit(z.zero_n)
                )
            }
            None => String::new(),
        }
    }

    /// The gross weight now (N), from the net and the zero in force.
    pub fn gross_n(&self) -> Option<f64> {
        let (p, _) = self.last.as_ref().and_then(|l| weight(&l.1))?;
        let z = self.zero?;
        Some(p + z.zero_n + z.tare_n)
    }

    /// The range bar: its fill (0 to 1) and label.
    pub fn range(&self) -> (f64, String) {
        let s = &self.shown;
        let max = self.capacity_n;
        match self.gross_n() {
            Some(g) if max > 0.0 => (
                (g / max).clamp(0.0, 1.0),
                format!("gross {} of Max {}", s.with_unit(g), s.with_unit(max)),
            ),
            _ => (0.0, format!("Max {}", s.with_unit(max))),
        }
    }

    /// The status in words and its one action.
    pub fn status_line(&self) -> String {
        match self.last.as_ref().map(|l| l.1.status) {
            Some(f) => format!("{}: {}", status_text(f), status::action(f)),
            None => String::new(),
        }
    }

    /// The guidance: the held force's share of the sleeve's limit (0 to
    /// 1) and the words.
    pub fn guidance_line(&self) -> Option<(f64, String)> {
        let g = self.guidance?;
        let flags = self.last.as_ref().map_or(0, |l| l.1.status);
        let text = guidance_text(&g, flags)?;
        let share = if g.limit_n > 0.0 {
            (g.held_n.abs() / g.limit_n).clamp(0.0, 1.0) as f64
        } else {
            0.0
        };
        Some((share, text))
    }

    /// The link's health: `10 readings/s, 0 dropped, 0 rejected | log off`.
    pub fn link_line(&self, rejected: u32) -> String {
        format!(
            "{} readings/s, {} dropped, {rejected} rejected | log {}",
            self.rate_hz(),
            self.dropped,
            self.logging.as_deref().unwrap_or("off")
        )
    }
}

/// A reading's net weight and sigma (N), when it has one.
pub fn weight(m: &Measurement) -> Option<(f64, f64)> {
    crate::reading::weighed(m).map(|w| (w.net_n, w.sigma_n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::UnitArg;

    fn m(t_ms: u32, p2_n: f32, status: u16) -> Measurement {
        Measurement {
            t_ms,
            p2_n,
            sigma_n: 0.0035,
            repeat_sigma_n: 0.0004,
            status,
        }
    }

    #[test]
    fn the_lines_say_what_a_person_reads() {
        let mut s = State::new(Shown::standard(UnitArg::Gram, 0.01), 12.0);
        assert_eq!(s.weight_line(), "waiting for the first reading");
        s.reading(1, m(100, 6.0, status::STABLE));
        assert_eq!(s.weight_line(), "gross 612 g  stable  sigma 0.36 g");
        assert_eq!(s.big_text(), "+612");
        s.reading(3, m(200, 0.0, status::STABLE | status::TARED));
        assert_eq!(s.dropped, 1, "seq 2 never came");
        assert_eq!(s.weight_line(), "net 0 g  stable  sigma 0.36 g");
        assert_eq!(s.rate_hz(), 2);
        s.reading(4, m(2000, 0.0, status::OVER_RANGE | status::NO_WEIGHT));
        assert_eq!(s.weight_line(), "no weight: remove weight");
        assert_eq!(s.big_text(), "----");
        assert_eq!(s.rate_hz(), 1, "a second of device time");
        assert_eq!(s.status_line(), "over_range,no_weight: remove weight");
        s.next_unit();
        assert_eq!(s.shown.unit, Unit::Kilogram);
        s.zero = Some(ZeroState {
            zero_n: 6.0,
            tare_n: 0.2,
            adjusted_n: 6.0,
            tracking_n: 0.0,
            gross_n: 6.2,
            flags: 3,
        });
        s.reading(5, m(2100, 0.0, status::STABLE | status::TARED));
        assert_eq!(s.range().1, "gross 0.632 kg of Max 1.224 kg");
        assert!((s.range().0 - 6.2 / 12.0).abs() < 1e-6);
        assert_eq!(
            s.zero_line(),
            "tare 0.020 kg  zero 0.612 kg (adjusted zero 0.612 kg)"
        );
        assert_eq!(
            key_action('t'),
            Some(KeyAction::Request(Message::Tare, "tare"))
        );
        assert_eq!(key_action('x'), None);
        assert!(refusal("zero", 3).contains("zero-setting range"));
        assert!(refusal("tare", 4).contains("wait for the stability mark"));
    }
}

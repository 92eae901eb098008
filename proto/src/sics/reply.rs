//! MT-SICS replies: one line each, closed by CR LF, starting with the
//! command's identifier and a status (MT-SICS, "Response formats"):
//! `Z A`, a weight as `S S     12.345 g` (the value right-aligned in a
//! field of 10 characters, then the unit), quoted strings as
//! `I4 A "0E1A500000000001"`, and the general errors `ES`, `ET`, `EL`.
//! Numbers are written from integers (no floating-point formatting).

use crate::unit::{Interval, Unit};
use heapless::String;

/// The longest reply line (bytes, CR LF included).
pub const MAX_REPLY: usize = 96;

/// Width of a weight's value field (characters).
pub const VALUE_FIELD: usize = 10;

/// One reply line with its CR LF.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Reply(String<MAX_REPLY>);

/// How weights are shown: the unit, the local gravity that turns newtons
/// into mass, and the display interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown {
    /// The display unit.
    pub unit: Unit,
    /// Local gravity (m/s^2).
    pub g_mps2: f64,
    /// The interval weights are rounded to, in `unit`.
    pub interval: Interval,
}

impl Shown {
    /// Weights in `unit` at local gravity `g_mps2` (m/s^2), rounded to the
    /// scale interval `e_n` (N) as [`Interval::of`] puts it in that unit.
    pub fn new(e_n: f64, unit: Unit, g_mps2: f64) -> Option<Shown> {
        Interval::of(e_n, unit, g_mps2).map(|interval| Shown {
            unit,
            g_mps2,
            interval,
        })
    }

    /// `n` newtons in the unit, rounded to the interval: the count of the
    /// last decimal shown. `None` for a value that cannot be shown.
    pub fn count(&self, n: f64) -> Option<i64> {
        self.interval.round(self.unit.from_newtons(n, self.g_mps2))
    }

    /// `n` newtons as shown, back as a number in the unit (what a client
    /// reads from the reply).
    pub fn shown_value(&self, n: f64) -> Option<f64> {
        let c = self.count(n)?;
        let mut v = c as f64;
        for _ in 0..self.interval.decimals() {
            v /= 10.0;
        }
        Some(v)
    }

    /// The reply `<id> <status> <value> <unit>` for `n` newtons; `None`
    /// for a value that cannot be shown.
    pub fn weight(&self, id: &str, status: char, n: f64) -> Option<Reply> {
        let c = self.count(n)?;
        let mut r = Reply::default();
        r.push(id);
        r.push(" ");
        r.push_char(status);
        r.push(" ");
        r.push_value(c, self.interval.decimals(), VALUE_FIELD);
        r.push(" ");
        r.push(self.unit.symbol());
        r.end();
        Some(r)
    }

    /// Whether every weight of magnitude up to `n_max` newtons, either
    /// sign, fits the weight field of [`VALUE_FIELD`] characters (the
    /// configuration's check that no weight reply is ever wider).
    pub fn fits(&self, n_max: f64) -> bool {
        self.count(n_max.abs())
            .is_some_and(|c| value_len(-c.abs(), self.interval.decimals()) <= VALUE_FIELD)
    }

    /// `n` newtons as text in the unit without padding (e.g. `12.24`).
    pub fn text(&self, n: f64) -> Option<Reply> {
        let c = self.count(n)?;
        let mut r = Reply::default();
        r.push_value(c, self.interval.decimals(), 0);
        Some(r)
    }
}

/// Characters `count` of the last decimal takes written with `decimals`
/// decimals: its digits (at least one before the point), the point, the
/// sign.
fn value_len(count: i64, decimals: u8) -> usize {
    let mut n = count.unsigned_abs();
    let mut digits = 0;
    while n > 0 || digits <= decimals as usize {
        n /= 10;
        digits += 1;
    }
    digits + usize::from(decimals > 0) + usize::from(count < 0)
}

impl Reply {
    /// The line's bytes (CR LF included).
    pub fn as_bytes(&self) -> &[u8] {
        self.0.as_bytes()
    }

    /// The line as text.
    pub fn as_str(&self) -> &str {
        self.0.as_str()
    }

    fn push(&mut self, s: &str) {
        // A reply longer than MAX_REPLY is cut (none is: every field is
        // bounded).
        for c in s.chars() {
            self.push_char(c);
        }
    }

    fn push_char(&mut self, c: char) {
        let _ = self.0.push(c);
    }

    fn end(&mut self) {
        // CR LF always fits: every part before leaves it room.
        if self.0.len() + 2 > MAX_REPLY {
            let mut t = String::new();
            let _ = t.push_str(self.0.get(..MAX_REPLY - 2).unwrap_or(""));
            self.0 = t;
        }
        let _ = self.0.push_str("\r\n");
    }

    /// `count` with `decimals` decimals, right-aligned in `width`.
    fn push_value(&mut self, count: i64, decimals: u8, width: usize) {
        // Digits from the last; at most 19 digits, a point and a sign.
        let mut digits = [b'0'; 24];
        let mut n = count.unsigned_abs();
        let mut len = 0;
        while len < digits.len() && (n > 0 || len <= decimals as usize) {
            if let Some(d) = digits.get_mut(len) {
                *d = b'0' + (n % 10) as u8;
            }
            n /= 10;
            len += 1;
        }
        let text_len = value_len(count, decimals);
        for _ in text_len..width {
            self.push_char(' ');
        }
        if count < 0 {
            self.push_char('-');
        }
        for i in (0..len).rev() {
            if let Some(&d) = digits.get(i) {
                self.push_char(d as char);
            }
            if i == decimals as usize && decimals > 0 {
                self.push_char('.');
            }
        }
    }

    /// `<id> <status>` (e.g. `Z A`).
    pub fn status(id: &str, status: char) -> Reply {
        let mut r = Reply::default();
        r.push(id);
        r.push(" ");
        r.push_char(status);
        r.end();
        r
    }

    /// A general error: `ES`, `ET` or `EL`.
    pub fn error(id: &str) -> Reply {
        let mut r = Reply::default();
        r.push(id);
        r.end();
        r
    }

    /// `<id> <status> "<field>" "<field>" ...`; a `"` inside a field is
    /// left out (MT-SICS strings cannot escape it).
    pub fn quoted(id: &str, status: char, fields: &[&str]) -> Reply {
        let mut r = Reply::default();
        r.push(id);
        r.push(" ");
        r.push_char(status);
        for f in fields {
            r.push(" \"");
            for c in f.chars().filter(|&c| c != '"') {
                r.push_char(c);
            }
            r.push("\"");
        }
        r.end();
        r
    }

    /// An `I0` line: `I0 B <level> "<command>"`, status `A` on the last.
    pub fn implemented(status: char, level: u8, command: &str) -> Reply {
        let mut r = Reply::default();
        r.push("I0 ");
        r.push_char(status);
        r.push(" ");
        r.push_char((b'0' + level % 10) as char);
        r.push(" \"");
        r.push(command);
        r.push("\"");
        r.end();
        r
    }

    /// The serial number of `device_id` as `I4` writes it (16 hex digits).
    pub fn serial(device_id: u64) -> String<16> {
        let mut s = String::new();
        for i in (0..16).rev() {
            let d = ((device_id >> (4 * i)) & 0xF) as u8;
            let c = if d < 10 { b'0' + d } else { b'A' + d - 10 };
            let _ = s.push(c as char);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unit::STANDARD_GRAVITY_MPS2 as G;

    #[test]
    fn weights_right_aligned_in_ten_characters() {
        let n = Shown::new(0.001, Unit::Newton, G).unwrap();
        assert_eq!(
            n.weight("S", 'S', 12.3454).unwrap().as_str(),
            "S S     12.345 N\r\n"
        );
        assert_eq!(
            n.weight("S", 'D', -0.1256).unwrap().as_str(),
            "S D     -0.126 N\r\n"
        );
        assert_eq!(
            n.weight("S", 'S', 0.0004).unwrap().as_str(),
            "S S      0.000 N\r\n"
        );
        // 0.01 N in grams: shown in 1 g.
        let g = Shown::new(0.01, Unit::Gram, G).unwrap();
        assert_eq!(
            g.weight("S", 'S', 1.0).unwrap().as_str(),
            "S S        102 g\r\n"
        );
        let kg = Shown::new(0.01, Unit::Kilogram, G).unwrap();
        assert_eq!(
            kg.weight("T", 'S', G).unwrap().as_str(),
            "T S      1.000 kg\r\n"
        );
        assert_eq!(kg.shown_value(G * 0.5), Some(0.5));
        assert_eq!(kg.text(G * 0.25).unwrap().as_str(), "0.250");
        // Wider than the field: written whole.
        let mg = Shown::new(1e-6, Unit::Milligram, G).unwrap();
        assert_eq!(
            mg.weight("S", 'S', 1000.0).unwrap().as_str(),
            "S S 101971621.3 mg\r\n"
        );
        assert_eq!(n.weight("S", 'S', f64::NAN), None);
    }

    #[test]
    fn status_error_quoted_and_list_lines() {
        assert_eq!(Reply::status("Z", 'A').as_str(), "Z A\r\n");
        assert_eq!(Reply::error("ES").as_str(), "ES\r\n");
        assert_eq!(
            Reply::quoted("I4", 'A', &["0E1A5001"]).as_str(),
            "I4 A \"0E1A5001\"\r\n"
        );
        assert_eq!(
            Reply::quoted("I1", 'A', &["0", "1.00", ""]).as_str(),
            "I1 A \"0\" \"1.00\" \"\"\r\n"
        );
        assert_eq!(
            Reply::implemented('B', 0, "I0").as_str(),
            "I0 B 0 \"I0\"\r\n"
        );
        assert_eq!(
            Reply::serial(0x0E1A_5000_0000_0001).as_str(),
            "0E1A500000000001"
        );
        let x = "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx";
        let r = Reply::quoted("I2", 'A', &[x, x]);
        assert!(r.as_str().ends_with("\r\n") && r.as_bytes().len() <= MAX_REPLY);
    }
}

//! The splitter of the shared serial line: bytes in, MT-SICS lines out.
//!
//! A text command is the printable ASCII (0x20 to 0x7E) since the last
//! boundary, closed by CR LF; a boundary is a CR LF or a 0x00 (the binary
//! frames' delimiter). Every CR LF closes exactly one line: a line that
//! held anything else (a byte outside printable ASCII, a lone CR or LF) or
//! more than [`MAX_LINE`] characters is [`Line::Garbled`], which a device
//! answers with `ET`. A binary frame can never read as a text command: its
//! second byte is the protocol version (0x02), which is not printable.

use heapless::Vec;

/// The longest command line (characters, without CR LF).
pub const MAX_LINE: usize = 64;

/// A line closed by CR LF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line<'a> {
    /// A command line: printable ASCII, without its CR LF.
    Text(&'a str),
    /// Too long, or not all printable ASCII (answered `ET`).
    Garbled,
}

/// The line splitter: a fixed buffer and four flags.
#[derive(Debug, Clone, Default)]
pub struct LineSplitter {
    buf: Vec<u8, MAX_LINE>,
    /// A byte that is no part of a command line since the last boundary.
    garbled: bool,
    /// More than [`MAX_LINE`] characters since the last boundary.
    overflow: bool,
    /// The previous byte was a CR.
    cr: bool,
    /// The buffer holds the line last returned (cleared at the next byte,
    /// so that [`Line::Text`] can borrow it).
    closed: bool,
}

impl LineSplitter {
    /// A splitter at a boundary.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether bytes have arrived since the last boundary (a partial line
    /// or frame).
    pub fn pending(&self) -> bool {
        (!self.buf.is_empty() && !self.closed) || self.garbled || self.overflow || self.cr
    }

    /// Feeds one byte; at a CR LF, the line it closes. Never panics.
    pub fn push(&mut self, byte: u8) -> Option<Line<'_>> {
        if core::mem::take(&mut self.closed) {
            self.buf.clear();
        }
        if byte == 0x00 {
            self.buf.clear();
            self.garbled = false;
            self.overflow = false;
            self.cr = false;
            return None;
        }
        if byte == b'\n' && self.cr {
            let bad = self.garbled || self.overflow;
            self.garbled = false;
            self.overflow = false;
            self.cr = false;
            if bad {
                self.buf.clear();
                return Some(Line::Garbled);
            }
            self.closed = true;
            // Only printable ASCII is kept: always UTF-8.
            return Some(Line::Text(core::str::from_utf8(&self.buf).unwrap_or("")));
        }
        if self.cr {
            // A CR that no LF followed.
            self.garbled = true;
        }
        self.cr = byte == b'\r';
        if !self.cr {
            if (0x20..=0x7E).contains(&byte) {
                if self.buf.push(byte).is_err() {
                    self.overflow = true;
                }
            } else {
                self.garbled = true;
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(bytes: &[u8]) -> std::vec::Vec<std::string::String> {
        extern crate std;
        let mut s = LineSplitter::new();
        let mut out = std::vec::Vec::new();
        for &b in bytes {
            match s.push(b) {
                Some(Line::Text(t)) => out.push(std::format!("T:{t}")),
                Some(Line::Garbled) => out.push("G".into()),
                None => {}
            }
        }
        out
    }

    extern crate std;

    #[test]
    fn splits_lines_and_marks_what_is_not_a_command() {
        assert_eq!(lines(b"S\r\nSI\r\n"), ["T:S", "T:SI"]);
        assert_eq!(lines(b"\r\n"), ["T:"]);
        // Not printable, a lone LF or CR: garbled, and the next line clean.
        assert_eq!(lines(b"S\x01\r\nS\r\n"), ["G", "T:S"]);
        assert_eq!(lines(b"S\nI\r\n"), ["G"]);
        assert_eq!(lines(b"S\rI\r\n"), ["G"]);
        assert_eq!(lines(b"\xC3\xA9\r\n"), ["G"]);
        // Too long.
        let mut long = [b'A'; MAX_LINE + 3];
        long[MAX_LINE + 1] = b'\r';
        long[MAX_LINE + 2] = b'\n';
        assert_eq!(lines(&long), ["G"]);
        let mut just = [b'A'; MAX_LINE + 2];
        just[MAX_LINE] = b'\r';
        just[MAX_LINE + 1] = b'\n';
        assert_eq!(lines(&just).len(), 1);
        assert!(lines(&just)[0].starts_with("T:AAAA"));
    }

    #[test]
    fn a_zero_byte_is_a_boundary() {
        // A half line, then a binary frame's delimiter: nothing; the
        // next command is whole.
        assert_eq!(lines(b"S\x00SI\r\n"), ["T:SI"]);
        assert_eq!(lines(b"\x05\x01\x02\x00S\r\n"), ["T:S"]);
        let mut s = LineSplitter::new();
        s.push(b'S');
        assert!(s.pending());
        s.push(0);
        assert!(!s.pending());
    }

    #[test]
    fn a_binary_frame_is_never_a_command() {
        let f = crate::Frame {
            seq: 0x0A0D,
            msg: crate::Message::Identify,
        };
        let mut b = [0u8; crate::MAX_ENCODED];
        let n = crate::encode(&f, &mut b).unwrap();
        let mut s = LineSplitter::new();
        for &x in &b[..n] {
            assert!(!matches!(s.push(x), Some(Line::Text(_))));
        }
    }
}

//! The bytes held while a configuration change is under way: whole
//! requests only. A request is a binary frame (up to its 0x00 delimiter)
//! or an MT-SICS line (text up to LF); one that does not fit in [`HELD`]
//! is dropped whole, and so is what of it comes later, so that no part of
//! it can join the request after it (a cut `S` before `SI` would make it
//! `SSI`, answered `ES`). Each request dropped is counted once.

/// Bytes held while a change is under way: a few requests (a SetConfig
/// frame is 20 bytes). A client that waits for each reply (the host's
/// link, the gateway, an MT-SICS client) sends none meanwhile; beyond this
/// they are dropped whole and counted with the dropped frames.
pub const HELD: usize = 64;

/// The held requests, and the state of the one being held or dropped.
#[derive(Debug, Clone, Default)]
pub struct Held {
    bytes: heapless::Vec<u8, HELD>,
    /// Where the request being held starts in `bytes`.
    start: usize,
    /// Whether every byte of that request so far is text (printable ASCII
    /// or CR): an LF ends it then, as a line; else only 0x00 does.
    text: bool,
    /// The request is being dropped up to its end.
    dropping: bool,
}

impl Held {
    /// Nothing held.
    pub const fn new() -> Held {
        Held {
            bytes: heapless::Vec::new(),
            start: 0,
            text: true,
            dropping: false,
        }
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Whether the rest of a dropped request is still to come (its bytes
    /// are to be dropped even once the change has ended).
    pub fn dropping(&self) -> bool {
        self.dropping
    }

    /// Forgets everything (a restart).
    pub fn clear(&mut self) {
        *self = Held::new();
    }

    /// The bytes held, taken (the request being dropped, if any, stays
    /// being dropped).
    pub fn take(&mut self) -> heapless::Vec<u8, HELD> {
        let held = core::mem::take(&mut self.bytes);
        self.start = 0;
        if !self.dropping {
            self.text = true;
        }
        held
    }

    /// Holds again the front of a replay that a change interrupted: whole
    /// requests, and perhaps the start of one (they were held before, so
    /// they fit), ahead of anything that comes next.
    pub fn restore(&mut self, bytes: &[u8]) {
        let (dropping, text) = (self.dropping, self.text);
        *self = Held::new();
        for &b in bytes {
            let _ = self.push(b);
        }
        if dropping {
            self.dropping = true;
            self.text = text;
        }
    }

    /// Whether `b` ends the request it belongs to.
    fn ends(&mut self, b: u8) -> bool {
        let end = b == 0 || (b == b'\n' && self.text);
        self.text = if end {
            true
        } else {
            self.text && (b == b'\r' || (0x20..0x7F).contains(&b))
        };
        end
    }

    /// Holds `b`, or drops it with its request; how many requests were
    /// dropped by it (0 or 1: counted when a dropped request ends).
    pub fn push(&mut self, b: u8) -> u32 {
        let end = self.ends(b);
        if self.dropping {
            self.dropping = !end;
            return u32::from(end);
        }
        if self.bytes.push(b).is_err() {
            // No room: the request is dropped, what of it was held too.
            self.bytes.truncate(self.start);
            self.dropping = !end;
            return u32::from(end);
        }
        if end {
            self.start = self.bytes.len();
        }
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hold(h: &mut Held, bytes: &[u8]) -> u32 {
        bytes.iter().map(|&b| h.push(b)).sum()
    }

    #[test]
    fn a_line_that_does_not_fit_is_dropped_whole() {
        let mut h = Held::new();
        // 15 lines of 4 bytes fill 60; the 16th fits; the 17th is cut.
        let mut dropped = 0;
        for _ in 0..17 {
            dropped += hold(&mut h, b"SI\r\n");
        }
        assert_eq!(dropped, 1);
        let held = h.take();
        assert_eq!(held.len(), 64);
        assert!(held.chunks(4).all(|c| c == b"SI\r\n"));
        // The next line is whole: nothing of the dropped one joins it.
        assert_eq!(hold(&mut h, b"S\r\n"), 0);
        assert_eq!(h.take().as_slice(), b"S\r\n");
    }

    #[test]
    fn a_frame_with_an_lf_inside_is_dropped_to_its_delimiter() {
        let mut h = Held::new();
        hold(&mut h, &[0x20; 60]);
        hold(&mut h, b"\r\n");
        // A frame: binary bytes, an LF among them, its 0x00 at the end.
        let frame = [0u8, 5, 1, 0x0A, 7, 3, 9, 0x0A, 2, 0];
        assert_eq!(hold(&mut h, &frame), 1);
        assert!(!h.dropping());
        // The line and the frame's leading delimiter (a request of none).
        assert_eq!(h.take().len(), 63);
    }

    #[test]
    fn a_restored_replay_keeps_its_place_and_the_drop_goes_on() {
        let mut h = Held::new();
        hold(&mut h, &[b'A'; 62]);
        hold(&mut h, b"\r\nSI");
        let held = h.take();
        h.restore(&held[32..]);
        assert!(h.dropping());
        assert_eq!(h.take().as_slice(), &held[32..]);
        assert_eq!(hold(&mut h, b"\r\n"), 1);
    }

    #[test]
    fn a_drop_goes_on_after_the_change_has_ended() {
        let mut h = Held::new();
        hold(&mut h, &[b'A'; 62]);
        hold(&mut h, b"\r\nSI");
        assert!(h.dropping(), "SI did not fit: dropped to its end");
        assert_eq!(h.take().len(), 64, "the whole line before it");
        // Its LF comes later: the end of the dropped request, counted.
        assert_eq!(hold(&mut h, b"\r\n"), 1);
        assert!(h.is_empty());
        assert_eq!(hold(&mut h, b"S\r\n"), 0);
        assert_eq!(h.take().as_slice(), b"S\r\n");
    }
}

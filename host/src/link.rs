//! The host's end of the wire: a serial port, the protocol decoder, and
//! request/reply pairing by sequence number.

use crate::error::{CliError, EXIT_OTHER};
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// A connection to an instrument.
pub struct Link {
    port: Box<dyn serialport::SerialPort>,
    dec: Decoder,
    seq: u16,
    /// Frames that arrived while waiting for a reply (stream readings).
    queued: VecDeque<Frame>,
}

fn io_error(what: &str, e: impl std::fmt::Display) -> CliError {
    CliError {
        kind: "io",
        message: format!("{what}: {e}"),
        code: EXIT_OTHER,
    }
}

impl Link {
    /// Opens the serial port at `path` (115200 8N1; a pty ignores the rate).
    pub fn open(path: &str) -> Result<Self, CliError> {
        let port = serialport::new(path, 115_200)
            .timeout(Duration::from_millis(20))
            .open()
            .map_err(|e| io_error(&format!("cannot open {path}"), e))?;
        Ok(Link {
            port,
            dec: Decoder::new(),
            seq: 0,
            queued: VecDeque::new(),
        })
    }

    /// Frames rejected by the decoder (garbage, CRC errors) so far.
    pub fn rejected(&self) -> u32 {
        self.dec.stats().rejected
    }

    fn send(&mut self, msg: Message) -> Result<u16, CliError> {
        self.seq = self.seq.wrapping_add(1);
        let mut buf = [0u8; MAX_ENCODED];
        let n = encode(&Frame { seq: self.seq, msg }, &mut buf)
            .map_err(|_| io_error("encode", "frame too large"))?;
        self.port
            .write_all(&buf[..n])
            .map_err(|e| io_error("write", e))?;
        Ok(self.seq)
    }

    /// The next frame from the device, or a clear error after `timeout`
    /// of silence (the device has gone away or does not answer).
    pub fn next_frame(&mut self, timeout: Duration) -> Result<Frame, CliError> {
        if let Some(f) = self.queued.pop_front() {
            return Ok(f);
        }
        let t0 = Instant::now();
        let mut buf = [0u8; 256];
        loop {
            match self.port.read(&mut buf) {
                Ok(0) => {}
                Ok(n) => {
                    for &b in &buf[..n] {
                        if let Some(Ok(f)) = self.dec.push(b) {
                            self.queued.push_back(f);
                        }
                    }
                    if let Some(f) = self.queued.pop_front() {
                        return Ok(f);
                    }
                }
                // A timeout, or a signal (Ctrl-C) arriving during the read:
                // the caller decides what happens next.
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(io_error("the device went away", e)),
            }
            if t0.elapsed() >= timeout {
                return Err(CliError {
                    kind: "timeout",
                    message: format!(
                        "no answer from the device within {:.1} s",
                        timeout.as_secs_f64()
                    ),
                    code: EXIT_OTHER,
                });
            }
        }
    }

    /// Sends a request and waits for its reply (stream readings arriving
    /// meanwhile are kept for [`Link::next_frame`]).
    pub fn request(&mut self, msg: Message, timeout: Duration) -> Result<Message, CliError> {
        let seq = self.send(msg)?;
        let t0 = Instant::now();
        let mut kept = VecDeque::new();
        loop {
            let left = timeout.checked_sub(t0.elapsed()).unwrap_or_default();
            let f = self.next_frame(left)?;
            let is_stream = matches!(f.msg, Message::Measurement(_) | Message::MeasurementRaw(..));
            if !is_stream && f.seq == seq {
                kept.extend(self.queued.drain(..));
                self.queued = kept;
                return Ok(f.msg);
            }
            if is_stream {
                kept.push_back(f);
            }
        }
    }
}

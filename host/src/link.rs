//! The host's end of the wire: a serial port, the protocol decoder, and
//! request/reply pairing that cannot mix replies: stale input drained on
//! open, a delimiter before every request (a stray byte on the line costs
//! nothing), a sequence number that starts anywhere (another process's
//! late replies do not match), every reply checked for the request's kind
//! and key, and one retry.

use crate::error::{CliError, EXIT_DEVICE, EXIT_INVALID, EXIT_OTHER};
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Timeout of a request and of silence on the stream.
pub const TIMEOUT: Duration = Duration::from_secs(1);

/// The baud rate the host opens ports at unless told otherwise (the
/// boards' default; a pty ignores it).
pub const DEFAULT_BAUD: u32 = 115_200;

/// The error for a reply that is not the answer hoped for: the device's
/// refusal (bad input when it refuses a value) or a confused reply.
pub fn reply_error(of: &str, m: Message) -> CliError {
    use elastica_proto::error_code;
    match m {
        Message::Error { code, .. } => {
            let why = error_code::by_code(code)
                .map_or_else(|| format!("error code {code}"), |c| c.meaning.to_string());
            CliError {
                kind: "device",
                message: format!("{of} refused by the instrument: {why}"),
                // The device refusing a value is bad input, as if the host
                // had refused it.
                code: if code == error_code::OUT_OF_RANGE {
                    EXIT_INVALID
                } else {
                    EXIT_OTHER
                },
            }
        }
        other => CliError {
            kind: "device",
            message: format!("unexpected reply to {of}: {other:?}"),
            code: EXIT_DEVICE,
        },
    }
}

/// Opens a serial port at `baud` 8N1 with a short read timeout, DTR
/// raised.
pub fn open_port(path: &str, baud: u32) -> Result<Box<dyn serialport::SerialPort>, CliError> {
    serialport::new(path, baud)
        .timeout(Duration::from_millis(20))
        .open()
        .map(ready)
        .map_err(|e| io_error(&format!("cannot open {path}"), e))
}

/// A port just opened, with DTR raised: a USB serial device (the Black
/// Pill's CDC-ACM port) sends nothing to a host that has not, and Windows
/// never raises it by itself (Linux and macOS do). A port without modem
/// lines (a pty) refuses, and that is no error.
fn ready(mut port: Box<dyn serialport::SerialPort>) -> Box<dyn serialport::SerialPort> {
    let _ = port.write_data_terminal_ready(true);
    port
}

/// What a link talks over: a serial port, or a gateway's HTTP relay
/// (`crate::gateway::wire`). Reads time out (`TimedOut`) after a short
/// wait rather than block.
pub trait Wire: Read + Write + Send {}

impl<T: Read + Write + Send + ?Sized> Wire for T {}

/// A connection to an instrument.
pub struct Link {
    port: Box<dyn Wire>,
    dec: Decoder,
    seq: u16,
    /// Frames that arrived while waiting for a reply (stream readings).
    queued: VecDeque<Frame>,
    /// The protocol version of an intact frame of another version, if one
    /// arrived (the device speaks it): said when no answer comes.
    foreign_version: Option<u8>,
}

fn io_error(what: &str, e: impl std::fmt::Display) -> CliError {
    CliError {
        kind: "io",
        message: format!("{what}: {e}"),
        code: EXIT_DEVICE,
    }
}

/// A sequence number no other process is likely to be using: from the
/// clock and the process id.
fn first_seq() -> u16 {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let x = (t ^ std::process::id().rotate_left(16)).wrapping_mul(0x9E37_79B9);
    (x >> 16) as u16
}

impl Link {
    /// Opens the serial port at `path` at [`DEFAULT_BAUD`].
    pub fn open(path: &str) -> Result<Self, CliError> {
        Link::open_at(path, DEFAULT_BAUD)
    }

    /// Opens the serial port at `path` at `baud` 8N1 (a pty ignores the
    /// rate); when a gateway (`elastica serve`) holds that port, the link
    /// goes through the gateway instead, which says so on stderr.
    pub fn open_at(path: &str, baud: u32) -> Result<Self, CliError> {
        if let Some(url) = crate::gateway::registry::holding(path) {
            eprintln!("note: {path} is held by a gateway: through {url}");
            return Ok(Link::over(Box::new(crate::gateway::wire::HttpWire::new(
                &url,
            ))));
        }
        Link::open_direct(path, baud)
    }

    /// Opens the serial port at `path` at `baud` itself, never through a
    /// gateway: what the gateway does (also when it reopens the port).
    pub fn open_direct(path: &str, baud: u32) -> Result<Self, CliError> {
        let port = open_port(path, baud)?;
        let mut link = Link::over(Box::new(port));
        link.drain();
        Ok(link)
    }

    /// The link a command's port arguments name: through the gateway of
    /// `--via`, else the port (or the gateway holding it).
    pub fn for_args(p: &crate::cli::PortArgs) -> Result<Self, CliError> {
        match &p.via {
            Some(url) => Ok(Link::over(Box::new(crate::gateway::wire::HttpWire::new(
                url,
            )))),
            None => Link::open_at(&p.port, p.baud),
        }
    }

    /// A link over `wire`.
    pub fn over(wire: Box<dyn Wire>) -> Self {
        Link {
            port: wire,
            dec: Decoder::new(),
            seq: first_seq(),
            queued: VecDeque::new(),
            foreign_version: None,
        }
    }

    /// Discards what is waiting on the line (replies to another process,
    /// a stream left running), until it has been quiet for 20 ms or for
    /// at most 200 ms.
    fn drain(&mut self) {
        let t0 = Instant::now();
        let mut buf = [0u8; 256];
        while t0.elapsed() < Duration::from_millis(200) {
            match self.port.read(&mut buf) {
                Ok(n) if n > 0 => continue,
                _ => break,
            }
        }
        self.dec = Decoder::new();
    }

    /// Frames rejected by the decoder (garbage, CRC errors) so far.
    pub fn rejected(&self) -> u32 {
        self.dec.stats().rejected
    }

    fn send(&mut self, msg: Message) -> Result<u16, CliError> {
        // A delimiter first: whatever stray bytes the line holds end there
        // instead of spoiling this frame.
        let mut buf = [0u8; MAX_ENCODED + 1];
        let mut n;
        // A frame that holds CR LF would make the device's MT-SICS side
        // answer `ET` (it cannot tell such a frame from a garbled line):
        // another sequence number changes the CRC, and almost always that.
        let mut tries = 0;
        loop {
            self.seq = self.seq.wrapping_add(1);
            n = encode(&Frame { seq: self.seq, msg }, &mut buf[1..])
                .map_err(|_| io_error("encode", "frame too large"))?;
            tries += 1;
            if tries >= 16 || !buf[..n + 1].windows(2).any(|w| w == b"\r\n") {
                break;
            }
        }
        self.port
            .write_all(&buf[..n + 1])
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
                        match self.dec.push(b) {
                            Some(Ok(f)) => self.queued.push_back(f),
                            Some(Err(elastica_proto::FrameError::Version { version, .. })) => {
                                self.foreign_version = Some(version);
                            }
                            _ => {}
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
                let message = match self.foreign_version {
                    Some(v) => format!(
                        "the device speaks protocol version {v} and this host version {}: \
                         update the firmware or the host so that both speak the same",
                        elastica_proto::VERSION
                    ),
                    None => format!(
                        "no answer from the device within {:.1} s",
                        timeout.as_secs_f64()
                    ),
                };
                return Err(CliError {
                    kind: "timeout",
                    message,
                    code: EXIT_DEVICE,
                });
            }
        }
    }

    /// Sends a request and waits for its reply: a frame of the request's
    /// sequence number that answers it (`Message::answers`: its kind, its
    /// key); anything else but stream readings is a stale reply and is
    /// dropped. Without an answer within `timeout` the request is sent
    /// once more. Stream readings arriving meanwhile are kept for
    /// [`Link::next_frame`].
    pub fn request(&mut self, msg: Message, timeout: Duration) -> Result<Message, CliError> {
        match self.request_once(msg, timeout) {
            Err(e) if e.kind == "timeout" => self.request_once(msg, timeout),
            r => r,
        }
    }

    fn request_once(&mut self, msg: Message, timeout: Duration) -> Result<Message, CliError> {
        let seq = self.send(msg)?;
        let t0 = Instant::now();
        let mut kept = VecDeque::new();
        let result = loop {
            let left = timeout.checked_sub(t0.elapsed()).unwrap_or_default();
            let f = match self.next_frame(left) {
                Ok(f) => f,
                Err(e) => break Err(e),
            };
            let is_stream = matches!(
                f.msg,
                Message::Measurement(_) | Message::MeasurementRaw(..) | Message::Guidance(_)
            );
            if is_stream {
                kept.push_back(f);
            } else if f.seq == seq && f.msg.answers(&msg) {
                break Ok(f.msg);
            }
        };
        kept.extend(self.queued.drain(..));
        self.queued = kept;
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serialport::{ClearBuffer, DataBits, FlowControl, Parity, SerialPort, StopBits};
    use std::sync::{Arc, Mutex};

    /// A port that records the modem lines it is asked to set.
    #[derive(Clone, Default)]
    struct Lines(Arc<Mutex<Vec<(&'static str, bool)>>>);

    impl Read for Lines {
        fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
            Err(std::io::ErrorKind::TimedOut.into())
        }
    }

    impl Write for Lines {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl SerialPort for Lines {
        fn name(&self) -> Option<String> {
            None
        }
        fn baud_rate(&self) -> serialport::Result<u32> {
            Ok(115_200)
        }
        fn data_bits(&self) -> serialport::Result<DataBits> {
            Ok(DataBits::Eight)
        }
        fn flow_control(&self) -> serialport::Result<FlowControl> {
            Ok(FlowControl::None)
        }
        fn parity(&self) -> serialport::Result<Parity> {
            Ok(Parity::None)
        }
        fn stop_bits(&self) -> serialport::Result<StopBits> {
            Ok(StopBits::One)
        }
        fn timeout(&self) -> Duration {
            Duration::ZERO
        }
        fn set_baud_rate(&mut self, _: u32) -> serialport::Result<()> {
            Ok(())
        }
        fn set_data_bits(&mut self, _: DataBits) -> serialport::Result<()> {
            Ok(())
        }
        fn set_flow_control(&mut self, _: FlowControl) -> serialport::Result<()> {
            Ok(())
        }
        fn set_parity(&mut self, _: Parity) -> serialport::Result<()> {
            Ok(())
        }
        fn set_stop_bits(&mut self, _: StopBits) -> serialport::Result<()> {
            Ok(())
        }
        fn set_timeout(&mut self, _: Duration) -> serialport::Result<()> {
            Ok(())
        }
        fn write_request_to_send(&mut self, on: bool) -> serialport::Result<()> {
            self.0.lock().unwrap().push(("rts", on));
            Ok(())
        }
        fn write_data_terminal_ready(&mut self, on: bool) -> serialport::Result<()> {
            self.0.lock().unwrap().push(("dtr", on));
            Ok(())
        }
        fn read_clear_to_send(&mut self) -> serialport::Result<bool> {
            Ok(false)
        }
        fn read_data_set_ready(&mut self) -> serialport::Result<bool> {
            Ok(false)
        }
        fn read_ring_indicator(&mut self) -> serialport::Result<bool> {
            Ok(false)
        }
        fn read_carrier_detect(&mut self) -> serialport::Result<bool> {
            Ok(false)
        }
        fn bytes_to_read(&self) -> serialport::Result<u32> {
            Ok(0)
        }
        fn bytes_to_write(&self) -> serialport::Result<u32> {
            Ok(0)
        }
        fn clear(&self, _: ClearBuffer) -> serialport::Result<()> {
            Ok(())
        }
        fn try_clone(&self) -> serialport::Result<Box<dyn SerialPort>> {
            Ok(Box::new(self.clone()))
        }
        fn set_break(&self) -> serialport::Result<()> {
            Ok(())
        }
        fn clear_break(&self) -> serialport::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_port_is_opened_with_dtr_raised() {
        let lines = Lines::default();
        let _port = ready(Box::new(lines.clone()));
        assert_eq!(*lines.0.lock().unwrap(), [("dtr", true)]);
    }
}

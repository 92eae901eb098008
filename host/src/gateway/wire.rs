//! The client's end of a gateway: a [`Wire`](crate::link::Wire) that
//! carries the binary protocol's frames over HTTP, so that every command
//! built on `Link` works through a gateway unchanged. Each frame written
//! is POSTed to `/api/frame` and the reply frame read back; a
//! `StreamStart` also subscribes to `/api/frames` (Server-Sent Events of
//! the instrument's readings as frames), until a `StreamStop`.

use elastica_proto::{Decoder, Message};
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Bytes from the gateway, waiting to be read.
type Inbound = Arc<(Mutex<VecDeque<u8>>, Condvar)>;

/// A wire to a gateway at a base URL (`http://127.0.0.1:8421`).
pub struct HttpWire {
    base: String,
    agent: ureq::Agent,
    inbound: Inbound,
    /// The bytes written since the last whole frame.
    out: Vec<u8>,
    /// Whether the readings' subscription is to run.
    streaming: Arc<AtomicBool>,
}

impl HttpWire {
    /// A wire to the gateway at `base`.
    pub fn new(base: &str) -> HttpWire {
        HttpWire {
            base: base.trim_end_matches('/').to_string(),
            agent: ureq::AgentBuilder::new()
                .timeout_connect(Duration::from_secs(2))
                .build(),
            inbound: Arc::new((Mutex::new(VecDeque::new()), Condvar::new())),
            out: Vec::new(),
            streaming: Arc::new(AtomicBool::new(false)),
        }
    }

    fn push(inbound: &Inbound, bytes: &[u8]) {
        let (q, cv) = &**inbound;
        if let Ok(mut q) = q.lock() {
            q.extend(bytes);
            cv.notify_all();
        }
    }

    /// One whole frame (with its delimiters): POSTed, its reply queued.
    fn relay(&mut self, frame: &[u8]) -> std::io::Result<()> {
        let msg = {
            let mut d = Decoder::new();
            frame
                .iter()
                .find_map(|&b| d.push(b))
                .and_then(Result::ok)
                .map(|f| f.msg)
        };
        match msg {
            Some(Message::StreamStart { raw, .. }) => self.subscribe(raw),
            Some(Message::StreamStop) => self.streaming.store(false, Ordering::SeqCst),
            _ => {}
        }
        let reply = self
            .agent
            .post(&format!("{}/api/frame", self.base))
            .set("content-type", "application/octet-stream")
            .send_bytes(frame)
            .map_err(|e| std::io::Error::other(format!("the gateway: {e}")))?;
        let mut body = Vec::new();
        reply.into_reader().take(4096).read_to_end(&mut body)?;
        HttpWire::push(&self.inbound, &body);
        Ok(())
    }

    /// Starts the readings' subscription (once), with the raw values
    /// when `raw`.
    fn subscribe(&mut self, raw: bool) {
        if self.streaming.swap(true, Ordering::SeqCst) {
            return;
        }
        let (url, agent, inbound, on) = (
            format!(
                "{}/api/frames{}",
                self.base,
                if raw { "?raw=1" } else { "" }
            ),
            self.agent.clone(),
            self.inbound.clone(),
            self.streaming.clone(),
        );
        std::thread::spawn(move || {
            let Ok(r) = agent.get(&url).call() else {
                on.store(false, Ordering::SeqCst);
                return;
            };
            let reader = std::io::BufReader::new(r.into_reader());
            for line in std::io::BufRead::lines(reader) {
                if !on.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(line) = line else { break };
                if let Some(hex) = line.strip_prefix("data: ") {
                    if let Some(bytes) = from_hex(hex.trim()) {
                        HttpWire::push(&inbound, &bytes);
                    }
                }
            }
        });
    }
}

/// Bytes from lower-case hexadecimal (`None` for anything else).
pub fn from_hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect()
}

/// Bytes as lower-case hexadecimal.
pub fn to_hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

impl Write for HttpWire {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.extend_from_slice(buf);
        // Every whole frame (bytes up to a 0 after some content) goes now.
        while let Some(end) = self
            .out
            .iter()
            .enumerate()
            .position(|(i, &b)| b == 0 && self.out[..i].iter().any(|&x| x != 0))
        {
            let frame: Vec<u8> = self.out.drain(..=end).collect();
            self.relay(&frame)?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Read for HttpWire {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let (q, cv) = &*self.inbound;
        let q = q.lock().map_err(|_| std::io::Error::other("poisoned"))?;
        let (mut q, _) = cv
            .wait_timeout_while(q, Duration::from_millis(20), |q| q.is_empty())
            .map_err(|_| std::io::Error::other("poisoned"))?;
        if q.is_empty() {
            return Err(std::io::ErrorKind::TimedOut.into());
        }
        let n = buf.len().min(q.len());
        for (slot, b) in buf.iter_mut().zip(q.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips_and_refuses_what_is_not() {
        let b = [0u8, 1, 0xAB, 0xFF];
        assert_eq!(to_hex(&b), "0001abff");
        assert_eq!(from_hex("0001abff").unwrap(), b);
        assert_eq!(from_hex("0"), None);
        assert_eq!(from_hex("zz"), None);
        assert_eq!(from_hex("é1"), None);
    }
}

//! The client's end of a gateway: a [`Wire`](crate::link::Wire) that
//! carries the binary protocol's frames over HTTP, so that every command
//! built on `Link` works through a gateway unchanged. Each frame written
//! is POSTed to `/api/frame` and the reply frame read back; a
//! `StreamStart` also subscribes to `/api/frames` (Server-Sent Events of
//! the instrument's readings as frames), until a `StreamStop`.
//!
//! Every request carries this wire's client id (`X-Elastica-Client`: a
//! configuration change is one client's from ConfigBegin to ConfigCommit),
//! the relay's secret from the gateway's registry entry when this user can
//! read it, and `ELASTICA_TOKEN` as a bearer token when set (a gateway's
//! `--listen` address). Every exchange has a deadline: a gateway that
//! stops answering is an error, never a wait for ever; so is a gateway
//! that says it has lost the instrument.

use elastica_proto::{Decoder, Message};
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Bytes from the gateway waiting to be read, and why no more will come
/// (the gateway's word, or its silence), once so.
type Inbound = Arc<(Mutex<(VecDeque<u8>, Option<String>)>, Condvar)>;

/// The longest a relayed request waits for its reply: the gateway's own
/// deadline for the instrument, and some.
pub const REPLY_DEADLINE: Duration = Duration::from_secs(12);

/// The longest the live stream may be silent: three of the gateway's
/// keep-alives.
pub const STREAM_SILENCE: Duration = Duration::from_secs(15);

/// The header with a client's id.
pub const CLIENT_HEADER: &str = "x-elastica-client";

/// The header with the relay's secret.
pub const SECRET_HEADER: &str = "x-elastica-secret";

/// A wire to a gateway at a base URL (`http://127.0.0.1:8421`).
pub struct HttpWire {
    base: String,
    agent: ureq::Agent,
    /// The headers every request carries: the client id, the secret, the
    /// token.
    headers: Vec<(&'static str, String)>,
    inbound: Inbound,
    /// The bytes written since the last whole frame.
    out: Vec<u8>,
    /// Whether the readings' subscription is to run.
    streaming: Arc<AtomicBool>,
}

impl HttpWire {
    /// A wire to the gateway at `base`.
    pub fn new(base: &str) -> HttpWire {
        let base = base.trim_end_matches('/').to_string();
        let mut id = [0u8; 8];
        let _ = std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut id));
        let mut headers = vec![(CLIENT_HEADER, to_hex(&id))];
        if let Some(s) = super::registry::secret_for(&base) {
            headers.push((SECRET_HEADER, s));
        }
        if let Some(t) = std::env::var("ELASTICA_TOKEN")
            .ok()
            .filter(|t| !t.is_empty())
        {
            headers.push(("authorization", format!("Bearer {}", t.trim())));
        }
        HttpWire {
            base,
            // A connection per request (none kept idle for the gateway to
            // close under it), each with its deadline.
            agent: ureq::AgentBuilder::new()
                .timeout_connect(Duration::from_secs(2))
                .max_idle_connections(0)
                .build(),
            headers,
            inbound: Arc::new((Mutex::new((VecDeque::new(), None)), Condvar::new())),
            out: Vec::new(),
            streaming: Arc::new(AtomicBool::new(false)),
        }
    }

    fn push(inbound: &Inbound, bytes: &[u8]) {
        let (q, cv) = &**inbound;
        if let Ok(mut q) = q.lock() {
            q.0.extend(bytes);
            cv.notify_all();
        }
    }

    /// No more will come, for this reason (the first one said stays).
    fn fail(inbound: &Inbound, why: String) {
        let (q, cv) = &**inbound;
        if let Ok(mut q) = q.lock() {
            q.1.get_or_insert(why);
            cv.notify_all();
        }
    }

    /// A request to `url` with this wire's headers.
    fn with_headers(&self, r: ureq::Request) -> ureq::Request {
        self.headers.iter().fold(r, |r, (k, v)| r.set(k, v))
    }

    /// The sentence for a failed exchange with the gateway: its own
    /// refusal when it gave one.
    fn failed(&self, e: ureq::Error) -> std::io::Error {
        let why = match e {
            ureq::Error::Status(code, r) => {
                let v: Option<serde_json::Value> = r.into_json().ok();
                let msg = v
                    .as_ref()
                    .and_then(|v| v["error"]["message"].as_str())
                    .map_or_else(|| format!("HTTP {code}"), String::from);
                format!("the gateway at {} refused: {msg}", self.base)
            }
            ureq::Error::Transport(t) => format!(
                "the gateway at {} did not answer within {} s: {t}",
                self.base,
                REPLY_DEADLINE.as_secs()
            ),
        };
        std::io::Error::other(why)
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
        let req = self
            .agent
            .post(&format!("{}/api/frame", self.base))
            .timeout(REPLY_DEADLINE)
            .set("content-type", "application/octet-stream");
        let reply = self
            .with_headers(req)
            .send_bytes(frame)
            .map_err(|e| self.failed(e))?;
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
        let url = format!(
            "{}/api/frames{}",
            self.base,
            if raw { "?raw=1" } else { "" }
        );
        // Its own agent: a read may wait for the stream's keep-alive.
        let agent = ureq::AgentBuilder::new()
            .timeout_connect(Duration::from_secs(2))
            .timeout_read(STREAM_SILENCE)
            .build();
        let req = self.with_headers(agent.get(&url));
        let (inbound, on, base) = (
            self.inbound.clone(),
            self.streaming.clone(),
            self.base.clone(),
        );
        std::thread::spawn(move || {
            let r = match req.call() {
                Ok(r) => r,
                Err(e) => {
                    on.store(false, Ordering::SeqCst);
                    HttpWire::fail(
                        &inbound,
                        format!("the gateway at {base} gives no stream: {e}"),
                    );
                    return;
                }
            };
            let reader = std::io::BufReader::new(r.into_reader());
            let mut event = String::new();
            for line in std::io::BufRead::lines(reader) {
                if !on.load(Ordering::SeqCst) {
                    return;
                }
                let line = match line {
                    Ok(l) => l,
                    Err(e) => {
                        HttpWire::fail(&inbound, format!("the gateway at {base} went silent: {e}"));
                        return;
                    }
                };
                if let Some(e) = line.strip_prefix("event: ") {
                    event = e.trim().to_string();
                } else if let Some(data) = line.strip_prefix("data: ") {
                    if event == "lost" || event == "lagged" {
                        HttpWire::fail(&inbound, data.trim().to_string());
                        return;
                    }
                    if let Some(bytes) = from_hex(data.trim()) {
                        HttpWire::push(&inbound, &bytes);
                    }
                } else if line.is_empty() {
                    event.clear();
                }
            }
            if on.load(Ordering::SeqCst) {
                HttpWire::fail(&inbound, format!("the gateway at {base} ended the stream"));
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
            .wait_timeout_while(q, Duration::from_millis(20), |q| {
                q.0.is_empty() && q.1.is_none()
            })
            .map_err(|_| std::io::Error::other("poisoned"))?;
        if q.0.is_empty() {
            return Err(match &q.1 {
                Some(why) => std::io::Error::other(why.clone()),
                None => std::io::ErrorKind::TimedOut.into(),
            });
        }
        let n = buf.len().min(q.0.len());
        for (slot, b) in buf.iter_mut().zip(q.0.drain(..n)) {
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

//! The one holder of the serial port: a thread that owns the `Link`,
//! keeps the latest reading, hands every reading to the subscribers, and
//! runs the requests of every client one at a time (so replies cannot
//! mix).
//!
//! It tells the truth about the instrument: a reading is current only
//! while it is fresh ([`Instrument::fresh_ms`], on the gateway's
//! [`Clock`]); a link that fails or a stream that stops is said at once
//! ([`Event::Lost`]); the port is reopened when the instrument comes back
//! (the same path, or a symlink now pointing elsewhere) and the stream
//! restarted after a Reset; the settings every interface shows by (the
//! display unit, gravity, d, Max, the scale) are read again after every
//! change that passes through it and on every reconnection; and a
//! configuration change belongs to one client from ConfigBegin to
//! ConfigCommit.

use super::clock::Clock;
use crate::error::{CliError, EXIT_DEVICE};
use crate::link::{Link, TIMEOUT};
use crate::units::Shown;
use elastica_proto::{Guidance, Measurement, Message, error_code};
use std::sync::Mutex;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Who asks: a client's id (`X-Elastica-Client`), or none (the
/// gateway's own JSON API and MT-SICS).
pub type Client = Option<u64>;

/// A request, who asks, and where its reply goes.
type Job = (Client, Message, mpsc::Sender<Result<Message, CliError>>);

/// How long an open configuration change stays one client's without a
/// request of its (ms, gateway clock): then another client may open one.
pub const CHANGE_EXPIRY_MS: u64 = 10_000;

/// The longest a client waits for its request to be run and answered.
pub const REQUEST_DEADLINE: Duration = Duration::from_secs(10);

/// Events a subscriber may fall behind by (about three and a half minutes
/// of readings and guidance at 20 a second) before it is told it lagged
/// and its stream ends.
pub const EVENTS: usize = 8192;

/// The freshness rule: a reading is current for at most two stream
/// periods or 250 ms, whichever is longer (ms).
pub fn fresh_ms(rate_hz: u16) -> u64 {
    (2000 / u64::from(rate_hz.max(1))).max(250)
}

/// What the instrument is, as every interface shows its weights.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// How weights are shown (the instrument's display unit and interval).
    pub shown: Shown,
    /// Its capacity Max (N).
    pub capacity_n: f64,
    /// Its serial number.
    pub device_id: u64,
    /// Its firmware version.
    pub firmware: [u8; 3],
    /// Its scale (the rod and sleeve of its configuration), for drawing.
    pub scale: Option<elastica_core::Scale>,
}

impl Settings {
    /// Read from the instrument.
    fn read(link: &mut Link) -> Result<Settings, CliError> {
        let shown = crate::units::device_shown(link, None)?;
        let capacity_n = match link.request(
            Message::GetConfig {
                key: elastica_proto::config_key::CAPACITY_N,
            },
            TIMEOUT,
        )? {
            Message::ConfigValue { value, .. } => value,
            _ => f64::NAN,
        };
        let c = crate::commands::config::read_config(link)?;
        let scale =
            elastica_core::Scale::new(c.alpha_rad, c.p1_n, c.b_nm2, c.lbar_m, c.l_star_m).ok();
        let (device_id, firmware) = match link.request(Message::Identify, TIMEOUT)? {
            Message::IdentifyReply {
                device_id,
                firmware,
                ..
            } => (device_id, firmware),
            m => return Err(crate::link::reply_error("identify", m)),
        };
        Ok(Settings {
            shown,
            capacity_n,
            device_id,
            firmware,
            scale,
        })
    }
}

/// What the subscribers hear.
#[derive(Debug, Clone)]
pub enum Event {
    /// A reading or guidance, with its sequence number.
    Frame(u16, Message),
    /// The instrument is lost (why): no reading is current from now on.
    Lost(String),
    /// Readings are fresh again after a loss.
    Back,
}

/// The latest reading: when it came (gateway clock, ms).
#[derive(Debug, Clone, Copy)]
struct Received {
    seq: u16,
    m: Measurement,
    at_ms: u64,
}

/// An open configuration change: whose, and its last request (ms).
#[derive(Debug, Clone, Copy)]
struct Change {
    client: Client,
    at_ms: u64,
}

/// What the link thread and the clients share.
#[derive(Debug)]
struct State {
    reading: Option<Received>,
    guidance: Option<Guidance>,
    settings: Settings,
    /// The link is gone: why.
    lost: Option<String>,
    /// A loss (or staleness) has been said and no fresh reading since.
    said_lost: bool,
    change: Option<Change>,
}

/// The instrument as the gateway's clients share it.
pub struct Instrument {
    state: Mutex<State>,
    /// Every reading and guidance as it comes, and the losses.
    pub events: tokio::sync::broadcast::Sender<Event>,
    jobs: Mutex<mpsc::Sender<Job>>,
    clock: Clock,
    /// The freshness limit (ms): [`fresh_ms`] of the stream's rate.
    pub fresh_ms: u64,
}

/// The error of a request or reading while the instrument is lost.
pub fn lost(why: &str) -> CliError {
    CliError {
        kind: "instrument_lost",
        message: format!(
            "the gateway has lost the instrument ({why}); it reopens the port when the instrument is back"
        ),
        code: EXIT_DEVICE,
    }
}

impl Instrument {
    /// Opens the port at `path` (`baud`), reads the instrument's settings,
    /// starts its stream at `rate_hz` and the thread that owns the link
    /// from then on; time by `clock`.
    pub fn start(
        path: &str,
        baud: u32,
        rate_hz: u16,
        clock: Clock,
    ) -> Result<std::sync::Arc<Instrument>, CliError> {
        let mut link = Link::open_direct(path, baud)?;
        let settings = start_stream(&mut link, rate_hz)?;
        let (tx, rx) = mpsc::channel::<Job>();
        let (events, _) = tokio::sync::broadcast::channel(EVENTS);
        let inst = std::sync::Arc::new(Instrument {
            state: Mutex::new(State {
                reading: None,
                guidance: None,
                settings,
                lost: None,
                said_lost: false,
                change: None,
            }),
            events,
            jobs: Mutex::new(tx),
            clock,
            fresh_ms: fresh_ms(rate_hz),
        });
        let shared = inst.clone();
        let holder = Holder {
            path: path.to_string(),
            baud,
            rate_hz,
            link: Some(link),
            restart: false,
            retry_at: Instant::now(),
        };
        std::thread::spawn(move || holder.serve(&shared, &rx));
        Ok(inst)
    }

    /// Runs one request on the instrument and gives its reply (in turn
    /// with every other client's); the gateway's own.
    pub fn request(&self, msg: Message) -> Result<Message, CliError> {
        self.request_from(None, msg)
    }

    /// Runs one request of `client` on the instrument and gives its reply,
    /// within [`REQUEST_DEADLINE`].
    pub fn request_from(&self, client: Client, msg: Message) -> Result<Message, CliError> {
        let (tx, rx) = mpsc::channel();
        let sent = self
            .jobs
            .lock()
            .map(|j| j.send((client, msg, tx)).is_ok())
            .unwrap_or(false);
        if !sent {
            return Err(lost("its link thread has ended"));
        }
        rx.recv_timeout(REQUEST_DEADLINE).map_err(|_| CliError {
            kind: "timeout",
            message: format!(
                "the instrument did not answer through the gateway within {} s",
                REQUEST_DEADLINE.as_secs()
            ),
            code: EXIT_DEVICE,
        })?
    }

    /// The current reading with its sequence number: only while it is
    /// fresh; else why not (`instrument_lost`, or `starting` before the
    /// first).
    pub fn current(&self) -> Result<(u16, Measurement), CliError> {
        let now = self.clock.now_ms();
        let s = self
            .state
            .lock()
            .map_err(|_| lost("its state is poisoned"))?;
        if let Some(why) = &s.lost {
            return Err(lost(why));
        }
        let Some(r) = s.reading else {
            return Err(CliError {
                kind: "starting",
                message: "no reading yet".into(),
                code: EXIT_DEVICE,
            });
        };
        let age = now.saturating_sub(r.at_ms);
        if age > self.fresh_ms {
            return Err(lost(&format!(
                "no reading for {age} ms, where a current one is at most {} ms old",
                self.fresh_ms
            )));
        }
        Ok((r.seq, r.m))
    }

    /// Says `what` to a test driving the gateway's clock
    /// ([`Clock::tap`]).
    pub fn tap(&self, what: &str) {
        self.clock.tap(what);
    }

    /// The latest guidance (while a reading is current).
    pub fn guidance(&self) -> Option<Guidance> {
        self.current().ok()?;
        self.state.lock().ok()?.guidance
    }

    /// The instrument's settings as last read.
    pub fn settings(&self) -> Settings {
        self.with_state(|s| s.settings)
    }

    fn with_state<R>(&self, f: impl FnOnce(&mut State) -> R) -> R {
        match self.state.lock() {
            Ok(mut s) => f(&mut s),
            Err(p) => f(&mut p.into_inner()),
        }
    }

    /// Says `event` to every subscriber.
    fn say(&self, event: Event) {
        let _ = self.events.send(event);
    }

    /// A frame from the instrument.
    fn on_frame(&self, seq: u16, msg: Message) {
        let now = self.clock.now_ms();
        // A reading after a loss is the instrument back.
        let back = match msg {
            Message::Measurement(m) | Message::MeasurementRaw(m, _) => self.with_state(|s| {
                s.reading = Some(Received { seq, m, at_ms: now });
                std::mem::take(&mut s.said_lost)
            }),
            Message::Guidance(g) => {
                self.with_state(|s| s.guidance = Some(g));
                false
            }
            _ => return,
        };
        if back {
            self.say(Event::Back);
        }
        self.say(Event::Frame(seq, msg));
    }

    /// The link is gone (why).
    fn on_lost(&self, why: &str) {
        self.with_state(|s| {
            s.lost = Some(why.to_string());
            s.said_lost = true;
            s.change = None;
        });
        self.say(Event::Lost(lost(why).message));
    }

    /// Whether the latest reading is stale: said once when it becomes so.
    fn check_stale(&self) -> bool {
        let Err(e) = self.current() else {
            return false;
        };
        if e.kind != "instrument_lost" {
            return false;
        }
        let newly = self.with_state(|s| !std::mem::replace(&mut s.said_lost, true));
        if newly {
            self.say(Event::Lost(e.message));
        }
        true
    }

    /// Whether `client` may send `msg` now: another client's open change
    /// refuses every change of the configuration (error 7, nothing sent).
    fn admit(&self, client: Client, msg: &Message) -> Option<Message> {
        let changes = matches!(
            msg,
            Message::ConfigBegin
                | Message::ConfigStage { .. }
                | Message::ConfigCommit { .. }
                | Message::SetConfig { .. }
                | Message::WriteCalibration(_)
        );
        if !changes {
            return None;
        }
        let now = self.clock.now_ms();
        self.with_state(|s| {
            if s.change
                .is_some_and(|c| now.saturating_sub(c.at_ms) > CHANGE_EXPIRY_MS)
            {
                s.change = None;
            }
            if s.change.is_some_and(|c| c.client != client) {
                return Some(Message::Error {
                    of: msg.kind(),
                    code: error_code::OTHER_CLIENT,
                });
            }
            match msg {
                Message::ConfigBegin => s.change = Some(Change { client, at_ms: now }),
                Message::ConfigCommit { .. } => s.change = None,
                _ => {
                    if let Some(c) = s.change.as_mut() {
                        c.at_ms = now;
                    }
                }
            }
            None
        })
    }
}

/// Reads the settings and starts the stream (raw too: a client that
/// calibrates needs the encoders' codes; guidance too).
fn start_stream(link: &mut Link, rate_hz: u16) -> Result<Settings, CliError> {
    let settings = Settings::read(link)?;
    match link.request(
        Message::StreamStart {
            rate_hz,
            raw: true,
            guidance: true,
        },
        TIMEOUT,
    )? {
        Message::Ack { .. } => Ok(settings),
        m => Err(crate::link::reply_error("stream start", m)),
    }
}

/// The link thread's own state: the port, and when to try it again.
struct Holder {
    path: String,
    baud: u32,
    rate_hz: u16,
    /// The link (none while the port is gone).
    link: Option<Link>,
    /// The stream is to be started again (after a Reset, or a stale one).
    restart: bool,
    /// When to reopen or restart next (wall clock: a retry's cadence).
    retry_at: Instant,
}

/// How often the gateway tries the port again while it is gone, or the
/// stream while it is stale.
const RETRY: Duration = Duration::from_millis(250);

impl Holder {
    /// Requests in turn, readings as they come, the port reopened and the
    /// stream restarted as needed; until the gateway ends.
    fn serve(mut self, inst: &Instrument, jobs: &mpsc::Receiver<Job>) {
        loop {
            loop {
                match jobs.try_recv() {
                    Ok(job) => self.run(inst, job),
                    Err(mpsc::TryRecvError::Empty) => break,
                    Err(mpsc::TryRecvError::Disconnected) => return,
                }
            }
            if (self.link.is_none() || self.restart) && Instant::now() >= self.retry_at {
                self.reconnect(inst);
            }
            match self.link.as_mut() {
                // Waiting for the port to come back: the retry's pace.
                None => std::thread::sleep(Duration::from_millis(20)),
                Some(l) => match l.next_frame(Duration::from_millis(20)) {
                    Ok(f) => inst.on_frame(f.seq, f.msg),
                    Err(e) if e.kind == "timeout" => {}
                    Err(e) => self.lose(inst, &e.message),
                },
            }
            if inst.check_stale() && !self.restart {
                self.restart = true;
                self.retry_at = Instant::now() + RETRY;
            }
        }
    }

    fn lose(&mut self, inst: &Instrument, why: &str) {
        // Closed, so that the port can be handed to a new device.
        self.link = None;
        self.restart = false;
        self.retry_at = Instant::now() + RETRY;
        inst.on_lost(why);
    }

    /// Opens the port again (when gone) and starts the stream.
    fn reconnect(&mut self, inst: &Instrument) {
        self.retry_at = Instant::now() + RETRY;
        let mut link = match self.link.take() {
            Some(l) => l,
            None => match Link::open_direct(&self.path, self.baud) {
                Ok(l) => l,
                Err(_) => return,
            },
        };
        match start_stream(&mut link, self.rate_hz) {
            Ok(settings) => {
                inst.with_state(|s| {
                    s.settings = settings;
                    s.lost = None;
                });
                self.restart = false;
                self.link = Some(link);
            }
            // A device that does not answer (stopped, restarting): kept,
            // and asked again.
            Err(e) if e.kind == "timeout" => self.link = Some(link),
            // Not an instrument, or the port failed: closed, tried again.
            Err(_) => {}
        }
    }

    /// Runs one client's request, if the instrument is there and no other
    /// client's change is open; reads the settings again after a change.
    fn run(&mut self, inst: &Instrument, (client, msg, reply): Job) {
        let Some(link) = self.link.as_mut() else {
            let why = inst
                .with_state(|s| s.lost.clone())
                .unwrap_or_else(|| "the port is gone".into());
            let _ = reply.send(Err(lost(&why)));
            return;
        };
        if let Some(refusal) = inst.admit(client, &msg) {
            let _ = reply.send(Ok(refusal));
            return;
        }
        let r = link.request(msg, TIMEOUT);
        let changed = matches!(
            (&msg, &r),
            (
                Message::SetConfig { .. }
                    | Message::ConfigCommit { .. }
                    | Message::WriteCalibration(_),
                Ok(Message::Ack { .. } | Message::ConfigValue { .. })
            )
        );
        if changed && let Ok(settings) = Settings::read(link) {
            inst.with_state(|s| s.settings = settings);
        }
        if matches!((&msg, &r), (Message::Reset, Ok(Message::Ack { .. }))) {
            self.restart = true;
            self.retry_at = Instant::now();
        }
        if let Err(e) = &r
            && e.kind == "io"
        {
            self.lose(inst, &e.message);
        }
        let _ = reply.send(r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reading_is_fresh_for_two_periods_or_250_ms() {
        assert_eq!(fresh_ms(20), 250);
        assert_eq!(fresh_ms(4), 500);
        assert_eq!(fresh_ms(1), 2000);
        assert_eq!(fresh_ms(1000), 250);
        assert_eq!(fresh_ms(0), 2000);
    }
}

//! The one holder of the serial port: a thread that owns the `Link`,
//! keeps the latest reading, hands every reading to the subscribers, and
//! runs the requests of every client one at a time (so replies cannot
//! mix).

use crate::error::{CliError, EXIT_DEVICE};
use crate::link::{Link, TIMEOUT};
use crate::units::Shown;
use elastica_proto::{Guidance, Measurement, Message};
use std::sync::Mutex;
use std::sync::mpsc;
use std::time::Duration;

/// A request and where its reply goes.
type Job = (Message, mpsc::Sender<Result<Message, CliError>>);

/// The latest reading and guidance.
#[derive(Debug, Clone, Copy, Default)]
pub struct Latest {
    /// The latest reading with its sequence number (the gateway's).
    pub reading: Option<(u16, Measurement)>,
    /// The latest guidance.
    pub guidance: Option<Guidance>,
}

/// The instrument as the gateway's clients share it.
pub struct Instrument {
    /// The latest reading.
    pub latest: Mutex<Latest>,
    /// Every reading and guidance as it comes, with its sequence number.
    pub events: tokio::sync::broadcast::Sender<(u16, Message)>,
    jobs: Mutex<mpsc::Sender<Job>>,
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

impl Instrument {
    /// Takes `link` (streaming at `rate_hz` from now on) and starts the
    /// thread that owns it.
    pub fn start(mut link: Link, rate_hz: u16) -> Result<std::sync::Arc<Instrument>, CliError> {
        let shown = crate::units::device_shown(&mut link, None)?;
        let capacity_n = match link.request(
            Message::GetConfig {
                key: elastica_proto::config_key::CAPACITY_N,
            },
            TIMEOUT,
        )? {
            Message::ConfigValue { value, .. } => value,
            _ => f64::NAN,
        };
        let c = crate::commands::config::read_config(&mut link)?;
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
        match link.request(
            // Raw too: a client that calibrates needs the encoders' codes.
            Message::StreamStart {
                rate_hz,
                raw: true,
                guidance: true,
            },
            TIMEOUT,
        )? {
            Message::Ack { .. } => {}
            m => return Err(crate::link::reply_error("stream start", m)),
        }
        let (tx, rx) = mpsc::channel::<Job>();
        let (events, _) = tokio::sync::broadcast::channel(1024);
        let inst = std::sync::Arc::new(Instrument {
            latest: Mutex::new(Latest::default()),
            events,
            jobs: Mutex::new(tx),
            shown,
            capacity_n,
            device_id,
            firmware,
            scale,
        });
        let shared = inst.clone();
        std::thread::spawn(move || serve_link(link, &shared, &rx));
        Ok(inst)
    }

    /// Runs one request on the instrument and gives its reply (in turn
    /// with every other client's).
    pub fn request(&self, msg: Message) -> Result<Message, CliError> {
        let (tx, rx) = mpsc::channel();
        let sent = self
            .jobs
            .lock()
            .map(|j| j.send((msg, tx)).is_ok())
            .unwrap_or(false);
        let gone = || CliError {
            kind: "device",
            message: "the gateway has lost the instrument".into(),
            code: EXIT_DEVICE,
        };
        if !sent {
            return Err(gone());
        }
        rx.recv_timeout(Duration::from_secs(10))
            .map_err(|_| gone())?
    }

    /// The latest reading and guidance.
    pub fn latest(&self) -> Latest {
        self.latest.lock().map(|l| *l).unwrap_or_default()
    }
}

/// The link thread: requests in turn, readings as they come.
fn serve_link(mut link: Link, inst: &Instrument, jobs: &mpsc::Receiver<Job>) {
    loop {
        loop {
            match jobs.try_recv() {
                Ok((msg, reply)) => {
                    let _ = reply.send(link.request(msg, TIMEOUT));
                }
                Err(mpsc::TryRecvError::Empty) => break,
                Err(mpsc::TryRecvError::Disconnected) => return,
            }
        }
        match link.next_frame(Duration::from_millis(20)) {
            Ok(f) => {
                match f.msg {
                    Message::Measurement(m) | Message::MeasurementRaw(m, _) => {
                        if let Ok(mut l) = inst.latest.lock() {
                            l.reading = Some((f.seq, m));
                        }
                    }
                    Message::Guidance(g) => {
                        if let Ok(mut l) = inst.latest.lock() {
                            l.guidance = Some(g);
                        }
                    }
                    _ => continue,
                }
                let _ = inst.events.send((f.seq, f.msg));
            }
            Err(e) if e.kind == "timeout" => {}
            Err(e) => {
                eprintln!("gateway: {}", e.message);
                return;
            }
        }
    }
}

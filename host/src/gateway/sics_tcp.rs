//! MT-SICS over TCP, as balances with an Ethernet interface offer it: one
//! port, each connection its own dialogue, the same commands and replies
//! as on the serial line: proto's [`Dialogue`], run here on the gateway's
//! readings, its zero and tare requests going to the instrument in turn
//! with every other client's. Time is the instrument's (the latest
//! reading's), so a dialogue's waits follow the device clock; a reading
//! that is not fresh is no weight (`S I`), and a lost instrument ends
//! every wait at once.
//!
//! Each connection is a task on the gateway's runtime, woken by its
//! client's bytes and by the instrument's readings (no polling); at most
//! [`MAX_CONNECTIONS`] at once (more wait in the kernel's backlog). A
//! connection may stay quiet as long as its client likes (lab software
//! keeps one open), but one that takes no reply for [`WRITE_DEADLINE`]
//! is closed.
//!
//! `ZI`, `TI` and `TA <value> <unit>` go to the instrument as the binary
//! requests ZeroNow, TareNow and PresetTare, so they act as on the serial
//! line.

use super::instrument::{Event, Instrument};
use elastica_proto::sics::dialogue::{Balance, Dialogue, Reading, Refusal};
use elastica_proto::sics::{Line, LineSplitter, Reply, Shown, parse};
use elastica_proto::{Message, error_code, status};
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

/// The most MT-SICS connections served at once.
pub const MAX_CONNECTIONS: usize = 32;

/// A client that takes no reply for this long is closed.
pub const WRITE_DEADLINE: Duration = Duration::from_secs(10);

/// Serves every connection of `listener`, each its own task.
pub async fn serve(listener: tokio::net::TcpListener, inst: Arc<Instrument>) {
    let permits = Arc::new(tokio::sync::Semaphore::new(MAX_CONNECTIONS));
    loop {
        let Ok(permit) = permits.clone().acquire_owned().await else {
            return;
        };
        match listener.accept().await {
            Ok((conn, _)) => {
                let inst = inst.clone();
                tokio::spawn(async move {
                    connection(conn, inst).await;
                    drop(permit);
                });
            }
            // Out of descriptors, say: the next one later, no panic.
            Err(_) => tokio::time::sleep(Duration::from_millis(50)).await,
        }
    }
}

/// The balance of one connection: its replies gathered to be written.
struct Tcp<'a> {
    inst: &'a Instrument,
    out: Vec<u8>,
}

impl Tcp<'_> {
    /// Zero or tare now (stable or not); whether the reading was stable.
    fn zero_or_tare(&mut self, msg: Message) -> Result<bool, Refusal> {
        // Stable now, as the instrument says (its status is live; the
        // latest reading may be a period old).
        let stable = matches!(
            self.inst.request(Message::Status),
            Ok(Message::StatusReply { flags, .. }) if flags & status::STABLE != 0
        );
        match self.inst.request(msg) {
            Ok(Message::Ack { .. }) => Ok(stable),
            Ok(Message::Error {
                code: error_code::OUT_OF_RANGE,
                ..
            }) if msg == Message::TareNow => Err(Refusal::Below),
            Ok(Message::Error {
                code: error_code::OUT_OF_RANGE,
                ..
            }) => Err(self.zero_side()),
            _ => Err(Refusal::Failed),
        }
    }

    /// Which side of the zero-setting range the load is.
    fn zero_side(&self) -> Refusal {
        match self.inst.request(Message::GetZero) {
            Ok(Message::ZeroReply(z)) if z.gross_n < z.adjusted_n => Refusal::Below,
            _ => Refusal::Above,
        }
    }
}

impl Balance for Tcp<'_> {
    fn reading(&self) -> Reading {
        let Ok((_, m)) = self.inst.current() else {
            return Reading::Absent;
        };
        if m.status & status::OVER_RANGE != 0 {
            Reading::Over
        } else if m.status & status::UNDER_RANGE != 0 {
            Reading::Under
        } else if m.status & status::NO_WEIGHT != 0 || !m.p2_n.is_finite() {
            Reading::Absent
        } else {
            Reading::Weight {
                net_n: m.p2_n as f64,
                stable: m.status & status::STABLE != 0,
            }
        }
    }
    fn shown(&self) -> Option<Shown> {
        let s = self.inst.settings().shown;
        Shown::new(s.e_n, s.unit, s.g_mps2)
    }
    fn capacity_n(&self) -> f64 {
        self.inst.settings().capacity_n
    }
    fn gravity_mps2(&self) -> f64 {
        self.inst.settings().shown.g_mps2
    }
    fn serial(&self) -> u64 {
        self.inst.settings().device_id
    }
    fn version(&self) -> heapless::String<16> {
        let f = self.inst.settings().firmware;
        let mut s = heapless::String::new();
        let _ = std::fmt::Write::write_fmt(&mut s, format_args!("{}.{}.{}", f[0], f[1], f[2]));
        s
    }
    fn tare_n(&self) -> f64 {
        match self.inst.request(Message::GetZero) {
            Ok(Message::ZeroReply(z)) => z.tare_n,
            _ => f64::NAN,
        }
    }
    fn zero(&mut self) -> Result<bool, Refusal> {
        self.zero_or_tare(Message::ZeroNow)
    }
    fn tare(&mut self) -> Result<bool, Refusal> {
        self.zero_or_tare(Message::TareNow)
    }
    fn preset_tare(&mut self, tare_n: f64) -> Result<(), Refusal> {
        match self.inst.request(Message::PresetTare { tare_n }) {
            Ok(Message::Ack { .. }) => Ok(()),
            Ok(Message::Error {
                code: error_code::OUT_OF_RANGE,
                ..
            }) => Err(Refusal::Below),
            _ => Err(Refusal::Failed),
        }
    }
    fn clear_tare(&mut self) -> bool {
        matches!(
            self.inst.request(Message::ClearTare),
            Ok(Message::Ack { .. })
        )
    }
    fn reset(&mut self) {}
    fn send(&mut self, reply: &Reply) {
        self.out.extend_from_slice(reply.as_bytes());
    }
}

/// One connection's dialogue until it closes or stops reading.
async fn connection(conn: tokio::net::TcpStream, inst: Arc<Instrument>) {
    let (mut input, mut output) = conn.into_split();
    let mut events = inst.events.subscribe();
    let (mut split, mut d) = (LineSplitter::new(), Dialogue::new());
    // The dialogue's time: the latest reading's (device ms).
    let mut now = inst.current().map_or(0, |(_, m)| m.t_ms);
    let mut buf = [0u8; 256];
    loop {
        let mut tcp = Tcp {
            inst: &inst,
            out: Vec::new(),
        };
        tokio::select! {
            r = input.read(&mut buf) => {
                let n = match r {
                    Ok(n) if n > 0 => n,
                    _ => return,
                };
                // The balance's requests block until the instrument
                // answers: off this task's worker meanwhile.
                tokio::task::block_in_place(|| {
                    for &b in &buf[..n] {
                        match split.push(b) {
                            Some(Line::Text(t)) => d.on_line(&mut tcp, now, Some(parse(t))),
                            Some(Line::Garbled) => d.on_line(&mut tcp, now, None),
                            None => continue,
                        }
                        // No wait for a stable weight from a lost
                        // instrument: its clock does not run.
                        if inst.current().is_err_and(|e| e.kind == "instrument_lost") {
                            d.lost(&mut tcp);
                        }
                    }
                });
            }
            e = events.recv() => match e {
                Ok(Event::Frame(_, Message::Measurement(m) | Message::MeasurementRaw(m, _))) => {
                    now = m.t_ms;
                    tokio::task::block_in_place(|| d.tick(&mut tcp, now));
                }
                Ok(Event::Lost(_)) => d.lost(&mut tcp),
                Ok(_) | Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {}
                Err(tokio::sync::broadcast::error::RecvError::Closed) => return,
            },
        }
        if !tcp.out.is_empty() {
            let sent = tokio::time::timeout(WRITE_DEADLINE, output.write_all(&tcp.out)).await;
            if !matches!(sent, Ok(Ok(()))) {
                return;
            }
        }
    }
}

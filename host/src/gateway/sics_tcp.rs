//! MT-SICS over TCP, as balances with an Ethernet interface offer it: one
//! port, each connection its own dialogue, the same commands and replies
//! as on the serial line: proto's [`Dialogue`], run here on the gateway's
//! readings, its zero and tare requests going to the instrument in turn
//! with every other client's. Time is the instrument's (the latest
//! reading's), so a dialogue's waits follow the device clock.
//!
//! `ZI`, `TI` and `TA <value> <unit>` go to the instrument as the binary
//! requests ZeroNow, TareNow and PresetTare, so they act as on the serial
//! line.

use super::instrument::Instrument;
use elastica_proto::sics::dialogue::{Balance, Dialogue, Reading, Refusal};
use elastica_proto::sics::{Line, LineSplitter, Reply, Shown, parse};
use elastica_proto::{Message, error_code, status};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::time::Duration;

/// Serves every connection of `listener`, each on its own thread.
pub fn serve(listener: TcpListener, inst: Arc<Instrument>) {
    for conn in listener.incoming().flatten() {
        let inst = inst.clone();
        std::thread::spawn(move || connection(conn, &inst));
    }
}

/// The balance of one connection.
struct Tcp<'a> {
    inst: &'a Instrument,
    out: TcpStream,
    broken: bool,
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
        let Some((_, m)) = self.inst.latest().reading else {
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
        let s = &self.inst.shown;
        Shown::new(s.e_n, s.unit, s.g_mps2)
    }
    fn capacity_n(&self) -> f64 {
        self.inst.capacity_n
    }
    fn gravity_mps2(&self) -> f64 {
        self.inst.shown.g_mps2
    }
    fn serial(&self) -> u64 {
        self.inst.device_id
    }
    fn version(&self) -> heapless::String<16> {
        let f = self.inst.firmware;
        let mut s = heapless::String::new();
        let _ = std::fmt::Write::write_fmt(&mut s, format_args!("{}.{}.{}", f[0], f[1], f[2]));
        s
    }
    fn tare_n(&self) -> f64 {
        match self.inst.request(Message::GetZero) {
            Ok(Message::ZeroReply(z)) => z.tare_n,
            _ => 0.0,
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
        self.broken |= self.out.write_all(reply.as_bytes()).is_err();
    }
}

/// One connection's dialogue until it closes.
fn connection(conn: TcpStream, inst: &Instrument) {
    let _ = conn.set_read_timeout(Some(Duration::from_millis(20)));
    let Ok(out) = conn.try_clone() else {
        return;
    };
    let mut input = conn;
    let mut tcp = Tcp {
        inst,
        out,
        broken: false,
    };
    let (mut split, mut d) = (LineSplitter::new(), Dialogue::new());
    let now = |i: &Instrument| i.latest().reading.map_or(0, |(_, m)| m.t_ms);
    let mut buf = [0u8; 256];
    while !tcp.broken {
        match input.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => {
                for &b in &buf[..n] {
                    match split.push(b) {
                        Some(Line::Text(t)) => d.on_line(&mut tcp, now(inst), Some(parse(t))),
                        Some(Line::Garbled) => d.on_line(&mut tcp, now(inst), None),
                        None => {}
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return,
        }
        d.tick(&mut tcp, now(inst));
    }
}

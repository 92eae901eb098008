//! `elastica monitor`: live readings, shown in a unit, logged to CSV.

use crate::cli::MonitorArgs;
use crate::error::CliError;
use crate::link::{Link, TIMEOUT, reply_error};
use crate::output::{Report, json_number};
use crate::reading::{weighed, wide};
use crate::status_words::{guidance_text, status_text, status_words};
use crate::units::{Shown, device_shown};
use elastica_proto::{Message, status};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::time::{Duration, SystemTime};

/// Opens the port and starts the stream, with guidance back to balance
/// when the device offers it (an older one refuses the request: then
/// without).
pub fn start_stream(port: &crate::cli::PortArgs, rate: u16) -> Result<Link, CliError> {
    let mut link = Link::for_args(port)?;
    start_on(&mut link, rate)?;
    Ok(link)
}

/// Starts the stream at `rate` Hz on an open link, with guidance when the
/// device offers it.
pub fn start_on(link: &mut Link, rate: u16) -> Result<(), CliError> {
    for guidance in [true, false] {
        let start = Message::StreamStart {
            rate_hz: rate,
            raw: false,
            guidance,
        };
        match link.request(start, TIMEOUT)? {
            Message::Ack { .. } => return Ok(()),
            Message::Error {
                code: elastica_proto::error_code::MALFORMED,
                ..
            } if guidance => continue,
            m => return Err(reply_error("stream start", m)),
        }
    }
    Err(CliError::invalid("the device refuses to stream"))
}

/// The wall clock now, ISO 8601 in UTC with milliseconds.
pub fn wall_clock() -> String {
    humantime::format_rfc3339_millis(SystemTime::now()).to_string()
}

/// A CSV log that is appended to: the header only on a new (or empty)
/// file, each row written whole.
pub struct CsvLog {
    file: std::fs::File,
}

impl CsvLog {
    /// Opens `path` for appending; writes `header` if the file is new or
    /// empty. Says on stderr which it was.
    pub fn open(path: &Path, header: &str) -> Result<CsvLog, CliError> {
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| CliError::invalid(format!("cannot open {}: {e}", path.display())))?;
        let len = file.metadata().map(|m| m.len()).unwrap_or(0);
        if len == 0 {
            writeln!(file, "{header}")
                .map_err(|e| CliError::invalid(format!("cannot write the CSV: {e}")))?;
            eprintln!("logging to {} (a new file)", path.display());
        } else {
            eprintln!(
                "appending to {} (its {len} bytes kept; the header is not written again)",
                path.display()
            );
        }
        Ok(CsvLog { file })
    }

    /// Appends one row (with its newline) in one write.
    pub fn row(&mut self, line: &str) -> Result<(), CliError> {
        self.file
            .write_all(format!("{line}\n").as_bytes())
            .map_err(|e| CliError::invalid(format!("cannot write the CSV: {e}")))
    }
}

/// `elastica monitor`.
pub fn monitor(a: &MonitorArgs) -> Result<Report, CliError> {
    let mut link = start_stream(&a.port, a.rate)?;
    let shown = device_shown(&mut link, a.unit)?;
    // On a terminal, for a person: the live display.
    if std::io::stdout().is_terminal() && !a.port.json && a.count.is_none() && !a.lines {
        return crate::display::run(link, shown, a);
    }
    let mut csv = match &a.csv {
        Some(p) => Some(CsvLog::open(p, &csv_header(&shown))?),
        None => None,
    };
    let (mut n, mut dropped, mut last_seq): (u64, u64, Option<u16>) = (0, 0, None);
    let mut pairing = Pairing::default();
    // Ctrl-C ends the loop after the reading in hand, so the stream is
    // stopped, the summary printed and no CSV line cut.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || stop.store(true, std::sync::atomic::Ordering::SeqCst));
    }
    while a.count.is_none_or(|c| n < c) && !stop.load(std::sync::atomic::Ordering::SeqCst) {
        let f = match link.next_frame(TIMEOUT) {
            Ok(f) => f,
            Err(e) if a.reconnect => {
                eprintln!("{}; reconnecting", e.message);
                link = loop {
                    std::thread::sleep(Duration::from_millis(200));
                    if let Ok(l) = start_stream(&a.port, a.rate) {
                        break l;
                    }
                };
                eprintln!("reconnected (the device's time starts again; the wall clock goes on)");
                last_seq = None; // a restarted device counts afresh
                pairing = Pairing::default();
                continue;
            }
            Err(e) => return Err(e),
        };
        let Some(Row { seq, m, g }) = pairing.push(f) else {
            continue;
        };
        if let Some(s) = last_seq {
            dropped += seq.wrapping_sub(s).wrapping_sub(1) as u64;
        }
        last_seq = Some(seq);
        n += 1;
        show(&Row { seq, m, g }, &shown, a.port.json, csv.as_mut())?;
    }
    if let Some(row) = pairing.flush() {
        if a.count.is_none_or(|c| n < c) {
            n += 1;
            show(&row, &shown, a.port.json, csv.as_mut())?;
        }
    }
    let _ = link.request(Message::StreamStop, TIMEOUT);
    eprintln!(
        "{n} readings, {dropped} dropped, {} garbage runs rejected",
        link.rejected()
    );
    Ok(Report::default())
}

/// Flags of a reading with a weight whose action is worth printing.
const ACT_ON: u16 = status::END_STOP
    | status::NEAR_BREAKAWAY
    | status::INCONSISTENT
    | status::FAULT_PSI0
    | status::STORE_DAMAGED;

/// One reading with its guidance.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// The reading's sequence number.
    pub seq: u16,
    /// The reading.
    pub m: elastica_proto::Measurement,
    /// Its guidance, when the device sent one.
    pub g: Option<elastica_proto::Guidance>,
}

/// Pairs each reading with its guidance: a reading is complete once its
/// guidance has come (same sequence number), or when the next reading
/// comes (from a device that sends none).
#[derive(Debug, Default)]
pub struct Pairing {
    pending: Option<(u16, elastica_proto::Measurement)>,
}

impl Pairing {
    /// Takes a frame of the stream; a completed reading, if this frame
    /// completes one.
    pub fn push(&mut self, f: elastica_proto::Frame) -> Option<Row> {
        match f.msg {
            Message::Measurement(m) => {
                self.pending
                    .replace((f.seq, m))
                    .map(|(seq, m)| Row { seq, m, g: None })
            }
            Message::Guidance(g) => match self.pending.take() {
                Some((seq, m)) if seq == f.seq => Some(Row { seq, m, g: Some(g) }),
                other => {
                    self.pending = other;
                    None
                }
            },
            _ => None,
        }
    }

    /// The reading still waiting for its guidance, if any.
    pub fn flush(&mut self) -> Option<Row> {
        self.pending.take().map(|(seq, m)| Row { seq, m, g: None })
    }
}

/// A reading as `monitor --json` writes it: one flat object, the weights
/// in the unit of `shown` (keys `p2_g`, `sigma_g`, ...), `null` where
/// there is no value; `now` is the wall clock's time of it.
pub fn json_row(r: &Row, shown: &Shown, now: &str) -> serde_json::Map<String, serde_json::Value> {
    use elastica_proto::Guidance as G;
    let m = &r.m;
    let w = weighed(m);
    let weight = w.map(|w| (shown.value(w.net_n), shown.value(w.sigma_n)));
    let repeat = w.map(|w| shown.value(w.repeat_sigma_n));
    let held = r.g.filter(|g| g.flags & G::HELD != 0);
    let balance = r.g.filter(|g| g.flags & G::BALANCE != 0);
    let num = |v: Option<f64>| v.map_or(serde_json::Value::Null, json_number);
    let mut o = serde_json::Map::new();
    o.insert("time_utc".into(), now.into());
    o.insert("t_s".into(), json_number(m.t_ms as f64 / 1000.0));
    o.insert("seq".into(), r.seq.into());
    o.insert(shown.key("p2"), num(weight.map(|w| w.0)));
    o.insert(shown.key("sigma"), num(weight.map(|w| w.1)));
    o.insert(shown.key("repeat_sigma"), num(repeat));
    o.insert(shown.key("d"), json_number(shown.interval()));
    o.insert("status".into(), status_words(m.status).into());
    o.insert("flags".into(), m.status.into());
    o.insert("stable".into(), (m.status & status::STABLE != 0).into());
    o.insert("held_n".into(), num(held.map(|g| wide(g.held_n))));
    o.insert(
        "held_sigma_n".into(),
        num(held.map(|g| wide(g.held_sigma_n))),
    );
    o.insert("limit_n".into(), num(r.g.map(|g| wide(g.limit_n))));
    o.insert(
        "to_balance_m".into(),
        num(balance.map(|g| wide(g.to_balance_m))),
    );
    o.insert(
        "balance_stiffness_n_per_m".into(),
        num(balance.map(|g| wide(g.stiffness_n_per_m))),
    );
    o
}

/// Prints a reading (text or JSON) and logs it.
fn show(r: &Row, shown: &Shown, json: bool, csv: Option<&mut CsvLog>) -> Result<(), CliError> {
    let m = &r.m;
    let now = wall_clock();
    let t_s = m.t_ms as f64 / 1000.0;
    // No weight is shown as none, never as the 0 on the wire; a value that
    // is not finite is none too.
    let w = weighed(m);
    if json {
        println!("{}", serde_json::Value::Object(json_row(r, shown, &now)));
    } else {
        let words = status_text(m.status);
        let guide = r.g.as_ref().and_then(|g| guidance_text(g, m.status));
        let guide = guide.map_or(String::new(), |g| format!("  | {g}"));
        match w.map(|w| (w.net_n, w.sigma_n)) {
            Some((p, sd)) => {
                // A weight with something to do about it says what.
                let act = if m.status & ACT_ON != 0 {
                    format!(": {}", status::action(m.status))
                } else {
                    String::new()
                };
                println!(
                    "{t_s:9.3} s  {:>10} {u}  sigma {} {u}  {words}{act}{guide}",
                    shown.signed(p),
                    shown.sigma_text(sd),
                    u = shown.symbol()
                )
            }
            None => println!(
                "{t_s:9.3} s  {:>14}  {words}: {}{guide}",
                "no weight",
                status::action(m.status)
            ),
        }
    }
    if let Some(log) = csv {
        log.row(&csv_line(&now, r.seq, &r.m, r.g.as_ref(), shown))?;
    }
    Ok(())
}

/// The CSV log's header: the units in the column names.
pub fn csv_header(shown: &Shown) -> String {
    format!(
        "time_utc,t_s,seq,{},{},{},status,flags,stable,held_n,limit_n,to_balance_m,{}",
        shown.key("p2"),
        shown.key("sigma"),
        shown.key("repeat_sigma"),
        shown.key("d")
    )
}

/// One reading as a CSV row (the weights in full precision in the unit;
/// empty fields where there is no value).
pub fn csv_line(
    now: &str,
    seq: u16,
    m: &elastica_proto::Measurement,
    g: Option<&elastica_proto::Guidance>,
    shown: &Shown,
) -> String {
    use elastica_proto::Guidance as G;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    let w = weighed(m);
    let held = g.filter(|g| g.flags & G::HELD != 0);
    let balance = g.filter(|g| g.flags & G::BALANCE != 0);
    format!(
        "{now},{},{seq},{},{},{},{},{},{},{},{},{},{}",
        m.t_ms as f64 / 1000.0,
        opt(w.map(|w| shown.value(w.net_n))),
        opt(w.map(|w| shown.value(w.sigma_n))),
        opt(w.map(|w| shown.value(w.repeat_sigma_n))),
        status_words(m.status).join(" "),
        m.status,
        (m.status & status::STABLE != 0) as u8,
        opt(held.map(|g| wide(g.held_n))),
        opt(g.map(|g| wide(g.limit_n))),
        opt(balance.map(|g| wide(g.to_balance_m))),
        shown.interval(),
    )
}

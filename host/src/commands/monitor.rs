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
    for guidance in [true, false] {
        let start = Message::StreamStart {
            rate_hz: rate,
            raw: false,
            guidance,
        };
        match link.request(start, TIMEOUT)? {
            Message::Ack { .. } => return Ok(link),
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
    let (p2_key, sigma_key) = (shown.key("p2"), shown.key("sigma"));
    let mut csv = match &a.csv {
        Some(p) => Some(CsvLog::open(p, &csv_header(&shown))?),
        None => None,
    };
    let (mut n, mut dropped, mut last_seq): (u64, u64, Option<u16>) = (0, 0, None);
    let mut pending: Option<(u16, elastica_proto::Measurement)> = None;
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
                pending = None;
                continue;
            }
            Err(e) => return Err(e),
        };
        // A reading is shown once its guidance has come (or the next
        // reading, from a device that sends none).
        let (seq, m, g) = match f.msg {
            Message::Measurement(m) => {
                let before = pending.replace((f.seq, m));
                match before {
                    Some((s0, m0)) => (s0, m0, None),
                    None => continue,
                }
            }
            Message::Guidance(g) => match pending.take() {
                Some((s0, m0)) if s0 == f.seq => (s0, m0, Some(g)),
                Some(other) => {
                    pending = Some(other);
                    continue;
                }
                None => continue,
            },
            _ => continue,
        };
        if let Some(s) = last_seq {
            dropped += seq.wrapping_sub(s).wrapping_sub(1) as u64;
        }
        last_seq = Some(seq);
        n += 1;
        show(
            &Row { seq, m, g },
            &shown,
            &(p2_key.as_str(), sigma_key.as_str()),
            a.port.json,
            csv.as_mut(),
        )?;
    }
    if let Some((seq, m)) = pending.take() {
        if a.count.is_none_or(|c| n < c) {
            n += 1;
            show(
                &Row { seq, m, g: None },
                &shown,
                &(p2_key.as_str(), sigma_key.as_str()),
                a.port.json,
                csv.as_mut(),
            )?;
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
struct Row {
    seq: u16,
    m: elastica_proto::Measurement,
    g: Option<elastica_proto::Guidance>,
}

/// Prints a reading (text or JSON) and logs it.
fn show(
    r: &Row,
    shown: &Shown,
    (p2_key, sigma_key): &(&str, &str),
    json: bool,
    csv: Option<&mut CsvLog>,
) -> Result<(), CliError> {
    use elastica_proto::Guidance as G;
    let m = &r.m;
    let now = wall_clock();
    let t_s = m.t_ms as f64 / 1000.0;
    let stable = m.status & status::STABLE != 0;
    // No weight is shown as none, never as the 0 on the wire; a value that
    // is not finite is none too.
    let w = weighed(m);
    let weight = w.map(|w| (shown.value(w.net_n), shown.value(w.sigma_n)));
    let repeat = w.map(|w| shown.value(w.repeat_sigma_n));
    let held = r.g.filter(|g| g.flags & G::HELD != 0);
    let balance = r.g.filter(|g| g.flags & G::BALANCE != 0);
    if json {
        let num = |v: Option<f64>| v.map_or(serde_json::Value::Null, json_number);
        let mut o = serde_json::Map::new();
        o.insert("time_utc".into(), now.clone().into());
        o.insert("t_s".into(), json_number(t_s));
        o.insert("seq".into(), r.seq.into());
        o.insert((*p2_key).into(), num(weight.map(|w| w.0)));
        o.insert((*sigma_key).into(), num(weight.map(|w| w.1)));
        o.insert(shown.key("repeat_sigma"), num(repeat));
        o.insert(shown.key("d"), json_number(shown.interval()));
        o.insert("status".into(), status_words(m.status).into());
        o.insert("flags".into(), m.status.into());
        o.insert("stable".into(), stable.into());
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
        println!("{}", serde_json::Value::Object(o));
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

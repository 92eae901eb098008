//! Commands that talk to an instrument over a serial port.

use crate::cli::{ConfigArgs, MonitorArgs, PortArgs, SimDeviceArgs};
use crate::device::virtual_device::{DeviceOptions, open_pty, run};
use crate::error::{CliError, EXIT_OTHER};
use crate::link::Link;
use crate::output::Report;
use elastica_proto::Message;
use std::io::Write;
use std::time::Duration;

/// Timeout of a request and of silence on the stream.
pub const TIMEOUT: Duration = Duration::from_secs(1);

/// Names of the status bits, in bit order (PROTOCOL.md).
pub const STATUS_NAMES: [&str; 9] = [
    "stable",
    "under_range",
    "over_range",
    "fault_psi0",
    "fault_psie",
    "fault_a_eq",
    "inconsistent",
    "zeroed",
    "tared",
];

/// The set bits of a status word, by name.
pub fn status_text(s: u16) -> String {
    let v: Vec<&str> = STATUS_NAMES
        .iter()
        .enumerate()
        .filter(|(i, _)| s & (1 << i) != 0)
        .map(|(_, n)| *n)
        .collect();
    if v.is_empty() {
        "moving".to_string()
    } else {
        v.join(",")
    }
}

/// `elastica sim-device`.
pub fn sim_device(a: &SimDeviceArgs) -> Result<Report, CliError> {
    let pty = open_pty().map_err(|m| CliError {
        kind: "io",
        message: m,
        code: EXIT_OTHER,
    })?;
    println!("port: {}", pty.path);
    std::io::stdout().flush().ok();
    let o = DeviceOptions {
        scenario: a.scenario.clone(),
        seed: a.seed,
        speed: a.speed,
        flash: a.flash.clone(),
        stop_after_s: a.duration_s,
    };
    run(pty, &o).map_err(CliError::invalid)?;
    Ok(Report::default())
}

fn reply_error(of: &str, m: Message) -> CliError {
    let message = match m {
        Message::Error { code: 4, .. } => format!("{of} refused: the instrument is not stable"),
        Message::Error { code, .. } => {
            format!("{of} refused by the instrument (error code {code})")
        }
        other => format!("unexpected reply to {of}: {other:?}"),
    };
    CliError {
        kind: "device",
        message,
        code: EXIT_OTHER,
    }
}

/// `elastica status|zero|tare`.
pub fn simple(which: &str, a: &PortArgs) -> Result<Report, CliError> {
    let mut link = Link::open(&a.port)?;
    let mut r = Report::default();
    match which {
        "status" => match link.request(Message::Status, TIMEOUT)? {
            Message::StatusReply {
                flags,
                uptime_ms,
                rate_hz,
            } => {
                r.int("flags", flags as i64)
                    .text("status", &status_text(flags))
                    .num("uptime_s", uptime_ms as f64 / 1000.0, "s")
                    .int("stream_rate_hz", rate_hz as i64);
                if let Message::IdentifyReply {
                    firmware,
                    protocol,
                    device_id,
                } = link.request(Message::Identify, TIMEOUT)?
                {
                    r.text(
                        "firmware",
                        &format!("{}.{}.{}", firmware[0], firmware[1], firmware[2]),
                    )
                    .int("protocol", protocol as i64)
                    .text("device_id", &format!("{device_id:016x}"));
                }
            }
            m => return Err(reply_error("status", m)),
        },
        cmd => {
            // Zero and tare need a stable reading: wait up to 3 s for one,
            // as a person would wait for the scale to settle.
            let msg = if cmd == "zero" {
                Message::Zero
            } else {
                Message::Tare
            };
            let t0 = std::time::Instant::now();
            loop {
                match link.request(msg, TIMEOUT)? {
                    Message::Ack { .. } => break,
                    Message::Error { code: 4, .. } if t0.elapsed() < Duration::from_secs(3) => {
                        std::thread::sleep(Duration::from_millis(50));
                    }
                    m => return Err(reply_error(cmd, m)),
                }
            }
            r.text("result", "ok");
        }
    }
    Ok(r)
}

/// `elastica monitor`.
pub fn monitor(a: &MonitorArgs) -> Result<Report, CliError> {
    let mut link = Link::open(&a.port.port)?;
    match link.request(
        Message::StreamStart {
            rate_hz: a.rate.clamp(1, 1000),
            raw: false,
        },
        TIMEOUT,
    )? {
        Message::Ack { .. } => {}
        m => return Err(reply_error("stream start", m)),
    }
    let mut csv = match &a.csv {
        Some(p) => {
            let mut f = std::fs::File::create(p)
                .map_err(|e| CliError::invalid(format!("cannot create {}: {e}", p.display())))?;
            writeln!(f, "t_s,seq,p2_n,sigma_n,status,stable").ok();
            Some(f)
        }
        None => None,
    };
    let (mut n, mut dropped, mut last_seq): (u64, u64, Option<u16>) = (0, 0, None);
    while a.count.is_none_or(|c| n < c) {
        let f = link.next_frame(TIMEOUT)?;
        let Message::Measurement(m) = f.msg else {
            continue;
        };
        if let Some(s) = last_seq {
            dropped += f.seq.wrapping_sub(s).wrapping_sub(1) as u64;
        }
        last_seq = Some(f.seq);
        n += 1;
        let stable = m.status & 1 != 0;
        if a.port.json {
            println!(
                "{{\"t_s\": {}, \"seq\": {}, \"p2_n\": {}, \"sigma_n\": {}, \"status\": {}, \"stable\": {}}}",
                m.t_ms as f64 / 1000.0,
                f.seq,
                m.p2_n,
                m.sigma_n,
                m.status,
                stable
            );
        } else {
            println!(
                "{:9.3} s  {:+10.4} N  +- {:.4} N  {}",
                m.t_ms as f64 / 1000.0,
                m.p2_n,
                m.sigma_n,
                status_text(m.status)
            );
        }
        if let Some(f) = csv.as_mut() {
            writeln!(
                f,
                "{},{},{},{},{},{}",
                m.t_ms as f64 / 1000.0,
                last_seq.unwrap_or(0),
                m.p2_n,
                m.sigma_n,
                m.status,
                stable as u8
            )
            .ok();
            f.flush().ok();
        }
    }
    let _ = link.request(Message::StreamStop, TIMEOUT);
    eprintln!(
        "{n} readings, {dropped} dropped, {} garbage runs rejected",
        link.rejected()
    );
    Ok(Report::default())
}

/// Configuration keys by name (PROTOCOL.md), as the firmware numbers them.
pub const CONFIG_KEYS: [(&str, u8); 7] = [
    ("alpha_rad", 1),
    ("p1_n", 2),
    ("b_nm2", 3),
    ("lbar_m", 4),
    ("scale_interval_n", 5),
    ("stable_band_e", 6),
    ("max_friction_n", 7),
];

/// `elastica config get|set`.
pub fn config(a: &ConfigArgs) -> Result<Report, CliError> {
    let key = CONFIG_KEYS
        .iter()
        .find(|(n, _)| *n == a.key)
        .map(|k| k.1)
        .ok_or_else(|| {
            let names: Vec<&str> = CONFIG_KEYS.iter().map(|k| k.0).collect();
            CliError::invalid(format!(
                "unknown key {}; one of: {}",
                a.key,
                names.join(", ")
            ))
        })?;
    let msg = match (a.action.as_str(), a.value) {
        ("get", _) => Message::GetConfig { key },
        ("set", Some(value)) => Message::SetConfig { key, value },
        _ => return Err(CliError::invalid("config set needs a VALUE")),
    };
    let mut link = Link::open(&a.port.port)?;
    match link.request(msg, TIMEOUT)? {
        Message::ConfigValue { value, .. } => {
            let mut r = Report::default();
            r.text("key", &a.key).num("value", value, "");
            Ok(r)
        }
        m => Err(reply_error("config", m)),
    }
}

/// `elastica ports`.
pub fn ports() -> Result<Report, CliError> {
    let list = serialport::available_ports().unwrap_or_default();
    if list.is_empty() {
        println!("no serial ports found (a virtual instrument: elastica sim-device)");
    }
    for p in list {
        let what = match p.port_type {
            serialport::SerialPortType::UsbPort(u) => format!(
                "USB {:04x}:{:04x} {}",
                u.vid,
                u.pid,
                u.product.unwrap_or_default()
            ),
            serialport::SerialPortType::PciPort => "PCI".into(),
            serialport::SerialPortType::BluetoothPort => "Bluetooth".into(),
            serialport::SerialPortType::Unknown => "unknown".into(),
        };
        println!("{:24} {what}", p.port_name);
    }
    Ok(Report::default())
}

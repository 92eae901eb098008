//! `elastica demo`: a virtual instrument weighing a sequence of weights,
//! driven over a real pseudo-terminal like any user would, with a summary
//! per placed weight.

use crate::cli::DemoArgs;
use crate::device::flash::FileFlash;
use crate::device::virtual_device::{Clock, DeviceOptions, open_pty, run};
use crate::error::{CliError, EXIT_OTHER};
use crate::link::Link;
use crate::link::TIMEOUT;
use crate::output::Report;
use crate::status_words::status_text;
use crate::units::device_shown;
use elastica_proto::Message;
use elastica_sim::{EventKind, scenario};

const SCENARIO: &str = "weight-sequence";

/// One plateau of the timeline: a true net weight from `from_s` to `to_s`.
struct Plateau {
    from_s: f64,
    to_s: f64,
    net_n: f64,
    readings: Vec<(f64, f32, f32, bool)>,
}

/// Runs the demo.
pub fn run_demo(a: &DemoArgs) -> Result<Report, CliError> {
    let sc = scenario(SCENARIO).ok_or_else(|| CliError::invalid("scenario missing"))?;
    let pan = sc.params.p2_start_n;
    let mut steps: Vec<(f64, f64)> = vec![(0.0, pan)];
    steps.extend(sc.timeline.iter().filter_map(|e| match e.kind {
        EventKind::SetWeight(w) => Some((e.t_s, w)),
        _ => None,
    }));
    let end = sc.duration_s;
    let mut plateaus: Vec<Plateau> = steps
        .iter()
        .enumerate()
        .map(|(i, &(t, w))| Plateau {
            from_s: t,
            to_s: steps.get(i + 1).map_or(end, |s| s.0),
            net_n: w - pan,
            readings: vec![],
        })
        .collect();

    let pty = open_pty().map_err(|m| CliError {
        kind: "io",
        message: m,
        code: EXIT_OTHER,
    })?;
    let path = pty.path.clone();
    let opts = DeviceOptions {
        scenario: SCENARIO.into(),
        seed: a.seed,
        speed: a.speed.clamp(0.1, 50.0),
        stop_after_s: Some(end + 2.0),
        line_noise_every_s: None,
        params: None,
        clock: Clock::Wall,
    };
    let device = std::thread::spawn(move || run(pty, &opts, FileFlash::in_memory()));
    println!(
        "virtual instrument on {path} ({SCENARIO}: {} weights on a {pan} N pan)",
        plateaus.len() - 1
    );

    let mut link = Link::open(&path)?;
    if let Message::IdentifyReply {
        firmware,
        device_id,
        ..
    } = link.request(Message::Identify, TIMEOUT)?
    {
        println!(
            "connected: firmware {}.{}.{}, device {device_id:016x}",
            firmware[0], firmware[1], firmware[2]
        );
    }
    link.request(
        Message::StreamStart {
            rate_hz: 20,
            raw: false,
            guidance: false,
        },
        TIMEOUT,
    )?;
    let mut zeroed = false;
    let mut last_print = -1.0;
    // Weights are shown rounded to the instrument's display interval, as
    // a balance shows them.
    let u = device_shown(&mut link, Some(a.unit))?;
    let sym = u.symbol();
    println!(
        "{:>8}  {:>12}  {:>10}  status",
        "t (s)",
        format!("net ({sym})"),
        format!("sigma ({sym})")
    );
    // Until the device ends its run (silence) or the timeline is over.
    while let Ok(f) = link.next_frame(TIMEOUT) {
        let Message::Measurement(m) = f.msg else {
            continue;
        };
        let t = m.t_ms as f64 / 1000.0;
        let stable = m.status & elastica_proto::status::STABLE != 0;
        if !zeroed && stable && t > 0.5 {
            zeroed = matches!(link.request(Message::Zero, TIMEOUT)?, Message::Ack { .. });
            if zeroed {
                println!("{t:8.2}  zero set on the empty pan");
            }
            continue;
        }
        if zeroed {
            if let Some(p) = plateaus.iter_mut().find(|p| t >= p.from_s && t < p.to_s) {
                p.readings.push((t, m.p2_n, m.sigma_n, stable));
            }
        }
        if t - last_print >= 0.5 {
            last_print = t;
            if m.status & elastica_proto::status::NO_WEIGHT != 0 {
                println!(
                    "{t:8.2}  {:>12}  {:>10}  {}",
                    "no weight",
                    "",
                    status_text(m.status)
                );
            } else {
                println!(
                    "{t:8.2}  {:>12}  {:>10}  {}",
                    u.signed(m.p2_n as f64),
                    u.sigma_text(m.sigma_n as f64),
                    status_text(m.status)
                );
            }
        }
        if t >= end {
            break;
        }
    }
    let _ = link.request(Message::StreamStop, TIMEOUT);
    drop(link);
    let _ = device.join();

    println!();
    println!(
        "{:>7}  {:>11}  {:>11}  {:>9}  {:>6}  {:>13}  {:>16}  verdict",
        "placed",
        format!("true ({sym})"),
        format!("first ({sym})"),
        format!("sigma ({sym})"),
        "z",
        "to stable (s)",
        "stable in 3 sigma"
    );
    let mut all_ok = true;
    for (i, p) in plateaus.iter().enumerate().skip(1) {
        let stable: Vec<_> = p.readings.iter().filter(|r| r.3).collect();
        // The first stable reading is what lab software takes; the time to
        // it is measured from the load's arrival.
        let Some(first) = stable.first() else {
            println!(
                "{:>7}  {:>11}  {:>11}  {:>9}  {:>6}  {:>13}  {:>16}  never stable",
                format!("#{i}"),
                u.text(p.net_n),
                "-",
                "-",
                "-",
                "-",
                "-"
            );
            all_ok = false;
            continue;
        };
        let z = |r: &(f64, f32, f32, bool)| (r.1 as f64 - p.net_n) / r.2 as f64;
        let within = stable.iter().filter(|r| z(r).abs() <= 3.0).count();
        let ok = z(first).abs() <= 3.0 && within == stable.len();
        all_ok &= ok;
        println!(
            "{:>7}  {:>11}  {:>11}  {:>9}  {:>+6.2}  {:>13.2}  {:>16}  {}",
            format!("#{i}"),
            u.text(p.net_n),
            u.text(first.1 as f64),
            u.sigma_text(first.2 as f64),
            z(first),
            first.0 - p.from_s,
            format!("{within} of {}", stable.len()),
            if ok { "within 3 sigma" } else { "OUT" }
        );
    }
    if !all_ok {
        return Err(CliError {
            kind: "demo",
            message: "a reading missed its true weight".into(),
            code: EXIT_OTHER,
        });
    }
    Ok(Report::default())
}

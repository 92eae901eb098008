//! `elastica demo`: a virtual instrument weighing a sequence of weights,
//! driven over a real pseudo-terminal like any user would, with a summary
//! per placed weight.

use super::instrument::{TIMEOUT, status_text};
use crate::cli::DemoArgs;
use crate::device::virtual_device::{DeviceOptions, open_pty, run};
use crate::error::{CliError, EXIT_OTHER};
use crate::link::Link;
use crate::output::Report;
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
        flash: None,
        stop_after_s: Some(end + 2.0),
        line_noise_every_s: None,
        params: None,
    };
    let device = std::thread::spawn(move || run(pty, &opts));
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
        },
        TIMEOUT,
    )?;
    let mut zeroed = false;
    let mut last_print = -1.0;
    println!("{:>8}  {:>10}  {:>8}  status", "t (s)", "net (N)", "sigma");
    // Until the device ends its run (silence) or the timeline is over.
    while let Ok(f) = link.next_frame(TIMEOUT) {
        let Message::Measurement(m) = f.msg else {
            continue;
        };
        let t = m.t_ms as f64 / 1000.0;
        let stable = m.status & 1 != 0;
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
            println!(
                "{t:8.2}  {:+10.4}  {:8.4}  {}",
                m.p2_n,
                m.sigma_n,
                status_text(m.status)
            );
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
        "{:>7}  {:>10}  {:>10}  {:>8}  {:>13}  verdict",
        "placed", "true (N)", "read (N)", "sigma", "to stable (s)"
    );
    let mut all_ok = true;
    for (i, p) in plateaus.iter().enumerate().skip(1) {
        let stable: Vec<_> = p.readings.iter().filter(|r| r.3).collect();
        // Time to stable: the start of the run of stable readings that
        // lasts to the end of the plateau.
        let mut run_start = None;
        for r in &p.readings {
            match (r.3, run_start) {
                (true, None) => run_start = Some(r.0),
                (false, _) => run_start = None,
                _ => {}
            }
        }
        let first_stable = run_start.map(|t| t - p.from_s);
        let tail: Vec<_> = stable.iter().filter(|r| r.0 >= p.to_s - 0.6).collect();
        if tail.is_empty() {
            println!(
                "{:>7}  {:>10.4}  {:>10}  {:>8}  {:>13}  never stable",
                format!("#{i}"),
                p.net_n,
                "-",
                "-",
                "-"
            );
            all_ok = false;
            continue;
        }
        let read = tail.iter().map(|r| r.1 as f64).sum::<f64>() / tail.len() as f64;
        let sigma = tail.iter().map(|r| r.2 as f64).sum::<f64>() / tail.len() as f64;
        // The zero carries one sigma as well.
        let ok = (read - p.net_n).abs() <= 3.0 * std::f64::consts::SQRT_2 * sigma;
        all_ok &= ok;
        println!(
            "{:>7}  {:>10.4}  {:>10.4}  {:>8.4}  {:>13}  {}",
            format!("#{i}"),
            p.net_n,
            read,
            sigma,
            first_stable.map_or("-".into(), |s| format!("{s:.2}")),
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

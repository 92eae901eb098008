//! End to end over a real pseudo-terminal: `sim-device` runs the firmware
//! application on simulated sensors; `monitor`, `status`, `zero`, `tare`
//! and `demo` talk to it as any user would.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

mod common;
use common::{Clocked, bin, json_num};

#[test]
fn monitor_logs_every_reading_without_drops_and_converges() {
    // On the test's clock: the readings are the scenario's at known times
    // however busy the machine.
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let port = dev.port.clone();
    dev.run_to(1.0);
    let dir = std::env::temp_dir().join(format!("elastica-mon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("log.csv");
    // Zero the empty pan first, as a user would (it also cancels the fixed
    // quantisation of a on the rod the sleeve holds still).
    let z = dev.during(&["zero", "--port", &port]);
    assert!(z.status.success(), "{}", String::from_utf8_lossy(&z.stderr));
    // 600 readings at 10 Hz = 60 simulated seconds.
    let now = dev.now();
    let o = dev.client(
        &[
            "monitor",
            "--port",
            &port,
            "--count",
            "600",
            "--rate",
            "10",
            "--csv",
            csv.to_str().unwrap(),
            "--unit",
            "N",
        ],
        now,
        0.05,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("600 readings, 0 dropped"), "{err}");
    assert!(err.contains("(a new file)"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "time_utc,t_s,seq,p2_n,sigma_n,repeat_sigma_n,status,flags,stable,held_n,limit_n,to_balance_m,d_n"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 600);
    // The last plateau of the sequence is 6.3 N on the 6 N pan: net 0.3 N.
    // Every stable reading of its last five seconds within 3 sigma (the
    // zero carries one sigma too).
    let tail = &rows[rows.len() - 50..];
    for r in tail {
        let (p, sd, rep): (f64, f64, f64) = (
            r[3].parse().unwrap(),
            r[4].parse().unwrap(),
            r[5].parse().unwrap(),
        );
        assert!(r[8] == "1" && (p - 0.3).abs() <= 3.0 * sd, "{r:?}");
        assert!(rep > 0.0 && rep < sd, "{r:?}");
        assert!(r[6].split(' ').any(|w| w == "stable"), "{r:?}");
        // Guidance: the sleeve holds less than its 2 N, and the balance of
        // the weight read is somewhere on the rod.
        let (held, limit, to): (f64, f64, f64) = (
            r[9].parse().unwrap(),
            r[10].parse().unwrap(),
            r[11].parse().unwrap(),
        );
        assert!(held.abs() < limit && limit == 2.0, "{r:?}");
        assert!(to.abs() < 0.5, "{r:?}");
    }
    // The wall clock: ISO 8601 in UTC, in order.
    assert!(
        rows[0][0].ends_with('Z') && rows[0][0].contains('T'),
        "{:?}",
        rows[0]
    );
    assert!(rows.windows(2).all(|w| w[0][0] <= w[1][0]));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn status_zero_and_tare_round_trip_through_the_device_and_survive_a_restart() {
    let dir = std::env::temp_dir().join(format!("elastica-zero-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let flash = dir.join("scale.flash");
    let args = [
        "--scenario",
        "step-load",
        "--flash",
        flash.to_str().unwrap(),
    ];
    let run = |cmd: &str, port: &str| {
        bin()
            .args([cmd, "--port", port, "--json"])
            .output()
            .unwrap()
    };
    {
        let mut dev = common::Clocked::start(&args);
        let port = dev.port.clone();
        dev.run_to(3.0); // stable on 6.5 N
        let o = run("status", &port);
        let j = String::from_utf8(o.stdout).unwrap();
        assert!(!j.contains("zeroed") && !j.contains("tared"), "{j}");
        let o = run("zero", &port);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // A zero restarts the stability window: a tare needs it again.
        dev.run_to(4.0);
        let o = run("tare", &port);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = run("status", &port);
        let j = String::from_utf8(o.stdout).unwrap();
        assert!(
            j.contains("zeroed") && j.contains("tared") && j.contains("\"protocol\":2"),
            "{j}"
        );
    }
    // The same flash file: the device comes back zeroed and tared.
    let mut dev = common::Clocked::start(&args);
    let port = dev.port.clone();
    dev.run_to(0.2);
    let o = dev.client(&["status", "--port", &port, "--json"], 0.2, 0.1);
    let j = String::from_utf8(o.stdout).unwrap();
    assert!(
        j.contains("zeroed") && j.contains("tared"),
        "after restart: {j}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A device that goes away mid-stream: monitor ends with one error line
/// (how soon is the link's timeout, a matter for the benchmarks; here
/// only that it does not hang).
#[test]
fn monitor_reports_a_vanished_device() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let mut mon = bin()
        .args(["monitor", "--port", &port])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Streaming: its first reading is out.
    let lines = common::lines_of(&mut mon);
    dev.run_until_lines(&lines, 1, &mut mon);
    dev.kill();
    let o = common::wait_at_most(mon, Duration::from_secs(30));
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{err}");
    assert!(
        err.starts_with("error: ") && err.lines().count() == 1,
        "{err:?}"
    );
}

#[test]
fn demo_summary_matches_the_true_weights() {
    let o = bin()
        .args(["demo", "--speed", "20", "--unit", "N"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(out.matches("within 3 sigma").count(), 5, "{out}");
    // Rounded to the display interval, 0.01 N.
    for w in ["0.20", "0.40", "0.00", "0.30"] {
        assert!(out.contains(w), "{w} missing: {out}");
    }
    // Every placed weight is a real one: nothing below the empty pan, and
    // every stable reading of each plateau within 3 sigma.
    let table: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.contains("placed"))
        .skip(1)
        .collect();
    assert_eq!(table.len(), 5, "{out}");
    for row in table {
        let cols: Vec<&str> = row.split_whitespace().collect();
        let truth: f64 = cols[1].parse().unwrap();
        assert!(truth >= 0.0, "{row}");
        assert_eq!(
            cols[6], cols[8],
            "every stable reading within 3 sigma: {row}"
        );
    }
}

#[test]
fn config_set_survives_a_device_restart_and_garbage_is_shrugged_off() {
    let dir = std::env::temp_dir().join(format!("elastica-flash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let flash = dir.join("scale.flash");
    let f = flash.to_str().unwrap();
    {
        let mut dev = Clocked::start(&["--scenario", "step-load", "--flash", f]);
        let port = dev.port.clone();
        // Garbage from a second writer on the line: rejected by the device.
        {
            use std::io::Write;
            let mut w = std::fs::OpenOptions::new().write(true).open(&port).unwrap();
            let junk: Vec<u8> = (0..300u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 11) as u8)
                .chain([0])
                .collect();
            w.write_all(&junk).unwrap();
        }
        let o = dev.during(&[
            "config",
            "set",
            "--port",
            &port,
            "scale_interval_n",
            "0.02",
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            json_num(&String::from_utf8(o.stdout).unwrap(), "value"),
            0.02
        );
    }
    let mut dev = Clocked::start(&["--scenario", "step-load", "--flash", f]);
    let port = dev.port.clone();
    assert_eq!(dev.config_value("scale_interval_n"), 0.02, "not persisted");
    let o = dev.during(&["config", "get", "--port", &port, "nonsense"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn config_push_then_pull_round_trips() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let dir = std::env::temp_dir().join(format!("elastica-push-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("in.toml");
    std::fs::write(
        &src,
        "b_nm2 = 0.0987\nscale_interval_n = 0.005\npsie_offset_rad = -0.002\n",
    )
    .unwrap();
    let o = dev.during(&["config", "push", "--port", &port, src.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("out.toml");
    let o = dev.during(&["config", "pull", "--port", &port, out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t: toml::Table = std::fs::read_to_string(&out).unwrap().parse().unwrap();
    assert_eq!(t["b_nm2"].as_float(), Some(0.0987));
    assert_eq!(t["scale_interval_n"].as_float(), Some(0.005));
    assert!((t["psie_offset_rad"].as_float().unwrap() + 0.002).abs() < 1e-9);
    assert_eq!(t["p1_n"].as_float(), Some(5.0));
    // The shipped sample file is accepted as it is.
    let sample = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/instrument.example.toml"
    );
    let o = dev.during(&["config", "push", "--port", &port, sample]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn monitor_reconnects_when_the_device_comes_back() {
    let dir = std::env::temp_dir().join(format!("elastica-link-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join("scale");
    let l = link.to_str().unwrap();
    // On the test's clocks: each device's time runs only while monitor
    // streams from it.
    let mut first = Clocked::start(&["--scenario", "step-load", "--link", l]);
    let mut mon = bin()
        .args([
            "monitor",
            "--port",
            l,
            "--reconnect",
            "--count",
            "40",
            "--rate",
            "10",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Streaming: a first reading out; then the device goes away, and
    // monitor says it is reconnecting before the device comes back.
    let lines = common::lines_of(&mut mon);
    first.run_until_lines(&lines, 1, &mut mon);
    first.kill();
    let mut errs = std::io::BufReader::new(mon.stderr.take().unwrap());
    let mut err = common::wait_for_line(&mut errs, "reconnecting");
    let mut second = Clocked::start(&["--scenario", "step-load", "--link", l]);
    second.wait_request(elastica_proto::kind::STREAM_START);
    assert!(
        second.run_while(&mut mon, 0.0, 0.05, 300.0),
        "monitor still runs"
    );
    let o = common::wait_at_most(mon, Duration::from_secs(60));
    std::io::Read::read_to_string(&mut errs, &mut err).unwrap();
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("reconnecting") && err.contains("reconnected") && err.contains("40 readings"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Parses `key   value unit` lines of the text report.
fn value(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.split_whitespace().next() == Some(key))
        .unwrap_or_else(|| panic!("{key} missing: {text}"));
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

/// A virtual instrument on the calibration scenario, and `calibrate --auto`
/// over the 0, 1, 2, 5 N plateaus on the 6 N pan fitting `fit`: the device
/// (still running), the TOML file written, and the output.
fn calibrate_on_the_scenario(
    fit: &str,
) -> (Clocked, String, std::path::PathBuf, std::process::Output) {
    // The device's time runs from 0 once calibrate streams, however long
    // a busy machine takes it to get there.
    let mut dev = Clocked::start(&["--scenario", "calibration"]);
    let port = dev.port.clone();
    let dir = std::env::temp_dir().join(format!(
        "elastica-cal-{}-{}",
        fit.replace(',', "-"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("calibration.toml");
    // The 6 N pan given as its mass at the device's (standard) gravity.
    let o = dev.client(
        &[
            "calibrate",
            "--port",
            &port,
            "--weights",
            "0,1N,2N,5N",
            "--pan",
            "611.8297277867571g",
            "--auto",
            "--fit",
            fit,
            "--out",
            out.to_str().unwrap(),
        ],
        0.0,
        0.05,
    );
    (dev, port, out, o)
}

#[test]
fn calibrate_recovers_b_and_offsets_and_the_weights_follow() {
    // True B 0.104 N m^2, offsets +0.012 and -0.015 rad (sim scenario
    // "calibration"); the device starts from B = 0.1 and zero offsets.
    let (mut dev, port, out, o) = calibrate_on_the_scenario("b,offsets");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let count = std::f64::consts::TAU / 16384.0;
    assert!((value(&text, "b_nm2") / 0.104 - 1.0).abs() < 1e-3, "{text}");
    assert!(
        (value(&text, "psi0_offset_rad") - 0.012).abs() < count,
        "{text}"
    );
    assert!(
        (value(&text, "psie_offset_rad") + 0.015).abs() < count,
        "{text}"
    );
    assert!(std::fs::read_to_string(&out).unwrap().contains("b_nm2 = "));
    // The dated report beside it, and the history it was appended to.
    let err = String::from_utf8_lossy(&o.stderr);
    // Off a terminal the progress is in lines, with the limit stated.
    assert!(
        err.contains(
            "4 plateaus of 2 s of steady readings each; at most 600 s for each (--timeout-s)"
        ),
        "{err}"
    );
    assert!(
        err.contains("plateau 4 of 4: 5 N added, taken after"),
        "{err}"
    );
    assert!(
        err.contains("b_nm2") && err.contains("1e-1 -> 1.0"),
        "what it stored: {err}"
    );
    let dir = out.parent().unwrap();
    let report = text
        .lines()
        .find_map(|l| l.strip_prefix("report"))
        .map(str::trim)
        .unwrap_or_else(|| panic!("{text}"));
    let md = std::fs::read_to_string(report).unwrap();
    for want in [
        "# Calibration of elastica arm scale",
        "Local gravity the masses were weighed at: 9.80665 m/s^2",
        "Empty pan: 611.8297277867571 g (6.000000 N)",
        "| 2 | 1 N | 7.000000 |",
        "| B (N m^2) | 1.000000000e-1 | 1.0",
        "| `calibration_gravity_mps2` | 0e0 | 9.80665e0 |",
    ] {
        assert!(md.contains(want), "{want:?} missing:\n{md}");
    }
    let history = std::fs::read_to_string(dir.join("calibration-history.csv")).unwrap();
    assert_eq!(
        history.lines().count(),
        2,
        "a header and this calibration: {history}"
    );
    assert!(
        history
            .lines()
            .nth(1)
            .unwrap()
            .contains(",9.80665,1e-1,1.0"),
        "{history}"
    );
    // After calibration the device reads the 11 N on the pan within 3 sigma.
    let now = dev.now();
    let o = dev.client(
        &[
            "monitor", "--port", &port, "--count", "5", "--json", "--unit", "N",
        ],
        now,
        0.05,
    );
    let out = String::from_utf8(o.stdout).unwrap();
    let (p, s) = (json_num(&out, "p2_n"), json_num(&out, "sigma_n"));
    assert!((p - 11.0).abs() <= 3.0 * s, "{out}");
    std::fs::remove_file(&out).ok();
}

#[test]
fn calibrate_refuses_implausible_residuals() {
    // Wrong weights (the pan is 6 N, not 2): the fit cannot match.
    let mut dev = Clocked::start(&["--scenario", "calibration"]);
    let port = dev.port.clone();
    let out = std::env::temp_dir().join(format!("elastica-cal-bad-{}.toml", std::process::id()));
    let o = dev.client(
        &[
            "calibrate",
            "--port",
            &port,
            "--weights",
            "0,3,1,9",
            "--pan-n",
            "2",
            "--auto",
            "--out",
            out.to_str().unwrap(),
        ],
        0.0,
        0.05,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("residuals implausible"),
        "{err}"
    );
}

/// Reads "N readings, D dropped, R garbage runs rejected" from monitor's
/// stderr.
fn link_counts(err: &str) -> (u64, u64, u64) {
    let line = err
        .lines()
        .find(|l| l.contains("garbage runs rejected"))
        .unwrap_or_else(|| panic!("no summary in {err}"));
    let n: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    (n[0], n[1], n[2])
}

#[test]
fn garbage_and_corrupted_frames_from_the_device_are_rejected_and_counted() {
    // A fault every 0.5 simulated s: garbage bursts and frames with a
    // flipped bit, alternately.
    let mut dev = Clocked::start(&["--scenario", "step-load", "--line-noise-every-s", "0.5"]);
    let port = dev.port.clone();
    let o = dev.client(
        &["monitor", "--port", &port, "--count", "150", "--rate", "10"],
        0.0,
        0.05,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let (n, dropped, rejected) = link_counts(&err);
    assert_eq!(n, 150, "{err}");
    // ~15 s streamed: ~15 corrupted frames (each a gap in the sequence
    // numbers) and ~15 bursts, every one a rejected run.
    assert!((8..=24).contains(&dropped), "{err}");
    assert!(rejected >= 2 * dropped - 2, "{err}");
    drop(dev);
    // The clean line for comparison: nothing dropped, nothing rejected.
    // The device has run a little before monitor opens its port, so that
    // whatever it wrote at its start is on the line already and drained.
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    dev.run_to(0.1);
    let o = dev.client(
        &["monitor", "--port", &port, "--count", "50", "--rate", "10"],
        0.1,
        0.05,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(link_counts(&err), (50, 0, 0), "{err}");
}

#[test]
fn calibrate_can_fit_alpha_and_says_how_well() {
    // The calibration scenario's true alpha is the device's 30 deg: fitted
    // with B and the offsets it must come back within 3 of its sigma, and
    // B and the offsets likewise.
    let (_dev, port, out, o) = calibrate_on_the_scenario("b,offsets,alpha");
    let text = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}\n{err}");
    let check = |key: &str, sigma_key: &str, truth: f64| {
        let (v, s) = (value(&text, key), value(&text, sigma_key));
        assert!(
            s > 0.0 && (v - truth).abs() <= 3.0 * s,
            "{key}: {v} +- {s} vs {truth}\n{text}"
        );
    };
    check("alpha_rad", "alpha_sigma_rad", 30f64.to_radians());
    check("b_nm2", "b_sigma_nm2", 0.104);
    check("psi0_offset_rad", "psi0_offset_sigma_rad", 0.012);
    check("psie_offset_rad", "psie_offset_sigma_rad", -0.015);
    // With four weights alpha is loose, and the tool says so.
    assert!(err.contains("alpha is poorly determined"), "{err}");
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .contains("alpha_rad = ")
    );
    std::fs::remove_file(&out).ok();
    // Three weights cannot determine alpha: refused before any work.
    let o = bin()
        .args([
            "calibrate",
            "--port",
            &port,
            "--weights",
            "0,1,2",
            "--pan-n",
            "6",
            "--fit",
            "alpha",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("four weights"));
}

#[test]
fn monitor_exits_cleanly_on_ctrl_c_and_loses_no_line() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let csv = std::env::temp_dir().join(format!("elastica-int-{}.csv", std::process::id()));
    let mut mon = bin()
        .args(["monitor", "--port", &port, "--rate", "50"])
        .arg("--csv")
        .arg(&csv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // 25 readings out, then Ctrl-C.
    let lines = common::lines_of(&mut mon);
    dev.run_until_lines(&lines, 25, &mut mon);
    let k = Command::new("kill")
        .args(["-INT", &mon.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    // The device's time runs on while monitor stops (as a device does).
    let now = dev.now();
    assert!(
        dev.run_while(&mut mon, now, 0.01, now + 30.0),
        "monitor still runs"
    );
    let o = common::wait_at_most(mon, Duration::from_secs(30));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "exit {:?}: {err}", o.status);
    let (n, dropped, _) = link_counts(&err);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    // Every reading counted is in the file, whole, ending in a newline.
    assert!(n > 20, "{err}");
    assert_eq!(rows.len() as u64, n, "{err}");
    assert!(text.ends_with('\n'));
    assert!(rows.iter().all(|r| r.split(',').count() == 13), "{text}");
    assert_eq!(dropped, 0);
    std::fs::remove_file(&csv).ok();
}

#[test]
fn sim_device_takes_parameter_overrides_and_refuses_bad_ones() {
    let dir = std::env::temp_dir().join(format!("elastica-par-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The device comes calibrated to the simulated scale: its B is the
    // file's, and it weighs the 6 N pan right on either rod.
    let run = |extra: &[&str]| {
        let mut args = vec!["--scenario", "step-load"];
        args.extend_from_slice(extra);
        let mut dev = common::Clocked::start(&args);
        let port = dev.port.clone();
        dev.run_to(1.0);
        let o = dev.client(
            &[
                "monitor", "--port", &port, "--count", "5", "--json", "--unit", "N",
            ],
            1.0,
            0.1,
        );
        let out = String::from_utf8(o.stdout).unwrap();
        let p2 = json_num(&out, "p2_n");
        let o = bin()
            .args(["config", "get", "--port", &port, "b_nm2", "--json"])
            .output()
            .unwrap();
        (p2, String::from_utf8(o.stdout).unwrap())
    };
    let stiff = dir.join("stiff.toml");
    std::fs::write(&stiff, "b_nm2 = 0.13\n").unwrap();
    let ((plain, b_plain), (changed, b_changed)) =
        (run(&[]), run(&["--params", stiff.to_str().unwrap()]));
    assert_eq!(json_num(&b_plain, "value"), 0.1, "{b_plain}");
    assert_eq!(json_num(&b_changed, "value"), 0.13, "{b_changed}");
    // The pan (6 N) or the pan with the step's 0.5 N, on either rod.
    let right = |p: f64| (p - 6.0).abs() < 0.05 || (p - 6.5).abs() < 0.05;
    assert!(right(plain) && right(changed), "{plain} vs {changed}");
    // A bad file: exit 2, one line, and no port line.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "no_such_parameter = 1\n").unwrap();
    let o = bin()
        .args(["sim-device", "--params", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such_parameter"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Writes raw bytes to the device's line, as another program on the port
/// would, and goes away without reading.
fn scribble(port: &str, bytes: &[u8]) {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new().write(true).open(port).unwrap();
    f.write_all(bytes).unwrap();
}

/// Another process's request whose reply it never read, then stray bytes:
/// neither reaches the next command (each of 10 tries).
#[test]
fn a_stale_reply_or_a_stray_byte_does_not_reach_the_next_command() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let alpha = 30f64.to_radians();
    for i in 0..10 {
        // A GetConfig b_nm2 from "another process" (sequence number 1, as
        // every process used to start), left unread.
        let mut buf = [0u8; elastica_proto::MAX_ENCODED];
        let n = elastica_proto::encode(
            &elastica_proto::Frame {
                seq: 1 + i,
                msg: elastica_proto::Message::GetConfig {
                    key: elastica_proto::config_key::B_NM2,
                },
            },
            &mut buf,
        )
        .unwrap();
        scribble(&port, &buf[..n]);
        // A stray byte with no delimiter after it.
        scribble(&port, b"x");
        let o = dev.during(&["config", "get", "--port", &port, "alpha_rad", "--json"]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "try {i}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let value = json_num(&out, "value");
        assert_eq!(value, alpha, "try {i}: alpha_rad, not B's value");
    }
}

/// Exit codes: 2 for bad input the host or the device refuses, 4 for the
/// port or the device.
#[test]
fn exit_codes_tell_bad_input_from_a_missing_device() {
    let code = |args: &[&str]| bin().args(args).output().unwrap().status.code();
    assert_eq!(
        code(&["status", "--port", "/dev/elastica-no-such-port"]),
        Some(4)
    );
    assert_eq!(code(&["status", "--port", "/dev/null"]), Some(4));
    assert_eq!(
        code(&["monitor", "--port", "/dev/null", "--rate", "0"]),
        Some(2)
    );
    assert_eq!(
        code(&["monitor", "--port", "/dev/null", "--rate", "5000"]),
        Some(2)
    );
    for bad in ["nan", "inf", "-0.01", "0"] {
        assert_eq!(
            code(&[
                "config",
                "set",
                "--port",
                "/dev/null",
                "scale_interval_n",
                bad
            ]),
            Some(2),
            "{bad}"
        );
    }
    // A value the key's range allows but the whole configuration does not
    // (a lever arm of 1e-3 m with B = 0.1: B/(P1 lbar^2) = 2e4): the device
    // refuses it, exit 2, and nothing changes.
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    assert_eq!(
        dev.during(&["config", "set", "--port", &port, "lbar_m", "0.001"])
            .status
            .code(),
        Some(2)
    );
    let o = dev.during(&["config", "get", "--port", &port, "lbar_m", "--json"]);
    assert_eq!(json_num(&String::from_utf8_lossy(&o.stdout), "value"), 0.5);
}

/// A flash file cut short (slot 0 intact) or one byte too long keeps its
/// calibration, says so, and is not wiped by the next save.
#[test]
fn a_flash_file_of_the_wrong_size_keeps_its_calibration() {
    let dir = std::env::temp_dir().join(format!("elastica-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, cut) in [("short", Some(1024usize)), ("long", None)] {
        let flash = dir.join(format!("{name}.flash"));
        let f = flash.to_str().unwrap();
        {
            let mut dev = Clocked::start(&["--scenario", "step-load", "--flash", f]);
            let port = dev.port.clone();
            let o = dev.during(&["config", "set", "--port", &port, "scale_interval_n", "0.02"]);
            assert!(o.status.success());
        }
        let mut bytes = std::fs::read(&flash).unwrap();
        match cut {
            Some(n) => bytes.truncate(n),
            None => bytes.push(0x55),
        }
        std::fs::write(&flash, &bytes).unwrap();
        // The device's first line on stderr is the warning.
        let (mut dev, err) = Clocked::start_with_stderr(&["--scenario", "step-load", "--flash", f]);
        let port = dev.port.clone();
        let mut err = BufReader::new(err);
        let mut warning = String::new();
        err.read_line(&mut warning).unwrap();
        assert!(warning.contains("bytes, not 2048"), "{name}: {warning}");
        // Reported as damage in the status and SelfTest, until a save.
        let o = dev.during(&["status", "--port", &port, "--json"]);
        let s = String::from_utf8_lossy(&o.stdout);
        assert!(s.contains("store_damaged"), "{name}: {s}");
        assert!(
            (dev.config_value("scale_interval_n") == 0.02),
            "{name}: calibration lost"
        );
        // A save (the zero) goes beside the good record, not over it.
        let o = dev.during(&["config", "set", "--port", &port, "stable_band_e", "1.5"]);
        assert!(o.status.success());
        assert!((dev.config_value("scale_interval_n") == 0.02), "{name}");
        assert_eq!(
            std::fs::read(&flash).unwrap().len(),
            2048,
            "{name}: size restored"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

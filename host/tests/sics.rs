//! MT-SICS over a real pseudo-terminal against the virtual instrument, as
//! lab software sees it: every implemented command's exact reply, text and
//! the host tool taking turns on one running device, a half line before a
//! host command, 10,000 random lines each answered once, grams against the
//! simulated truth and the local gravity key; and the logs a lab keeps
//! (CSV appended, JSON that parses for every scenario).

mod common;
use common::{Clocked, bin, json_num};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// A client on the device's line speaking MT-SICS.
struct Client {
    port: Box<dyn serialport::SerialPort>,
    pending: Vec<u8>,
}

impl Client {
    /// Opens the line (exclusively, as the host tool does: the two take
    /// turns, each closing the port before the other opens it).
    fn open(path: &str) -> Client {
        let port = serialport::new(path, 9600)
            .timeout(Duration::from_millis(10))
            .open()
            .unwrap();
        Client {
            port,
            pending: Vec::new(),
        }
    }

    /// The next text line (CR LF kept), skipping binary frames; `None`
    /// after `timeout` without one.
    fn line(&mut self, timeout: Duration) -> Option<String> {
        let t0 = Instant::now();
        loop {
            while let Some(i) = self.pending.iter().position(|&b| b == b'\n' || b == 0) {
                let run: Vec<u8> = self.pending.drain(..=i).collect();
                if run.ends_with(b"\r\n")
                    && run[..run.len() - 2]
                        .iter()
                        .all(|c| (0x20..0x7F).contains(c))
                {
                    return Some(String::from_utf8(run).unwrap());
                }
            }
            if t0.elapsed() > timeout {
                return None;
            }
            let mut buf = [0u8; 256];
            match self.port.read(&mut buf) {
                Ok(n) => self.pending.extend_from_slice(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(e) => panic!("read: {e}"),
            }
        }
    }

    fn write(&mut self, bytes: &[u8]) {
        self.port.write_all(bytes).unwrap();
    }

    /// Sends a command line; its reply (every line of I0's).
    fn ask(&mut self, cmd: &str) -> Vec<String> {
        self.write(format!("{cmd}\r\n").as_bytes());
        self.replies(cmd)
    }

    /// The reply to a command just sent: one line (I0: until its A line).
    fn replies(&mut self, cmd: &str) -> Vec<String> {
        let mut out = Vec::new();
        loop {
            let l = self
                .line(Duration::from_secs(12))
                .unwrap_or_else(|| panic!("no reply to {cmd:?} (so far {out:?})"));
            let more = l.starts_with("I0 B");
            out.push(l);
            if !more {
                return out;
            }
        }
    }

    /// Sends a command that must get exactly one line.
    fn one(&mut self, cmd: &str) -> String {
        let r = self.ask(cmd);
        assert_eq!(r.len(), 1, "{cmd}: {r:?}");
        r.into_iter().next().unwrap()
    }

    /// Sends a command line to `dev`, standing at `from_s`, and runs its
    /// simulated time on in steps of 0.1 s until the one-line reply comes
    /// (a command that waits for stability, after a zero or a new
    /// configuration), at most 10 s on. The reply, and the time reached.
    fn one_clocked(&mut self, dev: &mut Clocked, cmd: &str, from_s: f64) -> (String, f64) {
        self.write(format!("{cmd}\r\n").as_bytes());
        let mut t = from_s;
        loop {
            if let Some(l) = self.line(Duration::from_millis(50)) {
                return (l, t);
            }
            assert!(t < from_s + 10.0, "no reply to {cmd:?} by {t} s");
            t += 0.1;
            dev.run_to(t);
        }
    }

    /// Discards what is on the line.
    fn drain(&mut self) {
        while self.line(Duration::from_millis(100)).is_some() {}
        self.pending.clear();
    }
}

/// `<id> <status> <value right-aligned in 10> <unit>`: the value.
fn weight(line: &str, id: &str, status: char, unit: &str) -> f64 {
    let head = format!("{id} {status} ");
    let tail = format!(" {unit}\r\n");
    assert!(
        line.starts_with(&head) && line.ends_with(&tail),
        "{line:?} is not `{head}<value> {unit}`"
    );
    let field = &line[head.len()..line.len() - tail.len()];
    assert_eq!(field.len(), 10, "a 10-character field: {line:?}");
    field.trim_start().parse().unwrap()
}

/// A well-formed MT-SICS reply line.
fn well_formed(l: &str) -> bool {
    let Some(body) = l.strip_suffix("\r\n") else {
        return false;
    };
    if !body.bytes().all(|c| (0x20..0x7F).contains(&c)) {
        return false;
    }
    let mut w = body.split(' ');
    match (w.next(), w.next()) {
        (Some("ES" | "ET" | "EL"), None) => true,
        (Some(id), Some(st)) => {
            [
                "I0", "I1", "I2", "I3", "I4", "I5", "S", "Z", "ZI", "T", "TI", "TA", "TAC",
            ]
            .contains(&id)
                && ["A", "B", "S", "D", "I", "L", "+", "-"].contains(&st)
        }
        _ => false,
    }
}

fn run_ok(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn every_command_answers_in_the_manuals_format() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence", "--seed", "3"]);
    let port = dev.port.clone();
    let mut c = Client::open(&port);
    dev.run_to(1.2); // settled on the 6 N pan (6.2 N from 2 s)
    let i0 = c.ask("I0");
    assert_eq!(i0.len(), 16, "{i0:?}");
    assert_eq!(i0[0], "I0 B 0 \"I0\"\r\n");
    assert_eq!(i0[15], "I0 A 1 \"TAC\"\r\n");
    assert_eq!(c.one("I1"), "I1 A \"0\" \"1.00\" \"1.00\" \"\" \"\"\r\n");
    assert_eq!(c.one("I2"), "I2 A \"elastica-arm-scale 1224 g\"\r\n");
    assert_eq!(c.one("I3"), "I3 A \"0.6.0\"\r\n");
    // The device id of the virtual instrument: 0x0E1A5000 | seed.
    assert_eq!(c.one("I4"), "I4 A \"000000000E1A5003\"\r\n");
    assert_eq!(c.one("I5"), "I5 A \"EAS-0.6.0\"\r\n");
    let s = weight(&c.one("S"), "S", 'S', "g");
    // The 6 N pan, or the 6.2 N the sequence places at 2 s.
    assert!(
        (s - 611.8).abs() <= 1.5 || (s - 632.2).abs() <= 1.5,
        "{s} g on the 6 N pan"
    );
    let si = c.one("SI");
    assert!(si.starts_with("S S ") || si.starts_with("S D "), "{si}");
    assert_eq!(c.one("Z"), "Z A\r\n");
    let zi = c.one("ZI");
    assert!(zi == "ZI S\r\n" || zi == "ZI D\r\n", "{zi}");
    // T waits for the stability ZI restarted, then tares.
    let (t_line, now) = c.one_clocked(&mut dev, "T", 1.2);
    let t = weight(&t_line, "T", 'S', "g");
    assert!(t.abs() <= 2.0, "{t}");
    assert_eq!(weight(&c.one("TA"), "TA", 'A', "g"), t);
    assert_eq!(c.one("TA 12.4 g"), format!("TA A {:>10} g\r\n", 12));
    assert_eq!(c.one("TA 0.2 N"), format!("TA A {:>10} g\r\n", 20));
    assert_eq!(c.one("TA 12 lb"), "EL\r\n");
    let ti = c.one("TI");
    assert!(ti.starts_with("TI S ") || ti.starts_with("TI D "), "{ti}");
    assert_eq!(c.one("TAC"), "TAC A\r\n");
    assert_eq!(c.one("TA"), format!("TA A {:>10} g\r\n", 0));
    assert_eq!(c.one("@"), "I4 A \"000000000E1A5003\"\r\n");
    assert_eq!(c.one("XYZ"), "ES\r\n");
    c.write(b"S\x80\r\n");
    assert_eq!(c.replies("S\\x80"), ["ET\r\n"]);
    // SIR: a reading every 100 ms of the device's time until the next
    // command (S I while the instrument restarted by @ has no weight yet).
    c.write(b"SIR\r\n");
    let mut n = 0;
    for i in 1..=10 {
        dev.run_to(now + 0.1 * i as f64);
        while let Some(l) = c.line(Duration::from_millis(20)) {
            assert!(
                l.starts_with("S S ") || l.starts_with("S D ") || l == "S I\r\n",
                "{l}"
            );
            n += 1;
        }
    }
    assert!(
        (9..=11).contains(&n),
        "{n} readings in 1 s of the device's time"
    );
    c.write(b"I4\r\n");
    // Readings already on their way, then the I4 reply, then silence
    // while the device's time runs on.
    loop {
        let l = c.line(Duration::from_secs(2)).expect("I4's reply");
        if l.starts_with("I4 A") {
            break;
        }
    }
    dev.run_to(now + 1.5);
    assert!(c.line(Duration::from_millis(50)).is_none(), "SIR stopped");
    drop(c);
    // The host tool's own command prints the same lines.
    let out = run_ok(&["sics", "--port", &port, "I4"]);
    assert_eq!(out, "I4 A \"000000000E1A5003\"\n");
    let o = bin()
        .args(["sics", "--port", &port, "NOPE"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "ES is a refusal");
}

#[test]
fn text_and_the_host_tool_take_turns_on_one_running_device() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    dev.run_to(1.2); // settled on the 6 N pan (6.5 N from 2 s)
    {
        let mut c = Client::open(&port);
        weight(&c.one("SI"), "S", 'S', "g");
        assert!(c.one("I4").starts_with("I4 A"));
    }
    let o = dev.client(&["status", "--port", &port, "--json"], 1.2, 0.1);
    let st = String::from_utf8(o.stdout).unwrap();
    assert!(json_num(&st, "weight_g") > 600.0, "{st}");
    {
        let mut c = Client::open(&port);
        c.drain();
        assert!(c.one("I4").starts_with("I4 A"));
        // A half line, then the host tool: its request goes through.
        c.write(b"S");
    }
    let o = dev.client(&["status", "--port", &port, "--json"], 2.2, 0.1);
    let st = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        json_num(&st, "protocol"),
        f64::from(elastica_proto::VERSION),
        "{st}"
    );
    let cfg = run_ok(&["config", "get", "--port", &port, "b_nm2", "--json"]);
    assert_eq!(json_num(&cfg, "value"), 0.1);
    let mut c = Client::open(&port);
    c.drain();
    dev.run_to(4.0); // settled on 6.5 N
    weight(&c.one("SI"), "S", 'S', "g");
}

#[test]
fn ten_thousand_random_lines_each_get_one_well_formed_reply() {
    // Started on the test's clock, then on the wall's at 10x: S, Z and
    // T wait for stability as they do at the bench.
    let mut dev = Clocked::start(&["--scenario", "step-load", "--speed", "10"]);
    let port = dev.port.clone();
    dev.run_to(3.0);
    dev.free();
    let mut c = Client::open(&port);
    c.drain();
    // A fixed xorshift: the same 10,000 lines every run. A third are
    // commands (with parameters right or wrong), a third printable junk, a
    // third any bytes but CR and LF (0x00, a frame's delimiter, included).
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    const COMMANDS: [&str; 22] = [
        "S",
        "SI",
        "SIR",
        "Z",
        "ZI",
        "T",
        "TI",
        "TA",
        "TAC",
        "I0",
        "I1",
        "I2",
        "I3",
        "I4",
        "I5",
        "@",
        "TA 5 g",
        "TA 3.25 N",
        "TA 9 lb",
        "TA -1 g",
        "TA 99999 g",
        "s",
    ];
    let mut kinds = std::collections::BTreeMap::new();
    for i in 0..10_000 {
        let kind = next() % 3;
        let len = (next() % 24) as usize;
        let mut line: Vec<u8> = match kind {
            0 => COMMANDS[(next() % COMMANDS.len() as u64) as usize]
                .as_bytes()
                .to_vec(),
            1 => (0..len).map(|_| (0x20 + next() % 95) as u8).collect(),
            _ => (0..len)
                .map(|_| match (next() >> 8) as u8 {
                    b'\r' | b'\n' => b'x',
                    b => b,
                })
                .collect(),
        };
        let text = String::from_utf8_lossy(&line).into_owned();
        line.extend_from_slice(b"\r\n");
        c.write(&line);
        let r = c.replies(&text);
        let head = r[0].split(' ').next().unwrap().trim_end().to_string();
        *kinds.entry(head).or_insert(0) += 1;
        for l in &r {
            assert!(well_formed(l), "line {i} {text:?}: {l:?}");
        }
        if text == "SIR" {
            // The next command stops the readings.
            c.write(b"I4\r\n");
            while !c.line(Duration::from_secs(2)).unwrap().starts_with("I4") {}
        }
    }
    // Every kind of answer came up.
    for k in [
        "ES", "ET", "EL", "S", "Z", "ZI", "T", "TI", "TA", "TAC", "I0", "I4",
    ] {
        assert!(kinds.contains_key(k), "{kinds:?}");
    }
    // And the device still streams to the host tool.
    drop(c);
    let o = bin()
        .args(["monitor", "--port", &port, "--count", "20", "--rate", "20"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("20 readings, 0 dropped"),
        "{err}"
    );
}

#[test]
fn grams_match_the_true_mass_and_follow_the_gravity_key() {
    // step-load: the 6 N pan, 6.5 N from 2 s on.
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    dev.run_to(4.0);
    let mut c = Client::open(&port);
    let g0 = 9.806_65;
    let s = weight(&c.one("S"), "S", 'S', "g");
    let truth = 6.5 / g0 * 1000.0;
    drop(c);
    let o = dev.client(&["status", "--port", &port, "--json"], 4.0, 0.1);
    let st = String::from_utf8(o.stdout).unwrap();
    let sigma = json_num(&st, "sigma_g");
    // The reading's sigma, and the rounding to the 1 g display interval.
    assert!(
        (s - truth).abs() <= 3.0 * sigma + 0.5,
        "S read {s} g, the truth is {truth:.2} g (sigma {sigma:.2} g)"
    );
    assert!(
        (json_num(&st, "weight_g") - truth).abs() <= 3.0 * sigma,
        "{st}"
    );
    // At the equator's 9.7803 m/s^2 the same weight is more mass.
    run_ok(&["config", "set", "--port", &port, "gravity_mps2", "9.7803"]);
    let mut c = Client::open(&port);
    // The new configuration rebuilds the tables: S waits for them.
    let (s2, now) = c.one_clocked(&mut dev, "S", 5.0);
    let s2 = weight(&s2, "S", 'S', "g");
    let truth2 = 6.5 / 9.7803 * 1000.0;
    assert!(
        (s2 - truth2).abs() <= 3.0 * sigma + 0.5,
        "{s2} g vs {truth2:.2} g"
    );
    assert!(s2 > s, "{s2} g at 9.7803 after {s} g at 9.80665");
    // And in kilograms when the display unit says so.
    drop(c);
    run_ok(&["config", "set", "--port", &port, "display_unit", "kg"]);
    let mut c = Client::open(&port);
    let (kg, _) = c.one_clocked(&mut dev, "S", now);
    let kg = weight(&kg, "S", 'S', "kg");
    assert!((kg - truth2 / 1000.0).abs() <= 0.002, "{kg} kg");
    let i2 = c.one("I2");
    assert_eq!(
        i2, "I2 A \"elastica-arm-scale 1.227 kg\"\r\n",
        "12 N at 9.7803"
    );
}

#[test]
fn csv_appends_and_json_parses_for_every_scenario() {
    // On the test's clock: every reading at its simulated time, however
    // busy the machine.
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let port = dev.port.clone();
    let dir = std::env::temp_dir().join(format!("elastica-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("log.csv");
    let mut log = |n: &str| {
        let now = dev.now();
        let o = dev.client(
            &[
                "monitor",
                "--port",
                &port,
                "--count",
                n,
                "--csv",
                csv.to_str().unwrap(),
            ],
            now,
            0.05,
        );
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(log("15").contains("a new file"));
    let first = std::fs::read_to_string(&csv).unwrap();
    assert!(log("10").contains("appending to"));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with(&first), "the earlier rows are kept");
    assert_eq!(text.lines().count(), 1 + 15 + 10);
    assert_eq!(text.matches("time_utc").count(), 1, "one header");
    drop(dev);
    // JSON: every line of every scenario parses; out of range the weight
    // is null, never a number or a non-JSON token.
    for name in elastica_sim::NAMES {
        let mut dev = Clocked::start(&["--scenario", name]);
        let port = dev.port.clone();
        let o = dev.client(
            &[
                "monitor", "--port", &port, "--count", "60", "--rate", "10", "--json",
            ],
            0.0,
            0.05,
        );
        assert!(o.status.success(), "{name}: {o:?}");
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        let mut nulls = 0;
        for l in out.lines() {
            let v: serde_json::Value =
                serde_json::from_str(l).unwrap_or_else(|e| panic!("{name}: {e}: {l}"));
            let words: Vec<&str> = v["status"]
                .as_array()
                .unwrap()
                .iter()
                .map(|w| w.as_str().unwrap())
                .collect();
            let no_weight = words.contains(&"no_weight");
            assert_eq!(v["p2_g"].is_null(), no_weight, "{name}: {l}");
            assert_eq!(v["sigma_g"].is_null(), no_weight, "{name}: {l}");
            nulls += no_weight as u32;
            if words.contains(&"over_range") || words.contains(&"under_range") {
                assert!(v["p2_g"].is_null(), "{name}: {l}");
            }
        }
        if name == "overload" || name == "below-range" {
            assert!(nulls > 0, "{name} goes out of range within 6 s: {out}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

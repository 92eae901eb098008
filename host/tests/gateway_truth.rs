//! The gateway tells the truth about the instrument, on the test's clocks
//! (the device's and the gateway's, both driven): a reading is served as
//! current only while it is fresh; a device killed or stopped is said at
//! once on every interface (HTTP 503 `instrument_lost`, MT-SICS `S I`,
//! `event: lost` on the streams, `sics` exit 4); the port is reopened when
//! a device is back behind it and the stream restarted after a Reset; the
//! settings the interfaces show by follow every change; a configuration
//! change is one client's; no web page can change anything.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::result_large_err
)]

mod common;
use common::gateway::{Gateway, post_json, put_json, serve, status};
use common::{Clocked, run, run_clock, signal, text};
use elastica_proto::{Frame, MAX_ENCODED, Message, encode, kind};
use std::io::{BufRead, BufReader, Read, Write};
use std::time::{Duration, Instant};

/// `/api/reading`: its status and body.
fn reading(g: &Gateway) -> (u16, serde_json::Value) {
    match ureq::get(&format!("{}/api/reading", g.http)).call() {
        Ok(r) => (200, r.into_json().unwrap()),
        Err(ureq::Error::Status(c, r)) => (c, r.into_json().unwrap()),
        Err(e) => panic!("{e}"),
    }
}

/// Asks `until` again and again until it holds (at most 30 s: a guard
/// against a hang, not a timing the test relies on).
fn eventually<T>(what: &str, mut until: impl FnMut() -> Option<T>) -> T {
    let t0 = Instant::now();
    loop {
        if let Some(v) = until() {
            return v;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "never: {what}");
        std::thread::yield_now();
    }
}

/// One MT-SICS connection to the gateway.
struct Sics {
    w: std::net::TcpStream,
    r: BufReader<std::net::TcpStream>,
}

impl Sics {
    fn connect(g: &Gateway) -> Sics {
        let s = std::net::TcpStream::connect(&g.sics).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        Sics {
            w: s.try_clone().unwrap(),
            r: BufReader::new(s),
        }
    }

    fn ask(&mut self, line: &str) -> String {
        self.w.write_all(format!("{line}\r\n").as_bytes()).unwrap();
        let mut reply = String::new();
        self.r.read_line(&mut reply).unwrap();
        reply.trim_end().to_string()
    }
}

/// The event names of `/api/stream` as they come, on a channel.
fn stream_events(g: &Gateway) -> std::sync::mpsc::Receiver<String> {
    let r = ureq::get(&format!("{}/api/stream", g.http)).call().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(r.into_reader()).lines() {
            let Ok(line) = line else { break };
            let event = match line.strip_prefix("event: ") {
                Some(e) => e.to_string(),
                None if line.starts_with("data: ") => "reading".into(),
                None => continue,
            };
            if tx.send(event).is_err() {
                break;
            }
        }
    });
    rx
}

/// Waits for the event `name` on `rx` (skipping readings).
fn expect_event(rx: &std::sync::mpsc::Receiver<String>, name: &str) {
    loop {
        let e = rx
            .recv_timeout(Duration::from_secs(30))
            .unwrap_or_else(|_| panic!("no {name} event"));
        if e == name {
            return;
        }
    }
}

/// A request frame with a leading delimiter.
fn frame(msg: Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_ENCODED + 1];
    let n = encode(&Frame { seq: 7, msg }, &mut buf[1..]).unwrap();
    buf[..n + 1].to_vec()
}

#[test]
fn a_killed_device_is_said_at_once_and_its_successor_is_reopened() {
    let dir = std::env::temp_dir().join(format!("elastica-truth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join("scale");
    let _ = std::fs::remove_file(&link);
    // weight-sequence: the 6 N pan (612 g).
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    std::os::unix::fs::symlink(&dev.port, &link).unwrap();
    let port = link.to_str().unwrap().to_string();
    let g = serve(&port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    let (code, r) = reading(&g);
    assert_eq!((code, r["shown"].as_str()), (200, Some("612 g")), "{r}");
    let events = stream_events(&g);
    let mut sics = Sics::connect(&g);
    assert_eq!(sics.ask("SI"), "S S        612 g");
    // A monitor through the gateway, streaming.
    let mut mon = common::bin()
        .args(["monitor", "--via", &g.http, "--lines", "--unit", "N"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // (The gateway answers its StreamStart: the device's stream is the
    // gateway's.) The device's time runs until it prints a reading.
    let (tx, lines) = std::sync::mpsc::channel();
    let out = mon.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    while lines.try_recv().is_err() {
        assert!(mon.try_wait().unwrap().is_none(), "the monitor ended");
        let later = dev.now() + 0.01;
        dev.run_to(later);
    }

    // Pulled plug: every interface says so, none gives the last weight.
    dev.kill();
    expect_event(&events, "lost");
    // The monitor says so and ends (exit 4), no frozen reading.
    let o = common::wait_at_most(mon, Duration::from_secs(30));
    assert_eq!(o.status.code(), Some(4), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("lost the instrument"),
        "{o:?}"
    );
    let (code, r) = reading(&g);
    assert_eq!(
        (code, r["error"]["kind"].as_str()),
        (503, Some("instrument_lost")),
        "{r}"
    );
    assert_eq!(sics.ask("SI"), "S I");
    assert_eq!(sics.ask("S"), "S I");
    let o = run(&["sics", "--port", &port, "S"]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o));
    assert!(text(&o).contains("S I"), "{}", text(&o));
    let o = run(&["status", "--port", &port]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o));
    assert!(text(&o).contains("lost the instrument"), "{}", text(&o));
    let st: serde_json::Value = g.json("/api/status");
    assert_eq!(st["state"], "instrument_lost", "{st}");
    assert!(st.get("reading").is_none(), "{st}");

    // Another device behind the same path: reopened, streamed, weighed.
    let mut dev2 = Clocked::start(&["--scenario", "weight-sequence", "--seed", "2"]);
    std::fs::remove_file(&link).unwrap();
    std::os::unix::fs::symlink(&dev2.port, &link).unwrap();
    dev2.wait_request(kind::STREAM_START);
    run_clock(&mut dev2, 1.5);
    expect_event(&events, "back");
    let (code, r) = eventually("a fresh reading", || {
        let (c, r) = reading(&g);
        (c == 200).then_some((c, r))
    });
    assert_eq!((code, r["stable"].as_bool()), (200, Some(true)), "{r}");
    assert_eq!(sics.ask("SI"), "S S        612 g");
    let o = dev2.during(&["status", "--port", &port]);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_stopped_device_goes_stale_and_a_reset_restarts_the_stream() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let mut g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    assert_eq!(reading(&g).0, 200);
    let events = stream_events(&g);
    let mut sics = Sics::connect(&g);
    // A stopped device sends nothing: 250 ms of the gateway's time later
    // its last reading is no longer current.
    signal(dev.pid(), "-STOP");
    g.clock_to(0.25);
    assert_eq!(reading(&g).0, 200, "fresh for 250 ms");
    g.clock_to(0.3);
    let (code, r) = reading(&g);
    assert_eq!(
        (code, r["error"]["kind"].as_str()),
        (503, Some("instrument_lost")),
        "{r}"
    );
    assert!(
        r["error"]["message"].as_str().unwrap().contains("300 ms"),
        "{r}"
    );
    assert_eq!(sics.ask("SI"), "S I");
    expect_event(&events, "lost");
    // Continued: readings again, fresh by the gateway's clock.
    signal(dev.pid(), "-CONT");
    run_clock(&mut dev, 2.0);
    expect_event(&events, "back");
    assert_eq!(reading(&g).0, 200);

    // A Reset through the relay: the device restarts without its stream,
    // and the gateway starts it again.
    let secret = g.secret();
    let r = ureq::post(&format!("{}/api/frame", g.http))
        .set("content-type", "application/octet-stream")
        .set("x-elastica-secret", &secret)
        .send_bytes(&frame(Message::Reset))
        .unwrap();
    assert_eq!(r.status(), 200);
    dev.wait_request(kind::STREAM_START);
    let before = reading(&g).1["seq"].as_u64();
    let later = dev.now() + 1.0;
    run_clock(&mut dev, later);
    let (code, r) = reading(&g);
    assert_eq!(code, 200, "{r}");
    assert_ne!(r["seq"].as_u64(), before, "the stream goes on: {r}");
}

/// `SI` on a fresh MT-SICS connection agrees with the instrument's own
/// reading (net N, from `/api/reading`) shown in `unit` at `g_mps2`,
/// rounded to `e_n`: proto's rounding, the device's MT-SICS.
fn sics_agrees(g: &Gateway, e_n: f64, unit: elastica_proto::unit::Unit, g_mps2: f64) -> String {
    let r = reading(g).1;
    let net_n = r["net_n"].as_f64().unwrap();
    let status = if r["stable"] == true { 'S' } else { 'D' };
    let want = elastica_proto::sics::reply::Shown::new(e_n, unit, g_mps2)
        .unwrap()
        .weight("S", status, net_n)
        .unwrap();
    let got = Sics::connect(g).ask("SI");
    assert_eq!(got, want.as_str().trim_end(), "{r}");
    got
}

#[test]
fn every_interface_shows_what_the_instrument_shows_after_a_change() {
    use elastica_proto::unit::{STANDARD_GRAVITY_MPS2, Unit};
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    assert_eq!(
        sics_agrees(&g, 0.01, Unit::Gram, STANDARD_GRAVITY_MPS2),
        "S S        612 g"
    );
    // Through the JSON API (the device's time runs while it applies).
    let cfg = |k: &str| format!("{}/api/config/{k}", g.http);
    let put = |dev: &mut Clocked, k: &str, v: &str| {
        let url = cfg(k);
        let body = format!("{{\"value\":{v}}}");
        let t = std::thread::spawn(move || status(put_json(&url, &body)));
        let mut to = dev.now();
        while !t.is_finished() {
            to += 0.01;
            dev.run_to(to);
        }
        assert_eq!(t.join().unwrap(), 200, "{k} {v}");
        let later = dev.now() + 0.1;
        run_clock(dev, later);
    };
    // 6 N at 9.7 m/s^2 is 618.6 g, not 612.
    put(&mut dev, "gravity_mps2", "9.7");
    let w = sics_agrees(&g, 0.01, Unit::Gram, 9.7);
    assert_ne!(w, "S S        612 g");
    put(&mut dev, "display_unit", "\"kg\"");
    sics_agrees(&g, 0.01, Unit::Kilogram, 9.7);
    put(&mut dev, "scale_interval_n", "0.05");
    sics_agrees(&g, 0.05, Unit::Kilogram, 9.7);
    assert_eq!(reading(&g).1["unit"], "kg");
    // Through a command of its own (its frames relayed): the same.
    let port = dev.port.clone();
    let o = dev.during(&["config", "set", "--port", &port, "display_unit", "g"]);
    assert!(o.status.success(), "{}", text(&o));
    let later = dev.now() + 0.1;
    run_clock(&mut dev, later);
    sics_agrees(&g, 0.05, Unit::Gram, 9.7);
}

#[test]
fn a_change_is_one_clients_from_begin_to_commit() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    let secret = g.secret();
    let relay = |client: &str, msg: Message| -> Message {
        let r = ureq::post(&format!("{}/api/frame", g.http))
            .set("content-type", "application/octet-stream")
            .set("x-elastica-secret", &secret)
            .set("x-elastica-client", client)
            .send_bytes(&frame(msg))
            .unwrap();
        let mut body = Vec::new();
        r.into_reader().read_to_end(&mut body).unwrap();
        let mut d = elastica_proto::Decoder::new();
        body.iter().find_map(|&b| d.push(b)).unwrap().unwrap().msg
    };
    let key = elastica_proto::config_key::SCALE_INTERVAL_N;
    assert!(matches!(
        relay("a1", Message::ConfigBegin),
        Message::Ack { .. }
    ));
    assert!(matches!(
        relay("a1", Message::ConfigStage { key, value: 0.02 }),
        Message::ConfigValue { .. }
    ));
    // Another client can neither open a change nor set a key meanwhile.
    let other = elastica_proto::error_code::OTHER_CLIENT;
    for msg in [
        Message::ConfigBegin,
        Message::ConfigStage { key, value: 0.05 },
        Message::ConfigCommit { count: 1 },
        Message::SetConfig { key, value: 0.05 },
    ] {
        assert_eq!(
            relay("b2", msg),
            Message::Error {
                of: msg.kind(),
                code: other
            },
            "{msg:?}"
        );
    }
    let refused = status(put_json(
        &format!("{}/api/config/scale_interval_n", g.http),
        "{\"value\":0.05}",
    ));
    assert_eq!(refused, 409);
    // The owner commits (over the device's ticks); then anyone may.
    let url = g.http.clone();
    let s2 = secret.clone();
    let commit = std::thread::spawn(move || {
        ureq::post(&format!("{url}/api/frame"))
            .set("content-type", "application/octet-stream")
            .set("x-elastica-secret", &s2)
            .set("x-elastica-client", "a1")
            .send_bytes(&frame(Message::ConfigCommit { count: 1 }))
            .unwrap()
            .status()
    });
    let mut to = 0.0;
    while !commit.is_finished() {
        to += 0.01;
        dev.run_to(to);
    }
    assert_eq!(commit.join().unwrap(), 200);
    assert!(matches!(
        relay("b2", Message::ConfigBegin),
        Message::Ack { .. }
    ));
    let v: serde_json::Value = g.json("/api/config/scale_interval_n");
    assert_eq!(v["value"], 0.02);
}

#[test]
fn no_web_page_can_change_anything_and_the_relay_needs_the_secret() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    let addr = g.http.trim_start_matches("http://").to_string();
    // Raw HTTP: the status line of a request.
    let raw = |req: String| -> String {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        s.write_all(req.as_bytes()).unwrap();
        let mut line = String::new();
        BufReader::new(s).read_line(&mut line).unwrap();
        line.trim_end().to_string()
    };
    let post = |path: &str, headers: &str, body: &str| {
        raw(format!(
            "POST {path} HTTP/1.1\r\nHost: {addr}\r\n{headers}Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        ))
    };
    // What a page elsewhere sends without asking first: refused.
    assert!(post("/api/tare", "Content-Type: text/plain\r\n", "{}").contains(" 415 "));
    assert!(
        post(
            "/api/clear-tare",
            "Origin: null\r\nContent-Type: application/json\r\n",
            "{}"
        )
        .contains(" 403 ")
    );
    assert!(
        post(
            "/api/zero",
            "Origin: http://evil.example\r\nContent-Type: application/json\r\n",
            "{}"
        )
        .contains(" 403 ")
    );
    let set_gravity = frame(Message::SetConfig {
        key: elastica_proto::config_key::GRAVITY_MPS2,
        value: 9.5,
    });
    let text_frame: String = set_gravity.iter().map(|&b| b as char).collect();
    assert!(post("/api/frame", "Content-Type: text/plain\r\n", &text_frame).contains(" 415 "));
    // A script of this machine's without the registry's secret: refused.
    let r = ureq::post(&format!("{}/api/frame", g.http))
        .set("content-type", "application/octet-stream")
        .send_bytes(&frame(Message::Reset));
    assert_eq!(status(r), 403);
    // DNS rebinding: another name for this address.
    let rebind = raw(format!(
        "POST /api/clear-tare HTTP/1.1\r\nHost: rebind.attacker.example:{}\r\nContent-Type: application/json\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{{}}",
        addr.rsplit(':').next().unwrap()
    ));
    assert!(rebind.contains(" 421 "), "{rebind}");
    // A body that never comes is not acted on: 413 before any zero.
    let huge = raw(format!(
        "POST /api/zero HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: 1000000000000\r\n\r\n"
    ));
    assert!(huge.contains(" 413 "), "{huge}");
    // None of it touched the instrument: the gravity and zero stand.
    let v: serde_json::Value = g.json("/api/config/gravity_mps2");
    assert_ne!(v["value"], 9.5);
    let st: serde_json::Value = g.json("/api/status");
    assert_eq!(st["zero"]["zero_n"], 0.0, "{st}");
    // The gateway's own page, and a script, may.
    assert_eq!(
        status(
            ureq::post(&format!("{}/api/tare", g.http))
                .set("origin", &g.http)
                .set("content-type", "application/json")
                .send_string("{}")
        ),
        200
    );
    assert_eq!(
        status(post_json(&format!("{}/api/clear-tare", g.http))),
        200
    );
}

/// Writes a `config push` file.
fn push_file(dir: &std::path::Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.to_str().unwrap().to_string()
}

/// Two `config push` at once through one gateway, round after round:
/// each either applies its whole file and says so, or applies nothing
/// and says why; the instrument always holds one file whole.
#[test]
fn two_pushes_at_once_are_each_all_or_nothing() {
    let dir = std::env::temp_dir().join(format!("elastica-push2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = push_file(
        &dir,
        "a.toml",
        "scale_interval_n = 0.02\nstable_band_e = 2.5\nstable_window_s = 0.6\n",
    );
    let b = push_file(
        &dir,
        "b.toml",
        "scale_interval_n = 0.05\nstable_band_e = 3.5\nstable_window_s = 0.9\n",
    );
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(kind::STREAM_START);
    let get = |k: &str| -> f64 {
        let v = g.json(&format!("/api/config/{k}"));
        v["value"].as_f64().unwrap()
    };
    let mut refused = 0;
    for round in 0..12 {
        let spawn = |f: &str| {
            common::bin()
                .args(["config", "push", "--port", &dev.port, f])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (mut ca, mut cb) = (spawn(&a), spawn(&b));
        // The device's time runs while either pushes.
        let mut to = dev.now();
        while ca.try_wait().unwrap().is_none() || cb.try_wait().unwrap().is_none() {
            to += 0.005;
            dev.run_to(to);
        }
        let (oa, ob) = (
            ca.wait_with_output().unwrap(),
            cb.wait_with_output().unwrap(),
        );
        let held = (
            get("scale_interval_n"),
            get("stable_band_e"),
            get("stable_window_s"),
        );
        let is_a = held == (0.02, 2.5, 0.6);
        let is_b = held == (0.05, 3.5, 0.9);
        assert!(is_a || is_b, "round {round}: a mix {held:?}");
        // A push that failed applied nothing: the other's file stands.
        for (o, others) in [(&oa, is_b), (&ob, is_a)] {
            if o.status.success() {
                continue;
            }
            refused += 1;
            let t = text(o);
            assert!(
                t.contains("nothing was applied") && t.contains("another client"),
                "round {round}: {t}"
            );
            assert!(
                others,
                "round {round}: a failed push's values stand: {held:?}"
            );
        }
        assert!(
            oa.status.success() || ob.status.success(),
            "round {round}: neither applied: {} {}",
            text(&oa),
            text(&ob)
        );
    }
    eprintln!("{refused} of 24 pushes refused while the other's change was open");
    std::fs::remove_dir_all(&dir).ok();
}

//! The gateway as people and programs use it, on the virtual instrument's
//! test-driven clock: one `elastica serve` holds the port; `elastica
//! zero` and `status` given that port go through it while `monitor` logs
//! through it too; the JSON API and its live stream reach 20 clients at
//! once with no reading dropped; MT-SICS over TCP answers as the serial
//! line does.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::result_large_err
)]

mod common;
use common::gateway::{post_json, put_json, serve, serve_with, status};
use common::{Clocked, bin, run, run_clock, text, wait_at_most};
use std::io::{BufRead, BufReader, Write};
use std::process::Stdio;
use std::time::Duration;

#[test]
fn one_holder_of_the_port_many_clients() {
    // weight-sequence: the 6 N pan (612 g), 0.2 N placed at 2 s.
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let g = serve(&dev.port);
    dev.wait_request(elastica_proto::kind::STREAM_START);
    run_clock(&mut dev, 1.5);
    let r = g.json("/api/reading");
    assert_eq!(
        (r["shown"].as_str(), r["stable"].as_bool()),
        (Some("612 g"), Some(true)),
        "{r}"
    );
    // monitor logs through the gateway (the port is the gateway's) ...
    let csv = std::env::temp_dir().join(format!("elastica-gw-{}.csv", std::process::id()));
    let mon = bin()
        .args(["monitor", "--port", &dev.port, "--lines", "--count", "30"])
        .args(["--csv", csv.to_str().unwrap(), "--unit", "N"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // ... and zero works meanwhile, through the gateway too.
    let z = run(&["zero", "--port", &dev.port]);
    assert!(z.status.success(), "{}", text(&z));
    let zt = text(&z);
    assert!(
        zt.contains("held by a gateway") && zt.contains("zero_g  612 g"),
        "{zt}"
    );
    // ... and sics (the gateway's MT-SICS over TCP), meanwhile too, once a
    // reading after the zero has come.
    let later = dev.now() + 0.1;
    run_clock(&mut dev, later);
    let si = run(&["sics", "--port", &dev.port, "SI"]);
    assert!(
        si.status.success() && text(&si).contains("        0 g"),
        "{}",
        text(&si)
    );
    run_clock(&mut dev, 3.5);
    // The JSON API's actions: tare takes the 20 g on the pan since 2 s.
    let t: serde_json::Value = post_json(&format!("{}/api/tare", g.http))
        .unwrap()
        .into_json()
        .unwrap();
    assert_eq!(t["result"], "ok");
    let bad = post_json(&format!("{}/api/explode", g.http));
    assert!(matches!(bad, Err(ureq::Error::Status(404, _))));
    // status through the gateway (its reading a moment later, while the
    // clock runs on for it).
    let port = dev.port.clone();
    let st = dev.during(&["status", "--port", &port, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["zero_g"].as_f64().map(|z| z.round()), Some(612.0), "{v}");
    assert_eq!(v["tare_g"].as_f64().map(|z| z.round()), Some(20.0), "{v}");
    assert!(v["weight_g"].as_f64().is_some(), "{v}");
    // 6.2 N again from 6 s: the tared 20 g, net 0.
    run_clock(&mut dev, 7.5);
    let o = wait_at_most(mon, Duration::from_secs(30));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("30 readings, 0 dropped"),
        "{err}"
    );
    let log = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(log.lines().count(), 31, "{log}");
    std::fs::remove_file(&csv).ok();

    // MT-SICS over TCP answers as the serial line: the net is 0 after the
    // tare, the tare is 20 g.
    let s = std::net::TcpStream::connect(&g.sics).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut w = s.try_clone().unwrap();
    let mut r = BufReader::new(s);
    let mut ask = |line: &str| {
        w.write_all(format!("{line}\r\n").as_bytes()).unwrap();
        let mut reply = String::new();
        r.read_line(&mut reply).unwrap();
        reply.trim_end().to_string()
    };
    assert_eq!(ask("SI"), "S S          0 g");
    assert_eq!(ask("TA"), "TA A         20 g");
    assert_eq!(ask("S"), "S S          0 g");
    assert_eq!(ask("I4"), "I4 A \"000000000E1A5001\"");
    assert_eq!(ask("s"), "ES");
    // T and Z as on the serial line: T tares the net 20 g again; Z
    // (once stable again) zeroes, which clears the tare; TAC.
    assert_eq!(ask("T"), "T S         20 g");
    let later = dev.now() + 0.35;
    run_clock(&mut dev, later);
    assert_eq!(ask("Z"), "Z A");
    assert_eq!(ask("TA"), "TA A          0 g");
    // TA with a value presets the tare, ZI and TI act at once, stable or
    // not (the Z just restarted stability: D), as on the serial line.
    assert_eq!(ask("TA 0.1 N"), "TA A         10 g");
    assert_eq!(ask("TA 1 lb"), "EL");
    assert_eq!(ask("TI"), "TI D          0 g");
    assert_eq!(ask("ZI"), "ZI D");
    assert_eq!(ask("TAC"), "TAC A");
    // elastica sics given the port goes to the gateway's MT-SICS.
    let o = run(&["sics", "--port", &dev.port, "SI"]);
    let t = text(&o);
    assert!(
        o.status.success() && t.contains("MT-SICS through") && t.contains("          0 g"),
        "{t}"
    );
}

#[test]
fn calibrate_works_through_the_gateway() {
    // The clamped calibration rod: 0, 1, 2 and 5 N on a 6 N pan.
    let mut dev = Clocked::start(&["--scenario", "calibration"]);
    let mut g = serve(&dev.port);
    dev.wait_request(elastica_proto::kind::STREAM_START);
    let dir = std::env::temp_dir().join(format!("elastica-gw-cal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("calibration.toml");
    let mut cal = bin()
        .args(["calibrate", "--port", &dev.port])
        .args(["--weights", "0,1N,2N,5N", "--pan", "6N", "--auto"])
        .args(["--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The device's time runs once calibrate streams (through the
    // gateway), however long a busy machine takes it to get there.
    g.wait_line("subscribed frames");
    let now = dev.now();
    assert!(
        dev.run_while(&mut cal, now, 0.05, now + 300.0),
        "calibrate hangs"
    );
    let o = cal.wait_with_output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let b: f64 = t
        .lines()
        .find_map(|l| l.strip_prefix("b_nm2"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("{t}"));
    assert!((b / 0.104 - 1.0).abs() < 1e-3, "B {b} against 0.104: {t}");
    drop(g);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn twenty_clients_of_the_stream_each_get_every_reading() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let g = serve(&dev.port);
    dev.wait_request(elastica_proto::kind::STREAM_START);
    let n = 40;
    let clients: Vec<_> = (0..20)
        .map(|_| {
            let r = ureq::get(&format!("{}/api/stream", g.http)).call().unwrap();
            std::thread::spawn(move || {
                let mut seqs = Vec::new();
                for line in BufReader::new(r.into_reader()).lines() {
                    let line = line.unwrap();
                    if let Some(d) = line.strip_prefix("data: ") {
                        let v: serde_json::Value = serde_json::from_str(d).unwrap();
                        seqs.push(v["seq"].as_u64().unwrap());
                        if seqs.len() == n {
                            break;
                        }
                    }
                }
                seqs
            })
        })
        .collect();
    // 20 readings a second: 40 readings in 2 s, and some to spare.
    run_clock(&mut dev, 3.0);
    for c in clients {
        let seqs = c.join().unwrap();
        assert_eq!(seqs.len(), n);
        assert!(
            seqs.windows(2).all(|w| w[1] == (w[0] + 1) % 65536),
            "a gap: {seqs:?}"
        );
    }
}

#[test]
fn hostile_requests_are_refused_and_the_stream_goes_on() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let (g, extra) = serve_with(&dev.port, &["--listen", "127.0.0.1:0"]);
    let (remote, token, operate, read) = (&extra[0], &extra[1], &extra[2], &extra[3]);
    dev.wait_request(elastica_proto::kind::STREAM_START);
    let stream = ureq::get(&format!("{}/api/stream", g.http)).call().unwrap();
    let reader = std::thread::spawn(move || {
        BufReader::new(stream.into_reader())
            .lines()
            .map_while(Result::ok)
            .filter(|l| l.starts_with("data: "))
            .take(30)
            .count()
    });
    // A client that asks for the stream and never reads it.
    let mut slow = std::net::TcpStream::connect(g.http.trim_start_matches("http://")).unwrap();
    slow.write_all(b"GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        .unwrap();
    run_clock(&mut dev, 0.5);
    let frame = format!("{}/api/frame", g.http);
    let secret = g.secret();
    let relay = || {
        ureq::post(&frame)
            .set("content-type", "application/octet-stream")
            .set("x-elastica-secret", &secret)
    };
    // A huge body, garbage, a frame of nothing.
    // (the gateway answers 413 and closes: the client may see the
    // connection close while it still sends)
    match relay().send_bytes(&vec![1u8; 1 << 20]) {
        Err(ureq::Error::Status(413, _)) | Err(ureq::Error::Transport(_)) => {}
        r => panic!("a 1 MiB body taken: {:?}", r.map(|r| r.status())),
    }
    assert_eq!(status(relay().send_bytes(b"\x00garbage\x00")), 400);
    assert_eq!(status(relay().send_bytes(b"")), 400);
    // Bad JSON, an unknown key, a value out of its domain.
    let cfg = |k: &str| format!("{}/api/config/{k}", g.http);
    assert_eq!(status(put_json(&cfg("scale_interval_n"), "{not json")), 400);
    assert_eq!(status(put_json(&cfg("no_such_key"), "{\"value\":1}")), 404);
    assert_eq!(
        status(put_json(&cfg("scale_interval_n"), "{\"value\":-1}")),
        400
    );
    // A good one is set and read back.
    let v: serde_json::Value = put_json(&cfg("scale_interval_n"), "{\"value\":0.02}")
        .unwrap()
        .into_json()
        .unwrap();
    assert_eq!(v["value"], 0.02);
    let v: serde_json::Value = ureq::get(&cfg("scale_interval_n"))
        .call()
        .unwrap()
        .into_json()
        .unwrap();
    assert_eq!(
        (v["value"].as_f64(), v["unit"].as_str()),
        (Some(0.02), Some("N"))
    );
    // --via names the gateway instead of the port.
    let o = run(&[
        "config",
        "get",
        "--via",
        &g.http,
        "scale_interval_n",
        "--json",
    ]);
    assert!(text(&o).contains("\"value\":0.02"), "{}", text(&o));
    // Beyond the loopback listener, the token: none, a wrong one, the right one.
    assert_eq!(
        status(ureq::get(&format!("{remote}/api/reading")).call()),
        401
    );
    let zero = format!("{remote}/api/zero");
    let with = |url: &str, t: &str| {
        ureq::post(url)
            .set("content-type", "application/json")
            .set("authorization", &format!("Bearer {t}"))
    };
    assert_eq!(status(with(&zero, "nope").send_string("{}")), 401);
    // Each role what it may: read no zero, operate no configuration.
    assert_eq!(status(with(&zero, read).send_string("{}")), 403);
    let put = format!("{remote}/api/config/scale_interval_n");
    let put_with = |t: &str| {
        ureq::put(&put)
            .set("content-type", "application/json")
            .set("authorization", &format!("Bearer {t}"))
            .send_string("{\"value\":0.02}")
    };
    assert_eq!(status(put_with(operate)), 403);
    assert_eq!(status(put_with(token)), 200);
    assert_eq!(
        status(
            ureq::get(&format!("{remote}/api/reading"))
                .set("authorization", &format!("Bearer {token}"))
                .call()
        ),
        200
    );
    // The stream went on for its reader through all of it.
    run_clock(&mut dev, 3.0);
    assert_eq!(reader.join().unwrap(), 30);
    drop(slow);
}

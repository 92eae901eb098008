//! The virtual instrument over a real pseudo-terminal, attacked as a
//! careless or hostile user would: a display setting after a
//! tare, kills during saves, a client that never reads, a device that
//! answers a setting late, options after an MT-SICS command.

mod common;
use common::{Clocked, Kill, bin, device, run};
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};
use serialport::SerialPort;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Runs a command that must succeed; its stdout and stderr.
fn ok(args: &[&str]) -> (String, String) {
    succeeded(args, run(args))
}

/// Runs a command that must succeed against `dev`, its clock running
/// while it does; its stdout and stderr.
fn ok_on(dev: &mut Clocked, args: &[&str]) -> (String, String) {
    let o = dev.during(args);
    succeeded(args, o)
}

/// The stdout and stderr of `o`, which must have succeeded.
fn succeeded(args: &[&str], o: std::process::Output) -> (String, String) {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    (String::from_utf8(o.stdout).unwrap(), err)
}

/// A fresh directory under the temporary one.
fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("elastica-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The tare MT-SICS reports (`TA A <value> <unit>`): value and unit.
fn tare(dev: &mut Clocked) -> (f64, String) {
    let port = dev.port.clone();
    let (out, _) = ok_on(dev, &["sics", "--port", &port, "TA"]);
    let w: Vec<&str> = out.split_whitespace().collect();
    assert_eq!(&w[..2], ["TA", "A"], "{out}");
    (w[2].parse().unwrap(), w[3].to_string())
}

/// Zero, tare 20 g, then `config set` display_unit, gravity_mps2 and baud:
/// the tare stays (in force, in the new unit and gravity), and nothing
/// says it was cleared; a new stiffness clears it, and says so.
#[test]
fn a_display_setting_after_a_tare_keeps_it() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let port = dev.port.clone();
    dev.run_to(1.0);
    // Z waits for a stable reading itself (MT-SICS).
    let (z, _) = ok_on(&mut dev, &["sics", "--port", &port, "Z"]);
    assert_eq!(z.trim(), "Z A");
    let (ta, _) = ok_on(&mut dev, &["sics", "--port", &port, "TA", "20", "g"]);
    assert!(ta.starts_with("TA A"), "{ta}");
    assert_eq!(tare(&mut dev), (20.0, "g".into()));
    let g0 = elastica_proto::unit::STANDARD_GRAVITY_MPS2;
    for (key, value, expect_kg) in [
        ("display_unit", "kg", 0.020),
        ("gravity_mps2", "9.79", 0.020 * g0 / 9.79),
        ("baud", "9600", 0.020 * g0 / 9.79),
    ] {
        let (_, err) = ok_on(&mut dev, &["config", "set", "--port", &port, key, value]);
        assert!(!err.contains("cleared"), "{key}: {err}");
        let (t, unit) = tare(&mut dev);
        assert_eq!(unit, "kg", "{key}");
        assert!((t - expect_kg).abs() <= 0.001, "{key}: tare {t} kg");
        assert!(t > 0.0, "{key}: the tare was dropped");
    }
    let (s, _) = ok_on(&mut dev, &["status", "--port", &port, "--json"]);
    assert!(s.contains("tared") && s.contains("zeroed"), "{s}");
    // A key that changes the weighing clears them, and the user is told.
    let (b, _) = ok_on(
        &mut dev,
        &["config", "get", "--port", &port, "b_nm2", "--json"],
    );
    let b = common::json_num(&b, "value") * 1.001;
    let (_, err) = ok_on(
        &mut dev,
        &["config", "set", "--port", &port, "b_nm2", &b.to_string()],
    );
    assert!(err.contains("zero and tare cleared"), "{err}");
    assert_eq!(tare(&mut dev).0, 0.0);
}

/// A small deterministic generator (the kill loop's moments).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n
    }
}

/// kill -9 at seeded points of the device's saves (SetConfig, a preset
/// tare, TAC; the k-th change it makes to its flash file): after every
/// restart the stored setting is there (no restart on factory defaults)
/// and the flash file keeps its size. The one pty test on the wall clock,
/// on purpose: a pulled plug comes at any instant, in the middle of a
/// tick's flash writes too, which a driven clock (stepping whole ticks)
/// would never give. It asserts nothing about speed.
#[test]
fn a_device_killed_during_saves_never_comes_back_empty() {
    let dir = temp_dir("kill");
    let flash = dir.join("scale.flash");
    let f = flash.to_str().unwrap();
    let args = ["--scenario", "step-load", "--speed", "5", "--flash", f];
    {
        let (child, port) = device(&args);
        let _guard = Kill(child);
        ok(&["config", "set", "--port", &port, "stable_window_s", "0.777"]);
    }
    let mut rng = Lcg(17);
    let saves: [&[&str]; 4] = [
        &["config", "set", "--port", "P", "scale_interval_n", "0.02"],
        &["config", "set", "--port", "P", "scale_interval_n", "0.01"],
        &["sics", "--port", "P", "TA", "15", "g"],
        &["sics", "--port", "P", "TAC"],
    ];
    for round in 0..24 {
        let (mut child, port) = device(&args);
        // The stored setting survived the last kill.
        let (v, _) = ok(&[
            "config",
            "get",
            "--port",
            &port,
            "stable_window_s",
            "--json",
        ]);
        assert_eq!(
            common::json_num(&v, "value"),
            0.777,
            "round {round}: the device restarted without its configuration"
        );
        assert_eq!(std::fs::metadata(&flash).unwrap().len(), 2048);
        // A burst of saves, killed at a seeded moment.
        let save = saves[rng.next(saves.len() as u64) as usize];
        let argv: Vec<&str> = save
            .iter()
            .map(|a| if *a == "P" { port.as_str() } else { a })
            .collect();
        let mut clients: Vec<_> = (0..3)
            .map(|_| {
                bin()
                    .args(&argv)
                    .stderr(std::process::Stdio::null())
                    .spawn()
                    .unwrap()
            })
            .collect();
        // Killed at the seeded k-th change the device makes to its flash
        // file (in the middle of a save: an erase, the header, the
        // payload, the CRC), watched without sleeping; or once every
        // client is done, if fewer changes came.
        let k = 1 + rng.next(6);
        let mut seen = std::fs::read(&flash).unwrap();
        let mut changes = 0;
        while changes < k
            && !clients
                .iter_mut()
                .all(|c| matches!(c.try_wait(), Ok(Some(_))))
        {
            let now = std::fs::read(&flash).unwrap_or_default();
            if now != seen {
                changes += 1;
                seen = now;
            }
        }
        child.kill().unwrap();
        child.wait().unwrap();
        for c in clients.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Encodes a request frame (with a leading delimiter).
fn frame(seq: u16, msg: Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_ENCODED + 1];
    let n = encode(&Frame { seq, msg }, &mut buf[1..]).unwrap();
    buf[..n + 1].to_vec()
}

/// A client that writes 48 kB of requests without reading: every reply
/// it then reads is whole (no frame rejected), and the replies it got
/// plus those the device counted as dropped are all it asked for.
#[test]
fn a_client_that_never_reads_gets_every_reply_whole_or_counted() {
    // The device's clock stands still: it answers, and streams nothing.
    let dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let mut p = serialport::new(&port, 115_200)
        .timeout(Duration::from_millis(50))
        .open()
        .unwrap();
    let mut bytes = Vec::new();
    let (mut sent, mut seq) = (0u32, 0u16);
    while bytes.len() < 48_000 {
        seq += 1;
        let f = frame(seq, Message::Identify);
        // A frame holding CR LF is taken for an MT-SICS line (the host's
        // link picks another sequence number for it too).
        if f.windows(2).any(|w| w == b"\r\n") {
            continue;
        }
        bytes.extend(f);
        sent += 1;
    }
    let mut at = 0;
    while at < bytes.len() {
        match p.write(&bytes[at..]) {
            Ok(n) => at += n,
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("write: {e}"),
        }
    }
    // Now read everything, until the line is quiet.
    let mut dec = Decoder::new();
    let mut got = 0u32;
    let mut buf = [0u8; 4096];
    let mut quiet = Instant::now();
    while quiet.elapsed() < Duration::from_millis(500) {
        if let Ok(n) = p.read(&mut buf) {
            if n > 0 {
                quiet = Instant::now();
            }
            for &b in &buf[..n] {
                if let Some(Ok(f)) = dec.push(b) {
                    assert!(matches!(f.msg, Message::IdentifyReply { .. }), "{f:?}");
                    got += 1;
                }
            }
        }
    }
    assert_eq!(dec.stats().rejected, 0, "a cut frame");
    p.write_all(&frame(60_000, Message::LinkStats)).unwrap();
    let t0 = Instant::now();
    let dropped = loop {
        assert!(t0.elapsed() < Duration::from_secs(5), "no LinkStats reply");
        if let Ok(n) = p.read(&mut buf) {
            // Replies still on their way come first (the device answers in
            // order): counted too, whenever the line went quiet.
            if let Some(d) = buf[..n].iter().find_map(|&b| match dec.push(b) {
                Some(Ok(Frame {
                    msg: Message::LinkStatsReply { dropped, .. },
                    ..
                })) => Some(dropped),
                Some(Ok(Frame {
                    msg: Message::IdentifyReply { .. },
                    ..
                })) => {
                    got += 1;
                    None
                }
                _ => None,
            }) {
                break d;
            }
        }
    };
    eprintln!("replies {got}, dropped {dropped}, sent {sent}");
    assert!(got > 0, "no reply at all");
    assert_eq!(got + dropped, sent, "{got} replies and {dropped} dropped");
}

/// A fake device on a pty that applies SetConfig without answering (it
/// stalls), then answers the read-back: `config set` says the value is in
/// force. Told apart: a device that did not apply it.
#[test]
fn a_config_set_that_timed_out_is_read_back() {
    for applies in [true, false] {
        let (mut master, slave) = serialport::TTYPort::pair().unwrap();
        let path = slave.name().unwrap();
        master.set_timeout(Duration::from_millis(20)).unwrap();
        let fake = std::thread::spawn(move || {
            let _slave = slave;
            let mut dec = Decoder::new();
            let mut value = 0.01;
            let mut set_seen = false;
            let defaults = elastica_firmware::pipeline::Config::default();
            let mut buf = [0u8; 256];
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_secs(20) {
                let n = match master.read(&mut buf) {
                    Ok(n) => n,
                    Err(_) => continue,
                };
                for &b in &buf[..n] {
                    let Some(Ok(f)) = dec.push(b) else { continue };
                    match f.msg {
                        Message::SetConfig { value: v, .. } => {
                            set_seen = true;
                            if applies {
                                value = v;
                            }
                        }
                        Message::GetConfig { key } => {
                            // The host reads the whole configuration first
                            // (to check the change whole), then, after the
                            // stalled SetConfig, the key it set.
                            let v = if key == elastica_proto::config_key::SCALE_INTERVAL_N {
                                value
                            } else {
                                defaults.get_key(key).unwrap()
                            };
                            let mut out = [0u8; MAX_ENCODED];
                            let reply = Frame {
                                seq: f.seq,
                                msg: Message::ConfigValue { key, value: v },
                            };
                            let n = encode(&reply, &mut out).unwrap();
                            master.write_all(&out[..n]).unwrap();
                            if set_seen {
                                return;
                            }
                        }
                        _ => {}
                    }
                }
            }
        });
        let o = run(&["config", "set", "--port", &path, "scale_interval_n", "0.02"]);
        let err = String::from_utf8_lossy(&o.stderr);
        fake.join().unwrap();
        if applies {
            assert!(o.status.success(), "{err}");
            assert!(err.contains("is in force"), "{err}");
        } else {
            assert_eq!(o.status.code(), Some(4), "{err}");
            assert!(err.contains("is not in force"), "{err}");
        }
    }
}

/// `sics --help`'s example: options after the command are the tool's
/// (`SIR --count 3` asks for three readings, it does not send
/// `SIR --count 3`); a negative number stays a parameter.
#[test]
fn options_after_an_mt_sics_command_are_options() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let (out, _) = ok_on(&mut dev, &["sics", "--port", &port, "SIR", "--count", "3"]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    assert!(lines.iter().all(|l| l.starts_with("S ")), "{out}");
    // A negative preset tare reaches the device (and is refused there).
    let o = dev.during(&["sics", "--port", &port, "TA", "-40", "g"]);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "EL");
    assert_eq!(o.status.code(), Some(2));
}

/// `config push` is all or nothing: a file whose values together are out
/// of the instrument's domain is refused before anything is sent, and the
/// values the device holds stay as they were (three cases); a
/// good file is applied whole, and `config pull` gives every key back.
#[test]
fn config_push_is_all_or_nothing() {
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    let port = dev.port.clone();
    let dir = std::env::temp_dir().join(format!("elastica-push-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let get = |dev: &mut Clocked, key: &str| -> f64 {
        let (out, _) = ok_on(dev, &["config", "get", "--port", &port, key, "--json"]);
        common::json_num(&out, "value")
    };
    let before: Vec<(&str, f64)> = [
        "scale_interval_n",
        "gravity_mps2",
        "spring_rest_m",
        "lbar_m",
    ]
    .iter()
    .map(|k| (*k, get(&mut dev, k)))
    .collect();
    for (name, body) in [
        (
            "spring beyond the rod",
            "scale_interval_n = 0.02\ngravity_mps2 = 9.79\nspring_rest_m = 0.9\n",
        ),
        (
            "an offset out of its domain",
            "gravity_mps2 = 9.79\npsi0_offset_rad = 1e39\n",
        ),
        (
            "a rod shorter than its spring's rest",
            "spring_rest_m = 0.45\nlbar_m = 0.4\n",
        ),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, body).unwrap();
        let o = dev.during(&["config", "push", "--port", &port, file.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains("nothing was sent") || err.contains("out of its domain"),
            "{name}: {err}"
        );
        for (k, v) in &before {
            assert_eq!(get(&mut dev, k), *v, "{name}: {k} changed");
        }
    }
    let file = dir.join("good.toml");
    std::fs::write(
        &file,
        "scale_interval_n = 0.02\ngravity_mps2 = 9.79\npsie_noise_rad = 3e-4\n",
    )
    .unwrap();
    ok_on(
        &mut dev,
        &["config", "push", "--port", &port, file.to_str().unwrap()],
    );
    assert_eq!(get(&mut dev, "scale_interval_n"), 0.02);
    assert_eq!(get(&mut dev, "gravity_mps2"), 9.79);
    assert_eq!(get(&mut dev, "psie_noise_rad"), 3e-4);
    let pulled = dir.join("pulled.toml");
    let (out, _) = ok_on(
        &mut dev,
        &[
            "config",
            "pull",
            "--port",
            &port,
            pulled.to_str().unwrap(),
            "--json",
        ],
    );
    assert_eq!(
        common::json_num(&out, "values"),
        elastica_proto::config_key::KEYS.len() as f64
    );
    let text = std::fs::read_to_string(&pulled).unwrap();
    assert!(text.contains("psie_noise_rad = 0.0003"), "{text}");
    // What was pulled pushes back whole.
    ok_on(
        &mut dev,
        &["config", "push", "--port", &port, pulled.to_str().unwrap()],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

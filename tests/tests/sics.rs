//! MT-SICS on the instrument, in process (the pty tests are the host's):
//! every implemented command's exact reply, weights in grams against the
//! simulator's truth, waiting for stability, the range states, and the
//! two protocols on one line.

mod common;
use common::{SECTOR, SimFlash};
use elastica_firmware::app::{App, REPEAT_MS, STABLE_TIMEOUT_MS};
use elastica_firmware::pipeline::{AngleSample, Config, RawSample};
use elastica_firmware::sim_source::{config_for, raw_sample};
use elastica_firmware::storage::Store;
use elastica_proto::config_key;
use elastica_proto::unit::STANDARD_GRAVITY_MPS2;
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};
use elastica_sim::{Simulator, scenario};

/// The instrument on a scenario, calibrated to its simulated scale.
struct Dev {
    app: App<SimFlash>,
    sim: Simulator,
    now: u32,
    /// The true weight on the pan at the latest sample (N).
    truth_n: f64,
    /// Binary frames the device sent.
    dec: Decoder,
    frames: Vec<Frame>,
}

fn dev(name: &str, seed: u64) -> Dev {
    dev_with(name, seed, |_| {})
}

fn dev_with(name: &str, seed: u64, tweak: impl Fn(&mut Config)) -> Dev {
    let sc = scenario(name).unwrap();
    let sim = Simulator::new(sc.params, sc.timeline, seed).unwrap();
    let store = Store::new(SimFlash::new(), 0, 2 * SECTOR as u32).unwrap();
    let mut cfg = config_for(&sc.params);
    tweak(&mut cfg);
    let app = App::with_factory(
        store,
        0x0E1A_5000_0000_0001,
        elastica_core::invert::FrictionInverter::EMPTY,
        cfg,
    );
    Dev {
        app,
        sim,
        now: 0,
        truth_n: 0.0,
        dec: Decoder::new(),
        frames: Vec::new(),
    }
}

/// The text lines in `bytes` (binary frames set aside into `frames`).
fn split(bytes: &[u8], dec: &mut Decoder, frames: &mut Vec<Frame>) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = Vec::new();
    for &b in bytes {
        if let Some(Ok(f)) = dec.push(b) {
            frames.push(f);
        }
        cur.push(b);
        if b == 0 {
            cur.clear();
        } else if cur.ends_with(b"\r\n") {
            lines.push(String::from_utf8(cur.clone()).expect("ASCII replies"));
            cur.clear();
        }
    }
    lines
}

impl Dev {
    /// Sends raw bytes; the text lines answered at once.
    fn bytes(&mut self, b: &[u8]) -> Vec<String> {
        let mut out = Vec::new();
        for &x in b {
            let mut tx = [0u8; 1024];
            let n = self.app.on_bytes(self.now, &[x], &mut tx);
            out.extend(split(&tx[..n], &mut self.dec, &mut self.frames));
        }
        out
    }

    /// Sends a command line (CR LF added); the lines answered at once.
    fn send(&mut self, line: &str) -> Vec<String> {
        self.bytes(format!("{line}\r\n").as_bytes())
    }

    /// One command that must be answered at once by exactly one line.
    fn ask(&mut self, line: &str) -> String {
        let r = self.send(line);
        assert_eq!(r.len(), 1, "{line:?} answered {r:?}");
        r[0].clone()
    }

    /// Runs the simulated instrument for `ms`; the lines sent meanwhile.
    fn run(&mut self, ms: u32) -> Vec<String> {
        let mut out = Vec::new();
        for _ in 0..ms {
            let s = self.sim.next_sample().unwrap();
            self.truth_n = s.truth.p2_n;
            self.now = (s.t_s * 1000.0).round() as u32;
            // A board's idle time between samples.
            for _ in 0..elastica_firmware::app::BOARD_STEPS_PER_MS {
                self.app.background();
            }
            let mut tx = [0u8; 1024];
            let n = self.app.on_sample(self.now, raw_sample(&s), &mut tx);
            out.extend(split(&tx[..n], &mut self.dec, &mut self.frames));
        }
        out
    }

    /// Runs until a line comes (at most `ms`); the line and when.
    fn until_line(&mut self, ms: u32) -> Option<(String, u32)> {
        for _ in 0..ms {
            if let Some(l) = self.run(1).pop() {
                return Some((l, self.now));
            }
        }
        None
    }

    /// A binary request; its reply.
    fn request(&mut self, seq: u16, msg: Message) -> Message {
        let mut buf = [0u8; MAX_ENCODED + 1];
        let n = encode(&Frame { seq, msg }, &mut buf[1..]).unwrap();
        let before = self.frames.len();
        let text = self.bytes(&buf[..n + 1]);
        assert!(text.is_empty(), "a frame gets no text: {text:?}");
        // A configuration change is answered two ticks later (stored,
        // then applied).
        for _ in 0..3 {
            if self.frames.len() > before {
                break;
            }
            self.run(1);
        }
        assert_eq!(self.frames.len(), before + 1, "one reply frame");
        let f = self.frames.last().unwrap();
        assert_eq!(f.seq, seq);
        f.msg
    }
}

/// A weight reply: `<id> <status> <value right-aligned in 10> <unit>`;
/// the value.
fn weight(line: &str, id: &str, status: char, unit: &str) -> f64 {
    let head = format!("{id} {status} ");
    let tail = format!(" {unit}\r\n");
    assert!(
        line.starts_with(&head) && line.ends_with(&tail),
        "{line:?} is no `{head}... {unit}` line"
    );
    let field = &line[head.len()..line.len() - tail.len()];
    assert_eq!(field.len(), 10, "a 10-character value field: {line:?}");
    assert!(
        field.starts_with(' ') || field.len() == 10,
        "right-aligned: {line:?}"
    );
    field.trim_start().parse().expect("a decimal number")
}

/// Grams of `n` newtons at `g` m/s^2.
fn grams(n: f64, g: f64) -> f64 {
    n / g * 1000.0
}

#[test]
fn identification_commands_answer_as_the_manual_writes_them() {
    let mut d = dev("weight-sequence", 1);
    let i0 = d.send("I0");
    let names = [
        "I0", "I1", "I2", "I3", "I4", "I5", "S", "SI", "SIR", "Z", "ZI", "@", "T", "TI", "TA",
        "TAC",
    ];
    assert_eq!(i0.len(), names.len());
    for (i, (line, name)) in i0.iter().zip(names).enumerate() {
        let level = if i >= 12 { 1 } else { 0 };
        let status = if i + 1 == names.len() { 'A' } else { 'B' };
        assert_eq!(line, &format!("I0 {status} {level} \"{name}\"\r\n"));
    }
    assert_eq!(d.ask("I1"), "I1 A \"0\" \"1.00\" \"1.00\" \"\" \"\"\r\n");
    // Capacity 12 N at standard gravity: 1223.66 g, shown in 1 g.
    assert_eq!(d.ask("I2"), "I2 A \"elastica-arm-scale 1224 g\"\r\n");
    assert_eq!(d.ask("I3"), "I3 A \"0.6.0\"\r\n");
    assert_eq!(d.ask("I4"), "I4 A \"0E1A500000000001\"\r\n");
    assert_eq!(d.ask("I5"), "I5 A \"EAS-0.6.0\"\r\n");
    assert_eq!(d.ask("@"), "I4 A \"0E1A500000000001\"\r\n");
    // Errors: unknown, lower case, parameters where none belong; not
    // ASCII, too long; a parameter the command cannot take.
    for bad in ["XYZ", "s", "S 1", "TA 1", ""] {
        assert_eq!(d.ask(bad), "ES\r\n", "{bad:?}");
    }
    assert_eq!(d.bytes(b"S\xff\r\n"), ["ET\r\n"]);
    assert_eq!(d.bytes(&[b'S'; 70]).len(), 0);
    assert_eq!(d.bytes(b"\r\n"), ["ET\r\n"]);
    assert_eq!(d.ask("TA 5 lb"), "EL\r\n");
    assert_eq!(d.ask("TA -5 g"), "EL\r\n");
}

#[test]
fn weights_in_grams_match_the_true_mass() {
    let mut d = dev("weight-sequence", 2);
    // Nothing read yet: not executable.
    assert_eq!(d.ask("SI"), "S I\r\n");
    d.run(1900);
    // The 6 N pan, settled: S answers at once.
    let s = d.ask("S");
    let g = weight(&s, "S", 'S', "g");
    let truth = grams(d.truth_n, STANDARD_GRAVITY_MPS2);
    // The reading's sigma (b_rel_sigma 5e-4 of the gross, the noise) and
    // the rounding to the 1 g display interval.
    let m = d.app.last().unwrap();
    let sigma_g = grams(m.sigma_n.unwrap(), STANDARD_GRAVITY_MPS2);
    assert!(
        (g - truth).abs() <= 3.0 * sigma_g + 0.5,
        "S read {g} g, the truth is {truth:.2} g (sigma {sigma_g:.2} g)"
    );
    assert!((g - 612.0).abs() <= 1.0, "{g}");
    // SI: the same, stable.
    assert_eq!(weight(&d.ask("SI"), "S", 'S', "g"), g);
    // Local gravity 9.78 (equator): the same weight is 0.27 % more mass.
    let mut e = dev_with("weight-sequence", 2, |c| c.gravity_mps2 = 9.78);
    e.run(1900);
    let g2 = weight(&e.ask("S"), "S", 'S', "g");
    assert!(
        (g2 - grams(e.truth_n, 9.78)).abs() <= 3.0 * sigma_g + 0.5,
        "{g2}"
    );
    assert!(
        (g2 - g * STANDARD_GRAVITY_MPS2 / 9.78).abs() <= 1.0,
        "{g} g at 9.80665 is {g2} g at 9.78"
    );
}

#[test]
fn the_gravity_key_set_over_the_binary_protocol_changes_the_grams() {
    let mut d = dev("weight-sequence", 3);
    d.run(1900);
    let before = weight(&d.ask("S"), "S", 'S', "g");
    let r = d.request(
        7,
        Message::SetConfig {
            key: config_key::GRAVITY_MPS2,
            value: 1.625,
        },
    );
    assert!(matches!(r, Message::ConfigValue { .. }), "{r:?}");
    // A new configuration rebuilds the tables and restarts the filters:
    // S waits for the next stable reading.
    assert!(d.send("S").is_empty(), "S waits");
    let (line, _) = d.until_line(STABLE_TIMEOUT_MS).expect("S answers");
    let after = weight(&line, "S", 'S', "g");
    let expect = grams(d.truth_n, 1.625);
    assert!(
        (after - expect).abs() <= 0.002 * expect,
        "{:.3} N at 1.625 m/s^2 is {expect:.0} g, read {after} (before: {before} g)",
        d.truth_n
    );
    // Units: kg, mg, N, mN.
    for (code, unit, per_n) in [
        (1.0, "kg", 1.0 / 1.625),
        (2.0, "mg", 1e6 / 1.625),
        (3.0, "N", 1.0),
        (4.0, "mN", 1e3),
    ] {
        d.request(
            8,
            Message::SetConfig {
                key: config_key::DISPLAY_UNIT,
                value: code,
            },
        );
        d.run(1500);
        let v = weight(&d.ask("SI"), "S", 'S', unit);
        let want = d.truth_n * per_n;
        assert!((v - want).abs() <= 0.01 * want, "{v} {unit}, truth {want}");
    }
}

#[test]
fn s_waits_for_stability_and_gives_up_after_its_timeout() {
    let mut d = dev("weight-sequence", 4);
    d.run(2010);
    // 0.2 N went on at 2.0 s: S waits for the new stable reading.
    assert!(d.send("S").is_empty());
    let (line, t) = d.until_line(5000).expect("S answers once stable");
    assert!(t > 2000, "not before the load changed: {t} ms");
    let g = weight(&line, "S", 'S', "g");
    assert!(
        (g - grams(6.2, STANDARD_GRAVITY_MPS2)).abs() <= 1.5,
        "{g} g"
    );
    // Without a right-tip reading there is no weight: S I at the timeout.
    let dead = RawSample {
        psi0: None,
        psie: Some(AngleSample {
            code: 0,
            valid: false,
        }),
        quad_count: 0,
        quad_invalid: 0,
        home_switch: false,
        quad_index: None,
    };
    let mut d = dev("weight-sequence", 4);
    assert!(d.send("S").is_empty());
    let mut got = None;
    for ms in 1..=STABLE_TIMEOUT_MS + 10 {
        let mut tx = [0u8; 256];
        let n = d.app.on_sample(ms, dead, &mut tx);
        if n > 0 {
            got = Some((String::from_utf8(tx[..n].to_vec()).unwrap(), ms));
            break;
        }
    }
    let (line, ms) = got.expect("S answers at its timeout");
    assert_eq!(line, "S I\r\n");
    assert!(ms >= STABLE_TIMEOUT_MS, "{ms}");
    // A command that waits is answered `I` when another one comes first.
    assert!(d.send("Z").is_empty());
    assert_eq!(d.send("SI"), ["Z I\r\n", "S I\r\n"]);
}

#[test]
fn zero_and_tare_as_the_manual_has_them() {
    let mut d = dev("weight-sequence", 5);
    d.run(1900);
    assert_eq!(d.ask("Z"), "Z A\r\n");
    d.run(600);
    // 0.2 N on top of the zeroed pan (at 2 s): 20 g, within a gram.
    d.run(1500);
    let net = weight(&d.ask("S"), "S", 'S', "g");
    assert!((net - 20.4).abs() <= 1.5, "{net}");
    let t = weight(&d.ask("T"), "T", 'S', "g");
    assert_eq!(t, net);
    assert_eq!(weight(&d.ask("TA"), "TA", 'A', "g"), t);
    // Net of the tare at once.
    let si = d.ask("SI");
    assert!(si.starts_with("S D") || si.starts_with("S S"), "{si}");
    assert!(weight(&si, "S", si.as_bytes()[2] as char, "g").abs() <= 1.0);
    // A preset tare, in another unit.
    assert_eq!(d.ask("TA 0.1 N"), format!("TA A {:>10} g\r\n", 10));
    assert_eq!(weight(&d.ask("TA"), "TA", 'A', "g"), 10.0);
    assert_eq!(d.ask("TAC"), "TAC A\r\n");
    assert_eq!(d.ask("TA"), format!("TA A {:>10} g\r\n", 0));
    d.run(500);
    let ti = d.ask("TI");
    assert!(ti.starts_with("TI S ") || ti.starts_with("TI D "), "{ti}");
    let zi = d.ask("ZI");
    assert!(zi == "ZI S\r\n" || zi == "ZI D\r\n", "{zi}");
    // Zero and tare are stored: after @ (the power-on state) the tare is
    // gone with the zero that cleared it, and the zero stays.
    assert_eq!(d.ask("@"), "I4 A \"0E1A500000000001\"\r\n");
    let z = d.app.pipeline().zero_tare();
    assert!(z.zeroed && !z.tared, "{z:?}");
}

#[test]
fn sir_repeats_until_the_next_command() {
    let mut d = dev("weight-sequence", 6);
    d.run(1500);
    let first = d.ask("SIR");
    weight(&first, "S", 'S', "g");
    let lines = d.run(1000);
    let n = lines.len() as u32;
    assert!(
        (1000 / REPEAT_MS - 1..=1000 / REPEAT_MS + 1).contains(&n),
        "{n} readings in 1 s"
    );
    for l in &lines {
        assert!(l.starts_with("S S ") || l.starts_with("S D "), "{l:?}");
    }
    assert!(d.ask("I4").starts_with("I4 A"));
    assert!(d.run(1000).is_empty(), "SIR stopped");
}

#[test]
fn over_and_under_range_are_plus_and_minus() {
    let mut d = dev("overload", 1);
    let mut seen = false;
    for _ in 0..100 {
        d.run(100);
        if d.app.last().unwrap().status.range() == elastica_firmware::pipeline::Range::Over {
            seen = true;
            break;
        }
    }
    assert!(seen, "the overload scenario goes over range");
    for (cmd, reply) in [
        ("S", "S +"),
        ("SI", "S +"),
        ("Z", "Z +"),
        ("T", "T +"),
        ("ZI", "ZI +"),
        ("TI", "TI +"),
    ] {
        assert_eq!(d.ask(cmd), format!("{reply}\r\n"));
    }
    let mut d = dev("below-range", 1);
    let mut seen = false;
    for _ in 0..100 {
        d.run(100);
        if d.app.last().unwrap().status.range() == elastica_firmware::pipeline::Range::Under {
            seen = true;
            break;
        }
    }
    assert!(seen, "the below-range scenario goes under range");
    for (cmd, reply) in [("S", "S -"), ("SI", "S -"), ("Z", "Z -"), ("T", "T -")] {
        assert_eq!(d.ask(cmd), format!("{reply}\r\n"));
    }
}

#[test]
fn text_and_binary_take_turns_on_one_line() {
    let mut d = dev("weight-sequence", 7);
    d.run(1500);
    assert!(d.ask("SI").starts_with("S S"));
    let r = d.request(1, Message::Identify);
    assert!(matches!(r, Message::IdentifyReply { .. }), "{r:?}");
    assert!(d.ask("SI").starts_with("S S"));
    // A half line, then a binary request: the request is answered, the
    // half line costs nothing.
    assert!(d.bytes(b"S").is_empty());
    assert!(matches!(
        d.request(2, Message::Status),
        Message::StatusReply { .. }
    ));
    assert!(d.ask("SI").starts_with("S S"));
    // A stream running: SIR's lines and the frames interleave, each whole.
    assert!(matches!(
        d.request(
            3,
            Message::StreamStart {
                rate_hz: 50,
                raw: false,
                guidance: false
            }
        ),
        Message::Ack { .. }
    ));
    d.ask("SIR");
    let before = d.frames.len();
    let lines = d.run(1000);
    assert!(lines.len() >= 9, "{}", lines.len());
    assert!(d.frames.len() - before >= 45, "{}", d.frames.len() - before);
    // No frame lost to the text between them: the stream's sequence
    // numbers run on without a gap.
    let seqs: Vec<u16> = d.frames[before..]
        .iter()
        .filter(|f| matches!(f.msg, Message::Measurement(_)))
        .map(|f| f.seq)
        .collect();
    assert!(
        seqs.windows(2).all(|w| w[1] == w[0].wrapping_add(1)),
        "{seqs:?}"
    );
}

#[test]
fn every_random_line_gets_one_well_formed_reply() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config as PtConfig, TestRunner};
    let cell = std::cell::RefCell::new(dev("weight-sequence", 8));
    cell.borrow_mut().run(1500);
    let mut runner = TestRunner::new(PtConfig {
        cases: 2000,
        ..PtConfig::default()
    });
    let line = prop::collection::vec(
        prop_oneof![3 => 0x20u8..0x7F, 1 => any::<u8>().prop_filter("no CR LF NUL", |b| ![b'\r', b'\n', 0].contains(b))],
        0..80,
    );
    let ok = regex_lite(&[
        "ES", "ET", "EL", "I0 ", "I1 A ", "I2 A ", "I3 A ", "I4 A ", "I5 A ", "S ", "Z ", "ZI ",
        "T ", "TI ", "TA ", "TAC ",
    ]);
    runner
        .run(&line, |bytes| {
            let mut d = cell.borrow_mut();
            let mut b = bytes.clone();
            b.extend_from_slice(b"\r\n");
            let mut replies = d.bytes(&b);
            // A line that waits (S, Z, T) is answered by the next one or
            // the timeout.
            if replies.is_empty() {
                replies = d.send("SI");
                prop_assert!(replies.len() == 2, "{:?} then SI: {replies:?}", bytes);
                replies.truncate(1);
            }
            if replies[0].starts_with("I0 ") {
                prop_assert_eq!(replies.len(), 16);
            } else {
                prop_assert_eq!(replies.len(), 1, "{:?}: {:?}", bytes, replies);
            }
            prop_assert!(ok(&replies[0]), "{:?}: {:?}", bytes, replies);
            d.send("SI");
            Ok(())
        })
        .unwrap();
    // Still a working instrument.
    let mut d = cell.into_inner();
    d.run(500);
    assert!(matches!(
        d.request(9, Message::Identify),
        Message::IdentifyReply { .. }
    ));
}

/// Whether a line starts with one of `heads` and ends with CR LF.
fn regex_lite(heads: &'static [&'static str]) -> impl Fn(&str) -> bool {
    move |l: &str| l.ends_with("\r\n") && heads.iter().any(|h| l.starts_with(h))
}

/// A display setting (unit, local gravity, baud
/// rate) changes how a weight is shown, not what it is: the zero and the
/// tare stay, in force and stored; a key that changes the weighing clears
/// them.
#[test]
fn display_settings_keep_the_zero_and_the_tare() {
    let mut d = dev("weight-sequence", 5);
    d.run(1900);
    assert_eq!(d.ask("Z"), "Z A\r\n");
    assert_eq!(d.ask("TA 20 g"), format!("TA A {:>10} g\r\n", 20));
    let before = d.app.pipeline().zero_tare();
    for (seq, key, value) in [
        (1, config_key::DISPLAY_UNIT, 1.0),
        (2, config_key::GRAVITY_MPS2, 9.79),
        (3, config_key::BAUD, 9600.0),
        (4, config_key::SCALE_INTERVAL_N, 0.02),
    ] {
        assert_eq!(
            d.request(seq, Message::SetConfig { key, value }),
            Message::ConfigValue { key, value }
        );
        assert_eq!(d.app.pipeline().zero_tare(), before, "key {key}");
    }
    // 20 g at standard gravity, shown in kg at the new gravity, rounded
    // to the new interval (0.02 N is 2.04 g: 0.002 kg).
    let tare_kg = 20e-3 * STANDARD_GRAVITY_MPS2 / 9.79;
    let shown = weight(&d.ask("TA"), "TA", 'A', "kg");
    assert!(
        (shown - tare_kg).abs() <= 0.001,
        "{shown} against {tare_kg}"
    );
    // Stored: a restart (MT-SICS @) finds them again.
    d.ask("@");
    assert_eq!(d.app.pipeline().zero_tare(), before);
    // The stiffness changes the weight read from the same angles: cleared.
    let b = d.app.pipeline().config().b_nm2 * 1.001;
    d.request(
        5,
        Message::SetConfig {
            key: config_key::B_NM2,
            value: b,
        },
    );
    let z = d.app.pipeline().zero_tare();
    assert!(!z.zeroed && !z.tared, "{z:?}");
}

/// `T` on a negative net weight is below the taring
/// range (`T -`), as a negative preset tare is refused; nothing is taken.
#[test]
fn a_negative_net_weight_cannot_be_tared() {
    let mut d = dev("weight-sequence", 5);
    // Zero with 0.4 N on the pan (4-6 s), then 0.2 N (6-8 s): -0.2 N net.
    d.run(5500);
    assert_eq!(d.ask("Z"), "Z A\r\n");
    d.run(2000);
    let net = weight(&d.ask("S"), "S", 'S', "g");
    assert!(net < -15.0, "{net}");
    assert_eq!(d.ask("T"), "T -\r\n");
    let ti = d.ask("TI");
    assert_eq!(ti, "TI -\r\n");
    assert_eq!(d.ask("TA -40 g"), "EL\r\n");
    let z = d.app.pipeline().zero_tare();
    assert!(!z.tared && z.tare_n == 0.0, "{z:?}");
    assert_eq!(
        d.request(1, Message::Tare),
        Message::Error {
            of: elastica_proto::kind::TARE,
            code: elastica_proto::error_code::OUT_OF_RANGE
        }
    );
}

/// The display interval must suit the capacity (at
/// least 100 intervals up to Max) and every weight must fit MT-SICS's
/// 10-character field: a 1,000,000 N interval on a 12 N scale and a
/// 1e-9 N one shown in mg are refused, and the scale keeps weighing.
#[test]
fn the_display_interval_must_suit_the_capacity_and_the_field() {
    let mut d = dev("weight-sequence", 5);
    d.run(1900);
    let out_of_range = |key| Message::Error {
        of: key,
        code: elastica_proto::error_code::OUT_OF_RANGE,
    };
    let set = elastica_proto::kind::SET_CONFIG;
    for value in [1e6, 0.2] {
        let m = d.request(
            1,
            Message::SetConfig {
                key: config_key::SCALE_INTERVAL_N,
                value,
            },
        );
        assert_eq!(m, out_of_range(set), "e = {value} N on a 12 N scale");
    }
    d.request(
        2,
        Message::SetConfig {
            key: config_key::DISPLAY_UNIT,
            value: 2.0,
        },
    );
    let m = d.request(
        3,
        Message::SetConfig {
            key: config_key::SCALE_INTERVAL_N,
            value: 1e-9,
        },
    );
    assert_eq!(m, out_of_range(set), "1e-9 N in mg overflows the field");
    // The finest interval in mg that fits: every reply's field is 10 wide.
    let m = d.request(
        4,
        Message::SetConfig {
            key: config_key::SCALE_INTERVAL_N,
            value: 1e-4,
        },
    );
    assert!(matches!(m, Message::ConfigValue { .. }), "{m:?}");
    d.run(2500);
    let s = d.ask("SI");
    weight(&s, "S", s.as_bytes()[2] as char, "mg");
    let cap = d.ask("I2");
    assert!(cap.starts_with("I2 A \"") && cap.contains(" mg\""), "{cap}");
}

//! The prototype as it will be built, over a real pty against the virtual
//! instrument: homing an incremental counter (`elastica home`, the status
//! saying "not homed" until then), and the guidance back to balance in
//! `monitor`'s words and JSON.

mod common;
use common::{Clocked, json_num, run, text};

/// `monitor ARGS` against `dev` standing at `from_s`, time running on in
/// steps of `step_s` once it streams ([`Clocked::client`]): its stdout and
/// stderr.
fn stream(dev: &mut Clocked, args: &[&str], from_s: f64, step_s: f64) -> String {
    let o = dev.client(args, from_s, step_s);
    assert!(o.status.success(), "{}", text(&o));
    text(&o)
}

/// `elastica status --json` against `dev` standing at `from_s` (it takes
/// one reading of the stream, at `from_s`: [`Clocked::client`]). Its text
/// (for messages) and its object.
fn status_json(dev: &mut Clocked, from_s: f64) -> (String, serde_json::Value) {
    let port = dev.port.clone();
    let st = dev.client(&["status", "--port", &port, "--json"], from_s, 0.1);
    let j = String::from_utf8_lossy(&st.stdout).to_string();
    let v = serde_json::from_str(j.trim()).unwrap_or_else(|e| panic!("{e}: {j}"));
    (j, v)
}

#[test]
fn an_instrument_that_homes_gives_no_weight_until_homed() {
    // The hand reaches the weight's end stop near 5.2 s of the scenario
    // and slides the rod back from 8 s, to its balance by 10.5 s.
    let mut dev = Clocked::start(&["--scenario", "homing"]);
    let port = dev.port.clone();
    dev.run_to(0.6);
    let (j, v) = status_json(&mut dev, 0.6);
    assert!(v["homed"].as_str().unwrap().starts_with("no"), "{j}");
    assert!(
        v["status"].as_str().unwrap().contains("unreferenced"),
        "{j}"
    );
    assert!(v["weight_g"].is_null(), "no weight before homing: {j}");
    // Mid-travel: home is refused, and says what to do.
    let o = run(&["home", "--port", &port]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("push it there"), "{}", text(&o));
    // At rest against the stop: homed.
    dev.run_to(6.0);
    let o = run(&["home", "--port", &port, "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let (j, v) = status_json(&mut dev, 6.0);
    assert_eq!(v["homed"], "yes", "{j}");
    // Back at the balance: weights, and the guidance in words.
    dev.run_to(12.0);
    let out = stream(
        &mut dev,
        &["monitor", "--port", &port, "--count", "10", "--unit", "N"],
        12.0,
        0.2,
    );
    let last = out
        .lines()
        .rfind(|l| l.contains(" s "))
        .unwrap()
        .to_string();
    assert!(
        last.contains("+6.00 N") && last.contains(" N  sigma "),
        "{out}"
    );
    assert!(
        last.contains("held ") && last.contains(" of 2.00 N"),
        "{out}"
    );
    assert!(
        last.contains("at its balance") || last.contains("balance "),
        "{out}"
    );
}

#[test]
fn monitor_guides_a_rod_that_ran_out_back_to_balance() {
    // re-centre: the rod runs out at 3 s and rests at the end stop until
    // the hand moves it at 5 s.
    let mut dev = Clocked::start(&["--scenario", "re-centre"]);
    let port = dev.port.clone();
    dev.run_to(4.2);
    let args = ["monitor", "--port", &port, "--count", "3", "--rate", "20"];
    let out = stream(&mut dev, &args, 4.2, 0.05);
    // At the end stop: re-centre the rod, and where its balance is.
    assert!(out.contains("end_stop"), "{out}");
    assert!(out.contains("re-centre the rod"), "{out}");
    assert!(
        out.contains("at an end stop; balance") && out.contains("toward the counterweight"),
        "{out}"
    );
    // JSON carries the guidance as numbers (null where there is none).
    let args = [
        "monitor", "--port", &port, "--count", "3", "--rate", "20", "--json",
    ];
    let out = stream(&mut dev, &args, 4.5, 0.05);
    let json = out
        .lines()
        .filter(|l| l.starts_with('{'))
        .collect::<Vec<_>>()
        .join("\n");
    let to = json_num(&json, "to_balance_m");
    assert!(
        to > 0.1,
        "from the weight's end stop toward a longer left arm: {out}"
    );
    assert_eq!(json_num(&json, "limit_n"), 0.6, "{out}");
}

/// Zero refused on an overloaded scale says why and what to do, at once
/// and with the range's exit code (3).
#[test]
fn a_refused_zero_says_what_to_do() {
    let mut dev = Clocked::start(&["--scenario", "overload"]);
    dev.run_to(2.4); // 40 N on the pan by 1 s
    let o = run(&["zero", "--port", &dev.port, "--json"]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("\"over_range\"") && t.contains("is over range: remove weight"),
        "{t}"
    );
}

/// A spring-stabilised rod (the `spring` scenario: 150 N/m, an almost
/// frictionless sleeve) through the weight sequence, over the pty: the rod
/// settles by itself at every weight, every stable reading lies within 3
/// sigma of the weight on the pan, the sleeve holds almost nothing, and the
/// balance is stable (the spring beats dF/da).
#[test]
fn a_spring_stabilised_rod_weighs_the_sequence_by_itself() {
    // The simulator's timeline: 6.0 N, then 6.2, 6.4, 6.2, 6.0, 6.3 N every 2 s.
    let truth = |t: f64| match (t / 2.0) as usize {
        0 => 6.0,
        1 => 6.2,
        2 => 6.4,
        3 => 6.2,
        4 => 6.0,
        _ => 6.3,
    };
    // On the test's clock: the plateaus at their simulated times, however
    // busy the machine.
    let mut dev = Clocked::start(&["--scenario", "spring"]);
    let port = dev.port.clone();
    let o = dev.client(
        &[
            "monitor", "--port", &port, "--count", "180", "--rate", "20", "--json", "--unit", "N",
        ],
        0.0,
        0.05,
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let mut plateaus_stable = [false; 6];
    for line in out.lines().filter(|l| l.starts_with('{')) {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let t = v["t_s"].as_f64().unwrap();
        if !v["stable"].as_bool().unwrap() {
            continue;
        }
        let (p2, s) = (v["p2_n"].as_f64().unwrap(), v["sigma_n"].as_f64().unwrap());
        let z = (p2 - truth(t)) / s;
        assert!(z.abs() < 3.0, "z {z:.2} at {t} s: {line}");
        let held = v["held_n"].as_f64().unwrap();
        assert!(held.abs() < 0.05, "the spring carries the load: {line}");
        let k = v["balance_stiffness_n_per_m"].as_f64().unwrap();
        assert!(
            (-150.0..-100.0).contains(&k),
            "dF/da - k near 20 - 150 N/m: {line}"
        );
        plateaus_stable[((t / 2.0) as usize).min(5)] = true;
    }
    let seen = plateaus_stable.iter().filter(|s| **s).count();
    assert!(seen >= 4, "stable on {seen} of the plateaus: {out}");
}

/// An encoder with an index mark whose length the device has stored: not
/// homed at power-up, homed by one pass over the mark (no stop), and
/// `status` shows the stored mark.
#[test]
fn a_pass_over_the_stored_index_mark_homes_the_instrument() {
    // index-mark: the hand slides the rod from 0.2 m at 0.5 s, over the
    // mark (0.08 m) at 2.9 s, to rest at 0.06 m from 3.3 s.
    let mut dev = Clocked::start(&["--scenario", "index-mark"]);
    dev.run_to(0.6);
    let (j, v) = status_json(&mut dev, 0.6);
    assert!(v["homed"].as_str().unwrap().starts_with("no"), "{j}");
    let mark = v["index_mark_m"].as_f64().unwrap();
    assert!((mark - 0.08005).abs() < 1e-9, "{j}");
    dev.run_to(4.0);
    let (j, v) = status_json(&mut dev, 4.0);
    assert_eq!(v["homed"], "yes", "{j}");
    assert!(v["weight_g"].as_f64().unwrap() > 600.0, "{j}");
}

/// `elastica ports` asks a port that names itself as the scale who it is:
/// the answer names the firmware, the device and the board (here the
/// virtual one, over its pty).
#[test]
fn ports_asks_the_scale_who_it_is() {
    // The device's clock stands still: it answers all the same.
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let who = elastica_host::commands::ports::identify(&dev.port);
    dev.kill();
    let who = who.expect("the virtual device answers Identify");
    let [major, minor, patch] = elastica_firmware::app::FIRMWARE;
    let firmware = format!("elastica arm scale, firmware {major}.{minor}.{patch}, device ");
    assert!(who.starts_with(&firmware), "{who}");
    assert!(who.ends_with(", board virtual"), "{who}");
}

//! The prototype as it will be built, over a real pty against the virtual
//! instrument: homing an incremental counter (`elastica home`, the status
//! saying "not homed" until then), and the guidance back to balance in
//! `monitor`'s words and JSON.

mod common;
use common::{Kill, bin, device, json_num};
use std::time::{Duration, Instant};

fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().unwrap()
}

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `elastica status --json`: its text (for messages) and its object.
fn status_json(port: &str) -> (String, serde_json::Value) {
    let st = run(&["status", "--port", port, "--json"]);
    let j = String::from_utf8_lossy(&st.stdout).to_string();
    let v = serde_json::from_str(j.trim()).unwrap_or_else(|e| panic!("{e}: {j}"));
    (j, v)
}

#[test]
fn an_instrument_that_homes_gives_no_weight_until_homed() {
    // Sim time runs 4x: the hand reaches the weight's end stop near 5.2 s
    // (1.3 s of wall clock) and slides the rod back from 8 s (2 s).
    let (child, port) = device(&["--scenario", "homing", "--speed", "4"]);
    let _g = Kill(child);
    let t0 = Instant::now();
    std::thread::sleep(Duration::from_millis(150));
    let (j, v) = status_json(&port);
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
    // At the stop (from 1.3 s of wall clock on): homed.
    std::thread::sleep(Duration::from_millis(1600).saturating_sub(t0.elapsed()));
    let o = run(&["home", "--port", &port, "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let (j, v) = status_json(&port);
    assert_eq!(v["homed"], "yes", "{j}");
    // Back at the balance (from 10.5 s, 2.6 s of wall clock): weights, and
    // the guidance in words.
    std::thread::sleep(Duration::from_millis(3000).saturating_sub(t0.elapsed()));
    let o = run(&["monitor", "--port", &port, "--count", "10", "--unit", "N"]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let last = out
        .lines()
        .rfind(|l| l.contains(" s "))
        .unwrap()
        .to_string();
    assert!(last.contains("+6.0") && last.contains(" N  +- "), "{out}");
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
    // re-centre at 4x: the rod runs out at 3 s (0.75 s of wall clock),
    // rests at the end stop until the hand moves it at 5 s (1.25 s).
    let (child, port) = device(&["--scenario", "re-centre", "--speed", "4"]);
    let _g = Kill(child);
    std::thread::sleep(Duration::from_millis(1100));
    let o = run(&["monitor", "--port", &port, "--count", "3", "--rate", "20"]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    // At the end stop: re-centre the rod, and where its balance is.
    assert!(out.contains("end_stop"), "{out}");
    assert!(out.contains("re-centre the rod"), "{out}");
    assert!(
        out.contains("at an end stop; balance") && out.contains("toward the counterweight"),
        "{out}"
    );
    // JSON carries the guidance as numbers (null where there is none).
    let o = run(&[
        "monitor", "--port", &port, "--count", "3", "--rate", "20", "--json",
    ]);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let to = json_num(&out, "to_balance_m");
    assert!(
        to > 0.1,
        "from the weight's end stop toward a longer left arm: {out}"
    );
    assert_eq!(json_num(&out, "limit_n"), 0.6, "{out}");
}

/// Zero refused on an overloaded scale says why and what to do.
#[test]
fn a_refused_zero_says_what_to_do() {
    let (child, port) = device(&["--scenario", "overload", "--speed", "4"]);
    let _g = Kill(child);
    std::thread::sleep(Duration::from_millis(600)); // 40 N on the pan by 1 s
    let o = run(&["zero", "--port", &port]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("over_range") && t.contains("remove weight"),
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
    let (child, port) = device(&["--scenario", "spring", "--speed", "4"]);
    let _g = Kill(child);
    let o = run(&[
        "monitor", "--port", &port, "--count", "180", "--rate", "20", "--json", "--unit", "N",
    ]);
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
    // index-mark at 4x: the hand slides the rod from 0.2 m at 0.5 s, over
    // the mark (0.08 m) at 2.9 s (0.73 s of wall clock), to rest at 0.06 m
    // from 3.3 s (0.83 s).
    let (child, port) = device(&["--scenario", "index-mark", "--speed", "4"]);
    let _g = Kill(child);
    let t0 = Instant::now();
    std::thread::sleep(Duration::from_millis(150));
    let (j, v) = status_json(&port);
    assert!(v["homed"].as_str().unwrap().starts_with("no"), "{j}");
    let mark = v["index_mark_m"].as_f64().unwrap();
    assert!((mark - 0.08005).abs() < 1e-9, "{j}");
    std::thread::sleep(Duration::from_millis(1300).saturating_sub(t0.elapsed()));
    // (A loaded machine may run the device behind its clock: a few tries.)
    let (mut j, mut v) = status_json(&port);
    for _ in 0..20 {
        if v["homed"] == "yes" && v["weight_g"].is_number() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        (j, v) = status_json(&port);
    }
    assert_eq!(v["homed"], "yes", "{j}");
    assert!(v["weight_g"].as_f64().unwrap() > 600.0, "{j}");
}

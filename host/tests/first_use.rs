//! The tool as a new user meets it: one weight spelled one way (rounded to
//! the display interval d, as MT-SICS shows it), zero and tare saying what
//! they took, and each rough edge a first try finds, over the pty against
//! the virtual instrument or the CLI alone.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{Clocked, run, text};

/// The value of `key` in a text report (`key  value unit`).
fn row<'a>(report: &'a str, key: &str) -> &'a str {
    report
        .lines()
        .find(|l| l.split_whitespace().next() == Some(key))
        .unwrap_or_else(|| panic!("{key} missing: {report}"))
        .trim_start_matches(key)
        .trim()
}

/// One MT-SICS line to the device, its reply.
fn sics(dev: &Clocked, line: &str) -> String {
    let o = run(&["sics", "--port", &dev.port, line]);
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn one_load_is_one_number_everywhere_and_zero_and_tare_say_what_they_took() {
    // weight-sequence: the 6 N pan, 0.2 N placed at 2 s (20.39 g).
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let port = dev.port.clone();
    dev.run_to(1.0);
    // status on the empty pan: the gross weight rounded to 1 g (0.01 N).
    let st = dev.client(&["status", "--port", &port], 1.0, 0.05);
    let st = String::from_utf8_lossy(&st.stdout).to_string();
    assert_eq!(row(&st, "weight_g"), "612 g", "{st}");
    assert_eq!(row(&st, "d_g"), "1 g");
    assert!(row(&st, "flags").starts_with("0x"), "flags in hex: {st}");
    assert!(!st.contains("none g") && !st.contains("none N"), "{st}");
    let uptime = row(&st, "uptime_s");
    assert!(!uptime.contains("000 "), "no trailing zeros: {uptime}");
    // MT-SICS says the same number.
    assert_eq!(sics(&dev, "S"), "S S        612 g");
    // zero prints the zero it set, rounded the same way.
    let z = run(&["zero", "--port", &port]);
    let zt = text(&z);
    assert!(z.status.success(), "{zt}");
    assert_eq!(row(&zt, "zero_g"), "612 g", "{zt}");
    // (A zero restarts the stability window: time runs on before the next;
    // status ran it on as far as it needed.)
    let now = dev.now();
    assert!(now < 1.5, "the zero on the empty pan: {now}");
    dev.run_to(now + 0.45);
    let zj = run(&["zero", "--port", &port, "--json", "--unit", "N"]);
    let v: serde_json::Value = serde_json::from_slice(&zj.stdout).unwrap();
    let zero_n = v["zero_n"]
        .as_f64()
        .unwrap_or_else(|| panic!("{v} {}", text(&zj)));
    assert!((zero_n - 6.0).abs() < 0.01, "full precision in JSON: {v}");
    assert_ne!(zero_n, 6.0);
    // 0.2 N placed at 2 s: tare takes 20 g, and says so.
    dev.run_to(3.5);
    let t = run(&["tare", "--port", &port]);
    let tt = text(&t);
    assert!(t.status.success(), "{tt}");
    assert_eq!(row(&tt, "tare_g"), "20 g", "{tt}");
    assert_eq!(sics(&dev, "TA"), "TA A         20 g");
    // The zero rows of status: the adjusted zero, the range used.
    let st = dev.client(&["status", "--port", &port], 3.5, 0.05);
    let st = String::from_utf8_lossy(&st.stdout).to_string();
    assert_eq!(row(&st, "tare_g"), "20 g", "{st}");
    assert_eq!(row(&st, "adjusted_zero_g"), "612 g", "{st}");
    assert_eq!(row(&st, "initial_zero"), "off");
    // monitor on a terminal-less pipe: the rounded net weight.
    let m = dev.client(&["monitor", "--port", &port, "--count", "3"], 3.5, 0.05);
    let mt = String::from_utf8_lossy(&m.stdout);
    assert!(mt.lines().all(|l| l.contains("  0 g  sigma ")), "{mt}");
}

#[test]
fn a_zero_beyond_the_zero_setting_range_is_refused_with_the_distance() {
    // step-load: the 6 N pan, 0.5 N placed at 2 s; 4 % of Max is 0.48 N.
    let mut dev = Clocked::start(&["--scenario", "step-load"]);
    dev.run_to(1.5);
    assert!(run(&["zero", "--port", &dev.port]).status.success());
    dev.run_to(4.0);
    let o = run(&["zero", "--port", &dev.port]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("the load is 51 g from the adjusted zero (612 g), beyond the zero-setting range of +-49 g (4 % of Max 1224 g)"),
        "{e}"
    );
    assert!(
        e.contains(&format!("elastica calibrate --port {}", dev.port)),
        "{e}"
    );
}

#[test]
fn sics_says_which_rule_a_line_broke() {
    let dev = Clocked::start(&["--scenario", "weight-sequence"]);
    for (line, want) in [
        ("S 1", "S takes no parameter"),
        ("s", "commands are upper case: S, not s"),
        ("XY", "does not know \"XY\""),
    ] {
        let o = run(&["sics", "--port", &dev.port, line]);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(want), "{line}: {e}");
    }
}

#[test]
fn home_says_the_one_reason_that_applies_with_the_port() {
    // The default instrument does not home.
    let dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let o = run(&["home", "--port", &dev.port]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("not configured to home")
            && e.contains(&format!("elastica config set --port {} homing 1", dev.port)),
        "{e}"
    );
    assert!(!e.contains("home it"), "not circular: {e}");
}

#[test]
fn config_names_are_the_schemas_and_a_typo_gets_the_nearest() {
    let dev = Clocked::start(&["--scenario", "weight-sequence"]);
    // Every key pull writes, get reads.
    let o = run(&["config", "get", "--port", &dev.port, "psi0_offset_rad"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&["config", "get", "--port", &dev.port, "psi0_ofset_rad"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(e.contains("did you mean psi0_offset_rad "), "{e}");
    // A new gravity warns that the calibration was made at another.
    let o = run(&[
        "config",
        "set",
        "--port",
        &dev.port,
        "calibration_gravity_mps2",
        "9.80665",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&[
        "config",
        "set",
        "--port",
        &dev.port,
        "gravity_mps2",
        "9.7803",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && e.contains("the calibration was made with masses weighed at 9.80665"),
        "{e}"
    );
}

#[test]
fn ports_lists_a_running_virtual_instrument() {
    let dev = Clocked::start(&["--scenario", "step-load"]);
    let o = run(&["ports"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.lines().any(|l| l.starts_with(&dev.port)
            && l.contains("virtual instrument")
            && l.contains("scenario step-load")),
        "{out}"
    );
}

#[test]
fn the_cli_alone() {
    // A mistyped subcommand or option: clap's suggestion on the one line.
    let e = text(&run(&["stauts"]));
    assert!(e.contains("similar subcommand exists: 'status'"), "{e}");
    let e = text(&run(&["status", "--prot", "x"]));
    assert!(e.contains("'--port'"), "{e}");
    // An error carries the limit it refers to.
    let e = text(&run(&[
        "forward",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "1",
    ]));
    assert!(
        e.contains("below the minimum measurable weight 4.438387 N"),
        "{e}"
    );
    // design gives the spring's rest length: the balance of the weight it
    // is put at, which forward confirms.
    let scale = [
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
    ];
    let o = run(&[&["design", "--json", "--rest-at-n", "8"], &scale[..]].concat());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rest = v["spring_rest_m"].as_f64().unwrap();
    assert!((rest - 0.278_240_709_009_155).abs() < 1e-9, "{v}");
    // plot shape --json prints JSON; its help and the top help say PNG.
    let dir = std::env::temp_dir().join(format!("elastica-first-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("rod.svg");
    let o = run(&[
        &[
            "plot",
            "shape",
            "--p2",
            "8",
            "--json",
            "--out",
            png.to_str().unwrap(),
        ],
        &scale[..],
    ]
    .concat());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["bytes"].as_i64().unwrap() > 1000);
    let svg = std::fs::read_to_string(&png).unwrap();
    assert!(svg.contains(">100 mm</text>"), "a scale bar");
    assert!(text(&run(&["--help"])).contains("Plots as SVG or PNG"));
    std::fs::remove_dir_all(&dir).ok();
}

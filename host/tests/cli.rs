//! The `elastica` binary end to end: values, JSON keys, exit codes, and no
//! panic on any input.

use proptest::prelude::*;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_elastica"))
        .args(args)
        .output()
        .unwrap()
}

/// Extracts a number from the flat JSON object the tool prints (which
/// must parse as JSON).
fn field(json: &str, key: &str) -> Option<f64> {
    let v: serde_json::Value = serde_json::from_str(json.trim()).expect("valid JSON");
    v.get(key)?.as_f64()
}

const SCALE30: [&str; 8] = [
    "--alpha-deg",
    "30",
    "--p1",
    "5",
    "--b",
    "0.1",
    "--lbar",
    "0.5",
];

#[test]
fn forward_fig39_json() {
    let o = run(&[
        "forward",
        "--alpha-deg",
        "0",
        "--p1",
        "2",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "3",
        "--json",
    ]);
    assert!(o.status.success());
    let j = String::from_utf8(o.stdout).unwrap();
    for key in [
        "psi0_deg",
        "psie_deg",
        "theta0_deg",
        "theta_end_deg",
        "a_eq_m",
        "m1_nm",
        "m2_nm",
        "sensitivity_m_per_n",
        "steelyard_sensitivity_m_per_n",
    ] {
        assert!(field(&j, key).is_some(), "missing {key} in {j}");
    }
    assert!((field(&j, "theta_end_deg").unwrap() - 131.810_314_895_779).abs() < 1e-10);
    assert!((field(&j, "a_eq_m").unwrap() - 0.072_685_653_263_4).abs() < 1e-12);
    // Every digit: the number reads back as the double computed.
    assert!(j.contains("\"a_eq_m\":0.072685653263359"), "{j}");
}

#[test]
fn invert_every_mode() {
    let e = [
        "--psi0-deg",
        "8.292126844127479",
        "--psie-deg",
        "128.20420073132021",
        "--a-eq",
        "0.27824070900915499",
    ];
    for mode in ["angles", "length", "right-arm", "fused", "friction"] {
        let mut args = vec!["invert"];
        args.extend(SCALE30);
        args.extend(e);
        args.extend(["--mode", mode, "--json"]);
        let o = run(&args);
        let j = String::from_utf8(o.stdout).unwrap();
        assert!(o.status.success(), "{mode}: {j}");
        assert!(
            (field(&j, "p2_n").unwrap() - 8.0).abs() < 1e-9,
            "{mode}: {j}"
        );
        assert!(field(&j, "condition").is_some());
        assert!(j.contains(&format!("\"mode\":\"{mode}\"")));
        assert!(!j.contains("p2_sigma_n"), "no sigma without --sigma-*: {j}");
    }
    let mut args = vec!["invert"];
    args.extend(SCALE30);
    args.extend(e);
    args.extend(["--sigma-psi-deg", "0.05", "--sigma-a-eq", "1e-4", "--json"]);
    let j = String::from_utf8(run(&args).stdout).unwrap();
    for key in ["p2_sigma_n", "friction_n", "chi2"] {
        assert!(field(&j, key).is_some(), "{key}: {j}");
    }
    // Mode angles needs no B.
    let o = run(&[
        "invert",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--psi0-deg",
        "8.2921268441",
        "--psie-deg",
        "128.2042007313",
        "--mode",
        "angles",
    ]);
    assert!(o.status.success());
    let o = run(&[
        "invert",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--a-eq",
        "0.2782407090091550",
        "--psi0-deg",
        "8.292126844127479",
        "--mode",
        "stiffness",
        "--json",
    ]);
    let j = String::from_utf8(o.stdout).unwrap();
    assert!((field(&j, "b_nm2").unwrap() - 0.1).abs() < 1e-12, "{j}");
}

#[test]
fn range_reports_minimum_and_zero_at_90() {
    let mut args = vec!["range"];
    args.extend(SCALE30);
    args.push("--json");
    let j = String::from_utf8(run(&args).stdout).unwrap();
    assert!(
        (field(&j, "p2_min_n").unwrap() - 4.438_386_565_52).abs() < 1e-9,
        "{j}"
    );
    let j = String::from_utf8(
        run(&[
            "range",
            "--alpha-deg",
            "90",
            "--p1",
            "5",
            "--b",
            "0.1",
            "--lbar",
            "0.5",
            "--json",
        ])
        .stdout,
    )
    .unwrap();
    // Every positive weight balances at the horizontal: the minimum is 0.
    assert_eq!(field(&j, "p2_min_n"), Some(0.0), "{j}");
}

#[test]
fn errors_have_codes_and_json() {
    let mut args = vec!["forward"];
    args.extend(SCALE30);
    args.extend(["--p2", "1", "--json"]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(3));
    let j = String::from_utf8(o.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(j.trim()).unwrap();
    assert_eq!(v["error"]["kind"], "below_range", "{j}");
    assert_eq!(String::from_utf8(o.stderr).unwrap().lines().count(), 1);
    let o = run(&[
        "forward",
        "--alpha-deg",
        "95",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8(o.stderr).unwrap().contains("--alpha-deg"));
    let o = run(&[
        "invert",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--a-eq",
        "0.2",
        "--mode",
        "length",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8(o.stderr).unwrap().contains("--b"));
    let o = run(&["forward", "--nonsense"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8(o.stderr).unwrap().lines().count(), 1);
    // A missing required flag is named, on the one line.
    let o = run(&["calibrate", "--port", "/dev/null", "--weights", "0,1,2"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8(o.stderr).unwrap();
    assert!(e.lines().count() == 1 && e.contains("--pan"), "{e}");
}

#[test]
fn help_has_examples() {
    for cmd in [
        "forward",
        "invert",
        "range",
        "simulate",
        "sim-device",
        "monitor",
        "status",
        "zero",
        "tare",
        "demo",
        "config",
        "ports",
        "replay",
    ] {
        let o = run(&[cmd, "--help"]);
        assert!(o.status.success());
        assert!(
            String::from_utf8(o.stdout).unwrap().contains("Example"),
            "{cmd}"
        );
    }
}

fn arg() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:e}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        (-10.0f64..200.0).prop_map(|v| v.to_string()),
        Just("1e308".to_string()),
        Just("".to_string()),
        Just("x".to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]
    #[test]
    fn cli_never_panics(v in proptest::collection::vec(arg(), 9), which in 0usize..4) {
        let (a, p1, b, l) = (&v[0], &v[1], &v[2], &v[3]);
        let base = ["--alpha-deg", a, "--p1", p1, "--b", b, "--lbar", l];
        let mut args: Vec<&str> = match which {
            0 => vec!["forward"],
            1 => vec!["invert"],
            2 => vec!["range"],
            _ => vec!["invert", "--mode", "angles"],
        };
        args.extend(base);
        match which {
            0 => args.extend(["--p2", &v[4]]),
            2 => args.extend(["--s-min", &v[8]]),
            _ => args.extend(["--psi0-deg", &v[5], "--psie-deg", &v[6], "--a-eq", &v[7], "--sigma-psi-deg", &v[8]]),
        }
        args.push("--json");
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
        prop_assert!(matches!(o.status.code(), Some(0..=3)), "{args:?}: {:?}", o.status);
        let out = String::from_utf8_lossy(&o.stdout);
        // No non-finite number comes out (a refusal may quote the input).
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap_or_default();
        let numbers = if o.status.success() { v.to_string() } else { v["error"]["kind"].to_string() };
        prop_assert!(!numbers.contains("NaN") && !numbers.contains("inf"), "{args:?}: {out}");
        if o.status.success() {
            prop_assert!(!out.contains("null") || which == 2, "{args:?}: {out}");
        }
    }
}

#[test]
fn simulate_lists_writes_traces_and_is_reproducible() {
    let o = run(&["simulate", "--list"]);
    assert!(o.status.success());
    let list = String::from_utf8(o.stdout).unwrap();
    for name in [
        "step-load",
        "weight-sequence",
        "friction",
        "temperature-drift",
        "glitchy-encoder",
        "stuck-sensor",
        "below-range",
        "overload",
        "bump",
    ] {
        assert!(list.contains(name), "{name} missing from --list");
    }
    let dir = std::env::temp_dir().join(format!("elastica-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    for (path, seed) in [(&a, "5"), (&b, "5"), (&c, "6")] {
        let o = run(&[
            "simulate",
            "--scenario",
            "glitchy-encoder",
            "--seed",
            seed,
            "--duration-s",
            "3",
            "--out",
            path.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (ta, tb, tc) = (
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        std::fs::read(&c).unwrap(),
    );
    assert_eq!(ta, tb);
    assert_ne!(ta, tc);
    let text = String::from_utf8(ta).unwrap();
    assert!(text.starts_with("# elastica-trace v2\n# scenario = glitchy-encoder\n# seed = 5\n"));
    assert_eq!(
        text.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 3000
    );
    // Parameter files: a known override applies, an unknown name is refused.
    let good = dir.join("good.toml");
    std::fs::write(&good, "friction_static_n = 3.0\nfriction_kinetic_n = 2.5\n").unwrap();
    let o = run(&[
        "simulate",
        "--scenario",
        "step-load",
        "--duration-s",
        "0.01",
        "--params",
        good.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        std::fs::read_to_string(&a)
            .unwrap()
            .contains("# friction_static_n = 3.0")
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "frictoin = 1\n").unwrap();
    let o = run(&[
        "simulate",
        "--scenario",
        "step-load",
        "--params",
        bad.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8(o.stderr)
            .unwrap()
            .contains("unknown parameter frictoin")
    );
    let o = run(&[
        "simulate",
        "--scenario",
        "nope",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plots_and_replay() {
    let dir = std::env::temp_dir().join(format!("elastica-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("c.svg");
    let o = run(&[
        "plot",
        "curves",
        "--alpha-deg",
        "0,30,60,90",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg")
            && text.contains("a_eq (m)")
            && text.contains("S (m/N)")
            && text.contains("steelyard")
    );
    assert_eq!(
        text.matches("<polyline").count(),
        10,
        "4 inclinations + steelyard, two panels"
    );
    let rod = dir.join("r.svg");
    let o = run(&[
        "plot",
        "shape",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "8",
        "--out",
        rod.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(std::fs::read_to_string(&rod).unwrap().contains("P2 = 8 N"));
    let o = run(&[
        "plot",
        "shape",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "8",
        "--out",
        "x.jpg",
    ]);
    assert_eq!(o.status.code(), Some(2));
    // PNG: the same plot rasterised at 2 px per SVG unit.
    let png = dir.join("r.png");
    let o = run(&[
        "plot",
        "shape",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--p2",
        "8",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let b = std::fs::read(&png).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    let wh = |at: usize| u32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let text = std::fs::read_to_string(&rod).unwrap();
    let svg_w: f64 = text
        .split("width=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|w| w.parse().ok())
        .unwrap();
    assert_eq!(wh(16), 2 * svg_w as u32, "IHDR width");
    assert!(wh(20) > 0);
    // Replay a simulated trace through the firmware pipeline.
    let trace = dir.join("t.csv");
    let out = dir.join("w.csv");
    assert!(
        run(&[
            "simulate",
            "--scenario",
            "weight-sequence",
            "--seed",
            "3",
            "--out",
            trace.to_str().unwrap()
        ])
        .status
        .success()
    );
    let o = run(&[
        "replay",
        "--trace",
        trace.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = String::from_utf8(o.stdout).unwrap();
    let frac = field(&j, "within_3_sigma_fraction").unwrap();
    assert!(frac > 0.95, "{j}");
    let w = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        w.lines().next(),
        Some("t_s,p2_g,sigma_g,repeat_sigma_g,friction_n,status,flags,stable,true_p2_g,d_g")
    );
    assert_eq!(w.lines().count(), 12_001);
    // Grams at standard gravity; a row has a weight exactly when its
    // status words do not say no_weight.
    let rows: Vec<Vec<&str>> = w.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for r in &rows {
        assert_eq!(r[1].is_empty(), r[5].contains("no_weight"), "{r:?}");
    }
    let settled = rows
        .iter()
        .find(|r| (r[0].parse::<f64>().unwrap() - 1.9).abs() < 5e-4)
        .unwrap();
    let (p, truth): (f64, f64) = (settled[1].parse().unwrap(), settled[8].parse().unwrap());
    // The repeatability is part of the combined sigma, and well below it
    // (B's 5e-4 of the weight is in the sigma only).
    let (sigma, repeat): (f64, f64) = (settled[2].parse().unwrap(), settled[3].parse().unwrap());
    assert!(repeat > 0.0 && repeat < 0.5 * sigma, "{settled:?}");
    assert!((truth - 6.0 / 9.80665 * 1000.0).abs() < 1e-9, "{settled:?}");
    assert!(
        (p - truth).abs() < 3.0 * settled[2].parse::<f64>().unwrap(),
        "{settled:?}"
    );
    assert_eq!(settled[7], "1", "stable at 1.9 s: {settled:?}");
    // In newtons on request.
    let o = run(&[
        "replay",
        "--trace",
        trace.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
        "--unit",
        "N",
    ]);
    assert!(o.status.success());
    let w = std::fs::read_to_string(&out).unwrap();
    assert!(
        w.starts_with("t_s,p2_n,sigma_n,repeat_sigma_n,friction_n,"),
        "{}",
        &w[..80]
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A homing board's trace replays as the board homes: the end-stop
/// switch and the index captures of a version 2 trace reference the
/// length, so the replay weighs; a version 1 trace (no such columns)
/// still reads, on the A/B lines alone, and cannot home.
#[test]
fn replay_homes_from_a_version_2_trace_and_reads_version_1() {
    let dir = std::env::temp_dir().join(format!("elastica-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for scenario in ["homing", "index-mark"] {
        let trace = dir.join(format!("{scenario}.csv"));
        let o = run(&[
            "simulate",
            "--scenario",
            scenario,
            "--seed",
            "4",
            "--out",
            trace.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = run(&["replay", "--trace", trace.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j = String::from_utf8(o.stdout).unwrap();
        assert!(j.contains("\"counter\":\"hardware\""), "{j}");
        let stable = field(&j, "stable_rows").unwrap();
        assert!(stable > 1000.0, "{scenario}: {j}");
        assert!(field(&j, "within_3_sigma_fraction").unwrap() > 0.99, "{j}");
        // The same trace as version 1 wrote it: without the board's columns.
        let text = std::fs::read_to_string(&trace).unwrap();
        let v2: Vec<&str> = text
            .lines()
            .find(|l| !l.starts_with('#'))
            .unwrap()
            .split(',')
            .collect();
        let keep: Vec<usize> = (0..v2.len())
            .filter(|&i| {
                !v2[i].starts_with("home_switch")
                    && !v2[i].starts_with("quad_counter")
                    && !v2[i].starts_with("quad_index")
            })
            .collect();
        let v1: String = text
            .lines()
            .map(|l| {
                if l.starts_with("# elastica-trace") {
                    "# elastica-trace v1".to_string()
                } else if l.starts_with('#') {
                    l.to_string()
                } else {
                    let f: Vec<&str> = l.split(',').collect();
                    keep.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
                }
            })
            .map(|l| l + "\n")
            .collect();
        let old = dir.join(format!("{scenario}-v1.csv"));
        std::fs::write(&old, v1).unwrap();
        let o = run(&["replay", "--trace", old.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j = String::from_utf8(o.stdout).unwrap();
        assert!(j.contains("\"counter\":\"polled\""), "{j}");
        assert_eq!(field(&j, "stable_rows"), Some(0.0), "{scenario} v1: {j}");
        let o = run(&[
            "replay",
            "--trace",
            old.to_str().unwrap(),
            "--counter",
            "hardware",
        ]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--counter polled"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The physics edges of the hardening issue, from the command line: each
/// exit code and value as it should be.
#[test]
fn physics_edges_from_the_command_line() {
    let code = |args: &[&str]| run(args).status.code();
    fn with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        let mut v: Vec<&str> = SCALE30.to_vec();
        v.extend_from_slice(extra);
        v
    }
    let invert = |extra: &[&str]| {
        let mut v = vec!["invert"];
        v.extend(with(extra));
        code(&v)
    };
    // psi0 above alpha in the angles mode: refused.
    assert_eq!(
        invert(&["--psi0-deg", "45", "--psie-deg", "128", "--mode", "angles"]),
        Some(2)
    );
    // psie at 180 exactly: over range in both right-arm modes; beyond: invalid.
    for mode in ["friction", "right-arm"] {
        assert_eq!(
            invert(&["--a-eq", "0.27824", "--psie-deg", "180", "--mode", mode]),
            Some(3),
            "{mode}"
        );
        assert_eq!(
            invert(&["--a-eq", "0.27824", "--psie-deg", "181", "--mode", mode]),
            Some(2),
            "{mode}"
        );
        assert_eq!(
            invert(&["--a-eq", "0.27824", "--psie-deg", "89", "--mode", mode]),
            Some(0),
            "{mode}"
        );
    }
    // (The horizontal's minimum weight, 0, is range_reports_minimum_and_zero_at_90's.)
    // Absurd but finite rods: bad input, not "did not converge".
    for (p1, b, lbar) in [
        ("1e300", "0.1", "0.5"),
        ("5", "1e-300", "0.5"),
        ("5", "0.1", "1e300"),
        ("5e-320", "0.1", "0.5"),
    ] {
        let args = [
            "forward",
            "--alpha-deg",
            "30",
            "--p1",
            p1,
            "--b",
            b,
            "--lbar",
            lbar,
            "--p2",
            "8",
        ];
        assert_eq!(code(&args), Some(2), "{args:?}");
    }
    // A sliding length of 1e-200 m: the minimum weight.
    let mut args = vec!["invert"];
    args.extend(with(&["--a-eq", "1e-200", "--mode", "length", "--json"]));
    let o = run(&args);
    let p2 = field(&String::from_utf8_lossy(&o.stdout), "p2_n").unwrap();
    assert!((p2 - 4.438_386_565_515_146).abs() < 1e-12, "{p2}");
    // Near the horizontal: 89.9999999999 deg keeps its complement.
    let o = run(&[
        "range",
        "--alpha-deg",
        "89.9999999999",
        "--p1",
        "5",
        "--b",
        "0.1",
        "--lbar",
        "0.5",
        "--json",
    ]);
    let m = field(&String::from_utf8_lossy(&o.stdout), "p2_min_n").unwrap();
    assert!(m > 5.0 * (1e-10f64).to_radians() && m < 1e-4, "{m}");
}

/// `design` and `plot design`: the sliding stiffness of PHYSICS.md's table
/// (alpha 30 deg: +4.2 N/m at 1.02 Pmin, +319 at 4 Pmin), the spring a
/// stable build needs, the band friction holds the rod in.
#[test]
fn design_numbers_match_the_independent_table() {
    let mut args = vec!["design"];
    args.extend(SCALE30);
    args.extend(["--friction-n", "2", "--spring-n-per-m", "400", "--json"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pts = v["points"].as_array().unwrap();
    let k = |i: usize| pts[i]["stiffness_n_per_m"].as_f64().unwrap();
    assert!((k(0) - 4.2).abs() < 0.05 * 4.2, "{}", k(0));
    let last = pts.len() - 1;
    assert!((k(last) - 319.0).abs() < 0.05 * 319.0, "{}", k(last));
    let worst = v["spring_min_over_range_n_per_m"].as_f64().unwrap();
    assert!(
        (worst / k(last) - 1.0).abs() < 1e-12,
        "dF/da grows with the weight here: {worst} against {}",
        k(last)
    );
    // 400 N/m is stiffer than dF/da everywhere: a sensitivity at every row,
    // negative (the rod moves toward the weight as it grows).
    for p in pts {
        let s = p["spring_sensitivity_m_per_n"].as_f64().unwrap();
        assert!(s < 0.0, "{p}");
        let band = p["resting_band_m"].as_f64().unwrap();
        assert!(band > 0.0 && band <= 0.5, "{p}");
    }
    // A spring too soft somewhere says so.
    let mut args = vec!["design"];
    args.extend(SCALE30);
    args.extend(["--spring-n-per-m", "50"]);
    let out = String::from_utf8(run(&args).stdout).unwrap();
    assert!(
        out.contains("unstable") && out.contains("too soft"),
        "{out}"
    );
    // And the plot.
    let dir = std::env::temp_dir().join(format!("elastica-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("design.svg");
    let mut args = vec!["plot", "design"];
    args.extend(SCALE30);
    args.extend(["--spring-n-per-m", "400", "--out", svg.to_str().unwrap()]);
    assert!(run(&args).status.success());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") || text.starts_with("<?xml"),
        "{}",
        &text[..40]
    );
    assert!(text.contains("resting band") && text.contains("spring 400 N/m"));
    // Bad input: exit 2.
    let mut args = vec!["design"];
    args.extend(SCALE30);
    args.extend(["--friction-n", "-1"]);
    assert_eq!(run(&args).status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

/// `invert --spring-n-per-m`: mode 2 with the spring reads the weight the
/// spring equilibrium was solved for; without the flag it would not.
#[test]
fn invert_with_a_centring_spring() {
    let sp = elastica_core::spring::SpringScale::new(
        elastica_core::Scale::new(30f64.to_radians(), 5.0, 0.1, 0.5, 0.1).unwrap(),
        150.0,
        0.2,
    )
    .unwrap();
    let e = sp.equilibrium(7.0).unwrap();
    let a = format!("{}", e.a_eq_m);
    let mut args = vec!["invert"];
    args.extend(SCALE30);
    args.extend(["--a-eq", &a, "--mode", "length", "--json"]);
    let free = field(&String::from_utf8(run(&args).stdout).unwrap(), "p2_n").unwrap();
    args.extend(["--spring-n-per-m", "150", "--spring-rest-m", "0.2"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p2 = field(&String::from_utf8(o.stdout).unwrap(), "p2_n").unwrap();
    assert!((p2 - 7.0).abs() < 1e-8, "{p2}");
    assert!((free - 7.0).abs() > 0.1, "the free model reads {free}");
    // The right-arm mode needs no spring: refused with the reason.
    let mut bad = vec!["invert"];
    bad.extend(SCALE30);
    bad.extend([
        "--a-eq",
        &a,
        "--psie-deg",
        "120",
        "--mode",
        "right-arm",
        "--spring-n-per-m",
        "150",
        "--spring-rest-m",
        "0.2",
    ]);
    assert_eq!(run(&bad).status.code(), Some(2));
}

/// Readings that no state of the scale fits give no
/// weight. The default (fused) fit of a sliding length far beyond the rod,
/// or of a right tip at 400 deg, exits 3 with its chi-square; a reading
/// the model fits still weighs.
#[test]
fn a_fit_that_chi_square_rejects_gives_no_weight() {
    for extra in [
        &["--a-eq", "1e300"][..],
        &[
            "--psi0-deg",
            "8.2921",
            "--psie-deg",
            "400",
            "--a-eq",
            "0.27824",
        ],
        &[
            "--psi0-deg",
            "8.2921",
            "--psie-deg",
            "-1e308",
            "--a-eq",
            "0.27824",
        ],
    ] {
        let mut args = vec!["invert"];
        args.extend(SCALE30);
        args.extend(extra);
        args.push("--json");
        let o = run(&args);
        assert_eq!(o.status.code(), Some(3), "{extra:?}");
        let j = String::from_utf8(o.stdout).unwrap();
        let v: serde_json::Value = serde_json::from_str(j.trim()).unwrap();
        assert_eq!(v["error"]["kind"], "no_fit", "{j}");
        let msg = v["error"]["message"].as_str().unwrap();
        assert!(msg.contains("chi-square"), "{msg}");
    }
    // Text: the chi-square as a person reads it, inf included.
    let mut args = vec!["invert"];
    args.extend(SCALE30);
    args.extend(["--a-eq", "1e300"]);
    let o = run(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("chi-square inf"), "{err}");
    // The readings of the forward model at 8 N: a weight, exit 0.
    let mut args = vec!["invert"];
    args.extend(SCALE30);
    args.extend([
        "--psi0-deg",
        "8.2921",
        "--psie-deg",
        "128.2042",
        "--a-eq",
        "0.27824",
        "--json",
    ]);
    let o = run(&args);
    assert!(o.status.success());
    let p2 = field(&String::from_utf8(o.stdout).unwrap(), "p2_n").unwrap();
    assert!((p2 - 8.0).abs() < 1e-3, "{p2}");
}

/// Every simulation parameter has a domain checked
/// before anything runs (exit 2 naming the key and its range), a string
/// where a number belongs is refused, and sim-device's own options are
/// checked before it prints its port.
#[test]
fn hostile_simulation_parameters_are_refused_before_anything_runs() {
    let dir = std::env::temp_dir().join(format!("elastica-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("t.csv");
    for (text, key) in [
        ("dt_s = 1e-12\n", "dt_s"),
        ("sample_rate_hz = 1e9\n", "sample_rate_hz"),
        ("b_nm2 = \"0.1\"\n", "b_nm2"),
        ("psi0_bits = 12.5\n", "psi0_bits"),
        ("dt_s = 0.01\n", "dt_s"),
    ] {
        let p = dir.join("p.toml");
        std::fs::write(&p, text).unwrap();
        for cmd in [
            vec![
                "simulate",
                "--scenario",
                "step-load",
                "--out",
                out.to_str().unwrap(),
            ],
            vec!["sim-device", "--duration-s", "1"],
        ] {
            let mut args = cmd.clone();
            args.extend(["--params", p.to_str().unwrap()]);
            let o = run(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{text} {cmd:?}: {err}");
            assert!(err.contains(key), "{text}: {err}");
            assert!(o.stdout.is_empty(), "no port line: {text}");
        }
    }
    let flash = dir.to_str().unwrap();
    for bad in [
        &["--speed", "0"][..],
        &["--speed", "nan"],
        &["--speed", "1e6"],
        &["--duration-s", "nan"],
        &["--duration-s", "0"],
        &["--flash", flash],
    ] {
        let mut args = vec!["sim-device"];
        args.extend(bad);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(o.stdout.is_empty(), "no port line: {bad:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The smallest stabilising spring is the maximum of
/// dF/da over the whole range, whatever `--points` is: 35.617 N/m at
/// 1.087 N on this rod (independent mpmath), where a 4-row table's largest
/// row is 7 % lower; `--points` outside 2 to 400 is refused.
#[test]
fn the_smallest_spring_is_the_maximum_over_the_range_whatever_the_rows() {
    for points in ["4", "9", "21"] {
        let o = run(&[
            "design",
            "--alpha-deg",
            "75",
            "--p1",
            "2",
            "--b",
            "0.0018",
            "--lbar",
            "0.3",
            "--friction-n",
            "2",
            "--points",
            points,
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let k = v["spring_min_over_range_n_per_m"].as_f64().unwrap();
        let at = v["spring_min_at_p2_n"].as_f64().unwrap();
        assert!((k - 35.617).abs() < 5e-4, "--points {points}: {k}");
        assert!((at - 1.087).abs() < 5e-4, "--points {points}: {at}");
    }
    for bad in ["0", "1", "401"] {
        let mut args = vec!["design"];
        args.extend(SCALE30);
        args.extend(["--points", bad]);
        assert_eq!(run(&args).status.code(), Some(2), "--points {bad}");
    }
}

/// Stiffness mode checks the model's domain on the B
/// it computes, not on a placeholder: B = 1e5 N m^2 on a 1000 N, 100 m rod
/// (B/(P1 lbar^2) = 0.01) is measured; a reading that would give a B
/// below the domain is refused naming the B it gives, never "--b".
#[test]
fn stiffness_mode_checks_the_b_it_computes() {
    let o = run(&[
        "invert",
        "--alpha-deg",
        "89.99999",
        "--p1",
        "1000",
        "--lbar",
        "100",
        "--a-eq",
        "7.9410704304222675",
        "--psi0-deg",
        "72.546524667578197",
        "--mode",
        "stiffness",
        "--json",
    ]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out} {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let b = field(&out, "b_nm2").unwrap();
    assert!((b / 1e5 - 1.0).abs() < 1e-6, "{b}");
    // lbar 50 m on the reference rod's readings: B/(P1 lbar^2) 8e-6.
    let o = run(&[
        "invert",
        "--alpha-deg",
        "30",
        "--p1",
        "5",
        "--lbar",
        "50",
        "--a-eq",
        "0.278240709009155",
        "--psi0-deg",
        "8.29212684412748",
        "--mode",
        "stiffness",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("B = 0.1") && !err.contains("--b"), "{err}");
}

/// A spring's rest length without its stiffness is
/// refused, not ignored.
#[test]
fn a_spring_rest_length_alone_is_refused() {
    let mut args = vec!["invert"];
    args.extend(SCALE30);
    args.extend(["--a-eq", "0.27824", "--spring-rest-m", "0.25"]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--spring-n-per-m"), "{err}");
}

/// `range` reports every crossing with the
/// steelyard (the reference rod's S falls below it at 13.97 N and rises
/// above it again at 75.5 N), and `design --friction-n 0` says what a zero
/// band means.
#[test]
fn range_reports_every_steelyard_crossing_and_design_explains_no_friction() {
    let mut args = vec!["range"];
    args.extend(SCALE30);
    args.push("--json");
    let o = run(&args);
    assert!(o.status.success());
    let j = String::from_utf8(o.stdout).unwrap();
    assert_eq!(field(&j, "steelyard_crossings"), Some(2.0), "{j}");
    let up = field(&j, "steelyard_crossing_2_n").unwrap();
    assert!((up - 75.5).abs() < 0.05, "{j}");
    assert!(j.contains("elastica more sensitive above"), "{j}");
    let mut args = vec!["design"];
    args.extend(SCALE30);
    args.extend(["--friction-n", "0"]);
    let out = String::from_utf8(run(&args).stdout).unwrap();
    assert!(out.contains("zero width"), "{out}");
}

/// Every mode with a spring covers its whole
/// stable domain (the right tip below the horizontal: 22.168410827047 N)
/// and gives no weight to readings that no spring-held state fits (exit
/// 3, never a bare weight or a complaint about a --p2 nobody gave).
#[test]
fn inversions_with_a_spring_cover_its_stable_domain_and_refuse_the_rest() {
    let tilted = [
        "invert",
        "--alpha-deg",
        "60",
        "--p1",
        "20",
        "--b",
        "2.88",
        "--lbar",
        "1.2",
        "--spring-n-per-m",
        "60.013754324094876",
        "--spring-rest-m",
        "0.5534972565063226",
        "--a-eq",
        "1.0386657429230826",
        "--json",
    ];
    for mode in ["length", "fused"] {
        let mut args = tilted.to_vec();
        args.extend(["--mode", mode]);
        let o = run(&args);
        assert!(
            o.status.success(),
            "{mode}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let p2 = field(&String::from_utf8(o.stdout).unwrap(), "p2_n").unwrap();
        assert!((p2 / 22.168410827047 - 1.0).abs() < 1e-9, "{mode}: {p2}");
    }
    let mut none = vec!["invert"];
    none.extend(SCALE30);
    none.extend([
        "--a-eq",
        "0.27824",
        "--spring-n-per-m",
        "400",
        "--spring-rest-m",
        "0.25",
    ]);
    for extra in [
        &[][..],
        &["--mode", "length"],
        &["--psi0-deg", "8.2921", "--psie-deg", "128.2042"],
        &[
            "--psi0-deg",
            "8.2921",
            "--psie-deg",
            "128.2042",
            "--mode",
            "angles",
        ],
    ] {
        let mut args = none.clone();
        args.extend(extra);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{extra:?}: {err}");
        assert!(!err.contains("--p2"), "{err}");
    }
}

/// The options whose values go to core, which checks them (NaN, the
/// infinities, the domain) with the typed error every caller gets, the
/// Python package's too: `cli_never_panics` and the physics tests run
/// them with hostile values.
const CORE_CHECKED: [&str; 17] = [
    "alpha-deg",
    "p1",
    "b",
    "lbar",
    "l-star",
    "p2",
    "psi0-deg",
    "psie-deg",
    "a-eq",
    "sigma-psi-deg",
    "sigma-a-eq",
    "spring-n-per-m",
    "spring-rest-m",
    "friction-n",
    "p2-max",
    "rest-at-n",
    "s-min",
];

/// Every number option of every command, found by walking the whole clap
/// surface: one that is not core's to check has a parser that refuses NaN
/// and the infinities (none can reach a computation), and a time in
/// seconds also refuses what no clock can wait (negative, zero, 1e20,
/// 1e308).
#[test]
fn every_number_option_refuses_hostile_values() {
    use clap::CommandFactory;
    use clap::error::ErrorKind;
    let root = elastica_host::cli::Cli::command();
    let f64_id = clap::builder::ValueParser::from(clap::value_parser!(f64)).type_id();
    let mut stack = vec![(vec!["elastica".to_string()], root)];
    let mut checked = Vec::new();
    while let Some((path, cmd)) = stack.pop() {
        for arg in cmd.get_arguments() {
            if arg.get_value_parser().type_id() != f64_id || arg.get_long().is_none() {
                continue;
            }
            if CORE_CHECKED.contains(&arg.get_long().unwrap()) {
                continue;
            }
            let flag = format!("--{}", arg.get_long().unwrap());
            let id = format!("{} {flag}", path[1..].join(" "));
            let refuses = |bad: &str| {
                let mut argv = path.clone();
                argv.push(format!("{flag}={bad}"));
                let e = root_matches(&argv);
                matches!(
                    e,
                    Some(ErrorKind::ValueValidation | ErrorKind::InvalidValue)
                )
            };
            for bad in ["nan", "NaN", "inf", "-inf", "infinity", "1e400", "", "x"] {
                assert!(refuses(bad), "{id} takes {bad:?}");
            }
            if flag.ends_with("-s") {
                for bad in ["-1", "0", "1e20", "1e308"] {
                    assert!(refuses(bad), "{id} takes {bad:?} seconds");
                }
            }
            checked.push(id);
        }
        for sub in cmd.get_subcommands() {
            let mut p = path.clone();
            p.push(sub.get_name().to_string());
            stack.push((p, sub.clone()));
        }
    }
    // The walk reached the commands' numbers (not none by mistake).
    for want in [
        "sics --timeout-s",
        "check --timeout-s",
        "sim-device --speed",
    ] {
        assert!(
            checked.iter().any(|c| c == want),
            "{want} not among {checked:?}"
        );
    }
}

/// The kind of error parsing `argv` gives, if any.
fn root_matches(argv: &[String]) -> Option<clap::error::ErrorKind> {
    use clap::CommandFactory;
    elastica_host::cli::Cli::command()
        .try_get_matches_from(argv)
        .err()
        .map(|e| e.kind())
}

/// The values that made `sics --timeout-s` panic: refused, exit 2.
#[test]
fn hostile_timeouts_are_refused_not_a_panic() {
    for bad in ["nan", "-1", "inf", "1e20", "1e308"] {
        let o = run(&["sics", "--port", "/nonexistent", "S", "--timeout-s", bad]);
        assert_eq!(o.status.code(), Some(2), "--timeout-s {bad}: {o:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("seconds"),
            "{o:?}"
        );
    }
}

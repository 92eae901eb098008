//! The lab's instrument end to end on the virtual one: the routine test
//! (`elastica check`) run unattended on the test-driven clock, a scenario
//! placing the weights, its figures checked against the simulator's truth
//! and its files against what a lab files.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{Clocked, bin, wait_at_most};
use elastica_sim::scenario::{ROUTINE_ACCURACY_KG, ROUTINE_REPEAT_KG, ROUTINE_REPEATS};
use std::process::Stdio;
use std::time::Duration;

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing: {v}"))
}

#[test]
fn the_routine_test_runs_unattended_and_its_figures_match_the_truth() {
    let dir = std::env::temp_dir().join(format!("elastica-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut dev = Clocked::start(&["--scenario", "routine-test"]);
    let weights = ROUTINE_ACCURACY_KG
        .iter()
        .enumerate()
        .map(|(i, kg)| format!("{}g:F1:CERT-{}", kg * 1000.0, i + 1))
        .collect::<Vec<_>>()
        .join(",");
    let repeat = format!("{}g", ROUTINE_REPEAT_KG * 1000.0);
    let mut child = bin()
        .args([
            "check",
            "--port",
            &dev.port,
            "--repeat",
            &repeat,
            "--weights",
            &weights,
            "--tolerance",
            "1.5g",
            "--out-dir",
            dir.to_str().unwrap(),
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    dev.wait_request(elastica_proto::kind::STREAM_START);
    // The scenario's 68 s, then the report is written (the clock is not
    // needed for that).
    dev.run_while(&mut child, 0.0, 0.05, 80.0);
    let o = wait_at_most(child, Duration::from_secs(120));
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{err}");
    // Progress for the person: every step asked for and done.
    assert!(
        err.contains("[1/27] empty the pan") && err.contains("zeroed"),
        "{err}"
    );
    assert!(err.contains("repeatability 10 of 10: place 50 g"), "{err}");
    assert!(err.contains("accuracy 3 of 3: place 100 g"), "{err}");
    let j: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(j["result"], "pass", "{j}");
    assert_eq!(num(&j, "repeatability_n"), ROUTINE_REPEATS as f64);
    let d = num(&j, "d_g");
    assert_eq!(d, 1.0, "0.01 N shown in g");

    // The readings taken, from the CSV beside the report.
    let csv = std::fs::read_to_string(j["readings"].as_str().unwrap()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,net_g,sigma_g,stable,flags,taken,d_g")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let taken = |what: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r[5].starts_with(what))
            .map(|r| (r[1].parse().unwrap(), r[2].parse().unwrap()))
            .collect()
    };
    let repeats = taken("repeat");
    assert_eq!(repeats.len(), ROUTINE_REPEATS);
    // Every reading taken is the load the scenario placed (the simulator's
    // truth: masses at standard gravity, net of the zeroed pan) within
    // 3 sigma, and was stable.
    let truth_g = ROUTINE_REPEAT_KG * 1000.0;
    for (r, s) in &repeats {
        assert!(
            (r - truth_g).abs() <= 3.0 * s,
            "{r} g against {truth_g} g, sigma {s}"
        );
    }
    assert!(
        rows.iter()
            .filter(|r| !r[5].is_empty())
            .all(|r| r[3] == "1")
    );
    // s is the readings' own scatter, recomputed here. Each reading's
    // sigma is its combined uncertainty: B's relative uncertainty (5e-4 of
    // the 6.5 N gross, 0.33 g) and the zero's are shared by every reading
    // and do not scatter, so s is well below it; but not zero (the
    // encoders' noise is there).
    let mean = repeats.iter().map(|r| r.0).sum::<f64>() / repeats.len() as f64;
    let s = (repeats.iter().map(|r| (r.0 - mean).powi(2)).sum::<f64>()
        / (repeats.len() - 1) as f64)
        .sqrt();
    assert!(
        (num(&j, "repeatability_s_g") - s).abs() < 1e-9 * s.max(1.0),
        "{j}"
    );
    let sigma = repeats.iter().map(|r| r.1).sum::<f64>() / repeats.len() as f64;
    assert!(s > 0.005 && s < sigma, "s {s} g, sigma {sigma} g");
    // The declared repeatability is what s is expected to be: of its size
    // (ten weighings: s within a factor of two of it), far below sigma.
    let declared = num(&j, "repeatability_declared_g");
    assert!(
        s / declared > 0.5 && s / declared < 2.0 && declared < 0.5 * sigma,
        "s {s} g, declared {declared} g, sigma {sigma} g"
    );
    assert!((mean - truth_g).abs() <= 3.0 * sigma, "the mean {mean} g");
    // The minimum weight: 2000 s, s at least 0.41 d.
    assert_eq!(num(&j, "min_weight_g"), 2000.0 * s.max(0.41 * d), "{j}");
    // Accuracy: each error is the reading less the conventional mass, and
    // within 3 sigma of the truth.
    for (i, kg) in ROUTINE_ACCURACY_KG.iter().enumerate() {
        let k = i + 1;
        let reading = num(&j, &format!("accuracy_{k}_reading_g"));
        let error = num(&j, &format!("accuracy_{k}_error_g"));
        assert!((error - (reading - kg * 1000.0)).abs() < 1e-9, "{j}");
        let (_, s) = taken(&format!("accuracy {k}"))[0];
        assert!(error.abs() <= 3.0 * s, "weight {k}: {error} g, sigma {s}");
        assert_eq!(num(&j, &format!("accuracy_{k}_tolerance_g")), 1.5);
    }

    // The report a lab files.
    let md = std::fs::read_to_string(j["report"].as_str().unwrap()).unwrap();
    for want in [
        "# Routine test of elastica arm scale 000000000e1a5001",
        "firmware 0.6.0",
        "Date (UTC): 20",
        "## Repeatability",
        "minimum weight m_min = 2000 s",
        "## Accuracy",
        "| 20 g (1) |",
        "CERT-3",
        "## Eccentricity",
        "Not applicable",
        "## Calibration",
        "| `b_nm2` | 0.1 | N m^2 |",
        "Result: **pass**",
    ] {
        assert!(md.contains(want), "{want:?} missing:\n{md}");
    }
    let svg = std::fs::read_to_string(j["plot"].as_str().unwrap()).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Repeatability: 10 weighings"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_routine_test_beyond_its_tolerance_fails_with_the_report_saying_why() {
    let dir = std::env::temp_dir().join(format!("elastica-check-fail-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut dev = Clocked::start(&["--scenario", "routine-test"]);
    // The 100 g weight declared 110 g: a 10 g error, beyond 1.5 g.
    let mut child = bin()
        .args([
            "check",
            "--port",
            &dev.port,
            "--repeat",
            "50g",
            "-n",
            "10",
            "--weights",
            "20g,50g,110g",
            "--tolerance",
            "1.5g",
            "--out-dir",
            dir.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    dev.wait_request(elastica_proto::kind::STREAM_START);
    // 110 g is within a tenth of the 100 g placed: read as it.
    dev.run_while(&mut child, 0.0, 0.05, 80.0);
    let o = wait_at_most(child, Duration::from_secs(120));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("accuracy weight 3: error -10."), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("accuracy_3  ") && out.contains("fail"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

//! The routine test's files: a dated Markdown report a lab files (who,
//! what, when, the instrument's configuration and calibration, each test
//! with its verdict), an SVG plot of the readings, and every reading of
//! the stream as CSV beside them. None is ever overwritten.

use super::routine::{Purpose, Routine, Step};
use super::{Findings, Logged, Plan, USP_REPEATABILITY};
use crate::commands::calibration_report::{Instrument, new_file};
use crate::error::CliError;
use crate::plot::svg::{COLORS, Panel, Series, Style, render};
use crate::units::Shown;
use elastica_firmware::pipeline::Config;
use elastica_proto::config_key;
use std::path::{Path, PathBuf};

/// What the report is made of.
pub struct Inputs<'a> {
    /// Where the files go.
    pub dir: &'a Path,
    /// The instrument.
    pub instrument: &'a Instrument,
    /// Its configuration during the test.
    pub config: &'a Config,
    /// How weights are shown.
    pub shown: &'a Shown,
    /// The routine asked for.
    pub plan: &'a Plan,
    /// The routine done.
    pub routine: &'a Routine,
    /// What it found.
    pub findings: &'a Findings,
    /// Every reading of the stream.
    pub log: &'a [Logged],
}

/// The files written.
pub struct Files {
    /// The Markdown report.
    pub report: PathBuf,
    /// The readings.
    pub csv: PathBuf,
    /// The plot (SVG; a PNG of it beside it).
    pub plot: PathBuf,
}

/// Why the test failed, one phrase per failed test.
pub fn failures(f: &Findings, shown: &Shown) -> Vec<String> {
    let mut v = Vec::new();
    if !f.repeat_pass {
        v.push(format!(
            "repeatability: the minimum weight {} is above the net weights it was judged for",
            shown_value(shown, f.min_weight)
        ));
    }
    for (i, a) in f.accuracy.iter().enumerate() {
        if !a.3 {
            v.push(format!(
                "accuracy weight {}: error {} beyond its tolerance {}",
                i + 1,
                shown_value(shown, a.1),
                shown_value(shown, a.2)
            ));
        }
    }
    v
}

/// A value already in the unit, with d's decimals and two more.
pub fn shown_value(shown: &Shown, v: f64) -> String {
    let d = shown.interval();
    let decimals = if d.is_finite() && d > 0.0 {
        ((-d.log10()).ceil().max(0.0) as usize) + 2
    } else {
        4
    };
    format!("{v:.decimals$} {}", shown.symbol())
}

/// Writes the report, the readings and the plot.
pub fn write(i: &Inputs) -> Result<Files, CliError> {
    std::fs::create_dir_all(i.dir)
        .map_err(|e| CliError::invalid(format!("cannot create {}: {e}", i.dir.display())))?;
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
    let stem = format!("check-{}", stamp.replace(':', ""));
    let report = new_file(i.dir, &stem, "md")?;
    // The others share the report's name (its suffix, if it had one).
    let base = report
        .file_stem()
        .map_or(stem.clone(), |s| s.to_string_lossy().into_owned());
    let csv = i.dir.join(format!("{base}.csv"));
    let plot = i.dir.join(format!("{base}.svg"));
    let put = |p: &Path, text: String| {
        std::fs::write(p, text)
            .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", p.display())))
    };
    put(&csv, readings_csv(i))?;
    let picture = svg(i);
    let png = crate::plot::png::svg_to_png(&picture).map_err(CliError::invalid)?;
    std::fs::write(plot.with_extension("png"), png).map_err(|e| {
        CliError::invalid(format!(
            "cannot write {}: {e}",
            plot.with_extension("png").display()
        ))
    })?;
    put(&plot, picture)?;
    put(&report, markdown(i, &stamp, &plot, &csv))?;
    Ok(Files { report, csv, plot })
}

/// Every reading: device time, net weight and sigma in the unit (full
/// precision), stable, status word, and which step each taken one ends.
fn readings_csv(i: &Inputs) -> String {
    let s = i.shown;
    let mut out = format!(
        "t_s,{},{},stable,flags,taken,{}\n",
        s.key("net"),
        s.key("sigma"),
        s.key("d")
    );
    for l in i.log {
        let taken = i
            .routine
            .taken
            .iter()
            .find(|t| t.t_s == l.t_s)
            .map_or(String::new(), |t| step_name(t.step));
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{:?}", s.value(x)));
        out.push_str(&format!(
            "{:?},{},{},{},{},{taken},{:?}\n",
            l.t_s,
            opt(l.net_n),
            opt(l.sigma_n),
            l.stable as u8,
            l.status,
            s.interval()
        ));
    }
    out
}

fn step_name(s: Step) -> String {
    match s {
        Step::Zero => "zero".into(),
        Step::Place {
            purpose: Purpose::Repeat(i),
            ..
        } => format!("repeat {}", i + 1),
        Step::Place {
            purpose: Purpose::Accuracy(w),
            ..
        } => format!("accuracy {}", w + 1),
        Step::Remove { .. } => "empty".into(),
    }
}

/// Two panels: the readings over the test, and the repeatability
/// readings against their mean.
fn svg(i: &Inputs) -> String {
    let s = i.shown;
    // From the zero on (before it the pan reads its gross weight).
    let from = i.routine.zeroed_at_s.unwrap_or(f64::NEG_INFINITY);
    let pts: Vec<(f64, f64)> = i
        .log
        .iter()
        .filter(|l| l.t_s > from)
        .filter_map(|l| Some((l.t_s, s.value(l.net_n?))))
        .collect();
    let taken: Vec<(f64, f64)> = i
        .routine
        .taken
        .iter()
        .map(|t| (t.t_s, s.value(t.net_n)))
        .collect();
    let (t0, t1) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (y0, y1) = pts
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let pad = 0.2 * (y1 - y0).max(s.interval());
    let mut panels = vec![Panel {
        title: "Readings during the routine test".into(),
        x_label: "instrument time (s)".into(),
        y_label: format!("net weight ({})", s.symbol()),
        range: (t0.min(t1), t1.max(t0 + 1.0), y0 - pad, y1 + pad),
        log_y: false,
        legend_low: false,
        series: vec![
            Series {
                label: "every reading".into(),
                color: COLORS[0],
                style: Style::Solid,
                points: pts,
            },
            Series {
                label: "readings taken".into(),
                color: COLORS[1],
                style: Style::Points,
                points: taken,
            },
        ],
    }];
    let f = i.findings;
    if f.repeat.len() >= 2 {
        let mean = f.repeat.iter().sum::<f64>() / f.repeat.len() as f64;
        let dev: Vec<(f64, f64)> = f
            .repeat
            .iter()
            .enumerate()
            .map(|(k, r)| ((k + 1) as f64, r - mean))
            .collect();
        let m = dev.iter().map(|p| p.1.abs()).fold(f.s * 2.0, f64::max) * 1.4;
        let n = f.repeat.len() as f64;
        panels.push(Panel {
            title: format!(
                "Repeatability: {} weighings of {}, s = {}",
                f.repeat.len(),
                i.plan.repeat.load,
                shown_value(s, f.s)
            ),
            x_label: "weighing".into(),
            y_label: format!("reading - mean ({})", s.symbol()),
            range: (0.5, n + 0.5, -m, m),
            log_y: false,
            legend_low: true,
            series: vec![
                Series {
                    label: "reading - mean".into(),
                    color: COLORS[0],
                    style: Style::Points,
                    points: dev,
                },
                Series {
                    label: "+- 2 s".into(),
                    color: COLORS[2],
                    style: Style::Dashed,
                    points: vec![(0.5, 2.0 * f.s), (n + 0.5, 2.0 * f.s)],
                },
                Series {
                    label: String::new(),
                    color: COLORS[2],
                    style: Style::Dashed,
                    points: vec![(0.5, -2.0 * f.s), (n + 0.5, -2.0 * f.s)],
                },
            ],
        });
    }
    render(&panels, 640.0, 300.0)
}

fn verdict(ok: bool) -> &'static str {
    if ok { "**pass**" } else { "**FAIL**" }
}

/// The report's text.
fn markdown(i: &Inputs, stamp: &str, plot: &Path, csv: &Path) -> String {
    let (s, f, p, c) = (i.shown, i.findings, i.plan, i.config);
    let v = |x: f64| shown_value(s, x);
    let file = |p: &Path| {
        p.file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    };
    let mut m = format!(
        "# Routine test of elastica arm scale {}\n\n",
        i.instrument.device_id
    );
    m.push_str(&format!(
        "- Date (UTC): {stamp}\n- Instrument: device {}, firmware {}\n- Capacity Max {}, scale interval e {} N, display interval d {}\n- Local gravity {} m/s^2 (masses are weighed at it)\n- Result: {}\n- Readings: `{}`; plot: `{}`\n\n",
        i.instrument.device_id,
        i.instrument.firmware,
        s.with_unit(c.capacity_n),
        c.scale_interval_n,
        v(s.interval()),
        s.g_mps2,
        verdict(f.pass()),
        file(csv),
        file(plot),
    ));
    m.push_str(&format!(
        "![readings]({})\n\n",
        file(&plot.with_extension("png"))
    ));
    m.push_str(
        "## Test weights\n\n| use | conventional mass | class | certificate |\n|---|---|---|---|\n",
    );
    let dash = |o: &Option<String>| o.clone().unwrap_or_else(|| "-".into());
    m.push_str(&format!(
        "| repeatability ({} times) | {} | {} | {} |\n",
        p.n,
        p.repeat.load,
        dash(&p.repeat.class),
        dash(&p.repeat.certificate)
    ));
    for (k, w) in p.accuracy.iter().enumerate() {
        m.push_str(&format!(
            "| accuracy {} | {} | {} | {} |\n",
            k + 1,
            w.load,
            dash(&w.class),
            dash(&w.certificate)
        ));
    }
    m.push_str(&format!(
        "\n## Repeatability\n\n{} weighings of {} (placed, stable, read, removed): standard deviation s = {}; taken as at least 0.41 d: {}.\n\n| weighing | reading |\n|---|---|\n",
        f.repeat.len(),
        p.repeat.load,
        v(f.s),
        v(f.s_used)
    ));
    for (k, r) in f.repeat.iter().enumerate() {
        m.push_str(&format!("| {} | {} |\n", k + 1, v(*r)));
    }
    if let Some(dr) = f.declared_repeat {
        m.push_str(&format!(
            "\nThe instrument declared a repeatability (type A, `repeat_sigma`) of {} for these readings: s is {:.2} times it.\n",
            v(dr),
            f.s / dr
        ));
    }
    let against = match p.smallest_net_n {
        Some(n) => format!("the smallest net weight to be weighed, {}", s.with_unit(n)),
        None => format!("a net weight up to Max ({})", s.with_unit(c.capacity_n)),
    };
    m.push_str(&format!(
        "\nUSP <41>: 2 s / m <= {:.2} % gives the **minimum weight m_min = 2000 s = {}**. Judged against {against}: {}.\n",
        100.0 * USP_REPEATABILITY,
        v(f.min_weight),
        verdict(f.repeat_pass)
    ));
    m.push_str("\n## Accuracy\n\n| weight | reading | error | tolerance | verdict |\n|---|---|---|---|---|\n");
    for (k, (w, a)) in p.accuracy.iter().zip(&f.accuracy).enumerate() {
        m.push_str(&format!(
            "| {} ({}) | {} | {} | {} | {} |\n",
            w.load,
            k + 1,
            v(a.0),
            v(a.1),
            v(a.2),
            verdict(a.3)
        ));
    }
    let tol = match p.tolerance {
        super::Tolerance::Relative(r) => format!("{} % of the test weight", 100.0 * r),
        super::Tolerance::Absolute(l) => format!("{l}"),
    };
    m.push_str(&format!(
        "\nTolerance: {tol}{}. The error is the reading less the conventional mass.\n",
        if matches!(p.tolerance, super::Tolerance::Relative(r) if r == USP_REPEATABILITY) {
            " (USP <41>)"
        } else {
            ""
        }
    ));
    m.push_str(&format!(
        "\n## Zero return\n\nThe emptied pan read at most {} from zero.\n",
        v(f.worst_zero_return)
    ));
    m.push_str("\n## Eccentricity\n\nNot applicable: the pan hangs from a hinge at the rod's right tip, so a load acts along the vertical through the hinge wherever it sits on the pan; there is no off-centre loading to test.\n");
    m.push_str(&format!(
        "\n## Calibration\n\n| parameter | value |\n|---|---|\n| B | {:e} N m^2 (relative uncertainty {}) |\n| psi0 offset | {:e} rad (+- {:e}) |\n| psie offset | {:e} rad (+- {:e}) |\n| alpha | {:e} rad |\n| calibration gravity | {} |\n",
        c.b_nm2,
        c.b_rel_sigma,
        c.psi0.offset_rad,
        c.psi0.offset_sigma_rad,
        c.psie.offset_rad,
        c.psie.offset_sigma_rad,
        c.alpha_rad,
        if c.calibration_gravity_mps2 > 0.0 {
            format!("{} m/s^2", c.calibration_gravity_mps2)
        } else {
            "not recorded (forces, or an older calibration)".into()
        }
    ));
    m.push_str("\n## Configuration\n\n| key | value | unit |\n|---|---|---|\n");
    for k in config_key::KEYS {
        if let Some(val) = c.get_key(k.id) {
            m.push_str(&format!("| `{}` | {val} | {} |\n", k.name, k.unit));
        }
    }
    m
}

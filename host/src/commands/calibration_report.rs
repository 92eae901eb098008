//! The calibration a lab files: a dated Markdown report beside
//! `calibration.toml` (the loads, the plateaus read, the residuals, B and
//! the offsets with their sigma, before and after, the gravity the masses
//! were weighed at) and one row per calibration appended to
//! `calibration-history.csv`. Neither is ever overwritten.

use super::calibrate::{Loads, Plateau};
use crate::error::CliError;
use crate::link::{Link, TIMEOUT};
use elastica_firmware::pipeline::Config;
use elastica_proto::{Message, config_key};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Who was calibrated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Instrument {
    /// Firmware version (e.g. `0.6.0`).
    pub firmware: String,
    /// Device serial number (16 hex digits).
    pub device_id: String,
}

/// The instrument's identity (unknown fields when it does not answer).
pub fn identify(link: &mut Link) -> Instrument {
    match link.request(Message::Identify, TIMEOUT) {
        Ok(Message::IdentifyReply {
            firmware,
            device_id,
            ..
        }) => Instrument {
            firmware: format!("{}.{}.{}", firmware[0], firmware[1], firmware[2]),
            device_id: format!("{device_id:016x}"),
        },
        _ => Instrument {
            firmware: "unknown".into(),
            device_id: "unknown".into(),
        },
    }
}

/// One calibration, as the report shows it.
pub struct Record<'a> {
    /// The instrument.
    pub instrument: Instrument,
    /// The loads.
    pub loads: &'a Loads,
    /// The plateaus read, one per load.
    pub plateaus: &'a [Plateau],
    /// Residuals (rad): psi0 and psie of each plateau in turn.
    pub residuals_rad: &'a [f64],
    /// The configuration before.
    pub before: &'a Config,
    /// The keys stored, with their new values.
    pub after: &'a [(u8, f64)],
    /// B (N m^2), psi0 offset, psie offset, alpha (rad) after.
    pub theta: [f64; 4],
    /// Their standard deviations (0: not fitted).
    pub sigma: [f64; 4],
    /// Chi-square of the fit.
    pub chi2: f64,
    /// Its degrees of freedom.
    pub dof: f64,
    /// The TOML written.
    pub toml: &'a Path,
}

/// Where the report went.
pub struct Filed {
    /// The dated report.
    pub report: PathBuf,
    /// The history it was appended to.
    pub history: PathBuf,
}

/// Writes the dated report and appends the history row.
pub fn file(r: &Record) -> Result<Filed, CliError> {
    let now = std::time::SystemTime::now();
    let stamp = humantime::format_rfc3339_seconds(now).to_string();
    let dir = r
        .toml
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let report = new_file(
        dir,
        &format!("calibration-{}", stamp.replace(':', "")),
        "md",
    )?;
    std::fs::OpenOptions::new()
        .write(true)
        .open(&report)
        .and_then(|mut f| f.write_all(markdown(r, &stamp).as_bytes()))
        .map_err(|e| CliError::invalid(format!("cannot write {}: {e}", report.display())))?;
    let history = dir.join("calibration-history.csv");
    let mut log = super::monitor::CsvLog::open(
        &history,
        "time_utc,device_id,firmware,plateaus,gravity_mps2,b_before_nm2,b_nm2,b_sigma_nm2,psi0_offset_rad,psie_offset_rad,chi2,dof,report",
    )?;
    let b_before = r.before.b_nm2;
    log.row(&format!(
        "{stamp},{},{},{},{},{b_before:e},{:e},{:e},{:e},{:e},{},{},{}",
        r.instrument.device_id,
        r.instrument.firmware,
        r.plateaus.len(),
        r.loads.g_mps2,
        r.theta[0],
        r.sigma[0],
        r.theta[1],
        r.theta[2],
        r.chi2,
        r.dof,
        report
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
    ))?;
    Ok(Filed { report, history })
}

/// A file `stem.ext` in `dir` that did not exist (`stem-2.ext`, ... if it
/// did): created empty, never one that was there.
pub fn new_file(dir: &Path, stem: &str, ext: &str) -> Result<PathBuf, CliError> {
    for i in 1..1000 {
        let name = if i == 1 {
            format!("{stem}.{ext}")
        } else {
            format!("{stem}-{i}.{ext}")
        };
        let p = dir.join(name);
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&p)
        {
            Ok(_) => return Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => {
                return Err(CliError::invalid(format!(
                    "cannot create {}: {e}",
                    p.display()
                )));
            }
        }
    }
    Err(CliError::invalid(format!(
        "no free name for {stem}.{ext} in {}",
        dir.display()
    )))
}

/// The report's text.
fn markdown(r: &Record, stamp: &str) -> String {
    let mut m = String::new();
    let l = r.loads;
    m.push_str(&format!(
        "# Calibration of elastica arm scale {}\n\n",
        r.instrument.device_id
    ));
    m.push_str(&format!(
        "- Date (UTC): {stamp}\n- Instrument: device {}, firmware {}\n- Local gravity the masses were weighed at: {} m/s^2{}\n- Empty pan: {} ({:.6} N)\n- Fit: chi-square {:.3} for {} degrees of freedom\n- Stored on the instrument, and in `{}`\n\n",
        r.instrument.device_id,
        r.instrument.firmware,
        l.g_mps2,
        if l.uses_mass() { "" } else { " (the loads were given as forces: not used)" },
        l.pan,
        l.pan_n(),
        r.chi2,
        r.dof,
        r.toml.display()
    ));
    m.push_str("## Loads and plateaus\n\n| # | load added | P2 (N) | psi0 raw (rad) | psie raw (rad) | a (m) | sigma (rad) | psi0 residual (rad) | psie residual (rad) |\n|---|---|---|---|---|---|---|---|---|\n");
    for (i, p) in r.plateaus.iter().enumerate() {
        m.push_str(&format!(
            "| {} | {} | {:.6} | {:.8} | {:.8} | {:.6} | {:.2e} | {:+.2e} | {:+.2e} |\n",
            i + 1,
            l.added[i],
            l.pan_n() + l.added_n(i),
            p.psi0_rad,
            p.psie_rad,
            p.a_m,
            p.sigma_rad,
            r.residuals_rad.get(2 * i).copied().unwrap_or(f64::NAN),
            r.residuals_rad.get(2 * i + 1).copied().unwrap_or(f64::NAN),
        ));
    }
    m.push_str("\n## Parameters\n\n| parameter | before | after | standard uncertainty |\n|---|---|---|---|\n");
    let rows = [
        ("B (N m^2)", r.before.b_nm2, r.theta[0], r.sigma[0]),
        (
            "psi0 offset (rad)",
            r.before.psi0.offset_rad,
            r.theta[1],
            r.sigma[1],
        ),
        (
            "psie offset (rad)",
            r.before.psie.offset_rad,
            r.theta[2],
            r.sigma[2],
        ),
        ("alpha (rad)", r.before.alpha_rad, r.theta[3], r.sigma[3]),
    ];
    for (name, b, a, s) in rows {
        let s = if s > 0.0 {
            format!("{s:.3e}")
        } else {
            "not fitted".into()
        };
        m.push_str(&format!("| {name} | {b:.9e} | {a:.9e} | {s} |\n"));
    }
    m.push_str("\n## Keys stored on the instrument\n\n| key | before | after |\n|---|---|---|\n");
    for (k, v) in r.after {
        let name = config_key::by_id(*k).map_or("?", |k| k.name);
        let b = r
            .before
            .get_key(*k)
            .map_or("none".into(), |b| format!("{b:e}"));
        m.push_str(&format!("| `{name}` | {b} | {v:e} |\n"));
    }
    m.push_str("\nA new B or offset clears the instrument's zero and tare: zero it with the pan empty before weighing.\n");
    m
}

//! `elastica invert`: the weight (or B) from readings, by any mode.

use crate::cli::{InvertArgs, Mode};
use crate::error::CliError;
use crate::output::Report;
use elastica_core::invert::{self, Estimate, Observation, Readings, Sigmas};

/// Weights used by the fused fit when no sigma is given (for weighting
/// only; no p2_sigma_n is reported then): 0.1 deg and 0.1 mm.
const DEFAULT_SIGMA_PSI_DEG: f64 = 0.1;
const DEFAULT_SIGMA_A_EQ_M: f64 = 1e-4;

fn need(v: Option<f64>, flag: &str, mode: &str) -> Result<f64, CliError> {
    v.ok_or_else(|| CliError::invalid(format!("{flag} is required for mode {mode}")))
}

fn sigmas(a: &InvertArgs) -> Sigmas {
    Sigmas {
        psi0_rad: a.sigma_psi_deg.unwrap_or(0.0).to_radians(),
        psie_rad: a.sigma_psi_deg.unwrap_or(0.0).to_radians(),
        a_eq_m: a.sigma_a_eq.unwrap_or(0.0),
    }
}

/// Whether every reading the mode uses has its sigma on the command line.
fn sigma_given(a: &InvertArgs, angles: bool, length: bool) -> bool {
    (!angles || a.sigma_psi_deg.is_some()) && (!length || a.sigma_a_eq.is_some())
}

fn report_estimate(
    r: &mut Report,
    mode: &str,
    key: (&'static str, &'static str),
    e: &Estimate,
    sigma: Option<f64>,
) -> Result<(), CliError> {
    if sigma.is_some_and(|sd| !sd.is_finite()) {
        return Err(CliError::invalid(
            "the standard deviation of the result overflows: the reading sigmas are too large",
        ));
    }
    r.text("mode", mode).num(key.0, e.value, key.1);
    if let Some(sd) = sigma {
        r.num(
            if key.0 == "p2_n" {
                "p2_sigma_n"
            } else {
                "b_sigma_nm2"
            },
            sd,
            key.1,
        );
    }
    r.num("condition", e.condition, "");
    Ok(())
}

/// The one rule for every fit (`elastica_core::invert::verdict`): a fit
/// that chi-square rejects, or that has no degrees of freedom and does not
/// reproduce its readings, gives no weight (exit 3) and says its
/// chi-square.
fn judge(chi2: f64, dof: u8) -> Result<(), CliError> {
    use elastica_core::invert::verdict::{REJECT_P, chi2_limit, fit_accepted};
    if fit_accepted(chi2, dof) {
        return Ok(());
    }
    let why = if dof == 0 {
        format!("with {dof} degrees of freedom the fit must reproduce the readings")
    } else {
        format!(
            "above {:.1}, the chi-square a fit with {dof} degrees of freedom exceeds with probability {REJECT_P}",
            chi2_limit(dof)
        )
    };
    Err(CliError {
        kind: "no_fit",
        message: format!(
            "the readings fit no state of the scale: chi-square {} ({why}); check the readings, their sigmas (--sigma-psi-deg, --sigma-a-eq) and the scale's parameters",
            crate::output::shown_number(chi2)
        ),
        code: crate::error::EXIT_RANGE,
    })
}

/// Runs the chosen inversion.
pub fn run(a: &InvertArgs) -> Result<Report, CliError> {
    for (v, flag) in [
        (a.sigma_psi_deg, "--sigma-psi-deg"),
        (a.sigma_a_eq, "--sigma-a-eq"),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(CliError::invalid(format!(
                    "{flag} must be a positive number"
                )));
            }
        }
    }
    let rad = |v: Option<f64>| v.map(f64::to_radians);
    let (psi0, psie) = (rad(a.psi0_deg), rad(a.psie_deg));
    if let Some(k) = a.spring_n_per_m {
        return with_spring(a, k, psi0, psie);
    }
    let mut r = Report::default();
    let sg = sigmas(a);
    match a.mode {
        Mode::Angles => {
            let psi0 = need(psi0, "--psi0-deg", "angles")?;
            // The left tip lies between the vertical and the sleeve: the
            // angles mode needs no alpha, but a psi0 beyond a given one
            // is no reading of this scale.
            let alpha = a.scale.alpha_deg;
            if psi0.is_finite() && alpha.is_finite() && psi0 > alpha.to_radians() {
                return Err(CliError::invalid(format!(
                    "--psi0-deg (0 to alpha, at most 90 deg) is out of range: {} deg is above alpha = {alpha} deg",
                    psi0.to_degrees()
                )));
            }
            let e = invert::angles(a.scale.p1, psi0, need(psie, "--psie-deg", "angles")?)?;
            let sd = sigma_given(a, true, false).then(|| e.sigma(&sg));
            report_estimate(&mut r, "angles", ("p2_n", "N"), &e, sd)?;
        }
        Mode::Length => {
            let s = super::scale(&a.scale, "mode length")?;
            let e = invert::length(&s, need(a.a_eq, "--a-eq", "length")?)?;
            let sd = sigma_given(a, false, true).then(|| e.sigma(&sg));
            report_estimate(&mut r, "length", ("p2_n", "N"), &e, sd)?;
        }
        Mode::RightArm => {
            let s = super::scale(&a.scale, "mode right-arm")?;
            let e = invert::right_arm(
                &s,
                need(a.a_eq, "--a-eq", "right-arm")?,
                need(psie, "--psie-deg", "right-arm")?,
            )?;
            let sd = sigma_given(a, true, true).then(|| e.sigma(&sg));
            report_estimate(&mut r, "right-arm", ("p2_n", "N"), &e, sd)?;
        }
        Mode::Stiffness => {
            // B is what this mode measures: the scale's own is a
            // placeholder in the middle of the model's domain
            // (B/(P1 lbar^2) = 1, whatever --b says), and the domain is
            // checked on the B computed.
            let lbar = need(a.scale.lbar, "--lbar", "stiffness")?;
            let group = a.scale.p1 * lbar * lbar;
            let args = crate::cli::ScaleArgs {
                b: Some(group),
                ..a.scale.clone()
            };
            let s = super::scale(&args, "mode stiffness")?;
            let e = invert::stiffness(
                &s,
                need(a.a_eq, "--a-eq", "stiffness")?,
                need(psi0, "--psi0-deg", "stiffness")?,
            )?;
            check_flexibility(e.value, group)?;
            let sd = sigma_given(a, true, true).then(|| e.sigma(&sg));
            report_estimate(&mut r, "stiffness", ("b_nm2", "N m^2"), &e, sd)?;
        }
        Mode::Fused => fused(a, psi0, psie, &mut r)?,
        Mode::Friction => friction(a, psi0, psie, &mut r)?,
    }
    Ok(r)
}

/// The stiffness mode's answer within the model's domain: B/(P1 lbar^2)
/// from `elastica_core::MIN_FLEXIBILITY` to `MAX_FLEXIBILITY`
/// (`group` is P1 lbar^2, N m^2); outside it, no B (exit 3) and the
/// computed value named.
fn check_flexibility(b: f64, group: f64) -> Result<(), CliError> {
    use elastica_core::{MAX_FLEXIBILITY, MIN_FLEXIBILITY};
    let ratio = b / group;
    if (MIN_FLEXIBILITY..=MAX_FLEXIBILITY).contains(&ratio) {
        return Ok(());
    }
    Err(CliError {
        kind: "out_of_range",
        message: format!(
            "the stiffness the readings give, B = {} N m^2 (B/(P1 lbar^2) = {}), is outside the model's domain {MIN_FLEXIBILITY:e} to {MAX_FLEXIBILITY:e}: check --a-eq, --psi0-deg, --p1 and --lbar",
            crate::output::shown_number(b),
            crate::output::shown_number(ratio)
        ),
        code: crate::error::EXIT_RANGE,
    })
}

/// The given readings with their standard deviations (the flags', else
/// the defaults).
fn readings(a: &InvertArgs, psi0: Option<f64>, psie: Option<f64>) -> Readings {
    let sp = a
        .sigma_psi_deg
        .unwrap_or(DEFAULT_SIGMA_PSI_DEG)
        .to_radians();
    let sa = a.sigma_a_eq.unwrap_or(DEFAULT_SIGMA_A_EQ_M);
    let obs = |v: Option<f64>, sd: f64| v.map(|value| Observation { value, sigma: sd });
    Readings {
        psi0_rad: obs(psi0, sp),
        psie_rad: obs(psie, sp),
        a_eq_m: obs(a.a_eq, sa),
    }
}

fn fused(
    a: &InvertArgs,
    psi0: Option<f64>,
    psie: Option<f64>,
    r: &mut Report,
) -> Result<(), CliError> {
    let s = super::scale(&a.scale, "mode fused")?;
    let readings = readings(a, psi0, psie);
    if psi0.is_none() && psie.is_none() && a.a_eq.is_none() {
        return Err(CliError::invalid(
            "give at least one reading: --psi0-deg, --psie-deg or --a-eq",
        ));
    }
    let f = invert::fused(&s, &readings)?;
    judge(f.chi2, f.dof)?;
    let angles = psi0.is_some() || psie.is_some();
    let with_sigma = sigma_given(a, angles, a.a_eq.is_some());
    r.text("mode", "fused").num("p2_n", f.p2_n, "N");
    if with_sigma {
        r.num("p2_sigma_n", f.sigma_n, "N");
    }
    r.opt("friction_n", f.friction_n, "N");
    if with_sigma {
        r.opt("friction_sigma_n", f.friction_sigma_n, "N");
    }
    r.num("chi2", f.chi2, "")
        .int("dof", f.dof as i64)
        .num("condition", f.condition, "");
    Ok(())
}

fn friction(
    a: &InvertArgs,
    psi0: Option<f64>,
    psie: Option<f64>,
    r: &mut Report,
) -> Result<(), CliError> {
    let s = super::scale(&a.scale, "mode friction")?;
    need(psie, "--psie-deg", "friction")?;
    need(a.a_eq, "--a-eq", "friction")?;
    let readings = readings(a, psi0, psie);
    let f = invert::fused_with_friction(&s, &readings)?;
    judge(f.chi2, f.dof)?;
    let with_sigma = sigma_given(a, true, true);
    r.text("mode", "friction").num("p2_n", f.p2_n, "N");
    if with_sigma {
        r.num("p2_sigma_n", f.sigma_n, "N");
    }
    r.num("friction_n", f.friction_n, "N");
    if with_sigma {
        r.num("friction_sigma_n", f.friction_sigma_n, "N");
    }
    r.num("a_fit_m", f.a_eq_m, "m")
        .num("chi2", f.chi2, "")
        .int("dof", f.dof as i64)
        .num("condition", f.condition, "");
    Ok(())
}

/// The modes that rest on the axial balance, with a centring spring in it
/// (`elastica_core::spring`): angles (which then needs a_eq too), length,
/// fused.
fn with_spring(
    a: &InvertArgs,
    k: f64,
    psi0: Option<f64>,
    psie: Option<f64>,
) -> Result<Report, CliError> {
    use elastica_core::spring::SpringScale;
    let rest = a.spring_rest_m.ok_or_else(|| {
        CliError::invalid("--spring-rest-m (m) is required with --spring-n-per-m")
    })?;
    let sp = SpringScale::new(super::scale(&a.scale, "a spring")?, k, rest)?;
    let mut r = Report::default();
    match a.mode {
        Mode::Angles => {
            let p2 = sp.angles(
                need(psi0, "--psi0-deg", "angles")?,
                need(psie, "--psie-deg", "angles")?,
                need(a.a_eq, "--a-eq (the spring's force needs it)", "angles")?,
            )?;
            r.text("mode", "angles").num("p2_n", p2, "N");
        }
        Mode::Length => {
            let p2 = sp.length(need(a.a_eq, "--a-eq", "length")?)?;
            r.text("mode", "length").num("p2_n", p2, "N");
        }
        Mode::Fused => {
            let sg = sigmas(a);
            let obs = |v: Option<f64>, sd: f64, default: f64| {
                v.map(|value| Observation {
                    value,
                    sigma: if sd > 0.0 { sd } else { default },
                })
            };
            let readings = Readings {
                psi0_rad: obs(psi0, sg.psi0_rad, DEFAULT_SIGMA_PSI_DEG.to_radians()),
                psie_rad: obs(psie, sg.psie_rad, DEFAULT_SIGMA_PSI_DEG.to_radians()),
                a_eq_m: obs(a.a_eq, sg.a_eq_m, DEFAULT_SIGMA_A_EQ_M),
            };
            let f = sp.fused(&readings)?;
            judge(f.chi2, f.dof)?;
            r.text("mode", "fused").num("p2_n", f.p2_n, "N");
            if sigma_given(a, psi0.is_some() || psie.is_some(), a.a_eq.is_some()) {
                r.num("p2_sigma_n", f.sigma_n, "N");
            }
            r.num("chi2", f.chi2, "").int("dof", f.dof as i64);
        }
        _ => {
            return Err(CliError::invalid(
                "with a spring only the modes that use the axial balance change: angles, length, fused (right-arm and friction need no spring)",
            ));
        }
    }
    r.num("spring_n_per_m", k, "N/m")
        .num("spring_rest_m", rest, "m");
    Ok(r)
}

//! `elastica design`: the numbers a builder needs over the measuring
//! range: how stiffly the rod is pushed off its balance when it slides,
//! the band a sleeve's friction holds it in, the centring spring that
//! would make the balance stable and the sensitivity that leaves
//! (`elastica_core::design`).

use crate::cli::DesignArgs;
use crate::error::CliError;
use crate::output::{Report, json_number};
use elastica_core::design::{DesignPoint, design_point};
use elastica_core::range::p2_min;

/// The weights of the table: `n` from just above the minimum, 1.02 Pmin
/// (or 0.1 P1 on a horizontal sleeve), to `p2_max` (default 4 Pmin, or
/// 4 P1), spaced geometrically: denser at the bottom where the numbers
/// change fastest.
pub fn grid(s: &elastica_core::Scale, p2_max: Option<f64>, n: u16) -> Result<Vec<f64>, CliError> {
    let min = p2_min(s)?;
    let lo = min.map_or(0.1 * s.p1_n(), |p| 1.02 * p);
    let hi = top(s, p2_max)?;
    if hi <= lo {
        return Err(CliError::invalid(format!(
            "--p2-max must be above the lowest weight of the table, {lo:.4} N"
        )));
    }
    let n = n.clamp(2, 400) as usize;
    Ok((0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect())
}

/// The top of the range: `--p2-max`, or 4 Pmin (4 P1 on a horizontal
/// sleeve).
fn top(s: &elastica_core::Scale, p2_max: Option<f64>) -> Result<f64, CliError> {
    let hi = p2_max.unwrap_or(p2_min(s)?.map_or(4.0 * s.p1_n(), |p| 4.0 * p));
    if !(hi.is_finite() && hi > 0.0) {
        return Err(CliError::invalid("--p2-max (N) must be a positive number"));
    }
    Ok(hi)
}

/// The smallest spring that makes the balance stable over the whole range:
/// P2 from the minimum weight (1e-9 above it, where the balance leaves
/// the end stop; 1e-3 P1 on a horizontal sleeve, which has no minimum) to
/// the top, whatever the table's rows.
pub fn spring_over_range(
    s: &elastica_core::Scale,
    p2_max: Option<f64>,
) -> Result<elastica_core::design::SpringOverRange, CliError> {
    let lo = p2_min(s)?.map_or(1e-3 * s.p1_n(), |p| p * (1.0 + 1e-9));
    let hi = top(s, p2_max)?;
    if hi <= lo {
        return Err(CliError::invalid(format!(
            "--p2-max must be above the minimum weight, {lo:.4} N"
        )));
    }
    Ok(elastica_core::design::spring_min_over_range(s, lo, hi)?)
}

/// The spring's rest length (m) that keeps the balance of `p2_n` (N) where
/// it is without the spring: its frictionless balance a_eq, where the arms
/// push nothing (F = 0), so a spring at rest there adds nothing either.
/// Every other weight then balances nearer to it than without the spring.
pub fn spring_rest(s: &elastica_core::Scale, p2_n: f64) -> Result<f64, CliError> {
    Ok(elastica_core::equilibrium(s, p2_n)
        .map_err(|e| super::with_limit(s, p2_n, e))?
        .a_eq_m)
}

/// The weight the rest length is put at: `--rest-at-n`, or the geometric
/// middle of the table.
fn rest_weight(a: &DesignArgs, pts: &[DesignPoint]) -> f64 {
    a.rest_at_n
        .unwrap_or_else(|| match (pts.first(), pts.last()) {
            (Some(lo), Some(hi)) => (lo.p2_n * hi.p2_n).sqrt(),
            _ => f64::NAN,
        })
}

/// Every design point of the grid.
pub fn points(a: &DesignArgs) -> Result<Vec<DesignPoint>, CliError> {
    let s = super::scale(&a.scale, "design")?;
    let g = grid(&s, a.p2_max, a.points)?;
    g.iter()
        .map(|&p| Ok(design_point(&s, p, a.friction_n, a.spring_n_per_m)?))
        .collect()
}

/// One design point as `design --json` writes its rows: keys with their
/// units, `null` where there is no value (no stable spring-held balance).
pub fn point_json(p: &DesignPoint) -> serde_json::Value {
    serde_json::json!({
        "p2_n": json_number(p.p2_n),
        "a_eq_m": json_number(p.a_eq_m),
        "stiffness_n_per_m": json_number(p.stiffness_n_per_m),
        "dforce_dp2": json_number(p.dforce_dp2),
        "band_from_m": json_number(p.band_from_m),
        "band_to_m": json_number(p.band_to_m),
        "resting_band_m": json_number(p.resting_band_m),
        "spring_min_n_per_m": json_number(p.spring_min_n_per_m),
        "sensitivity_m_per_n": json_number(p.sensitivity_m_per_n),
        "spring_sensitivity_m_per_n": p.spring_sensitivity_m_per_n.map(json_number),
    })
}

/// A design: its rows, the spring the whole range needs, and the
/// spring's rest length `(m, at the weight N)`.
struct Design {
    pts: Vec<DesignPoint>,
    worst: elastica_core::design::SpringOverRange,
    rest: (f64, f64),
}

fn design(a: &DesignArgs) -> Result<Design, CliError> {
    let pts = points(a)?;
    let s = super::scale(&a.scale, "design")?;
    // The spring a stable build needs everywhere: stiffer than the largest
    // dF/da over the whole range (not only the table's rows).
    let worst = spring_over_range(&s, a.p2_max)?;
    let rest_at = rest_weight(a, &pts);
    let rest = spring_rest(&s, rest_at)?;
    Ok(Design {
        pts,
        worst,
        rest: (rest, rest_at),
    })
}

/// The design as `design --json` writes it: the spring's headline
/// figures and every row.
pub fn design_json(a: &DesignArgs) -> Result<serde_json::Value, CliError> {
    Ok(summary_json(a, &design(a)?))
}

fn summary_json(a: &DesignArgs, d: &Design) -> serde_json::Value {
    serde_json::json!({
        "friction_n": json_number(a.friction_n),
        "spring_n_per_m": a.spring_n_per_m.map(json_number),
        "spring_min_over_range_n_per_m": json_number(d.worst.spring_min_n_per_m),
        "spring_min_at_p2_n": json_number(d.worst.at_p2_n),
        "spring_rest_m": json_number(d.rest.0),
        "spring_rest_at_p2_n": json_number(d.rest.1),
        "points": d.pts.iter().map(point_json).collect::<Vec<_>>(),
    })
}

/// `elastica design`.
pub fn run(a: &DesignArgs) -> Result<Report, CliError> {
    let d = design(a)?;
    let (pts, worst, (rest, rest_at)) = (&d.pts, &d.worst, d.rest);
    let unstable: Vec<f64> = pts
        .iter()
        .filter(|p| a.spring_n_per_m.is_some() && p.spring_sensitivity_m_per_n.is_none())
        .map(|p| p.p2_n)
        .collect();
    if a.scale.json {
        println!("{}", summary_json(a, &d));
        return Ok(Report::default());
    }
    println!(
        "{:>9}  {:>9}  {:>10}  {:>22}  {:>11}  {:>15}",
        "P2 (N)",
        "a_eq (mm)",
        "dF/da (N/m)",
        format!("rests in (mm, {} N)", a.friction_n),
        "S (mm/N)",
        "S spring (mm/N)"
    );
    for p in pts {
        let spring = match (a.spring_n_per_m, p.spring_sensitivity_m_per_n) {
            (None, _) => "-".to_string(),
            (Some(_), None) => "unstable".to_string(),
            (Some(_), Some(v)) => format!("{:+.3}", v * 1e3),
        };
        println!(
            "{:>9.4}  {:>9.2}  {:>10.2}  {:>22}  {:>11.3}  {:>15}",
            p.p2_n,
            p.a_eq_m * 1e3,
            p.stiffness_n_per_m,
            format!(
                "{:.1} to {:.1} ({:.1})",
                p.band_from_m * 1e3,
                p.band_to_m * 1e3,
                p.resting_band_m * 1e3
            ),
            p.sensitivity_m_per_n * 1e3,
            spring
        );
    }
    println!();
    println!(
        "Without a spring the balance is unstable at every weight (dF/da > 0): the rod rests only where the"
    );
    println!(
        "sleeve's friction holds it, in the band above, and once it breaks free it runs to an end stop."
    );
    println!(
        "A centring spring stiffer than {:.3} N/m (dF/da at {:.4} N, the largest over the whole range, not",
        worst.spring_min_n_per_m, worst.at_p2_n
    );
    println!(
        "only at the rows above) makes the balance stable everywhere; the spring's own force shifts the balance."
    );
    println!(
        "With its rest length spring_rest_m = {rest:.6} m (the balance of {rest_at:.4} N, where the arms push nothing),"
    );
    println!(
        "that weight balances where it would without the spring and every other one nearer to it (--rest-at-n moves it)."
    );
    if a.spring_n_per_m.is_some() && unstable.len() < pts.len() {
        println!(
            "S spring is how far the spring-held rod moves per newton: negative, because a heavier weight"
        );
        println!(
            "moves the stable balance toward the weight's stop (shorter a), the unstable one away from it."
        );
    }
    if a.friction_n == 0.0 {
        println!(
            "With --friction-n 0 (a frictionless sleeve) the rod rests only exactly at its balance: the band has zero width."
        );
    }
    if !unstable.is_empty() {
        println!(
            "The spring asked for ({} N/m) is too soft from {:.3} N up: the rod would still run away there.",
            a.spring_n_per_m.unwrap_or(0.0),
            unstable[0]
        );
    }
    Ok(Report::default())
}

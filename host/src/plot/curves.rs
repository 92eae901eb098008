//! a_eq(P2) and S(P2) for several inclinations, with the steelyard beside
//! (Figs. 40-41 of the notes).

use super::svg::{COLORS, Panel, Series, Style, render};
use elastica_core::range::p2_min;
use elastica_core::{Scale, derivatives, equilibrium, steelyard_a_eq, steelyard_sensitivity};

/// One point of a curve: the weight, the sliding length and the
/// sensitivity there (`None` where the equilibrium has no positive S).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The weight P2 (N).
    pub p2_n: f64,
    /// The sliding length a_eq (m).
    pub a_eq_m: f64,
    /// The sensitivity S = d a_eq / d P2 (m/N), where positive.
    pub sensitivity_m_per_n: Option<f64>,
}

/// The numbers of Figs. 40-41: a_eq(P2) and S(P2) for each inclination,
/// and the steelyard's (alpha = 0 lever) beside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Curves {
    /// Per inclination (deg), its points from just above the minimum
    /// weight to `p2_max`, denser near the bottom.
    pub elastica: Vec<(f64, Vec<CurvePoint>)>,
    /// The steelyard's points, from `p2_max / 300` to `p2_max`.
    pub steelyard: Vec<CurvePoint>,
}

/// Points on each curve after the first (300 intervals).
pub const INTERVALS: usize = 300;

/// The curves' numbers: the weights of curve `alpha` run from
/// `lo = Pmin (1 + 1e-6)` (or `p2_max / 1000` on a horizontal sleeve) as
/// `lo + (p2_max - lo) u^2`, `u = k / 300`; a weight with no equilibrium
/// is left out.
pub fn curve_data(
    alphas_deg: &[f64],
    p1: f64,
    b: f64,
    lbar: f64,
    p2_max: f64,
) -> Result<Curves, elastica_core::Error> {
    let n = INTERVALS;
    let mut elastica = Vec::new();
    for &deg in alphas_deg {
        let sc = crate::commands::scale_of_degrees(deg, p1, b, lbar, 0.1)?;
        let lo = p2_min(&sc)?.map_or(p2_max * 1e-3, |p| p * (1.0 + 1e-6));
        let mut pts = Vec::new();
        for k in 0..=n {
            // Denser near the bottom of the range, where the curves turn.
            let u = k as f64 / n as f64;
            let p2 = lo + (p2_max - lo) * u * u;
            if let Ok(e) = equilibrium(&sc, p2) {
                let sv = derivatives(&sc, &e).da_dp2;
                pts.push(CurvePoint {
                    p2_n: p2,
                    a_eq_m: e.a_eq_m,
                    sensitivity_m_per_n: (sv > 0.0).then_some(sv),
                });
            }
        }
        elastica.push((deg, pts));
    }
    let sc = Scale::new(0.0, p1, b, lbar, 0.1)?;
    let steelyard = (1..=n)
        .map(|k| p2_max * k as f64 / n as f64)
        .filter_map(|p| {
            let a = steelyard_a_eq(&sc, p).ok()?;
            Some(CurvePoint {
                p2_n: p,
                a_eq_m: a,
                sensitivity_m_per_n: steelyard_sensitivity(&sc, p).ok(),
            })
        })
        .collect();
    Ok(Curves {
        elastica,
        steelyard,
    })
}

/// The curves as CSV: `curve,alpha_deg,p2_n,a_eq_m,sensitivity_m_per_n`,
/// every number as the shortest decimal that reads back as its double,
/// an empty field where there is none.
pub fn curves_csv(c: &Curves) -> String {
    let mut out = String::from("curve,alpha_deg,p2_n,a_eq_m,sensitivity_m_per_n\n");
    let row = |out: &mut String, name: &str, alpha: Option<f64>, p: &CurvePoint| {
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        out.push_str(&format!(
            "{name},{},{},{},{}\n",
            opt(alpha),
            p.p2_n,
            p.a_eq_m,
            opt(p.sensitivity_m_per_n)
        ));
    };
    for (deg, pts) in &c.elastica {
        for p in pts {
            row(&mut out, "elastica", Some(*deg), p);
        }
    }
    for p in &c.steelyard {
        row(&mut out, "steelyard", None, p);
    }
    out
}

/// The SVG document.
pub fn curves(
    alphas_deg: &[f64],
    p1: f64,
    b: f64,
    lbar: f64,
    p2_max: f64,
) -> Result<String, elastica_core::Error> {
    let data = curve_data(alphas_deg, p1, b, lbar, p2_max)?;
    let (mut a_series, mut s_series) = (Vec::new(), Vec::new());
    let mut s_lo = f64::INFINITY;
    let mut s_hi: f64 = 0.0;
    let sens = |pts: &[CurvePoint]| -> Vec<(f64, f64)> {
        pts.iter()
            .filter_map(|p| p.sensitivity_m_per_n.map(|s| (p.p2_n, s)))
            .collect()
    };
    for (i, (deg, pts)) in data.elastica.iter().enumerate() {
        let ps = sens(pts);
        for &(_, v) in &ps {
            s_lo = s_lo.min(v);
            s_hi = s_hi.max(v);
        }
        let c = COLORS[i % COLORS.len()];
        a_series.push(Series {
            label: format!("alpha = {deg} deg"),
            color: c,
            style: Style::Solid,
            points: pts.iter().map(|p| (p.p2_n, p.a_eq_m)).collect(),
        });
        s_series.push(Series {
            label: format!("alpha = {deg} deg"),
            color: c,
            style: Style::Solid,
            points: ps,
        });
    }
    let sy_a = data.steelyard.iter().map(|p| (p.p2_n, p.a_eq_m)).collect();
    let sy_s = sens(&data.steelyard);
    for &(_, v) in &sy_s {
        s_lo = s_lo.min(v);
    }
    a_series.push(Series {
        label: "steelyard".into(),
        color: "black",
        style: Style::Dashed,
        points: sy_a,
    });
    s_series.push(Series {
        label: "steelyard".into(),
        color: "black",
        style: Style::Dashed,
        points: sy_s,
    });
    let panels = [
        Panel {
            title: format!("Sliding length (P1 = {p1} N, B = {b} N m^2, lbar = {lbar} m)"),
            x_label: "weight P2 (N)".into(),
            y_label: "a_eq (m)".into(),
            range: (0.0, p2_max, 0.0, lbar),
            log_y: false,
            legend_low: true,
            series: a_series,
        },
        Panel {
            title: "Sensitivity S = d a_eq / d P2".into(),
            x_label: "weight P2 (N)".into(),
            y_label: "S (m/N), log scale".into(),
            range: (
                0.0,
                p2_max,
                10f64.powf(s_lo.max(1e-9).log10().floor()),
                10f64.powf(s_hi.max(1e-8).log10().ceil()),
            ),
            log_y: true,
            legend_low: false,
            series: s_series,
        },
    ];
    Ok(render(&panels, 460.0, 360.0))
}

//! a_eq(P2) and S(P2) for several inclinations, with the steelyard beside
//! (Figs. 40-41 of the notes).

use super::svg::{COLORS, Panel, Series, Style, render};
use elastica_core::range::p2_min;
use elastica_core::{Scale, derivatives, equilibrium, steelyard_a_eq, steelyard_sensitivity};

/// The SVG document.
pub fn curves(
    alphas_deg: &[f64],
    p1: f64,
    b: f64,
    lbar: f64,
    p2_max: f64,
) -> Result<String, elastica_core::Error> {
    let n = 300;
    let (mut a_series, mut s_series) = (Vec::new(), Vec::new());
    let mut s_lo = f64::INFINITY;
    let mut s_hi: f64 = 0.0;
    for (i, &deg) in alphas_deg.iter().enumerate() {
        let sc = crate::commands::scale_of_degrees(deg, p1, b, lbar, 0.1)?;
        let lo = p2_min(&sc)?.map_or(p2_max * 1e-3, |p| p * (1.0 + 1e-6));
        let (mut pa, mut ps) = (Vec::new(), Vec::new());
        for k in 0..=n {
            // Denser near the bottom of the range, where the curves turn.
            let u = k as f64 / n as f64;
            let p2 = lo + (p2_max - lo) * u * u;
            if let Ok(e) = equilibrium(&sc, p2) {
                let sv = derivatives(&sc, &e).da_dp2;
                pa.push((p2, e.a_eq_m));
                if sv > 0.0 {
                    ps.push((p2, sv));
                    s_lo = s_lo.min(sv);
                    s_hi = s_hi.max(sv);
                }
            }
        }
        let c = COLORS[i % COLORS.len()];
        a_series.push(Series {
            label: format!("alpha = {deg} deg"),
            color: c,
            style: Style::Solid,
            points: pa,
        });
        s_series.push(Series {
            label: format!("alpha = {deg} deg"),
            color: c,
            style: Style::Solid,
            points: ps,
        });
    }
    let sc = Scale::new(0.0, p1, b, lbar, 0.1)?;
    let grid: Vec<f64> = (1..=n).map(|k| p2_max * k as f64 / n as f64).collect();
    let sy_a = grid
        .iter()
        .filter_map(|&p| steelyard_a_eq(&sc, p).ok().map(|v| (p, v)))
        .collect();
    let sy_s: Vec<(f64, f64)> = grid
        .iter()
        .filter_map(|&p| steelyard_sensitivity(&sc, p).ok().map(|v| (p, v)))
        .collect();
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

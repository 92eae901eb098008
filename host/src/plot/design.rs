//! The design numbers over the range (`elastica plot design`): the
//! sliding stiffness beside a spring's, the band friction holds the rod
//! in, and the sensitivity with and without the spring.

use super::svg::{Panel, Series, Style, render};
use elastica_core::design::DesignPoint;

fn log_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for x in v.filter(|x| x.is_finite() && *x > 0.0) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !(lo.is_finite() && hi > 0.0) {
        return (1e-3, 1.0);
    }
    (
        10f64.powf(lo.log10().floor()),
        10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
    )
}

/// The SVG document.
pub fn design(pts: &[DesignPoint], friction_n: f64, spring: Option<f64>) -> String {
    let (x_min, x_max) = super::svg::nice_range(
        pts.first().map_or(0.0, |p| p.p2_n),
        pts.last().map_or(1.0, |p| p.p2_n),
    );
    let stiff: Vec<(f64, f64)> = pts.iter().map(|p| (p.p2_n, p.stiffness_n_per_m)).collect();
    let mut k_series = vec![Series {
        label: "dF/da: a spring must be stiffer".into(),
        color: "#1f77b4",
        style: Style::Solid,
        points: stiff,
    }];
    if let Some(k) = spring {
        k_series.push(Series {
            label: format!("spring {k} N/m"),
            color: "black",
            style: Style::Dashed,
            points: pts.iter().map(|p| (p.p2_n, k)).collect(),
        });
    }
    let (k_lo, k_hi) = log_range(pts.iter().map(|p| p.stiffness_n_per_m).chain(spring));
    let band: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| (p.p2_n, p.resting_band_m * 1e3))
        .collect();
    let (b_lo, b_hi) = log_range(band.iter().map(|b| b.1));
    let mut s_series = vec![Series {
        label: "S of the free balance".into(),
        color: "#1f77b4",
        style: Style::Solid,
        points: pts
            .iter()
            .map(|p| (p.p2_n, p.sensitivity_m_per_n * 1e3))
            .collect(),
    }];
    if spring.is_some() {
        s_series.push(Series {
            label: "|S| with the spring".into(),
            color: "#d62728",
            style: Style::Solid,
            points: pts
                .iter()
                .filter_map(|p| {
                    p.spring_sensitivity_m_per_n
                        .map(|v| (p.p2_n, v.abs() * 1e3))
                })
                .collect(),
        });
    }
    let (s_lo, s_hi) = log_range(s_series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let panels = [
        Panel {
            title: "Sliding stiffness dF/da (the balance is unstable without a spring)".into(),
            x_label: "weight P2 (N)".into(),
            y_label: "N/m, log scale".into(),
            range: (x_min, x_max, k_lo, k_hi),
            log_y: true,
            legend_low: false,
            series: k_series,
        },
        Panel {
            title: format!("Band the sleeve's {friction_n} N holds the rod in"),
            x_label: "weight P2 (N)".into(),
            y_label: "width (mm), log scale".into(),
            range: (x_min, x_max, b_lo, b_hi),
            log_y: true,
            legend_low: false,
            series: vec![Series {
                label: "resting band".into(),
                color: "#2ca02c",
                style: Style::Solid,
                points: band,
            }],
        },
        Panel {
            title: "Sensitivity of the sliding length".into(),
            x_label: "weight P2 (N)".into(),
            y_label: "mm/N, log scale".into(),
            range: (x_min, x_max, s_lo, s_hi),
            log_y: true,
            legend_low: false,
            series: s_series,
        },
    ];
    render(&panels, 460.0, 320.0)
}

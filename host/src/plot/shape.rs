//! The deformed rod to scale, with the sleeve and the loads.

use elastica_core::shape::{Point, rod_shape};
use elastica_core::{Scale, equilibrium};
use std::fmt::Write;

/// The deformed rod of the scale `a` under the weight `p2` (N) as
/// `n` points (4 to 100,000), the left tip first and the sleeve's entry
/// at the origin: the command line's checks and messages.
pub fn points(
    a: &crate::cli::ScaleArgs,
    p2: f64,
    n: i64,
) -> Result<Vec<Point>, crate::error::CliError> {
    let s = crate::commands::scale(a, "the shape")?;
    let e = equilibrium(&s, p2).map_err(|e| crate::commands::with_limit(&s, p2, e))?;
    let count = usize::try_from(n)
        .ok()
        .filter(|k| (4..=100_000).contains(k))
        .ok_or_else(|| {
            crate::error::CliError::invalid(format!(
                "the number of points ({n}) must be 4 to 100000"
            ))
        })?;
    let mut pts = vec![Point::default(); count];
    rod_shape(&s, &e, &mut pts)?;
    Ok(pts)
}

/// The SVG document for a scale under a weight.
pub fn shape(s: &Scale, p2: f64) -> Result<String, elastica_core::Error> {
    let e = equilibrium(s, p2)?;
    let mut pts = [Point::default(); 400];
    rod_shape(s, &e, &mut pts)?;
    let xs = pts.iter().map(|p| p.x_m);
    let ys = pts.iter().map(|p| p.y_m);
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = 0.15 * (x1 - x0).max(y1 - y0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + 3.0 * pad, y0 - 2.0 * pad, y1 + pad);
    let scale = 600.0 / (x1 - x0).max(y1 - y0);
    let (w, h) = (((x1 - x0) * scale).max(640.0), (y1 - y0) * scale);
    let fx = |x: f64| (x - x0) * scale;
    let fy = |y: f64| (y1 - y) * scale;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{:.0}" font-family="sans-serif" font-size="13">"#,
        h + 40.0
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let line: Vec<String> = pts
        .iter()
        .map(|p| format!("{:.2},{:.2}", fx(p.x_m), fy(p.y_m)))
        .collect();
    let (sa, ca) = (s.alpha_rad().sin(), s.alpha_rad().cos());
    let ls = s.l_star_m();
    let _ = writeln!(
        out,
        r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#999" stroke-width="14" stroke-linecap="butt"/>"##,
        fx(0.0),
        fy(0.0),
        fx(ls * sa),
        fy(ls * ca)
    );
    let _ = writeln!(
        out,
        r##"<polyline fill="none" stroke="#1f77b4" stroke-width="3" points="{}"/>"##,
        line.join(" ")
    );
    for (p, label) in [
        (pts[0], format!("P1 = {} N", s.p1_n())),
        (pts[pts.len() - 1], format!("P2 = {p2} N")),
    ] {
        let (x, y) = (fx(p.x_m), fy(p.y_m));
        let _ = writeln!(
            out,
            r##"<line x1="{x:.2}" y1="{y:.2}" x2="{x:.2}" y2="{:.2}" stroke="#d62728" stroke-width="2"/><polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="#d62728"/><text x="{:.2}" y="{:.2}">{label}</text>"##,
            y + 40.0,
            x - 5.0,
            y + 32.0,
            x + 5.0,
            y + 32.0,
            x,
            y + 42.0,
            x + 8.0,
            y + 30.0
        );
    }
    // A scale bar: a round length near a fifth of the drawing's width.
    let span = x1 - x0;
    let mag = 10f64.powf((span / 5.0).log10().floor());
    let bar_m = [1.0, 2.0, 5.0]
        .iter()
        .map(|m| m * mag)
        .rfind(|b| *b <= span / 5.0)
        .unwrap_or(mag);
    let (bx, by) = (w - 20.0 - bar_m * scale, 20.0);
    let label = if bar_m >= 1.0 {
        format!("{bar_m} m")
    } else if bar_m >= 1e-3 {
        format!("{} mm", bar_m * 1e3)
    } else {
        format!("{bar_m:e} m")
    };
    let _ = writeln!(
        out,
        r#"<line x1="{bx:.2}" y1="{by}" x2="{:.2}" y2="{by}" stroke="black" stroke-width="3"/><line x1="{bx:.2}" y1="{}" x2="{bx:.2}" y2="{}" stroke="black"/><line x1="{:.2}" y1="{}" x2="{:.2}" y2="{}" stroke="black"/><text x="{:.2}" y="{}" text-anchor="middle">{label}</text>"#,
        bx + bar_m * scale,
        by - 5.0,
        by + 5.0,
        bx + bar_m * scale,
        by - 5.0,
        bx + bar_m * scale,
        by + 5.0,
        bx + bar_m * scale / 2.0,
        by + 18.0
    );
    let _ = writeln!(
        out,
        r#"<text x="10" y="{:.0}">alpha = {:.1} deg, a_eq = {:.4} m, psi0 = {:.2} deg, psie = {:.2} deg (to scale; sleeve grey)</text>"#,
        h + 25.0,
        s.alpha_rad().to_degrees(),
        e.a_eq_m,
        e.psi0_rad.to_degrees(),
        e.psie_rad.to_degrees()
    );
    out.push_str("</svg>\n");
    Ok(out)
}

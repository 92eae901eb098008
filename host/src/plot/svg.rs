//! A minimal SVG chart: axes with ticks and labels, polylines, a legend.

use std::fmt::Write;

/// One line of a chart.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Stroke colour.
    pub color: &'static str,
    /// How it is drawn.
    pub style: Style,
    /// Points in data units.
    pub points: Vec<(f64, f64)>,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Solid,
    /// A dashed line (reference curves such as the steelyard).
    Dashed,
    /// A dot at each point, unjoined (readings taken).
    Points,
}

/// A panel.
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Data range (x0, x1, y0, y1).
    pub range: (f64, f64, f64, f64),
    /// log10 y axis.
    pub log_y: bool,
    /// Legend in the lower right corner (else upper right).
    pub legend_low: bool,
    /// The lines.
    pub series: Vec<Series>,
}

/// Colours for successive series.
pub const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];

/// The tick step over a span: 1, 2 or 5 times a power of ten, at most
/// seven ticks.
fn tick_step(span: f64) -> f64 {
    let span = span.abs().max(1e-300);
    let mag = 10f64.powf((span / 6.0).log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 7.0)
        .unwrap_or(10.0 * mag)
}

/// [a, b] widened to the ticks around it, so that the axis starts and
/// ends at a labelled tick.
pub fn nice_range(a: f64, b: f64) -> (f64, f64) {
    let step = tick_step(b - a);
    ((a / step).floor() * step, (b / step).ceil() * step)
}

/// Round tick positions over [a, b].
fn ticks(a: f64, b: f64) -> Vec<f64> {
    let span = (b - a).abs().max(1e-300);
    let step = tick_step(span);
    let mut t = (a / step).ceil() * step;
    let mut v = Vec::new();
    while t <= b + 1e-9 * span {
        v.push(if t.abs() < 1e-12 * span { 0.0 } else { t });
        t += step;
    }
    v
}

fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.0e}")
    } else {
        format!("{}", (v * 1e6).round() / 1e6)
    }
}

/// Renders panels side by side into one SVG document.
pub fn render(panels: &[Panel], panel_w: f64, panel_h: f64) -> String {
    let (ml, mr, mt, mb) = (70.0, 20.0, 40.0, 55.0);
    let w = panels.len() as f64 * (panel_w + ml + mr);
    let h = panel_h + mt + mb;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, p) in panels.iter().enumerate() {
        let ox = i as f64 * (panel_w + ml + mr) + ml;
        let (x0, x1, y0, y1) = p.range;
        let (y0t, y1t) = if p.log_y {
            (y0.log10(), y1.log10())
        } else {
            (y0, y1)
        };
        let fx = |x: f64| ox + (x - x0) / (x1 - x0) * panel_w;
        let fy = |y: f64| {
            let v = if p.log_y { y.max(1e-300).log10() } else { y };
            mt + panel_h - (v - y0t) / (y1t - y0t) * panel_h
        };
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle" font-size="14">{}</text>"#,
            ox + panel_w / 2.0,
            mt - 15.0,
            p.title
        );
        let _ = writeln!(
            s,
            r#"<rect x="{ox}" y="{mt}" width="{panel_w}" height="{panel_h}" fill="none" stroke="black"/>"#
        );
        for t in ticks(x0, x1) {
            let x = fx(t);
            let _ = writeln!(
                s,
                r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#ddd"/><text x="{x}" y="{}" text-anchor="middle">{}</text>"##,
                mt,
                mt + panel_h,
                mt + panel_h + 16.0,
                num(t)
            );
        }
        let yt: Vec<f64> = if p.log_y {
            (y0t.floor() as i32..=y1t.ceil() as i32)
                .map(|e| 10f64.powi(e))
                .filter(|v| *v >= y0 && *v <= y1)
                .collect()
        } else {
            ticks(y0, y1)
        };
        for t in yt {
            let y = fy(t);
            let _ = writeln!(
                s,
                r##"<line x1="{ox}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
                ox + panel_w,
                ox - 6.0,
                y + 4.0,
                num(t)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ox + panel_w / 2.0,
            h - 12.0,
            p.x_label
        );
        let _ = writeln!(
            s,
            r#"<text transform="translate({},{}) rotate(-90)" text-anchor="middle">{}</text>"#,
            ox - 52.0,
            mt + panel_h / 2.0,
            p.y_label
        );
        let _ = writeln!(
            s,
            r#"<clipPath id="c{i}"><rect x="{ox}" y="{mt}" width="{panel_w}" height="{panel_h}"/></clipPath>"#
        );
        for (j, ser) in p.series.iter().enumerate() {
            let pts: Vec<String> = ser
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| format!("{:.2},{:.2}", fx(*x), fy(*y)))
                .collect();
            let dash = if ser.style == Style::Dashed {
                r#" stroke-dasharray="6,4""#
            } else {
                ""
            };
            if ser.style == Style::Points {
                for p in &pts {
                    let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
                    let _ = writeln!(
                        s,
                        r#"<circle clip-path="url(#c{i})" cx="{x}" cy="{y}" r="3.5" fill="{}"/>"#,
                        ser.color
                    );
                }
            } else {
                let _ = writeln!(
                    s,
                    r#"<polyline clip-path="url(#c{i})" fill="none" stroke="{}" stroke-width="1.8"{dash} points="{}"/>"#,
                    ser.color,
                    pts.join(" ")
                );
            }
            // A series without a label is not in the legend.
            if ser.label.is_empty() {
                continue;
            }
            let labelled = p.series.iter().filter(|s| !s.label.is_empty()).count();
            // The legend's width from its longest label (about 6.6 px a
            // character at 12 px), inside the panel, on a white ground.
            let longest = p
                .series
                .iter()
                .map(|s| s.label.chars().count())
                .max()
                .unwrap_or(0);
            let lx = ox + panel_w - 45.0 - 6.6 * longest as f64;
            let first = if p.legend_low {
                mt + panel_h - 12.0 - 16.0 * labelled.saturating_sub(1) as f64
            } else {
                mt + 16.0
            };
            let row = p.series[..j].iter().filter(|s| !s.label.is_empty()).count();
            let ly = first + 16.0 * row as f64;
            if row == 0 {
                let _ = writeln!(
                    s,
                    r#"<rect x="{}" y="{}" width="{}" height="{}" fill="white" fill-opacity="0.85"/>"#,
                    lx - 5.0,
                    ly - 10.0,
                    ox + panel_w - lx,
                    16.0 * labelled as f64 + 4.0
                );
            }
            let mark = if ser.style == Style::Points {
                format!(
                    r#"<circle cx="{}" cy="{ly}" r="3.5" fill="{}"/>"#,
                    lx + 12.5,
                    ser.color
                )
            } else {
                format!(
                    r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="2"{dash}/>"#,
                    lx + 25.0,
                    ser.color
                )
            };
            let _ = writeln!(
                s,
                r#"{mark}<text x="{}" y="{}">{}</text>"#,
                lx + 30.0,
                ly + 4.0,
                ser.label
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

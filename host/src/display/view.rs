//! The live display drawn with ratatui: the weight large, the range bar,
//! the status once, the guidance gauge, the chart of the last minute and
//! the link's health, from [`State`]'s lines.

use super::digits;
use super::state::{CHART_S, HELP, KEYS, State};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, Gauge, GraphType, Paragraph};

/// Draws the whole screen; `title` names the port and the device,
/// `rejected` the link's garbage count.
pub fn draw(f: &mut Frame, st: &State, title: &str, rejected: u32) {
    let [top, weight, range, status, guide, chart, foot] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(digits::ROWS as u16 + 4),
        Constraint::Length(3),
        Constraint::Length(2),
        Constraint::Length(3),
        Constraint::Min(6),
        Constraint::Length(2),
    ])
    .areas(f.area());
    f.render_widget(
        Paragraph::new(Line::from(vec![
            Span::styled(
                " elastica monitor ",
                Style::new().add_modifier(Modifier::REVERSED),
            ),
            Span::raw(format!(" {title}")),
        ])),
        top,
    );

    // The weight, large, with its stability mark and unit.
    let stable = st
        .last
        .as_ref()
        .is_some_and(|l| l.1.status & elastica_proto::status::STABLE != 0);
    let colour = if stable { Color::Green } else { Color::Yellow };
    let mut lines: Vec<Line> = digits::big(&st.big_text())
        .into_iter()
        .map(|r| Line::styled(format!("  {r}"), Style::new().fg(colour)))
        .collect();
    lines.push(Line::raw(format!("  {}", st.weight_line())));
    lines.push(Line::raw(format!(
        "  {}{}",
        st.zero_line(),
        st.message
            .as_ref()
            .map_or(String::new(), |m| format!("   | {m}"))
    )));
    let mark = if stable { " stable " } else { " ~ settling " };
    f.render_widget(
        Paragraph::new(lines).block(
            Block::bordered()
                .title(format!(" weight ({}) ", st.shown.symbol()))
                .title(Line::from(mark).right_aligned()),
        ),
        weight,
    );

    let (fill, label) = st.range();
    f.render_widget(
        Gauge::default()
            .block(Block::bordered().title(" range "))
            .gauge_style(Style::new().fg(if fill >= 1.0 { Color::Red } else { Color::Blue }))
            .ratio(fill)
            .label(label),
        range,
    );

    f.render_widget(
        Paragraph::new(Line::raw(format!(" status: {}", st.status_line()))),
        status,
    );

    match st.guidance_line() {
        Some((share, text)) => f.render_widget(
            Gauge::default()
                .block(Block::bordered().title(" what holds the rod, and its balance "))
                .gauge_style(Style::new().fg(if share > 0.8 { Color::Red } else { Color::Cyan }))
                .ratio(share)
                .label(text),
            guide,
        ),
        None => f.render_widget(
            Paragraph::new(" no guidance (no weight in range)")
                .block(Block::bordered().title(" what holds the rod, and its balance ")),
            guide,
        ),
    }

    if st.help {
        let help: Vec<Line> = HELP.iter().map(|h| Line::raw(format!(" {h}"))).collect();
        f.render_widget(
            Paragraph::new(help).block(Block::bordered().title(" keys ")),
            chart,
        );
    } else {
        draw_chart(f, st, chart);
    }

    f.render_widget(
        Paragraph::new(vec![
            Line::raw(format!(" link: {}", st.link_line(rejected))),
            Line::styled(format!(" {KEYS}"), Style::new().add_modifier(Modifier::DIM)),
        ]),
        foot,
    );
}

/// The last minute of net weights, in the unit shown.
fn draw_chart(f: &mut Frame, st: &State, area: ratatui::layout::Rect) {
    let s = &st.shown;
    let pts: Vec<(f64, f64)> = st.history.iter().map(|(t, w)| (*t, s.value(*w))).collect();
    let t1 = pts.last().map_or(CHART_S, |p| p.0);
    let t0 = (t1 - CHART_S).max(pts.first().map_or(0.0, |p| p.0));
    let t1 = t1.max(t0 + 1.0);
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() {
        let pad = ((hi - lo) * 0.1).max(s.interval());
        (lo - pad, hi + pad)
    } else {
        (0.0, 1.0)
    };
    let label = |v: f64| Span::raw(s.text(s.unit.to_newtons(v, s.g_mps2)));
    let data = Dataset::default()
        .marker(Marker::Braille)
        .graph_type(GraphType::Line)
        .style(Style::new().fg(Color::Cyan))
        .data(&pts);
    f.render_widget(
        Chart::new(vec![data])
            .block(Block::bordered().title(format!(" the last {CHART_S:.0} s ({}) ", s.symbol())))
            .x_axis(
                Axis::default()
                    .bounds([t0, t1])
                    .labels([format!("{t0:.0} s"), format!("{t1:.0} s")]),
            )
            .y_axis(
                Axis::default()
                    .bounds([lo, hi])
                    .labels([label(lo), label(hi)]),
            ),
        area,
    );
}

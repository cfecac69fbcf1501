//! Per-step planning time over an episode as a hand-written SVG line chart
//! (`flowmppi bench --episode --svg`): one line per planner, step on x, milliseconds on y,
//! and a dashed line at a chosen budget.

use super::axes::{tick_step, y_grid};
use super::episode::xml_escape;
use std::fmt::Write as _;

/// One line of the chart: a label and the time of each step, ms.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Milliseconds per step (non-finite values are skipped).
    pub ms: Vec<f64>,
}

const COLOURS: &[&str] = &["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
const W: f64 = 720.0;
const H: f64 = 400.0;
const LEFT: f64 = 56.0;
const RIGHT: f64 = 170.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 44.0;

/// Renders `series` as a complete SVG document, with a dashed line at `budget_ms` if given.
pub fn render_step_times(title: &str, series: &[Series], budget_ms: Option<f64>) -> String {
    let steps = series.iter().map(|s| s.ms.len()).max().unwrap_or(0).max(2);
    let data_max = series.iter().flat_map(|s| s.ms.iter().copied()).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let y_max = data_max.max(budget_ms.filter(|b| b.is_finite()).unwrap_or(0.0)).max(1e-3) * 1.08;
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let x = |k: f64| LEFT + pw * k / (steps - 1) as f64;
    let y = |v: f64| TOP + ph * (1.0 - v / y_max);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="{LEFT}" y="20" font-size="14">{}</text>"#, xml_escape(title));
    // Axes, grid and ticks.
    y_grid(&mut out, LEFT, LEFT + pw, y_max, y, |v| format!("{v}"));
    let dx = tick_step((steps - 1) as f64).max(1.0);
    let mut k = 0.0;
    while k <= (steps - 1) as f64 {
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{k}</text>"#, x(k), TOP + ph + 16.0);
        k += dx;
    }
    let _ = writeln!(
        out,
        r##"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>
<text x="{:.1}" y="{:.1}" text-anchor="middle">episode step (horizon 80 − step)</text>
<text transform="translate(16 {:.1}) rotate(-90)" text-anchor="middle">ms per planning step</text>"##,
        LEFT + pw / 2.0,
        H - 8.0,
        TOP + ph / 2.0
    );
    if let Some(b) = budget_ms.filter(|b| b.is_finite() && *b >= 0.0) {
        let yy = y(b);
        let _ = writeln!(
            out,
            r##"<line x1="{LEFT}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#000" stroke-dasharray="6 4"/>
<text x="{:.1}" y="{:.1}">{b} ms</text>"##,
            LEFT + pw,
            LEFT + pw + 6.0,
            yy + 4.0
        );
    }
    // One polyline per series, and its legend entry.
    for (j, s) in series.iter().enumerate() {
        let c = COLOURS[j % COLOURS.len()];
        let mut pts = String::new();
        for (k, &v) in s.ms.iter().enumerate().filter(|(_, v)| v.is_finite()) {
            let _ = write!(pts, "{:.1},{:.1} ", x(k as f64), y(v));
        }
        if !pts.is_empty() {
            let _ =
                writeln!(out, r#"<polyline fill="none" stroke="{c}" stroke-width="1.6" points="{}"/>"#, pts.trim_end());
        }
        let ly = TOP + 14.0 + 18.0 * j as f64;
        let lx = LEFT + pw + 40.0;
        let _ = writeln!(
            out,
            r#"<line x1="{lx}" y1="{ly}" x2="{:.1}" y2="{ly}" stroke="{c}" stroke-width="2"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            lx + 18.0,
            lx + 24.0,
            ly + 4.0,
            xml_escape(&s.label)
        );
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_each_series_the_budget_and_skips_non_finite_points() {
        let a = Series { label: "a<b".into(), ms: vec![3.0, f64::NAN, 12.0, 5.0] };
        let b = Series { label: "b".into(), ms: vec![1.0, 2.0] };
        let svg = render_step_times("t & u", &[a, b], Some(10.0));
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("a&lt;b") && svg.contains("t &amp; u") && svg.contains(">10 ms<"));
        // The NaN step is left out: three points in the first line.
        let first = svg.lines().find(|l| l.contains("<polyline")).unwrap();
        assert_eq!(first.split("points=\"").nth(1).unwrap().split_whitespace().count(), 3);
        // Nothing to draw still gives a valid document.
        let empty = render_step_times("", &[], None);
        assert!(empty.contains("</svg>") && !empty.contains("<polyline"));
        assert_eq!(tick_step(20.0), 5.0);
        assert_eq!(tick_step(79.0), 10.0);
    }
}

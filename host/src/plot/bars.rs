//! Time per planning step as a hand-written SVG bar chart (`flowmppi report`'s `fig7.svg`,
//! the paper's Fig. 7): one group of bars per planner, one bar per robot, the median with a
//! whisker up to the 90th percentile.

use super::axes::{fmt_tick, y_grid};
use super::episode::xml_escape;
use std::fmt::Write as _;

/// One bar: a planner, a robot and its step times, ms.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Group (planner) label.
    pub group: String,
    /// Bar (robot) label: bars with the same label share a colour and a legend entry.
    pub label: String,
    /// Median step time, ms.
    pub median_ms: f64,
    /// 90th percentile, ms (the whisker's top).
    pub p90_ms: f64,
}

const COLOURS: &[&str] = &["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"];
const H: f64 = 380.0;
const LEFT: f64 = 60.0;
const RIGHT: f64 = 170.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 50.0;
const BAR: f64 = 26.0;
const GAP: f64 = 28.0;

/// Renders `bars` (grouped in first-seen order) as a complete SVG document. Non-finite
/// times draw no bar.
pub fn render_bars(title: &str, y_label: &str, bars: &[Bar]) -> String {
    let mut groups: Vec<&str> = Vec::new();
    let mut labels: Vec<&str> = Vec::new();
    for b in bars {
        if !groups.contains(&b.group.as_str()) {
            groups.push(&b.group);
        }
        if !labels.contains(&b.label.as_str()) {
            labels.push(&b.label);
        }
    }
    let group_w = BAR * labels.len().max(1) as f64 + GAP;
    let pw = (group_w * groups.len().max(1) as f64).max(420.0);
    let w = LEFT + pw + RIGHT;
    let ph = H - TOP - BOTTOM;
    let data_max = bars.iter().flat_map(|b| [b.median_ms, b.p90_ms]).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let y_max = data_max.max(1e-3) * 1.1;
    let y = |v: f64| TOP + ph * (1.0 - v / y_max);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{H}" viewBox="0 0 {w} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="{w}" height="{H}" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="{LEFT}" y="22" font-size="14">{}</text>"#, xml_escape(title));
    y_grid(&mut out, LEFT, LEFT + pw, y_max, y, |v| fmt_tick(v, 3));
    let _ = writeln!(
        out,
        r#"<text x="16" y="{:.1}" transform="rotate(-90 16 {:.1})" text-anchor="middle">{}</text>"#,
        TOP + ph / 2.0,
        TOP + ph / 2.0,
        xml_escape(y_label)
    );
    let _ = writeln!(
        out,
        r##"<line x1="{LEFT}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#333"/>"##,
        TOP + ph,
        LEFT + pw,
        TOP + ph
    );
    for (g, group) in groups.iter().enumerate() {
        let x0 = LEFT + GAP / 2.0 + group_w * g as f64;
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            x0 + BAR * labels.len() as f64 / 2.0,
            TOP + ph + 18.0,
            xml_escape(group)
        );
        for b in bars.iter().filter(|b| b.group == *group) {
            let k = labels.iter().position(|l| *l == b.label).unwrap_or(0);
            let x = x0 + BAR * k as f64;
            let colour = COLOURS[k % COLOURS.len()];
            if b.median_ms.is_finite() {
                let top = y(b.median_ms.max(0.0));
                let _ = writeln!(
                    out,
                    r#"<rect x="{:.1}" y="{top:.1}" width="{:.1}" height="{:.1}" fill="{colour}"><title>{} {}: median {:.3} ms, p90 {:.3} ms</title></rect>"#,
                    x + 2.0,
                    BAR - 4.0,
                    (TOP + ph - top).max(0.0),
                    xml_escape(group),
                    xml_escape(&b.label),
                    b.median_ms,
                    b.p90_ms
                );
                let _ = writeln!(
                    out,
                    r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="10">{}</text>"#,
                    x + BAR / 2.0,
                    top - 4.0 - if b.p90_ms.is_finite() { top - y(b.p90_ms.max(b.median_ms)) } else { 0.0 },
                    fmt_tick((b.median_ms * 100.0).round() / 100.0, 3)
                );
            }
            if b.p90_ms.is_finite() && b.median_ms.is_finite() && b.p90_ms > b.median_ms {
                let xm = x + BAR / 2.0;
                let _ = writeln!(
                    out,
                    r##"<line x1="{xm:.1}" y1="{:.1}" x2="{xm:.1}" y2="{:.1}" stroke="#222"/>"##,
                    y(b.median_ms),
                    y(b.p90_ms)
                );
                let _ = writeln!(
                    out,
                    r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#222"/>"##,
                    xm - 4.0,
                    y(b.p90_ms),
                    xm + 4.0,
                    y(b.p90_ms)
                );
            }
        }
    }
    for (k, label) in labels.iter().enumerate() {
        let yy = TOP + 10.0 + 20.0 * k as f64;
        let xl = LEFT + pw + 16.0;
        let _ = writeln!(
            out,
            r#"<rect x="{xl:.1}" y="{:.1}" width="12" height="12" fill="{}"/>"#,
            yy - 10.0,
            COLOURS[k % COLOURS.len()]
        );
        let _ = writeln!(out, r#"<text x="{:.1}" y="{yy:.1}">{}</text>"#, xl + 18.0, xml_escape(label));
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="10">bar: median; whisker: 90th percentile</text>"#,
        LEFT + pw + 16.0,
        TOP + 20.0 * labels.len() as f64 + 14.0
    );
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_groups_and_legend() {
        let bars = vec![
            Bar { group: "mppi".into(), label: "unicycle".into(), median_ms: 4.0, p90_ms: 5.0 },
            Bar { group: "mppi".into(), label: "double-integrator".into(), median_ms: 2.5, p90_ms: 2.6 },
            Bar { group: "cfm <x>".into(), label: "unicycle".into(), median_ms: f64::NAN, p90_ms: f64::NAN },
        ];
        let svg = render_bars("t & u", "ms", &bars);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // Two drawn bars (the NaN one is skipped) plus two legend swatches and the background.
        assert_eq!(svg.matches("<rect").count(), 2 + 2 + 1);
        assert!(svg.contains("cfm &lt;x&gt;") && svg.contains("t &amp; u"));
        assert!(svg.contains("median 4.000 ms, p90 5.000 ms"));
    }
}

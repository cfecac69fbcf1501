//! The safety–progress front as a hand-written SVG (`flowmppi sweep`): one panel per
//! environment and robot, collision rate (%) on x with its Wilson 95 % interval as a bar,
//! mean reaching distance (m) on y; one colour per planner, its non-dominated points joined
//! (lower left is better); the paper's points (reference.md §9) as hollow squares.

use super::axes::fmt_tick;
use super::episode::xml_escape;
use crate::eval::paper::PaperPoint;
use std::fmt::Write as _;

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    /// Short label drawn beside it (the sweep point's number).
    pub label: String,
    /// Collision rate, percent.
    pub collision_pct: f64,
    /// Wilson 95 % interval of the rate, percent.
    pub interval_pct: (f64, f64),
    /// Mean reaching distance, metres.
    pub reach_m: f64,
}

/// One planner's points in a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontSeries {
    /// Planner name (legend).
    pub planner: String,
    /// Its points.
    pub points: Vec<FrontPoint>,
}

/// One environment and robot.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPanel {
    /// Panel title (`sfm / unicycle`).
    pub title: String,
    /// Our planners.
    pub series: Vec<FrontSeries>,
    /// The paper's points for the same cell.
    pub paper: Vec<PaperPoint>,
}

const COLOURS: &[&str] = &["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"];
const PW: f64 = 440.0;
const PH: f64 = 330.0;
const ML: f64 = 52.0;
const MT: f64 = 30.0;
const MB: f64 = 40.0;
const GAP: f64 = 24.0;

/// The indices of the non-dominated points (no other point has both a lower or equal rate
/// and a lower or equal reach, one of them strictly), by increasing rate.
pub fn pareto(points: &[FrontPoint]) -> Vec<usize> {
    let mut idx: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].collision_pct.is_finite() && points[i].reach_m.is_finite()).collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .collision_pct
            .total_cmp(&points[b].collision_pct)
            .then(points[a].reach_m.total_cmp(&points[b].reach_m))
    });
    let mut best = f64::INFINITY;
    idx.into_iter()
        .filter(|&i| {
            let keep = points[i].reach_m < best;
            if keep {
                best = points[i].reach_m;
            }
            keep
        })
        .collect()
}

fn nice_max(v: f64) -> f64 {
    let v = v.max(1e-6) * 1.08;
    let mag = 10f64.powf(v.log10().floor());
    [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0].into_iter().map(|m| m * mag).find(|&s| s >= v).unwrap_or(v)
}

/// Paper points beyond this collision rate (percent) do not widen the axis; they are drawn
/// at its edge with their value.
const PAPER_X_CAP: f64 = 12.0;

fn panel(out: &mut String, p: &FrontPanel, ox: f64, oy: f64, planners: &[String]) {
    let xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.interval_pct.1.max(q.collision_pct)));
    let paper_x = p.paper.iter().map(|q| q.collision_pct).filter(|c| *c <= PAPER_X_CAP);
    let x_max = nice_max(xs.chain(paper_x).filter(|v| v.is_finite()).fold(1.0, f64::max));
    let ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.reach_m));
    let y_max = nice_max(ys.chain(p.paper.iter().map(|q| q.reach_m)).filter(|v| v.is_finite()).fold(0.1, f64::max));
    let (w, h) = (PW - ML - 12.0, PH - MT - MB);
    let (x0, y0) = (ox + ML, oy + MT);
    let x = |v: f64| x0 + w * (v / x_max).clamp(0.0, 1.0);
    let y = |v: f64| y0 + h * (1.0 - (v / y_max).clamp(0.0, 1.0));
    let _ = writeln!(out, r#"<text x="{x0:.1}" y="{:.1}" font-size="13">{}</text>"#, oy + 18.0, xml_escape(&p.title));
    for i in 0..=5 {
        let (vx, vy) = (x_max * i as f64 / 5.0, y_max * i as f64 / 5.0);
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{y0:.1}" x2="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
            x(vx),
            x(vx),
            y0 + h,
            x(vx),
            y0 + h + 14.0,
            fmt_tick(vx, 2)
        );
        let _ = writeln!(
            out,
            r##"<line x1="{x0:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            y(vy),
            x0 + w,
            y(vy),
            x0 - 4.0,
            y(vy) + 4.0,
            fmt_tick(vy, 2)
        );
    }
    let _ = writeln!(
        out,
        r##"<rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#444"/>
<text x="{:.1}" y="{:.1}" text-anchor="middle">collision % (Wilson 95 % bar)</text>
<text transform="translate({:.1} {:.1}) rotate(-90)" text-anchor="middle">mean reaching distance (m)</text>"##,
        x0 + w / 2.0,
        y0 + h + 32.0,
        ox + 14.0,
        y0 + h / 2.0
    );
    for q in &p.paper {
        let (cx, cy) = (x(q.collision_pct), y(q.reach_m));
        let label = if q.collision_pct > x_max {
            format!("{} ({} %) →", q.method, q.collision_pct)
        } else {
            q.method.to_owned()
        };
        let lx = if q.collision_pct > x_max { cx - 8.0 - 6.0 * label.len() as f64 } else { cx + 6.0 };
        let _ = writeln!(
            out,
            r##"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="none" stroke="#555"/><text x="{:.1}" y="{:.1}" fill="#555" font-size="10">{}</text>"##,
            cx - 4.0,
            cy - 4.0,
            lx,
            cy - 5.0,
            xml_escape(&label)
        );
    }
    for s in &p.series {
        let j = planners.iter().position(|n| *n == s.planner).unwrap_or(0);
        let c = COLOURS[j % COLOURS.len()];
        let front: String = pareto(&s.points)
            .into_iter()
            .map(|i| format!("{:.1},{:.1}", x(s.points[i].collision_pct), y(s.points[i].reach_m)))
            .collect::<Vec<_>>()
            .join(" ");
        if !front.is_empty() {
            let _ = writeln!(out, r#"<polyline fill="none" stroke="{c}" stroke-width="1.5" points="{front}"/>"#);
        }
        for q in s.points.iter().filter(|q| q.collision_pct.is_finite() && q.reach_m.is_finite()) {
            let (cx, cy) = (x(q.collision_pct), y(q.reach_m));
            let _ = writeln!(
                out,
                r#"<line x1="{:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="{c}" stroke-opacity="0.5"/><circle cx="{cx:.1}" cy="{cy:.1}" r="3.2" fill="{c}"/><text x="{:.1}" y="{:.1}" font-size="9" fill="{c}">{}</text>"#,
                x(q.interval_pct.0),
                x(q.interval_pct.1),
                cx + 4.0,
                cy + 11.0,
                xml_escape(&q.label)
            );
        }
    }
}

/// Renders `panels` (two per row) as one SVG document.
pub fn render_front(title: &str, panels: &[FrontPanel]) -> String {
    let mut planners: Vec<String> = Vec::new();
    for s in panels.iter().flat_map(|p| &p.series) {
        if !planners.contains(&s.planner) {
            planners.push(s.planner.clone());
        }
    }
    let cols = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(2).max(1);
    let width = cols as f64 * PW + (cols - 1) as f64 * GAP + 20.0;
    let height = 60.0 + rows as f64 * (PH + GAP);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(out, r#"<rect width="{width}" height="{height}" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="12" y="20" font-size="14">{}</text>"#, xml_escape(title));
    let mut lx = 12.0;
    for (j, n) in planners.iter().enumerate() {
        let c = COLOURS[j % COLOURS.len()];
        let _ = writeln!(
            out,
            r#"<circle cx="{:.1}" cy="38" r="4" fill="{c}"/><text x="{:.1}" y="42">{}</text>"#,
            lx + 4.0,
            lx + 12.0,
            xml_escape(n)
        );
        lx += 24.0 + 7.0 * n.len() as f64;
    }
    let _ = writeln!(
        out,
        r##"<rect x="{:.1}" y="34" width="8" height="8" fill="none" stroke="#555"/><text x="{:.1}" y="42" fill="#555">paper (reference.md §9)</text>"##,
        lx,
        lx + 12.0
    );
    for (i, p) in panels.iter().enumerate() {
        let (c, r) = (i % 2, i / 2);
        panel(&mut out, p, 10.0 + c as f64 * (PW + GAP), 50.0 + r as f64 * (PH + GAP), &planners);
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(label: &str, c: f64, r: f64) -> FrontPoint {
        FrontPoint { label: label.into(), collision_pct: c, interval_pct: (c * 0.5, c * 1.5 + 1.0), reach_m: r }
    }

    #[test]
    fn pareto_keeps_the_non_dominated_points_by_rate() {
        let p = [pt("a", 1.0, 2.0), pt("b", 2.0, 1.0), pt("c", 3.0, 1.5), pt("d", 0.5, 3.0), pt("e", f64::NAN, 0.0)];
        assert_eq!(pareto(&p), vec![3, 0, 1]);
        assert!(pareto(&[]).is_empty());
    }

    #[test]
    fn draws_every_point_the_front_and_the_paper() {
        let paper = crate::eval::paper::points("sfm", "unicycle");
        let panel = FrontPanel {
            title: "sfm / unicycle".into(),
            series: vec![
                FrontSeries { planner: "cfm-mppi-star".into(), points: vec![pt("0", 8.0, 0.6), pt("1", 1.0, 0.9)] },
                FrontSeries { planner: "mppi<".into(), points: vec![pt("0", 3.0, 3.5)] },
            ],
            paper,
        };
        let svg = render_front("front & more", &[panel.clone(), panel.clone()]);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<circle").count(), 2 * 3 + 2, "3 points per panel and 2 legend dots");
        assert_eq!(svg.matches("<polyline").count(), 4);
        assert!(svg.contains("CFM-MPPI*") && svg.contains("mppi&lt;") && svg.contains("front &amp; more"));
        // sfm / double-integrator has the paper's MPPI at 31 %: drawn at the edge, with its value.
        let di = FrontPanel { paper: crate::eval::paper::points("sfm", "double-integrator"), ..panel };
        assert!(render_front("", &[di]).contains("MPPI (31 %) →"));
        let empty = render_front("", &[]);
        assert!(empty.contains("</svg>") && !empty.contains("<circle"));
    }
}

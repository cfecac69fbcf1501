//! One episode as a hand-written SVG (no dependency): the robot's path, the humans' paths
//! (thin, fading with time), start and goal, collisions, and the planner's chosen (and, when
//! available, candidate) sequences at the recorded steps.
//!
//! World frame, metres; +x to the right, +y up (the SVG's y axis is flipped).

use crate::eval::metrics::COLLISION_RADIUS;
use crate::eval::runner::Trajectory;
use flowmppi_core::Vec2;
use std::fmt::Write as _;

/// Drawing options.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Title at the top (escaped for XML).
    pub title: String,
    /// Pixels per metre.
    pub px_per_m: f32,
    /// Margin around the data, metres.
    pub margin_m: f32,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self { title: String::new(), px_per_m: 60.0, margin_m: 0.8 }
    }
}

const HUMAN_COLOURS: &[&str] =
    &["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

/// Candidate colours by group (greys to violet: guidance blocks 0…4 of the CFM planners).
const CANDIDATE_COLOURS: &[&str] = &["#9a9a9a", "#8a8ab0", "#7a7ac8", "#6a5acd", "#5a3ad8"];

/// Escapes `& < > "` for XML text and attributes.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

struct Frame {
    x0: f32,
    y1: f32,
    s: f32,
    top: f32,
}

impl Frame {
    fn px(&self, p: Vec2) -> (f32, f32) {
        ((p.x - self.x0) * self.s, self.top + (self.y1 - p.y) * self.s)
    }
}

fn finite(p: &Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

fn polyline(out: &mut String, f: &Frame, pts: &[Vec2], style: &str) {
    let mut d = String::new();
    for p in pts.iter().filter(|p| finite(p)) {
        let (x, y) = f.px(*p);
        let _ = write!(d, "{x:.1},{y:.1} ");
    }
    if !d.is_empty() {
        let _ = writeln!(out, r#"<polyline fill="none" points="{}" {style}/>"#, d.trim_end());
    }
}

fn circle(out: &mut String, f: &Frame, c: Vec2, r_m: f32, style: &str) {
    if finite(&c) {
        let (x, y) = f.px(c);
        let _ = writeln!(out, r#"<circle cx="{x:.1}" cy="{y:.1}" r="{:.1}" {style}/>"#, r_m * f.s);
    }
}

/// Renders `t` as a complete SVG document.
pub fn render_svg(t: &Trajectory, opt: &PlotOptions) -> String {
    // Bounds over everything drawn.
    let mut pts: Vec<Vec2> = t.robot.iter().map(|s| s.pos).collect();
    pts.push(t.goal);
    pts.extend(t.humans.iter().flatten().map(|h| h.pos));
    for s in &t.snapshots {
        pts.extend(s.path.iter().copied());
        pts.extend(s.candidates.iter().flat_map(|c| c.path.iter().copied()));
    }
    let pts: Vec<Vec2> = pts.into_iter().filter(finite).collect();
    let (mut lo, mut hi) = (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
    if let Some(first) = pts.first() {
        lo = *first;
        hi = *first;
        for p in &pts {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
    }
    let m = if opt.margin_m.is_finite() { opt.margin_m.max(0.0) } else { 0.8 };
    lo -= Vec2::new(m, m);
    hi += Vec2::new(m, m);
    let s = if opt.px_per_m.is_finite() && opt.px_per_m > 0.0 { opt.px_per_m } else { 60.0 };
    // Keep the picture a sane size whatever the data (a replay can span hundreds of metres).
    let span = (hi - lo).max();
    let s = s.min(2400.0 / span.max(1e-3));
    let top = 36.0;
    let f = Frame { x0: lo.x, y1: hi.y, s, top };
    let (w, h) = ((hi.x - lo.x) * s, top + (hi.y - lo.y) * s + 28.0);

    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    // 1 m grid.
    let _ = writeln!(out, r##"<g stroke="#e8e8e8" stroke-width="1">"##);
    let step = if span > 40.0 { 10.0 } else { 1.0 };
    let mut gx = (lo.x / step).ceil() * step;
    while gx <= hi.x {
        let (x, _) = f.px(Vec2::new(gx, 0.0));
        let _ = writeln!(out, r#"<line x1="{x:.1}" y1="{top}" x2="{x:.1}" y2="{:.1}"/>"#, top + (hi.y - lo.y) * s);
        gx += step;
    }
    let mut gy = (lo.y / step).ceil() * step;
    while gy <= hi.y {
        let (_, y) = f.px(Vec2::new(0.0, gy));
        let _ = writeln!(out, r#"<line x1="0" y1="{y:.1}" x2="{w:.1}" y2="{y:.1}"/>"#);
        gy += step;
    }
    let _ = writeln!(out, "</g>");

    // Humans: per-index polylines when the set never changes size, dots otherwise.
    let n_steps = t.humans.len().max(1);
    let constant = t.humans.windows(2).all(|p| p[0].len() == p[1].len());
    if constant && !t.humans.is_empty() {
        for i in 0..t.humans[0].len() {
            let c = HUMAN_COLOURS[i % HUMAN_COLOURS.len()];
            let path: Vec<Vec2> = t.humans.iter().map(|hs| hs[i].pos).collect();
            polyline(&mut out, &f, &path, &format!(r#"stroke="{c}" stroke-width="1" stroke-opacity="0.45""#));
            if let Some(p) = path.first() {
                circle(&mut out, &f, *p, 0.06, &format!(r#"fill="{c}" fill-opacity="0.6""#));
            }
            if let Some(p) = path.last() {
                circle(&mut out, &f, *p, 0.1, &format!(r#"fill="none" stroke="{c}" stroke-width="1""#));
            }
        }
    } else {
        for (k, hs) in t.humans.iter().enumerate() {
            let a = 0.1 + 0.5 * k as f32 / n_steps as f32;
            for h in hs {
                circle(&mut out, &f, h.pos, 0.03, &format!(r##"fill="#555" fill-opacity="{a:.2}""##));
            }
        }
    }

    // Plans at the recorded steps: humans there as discs of the collision radius, candidates
    // thin grey, the chosen plan dashed orange.
    for snap in &t.snapshots {
        if let Some(hs) = t.humans.get(snap.step) {
            for (i, hm) in hs.iter().enumerate() {
                let c = HUMAN_COLOURS[i % HUMAN_COLOURS.len()];
                circle(
                    &mut out,
                    &f,
                    hm.pos,
                    COLLISION_RADIUS / 2.0,
                    &format!(r#"fill="{c}" fill-opacity="0.15" stroke="{c}" stroke-width="0.8""#),
                );
            }
        }
        for c in &snap.candidates {
            let colour = CANDIDATE_COLOURS[c.group % CANDIDATE_COLOURS.len()];
            polyline(&mut out, &f, &c.path, &format!(r#"stroke="{colour}" stroke-width="0.6" stroke-opacity="0.3""#));
        }
        polyline(&mut out, &f, &snap.path, r##"stroke="#ff8c00" stroke-width="2" stroke-dasharray="6 3""##);
        let (x, y) = f.px(snap.state.pos);
        if x.is_finite() && y.is_finite() {
            let _ =
                writeln!(out, r##"<text x="{:.1}" y="{:.1}" fill="#b35f00">t={}</text>"##, x + 6.0, y - 6.0, snap.step);
        }
    }

    // Robot path, start, goal, collisions.
    let robot: Vec<Vec2> = t.robot.iter().map(|s| s.pos).collect();
    polyline(&mut out, &f, &robot, r##"stroke="#003f8c" stroke-width="2.5""##);
    if let Some(start) = robot.first() {
        let (x, y) = f.px(*start);
        if x.is_finite() && y.is_finite() {
            let _ = writeln!(
                out,
                r##"<rect x="{:.1}" y="{:.1}" width="10" height="10" fill="#003f8c"/>"##,
                x - 5.0,
                y - 5.0
            );
        }
    }
    for (k, hs) in t.humans.iter().enumerate().skip(1) {
        if let Some(r) = robot.get(k)
            && hs.iter().any(|h| (h.pos - r).norm() < COLLISION_RADIUS)
        {
            circle(&mut out, &f, *r, 0.12, r##"fill="none" stroke="#d00" stroke-width="2""##);
        }
    }
    let (gx, gy) = f.px(t.goal);
    if gx.is_finite() && gy.is_finite() {
        let _ = writeln!(
            out,
            r##"<path d="M{:.1},{:.1} l16,16 m0,-16 l-16,16" stroke="#00a000" stroke-width="3"/>"##,
            gx - 8.0,
            gy - 8.0
        );
    }

    let _ = writeln!(out, r#"<text x="8" y="22" font-size="15">{}</text>"#, xml_escape(&opt.title));
    let _ = writeln!(
        out,
        r##"<text x="8" y="{:.0}" fill="#444">robot: blue (start ■, goal ✕, red ○ collision)  humans: thin lines, discs at plan steps  plan: orange dashed  candidates: grey/violet by group  grid {step} m</text>"##,
        h - 9.0
    );
    let _ = writeln!(out, "</svg>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::runner::{Candidate, PlanSnapshot};
    use flowmppi_core::{Human, RobotState};

    fn traj() -> Trajectory {
        let robot: Vec<RobotState> = (0..4).map(|k| RobotState::at_rest(Vec2::new(k as f32, k as f32), 0.0)).collect();
        let humans = (0..4).map(|k| vec![Human::new(Vec2::new(3.0 - k as f32, 0.0), Vec2::zeros())]).collect();
        Trajectory {
            goal: Vec2::new(3.0, 3.0),
            robot: robot.clone(),
            humans,
            controls: vec![Vec2::zeros(); 3],
            observed: vec![Vec::new(); 3],
            snapshots: vec![PlanSnapshot {
                step: 1,
                state: robot[1],
                controls: vec![],
                path: vec![Vec2::new(1.0, 1.0), Vec2::new(2.0, 2.5)],
                candidates: vec![Candidate { group: 7, path: vec![Vec2::new(1.0, 1.0), Vec2::new(f32::NAN, 0.0)] }],
            }],
        }
    }

    #[test]
    fn svg_has_the_pieces_and_survives_nan() {
        let svg = render_svg(&traj(), &PlotOptions { title: "a <b> & c".into(), ..Default::default() });
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("a &lt;b&gt; &amp; c"));
        assert!(svg.contains("#003f8c"), "robot path");
        assert!(svg.contains("stroke-dasharray"), "plan");
        assert!(svg.contains("t=1"));
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn empty_trajectory_is_fine() {
        let svg = render_svg(&Trajectory::default(), &PlotOptions::default());
        assert!(svg.contains("</svg>"));
    }
}

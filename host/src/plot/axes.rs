//! Axis helpers shared by the hand-written SVG charts: tick spacing, tick labels, and the
//! horizontal grid with its value labels.

use std::fmt::Write as _;

/// A step of 1, 2 or 5 × 10^k giving at most about 8 ticks up to `max`.
pub fn tick_step(max: f64) -> f64 {
    let raw = (max / 8.0).max(1e-9);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * mag).find(|&s| s >= raw).unwrap_or(10.0 * mag)
}

/// `v` with at most `decimals` decimals and no trailing zeros (`2.50` → `2.5`, `10.0` → `10`).
pub fn fmt_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// Horizontal grid lines from `x0` to `x1` at every [`tick_step`] from 0 to `y_max`, each
/// labelled at the left by `label(v)`; `y` maps a value to its SVG coordinate.
pub fn y_grid(out: &mut String, x0: f64, x1: f64, y_max: f64, y: impl Fn(f64) -> f64, label: impl Fn(f64) -> String) {
    let dy = tick_step(y_max);
    let mut v = 0.0;
    while v <= y_max {
        let yy = y(v);
        let _ = writeln!(out, r##"<line x1="{x0}" y1="{yy:.1}" x2="{x1:.1}" y2="{yy:.1}" stroke="#e5e5e5"/>"##);
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#, x0 - 6.0, yy + 4.0, label(v));
        v += dy;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_labels() {
        assert_eq!(tick_step(16.0), 2.0);
        assert_eq!(tick_step(0.7), 0.1);
        assert_eq!(tick_step(3000.0), 500.0);
        assert_eq!(fmt_tick(2.5, 3), "2.5");
        assert_eq!(fmt_tick(10.0, 3), "10");
        assert_eq!(fmt_tick(0.125, 2), "0.12");
        let mut s = String::new();
        y_grid(&mut s, 60.0, 300.0, 5.0, |v| 100.0 - 10.0 * v, |v| format!("{v}"));
        assert_eq!(s.matches("<line").count(), 6, "0 to 5 by 1: {s}");
        assert!(s.contains(r#"<text x="54.0" y="54.0" text-anchor="end">5</text>"#), "{s}");
    }
}

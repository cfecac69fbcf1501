//! The paper's results (reference.md §9, read off its figure) for plotting and tables beside ours.

/// One method's result in one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperPoint {
    /// Method name as the paper writes it.
    pub method: &'static str,
    /// Our planner name for it, when we ship it.
    pub planner: Option<&'static str>,
    /// Environment (`ucy`, `sdd`, `sfm`, `sfm-noisy`).
    pub env: &'static str,
    /// Robot (`unicycle`, `double-integrator`).
    pub dynamics: &'static str,
    /// Collision rate, percent.
    pub collision_pct: f64,
    /// Mean reaching distance, metres.
    pub reach_m: f64,
}

const ENVS: [(&str, &str); 8] = [
    ("ucy", "unicycle"),
    ("ucy", "double-integrator"),
    ("sdd", "unicycle"),
    ("sdd", "double-integrator"),
    ("sfm", "unicycle"),
    ("sfm", "double-integrator"),
    ("sfm-noisy", "unicycle"),
    ("sfm-noisy", "double-integrator"),
];

/// One row of §9: method, our planner name, (collision %, reach m) per column of [`ENVS`].
type Row = (&'static str, Option<&'static str>, [(f64, f64); 8]);

/// reference.md §9, row by row.
const ROWS: [Row; 6] = [
    (
        "MPPI",
        Some("mppi"),
        [(1.67, 0.18), (1.67, 0.13), (1.33, 0.13), (1.33, 0.10), (7.3, 2.45), (31.0, 0.55), (7.7, 2.62), (33.0, 0.55)],
    ),
    (
        "Diff-MPPI",
        Some("diff-mppi"),
        [(0.0, 0.82), (0.33, 0.46), (1.0, 0.84), (1.0, 0.54), (5.3, 1.46), (3.3, 1.04), (7.7, 1.54), (3.0, 1.13)],
    ),
    (
        "Diff-MPPI*",
        Some("diff-mppi-star"),
        [(0.0, 0.19), (0.0, 0.19), (0.33, 0.20), (0.67, 0.23), (6.0, 0.49), (4.3, 0.46), (4.3, 0.57), (4.3, 0.45)],
    ),
    (
        "CFM",
        Some("cfm"),
        [(0.0, 0.06), (0.0, 0.07), (0.33, 0.05), (1.0, 0.07), (7.7, 0.84), (8.0, 0.68), (7.0, 0.94), (11.3, 0.64)],
    ),
    (
        "CFM-MPPI",
        Some("cfm-mppi"),
        [(0.33, 0.13), (0.0, 0.13), (0.0, 0.07), (0.33, 0.10), (7.0, 1.12), (4.7, 0.91), (8.3, 1.18), (9.3, 0.87)],
    ),
    (
        "CFM-MPPI*",
        Some("cfm-mppi-star"),
        [(0.0, 0.07), (0.0, 0.08), (0.0, 0.06), (0.0, 0.06), (2.3, 0.72), (3.0, 0.67), (4.0, 0.81), (4.7, 0.62)],
    ),
];

/// The paper's points in `env` (`ucy`, `sdd`, `sfm`, `sfm-noisy`; our clear suites `ucy-clear`
/// and `sdd-clear` have none) for `dynamics`.
pub fn points(env: &str, dynamics: &str) -> Vec<PaperPoint> {
    let Some(col) = ENVS.iter().position(|&(e, d)| e == env && d == dynamics) else { return Vec::new() };
    ROWS.iter()
        .map(|&(method, planner, cells)| PaperPoint {
            method,
            planner,
            env: ENVS[col].0,
            dynamics: ENVS[col].1,
            collision_pct: cells[col].0,
            reach_m: cells[col].1,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_match_reference_md() {
        let p = points("sfm", "unicycle");
        assert_eq!(p.len(), 6);
        let star = p.iter().find(|p| p.planner == Some("cfm-mppi-star")).unwrap();
        assert_eq!((star.collision_pct, star.reach_m), (2.3, 0.72));
        let mppi = points("sfm-noisy", "double-integrator")[0];
        assert_eq!((mppi.method, mppi.collision_pct, mppi.reach_m), ("MPPI", 33.0, 0.55));
        assert!(points("ucy-clear", "unicycle").is_empty());
    }
}

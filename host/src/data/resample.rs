//! Resampling of tracks onto the absolute 10 Hz grid by linear interpolation.
//!
//! The grid is absolute: sample `i` of a [`Piece`] is at `t = (k0 + i)·dt` seconds of the
//! source's clock, so pieces of different agents in one file line up step for step (what
//! replay needs). Grid instants strictly between two samples are linearly interpolated;
//! instants within 1 µs of a sample take it. Two consecutive samples more than `max_gap`
//! seconds apart are **never bridged**: the track is split there into separate pieces with
//! the same id. A piece covers only grid instants inside its samples' time span (no
//! extrapolation); a span that contains no grid instant yields no piece.

use super::{AgentLabel, Track};

/// Output period, seconds (the planner's `DT`).
pub const DT: f64 = 0.1;
/// Default longest interval between two samples that is interpolated across, seconds. It
/// bridges one missed 0.4 s annotation (0.8 s) but not two (1.2 s).
pub const MAX_GAP: f64 = 1.0;

/// Tolerance for "on the grid" and for comparing intervals with `max_gap`, seconds.
const EPS: f64 = 1e-6;

/// A gap-free part of a track on the absolute grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Id of the source track.
    pub id: i64,
    /// Label of the source track.
    pub label: AgentLabel,
    /// Grid index of the first position: it is at `t = k0·dt` seconds.
    pub k0: i64,
    /// Positions, metres, at `t = (k0 + i)·dt`; never empty.
    pub pos: Vec<[f64; 2]>,
}

impl Piece {
    /// Grid index one past the last position.
    pub fn k_end(&self) -> i64 {
        self.k0 + self.pos.len() as i64
    }

    /// The position at grid index `k`, if the piece covers it.
    pub fn at(&self, k: i64) -> Option<[f64; 2]> {
        usize::try_from(k - self.k0).ok().and_then(|i| self.pos.get(i).copied())
    }
}

/// Resamples one track to period `dt` (s), splitting it wherever two consecutive samples are
/// more than `max_gap` (s) apart. Samples must be sorted by time (as every loader returns
/// them); unsorted or non-finite times give no output for the offending span.
pub fn resample(track: &Track, dt: f64, max_gap: f64) -> Vec<Piece> {
    let s = &track.samples;
    let mut out = Vec::new();
    let mut a = 0;
    while a < s.len() {
        let mut b = a;
        while b + 1 < s.len() && s[b + 1].0 - s[b].0 <= max_gap + EPS && s[b + 1].0 > s[b].0 {
            b += 1;
        }
        if let Some(p) = resample_run(track, &s[a..=b], dt) {
            out.push(p);
        }
        a = b + 1;
    }
    out
}

/// Resamples every track; pieces come out in track order, then time order.
pub fn resample_all(tracks: &[Track], dt: f64, max_gap: f64) -> Vec<Piece> {
    tracks.iter().flat_map(|t| resample(t, dt, max_gap)).collect()
}

fn resample_run(track: &Track, run: &[(f64, [f64; 2])], dt: f64) -> Option<Piece> {
    let (t_a, t_b) = (run.first()?.0, run.last()?.0);
    if !(t_a.is_finite() && t_b.is_finite() && dt > 0.0) {
        return None;
    }
    let k_first = ((t_a - EPS) / dt).ceil() as i64;
    let k_last = ((t_b + EPS) / dt).floor() as i64;
    if k_last < k_first {
        return None;
    }
    let mut pos = Vec::with_capacity((k_last - k_first + 1) as usize);
    let mut j = 0;
    for k in k_first..=k_last {
        let t = k as f64 * dt;
        while j + 1 < run.len() && run[j + 1].0 <= t {
            j += 1;
        }
        let (t0, p0) = run[j];
        let p = if (t - t0).abs() <= EPS || j + 1 == run.len() {
            p0
        } else {
            let (t1, p1) = run[j + 1];
            if (t1 - t).abs() <= EPS {
                p1
            } else {
                let a = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                [p0[0] + a * (p1[0] - p0[0]), p0[1] + a * (p1[1] - p0[1])]
            }
        };
        pos.push(p);
    }
    Some(Piece { id: track.id, label: track.label, k0: k_first, pos })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(t: f64) -> [f64; 2] {
        [1.5 + 1.3 * t, -2.0 + 0.7 * t]
    }

    #[test]
    fn exact_on_a_straight_line() {
        // Irregular sample times (like vsp control points and SDD's 29.97 fps), all gaps ≤ 1 s.
        let times = [3.37, 3.77, 4.1, 4.9, 5.0, 5.83, 6.4, 7.0];
        let tr = Track { id: 4, label: AgentLabel::Pedestrian, samples: times.iter().map(|&t| (t, line(t))).collect() };
        let ps = resample(&tr, DT, MAX_GAP);
        assert_eq!(ps.len(), 1);
        let p = &ps[0];
        assert_eq!(p.k0, 34, "first grid instant at or after 3.37 s");
        assert_eq!(p.k_end(), 71, "last grid instant 7.0 s included");
        for (i, q) in p.pos.iter().enumerate() {
            let want = line((p.k0 + i as i64) as f64 * DT);
            assert!((q[0] - want[0]).abs() < 1e-12 && (q[1] - want[1]).abs() < 1e-12, "step {i}: {q:?} vs {want:?}");
        }
    }

    #[test]
    fn long_gap_is_not_bridged() {
        // 0.4 s rows, one 0.8 s hole (bridged) and one 1.2 s hole (split).
        let times = [0.0, 0.4, 1.2, 1.6, 2.8, 3.2];
        let tr = Track { id: 1, label: AgentLabel::Biker, samples: times.iter().map(|&t| (t, line(t))).collect() };
        let ps = resample(&tr, DT, MAX_GAP);
        assert_eq!(ps.len(), 2);
        assert_eq!((ps[0].k0, ps[0].k_end()), (0, 17));
        assert_eq!((ps[1].k0, ps[1].k_end()), (28, 33));
        assert!(ps[0].at(17).is_none() && ps[1].at(27).is_none());
        assert!(ps.iter().all(|p| p.id == 1 && p.label == AgentLabel::Biker));
        // A lone sample off the grid gives nothing; on the grid, one position.
        let lone = Track { id: 2, label: AgentLabel::Pedestrian, samples: vec![(0.05, [0.0, 0.0]), (5.0, [1.0, 1.0])] };
        let ps = resample(&lone, DT, MAX_GAP);
        assert_eq!(ps.len(), 1);
        assert_eq!((ps[0].k0, ps[0].pos.clone()), (50, vec![[1.0, 1.0]]));
    }
}

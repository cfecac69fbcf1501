//! Mode selection: which of the guided candidates mode-selective MPPI refines.
//!
//! The reference takes the `K*` lowest selection scores ([`crate::refine::mppi::ModeSelectiveMppi::refine`]).
//! Those are often one mode many times over: ten near-copies of the same way past a human.
//! [`select_diverse`] takes them greedily by score but skips a candidate whose key (a point
//! on its path, metres) lies within a minimum separation of one already taken, so that the
//! refined modes are different ways through the crowd. With a separation of 0 it is the
//! reference's choice.

use crate::Vec2;

/// Writes into `out` up to `out.len()` candidate indices, lowest `scores` first, skipping any
/// candidate whose `keys` entry is within `min_separation` of one already chosen; returns
/// how many were written.
///
/// Ties keep the lower index. Candidates with a non-finite score are never chosen. When fewer
/// candidates than `out.len()` are far enough apart, the rest of the slots take the lowest
/// remaining scores regardless of separation, so as many modes are refined as without it.
/// `scores` and `keys` are read up to the shorter of the two.
pub fn select_diverse(scores: &[f32], keys: &[Vec2], min_separation: f32, out: &mut [usize]) -> usize {
    let count = scores.len().min(keys.len());
    let sep2 = if min_separation.is_finite() { min_separation * min_separation } else { f32::INFINITY };
    let mut n = 0;
    for pass in 0..2 {
        while n < out.len() {
            let taken = &out[..n];
            let mut best: Option<(f32, usize)> = None;
            for i in 0..count {
                let s = scores[i];
                if !s.is_finite() || taken.contains(&i) || best.is_some_and(|(b, _)| s >= b) {
                    continue;
                }
                if pass == 0 && taken.iter().any(|&j| (keys[i] - keys[j]).norm_squared() < sep2) {
                    continue;
                }
                best = Some((s, i));
            }
            match best {
                Some((_, i)) => {
                    out[n] = i;
                    n += 1;
                }
                None => break,
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32) -> Vec2 {
        Vec2::new(x, 0.0)
    }

    #[test]
    fn zero_separation_is_the_lowest_scores_ties_by_index() {
        let scores = [3.0, 1.0, 2.0, 1.0, f32::INFINITY, f32::NAN];
        let keys = [v(0.0); 6];
        let mut out = [0; 3];
        assert_eq!(select_diverse(&scores, &keys, 0.0, &mut out), 3);
        assert_eq!(out, [1, 3, 2]);
        let mut out = [9; 8];
        assert_eq!(select_diverse(&scores, &keys, 0.0, &mut out), 4, "non-finite scores are never chosen");
        assert_eq!(&out[..4], &[1, 3, 2, 0]);
    }

    #[test]
    fn separation_skips_near_copies_then_fills_up() {
        // Candidates 0..3 go the same way (keys within 0.1 m); 4 goes another (2 m away).
        let scores = [1.0, 1.1, 1.2, 1.3, 5.0];
        let keys = [v(0.0), v(0.05), v(0.1), v(0.02), v(2.0)];
        let mut out = [0; 2];
        assert_eq!(select_diverse(&scores, &keys, 0.5, &mut out), 2);
        assert_eq!(out, [0, 4], "the best of each way");
        let mut out = [0; 4];
        assert_eq!(select_diverse(&scores, &keys, 0.5, &mut out), 4);
        assert_eq!(out, [0, 4, 1, 2], "then the best of the rest");
        assert_eq!(select_diverse(&[], &[], 0.5, &mut out), 0);
        assert_eq!(select_diverse(&scores, &keys, f32::NAN, &mut out), 4, "a NaN separation keeps nobody apart");
    }
}

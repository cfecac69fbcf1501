//! The validation split of the training windows.
//!
//! ## Validation split
//! `flowmppi data build-train` cuts overlapping windows (a new one every step) along each
//! track, so neighbouring windows share most of their steps. The split therefore holds out
//! whole **tracks**: consecutive windows form one group while each is the previous one shifted
//! by 1..=16 steps (exactly equal velocities), and a group is held out when
//! `fnv1a(group index) % 10 == 0` (about 10 % of the tracks). See [`groups`] and [`split`].

use crate::data::windows::TrainingWindow;
use flowmppi_core::prior::blob::fnv1a32;

/// Longest shift (steps) between consecutive windows of one track that [`groups`] recognises.
pub const MAX_SHIFT: usize = 16;

fn is_shift_of(prev: &TrainingWindow, cur: &TrainingWindow) -> bool {
    (1..=MAX_SHIFT.min(prev.vel.len().saturating_sub(1))).any(|k| {
        let m = (prev.vel.len() - k).min(cur.vel.len());
        m > 0 && prev.vel[k..k + m] == cur.vel[..m]
    })
}

/// Track group of every window: consecutive windows that continue one another share a group.
pub fn groups(windows: &[TrainingWindow]) -> Vec<usize> {
    let mut g = Vec::with_capacity(windows.len());
    let mut id = 0usize;
    for (i, w) in windows.iter().enumerate() {
        if i > 0 && !is_shift_of(&windows[i - 1], w) {
            id += 1;
        }
        g.push(id);
    }
    g
}

/// `true` when track group `group` belongs to the held-out validation split.
pub fn is_validation(group: usize) -> bool {
    fnv1a32(&(group as u64).to_le_bytes()).is_multiple_of(10)
}

/// Splits windows into (train, validation) by track group (see the module docs).
pub fn split(windows: &[TrainingWindow]) -> (Vec<&TrainingWindow>, Vec<&TrainingWindow>) {
    let mut tr = Vec::new();
    let mut va = Vec::new();
    for (w, g) in windows.iter().zip(groups(windows)) {
        if is_validation(g) { va.push(w) } else { tr.push(w) }
    }
    (tr, va)
}

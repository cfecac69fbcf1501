//! [`LowestK`]: the `K` smallest keys of a stream, kept sorted in a fixed array.
//!
//! Used for the `K` most violated CBF constraints of a step ([`crate::guidance::reward`]) and the `K*`
//! best-scored candidates of mode-selective MPPI ([`crate::refine::mppi`]).

/// The `K` smallest keys offered so far, ascending, each with the index it was offered with.
///
/// Insertion is stable: of equal keys the one offered first stays ahead. While fewer than `K`
/// keys are held every offer is kept (a NaN key goes to the end, and no later key moves past
/// it); once full, an offer is kept only when it is smaller than the largest held key,
/// which it pushes out.
#[derive(Debug, Clone, Copy)]
pub struct LowestK<T, const K: usize> {
    items: [(T, usize); K],
    len: usize,
}

impl<T: PartialOrd + Copy, const K: usize> LowestK<T, K> {
    /// Empty; `fill` is what the unused slots hold (never returned).
    pub const fn new(fill: T) -> Self {
        Self { items: [(fill, usize::MAX); K], len: 0 }
    }

    /// Offers `key` with `index`; returns `false` when it was not kept.
    #[inline]
    pub fn offer(&mut self, key: T, index: usize) -> bool {
        if K == 0 {
            return false;
        }
        let keep = self.len < K || key < self.items[K - 1].0;
        if !keep {
            return false;
        }
        let mut j = if self.len < K { self.len } else { K - 1 };
        while j > 0 && key < self.items[j - 1].0 {
            self.items[j] = self.items[j - 1];
            j -= 1;
        }
        self.items[j] = (key, index);
        self.len = (self.len + 1).min(K);
        true
    }

    /// The kept `(key, index)` pairs, smallest first.
    #[inline]
    pub fn as_slice(&self) -> &[(T, usize)] {
        &self.items[..self.len]
    }

    /// Forgets every kept key (the slots keep their stale values, which are never read).
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Number of kept keys (at most `K`).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when nothing was kept.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_smallest_in_order_and_stable_on_ties() {
        let mut l = LowestK::<f32, 3>::new(0.0);
        assert!(l.is_empty());
        for (i, k) in [5.0, 1.0, 3.0, 1.0, 9.0, 0.5, 3.0].into_iter().enumerate() {
            l.offer(k, i);
        }
        assert_eq!(l.as_slice(), &[(0.5, 5), (1.0, 1), (1.0, 3)]);
        assert!(!l.offer(1.0, 7), "an equal key does not push out an earlier one");
        assert_eq!(l.len(), 3);
        // Cleared, it behaves as new: stale slots are neither returned nor compared against.
        l.clear();
        assert!(l.is_empty());
        for (i, k) in [7.0, 2.0].into_iter().enumerate() {
            l.offer(k, i);
        }
        assert_eq!(l.as_slice(), &[(2.0, 1), (7.0, 0)]);
        assert!(l.offer(8.0, 2), "not full yet: kept even though larger than a stale slot");
        assert_eq!(l.as_slice(), &[(2.0, 1), (7.0, 0), (8.0, 2)]);
    }

    #[test]
    fn nan_and_zero_capacity() {
        let mut l = LowestK::<f32, 2>::new(0.0);
        l.offer(f32::NAN, 0);
        l.offer(2.0, 1);
        assert_eq!(l.as_slice()[0].1, 0);
        assert_eq!(l.as_slice()[1], (2.0, 1));
        assert!(!l.offer(f32::NAN, 2), "a NaN never enters a full list");
        assert!(l.offer(1.0, 3));
        let mut z = LowestK::<f32, 0>::new(0.0);
        assert!(!z.offer(1.0, 0));
        assert!(z.as_slice().is_empty());
    }
}

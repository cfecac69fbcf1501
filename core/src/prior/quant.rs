//! Weight matrices read in place from a model blob: `f32` or `int8` with one `f32` scale per
//! output channel, and the dot-product kernels of both.
//!
//! Weights are never copied: a `Linear` is a view into the blob bytes (which may sit in the
//! flash of a microcontroller). `f32` values are decoded from little-endian bytes in the hot
//! loop (an unaligned load on x86_64 and on Cortex-M7), so the blob needs no alignment.
//!
//! Every kernel sums in one fixed order (four interleaved partial sums, then a fixed tree),
//! with separate multiplies and adds (no fused multiply-add), so the same input gives the same
//! bits on every target.

/// Quantizes one output channel (row) of a weight matrix symmetrically to `int8`.
///
/// `scale = max|w| / 127`, `q = round(w / scale)` clamped to ±127; an all-zero row gets
/// scale 0 and zero codes. Returns the scale; `w ≈ scale · q`. Host export uses this, so the
/// shipped blobs and any on-target quantization agree bit for bit.
pub fn quantize_row(w: &[f32], q: &mut [i8]) -> f32 {
    let mut m = 0.0f32;
    for &x in w {
        let a = libm::fabsf(x);
        if a > m {
            m = a;
        }
    }
    if m == 0.0 || !m.is_finite() {
        q.iter_mut().for_each(|v| *v = 0);
        return 0.0;
    }
    let scale = m / 127.0;
    for (qi, &x) in q.iter_mut().zip(w) {
        let r = libm::roundf(x / scale);
        *qi = r.clamp(-127.0, 127.0) as i8;
    }
    scale
}

#[inline(always)]
pub(crate) fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]])
}

/// Partial sums per dot product (one SSE register; the sum order is part of the format's
/// numerics, identical on every target).
const LANES: usize = 4;

#[inline(always)]
fn mul_add4(acc: [f32; LANES], w: [f32; LANES], x: &[f32]) -> [f32; LANES] {
    let x: [f32; LANES] = [x[0], x[1], x[2], x[3]];
    [acc[0] + w[0] * x[0], acc[1] + w[1] * x[1], acc[2] + w[2] * x[2], acc[3] + w[3] * x[3]]
}

#[inline(always)]
fn reduce(a: [f32; LANES]) -> f32 {
    (a[0] + a[2]) + (a[1] + a[3])
}

/// `Σ w_i x_i` with `w` as little-endian `f32` bytes (`w.len() ≥ 4·x.len()`).
#[inline]
pub(crate) fn dot_f32(w: &[u8], x: &[f32]) -> f32 {
    dot_f32_g::<1>(w, [x])[0]
}

/// `G` dot products of one weight row with `G` inputs of equal length, loading each weight
/// once. Each result has exactly the bits of [`dot_f32`] on that input alone.
#[inline(always)]
pub(crate) fn dot_f32_g<const G: usize>(w: &[u8], xs: [&[f32]; G]) -> [f32; G] {
    let n = xs[0].len();
    let w = &w[..4 * n];
    let xs: [&[f32]; G] = core::array::from_fn(|s| &xs[s][..n]);
    let mut acc = [[0.0f32; LANES]; G];
    let full = n / LANES;
    for c in 0..full {
        let wb = &w[4 * LANES * c..4 * LANES * (c + 1)];
        let wv: [f32; LANES] = [f32_at(wb, 0), f32_at(wb, 1), f32_at(wb, 2), f32_at(wb, 3)];
        for s in 0..G {
            acc[s] = mul_add4(acc[s], wv, &xs[s][LANES * c..LANES * (c + 1)]);
        }
    }
    for j in 0..n - LANES * full {
        let wv = f32_at(w, LANES * full + j);
        for s in 0..G {
            acc[s][j] += wv * xs[s][LANES * full + j];
        }
    }
    core::array::from_fn(|s| reduce(acc[s]))
}

/// `Σ q_i x_i` with `q` as `int8` codes (`q.len() ≥ x.len()`); the caller multiplies by the scale.
#[inline]
pub(crate) fn dot_i8(q: &[u8], x: &[f32]) -> f32 {
    dot_i8_g::<1>(q, [x])[0]
}

/// `G` int8 dot products sharing one row of codes (bits as [`dot_i8`] on each input alone).
#[inline(always)]
pub(crate) fn dot_i8_g<const G: usize>(q: &[u8], xs: [&[f32]; G]) -> [f32; G] {
    let n = xs[0].len();
    let q = &q[..n];
    let xs: [&[f32]; G] = core::array::from_fn(|s| &xs[s][..n]);
    let mut acc = [[0.0f32; LANES]; G];
    let full = n / LANES;
    for c in 0..full {
        let qb = &q[LANES * c..LANES * (c + 1)];
        let wv: [f32; LANES] = [(qb[0] as i8) as f32, (qb[1] as i8) as f32, (qb[2] as i8) as f32, (qb[3] as i8) as f32];
        for s in 0..G {
            acc[s] = mul_add4(acc[s], wv, &xs[s][LANES * c..LANES * (c + 1)]);
        }
    }
    for j in 0..n - LANES * full {
        let wv = (q[LANES * full + j] as i8) as f32;
        for s in 0..G {
            acc[s][j] += wv * xs[s][LANES * full + j];
        }
    }
    core::array::from_fn(|s| reduce(acc[s]))
}

/// The stored form of a weight matrix.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Weights<'a> {
    /// `rows·cols` little-endian `f32`, row-major.
    F32(&'a [u8]),
    /// `rows` little-endian `f32` scales and `rows·cols` `int8` codes, row-major.
    I8 { scales: &'a [u8], codes: &'a [u8] },
}

/// A read-only view of an `f32` vector in the blob (biases, norm parameters).
#[derive(Debug, Clone, Copy)]
pub(crate) struct F32s<'a>(pub(crate) &'a [u8]);

impl F32s<'_> {
    #[inline(always)]
    pub(crate) fn get(&self, i: usize) -> f32 {
        f32_at(self.0, i)
    }
}

/// A weight matrix `rows × cols` (out × in, row-major, as PyTorch and candle store it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Matrix<'a> {
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) w: Weights<'a>,
}

impl Matrix<'_> {
    /// `Σ_{i < x.len()} W[r, c0 + i] · x[i]`: a dot product with part of row `r`.
    /// Requires `r < rows` and `c0 + x.len() ≤ cols` (checked by the callers' shape logic).
    #[inline]
    pub(crate) fn row_dot(&self, r: usize, c0: usize, x: &[f32]) -> f32 {
        let at = r * self.cols + c0;
        match self.w {
            Weights::F32(b) => dot_f32(&b[4 * at..], x),
            Weights::I8 { scales, codes } => dot_i8(&codes[at..], x) * f32_at(scales, r),
        }
    }

    /// Element `W[r, c]`.
    #[inline]
    pub(crate) fn at(&self, r: usize, c: usize) -> f32 {
        let at = r * self.cols + c;
        match self.w {
            Weights::F32(b) => f32_at(b, at),
            Weights::I8 { scales, codes } => (codes[at] as i8) as f32 * f32_at(scales, r),
        }
    }

    /// `y[r] = Σ_c W[r, c] x[c] (+ b[r])` for `r < y.len()` (y may cover only the first rows).
    #[inline]
    pub(crate) fn matvec(&self, x: &[f32], b: Option<F32s<'_>>, y: &mut [f32]) {
        debug_assert!(x.len() == self.cols && y.len() <= self.rows);
        match b {
            Some(b) => {
                for (r, yr) in y.iter_mut().enumerate() {
                    *yr = self.row_dot(r, 0, x) + b.get(r);
                }
            }
            None => {
                for (r, yr) in y.iter_mut().enumerate() {
                    *yr = self.row_dot(r, 0, x);
                }
            }
        }
    }
}

/// A linear layer `y = W x + b`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Linear<'a> {
    pub(crate) w: Matrix<'a>,
    pub(crate) b: F32s<'a>,
}

impl Linear<'_> {
    /// `y = W x + b`, `x.len() == cols`, `y.len() == rows`.
    #[inline]
    pub(crate) fn forward(&self, x: &[f32], y: &mut [f32]) {
        self.w.matvec(x, Some(self.b), y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_round_trip_is_within_half_a_step() {
        let w = [0.5f32, -1.0, 0.25, 0.0, 0.999, -0.3];
        let mut q = [0i8; 6];
        let s = quantize_row(&w, &mut q);
        assert_eq!(q[1], -127);
        for (x, &c) in w.iter().zip(&q) {
            assert!((x - s * c as f32).abs() <= 0.5 * s + 1e-7);
        }
        let mut z = [1i8; 3];
        assert_eq!(quantize_row(&[0.0; 3], &mut z), 0.0);
        assert_eq!(z, [0; 3]);
    }

    #[test]
    fn dots_match_naive() {
        let x: [f32; 19] = core::array::from_fn(|i| (i as f32 * 0.37).sin());
        let w: [f32; 19] = core::array::from_fn(|i| (i as f32 * 0.11).cos());
        let mut wb = [0u8; 76];
        for (c, v) in wb.chunks_exact_mut(4).zip(&w) {
            c.copy_from_slice(&v.to_le_bytes());
        }
        let naive: f32 = w.iter().zip(&x).map(|(a, b)| a * b).sum();
        assert!((dot_f32(&wb, &x) - naive).abs() < 1e-5);
        let q: [u8; 19] = core::array::from_fn(|i| (i as i8 - 9) as u8);
        let naive: f32 = q.iter().zip(&x).map(|(a, b)| (*a as i8) as f32 * b).sum();
        assert!((dot_i8(&q, &x) - naive).abs() < 1e-4);
    }
}

//! Weight matrices read in place from a model blob: `f32` or `int8` with one `f32` scale per
//! output channel, and the dot-product kernels of both.
//!
//! Weights are never copied: a [`Linear`] is a view into the blob bytes (which may sit in the
//! flash of a microcontroller). `f32` values are decoded from little-endian bytes in the hot
//! loop (an unaligned load on x86_64 and on Cortex-M7), so the blob needs no alignment.
//!
//! Every kernel sums in one fixed order (eight interleaved partial sums, then a fixed tree),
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
fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]])
}

#[inline(always)]
fn reduce8(a: [f32; 8]) -> f32 {
    ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]))
}

/// `Σ w_i x_i` with `w` as little-endian `f32` bytes (`w.len() ≥ 4·x.len()`).
#[inline]
pub(crate) fn dot_f32(w: &[u8], x: &[f32]) -> f32 {
    let n = x.len();
    let w = &w[..4 * n];
    let mut acc = [0.0f32; 8];
    let wc = w.chunks_exact(32);
    let xc = x.chunks_exact(8);
    let (wr, xr) = (wc.remainder(), xc.remainder());
    for (wb, xb) in wc.zip(xc) {
        for j in 0..8 {
            acc[j] += f32_at(wb, j) * xb[j];
        }
    }
    for (j, &xv) in xr.iter().enumerate() {
        acc[j] += f32_at(wr, j) * xv;
    }
    reduce8(acc)
}

/// `Σ q_i x_i` with `q` as `int8` codes (`q.len() ≥ x.len()`); the caller multiplies by the scale.
#[inline]
pub(crate) fn dot_i8(q: &[u8], x: &[f32]) -> f32 {
    let n = x.len();
    let q = &q[..n];
    let mut acc = [0.0f32; 8];
    let qc = q.chunks_exact(8);
    let xc = x.chunks_exact(8);
    let (qr, xr) = (qc.remainder(), xc.remainder());
    for (qb, xb) in qc.zip(xc) {
        for j in 0..8 {
            acc[j] += (qb[j] as i8) as f32 * xb[j];
        }
    }
    for (j, &xv) in xr.iter().enumerate() {
        acc[j] += (qr[j] as i8) as f32 * xv;
    }
    reduce8(acc)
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

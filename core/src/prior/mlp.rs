//! The MLP velocity field (see the [module docs](super) for the architecture).

use super::blob::{self, Cursor, Header, MlpHparams};
use super::diffusion::Objective;
use super::intdot;
use super::quant::{Linear, Matrix, Weights};
use super::{MAX_LAYERS, VelocityField, check_args, time_features};
use crate::{BlobError, Error, Vec2};

#[derive(Debug, Clone, Copy)]
struct Layer<'a> {
    lin: Linear<'a>,
    cond: Matrix<'a>,
    gain: Matrix<'a>,
}

/// The MLP velocity field, reading its weights in place from a blob.
#[derive(Debug, Clone)]
pub struct Mlp<'a> {
    hp: MlpHparams,
    objective: Objective,
    layers: heapless::Vec<Layer<'a>, MAX_LAYERS>,
    out: Linear<'a>,
    skip: Linear<'a>,
    int8: bool,
}

impl<'a> Mlp<'a> {
    /// Parses an MLP blob (see [`blob`](super::blob)); any other blob gives the [`BlobError`] that says why.
    pub fn from_blob(bytes: &'a [u8]) -> Result<Self, BlobError> {
        let h = blob::parse_header(bytes)?;
        if h.arch != blob::ARCH_MLP {
            return Err(BlobError::Architecture);
        }
        Self::from_header(&h)
    }

    pub(crate) fn from_header(h: &Header<'a>) -> Result<Self, BlobError> {
        let mut buf = [0u32; blob::MLP_MAX_HPARAMS];
        let n = h.n_hparams();
        if !(blob::MLP_HPARAMS..=blob::MLP_MAX_HPARAMS).contains(&n) {
            return Err(BlobError::Hyperparameters);
        }
        for (i, v) in buf[..n].iter_mut().enumerate() {
            *v = h.hp(i);
        }
        let hp = &buf[..n];
        let p = blob::check_mlp(hp)?;
        let objective = blob::mlp_objective(hp)?;
        if h.n_tensors != blob::tensor_count(blob::ARCH_MLP, hp)? {
            return Err(BlobError::TensorCount);
        }
        let mut c = Cursor::new(h);
        let e = 2 * p.n_freq + 1;
        let mut layers = heapless::Vec::new();
        for i in 0..p.layers {
            let cin = if i == 0 { 2 * p.max_len + 2 } else { p.hidden };
            let lin = c.linear(p.hidden, cin)?;
            let cond = c.matrix(p.hidden, e)?;
            let gain = c.matrix(p.hidden, e)?;
            layers.push(Layer { lin, cond, gain }).map_err(|_| BlobError::Capacity)?;
        }
        let out = c.linear(2 * p.max_len, p.hidden)?;
        let skip = c.linear(2 * p.max_len, e)?;
        c.finish(h.n_tensors)?;
        Ok(Self { hp: p, objective, layers, out, skip, int8: h.format == blob::FORMAT_INT8 })
    }

    /// The hyper-parameters.
    pub fn hparams(&self) -> MlpHparams {
        self.hp
    }

    /// What the output means: a flow velocity, a flow end point or a diffusion model's x0
    /// prediction (declared by the blob's hyper-parameters).
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// `true` for int8 weights.
    pub fn is_int8(&self) -> bool {
        self.int8
    }

    /// Parameters (weights and biases).
    pub fn param_count(&self) -> usize {
        let p = &self.hp;
        let e = 2 * p.n_freq + 1;
        let first = p.hidden * (2 * p.max_len + 2 + 1 + 2 * e);
        let rest = (p.layers - 1) * p.hidden * (p.hidden + 1 + 2 * e);
        first + rest + 2 * p.max_len * (p.hidden + 1) + 2 * p.max_len * (e + 1)
    }

    /// Multiply-adds per sequence of length `len` (the per-batch conditioning work excluded).
    pub fn macs(&self, len: usize) -> usize {
        let p = &self.hp;
        p.hidden * 2 * len + (p.layers - 1) * p.hidden * p.hidden + 2 * len * p.hidden + p.layers * p.hidden + 2 * len
    }

    fn cond_len(&self) -> usize {
        2 * self.hp.n_freq + 1
    }
}

/// Samples evaluated together: each weight is loaded once per group and multiplies the
/// group's inputs as one vector (inputs and activations are stored sample-interleaved,
/// `x[i·G + s]`). 16 with AVX-512 (one 512-bit register of `f32`) and with AVX (two 256-bit
/// registers: 8 independent sums per block of rows instead of 4, which leaves the adders
/// less idle), 8 elsewhere (the Cortex-M7's buffers); a sample's result is the same bits for
/// any group.
pub(crate) const GROUP: usize = if cfg!(any(target_feature = "avx512f", target_feature = "avx")) { 16 } else { 8 };

/// The wider group an AVX-512 build evaluates when the caller's scratch has room for it
/// ([`MlpHparams::scratch_len_grouped`](super::blob::MlpHparams::scratch_len_grouped) at
/// this group; the paper-size planners' scratch does, the microcontroller size's desktop
/// scratch is sized for [`GROUP`]): 32 samples, two 512-bit registers per row in
/// [`avx512::rows_by_4`], 1.4× the field's speed of 16. [`GROUP`] elsewhere.
pub(crate) const WIDE_GROUP: usize = if cfg!(target_feature = "avx512f") { 32 } else { GROUP };

/// Rows computed together (independent accumulators).
const ROWS: usize = 4;

/// Working buffers of one call.
struct Bufs<'s> {
    cb: &'s [f32],
    gn: &'s [f32],
    sk: &'s [f32],
    x: &'s mut [f32],
    ha: &'s mut [f32],
    hb: &'s mut [f32],
    y: &'s mut [f32],
    q: &'s mut [f32],
}

/// `out[r·G + s] = Σ_{i<cols} W[r,i]·x_s[i]` for every row `r < rows`, `x` and `out`
/// sample-interleaved (the caller's epilogue then runs over whole rows, in place: as a
/// callback per row LLVM did not inline it, and the calls took about a fifth of the field's
/// time on an AVX-512 desktop).
///
/// `f32` weights: the sum of every (row, sample) runs over `i` in order from 0.0, whatever
/// `G` and however rows are blocked. `int8` weights: exact integer sums over `i16`-quantized
/// inputs ([`intdot`]), `q` being the packed inputs' scratch. Either way a sample gets the
/// same bits alone or in a group.
#[inline(always)]
fn matvec_g<const G: usize>(m: &Matrix<'_>, rows: usize, cols: usize, x: &[f32], q: &mut [f32], out: &mut [f32]) {
    let x = &x[..cols * G];
    let out = &mut out[..rows * G];
    let b = match m.w {
        Weights::F32(b) => b,
        Weights::I8 { scales, codes } => {
            return intdot::matvec_i8::<G>(codes, scales, m.cols, rows, cols, x, q, |r, d| {
                out[r * G..(r + 1) * G].copy_from_slice(d);
            });
        }
    };
    let mut r = 0;
    #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
    if G == 32 {
        // The same sums, in the same order, two registers per row.
        r = avx512::rows_by_4(b, m.cols, rows, cols, x, out);
    }
    while r < rows {
        let nr = if r + ROWS <= rows { ROWS } else { 1 };
        let mut acc = [[0.0f32; G]; ROWS];
        if nr == ROWS {
            let [w0, w1, w2, w3]: [&[u8]; ROWS] =
                core::array::from_fn(|k| &b[4 * (r + k) * m.cols..4 * ((r + k) * m.cols + cols)]);
            let ws = w0.chunks_exact(4).zip(w1.chunks_exact(4)).zip(w2.chunks_exact(4)).zip(w3.chunks_exact(4));
            for (xv, (((c0, c1), c2), c3)) in x.chunks_exact(G).zip(ws) {
                let wk = [le_f32(c0), le_f32(c1), le_f32(c2), le_f32(c3)];
                for k in 0..ROWS {
                    for s in 0..G {
                        acc[k][s] += wk[k] * xv[s];
                    }
                }
            }
        } else {
            let w = &b[4 * r * m.cols..4 * (r * m.cols + cols)];
            for (xv, c) in x.chunks_exact(G).zip(w.chunks_exact(4)) {
                let wk = le_f32(c);
                for s in 0..G {
                    acc[0][s] += wk * xv[s];
                }
            }
        }
        for (k, a) in acc.iter().enumerate().take(nr) {
            out[(r + k) * G..(r + k + 1) * G].copy_from_slice(a);
        }
        r += nr;
    }
}

/// The `f32` kernel of a [`WIDE_GROUP`] of 32 samples where the build has AVX-512: 4 rows at
/// a time, each row's 32 sums two `__m512` (8 independent chains, and each weight loaded once
/// for 32 samples). LLVM does not keep the portable loop's 4 × 32 accumulators in registers
/// by itself: written that way it runs 8–10× slower. Each sum starts at +0.0 and adds `w·x`
/// over the columns in order, one correctly rounded multiply and one add (never fused): the
/// bits of the portable loop.
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
#[allow(unsafe_code)]
mod avx512 {
    use core::arch::x86_64::{
        _mm512_add_ps, _mm512_loadu_ps, _mm512_mul_ps, _mm512_set1_ps, _mm512_setzero_ps, _mm512_storeu_ps,
    };

    const ROWS: usize = 4;

    /// `out[32·r + s]` = the sums of row `r` for the rows `0..rows` in whole blocks of 4;
    /// returns how many rows it did (the caller does the rest). `b` holds the weights as
    /// little-endian `f32`, row `r` at `4·r·stride`; `x` the group's inputs,
    /// sample-interleaved (`x[32·i + s]`).
    #[inline(always)]
    pub fn rows_by_4(b: &[u8], stride: usize, rows: usize, cols: usize, x: &[f32], out: &mut [f32]) -> usize {
        let x = &x[..cols * 32];
        let out = &mut out[..rows * 32];
        let mut r = 0;
        while r + ROWS <= rows {
            let w: [&[u8]; ROWS] = core::array::from_fn(|k| &b[4 * (r + k) * stride..4 * ((r + k) * stride + cols)]);
            let o = &mut out[r * 32..(r + ROWS) * 32];
            // SAFETY: the build enables AVX-512F (this module's cfg), so the CPU has the
            // instructions. Column `i < cols` reads `x[32·i..32·i + 32]` (`x` is `32·cols`
            // long) and bytes `4·i..4·i + 4` of each row slice (`4·cols` long); the stores
            // write `o[32·k..32·k + 32]` for `k < 4` (`o` is `128` long). Unaligned accesses
            // are allowed.
            unsafe {
                let mut lo = [_mm512_setzero_ps(); ROWS];
                let mut hi = [_mm512_setzero_ps(); ROWS];
                for i in 0..cols {
                    let xl = _mm512_loadu_ps(x.as_ptr().add(32 * i));
                    let xh = _mm512_loadu_ps(x.as_ptr().add(32 * i + 16));
                    for k in 0..ROWS {
                        let wk = _mm512_set1_ps(f32::from_le_bytes(w[k].as_ptr().add(4 * i).cast::<[u8; 4]>().read()));
                        lo[k] = _mm512_add_ps(lo[k], _mm512_mul_ps(wk, xl));
                        hi[k] = _mm512_add_ps(hi[k], _mm512_mul_ps(wk, xh));
                    }
                }
                for k in 0..ROWS {
                    _mm512_storeu_ps(o.as_mut_ptr().add(32 * k), lo[k]);
                    _mm512_storeu_ps(o.as_mut_ptr().add(32 * k + 16), hi[k]);
                }
            }
            r += ROWS;
        }
        r
    }
}

/// A little-endian `f32` from a 4-byte chunk (one unaligned load).
#[inline(always)]
fn le_f32(c: &[u8]) -> f32 {
    f32::from_le_bytes([c[0], c[1], c[2], c[3]])
}

impl Mlp<'_> {
    /// Evaluates the whole groups of `G` samples at the front of `z` into `out` and returns
    /// the samples left (fewer than `G`) and their part of `out`.
    #[inline(always)]
    fn whole_groups<'z, 'o, const G: usize>(
        &self,
        len: usize,
        z: &'z [Vec2],
        out: &'o mut [Vec2],
        bufs: &mut Bufs<'_>,
    ) -> (&'z [Vec2], &'o mut [Vec2]) {
        let n = z.len() / (G * len) * G * len;
        let (zg, zr) = z.split_at(n);
        let (og, or) = out.split_at_mut(n);
        for (zs, os) in zg.chunks_exact(G * len).zip(og.chunks_exact_mut(G * len)) {
            self.forward_group::<G>(len, zs, os, bufs);
        }
        (zr, or)
    }

    /// Evaluates `G` samples (`zs`: G·len); per sample the result is bit-identical for any `G`.
    #[inline(always)]
    fn forward_group<const G: usize>(&self, len: usize, zs: &[Vec2], os: &mut [Vec2], b: &mut Bufs<'_>) {
        let hd = self.hp.hidden;
        let l2 = 2 * len;
        for (s, z) in zs.chunks_exact(len).enumerate().take(G) {
            for (t, v) in z.iter().enumerate() {
                b.x[(2 * t) * G + s] = v.x;
                b.x[(2 * t + 1) * G + s] = v.y;
            }
        }
        let first = &self.layers[0];
        let (cb, gn) = (b.cb, b.gn);
        let ha = &mut *b.ha;
        matvec_g::<G>(&first.lin.w, hd, l2, b.x, b.q, ha);
        hidden_epilogue::<G>(&mut ha[..hd * G], &cb[..hd], &gn[..hd]);
        let mut in_a = true;
        for (i, layer) in self.layers.iter().enumerate().skip(1) {
            let (src, dst) = if in_a { (&*b.ha, &mut *b.hb) } else { (&*b.hb, &mut *b.ha) };
            let q = &mut *b.q;
            let (cbi, gni) = (&cb[i * hd..(i + 1) * hd], &gn[i * hd..(i + 1) * hd]);
            matvec_g::<G>(&layer.lin.w, hd, hd, src, q, dst);
            hidden_epilogue::<G>(&mut dst[..hd * G], cbi, gni);
            in_a = !in_a;
        }
        let h = if in_a { &*b.ha } else { &*b.hb };
        let (y, x, sk, q) = (&mut *b.y, &*b.x, b.sk, &mut *b.q);
        let ob = self.out.b;
        matvec_g::<G>(&self.out.w, l2, hd, h, q, y);
        for (r, (yr, xr)) in y.chunks_exact_mut(G).zip(x.chunks_exact(G)).take(l2).enumerate() {
            let (o, k) = (ob.get(r), sk[r]);
            for (v, xv) in yr.iter_mut().zip(xr) {
                *v = *v + o + k * xv;
            }
        }
        for (s, o) in os.chunks_exact_mut(len).enumerate().take(G) {
            for (t, v) in o.iter_mut().enumerate() {
                *v = Vec2::new(y[(2 * t) * G + s], y[(2 * t + 1) * G + s]);
            }
        }
    }
}

/// A hidden layer's epilogue over its rows' sums in place: `relu((c_r + d)·g_r)`.
#[inline(always)]
fn hidden_epilogue<const G: usize>(rows: &mut [f32], cb: &[f32], gn: &[f32]) {
    for (row, (&c, &g)) in rows.chunks_exact_mut(G).zip(cb.iter().zip(gn)) {
        for v in row.iter_mut() {
            *v = relu((c + *v) * g);
        }
    }
}

#[inline]
fn relu(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

impl VelocityField for Mlp<'_> {
    fn objective(&self) -> Objective {
        self.objective
    }
    fn max_len(&self) -> usize {
        self.hp.max_len
    }

    fn scratch_len(&self, len: usize) -> usize {
        self.hp.scratch_len(len)
    }

    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        let p = self.hp;
        let scratch_len = scratch.len();
        let batch = check_args(z, len, p.max_len, goal, tau, out, scratch_len, self.scratch_len(len))?;
        let (hd, nl) = (p.hidden, p.layers);
        let (cb, rest) = scratch.split_at_mut(nl * hd);
        let (gn, rest) = rest.split_at_mut(nl * hd);
        let (e, rest) = rest.split_at_mut(self.cond_len());
        let (sk, rest) = rest.split_at_mut(2 * len);
        // The wider group where the scratch has room for its buffers (the same bits).
        let g = if WIDE_GROUP > GROUP && scratch_len >= p.scratch_len_grouped(len, WIDE_GROUP) {
            WIDE_GROUP
        } else {
            GROUP
        };
        let (x, rest) = rest.split_at_mut(g * 2 * len);
        let (ha, rest) = rest.split_at_mut(g * hd);
        let (hb, rest) = rest.split_at_mut(g * hd);
        let (y, rest) = rest.split_at_mut(g * 2 * len);
        let q = &mut rest[..g * intdot::packed_words((2 * len).max(hd))];

        // Once per batch: conditioning features and every layer's effective bias.
        let nf2 = 2 * p.n_freq;
        time_features(tau, &mut e[..nf2]);
        e[nf2] = len as f32 / p.max_len as f32;
        let gcol = 2 * p.max_len;
        for (i, layer) in self.layers.iter().enumerate() {
            let cbi = &mut cb[i * hd..(i + 1) * hd];
            for (r, v) in cbi.iter_mut().enumerate() {
                let mut s = layer.lin.b.get(r) + layer.cond.row_dot(r, 0, e);
                if i == 0 {
                    s += layer.lin.w.at(r, gcol) * goal.x + layer.lin.w.at(r, gcol + 1) * goal.y;
                }
                *v = s;
            }
            for (r, v) in gn[i * hd..(i + 1) * hd].iter_mut().enumerate() {
                *v = 1.0 + layer.gain.row_dot(r, 0, e);
            }
        }
        self.skip.w.matvec(e, Some(self.skip.b), sk);

        let mut bufs = Bufs { cb, gn, sk, x, ha, hb, y, q };
        let n = batch * len;
        let (z, out) = (&z[..n], &mut out[..n]);
        // Whole groups (the wide ones first where there is room for them), then (where a
        // group is wider than 8) groups of 8, then single samples: a single sample runs at a
        // fraction of a group's speed, and 200 samples leave 8 after groups of 16.
        let (z, out) = if g > GROUP { self.whole_groups::<WIDE_GROUP>(len, z, out, &mut bufs) } else { (z, out) };
        let (z, out) = self.whole_groups::<GROUP>(len, z, out, &mut bufs);
        let (z, out) = if GROUP > 8 { self.whole_groups::<8>(len, z, out, &mut bufs) } else { (z, out) };
        self.whole_groups::<1>(len, z, out, &mut bufs);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `f32` kernel gives every (row, sample) the bits of a plain in-order sum from 0.0,
    /// for row counts that use whole blocks of `ROWS` rows, single rows and both, and for part
    /// of a row (`cols` < the matrix's columns).
    #[test]
    fn f32_matvec_sums_each_row_in_column_order_whatever_the_blocking() {
        // Groups of 8 and 16 (the portable loop) and 32 (AVX-512's own kernel where built).
        check_matvec::<8>();
        check_matvec::<16>();
        check_matvec::<32>();
    }

    fn check_matvec<const G: usize>() {
        let mut seed = 0x9e37_79b9_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed as f32 / u32::MAX as f32 - 0.5) * 3.0
        };
        const MAX_ROWS: usize = 23;
        let (stride, cols) = (11, 9);
        let w: [f32; MAX_ROWS * 11] = core::array::from_fn(|_| next());
        let mut bytes = [0u8; 4 * MAX_ROWS * 11];
        for (c, v) in bytes.chunks_exact_mut(4).zip(&w) {
            c.copy_from_slice(&v.to_le_bytes());
        }
        let mut x = [0.0f32; 9 * 32];
        x.iter_mut().for_each(|v| *v = next());
        let x = &x[..9 * G];
        for rows in [1, 3, 4, 5, 8, 13, 16, MAX_ROWS] {
            let m = Matrix { rows, cols: stride, w: Weights::F32(&bytes[..4 * rows * stride]) };
            let mut out = [f32::NAN; MAX_ROWS * 32];
            matvec_g::<G>(&m, rows, cols, x, &mut [], &mut out);
            for r in 0..rows {
                for s in 0..G {
                    let want = (0..cols).fold(0.0f32, |a, i| a + w[r * stride + i] * x[i * G + s]);
                    assert_eq!(out[r * G + s].to_bits(), want.to_bits(), "G {G}, rows {rows}, row {r}, sample {s}");
                }
            }
            assert!(out[rows * G..].iter().all(|v| v.is_nan()), "G {G}: nothing past row {rows} written");
        }
    }
}

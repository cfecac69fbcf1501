//! Integer matrix-vector products for `int8` weights: `i16` activations, `i32` sums.
//!
//! The MLP's `int8` layers do not convert weights to `f32`. Each layer input (one vector per
//! sample) is quantized to `i16` with its own scale, `s = max|x| / 32767` and
//! `q = round(x / s)` (to nearest, ties to even), and every output is
//! `(Σ_i w_i·q_i as f32 · scale_w) · s` with an exact `i32` sum. Integer sums are exact in any
//! order, so the host's vector code and the Cortex-M7's `SMLAD` give the same bits, and the
//! only rounding is the quantization and the final two multiplies. The relative error of the
//! activation quantization is below 2⁻¹⁵ of the vector's largest entry, far below the `int8`
//! weights' own (2⁻⁸ of the row's largest weight).
//!
//! ## Packed layout
//! A quantized vector of `n` entries is stored as `2·⌈n/4⌉` 32-bit words, zero-padded: for each
//! group of four entries `q[4k..4k+4]`, word `2k` holds `(q[4k], q[4k+2])` and word `2k+1`
//! holds `(q[4k+1], q[4k+3])`, low half first. Four `int8` weights read as one little-endian
//! word `w` then split by `SXTB16` into `(w[4k], w[4k+2])` and (rotated by 8 bits)
//! `(w[4k+1], w[4k+3])`, and two `SMLAD`s add the four products: one instruction per two
//! multiply-adds on an ARMv7E-M core. The words live in the caller's `f32` scratch as raw
//! bits (`f32::from_bits`/`to_bits`, never used as numbers), interleaved by sample so that one
//! pointer walks every sample's words of a pass.
//!
//! `i32` sums cannot overflow: `|w| ≤ 127`, `|q| ≤ 32767`, so a sum of up to 2¹⁶ products
//! stays below 2³¹ (the MLP's rows have at most `2·max_len` or `hidden` entries).

use super::quant::f32_at;

/// Largest quantized activation.
const QMAX: f32 = 32767.0;

/// Packed 32-bit words of one quantized vector of `n` entries.
pub(crate) const fn packed_words(n: usize) -> usize {
    2 * n.div_ceil(4)
}

/// Quantizes `G` sample-interleaved vectors (`x[i·G + s]`, `i < n`) into packed words, also
/// interleaved by sample: quad `k` of sample `s` at words `2(k·G + s)` and `2(k·G + s) + 1`
/// (`G·packed_words(n)` words in all). Returns each sample's scale: 0 for an all-zero
/// vector, NaN when the vector holds a non-finite entry (so that the layer's outputs are NaN
/// too, as in `f32`).
#[inline(always)]
pub(crate) fn quantize_packed<const G: usize>(x: &[f32], n: usize, q: &mut [f32]) -> [f32; G] {
    let quads = n.div_ceil(4);
    let x = &x[..n * G];
    let q = &mut q[..2 * quads * G];
    let mut scales = [0.0f32; G];
    for (s, scale) in scales.iter_mut().enumerate() {
        let mut m = 0.0f32;
        let mut finite = true;
        for i in 0..n {
            let v = x[i * G + s];
            finite &= v.is_finite();
            let a = libm::fabsf(v);
            if a > m {
                m = a;
            }
        }
        if !finite || m == 0.0 {
            *scale = if finite { 0.0 } else { f32::NAN };
            for k in 0..quads {
                q[2 * (k * G + s)] = 0.0;
                q[2 * (k * G + s) + 1] = 0.0;
            }
            continue;
        }
        let inv = QMAX / m;
        *scale = m / QMAX;
        // |x·inv| ≤ 32767 (+ rounding), so the nearest integer (ties to even, by adding and
        // subtracting 1.5·2²³) is a code within ±32767.
        const ROUND: f32 = 12_582_912.0;
        let code = |v: f32| -> u32 { (((v * inv + ROUND) - ROUND) as i32 as u32) & 0xffff };
        let full = n / 4;
        for k in 0..full {
            let (i, at) = (4 * k, 2 * (k * G + s));
            let c: [u32; 4] = core::array::from_fn(|j| code(x[(i + j) * G + s]));
            q[at] = f32::from_bits(c[0] | (c[2] << 16));
            q[at + 1] = f32::from_bits(c[1] | (c[3] << 16));
        }
        if quads > full {
            let c: [u32; 4] =
                core::array::from_fn(|j| if 4 * full + j < n { code(x[(4 * full + j) * G + s]) } else { 0 });
            let at = 2 * (full * G + s);
            q[at] = f32::from_bits(c[0] | (c[2] << 16));
            q[at + 1] = f32::from_bits(c[1] | (c[3] << 16));
        }
    }
    scales
}

#[cfg(target_arch = "arm")]
#[allow(unsafe_code)]
mod dsp {
    //! The ARMv7E-M DSP instructions (Cortex-M4/M7/M33 with the DSP extension): three
    //! one-instruction `asm!` blocks on registers only, and the inner loop of a pass, which
    //! reads the ranges it checks first. None touches the stack or has a side effect but the
    //! sticky Q flag (which nothing reads).

    /// `acc + a.lo·b.lo + a.hi·b.hi` on signed 16-bit halves.
    #[inline(always)]
    pub(super) fn smlad(a: u32, b: u32, acc: i32) -> i32 {
        let r: i32;
        // SAFETY: a register-only instruction of the target's base ISA (ARMv7E-M).
        unsafe {
            core::arch::asm!("smlad {r}, {a}, {b}, {c}", r = lateout(reg) r, a = in(reg) a, b = in(reg) b,
                c = in(reg) acc, options(pure, nomem, nostack));
        }
        r
    }

    /// Bytes 0 and 2 of `a`, each sign-extended to a 16-bit half.
    #[inline(always)]
    pub(super) fn sxtb16(a: u32) -> u32 {
        let r: u32;
        // SAFETY: as `smlad`.
        unsafe {
            core::arch::asm!("sxtb16 {r}, {a}", r = lateout(reg) r, a = in(reg) a,
                options(pure, nomem, nostack, preserves_flags));
        }
        r
    }

    /// Bytes 1 and 3 of `a`, each sign-extended to a 16-bit half.
    #[inline(always)]
    pub(super) fn sxtb16_ror8(a: u32) -> u32 {
        let r: u32;
        // SAFETY: as `smlad`.
        unsafe {
            core::arch::asm!("sxtb16 {r}, {a}, ror #8", r = lateout(reg) r, a = in(reg) a,
                options(pure, nomem, nostack, preserves_flags));
        }
        r
    }
    /// Adds to `acc[j]` the integer dot products of `quads` quads of codes at `w` (one
    /// little-endian word each, any alignment) with four samples' packed words at `x`
    /// (sample `j` of quad `k` at byte `8(kG + j)`; word-aligned). One loop of 15
    /// instructions per 16 multiply-adds.
    #[inline(always)]
    pub(super) fn dot_quads_x4<const G: usize>(w: &[u8], x: &[f32], quads: usize, acc: &mut [i32; 4]) {
        // What the loop reads: `quads` words of `w`, and `8G·(quads − 1) + 32` bytes of `x`.
        if quads == 0 || w.len() < 4 * quads || 4 * x.len() < 8 * G * (quads - 1) + 32 {
            return;
        }
        let [mut a0, mut a1, mut a2, mut a3] = *acc;
        // SAFETY: the loop reads only the ranges checked above (each pointer advances by one
        // quad per iteration, `quads ≥ 1` iterations), writes no memory and leaves the
        // stack alone; every register it changes is an operand.
        unsafe {
            core::arch::asm!(
                "2:",
                "ldr {we}, [{w}], #4",
                "sxtb16 {wo}, {we}, ror #8",
                "sxtb16 {we}, {we}",
                "ldrd {xa}, {xb}, [{x}]",
                "smlad {a0}, {we}, {xa}, {a0}",
                "smlad {a0}, {wo}, {xb}, {a0}",
                "ldrd {xa}, {xb}, [{x}, #8]",
                "smlad {a1}, {we}, {xa}, {a1}",
                "smlad {a1}, {wo}, {xb}, {a1}",
                "ldrd {xa}, {xb}, [{x}, #16]",
                "smlad {a2}, {we}, {xa}, {a2}",
                "smlad {a2}, {wo}, {xb}, {a2}",
                "ldrd {xa}, {xb}, [{x}, #24]",
                "smlad {a3}, {we}, {xa}, {a3}",
                "smlad {a3}, {wo}, {xb}, {a3}",
                "add {x}, {x}, #{stride}",
                "subs {n}, {n}, #1",
                "bne 2b",
                w = inout(reg) w.as_ptr() => _,
                x = inout(reg) x.as_ptr() => _,
                n = inout(reg) quads => _,
                stride = const 8 * G,
                we = out(reg) _,
                wo = out(reg) _,
                xa = out(reg) _,
                xb = out(reg) _,
                a0 = inout(reg) a0,
                a1 = inout(reg) a1,
                a2 = inout(reg) a2,
                a3 = inout(reg) a3,
                options(readonly, nostack),
            );
        }
        *acc = [a0, a1, a2, a3];
    }
}

#[cfg(not(target_arch = "arm"))]
mod dsp {
    //! The same three operations in portable integer arithmetic (exact, so the same results).

    #[inline(always)]
    fn lo(a: u32) -> i32 {
        i32::from(a as u16 as i16)
    }

    #[inline(always)]
    fn hi(a: u32) -> i32 {
        i32::from((a >> 16) as u16 as i16)
    }

    /// `acc + a.lo·b.lo + a.hi·b.hi` on signed 16-bit halves.
    #[inline(always)]
    pub(super) fn smlad(a: u32, b: u32, acc: i32) -> i32 {
        acc.wrapping_add(lo(a) * lo(b)).wrapping_add(hi(a) * hi(b))
    }

    #[inline(always)]
    fn sx(b: u32) -> u32 {
        u32::from(b as u8 as i8 as i16 as u16)
    }

    /// Bytes 0 and 2 of `a`, each sign-extended to a 16-bit half.
    #[inline(always)]
    pub(super) fn sxtb16(a: u32) -> u32 {
        sx(a) | (sx(a >> 16) << 16)
    }

    /// Bytes 1 and 3 of `a`, each sign-extended to a 16-bit half.
    #[inline(always)]
    pub(super) fn sxtb16_ror8(a: u32) -> u32 {
        sxtb16(a.rotate_right(8))
    }
}

/// Samples one pass over a row of codes multiplies (accumulators in registers: the M7 has
/// 13 general registers, and four sums, two unpacked codes, two activation words and three
/// pointers fit).
const PASS: usize = 4;

/// Integer dot products of one row of codes (`w`, `n` long) with samples `s0 .. s0 + N` of
/// `G` interleaved packed vectors (`x`: quad `k` of sample `s` at words `2(kG + s)`, `+1`).
// Not inlined: as a leaf function it gets every register to itself (inlined into the layer
// loop, LLVM spills the sums to the stack on the M7). A call per row and pass is noise.
#[inline(never)]
fn dot_row<const G: usize, const N: usize>(w: &[u8], x: &[f32], s0: usize) -> [i32; N] {
    use dsp::{smlad, sxtb16, sxtb16_ror8};
    let n = w.len();
    let full = n / 4;
    let quads = n.div_ceil(4);
    let x = &x[..2 * G * quads];
    let mut acc = [0i32; N];
    macro_rules! quad_step {
        ($w:expr, $xq:expr) => {{
            let wq: u32 = $w;
            let (we, wo) = (sxtb16(wq), sxtb16_ror8(wq));
            let xq: &[f32] = $xq;
            for j in 0..N {
                let (xa, xb) = (xq[2 * (s0 + j)].to_bits(), xq[2 * (s0 + j) + 1].to_bits());
                acc[j] = smlad(wo, xb, smlad(we, xa, acc[j]));
            }
        }};
    }
    #[cfg(target_arch = "arm")]
    if N == 4 && full > 0 {
        let mut a4 = [0i32; 4];
        dsp::dot_quads_x4::<G>(w, &x[2 * s0..], full, &mut a4);
        acc.iter_mut().zip(a4).for_each(|(a, b)| *a = b);
    } else {
        for (c, xq) in w.chunks_exact(4).zip(x.chunks_exact(2 * G)) {
            quad_step!(u32::from_le_bytes([c[0], c[1], c[2], c[3]]), xq);
        }
    }
    #[cfg(not(target_arch = "arm"))]
    for (c, xq) in w.chunks_exact(4).zip(x.chunks_exact(2 * G)) {
        quad_step!(u32::from_le_bytes([c[0], c[1], c[2], c[3]]), xq);
    }
    if quads > full {
        quad_step!(tail_quad(&w[4 * full..]), &x[2 * G * full..]);
    }
    acc
}

/// The last 1–3 codes of a row as one little-endian word, zero-padded.
#[inline(always)]
fn tail_quad(w: &[u8]) -> u32 {
    let b = |j: usize| u32::from(w.get(j).copied().unwrap_or(0));
    b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24)
}

/// `f(r, [Σ_{i<cols} W[r,i]·x_s[i]]_s)` for every row `r < rows` of an `int8` matrix
/// (`codes` row-major with `stride` codes per row, `scales` one little-endian `f32` per row),
/// `x` sample-interleaved `f32`; `q` holds at least `G·packed_words(cols)` floats of scratch.
///
/// A sample gets the same bits alone or in a group of any size, and on every target.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn matvec_i8<const G: usize>(
    codes: &[u8],
    scales: &[u8],
    stride: usize,
    rows: usize,
    cols: usize,
    x: &[f32],
    q: &mut [f32],
    mut f: impl FnMut(usize, &[f32; G]),
) {
    let xs = quantize_packed::<G>(x, cols, q);
    let q = &q[..packed_words(cols) * G];
    for r in 0..rows {
        let w = &codes[r * stride..r * stride + cols];
        let mut acc = [0i32; G];
        let mut s = 0;
        while s + PASS <= G {
            acc[s..s + PASS].copy_from_slice(&dot_row::<G, PASS>(w, q, s));
            s += PASS;
        }
        while s < G {
            acc[s] = dot_row::<G, 1>(w, q, s)[0];
            s += 1;
        }
        let sc = f32_at(scales, r);
        let out: [f32; G] = core::array::from_fn(|s| (acc[s] as f32 * sc) * xs[s]);
        f(r, &out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(n: usize, seed: u32) -> [u8; 64] {
        core::array::from_fn(|i| if i < n { ((i as u32 * 37 + seed * 11) % 255) as u8 } else { 0 })
    }

    #[test]
    fn packed_dots_equal_the_naive_integer_sums() {
        for n in [1usize, 3, 4, 6, 13, 16, 31] {
            let w = codes(n, 1);
            let x: [f32; 2 * 31] = core::array::from_fn(|i| ((i as f32) * 0.71).sin() * 3.0);
            let mut q = [0.0f32; 2 * 16];
            let sc = quantize_packed::<2>(&x, n, &mut q);
            let mut got = [[0.0f32; 2]; 1];
            matvec_i8::<2>(&w[..n], &[0, 0, 128, 63], n, 1, n, &x, &mut q, |_, d| got[0] = *d);
            for s in 0..2 {
                let m = (0..n).map(|i| x[i * 2 + s].abs()).fold(0.0f32, f32::max);
                let exact: i32 = (0..n)
                    .map(|i| {
                        let t = x[i * 2 + s] * (QMAX / m);
                        let qi = ((t + 12_582_912.0) - 12_582_912.0) as i32;
                        i32::from(w[i] as i8) * qi
                    })
                    .sum();
                assert_eq!(sc[s], m / QMAX);
                assert_eq!(got[0][s].to_bits(), ((exact as f32 * 1.0) * sc[s]).to_bits(), "n {n} sample {s}");
                let float: f32 = (0..n).map(|i| f32::from(w[i] as i8) * x[i * 2 + s]).sum();
                assert!((got[0][s] - float).abs() <= 1e-3 * (1.0 + float.abs()), "n {n}: {} vs {float}", got[0][s]);
            }
        }
    }

    #[test]
    fn zero_and_non_finite_vectors() {
        let x = [0.0f32, 0.0, 0.0, f32::NAN, 0.0, 1.0];
        let mut q = [1.0f32; 6];
        let sc = quantize_packed::<2>(&x, 3, &mut q);
        assert_eq!(sc[0], 0.0);
        assert!(sc[1].is_nan());
        assert!(q[..4].iter().all(|w| w.to_bits() == 0));
        let mut out = [[1.0f32; 2]; 3];
        matvec_i8::<2>(
            &[1, 2, 3, 4, 5, 6, 7, 8, 9],
            &[0, 0, 128, 63, 0, 0, 128, 63, 0, 0, 128, 63],
            3,
            3,
            3,
            &x,
            &mut q,
            |r, d| out[r] = *d,
        );
        for o in out {
            assert_eq!(o[0], 0.0);
            assert!(o[1].is_nan());
        }
    }

    #[test]
    fn dsp_operations() {
        use dsp::{smlad, sxtb16, sxtb16_ror8};
        let w = u32::from_le_bytes([0x80, 0x7f, 0xff, 0x01]); // -128, 127, -1, 1
        assert_eq!(sxtb16(w), 0xffff_u32 << 16 | 0xff80);
        assert_eq!(sxtb16_ror8(w), 0x0001_u32 << 16 | 0x007f);
        let a = (0xffff_u32 << 16) | 3; // (3, -1)
        let b = (7u32 << 16) | 0x8001; // (-32767, 7)
        assert_eq!(smlad(a, b, 10), 10 + 3 * -32767 + -7);
    }
}

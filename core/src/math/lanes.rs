//! Lane-wise math for batched rollouts: [`LANES`] values at once, bit for bit equal to the
//! scalar `libm` function on each lane.
//!
//! Each function is a branch-free port of the `libm` routine over the part of its domain the
//! rollouts use (every branch is computed and the lane's own one selected), so the compiler
//! can turn the loops over lanes into vector code. A lane outside that domain falls back to
//! the scalar `libm` call. Only IEEE-754 operations with one rounding each appear (no fused
//! multiply-add), so the results are the same on every target.

/// Samples processed together by the batched rollouts and rewards: 16 with AVX-512 (one
/// 512-bit register of `f32`), 8 where the target has other vector registers (x86 SSE2 and
/// AVX2, AArch64 NEON), 1 elsewhere. A Cortex-M has no vector unit, so there lanes would
/// only add work (the exponentials of lanes out of reach) and RAM. The results are the same
/// bits for any value.
pub const LANES: usize = if cfg!(target_feature = "avx512f") {
    16
} else if cfg!(any(target_feature = "sse2", target_feature = "neon")) {
    8
} else {
    1
};

/// `L` `f32` lanes.
pub type Lanes<const L: usize = LANES> = [f32; L];

/// `vector(x)` on every lane, then `scalar(x)` on the lanes outside `in_domain`; with one
/// lane, `scalar` alone (no vector unit to win on).
#[inline(always)]
fn lane_wise<const L: usize>(
    x: &Lanes<L>,
    in_domain: impl Fn(f32) -> bool,
    vector: impl Fn(f32) -> f32,
    scalar: impl Fn(f32) -> f32,
) -> Lanes<L> {
    if L == 1 {
        return core::array::from_fn(|l| scalar(x[l]));
    }
    let mut out = [0.0f32; L];
    let mut inside = true;
    for l in 0..L {
        out[l] = vector(x[l]);
        inside &= in_domain(x[l]);
    }
    if !inside {
        for l in 0..L {
            if !in_domain(x[l]) {
                out[l] = scalar(x[l]);
            }
        }
    }
    out
}

/// `libm::expf` on every lane, bit for bit.
///
/// Vector path for `|x| < 87.3365` (the range without overflow or underflow handling); any
/// other lane (NaN included) takes the scalar call.
#[inline(always)]
pub fn expf<const L: usize>(x: &Lanes<L>) -> Lanes<L> {
    lane_wise(x, |x| x.to_bits() & 0x7fff_ffff < 0x42ae_ac50, expf_in_range, libm::expf)
}

/// libm's `expf` for `|x| < 87.3365`, every branch computed and the lane's own selected.
#[inline(always)]
fn expf_in_range(x: f32) -> f32 {
    // The constants of libm's expf, by their bits.
    const LN2_HI: f32 = f32::from_bits(0x3f31_7200);
    const LN2_LO: f32 = f32::from_bits(0x35bf_be8e);
    const INV_LN2: f32 = f32::from_bits(0x3fb8_aa3b);
    const P1: f32 = f32::from_bits(0x3e2a_aa8f);
    const P2: f32 = f32::from_bits(0xbb35_5215);
    let bits = x.to_bits();
    let neg = (bits >> 31) != 0;
    let hx = bits & 0x7fff_ffff;
    // Argument reduction: k = round(x/ln2) beyond 1.5·ln2, ±1 between 0.5·ln2 and 1.5·ln2,
    // 0 below (then hi = x and lo = 0 exactly, as in libm). In float arithmetic throughout
    // (no conversions, which vectorise poorly): trunc(v) of |v| < 2^23 is the nearest
    // integer of |v| (by adding and subtracting 2^23), less one if that rounded up, with v's
    // sign; it is never 0 where it is used.
    let v = INV_LN2 * x + if neg { -0.5 } else { 0.5 };
    let a = if v < 0.0 { -v } else { v };
    let nearest = (a + 8_388_608.0) - 8_388_608.0;
    let t = if nearest > a { nearest - 1.0 } else { nearest };
    let kf = if hx > 0x3f85_1592 {
        if v < 0.0 { -t } else { t }
    } else if hx > 0x3eb1_7218 {
        if neg { -1.0 } else { 1.0 }
    } else {
        0.0
    };
    let hi = x - kf * LN2_HI;
    let lo = kf * LN2_LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * P2);
    let y = 1.0 + (r * c / (2.0 - c) - lo + hi);
    // scalbnf(y, k) for k in [−126, 127] is a multiplication by 2^k (exact; 1.0 for k = 0).
    // 2^k from k + 127 + 2^23, whose low mantissa bits are k + 127.
    let biased = (kf + (127.0 + 8_388_608.0)).to_bits() & 0x007f_ffff;
    let scaled = y * f32::from_bits(biased << 23);
    if hx <= 0x3900_0000 { 1.0 + x } else { scaled }
}

/// `libm::logf` on every lane, bit for bit.
///
/// Vector path for positive normal numbers other than +∞; any other lane takes the scalar call.
#[inline(always)]
pub fn logf<const L: usize>(x: &Lanes<L>) -> Lanes<L> {
    lane_wise(x, |x| (0x0080_0000..0x7f80_0000).contains(&x.to_bits()), logf_normal, libm::logf)
}

/// libm's `logf` for positive normal finite `x`.
#[inline(always)]
fn logf_normal(x: f32) -> f32 {
    // The constants of libm's logf, by their bits.
    const LN2_HI: f32 = f32::from_bits(0x3f31_7180);
    const LN2_LO: f32 = f32::from_bits(0x3717_f7d1);
    const LG1: f32 = f32::from_bits(0x3f2a_aaaa);
    const LG2: f32 = f32::from_bits(0x3ecc_ce13);
    const LG3: f32 = f32::from_bits(0x3e91_e9ee);
    const LG4: f32 = f32::from_bits(0x3e78_9e26);
    // Reduce x into [√2/2, √2]: x = 2^k·(1 + f).
    let ix = x.to_bits().wrapping_add(0x3f80_0000 - 0x3f35_04f3);
    let k = ((ix >> 23) as i32) - 0x7f;
    let m = f32::from_bits((ix & 0x007f_ffff) + 0x3f35_04f3);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * LG4);
    let t2 = z * (LG1 + w * LG3);
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let dk = k as f32;
    // libm returns exactly 0 for x = 1; the formula gives +0 there as well.
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

/// Largest `|x|` of [`sincos`]'s own path (beyond it, and for NaN and ±∞, `libm::sincosf`).
const SINCOS_RANGE: f32 = 8192.0;

/// `(sin x, cos x)` in `f32` arithmetic only: the unicycle's trigonometry.
///
/// `libm::sincosf` evaluates its kernels in `f64`, which a Cortex-M7 (single-precision FPU)
/// emulates in software: about 1,500 instructions per call, a fifth of a `cfm-mcu` planning
/// step. This one reduces `x` by the nearest multiple `j` of π/2 in three parts (Cody–Waite,
/// exact products for `|j| < 2¹³`) and evaluates Cephes' single-precision minimax
/// polynomials on `[−π/4, π/4]`: about 30 instructions, within 2 ulp of the true values
/// (tested against `f64`) for `|x| ≤ 8192`. Beyond that range, and for non-finite `x`, it
/// returns `libm::sincosf(x)`. Only IEEE-754 operations with one rounding each, so every
/// target gives the same bits.
#[inline(always)]
pub fn sincos(x: f32) -> (f32, f32) {
    // NaN is not in range either.
    if !in_sincos_range(x) {
        return libm::sincosf(x);
    }
    sincos_in_range(x)
}

/// `|x| ≤ 8192` (false for NaN).
#[inline(always)]
fn in_sincos_range(x: f32) -> bool {
    libm::fabsf(x) <= SINCOS_RANGE
}

/// [`sincos`] for `|x| ≤ 8192`, branch-free (vectorises over lanes).
#[inline(always)]
#[allow(clippy::excessive_precision)]
fn sincos_in_range(x: f32) -> (f32, f32) {
    // π/2 = DP1 + DP2 + DP3; DP1 and DP2 have few significant bits, so j·DP1 and j·DP2
    // are exact for |j| < 2¹³.
    const DP1: f32 = 1.570_312_5;
    const DP2: f32 = 4.837_512_969_970_703_125e-4;
    const DP3: f32 = 7.549_789_954_891_882_161_9e-8;
    const TWO_OVER_PI: f32 = core::f32::consts::FRAC_2_PI;
    // Cephes sinf/cosf coefficients on [−π/4, π/4].
    const S1: f32 = -1.666_665_461_1e-1;
    const S2: f32 = 8.332_160_873_6e-3;
    const S3: f32 = -1.951_529_589_1e-4;
    const C1: f32 = 4.166_664_568_298_827e-2;
    const C2: f32 = -1.388_731_625_493_765e-3;
    const C3: f32 = 2.443_315_711_809_948e-5;
    // Nearest integer of x·2/π (|·| < 2¹³ ≪ 2²²) by adding and subtracting 1.5·2²³.
    const ROUND: f32 = 12_582_912.0;
    let j = (x * TWO_OVER_PI + ROUND) - ROUND;
    let r = ((x - j * DP1) - j * DP2) - j * DP3;
    let z = r * r;
    let sin_r = ((S3 * z + S2) * z + S1) * z * r + r;
    let cos_r = ((C3 * z + C2) * z + C1) * (z * z) - 0.5 * z + 1.0;
    // Quadrant j mod 4 (two's complement keeps negative j right).
    let q = (j as i32) & 3;
    let (s, c) = if q & 1 == 0 { (sin_r, cos_r) } else { (cos_r, sin_r) };
    let s = if q & 2 == 0 { s } else { -s };
    let c = if (q + 1) & 2 == 0 { c } else { -c };
    (s, c)
}

/// [`sincos`] on every lane: `(sin, cos)`, bit for bit the scalar function on each.
#[inline(always)]
pub fn sincosf<const L: usize>(x: &Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let (mut sin, mut cos) = ([0.0f32; L], [0.0f32; L]);
    let mut slow = false;
    for l in 0..L {
        slow |= !in_sincos_range(x[l]);
        (sin[l], cos[l]) = sincos_in_range(x[l]);
    }
    if slow {
        for l in 0..L {
            (sin[l], cos[l]) = sincos(x[l]);
        }
    }
    (sin, cos)
}

/// `libm::sqrtf` (the correctly rounded square root) on every lane.
///
/// With the `std` feature this is the standard library's square root, which vectorises;
/// both are IEEE-754 square roots, so the bits are the same.
#[inline(always)]
pub fn sqrtf<const L: usize>(x: &Lanes<L>) -> Lanes<L> {
    core::array::from_fn(|l| sqrt(x[l]))
}

/// The correctly rounded square root of one `f32`.
///
/// On a hard-float ARM core (`thumbv7em-none-eabihf`: Cortex-M4F/M7) this is the FPU's
/// `VSQRT.F32` (14 cycles on a Cortex-M4F), not `libm`'s bit-by-bit software root (about
/// 5 % of a planning step there). All three paths are the IEEE-754 square root, so the bits are the
/// same for every non-NaN input (NaN payloads may differ; a NaN is an error either way).
#[inline(always)]
pub fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        fpu::vsqrt(x)
    }
    #[cfg(all(feature = "std", not(all(target_arch = "arm", target_abi = "eabihf"))))]
    {
        x.sqrt()
    }
    #[cfg(not(any(feature = "std", all(target_arch = "arm", target_abi = "eabihf"))))]
    {
        libm::sqrtf(x)
    }
}

/// `‖v‖` with [`sqrt`]: the same bits as nalgebra's `v.norm()` (`x·x + y·y`, then the
/// square root), which on `no_std` targets goes through `libm`'s software root.
#[inline(always)]
pub fn norm(v: crate::Vec2) -> f32 {
    sqrt(v.x * v.x + v.y * v.y)
}

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[allow(unsafe_code)]
mod fpu {
    //! The one FPU instruction `libm` does not use, as a two-instruction leaf function in
    //! assembly (Rust's `asm!` has no single-precision register class on this target: its
    //! `sreg` class asks for the double-precision `vfp2` feature, which a Cortex-M4F lacks).
    //! Under the hard-float ABI (`eabihf`) the argument and the result travel in `s0`; the
    //! function touches no memory, no stack and no other register (it may set FPSCR's sticky
    //! invalid/inexact flags, which nothing reads).

    core::arch::global_asm!(
        ".section .text.flowmppi_core_vsqrtf,\"ax\",%progbits",
        ".global flowmppi_core_vsqrtf",
        ".type flowmppi_core_vsqrtf,%function",
        ".fpu fpv4-sp-d16",
        ".thumb_func",
        "flowmppi_core_vsqrtf:",
        "vsqrt.f32 s0, s0",
        "bx lr",
        ".size flowmppi_core_vsqrtf, . - flowmppi_core_vsqrtf",
    );

    unsafe extern "C" {
        fn flowmppi_core_vsqrtf(x: f32) -> f32;
    }

    /// `VSQRT.F32`: the correctly rounded square root.
    #[inline(always)]
    pub(super) fn vsqrt(x: f32) -> f32 {
        // SAFETY: the function above follows the hard-float C ABI (argument and result in s0)
        // and has no side effect.
        unsafe { flowmppi_core_vsqrtf(x) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Xoshiro128pp;

    /// Inputs: random bit patterns, values spread over the vector domains, and the edges.
    fn inputs(lo: f32, hi: f32, edges: &[u32]) -> impl Iterator<Item = [f32; 8]> {
        let mut r = Xoshiro128pp::from_u64(11);
        let mut v: [f32; 8] = [0.0; 8];
        let edges: heapless::Vec<u32, 32> = edges.iter().copied().collect();
        (0..60_000).map(move |i| {
            for (l, x) in v.iter_mut().enumerate() {
                *x = match (i + l) % 4 {
                    0 => f32::from_bits(r.next_word()),
                    1 | 2 => r.uniform(lo, hi),
                    _ => {
                        let e = edges[r.next_word() as usize % edges.len()];
                        // The edge itself, its neighbours, and the negatives.
                        let e = e.wrapping_add(r.next_word() % 3).wrapping_sub(1);
                        let x = f32::from_bits(e);
                        if r.next_word() & 1 == 0 { x } else { -x }
                    }
                };
            }
            v
        })
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn expf_matches_libm_bit_for_bit() {
        let edges = [0x42ae_ac50, 0x3f85_1592, 0x3eb1_7218, 0x3900_0000, 0, 0x7f80_0000, 0x42b1_7218, 0x42cf_f1b5];
        for x in inputs(-40.0, 40.0, &edges) {
            let y = expf(&x);
            for l in 0..8 {
                assert!(same(y[l], libm::expf(x[l])), "x {:e} ({:#x})", x[l], x[l].to_bits());
            }
        }
    }

    #[test]
    fn logf_matches_libm_bit_for_bit() {
        let edges = [0x0080_0000, 0x3f80_0000, 0x3f35_04f3, 0x7f80_0000, 1, 0x2880_0000];
        for x in inputs(0.0, 2.0, &edges) {
            let y = logf(&x);
            for l in 0..8 {
                assert!(same(y[l], libm::logf(x[l])), "x {:e} ({:#x})", x[l], x[l].to_bits());
            }
        }
    }

    #[test]
    fn norm_matches_nalgebra_bit_for_bit() {
        let mut r = Xoshiro128pp::from_u64(7);
        for _ in 0..100_000 {
            let v = crate::Vec2::new(r.uniform(-50.0, 50.0), r.uniform(-50.0, 50.0)) * r.uniform(0.0, 1.0);
            assert_eq!(norm(v).to_bits(), v.norm().to_bits(), "{v:?}");
        }
        assert_eq!(norm(crate::Vec2::zeros()), 0.0);
        assert!(norm(crate::Vec2::new(f32::NAN, 0.0)).is_nan());
        assert_eq!(norm(crate::Vec2::new(f32::INFINITY, 1.0)), f32::INFINITY);
    }

    #[test]
    fn sqrt_matches_libm_bit_for_bit() {
        for x in inputs(0.0, 100.0, &[0, 1, 0x7f80_0000, 0x0080_0000]) {
            let y = sqrtf(&x);
            for l in 0..8 {
                assert!(same(y[l], libm::sqrtf(x[l])), "x {:e}", x[l]);
            }
        }
    }

    #[test]
    fn sincos_lanes_equal_the_scalar_function_bit_for_bit() {
        let edges = [0x3f49_0fda, 0x4016_cbe3, 0x4049_0fdb, 0, 0x7f80_0000, 0x4600_0000, 0x0010_0000, 0x7fc0_0000];
        for x in inputs(-10.0, 10.0, &edges) {
            let (s, c) = sincosf(&x);
            for l in 0..8 {
                let (ss, sc) = sincos(x[l]);
                assert!(same(s[l], ss) && same(c[l], sc), "x {:e} ({:#x})", x[l], x[l].to_bits());
            }
        }
    }

    /// Error in ulp of `y` against the true value `t` (computed in f64).
    fn ulps(y: f32, t: f64) -> f64 {
        let t32 = t as f32;
        let ulp = if t32 == 0.0 {
            f32::MIN_POSITIVE as f64
        } else {
            (f32::from_bits(t32.abs().to_bits() + 1) - t32.abs()) as f64
        };
        ((y as f64) - t).abs() / ulp
    }

    #[test]
    fn sincos_is_within_two_ulp_and_exact_at_the_edges() {
        let mut worst = 0.0f64;
        for x in inputs(-8192.0, 8192.0, &[0x3f49_0fda, 0x4049_0fdb, 0x3fc9_0fdb, 0x4600_0000])
            .flatten()
            .chain(inputs(-4.0, 4.0, &[0]).flatten())
        {
            if !in_sincos_range(x) {
                continue;
            }
            let (s, c) = sincos(x);
            let (ts, tc) = (libm::sin(x as f64), libm::cos(x as f64));
            // Absolute error near zeros (where an ulp of the tiny result is meaningless).
            for (y, t) in [(s, ts), (c, tc)] {
                let e = if t.abs() < 1e-3 { (y as f64 - t).abs() / f32::EPSILON as f64 } else { ulps(y, t) };
                worst = worst.max(e);
                assert!(e <= 2.0, "x {x:e}: {y:e} vs {t:e} ({e} ulp)");
            }
        }
        assert!(worst > 0.0);
        assert_eq!(sincos(0.0), (0.0, 1.0));
        let (s, c) = sincos(f32::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert_eq!(sincos(1e9), libm::sincosf(1e9));
    }
}

//! [`F32x8`]: eight `f32` lanes that are one 256-bit register where the target has AVX, and
//! [`F32x16`]: sixteen that are one 512-bit register where it has AVX-512.
//!
//! The lane loops of the batched rewards and costs leave vectorisation to the compiler, and
//! for loops that carry many values at once (the CBF constraint of one human across the
//! lanes of a step) it splits the eight lanes into scalar and 128-bit pieces and spills them
//! to the stack. This type states the vector operations. With AVX (`target_feature = "avx"`,
//! the desktop builds of `.cargo/config.toml`) every operation is one instruction; elsewhere
//! it is an array and a loop, the same code as before. Either way each operation is one
//! correctly rounded IEEE-754 operation per lane (no fused multiply-add, the default
//! rounding and no flush-to-zero), so the results are the same bits as scalar `f32` code on
//! every target.

use core::ops::{Add, Mul, Sub};

/// The widest of [`F32x8`] and [`F32x16`] that is one register of this build: [`F32x16`] with
/// AVX-512 (where the batched lanes are 16, [`crate::math::lanes::LANES`]), else [`F32x8`].
/// The batched kernels are written over it, [`WIDE`] lanes at a time.
#[cfg(target_feature = "avx512f")]
pub type Wide = F32x16;
/// Lanes of [`Wide`].
#[cfg(target_feature = "avx512f")]
pub const WIDE: usize = 16;
/// The widest of [`F32x8`] and [`F32x16`] that is one register of this build: [`F32x16`] with
/// AVX-512 (where the batched lanes are 16, [`crate::math::lanes::LANES`]), else [`F32x8`].
/// The batched kernels are written over it, [`WIDE`] lanes at a time.
#[cfg(not(target_feature = "avx512f"))]
pub type Wide = F32x8;
/// Lanes of [`Wide`].
#[cfg(not(target_feature = "avx512f"))]
pub const WIDE: usize = 8;

/// The type of `$lanes` `f32` lanes `$name` over the implementation module `$imp` (which
/// gives `Repr`, `MaskRepr` and the operations), with its mask type `$mask`.
macro_rules! lane_vector {
    ($(#[$doc:meta])* $name:ident, $mask:ident, $imp:ident, $lanes:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name($imp::Repr);

        #[doc = concat!("A per-lane condition of an [`", stringify!($name), "`] comparison, for [`", stringify!($name), "::select`].")]
        #[derive(Clone, Copy, Debug)]
        pub struct $mask($imp::MaskRepr);

        impl $mask {
            /// Bit `l` set where lane `l` holds.
            #[inline(always)]
            pub fn bits(self) -> u32 {
                $imp::mask_bits(self.0)
            }
        }

        impl $name {
            /// Every lane `x`.
            #[inline(always)]
            pub fn splat(x: f32) -> Self {
                Self($imp::splat(x))
            }

            /// The lanes of `a`, lane `l` = `a[l]`.
            #[inline(always)]
            pub fn from_array(a: &[f32; $lanes]) -> Self {
                Self($imp::load(a))
            }

            /// The lanes as an array.
            #[inline(always)]
            pub fn to_array(self) -> [f32; $lanes] {
                $imp::store(self.0)
            }

            /// Bit `l` set where lane `l` of `self` is less than lane `l` of `other` (`false`
            /// where either is NaN, as `<` on `f32`).
            #[inline(always)]
            pub fn lt_mask(self, other: Self) -> u32 {
                self.lt(other).bits()
            }

            /// Lane `l` holds where lane `l` of `self` is less than lane `l` of `other` (not
            /// where either is NaN).
            #[inline(always)]
            pub fn lt(self, other: Self) -> $mask {
                $mask($imp::lt(self.0, other.0))
            }

            /// Lane `l` of `yes` where `m` holds in lane `l`, else lane `l` of `no`.
            #[inline(always)]
            pub fn select(m: $mask, yes: Self, no: Self) -> Self {
                Self($imp::select(m.0, yes.0, no.0))
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                Self($imp::add(self.0, o.0))
            }
        }

        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                Self($imp::sub(self.0, o.0))
            }
        }

        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                Self($imp::mul(self.0, o.0))
            }
        }
    };
}

lane_vector!(
    /// Eight `f32` lanes: one 256-bit register where the target has AVX.
    F32x8, Mask8, imp, 8
);

lane_vector!(
    /// Sixteen `f32` lanes: one 512-bit register where the target has AVX-512F. The same
    /// operations and bits as [`F32x8`], lane for lane.
    F32x16, Mask16, imp16, 16
);

/// The operations as arrays and loops, `N` lanes: where the target has no register that wide.
#[allow(dead_code)] // one of the two widths may have its vector implementation
mod portable {
    #[inline(always)]
    pub fn splat<const N: usize>(x: f32) -> [f32; N] {
        [x; N]
    }

    #[inline(always)]
    pub fn load<const N: usize>(a: &[f32; N]) -> [f32; N] {
        *a
    }

    #[inline(always)]
    pub fn store<const N: usize>(v: [f32; N]) -> [f32; N] {
        v
    }

    #[inline(always)]
    pub fn lt<const N: usize>(a: [f32; N], b: [f32; N]) -> [bool; N] {
        core::array::from_fn(|l| a[l] < b[l])
    }

    #[inline(always)]
    pub fn mask_bits<const N: usize>(m: [bool; N]) -> u32 {
        let mut bits = 0;
        for (l, &h) in m.iter().enumerate() {
            bits |= (h as u32) << l;
        }
        bits
    }

    #[inline(always)]
    pub fn select<const N: usize>(m: [bool; N], yes: [f32; N], no: [f32; N]) -> [f32; N] {
        core::array::from_fn(|l| if m[l] { yes[l] } else { no[l] })
    }

    #[inline(always)]
    pub fn add<const N: usize>(a: [f32; N], b: [f32; N]) -> [f32; N] {
        core::array::from_fn(|l| a[l] + b[l])
    }

    #[inline(always)]
    pub fn sub<const N: usize>(a: [f32; N], b: [f32; N]) -> [f32; N] {
        core::array::from_fn(|l| a[l] - b[l])
    }

    #[inline(always)]
    pub fn mul<const N: usize>(a: [f32; N], b: [f32; N]) -> [f32; N] {
        core::array::from_fn(|l| a[l] * b[l])
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[allow(unsafe_code)]
mod imp {
    use core::arch::x86_64::{
        __m256, _CMP_LT_OQ, _mm256_add_ps, _mm256_blendv_ps, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_movemask_ps,
        _mm256_mul_ps, _mm256_set1_ps, _mm256_storeu_ps, _mm256_sub_ps,
    };

    pub type Repr = __m256;
    /// All ones in a lane that holds, zeros elsewhere.
    pub type MaskRepr = __m256;

    // SAFETY (every `unsafe` below): this module is compiled only where the build enables
    // AVX, so the CPU has the instructions; the loads and stores touch exactly the eight
    // `f32` of their array, at any alignment.
    #[inline(always)]
    pub fn splat(x: f32) -> Repr {
        unsafe { _mm256_set1_ps(x) }
    }

    #[inline(always)]
    pub fn load(a: &[f32; 8]) -> Repr {
        unsafe { _mm256_loadu_ps(a.as_ptr()) }
    }

    #[inline(always)]
    pub fn store(v: Repr) -> [f32; 8] {
        let mut out = [0.0f32; 8];
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), v) };
        out
    }

    #[inline(always)]
    pub fn lt(a: Repr, b: Repr) -> MaskRepr {
        // Ordered, quiet less-than: false where either lane is NaN, as `<`.
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(a, b) }
    }

    #[inline(always)]
    pub fn mask_bits(m: MaskRepr) -> u32 {
        unsafe { _mm256_movemask_ps(m) as u32 }
    }

    #[inline(always)]
    pub fn select(m: MaskRepr, yes: Repr, no: Repr) -> Repr {
        // Takes `yes` where the mask lane's sign bit is set (all ones).
        unsafe { _mm256_blendv_ps(no, yes, m) }
    }

    #[inline(always)]
    pub fn add(a: Repr, b: Repr) -> Repr {
        unsafe { _mm256_add_ps(a, b) }
    }

    #[inline(always)]
    pub fn sub(a: Repr, b: Repr) -> Repr {
        unsafe { _mm256_sub_ps(a, b) }
    }

    #[inline(always)]
    pub fn mul(a: Repr, b: Repr) -> Repr {
        unsafe { _mm256_mul_ps(a, b) }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
mod imp {
    pub use super::portable::*;
    pub type Repr = [f32; 8];
    pub type MaskRepr = [bool; 8];
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
#[allow(unsafe_code)]
mod imp16 {
    use core::arch::x86_64::{
        __m512, __mmask16, _CMP_LT_OQ, _mm512_add_ps, _mm512_cmp_ps_mask, _mm512_loadu_ps, _mm512_mask_blend_ps,
        _mm512_mul_ps, _mm512_set1_ps, _mm512_storeu_ps, _mm512_sub_ps,
    };

    pub type Repr = __m512;
    /// One bit per lane (an AVX-512 mask register).
    pub type MaskRepr = __mmask16;

    // SAFETY (every `unsafe` below): this module is compiled only where the build enables
    // AVX-512F, so the CPU has the instructions; the loads and stores touch exactly the
    // sixteen `f32` of their array, at any alignment.
    #[inline(always)]
    pub fn splat(x: f32) -> Repr {
        unsafe { _mm512_set1_ps(x) }
    }

    #[inline(always)]
    pub fn load(a: &[f32; 16]) -> Repr {
        unsafe { _mm512_loadu_ps(a.as_ptr()) }
    }

    #[inline(always)]
    pub fn store(v: Repr) -> [f32; 16] {
        let mut out = [0.0f32; 16];
        unsafe { _mm512_storeu_ps(out.as_mut_ptr(), v) };
        out
    }

    #[inline(always)]
    pub fn lt(a: Repr, b: Repr) -> MaskRepr {
        // Ordered, quiet less-than: false where either lane is NaN, as `<`.
        unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b) }
    }

    #[inline(always)]
    pub fn mask_bits(m: MaskRepr) -> u32 {
        u32::from(m)
    }

    #[inline(always)]
    pub fn select(m: MaskRepr, yes: Repr, no: Repr) -> Repr {
        // Takes the second operand where the mask bit is set.
        unsafe { _mm512_mask_blend_ps(m, no, yes) }
    }

    #[inline(always)]
    pub fn add(a: Repr, b: Repr) -> Repr {
        unsafe { _mm512_add_ps(a, b) }
    }

    #[inline(always)]
    pub fn sub(a: Repr, b: Repr) -> Repr {
        unsafe { _mm512_sub_ps(a, b) }
    }

    #[inline(always)]
    pub fn mul(a: Repr, b: Repr) -> Repr {
        unsafe { _mm512_mul_ps(a, b) }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
mod imp16 {
    pub use super::portable::*;
    pub type Repr = [f32; 16];
    pub type MaskRepr = [bool; 16];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation is the scalar one on each lane, bit for bit, including signed zeros,
    /// subnormals, infinities and NaN (compared by value class: a NaN's payload may differ),
    /// for both widths.
    #[test]
    fn lanes_are_scalar_ops() {
        let vals = [
            0.0f32,
            -0.0,
            1.5,
            -2.25,
            f32::MIN_POSITIVE / 3.0,
            -f32::MIN_POSITIVE / 7.0,
            f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-30,
            3.0e30,
            0.1,
            -7.77,
            123.456,
            f32::EPSILON,
        ];
        let same = |x: f32, y: f32| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
        macro_rules! check {
            ($ty:ident, $n:literal) => {
                for s in 0..vals.len() {
                    let a: [f32; $n] = core::array::from_fn(|l| vals[(s + l) % vals.len()]);
                    let b: [f32; $n] = core::array::from_fn(|l| vals[(3 * s + 5 * l + 1) % vals.len()]);
                    let (va, vb) = ($ty::from_array(&a), $ty::from_array(&b));
                    let (sum, diff, prod) = ((va + vb).to_array(), (va - vb).to_array(), (va * vb).to_array());
                    let mask = va.lt_mask(vb);
                    let picked = $ty::select(va.lt(vb), va, vb).to_array();
                    for l in 0..$n {
                        assert!(same(sum[l], a[l] + b[l]), "{} + {}", a[l], b[l]);
                        assert!(same(diff[l], a[l] - b[l]), "{} - {}", a[l], b[l]);
                        assert!(same(prod[l], a[l] * b[l]), "{} * {}", a[l], b[l]);
                        assert_eq!((mask >> l) & 1 == 1, a[l] < b[l], "{} < {}", a[l], b[l]);
                        let want = if a[l] < b[l] { a[l] } else { b[l] };
                        assert_eq!(picked[l].to_bits(), want.to_bits(), "select({} < {})", a[l], b[l]);
                    }
                    assert_eq!(mask >> $n, 0, "no bits past the lanes");
                    assert_eq!($ty::splat(vals[s]).to_array().map(f32::to_bits), [vals[s].to_bits(); $n]);
                }
            };
        }
        check!(F32x8, 8);
        check!(F32x16, 16);
    }
}

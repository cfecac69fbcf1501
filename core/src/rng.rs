//! Seedable, portable random numbers: xoshiro128++ and Gaussian draws.
//!
//! Integer arithmetic and `libm` only, so the same seed gives the same bits on x86_64 and
//! on a Cortex-M. The generator implements [`rand_core::TryRng`] (hence [`rand_core::Rng`])
//! and [`rand_core::SeedableRng`].

use crate::{Vec2, math::lanes};
use core::convert::Infallible;
use rand_core::{SeedableRng, TryRng};

/// Accepted pairs whose transform [`Gaussian::fill`] computes together.
pub const FILL_PAIRS: usize = if lanes::LANES > 1 { 16 } else { 1 };

/// xoshiro128++ (Blackman & Vigna): 128 bits of state, 32-bit output, fast on 32-bit cores.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Xoshiro128pp {
    s: [u32; 4],
}

impl Xoshiro128pp {
    /// A generator seeded from one `u64` through SplitMix64 (never the all-zero state).
    pub fn from_u64(seed: u64) -> Self {
        let mut sm = seed;
        let mut s = [0u32; 4];
        for pair in s.chunks_exact_mut(2) {
            let z = splitmix64(&mut sm);
            pair[0] = z as u32;
            pair[1] = (z >> 32) as u32;
        }
        if s == [0; 4] {
            s[0] = 1;
        }
        Self { s }
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_word(&mut self) -> u32 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(7).wrapping_add(s[0]);
        let t = s[1] << 9;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(11);
        result
    }

    /// A uniform `f32` in the open-closed interval (0, 1], with 24 bits of resolution.
    #[inline]
    pub fn uniform_open0(&mut self) -> f32 {
        ((self.next_word() >> 8) + 1) as f32 * (1.0 / 16_777_216.0)
    }

    /// A uniform `f32` in [lo, hi).
    #[inline]
    pub fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next_word() >> 8) as f32 * (1.0 / 16_777_216.0);
        lo + (hi - lo) * u
    }
}

/// Whether a polar candidate of squared radius `s` is kept: inside the unit circle, and
/// `s ≥ 2⁻⁴⁶` so that the transform stays finite (|x| < 8).
#[inline(always)]
fn polar_accepts(s: f32) -> bool {
    s < 1.0 && s > 1.0 / 70_368_744_177_664.0
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl TryRng for Xoshiro128pp {
    type Error = Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.next_word())
    }
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let lo = self.next_word() as u64;
        let hi = self.next_word() as u64;
        Ok(lo | (hi << 32))
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(4) {
            let w = self.next_word().to_le_bytes();
            chunk.copy_from_slice(&w[..chunk.len()]);
        }
        Ok(())
    }
}

impl SeedableRng for Xoshiro128pp {
    type Seed = [u8; 16];
    fn from_seed(seed: [u8; 16]) -> Self {
        let mut s = [0u32; 4];
        for (w, b) in s.iter_mut().zip(seed.chunks_exact(4)) {
            *w = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        if s == [0; 4] {
            return Self::from_u64(0);
        }
        Self { s }
    }
}

/// Standard normal draws by Marsaglia's polar method, two per accepted pair of uniforms.
///
/// Deterministic across targets: `libm`'s `logf` is pure Rust and the square root is the
/// IEEE-754 one everywhere ([`crate::math::lanes::sqrt`]). About 21% of
/// pairs are rejected; a draw needs one `logf` and one `sqrtf` per two normals.
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: Xoshiro128pp,
    spare: Option<f32>,
}

impl Gaussian {
    /// A Gaussian source seeded from one `u64`.
    pub fn new(seed: u64) -> Self {
        Self { rng: Xoshiro128pp::from_u64(seed), spare: None }
    }

    /// Reseeds, dropping any cached draw.
    pub fn reseed(&mut self, seed: u64) {
        *self = Self::new(seed);
    }

    /// One draw from N(0, 1). Always finite: `s ≥ 2⁻⁴⁶` bounds |x| below 8.
    #[inline]
    pub fn standard(&mut self) -> f32 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let (x, y, s) = self.polar_candidate();
            if polar_accepts(s) {
                let f = crate::math::lanes::sqrt(-2.0 * libm::logf(s) / s);
                self.spare = Some(y * f);
                return x * f;
            }
        }
    }

    /// Two uniforms on (−1, 1) with 24 bits each, and the square of their radius.
    #[inline(always)]
    fn polar_candidate(&mut self) -> (f32, f32, f32) {
        let x = (self.rng.next_word() >> 8) as f32 * (2.0 / 16_777_216.0) - 1.0;
        let y = (self.rng.next_word() >> 8) as f32 * (2.0 / 16_777_216.0) - 1.0;
        (x, y, x * x + y * y)
    }

    /// Fills `out` with draws from N(0, 1): the same numbers, in the same order, as
    /// `out.len()` calls of [`Gaussian::standard`], and it leaves the same spare behind.
    ///
    /// The accept-reject loop runs over the uniforms one pair at a time (it is sequential),
    /// then the `logf`/`sqrtf` of [`FILL_PAIRS`] accepted pairs are computed lane-wise.
    pub fn fill(&mut self, out: &mut [f32]) {
        let mut i = 0;
        if let Some(z) = self.spare.take() {
            match out.first_mut() {
                Some(o) => *o = z,
                None => {
                    self.spare = Some(z);
                    return;
                }
            }
            i = 1;
        }
        while i < out.len() {
            let pairs = (out.len() - i).div_ceil(2).min(FILL_PAIRS);
            let (mut xs, mut ys, mut ss) = ([0.0f32; FILL_PAIRS], [0.0f32; FILL_PAIRS], [0.5f32; FILL_PAIRS]);
            let mut k = 0;
            while k < pairs {
                // Written unconditionally; a rejected pair is overwritten by the next one.
                (xs[k], ys[k], ss[k]) = self.polar_candidate();
                k += polar_accepts(ss[k]) as usize;
            }
            // Slots past `pairs` keep s = 0.5, a harmless input.
            let logs = lanes::logf(&ss);
            let q: [f32; FILL_PAIRS] = core::array::from_fn(|j| -2.0 * logs[j] / ss[j]);
            let f = lanes::sqrtf(&q);
            for j in 0..pairs {
                out[i] = xs[j] * f[j];
                i += 1;
                match out.get_mut(i) {
                    Some(o) => {
                        *o = ys[j] * f[j];
                        i += 1;
                    }
                    None => self.spare = Some(ys[j] * f[j]),
                }
            }
        }
    }

    /// Fills `out` with `Vec2::new(standard(), standard())`, element by element: the same
    /// numbers, in the same order, as [`Gaussian::standard`] called `2·out.len()` times, drawn
    /// [`FILL_PAIRS`] pairs at a time through [`Gaussian::fill`].
    pub fn fill_vec2(&mut self, out: &mut [Vec2]) {
        let mut buf = [0.0f32; 2 * FILL_PAIRS];
        for chunk in out.chunks_mut(FILL_PAIRS) {
            let xy = &mut buf[..2 * chunk.len()];
            self.fill(xy);
            for (v, e) in chunk.iter_mut().zip(xy.chunks_exact(2)) {
                *v = Vec2::new(e[0], e[1]);
            }
        }
    }

    /// One draw from N(mean, sigma²).
    #[inline]
    pub fn normal(&mut self, mean: f32, sigma: f32) -> f32 {
        mean + sigma * self.standard()
    }

    /// The underlying uniform generator.
    pub fn uniform_source(&mut self) -> &mut Xoshiro128pp {
        &mut self.rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_numbers_and_different_seed_differs() {
        let mut a = Gaussian::new(7);
        let mut b = Gaussian::new(7);
        let mut c = Gaussian::new(8);
        let mut differs = false;
        for _ in 0..1000 {
            let (x, y, z) = (a.standard(), b.standard(), c.standard());
            assert_eq!(x.to_bits(), y.to_bits());
            differs |= x.to_bits() != z.to_bits();
        }
        assert!(differs);
    }

    #[test]
    fn gaussian_moments() {
        let mut g = Gaussian::new(1);
        let n = 200_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let x = g.standard() as f64;
            assert!(x.is_finite());
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
    }

    /// `fill` gives the numbers of `standard`, bit for bit, over odd and even lengths,
    /// with a spare carried in and out.
    #[test]
    fn fill_equals_repeated_standard() {
        let mut a = Gaussian::new(3);
        let mut b = Gaussian::new(3);
        let mut buf = [0.0f32; 200];
        for n in [0usize, 1, 2, 3, 31, 32, 33, 140, 200, 7, 0, 5] {
            a.fill(&mut buf[..n]);
            for (k, x) in buf[..n].iter().enumerate() {
                assert_eq!(x.to_bits(), b.standard().to_bits(), "len {n} index {k}");
            }
        }
        assert_eq!(a.standard().to_bits(), b.standard().to_bits());
    }

    /// `fill_vec2` gives pairs of `standard`, x first, bit for bit, over lengths that are and
    /// are not multiples of the chunk, with and without a spare carried in.
    #[test]
    fn fill_vec2_equals_pairs_of_standard() {
        let mut a = Gaussian::new(5);
        let mut b = Gaussian::new(5);
        let mut buf = [Vec2::zeros(); 90];
        for n in [0usize, 1, FILL_PAIRS, FILL_PAIRS + 1, 40, 80, 90, 3] {
            a.fill_vec2(&mut buf[..n]);
            for (k, v) in buf[..n].iter().enumerate() {
                assert_eq!(v.x.to_bits(), b.standard().to_bits(), "len {n} index {k} x");
                assert_eq!(v.y.to_bits(), b.standard().to_bits(), "len {n} index {k} y");
            }
            // An odd draw between calls leaves a spare for the next one.
            assert_eq!(a.standard().to_bits(), b.standard().to_bits());
        }
    }

    #[test]
    fn known_first_words() {
        // Pins the bit stream: a change to seeding or the generator must be deliberate.
        let mut r = Xoshiro128pp::from_seed([1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 4, 0, 0, 0]);
        // Reference values of xoshiro128++ for state [1, 2, 3, 4].
        assert_eq!(r.next_word(), 641);
        assert_eq!(r.next_word(), 1_573_767);
        assert_eq!(r.next_word(), 3_222_811_527);
    }
}

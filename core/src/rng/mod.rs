//! Seedable, portable random numbers: xoshiro128++ and Gaussian draws.
//!
//! Integer arithmetic and `libm` only, so the same seed gives the same bits on x86_64 and
//! on a Cortex-M. The generator implements [`rand_core::TryRng`] (hence [`rand_core::Rng`])
//! and [`rand_core::SeedableRng`]. Normal draws come from one of two methods
//! ([`NormalMethod`]): Marsaglia's polar method (the default, every result of the project so
//! far) or the ziggurat (cheaper, a different stream).

mod ziggurat;

use crate::{Vec2, math::lanes};
use core::convert::Infallible;
use rand_core::{SeedableRng, TryRng};

pub use ziggurat::STREAMS as ZIGGURAT_STREAMS;

/// Accepted pairs whose transform [`Gaussian::fill`] computes together: 64 with a vector unit
/// (an MPPI row of 80 steps is then two rounds of the lane-wise `logf`, division and square
/// root instead of five: 0.88× of MPPI's step on an AVX-512 machine, the same draws), 1
/// without (the Cortex-M7).
pub const FILL_PAIRS: usize = if lanes::LANES > 1 { 64 } else { 1 };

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
        let [s0, s1, s2, s3] = &mut self.s;
        xoshiro_step(s0, s1, s2, s3)
    }

    /// A uniform `f32` in the open-closed interval (0, 1], with 24 bits of resolution.
    #[inline]
    pub fn uniform_open0(&mut self) -> f32 {
        unit_open0(self.next_word())
    }

    /// A uniform `f32` in [lo, hi).
    #[inline]
    pub fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        let u = unit(self.next_word());
        lo + (hi - lo) * u
    }
}

/// Whether a polar candidate of squared radius `s` is kept: inside the unit circle, and
/// `s ≥ 2⁻⁴⁶` so that the transform stays finite (|x| < 8).
#[inline(always)]
fn polar_accepts(s: f32) -> bool {
    s < 1.0 && s > 1.0 / 70_368_744_177_664.0
}

/// The top 24 bits of a word as a uniform `f32` in [0, 1).
#[inline(always)]
fn unit(w: u32) -> f32 {
    (w >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The top 24 bits of a word as a uniform `f32` in (0, 1].
#[inline(always)]
fn unit_open0(w: u32) -> f32 {
    ((w >> 8) + 1) as f32 * (1.0 / 16_777_216.0)
}

/// One xoshiro128++ step of the state `(s0, s1, s2, s3)`: its output word.
#[inline(always)]
fn xoshiro_step(s0: &mut u32, s1: &mut u32, s2: &mut u32, s3: &mut u32) -> u32 {
    let result = s0.wrapping_add(*s3).rotate_left(7).wrapping_add(*s0);
    let t = *s1 << 9;
    *s2 ^= *s0;
    *s3 ^= *s1;
    *s1 ^= *s2;
    *s0 ^= *s3;
    *s2 ^= t;
    *s3 = s3.rotate_left(11);
    result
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

/// How [`Gaussian`] turns uniform words into N(0, 1) draws. Both are exact methods (the
/// draws are normal up to `f32` rounding); they give different streams from the same seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalMethod {
    /// Marsaglia's polar method: two normals per accepted pair of 24-bit uniforms (21 % of
    /// pairs rejected), one `logf`, one division and one square root per pair. The default,
    /// and the stream of every committed result and firmware golden.
    #[default]
    Polar,
    /// The Marsaglia–Tsang ziggurat with 128 layers: one word, one integer compare and one
    /// multiply per draw for 97.2 % of the words; `expf` or `logf` only for the rest. Draws
    /// come in blocks of [`ZIGGURAT_STREAMS`] from as many interleaved generators, so that a
    /// vector unit makes a block in one pass.
    Ziggurat,
}

/// Standard normal draws from xoshiro128++ words, by the [`NormalMethod`] chosen at
/// construction.
///
/// Deterministic across targets: `libm`'s `logf` and `expf` are pure Rust and the square root
/// is the IEEE-754 one everywhere ([`crate::math::lanes::sqrt`]).
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: Xoshiro128pp,
    spare: Option<f32>,
    method: NormalMethod,
    /// The ziggurat's streams ([`ziggurat::Streams::UNUSED`] for the polar method).
    streams: ziggurat::Streams,
    /// The ziggurat's current block, read from `block[next..]`.
    block: [f32; ZIGGURAT_STREAMS],
    next: usize,
}

impl Gaussian {
    /// A polar-method Gaussian source seeded from one `u64`.
    pub fn new(seed: u64) -> Self {
        Self::with_method(seed, NormalMethod::Polar)
    }

    /// A Gaussian source drawing by `method`, seeded from one `u64`.
    ///
    /// Both methods start from the SplitMix64 sequence of `seed`: its first two outputs seed
    /// the polar method's generator (and [`Gaussian::uniform_source`]), the next
    /// 2·[`ZIGGURAT_STREAMS`] the ziggurat's streams.
    pub fn with_method(seed: u64, method: NormalMethod) -> Self {
        let streams = match method {
            NormalMethod::Polar => ziggurat::Streams::UNUSED,
            NormalMethod::Ziggurat => {
                let mut sm = seed;
                splitmix64(&mut sm);
                splitmix64(&mut sm);
                ziggurat::Streams::from_splitmix(&mut sm)
            }
        };
        Self {
            rng: Xoshiro128pp::from_u64(seed),
            spare: None,
            method,
            streams,
            block: [0.0; ZIGGURAT_STREAMS],
            next: ZIGGURAT_STREAMS,
        }
    }

    /// The method this source draws by.
    pub fn method(&self) -> NormalMethod {
        self.method
    }

    /// Reseeds, dropping any cached draw; the method stays.
    pub fn reseed(&mut self, seed: u64) {
        *self = Self::with_method(seed, self.method);
    }

    /// One draw from N(0, 1). Always finite: |x| < 8 (polar: `s ≥ 2⁻⁴⁶`) or < 8.3
    /// (ziggurat: the tail's largest value).
    #[inline]
    pub fn standard(&mut self) -> f32 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        if self.method == NormalMethod::Ziggurat {
            if self.next == ZIGGURAT_STREAMS {
                self.block = self.streams.block();
                self.next = 0;
            }
            let z = self.block.get(self.next).copied().unwrap_or(0.0);
            self.next += 1;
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
    /// Polar: the accept-reject loop runs over the uniforms one pair at a time (it is
    /// sequential), then the `logf`/`sqrtf` of [`FILL_PAIRS`] accepted pairs are computed
    /// lane-wise. Ziggurat: [`ZIGGURAT_STREAMS`] draws at a time, one from each stream.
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
        if self.method == NormalMethod::Ziggurat {
            self.fill_ziggurat(&mut out[i..]);
            return;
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

    /// The ziggurat's `fill`: the rest of the current block, whole blocks straight into
    /// `out`, and a last block whose unread draws stay for the next call.
    fn fill_ziggurat(&mut self, out: &mut [f32]) {
        let mut i = 0;
        while i < out.len() && self.next < ZIGGURAT_STREAMS {
            out[i] = self.block[self.next];
            (i, self.next) = (i + 1, self.next + 1);
        }
        let mut blocks = out[i..].chunks_exact_mut(ZIGGURAT_STREAMS);
        for b in &mut blocks {
            b.copy_from_slice(&self.streams.block());
        }
        let rest = blocks.into_remainder();
        if !rest.is_empty() {
            self.block = self.streams.block();
            rest.copy_from_slice(&self.block[..rest.len()]);
            self.next = rest.len();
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

    /// Both methods give N(0, 1): moments, the fraction beyond ±1, ±2 and ±3, and the
    /// ziggurat's tail beyond R and beyond 4, against the normal distribution over 4·10⁶ draws (tolerances
    /// of about four binomial standard errors). Every draw is finite.
    #[test]
    fn both_methods_are_standard_normal() {
        // Two-sided tail masses P(|X| > t) of N(0, 1).
        let tails = [
            (1.0f32, 0.317_310_5f64),
            (2.0, 0.045_500_26),
            (3.0, 0.002_699_796),
            (3.442_619_8, 5.762_6e-4),
            (4.0, 6.334_248e-5),
        ];
        for method in [NormalMethod::Polar, NormalMethod::Ziggurat] {
            let mut g = Gaussian::with_method(21, method);
            let n = 4_000_000usize;
            let (mut s, mut s2, mut s4) = (0.0f64, 0.0f64, 0.0f64);
            let mut beyond = [0usize; 5];
            let mut negative = 0usize;
            for _ in 0..n {
                let x = g.standard();
                assert!(x.is_finite() && x.abs() < 8.3, "{method:?}: {x}");
                let xf = x as f64;
                s += xf;
                s2 += xf * xf;
                s4 += xf * xf * xf * xf;
                negative += (x < 0.0) as usize;
                for (b, (t, _)) in beyond.iter_mut().zip(tails) {
                    *b += (x.abs() > t) as usize;
                }
            }
            let nf = n as f64;
            assert!((s / nf).abs() < 0.004, "{method:?} mean {}", s / nf);
            assert!((s2 / nf - 1.0).abs() < 0.006, "{method:?} variance {}", s2 / nf);
            assert!((s4 / nf - 3.0).abs() < 0.04, "{method:?} fourth moment {}", s4 / nf);
            assert!((negative as f64 / nf - 0.5).abs() < 0.002, "{method:?} negatives {negative}");
            for (b, (t, p)) in beyond.iter().zip(tails) {
                let sd = (p * (1.0 - p) / nf).sqrt();
                let got = *b as f64 / nf;
                assert!((got - p).abs() < 4.0 * sd + 1e-5, "{method:?} P(|x| > {t}) = {got}, want {p}");
            }
        }
    }

    /// The ziggurat's density matches N(0, 1) bin by bin: 60 bins of 0.1 over [−3, 3] from
    /// 2·10⁶ draws, a chi-square statistic below the 0.999 quantile of 59 degrees of freedom
    /// (a wrong layer, wedge or table entry shows as a bin off by many standard errors).
    #[test]
    fn ziggurat_histogram_follows_the_normal_density() {
        let mut g = Gaussian::with_method(4, NormalMethod::Ziggurat);
        let n = 2_000_000usize;
        let mut bins = [0usize; 60];
        for _ in 0..n {
            let x = g.standard();
            if x.abs() < 3.0 {
                bins[((x + 3.0) * 10.0) as usize] += 1;
            }
        }
        // Φ from libm's `erf` (double precision).
        let phi = |z: f64| 0.5 * (1.0 + libm::erf(z / core::f64::consts::SQRT_2));
        let mut chi2 = 0.0f64;
        for (k, &c) in bins.iter().enumerate() {
            let lo = -3.0 + 0.1 * k as f64;
            let expect = n as f64 * (phi(lo + 0.1) - phi(lo));
            chi2 += (c as f64 - expect).powi(2) / expect;
        }
        assert!(chi2 < 98.3, "chi-square {chi2} over 59 degrees of freedom");
    }

    /// The ziggurat through `fill` and `fill_vec2` gives the numbers of `standard`, bit for
    /// bit, and reseeding keeps the method.
    #[test]
    fn ziggurat_fill_equals_repeated_standard_and_reseed_keeps_it() {
        let mut a = Gaussian::with_method(9, NormalMethod::Ziggurat);
        let mut b = Gaussian::with_method(9, NormalMethod::Ziggurat);
        let mut buf = [0.0f32; 300];
        for n in [0usize, 1, 2, 33, 300, 7] {
            a.fill(&mut buf[..n]);
            for (k, x) in buf[..n].iter().enumerate() {
                assert_eq!(x.to_bits(), b.standard().to_bits(), "len {n} index {k}");
            }
        }
        let mut v = [Vec2::zeros(); 40];
        a.fill_vec2(&mut v);
        for e in v {
            assert_eq!((e.x.to_bits(), e.y.to_bits()), (b.standard().to_bits(), b.standard().to_bits()));
        }
        a.reseed(9);
        assert_eq!(a.method(), NormalMethod::Ziggurat);
        let mut c = Gaussian::with_method(9, NormalMethod::Ziggurat);
        let mut polar = Gaussian::new(9);
        let (za, zc, zp) = (a.standard(), c.standard(), polar.standard());
        assert_eq!(za.to_bits(), zc.to_bits());
        assert_ne!(za.to_bits(), zp.to_bits(), "the two methods give different streams");
    }

    /// The ziggurat's streams are independent: the correlation of draws 1 to 2·STREAMS apart
    /// (within a block, and between the same stream's draws in successive blocks) stays within
    /// five standard errors of 0 over 10⁶ draws; streams seeded alike would show at lag 1.
    #[test]
    fn ziggurat_streams_are_uncorrelated() {
        const LAGS: usize = 2 * ZIGGURAT_STREAMS;
        let mut g = Gaussian::with_method(13, NormalMethod::Ziggurat);
        let n = 1usize << 20;
        // The last LAGS draws, newest at `(k − 1) % LAGS`.
        let (mut ring, mut sums) = ([0.0f64; LAGS], [0.0f64; LAGS + 1]);
        for k in 0..n {
            let x = g.standard() as f64;
            for lag in 1..=LAGS.min(k) {
                sums[lag] += x * ring[(k - lag) % LAGS];
            }
            ring[k % LAGS] = x;
        }
        for (lag, s) in sums.iter().enumerate().skip(1) {
            let c = s / n as f64;
            assert!(c.abs() < 5.0 / (n as f64).sqrt(), "lag {lag}: correlation {c}");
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

//! The Marsaglia–Tsang ziggurat for N(0, 1) draws, over interleaved xoshiro128++ streams.
//!
//! 128 layers of equal area v under the half-normal density f(x) = exp(−x²/2) (unnormalised),
//! the base strip reaching out to the tail at R ≈ 3.4426 (Marsaglia & Tsang, "The Ziggurat
//! Method for Generating Random Variables", J. Stat. Softw. 5(8), 2000). A word is split into
//! a layer index (bits 0–6), a sign (bit 7) and a 24-bit magnitude u (bits 8–31), so the
//! index and the magnitude never share bits. The draw is x = u·W[i]; when u < K[i] the point
//! lies inside the layer's inner rectangle and x is returned at once (97.2 % of words, mean
//! over the layers). Otherwise the wedge is tested against `libm::expf`, or, in the base
//! strip, Marsaglia's tail method with two `libm::logf` draws runs.
//!
//! Draws come in blocks of [`STREAMS`]: draw `k` of a block is the next draw of stream `k`, an
//! xoshiro128++ generator of its own, so the fast path of a whole block is one vector step of
//! the eight generators (structure of arrays) and lane-wise arithmetic, and a word that falls
//! outside its rectangle takes the further words it needs from its own stream only. The
//! numbers depend on the seed alone, not on the vector width: a Cortex-M runs the same lanes
//! one after the other.
//!
//! Integer arithmetic, one correctly rounded `f32` multiply and `libm` only: the same words
//! give the same bits on every target. The tables are literals (1.5 KiB of flash), checked
//! against their definition by `tables_follow_their_definition`.

use super::{splitmix64, unit, unit_open0, xoshiro_step};

/// Number of layers (including the base strip).
const LAYERS: usize = 128;

/// Start of the tail: x_127, the width of the outermost rectangle.
const R: f32 = 3.442_619_8;

/// Interleaved streams, and so draws per block.
pub const STREAMS: usize = 8;

/// [`STREAMS`] xoshiro128++ generators, structure of arrays: `s[k][l]` is word `k` of the
/// state of stream `l`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Streams {
    s: [[u32; STREAMS]; 4],
}

impl Streams {
    /// All-zero states: a placeholder that is never drawn from (a polar-method source).
    pub(super) const UNUSED: Self = Self { s: [[0; STREAMS]; 4] };

    /// Streams seeded one after the other from the SplitMix64 sequence at `sm` (two outputs
    /// each, as [`super::Xoshiro128pp::from_u64`] takes them; never the all-zero state).
    #[allow(clippy::needless_range_loop)] // `l` indexes the inner axis of `s`
    pub(super) fn from_splitmix(sm: &mut u64) -> Self {
        let mut s = [[0u32; STREAMS]; 4];
        for l in 0..STREAMS {
            let (a, b) = (splitmix64(sm), splitmix64(sm));
            let mut st = [a as u32, (a >> 32) as u32, b as u32, (b >> 32) as u32];
            if st == [0; 4] {
                st[0] = 1;
            }
            for (k, w) in st.into_iter().enumerate() {
                s[k][l] = w;
            }
        }
        Self { s }
    }

    /// The next word of every stream (one vector step of xoshiro128++).
    #[inline(always)]
    fn next_words(&mut self) -> [u32; STREAMS] {
        let [s0, s1, s2, s3] = &mut self.s;
        let mut out = [0u32; STREAMS];
        for l in 0..STREAMS {
            out[l] = xoshiro_step(&mut s0[l], &mut s1[l], &mut s2[l], &mut s3[l]);
        }
        out
    }

    /// The next word of stream `l` alone (`l < STREAMS`).
    fn next_word(&mut self, l: usize) -> u32 {
        let [s0, s1, s2, s3] = &mut self.s;
        xoshiro_step(&mut s0[l], &mut s1[l], &mut s2[l], &mut s3[l])
    }

    /// A uniform in (0, 1] with 24 bits from stream `l`.
    fn uniform_open0(&mut self, l: usize) -> f32 {
        unit_open0(self.next_word(l))
    }

    /// The next draw of every stream: [`STREAMS`] draws from N(0, 1), each finite with
    /// |x| < 8.3 (the tail's largest value is R + ln(2²⁴)/R).
    #[inline]
    pub(super) fn block(&mut self) -> [f32; STREAMS] {
        let w = self.next_words();
        let mut out = [0.0f32; STREAMS];
        let mut inside = true;
        for l in 0..STREAMS {
            let i = (w[l] & 0x7f) as usize;
            let u = w[l] >> 8;
            // u < 2²⁴ converts exactly, and as a signed integer it converts lane-wise.
            out[l] = with_sign((u as i32) as f32 * W[i], w[l]);
            inside &= u < K[i];
        }
        if !inside {
            for l in 0..STREAMS {
                let i = (w[l] & 0x7f) as usize;
                if (w[l] >> 8) >= K[i] {
                    out[l] = self.outside_inner(l, w[l]);
                }
            }
        }
        out
    }

    /// Stream `l`'s draw for a word `w` whose point is outside its layer's inner rectangle
    /// (2.8 % of words): the wedge test, the tail, and the stream's next words until one is
    /// accepted.
    #[cold]
    #[inline(never)]
    fn outside_inner(&mut self, l: usize, mut w: u32) -> f32 {
        loop {
            let i = (w & 0x7f) as usize;
            let u = w >> 8;
            let x = (u as i32) as f32 * W[i];
            if u < K[i] {
                return with_sign(x, w);
            }
            if i == 0 {
                // Base strip beyond R: Marsaglia's tail, accepted with probability ≈ 0.92 a try.
                loop {
                    let a = -libm::logf(self.uniform_open0(l)) * (1.0 / R);
                    let b = -libm::logf(self.uniform_open0(l));
                    if b + b >= a * a {
                        return with_sign(R + a, w);
                    }
                }
            }
            // Wedge between f(x_i) and f(x_{i−1}); layer 1's upper edge is f(0) = 1 (F[0]).
            let (lo, hi) = (F[i], F[i - 1]);
            let v = unit(self.next_word(l));
            if lo + v * (hi - lo) < libm::expf(-0.5 * x * x) {
                return with_sign(x, w);
            }
            w = self.next_word(l);
        }
    }
}

/// `x` (≥ 0) with the sign bit of the word that drew it (bit 7).
#[inline(always)]
fn with_sign(x: f32, w: u32) -> f32 {
    f32::from_bits(x.to_bits() | ((w & 0x80) << 24))
}

// Generated from the definition below (`tables_follow_their_definition` recomputes them):
// x_127 = R, v = 9.91256303526217e−3, x_{i−1} = sqrt(−2 ln(v/x_i + f(x_i))), the base strip's
// pseudo-width q = v/f(R) in slot 0.
/// Fast-path bound of each layer: ⌊2²⁴·x_{i−1}/x_i⌋ (slot 0: ⌊2²⁴·R/q⌋; layer 1: 0).
const K: [u32; LAYERS] = [
    15555140, 0, 12590646, 14272655, 14988941, 15384586, 15635011, 15807563, 15933579, 16029596, 16105157, 16166149,
    16216401, 16258510, 16294297, 16325080, 16351833, 16375293, 16396028, 16414481, 16431004, 16445882, 16459345,
    16471580, 16482746, 16492973, 16502371, 16511033, 16519041, 16526461, 16533355, 16539771, 16545757, 16551350,
    16556586, 16561495, 16566103, 16570436, 16574514, 16578356, 16581979, 16585400, 16588632, 16591687, 16594578,
    16597313, 16599904, 16602357, 16604681, 16606884, 16608971, 16610948, 16612821, 16614596, 16616275, 16617864,
    16619366, 16620785, 16622124, 16623386, 16624574, 16625689, 16626734, 16627712, 16628623, 16629469, 16630252,
    16630973, 16631633, 16632232, 16632772, 16633253, 16633676, 16634040, 16634345, 16634592, 16634780, 16634909,
    16634978, 16634986, 16634933, 16634816, 16634636, 16634389, 16634074, 16633688, 16633230, 16632697, 16632084,
    16631389, 16630608, 16629736, 16628767, 16627697, 16626519, 16625225, 16623807, 16622256, 16620562, 16618713,
    16616695, 16614493, 16612090, 16609464, 16606592, 16603448, 16599998, 16596205, 16592024, 16587401, 16582272,
    16576558, 16570162, 16562964, 16554811, 16545510, 16534808, 16522367, 16507732, 16490264, 16469044, 16442689,
    16409025, 16364393, 16302110, 16208407, 16049218, 15707337,
];
/// Width of each layer over 2²⁴: x_i/2²⁴ (slot 0: q/2²⁴).
const W: [f32; LAYERS] = [
    2.2131718e-7,
    1.6231589e-8,
    2.1628823e-8,
    2.542424e-8,
    2.8457512e-8,
    3.103352e-8,
    3.3300648e-8,
    3.5343344e-8,
    3.7214672e-8,
    3.895036e-8,
    4.057574e-8,
    4.2109466e-8,
    4.3565745e-8,
    4.495565e-8,
    4.628801e-8,
    4.7569994e-8,
    4.8807497e-8,
    5.000545e-8,
    5.1168016e-8,
    5.2298752e-8,
    5.3400715e-8,
    5.4476573e-8,
    5.5528652e-8,
    5.6559003e-8,
    5.7569448e-8,
    5.856161e-8,
    5.9536948e-8,
    6.0496774e-8,
    6.144227e-8,
    6.2374525e-8,
    6.329453e-8,
    6.420318e-8,
    6.510132e-8,
    6.598971e-8,
    6.686908e-8,
    6.7740075e-8,
    6.860333e-8,
    6.945942e-8,
    7.0308886e-8,
    7.115225e-8,
    7.199e-8,
    7.282259e-8,
    7.365045e-8,
    7.447401e-8,
    7.5293656e-8,
    7.6109785e-8,
    7.692275e-8,
    7.773291e-8,
    7.854061e-8,
    7.934618e-8,
    8.014993e-8,
    8.09522e-8,
    8.1753264e-8,
    8.255345e-8,
    8.335304e-8,
    8.4152326e-8,
    8.4951594e-8,
    8.575113e-8,
    8.6551225e-8,
    8.7352156e-8,
    8.8154195e-8,
    8.8957634e-8,
    8.976275e-8,
    9.056983e-8,
    9.137916e-8,
    9.219103e-8,
    9.300573e-8,
    9.3823566e-8,
    9.464484e-8,
    9.546986e-8,
    9.629894e-8,
    9.7132414e-8,
    9.797061e-8,
    9.8813885e-8,
    9.9662586e-8,
    1.00517084e-7,
    1.01377765e-7,
    1.0224502e-7,
    1.0311926e-7,
    1.0400093e-7,
    1.0489048e-7,
    1.05788374e-7,
    1.0669511e-7,
    1.0761123e-7,
    1.0853726e-7,
    1.09473795e-7,
    1.10421446e-7,
    1.11380885e-7,
    1.12352794e-7,
    1.1333791e-7,
    1.1433705e-7,
    1.15351035e-7,
    1.163808e-7,
    1.17427305e-7,
    1.1849163e-7,
    1.1957489e-7,
    1.2067837e-7,
    1.2180338e-7,
    1.229514e-7,
    1.2412407e-7,
    1.2532313e-7,
    1.2655053e-7,
    1.2780846e-7,
    1.2909929e-7,
    1.3042572e-7,
    1.3179073e-7,
    1.3319769e-7,
    1.3465045e-7,
    1.3615335e-7,
    1.3771138e-7,
    1.3933034e-7,
    1.4101693e-7,
    1.4277902e-7,
    1.4462594e-7,
    1.4656891e-7,
    1.4862147e-7,
    1.5080033e-7,
    1.5312634e-7,
    1.5562607e-7,
    1.5833416e-7,
    1.6129694e-7,
    1.6457852e-7,
    1.6827138e-7,
    1.7251635e-7,
    1.7754414e-7,
    1.8377476e-7,
    1.9211083e-7,
    2.0519613e-7,
];
/// The density at each layer's lower edge: f(x_i) (slot 0: f(0) = 1, the top layer's upper edge).
const F: [f32; LAYERS] = [
    1.0,
    9.635997e-1,
    9.362827e-1,
    9.130436e-1,
    8.9228165e-1,
    8.7324303e-1,
    8.555006e-1,
    8.387836e-1,
    8.229072e-1,
    8.077383e-1,
    7.93177e-1,
    7.791461e-1,
    7.655842e-1,
    7.524416e-1,
    7.3967725e-1,
    7.272569e-1,
    7.151515e-1,
    7.033361e-1,
    6.9178915e-1,
    6.8049186e-1,
    6.694277e-1,
    6.58582e-1,
    6.479418e-1,
    6.3749546e-1,
    6.272325e-1,
    6.171434e-1,
    6.072195e-1,
    5.974532e-1,
    5.8783704e-1,
    5.783647e-1,
    5.6903e-1,
    5.598274e-1,
    5.507518e-1,
    5.4179835e-1,
    5.329627e-1,
    5.2424055e-1,
    5.156282e-1,
    5.0712204e-1,
    4.9871865e-1,
    4.9041483e-1,
    4.8220766e-1,
    4.740943e-1,
    4.6607214e-1,
    4.581387e-1,
    4.5029163e-1,
    4.4252872e-1,
    4.3484783e-1,
    4.27247e-1,
    4.1972435e-1,
    4.1227803e-1,
    4.0490642e-1,
    3.9760786e-1,
    3.903808e-1,
    3.832238e-1,
    3.7613547e-1,
    3.6911446e-1,
    3.621595e-1,
    3.5526937e-1,
    3.4844297e-1,
    3.4167916e-1,
    3.3497685e-1,
    3.283351e-1,
    3.217529e-1,
    3.152294e-1,
    3.0876362e-1,
    3.0235484e-1,
    2.9600215e-1,
    2.8970486e-1,
    2.834622e-1,
    2.772735e-1,
    2.7113807e-1,
    2.650553e-1,
    2.5902456e-1,
    2.530453e-1,
    2.4711695e-1,
    2.41239e-1,
    2.3541094e-1,
    2.2963232e-1,
    2.239027e-1,
    2.1822165e-1,
    2.1258877e-1,
    2.0700371e-1,
    2.0146611e-1,
    1.9597565e-1,
    1.9053204e-1,
    1.8513499e-1,
    1.7978427e-1,
    1.7447963e-1,
    1.692209e-1,
    1.6400786e-1,
    1.5884037e-1,
    1.5371831e-1,
    1.4864157e-1,
    1.4361008e-1,
    1.3862377e-1,
    1.3368265e-1,
    1.2878671e-1,
    1.2393598e-1,
    1.19130544e-1,
    1.1437051e-1,
    1.0965602e-1,
    1.04987256e-1,
    1.0036444e-1,
    9.5787846e-2,
    9.12578e-2,
    8.677467e-2,
    8.23389e-2,
    7.7950984e-2,
    7.3611505e-2,
    6.932112e-2,
    6.508058e-2,
    6.089077e-2,
    5.6752663e-2,
    5.26674e-2,
    4.8636295e-2,
    4.4660863e-2,
    4.0742867e-2,
    3.688439e-2,
    3.3087887e-2,
    2.9356318e-2,
    2.5693292e-2,
    2.2103304e-2,
    1.8592102e-2,
    1.5167298e-2,
    1.1839478e-2,
    8.624485e-3,
    5.548995e-3,
    2.6696292e-3,
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Xoshiro128pp;

    /// The textbook ziggurat on one scalar generator, written out apart from the block code.
    fn scalar_draw(rng: &mut Xoshiro128pp) -> f32 {
        loop {
            let w = rng.next_word();
            let (i, u) = ((w & 0x7f) as usize, w >> 8);
            let sign = if w & 0x80 != 0 { -1.0f32 } else { 1.0 };
            let x = u as f32 * W[i];
            if u < K[i] {
                return sign * x;
            }
            if i == 0 {
                loop {
                    let a = -libm::logf(rng.uniform_open0()) * (1.0 / R);
                    let b = -libm::logf(rng.uniform_open0());
                    if 2.0 * b >= a * a {
                        return sign * (R + a);
                    }
                }
            }
            if F[i] + rng.uniform(0.0, 1.0) * (F[i - 1] - F[i]) < libm::expf(-0.5 * x * x) {
                return sign * x;
            }
        }
    }

    /// Lane `l` of every block is stream `l`'s textbook ziggurat draw, bit for bit (the
    /// vector fast path, each lane's wedge and tail, and the seeding), over 10⁵ blocks.
    #[test]
    fn blocks_are_eight_scalar_ziggurats() {
        let seed = 77u64;
        let mut sm = seed;
        let mut streams = Streams::from_splitmix(&mut sm);
        let mut sm = seed;
        // Each generator's state, as `from_splitmix` lays it out.
        let mut scalar: [Xoshiro128pp; STREAMS] = core::array::from_fn(|_| {
            let (a, b) = (splitmix64(&mut sm), splitmix64(&mut sm));
            Xoshiro128pp { s: [a as u32, (a >> 32) as u32, b as u32, (b >> 32) as u32] }
        });
        let mut slow = 0;
        for _ in 0..100_000 {
            let block = streams.block();
            for (l, (z, r)) in block.iter().zip(scalar.iter_mut()).enumerate() {
                let before = r.clone();
                let want = scalar_draw(r);
                let mut once = before;
                once.next_word();
                slow += (once != *r) as usize;
                assert_eq!(z.to_bits(), want.to_bits(), "lane {l}");
            }
        }
        // About 2.8 % of the 8·10⁵ draws take the slow path: every lane's was exercised.
        assert!((15_000..30_000).contains(&slow), "{slow} slow draws");
    }

    /// The tables, recomputed in `f64` with `libm` from their definition and rounded once.
    #[test]
    fn tables_follow_their_definition() {
        let m1 = 16_777_216.0f64;
        let v = 9.912_563_035_262_17e-3f64;
        let mut x = 3.442_619_855_899f64;
        let f = |x: f64| libm::exp(-0.5 * x * x);
        let q = v / f(x);
        assert_eq!(R, x as f32);
        assert_eq!(K[0], (x / q * m1) as u32);
        assert_eq!(K[1], 0);
        assert_eq!(W[0], (q / m1) as f32);
        assert_eq!(W[127], (x / m1) as f32);
        assert_eq!(F[0], 1.0);
        assert_eq!(F[127], f(x) as f32);
        for i in (1..127).rev() {
            let inner = libm::sqrt(-2.0 * libm::log(v / x + f(x)));
            assert_eq!(K[i + 1], (inner / x * m1) as u32, "K[{}]", i + 1);
            x = inner;
            assert_eq!(W[i], (x / m1) as f32, "W[{i}]");
            assert_eq!(F[i], f(x) as f32, "F[{i}]");
        }
    }
}

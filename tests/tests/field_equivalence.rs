//! Core inference of the velocity fields against the candle forward pass they were trained
//! with, and int8 against f32.

use flowmppi_core::Vec2;
use flowmppi_core::prior::{Field, VelocityField};
use flowmppi_core::rng::Gaussian;
use flowmppi_host::train::config::Arch;
use flowmppi_host::train::testing::{blob_of, candle_eval, random_net, small_mlp, small_transformer};

fn inputs(len: usize, b: usize, seed: u64) -> (Vec<Vec2>, Vec2) {
    let mut g = Gaussian::new(seed);
    let z = (0..b * len).map(|_| Vec2::new(g.standard(), g.standard())).collect();
    (z, Vec2::new(0.4 + 0.2 * g.standard(), 0.3 * g.standard()))
}

/// max |a − b| / max(1, max |b|) over all outputs.
fn rel_err(a: &[Vec2], b: &[Vec2]) -> f32 {
    let scale = b.iter().map(|v| v.amax()).fold(1.0f32, f32::max);
    a.iter().zip(b).map(|(x, y)| (x - y).amax()).fold(0.0, f32::max) / scale
}

fn core_eval(f: &Field, z: &[Vec2], len: usize, goal: Vec2, tau: f32) -> Vec<Vec2> {
    core_eval_in(f, z, len, goal, tau, f.scratch_len(len))
}

/// With `scratch` floats of scratch: more than `scratch_len` lets an AVX-512 build evaluate
/// its wider groups of 32.
fn core_eval_in(f: &Field, z: &[Vec2], len: usize, goal: Vec2, tau: f32, scratch: usize) -> Vec<Vec2> {
    let mut out = vec![Vec2::zeros(); z.len()];
    let mut scratch = vec![0.0f32; scratch];
    f.eval_batch(z, len, goal, tau, &mut out, &mut scratch).unwrap();
    out
}

fn bits(v: &[Vec2]) -> Vec<(u32, u32)> {
    v.iter().map(|u| (u.x.to_bits(), u.y.to_bits())).collect()
}

fn check(arch: Arch, name: &str) {
    let (vm, net) = random_net(&arch, 3).unwrap();
    let blob32 = blob_of(&arch, &vm, false).unwrap();
    let blob8 = blob_of(&arch, &vm, true).unwrap();
    let f32m = Field::from_blob(&blob32).unwrap();
    let i8m = Field::from_blob(&blob8).unwrap();
    assert!(!f32m.is_int8() && i8m.is_int8());
    let mut worst = 0.0f32;
    let mut worst8 = 0.0f32;
    for (k, (len, b, tau)) in
        [(80, 11, 0.0), (80, 2, 0.93), (37, 9, 0.5), (10, 17, 0.98), (1, 3, 1.0), (24, 27, 0.7), (33, 59, 0.4)]
            .into_iter()
            .enumerate()
    {
        let (z, goal) = inputs(len, b, 100 + k as u64);
        let reference = candle_eval(&arch, &net, &z, len, goal, tau).unwrap();
        let ours = core_eval(&f32m, &z, len, goal, tau);
        let e = rel_err(&ours, &reference);
        worst = worst.max(e);
        assert!(e <= 1e-5, "{name} L={len} τ={tau}: core f32 vs candle relative error {e:e}");
        // The batch form (groups of 8 or 16 samples, groups of 8, then single samples: 27 is
        // all three where a group is 16) equals one-by-one evaluation bit for bit, f32 and int8.
        let q = core_eval(&i8m, &z, len, goal, tau);
        // And with room for AVX-512's groups of 32 (59 = 32 + 16 + 8 + 3), the same bits.
        let room = 4 * f32m.scratch_len(len);
        assert_eq!(bits(&core_eval_in(&f32m, &z, len, goal, tau, room)), bits(&ours), "{name}: wide groups, f32");
        assert_eq!(bits(&core_eval_in(&i8m, &z, len, goal, tau, room)), bits(&q), "{name}: wide groups, int8");
        for (s, chunk) in z.chunks_exact(len).enumerate() {
            let one = core_eval(&f32m, chunk, len, goal, tau);
            assert_eq!(one, ours[s * len..(s + 1) * len], "{name}: batch vs single");
            let one8 = core_eval(&i8m, chunk, len, goal, tau);
            assert_eq!(one8, q[s * len..(s + 1) * len], "{name}: int8 batch vs single");
        }
        let e8 = rel_err(&q, &reference);
        worst8 = worst8.max(e8);
        assert!(e8 <= 0.08, "{name} L={len}: int8 vs f32 relative error {e8}");
    }
    println!("{name}: core f32 vs candle max relative error {worst:e}; int8 vs f32 {worst8:e}");
}

#[test]
fn mlp_core_matches_candle() {
    check(small_mlp(), "mlp");
}

#[test]
fn transformer_core_matches_candle() {
    check(small_transformer(), "transformer");
}

#[test]
fn default_model_is_the_mlp_and_its_int8_copy_fits_the_budget() {
    let host = Field::from_blob(flowmppi_models::default_model()).unwrap();
    assert!(matches!(host, Field::Mlp(_)) && !host.is_int8());
    assert_eq!(flowmppi_host::planners::load_model(None).unwrap(), flowmppi_models::default_model());
    let f = Field::from_blob(flowmppi_models::mcu_model()).unwrap();
    assert!(matches!(f, Field::Mlp(_)) && f.is_int8());
    assert_eq!(f.param_count(), host.param_count(), "the same network");
    assert!(flowmppi_models::mcu_model().len() <= 512 * 1024);
    assert!(f.macs(80) <= 100_000, "{} multiply-adds at L = 80", f.macs(80));
    assert_eq!(f.max_len(), 80);
}

#[test]
fn shipped_models_int8_close_to_f32() {
    for (name, b8, b32) in flowmppi_models::ALL {
        let (f8, f32m) = (Field::from_blob(b8).unwrap(), Field::from_blob(b32).unwrap());
        let mut worst = 0.0f32;
        for (k, (len, tau)) in [(80, 0.0), (80, 0.9), (45, 0.5), (10, 0.98)].into_iter().enumerate() {
            let (mut z, _) = inputs(len, 4, 7 + k as u64);
            z.iter_mut().for_each(|v| *v *= 0.5);
            let goal = Vec2::new(0.1 * len as f32 * 0.12, 0.02);
            let a = core_eval(&f32m, &z, len, goal, tau);
            let b = core_eval(&f8, &z, len, goal, tau);
            worst = worst.max(rel_err(&b, &a));
        }
        println!("{name}: int8 vs f32 max relative error {worst:e}");
        assert!(worst <= 0.05, "{name}: int8 vs f32 relative error {worst}");
    }
}

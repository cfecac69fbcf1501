//! The model blob: round trip, and corrupt, truncated or mismatched blobs give the
//! [`BlobError`] that says what failed, without panicking; bad call arguments give their errors.

use flowmppi_core::prior::{Field, Mlp, Transformer, VelocityField, blob};
use flowmppi_core::rng::Xoshiro128pp;
use flowmppi_core::{BlobError, Error, Vec2};
use flowmppi_host::train::testing::{blob_of, random_net, small_mlp, small_transformer};

fn blobs() -> Vec<(&'static str, Vec<u8>)> {
    let mut v = Vec::new();
    for (name, arch) in [("mlp", small_mlp()), ("transformer", small_transformer())] {
        let (vm, _) = random_net(&arch, 5).unwrap();
        v.push((name, blob_of(&arch, &vm, false).unwrap()));
        v.push((name, blob_of(&arch, &vm, true).unwrap()));
    }
    v
}

fn reseal(b: &mut [u8]) {
    let n = b.len();
    let h = blob::fnv1a32(&b[..n - 4]);
    b[n - 4..].copy_from_slice(&h.to_le_bytes());
}

/// Loading must not panic; when it succeeds, evaluation must not panic either.
fn load_and_poke(b: &[u8]) -> Result<(), Error> {
    // `?` turns a `BlobError` into `Error::InvalidModel`.
    let f = Field::from_blob(b)?;
    let len = f.max_len().min(12);
    let z = vec![Vec2::new(0.1, -0.2); 2 * len];
    let mut out = vec![Vec2::zeros(); 2 * len];
    let mut s = vec![0.0f32; f.scratch_len(len)];
    f.eval_batch(&z, len, Vec2::new(0.5, 0.0), 0.5, &mut out, &mut s)?;
    Ok(())
}

#[test]
fn valid_blobs_load_with_the_right_architecture() {
    for (name, b) in blobs() {
        let f = Field::from_blob(&b).unwrap();
        match (name, &f) {
            ("mlp", Field::Mlp(_)) | ("transformer", Field::Transformer(_)) => {}
            _ => panic!("{name} loaded as the wrong architecture"),
        }
        assert_eq!(Mlp::from_blob(&b).is_ok(), name == "mlp");
        assert_eq!(Transformer::from_blob(&b).is_ok(), name == "transformer");
        load_and_poke(&b).unwrap();
    }
}

#[test]
fn every_truncation_is_rejected() {
    for (_, b) in blobs() {
        for n in 0..b.len() {
            assert_eq!(Field::from_blob(&b[..n]).err(), Some(BlobError::Length), "truncated to {n}");
        }
        let mut longer = b.clone();
        longer.push(0);
        assert_eq!(Field::from_blob(&longer).err(), Some(BlobError::Length));
    }
}

#[test]
fn flipped_bytes_are_caught_by_the_checksum() {
    let mut u = Xoshiro128pp::from_u64(9);
    for (_, b) in blobs() {
        for _ in 0..300 {
            let mut c = b.clone();
            let i = (u.next_word() as usize) % c.len();
            c[i] ^= 1 << (u.next_word() % 8);
            assert_eq!(Field::from_blob(&c).err(), Some(flip_reason(i)), "byte {i}");
        }
    }
}

/// The reason a single flipped byte at offset `i` is rejected with: the header fields checked
/// before the checksum name themselves, everything else fails the checksum.
fn flip_reason(i: usize) -> BlobError {
    match i {
        0..4 => BlobError::Magic,
        4..6 => BlobError::Version,
        8..12 => BlobError::Length,
        _ => BlobError::Checksum,
    }
}

/// Every single-byte change of a shipped blob is rejected. FNV-1a detects every one: each step
/// `h ← (h ⊕ b)·p` is a bijection of `h` for a fixed byte (p is odd), so two blobs that differ
/// in one byte reach different states there and stay different to the end. The test checks
/// every byte of the header and first records, and 4,000 random offsets of each blob, with a
/// random non-zero XOR; the zero padding of int8 records is covered by the same checksum (a
/// flip there is rejected, never loaded as the same weights).
#[test]
fn every_single_byte_flip_of_a_shipped_blob_is_rejected() {
    let mut u = Xoshiro128pp::from_u64(11);
    for (name, int8, f32) in flowmppi_models::ALL {
        for b in [*int8, *f32] {
            assert!(Field::from_blob(b).is_ok(), "{name} loads");
            let mut c = b.to_vec();
            let picks: Vec<usize> =
                (0..256.min(b.len())).chain((0..4000).map(|_| (u.next_word() as usize) % b.len())).collect();
            for i in picks {
                let x = (u.next_word() % 255 + 1) as u8;
                c[i] ^= x;
                assert_eq!(Field::from_blob(&c).err(), Some(flip_reason(i)), "{name}: byte {i} ^ {x:#x}");
                c[i] ^= x;
            }
        }
    }
}

#[test]
fn every_truncation_of_a_shipped_blob_is_rejected() {
    for (name, int8, _) in flowmppi_models::ALL {
        for n in (0..int8.len()).step_by(7).chain(int8.len() - 8..int8.len()) {
            assert_eq!(Field::from_blob(&int8[..n]).err(), Some(BlobError::Length), "{name} truncated to {n}");
        }
    }
}

#[test]
fn resealed_faults_name_their_reason() {
    let (_, b) = blobs().remove(1); // the int8 MLP
    let edit = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut c = b.clone();
        f(&mut c);
        reseal(&mut c);
        Field::from_blob(&c).err()
    };
    assert_eq!(edit(&|c| c[7] = 5), Some(BlobError::Format));
    assert_eq!(edit(&|c| c[16] = 0), Some(BlobError::Hyperparameters), "max_len 0");
    assert_eq!(edit(&|c| c[24..28].copy_from_slice(&40u32.to_le_bytes())), Some(BlobError::Capacity), "40 layers");
    let tensors = 16 + 4 * 4;
    assert_eq!(edit(&|c| c[tensors] ^= 1), Some(BlobError::TensorCount));
    let first = tensors + 4;
    assert_eq!(edit(&|c| c[first] = blob::KIND_F32_MATRIX), Some(BlobError::Kind));
    assert_eq!(edit(&|c| c[first + 1] = 1), Some(BlobError::Padding));
    assert_eq!(edit(&|c| c[first + 4] ^= 1), Some(BlobError::Shape));
    assert_eq!(edit(&|c| c[first + 12..first + 16].copy_from_slice(&f32::NAN.to_le_bytes())), Some(BlobError::Scale));
    let trailing = |c: &mut Vec<u8>| {
        let n = c.len();
        c.splice(n - 4..n - 4, [0u8; 4]);
        let total = c.len() as u32;
        c[8..12].copy_from_slice(&total.to_le_bytes());
    };
    assert_eq!(edit(&trailing), Some(BlobError::Trailing));
    let short = |c: &mut Vec<u8>| {
        let n = c.len();
        c.drain(n - 12..n - 4);
        let total = c.len() as u32;
        c[8..12].copy_from_slice(&total.to_le_bytes());
    };
    assert_eq!(edit(&short), Some(BlobError::Truncated));
    // The core's planners see the same fault as `Error::InvalidModel`.
    assert_eq!(Error::from(BlobError::Checksum), Error::InvalidModel(BlobError::Checksum));
}

#[test]
fn resealed_corruption_of_the_header_and_records_never_panics() {
    let mut u = Xoshiro128pp::from_u64(10);
    for (_, b) in blobs() {
        // Every byte of the header and of the first records, every value class.
        for i in 0..b.len().min(200) {
            for v in [0u8, 1, 2, 3, 0x7f, 0x80, 0xff, b[i].wrapping_add(1)] {
                let mut c = b.clone();
                c[i] = v;
                reseal(&mut c);
                let _ = load_and_poke(&c);
            }
        }
        // Random corruption anywhere, resealed: shapes and kinds are checked, weights are data.
        for _ in 0..500 {
            let mut c = b.clone();
            let i = (u.next_word() as usize) % (c.len() - 4);
            c[i] = u.next_word() as u8;
            reseal(&mut c);
            let _ = load_and_poke(&c);
        }
    }
    // A wrong architecture tag or version is rejected outright.
    let (_, mut b) = blobs().remove(0);
    b[6] = 9;
    reseal(&mut b);
    assert_eq!(Field::from_blob(&b).err(), Some(BlobError::Architecture));
    b[6] = blob::ARCH_TRANSFORMER; // MLP body under a transformer tag: 4 hyper-parameters, not 7
    reseal(&mut b);
    assert_eq!(Field::from_blob(&b).err(), Some(BlobError::Hyperparameters));
    b[6] = blob::ARCH_MLP;
    b[4] = 2;
    reseal(&mut b);
    assert_eq!(Field::from_blob(&b).err(), Some(BlobError::Version));
}

#[test]
fn bad_arguments_give_errors() {
    for (_, b) in blobs() {
        let f = Field::from_blob(&b).unwrap();
        let len = 10;
        let z = vec![Vec2::zeros(); 3 * len];
        let mut out = vec![Vec2::zeros(); 3 * len];
        let mut s = vec![0.0f32; f.scratch_len(len)];
        let g = Vec2::new(0.3, 0.0);
        assert_eq!(f.eval_batch(&z, 0, g, 0.5, &mut out, &mut s), Err(Error::EmptySequence));
        assert_eq!(f.eval_batch(&z, 7, g, 0.5, &mut out, &mut s), Err(Error::BufferTooSmall));
        assert_eq!(f.eval_batch(&z, len, g, 0.5, &mut out[1..], &mut s), Err(Error::BufferTooSmall));
        let short = f.scratch_len(len) - 1;
        assert_eq!(f.eval_batch(&z, len, g, 0.5, &mut out, &mut s[..short]), Err(Error::BufferTooSmall));
        assert_eq!(f.eval_batch(&z, len, g, f32::NAN, &mut out, &mut s), Err(Error::NonFiniteInput));
        assert_eq!(
            f.eval_batch(&z, len, Vec2::new(f32::INFINITY, 0.0), 0.5, &mut out, &mut s),
            Err(Error::NonFiniteInput)
        );
        let long = vec![Vec2::zeros(); f.max_len() + 1];
        let mut lo = long.clone();
        let mut s2 = vec![0.0f32; f.scratch_len(f.max_len() + 1)];
        assert_eq!(f.eval(&long, g, 0.5, &mut lo, &mut s2), Err(Error::SequenceTooLong));
        assert_eq!(f.eval_batch(&z, len, g, 0.5, &mut out, &mut s), Ok(()));
    }
}

#[test]
fn tensor_specs_agree_with_the_parser() {
    for (name, b) in blobs() {
        let f = Field::from_blob(&b).unwrap();
        let arch = if name == "mlp" { blob::ARCH_MLP } else { blob::ARCH_TRANSFORMER };
        let nh = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
        let hp: Vec<u32> = (0..nh).map(|i| u32::from_le_bytes(b[16 + 4 * i..20 + 4 * i].try_into().unwrap())).collect();
        let mut params = 0usize;
        blob::tensor_specs(arch, &hp, |s| params += (s.rows * s.cols) as usize).unwrap();
        assert_eq!(params, f.param_count(), "{name}: param_count");
    }
}

/// The shipped model's sizes are constants: `blob::MLP_H128` matches the blob, and gives the
/// scratch the planners need without loading it.
#[test]
fn the_shipped_model_sizes_are_known_at_compile_time() {
    use flowmppi_core::planner::{CfmMcu, CfmPaper};
    for b in [flowmppi_models::MLP_H128_INT8, flowmppi_models::MLP_H128_F32] {
        let f = Field::from_blob(b).unwrap();
        let Field::Mlp(m) = &f else { panic!("mlp-h128 is an MLP") };
        assert_eq!(m.hparams(), blob::MLP_H128);
        for len in [1, 17, 40, 80] {
            assert_eq!(f.scratch_len(len), blob::MLP_H128.scratch_len(len), "len {len}");
        }
        assert_eq!(CfmMcu::scratch_needed(&f), blob::MLP_H128.scratch_len(80));
        assert_eq!(CfmPaper::scratch_needed(&f), blob::MLP_H128.scratch_len(80));
    }
    let t = Field::from_blob(flowmppi_models::TF_D32_INT8).unwrap();
    let Field::Transformer(tf) = &t else { panic!("tf-d32 is a transformer") };
    assert_eq!(t.scratch_len(80), tf.hparams().scratch_len(80));
    // The microcontroller planner's scratch, derived from the field's sample group: the sizes
    // its docs and memory-budget.md give (8 Ki floats on the M7; 16 Ki where AVX or AVX-512
    // evaluates 16 samples together).
    let want = if cfg!(any(target_feature = "avx512f", target_feature = "avx")) { 16384 } else { 8192 };
    assert_eq!(flowmppi_core::planner::MCU_FIELD_SCRATCH, want);
}

#[test]
fn a_diffusion_blob_declares_its_schedule_and_a_bad_one_is_rejected() {
    use flowmppi_core::prior::{DiffusionSchedule, Objective};
    use flowmppi_host::train::export::build_blob;
    use flowmppi_host::train::export::varmap_tensors;
    let arch = small_mlp();
    let (vm, _) = random_net(&arch, 5).unwrap();
    let tensors = varmap_tensors(&vm).unwrap();
    let flowmppi_host::train::config::Arch::Mlp(m) = arch else { unreachable!() };
    let base = [80, m.hidden as u32, m.layers as u32, m.n_freq as u32];
    let with = |extra: &[u32]| {
        let hp: Vec<u32> = base.iter().chain(extra).copied().collect();
        build_blob(blob::ARCH_MLP, &hp, &tensors, false).unwrap()
    };
    // Four hyper-parameters: a flow field; then code 1: an end-point flow field; code 2 with
    // T and s·10⁶: a diffusion model.
    assert_eq!(Field::from_blob(&with(&[])).unwrap().objective(), Objective::Flow);
    assert_eq!(Field::from_blob(&with(&[1])).unwrap().objective(), Objective::FlowEndpoint);
    load_and_poke(&with(&[1])).unwrap();
    let d = with(&[2, 1000, 8000]);
    assert_eq!(Field::from_blob(&d).unwrap().objective(), Objective::Diffusion(DiffusionSchedule::REFERENCE));
    load_and_poke(&d).unwrap();
    // Each shipped model declares what it was trained for.
    for (name, int8, f32) in flowmppi_models::ALL {
        for b in [*int8, *f32] {
            let o = Field::from_blob(b).unwrap().objective();
            match *name {
                "mlp-h128-ddpm" => assert_eq!(o, Objective::Diffusion(DiffusionSchedule::REFERENCE)),
                "mlp-h128-endpoint" => assert_eq!(o, Objective::FlowEndpoint),
                _ => assert_eq!(o, Objective::Flow, "{name}"),
            }
        }
    }
    // Unknown codes, codes with the wrong count, T = 0, s = 0 or s ≥ 1: not a model this core
    // reads (the exporter refuses to write them, so they are spliced into a flow blob's
    // header here and resealed).
    let flow = with(&[]);
    let bad: [&[u32]; 8] =
        [&[0], &[3], &[1, 0], &[2, 1000], &[2, 1000, 8000, 1], &[2, 0, 8000], &[2, 1000, 0], &[2, 1000, 1_000_000]];
    for extra in bad {
        let mut c = flow.clone();
        c.splice(32..32, extra.iter().flat_map(|x| x.to_le_bytes()));
        c[12..16].copy_from_slice(&(4 + extra.len() as u32).to_le_bytes());
        let total = c.len() as u32;
        c[8..12].copy_from_slice(&total.to_le_bytes());
        reseal(&mut c);
        assert_eq!(Field::from_blob(&c).err(), Some(BlobError::Hyperparameters), "{extra:?}");
    }
    // The same splice with a good schedule loads: the test edits what it means to.
    let mut c = flow.clone();
    c.splice(32..32, [2u32, 1000, 8000].iter().flat_map(|x| x.to_le_bytes()));
    c[12..16].copy_from_slice(&7u32.to_le_bytes());
    let total = c.len() as u32;
    c[8..12].copy_from_slice(&total.to_le_bytes());
    reseal(&mut c);
    assert_eq!(c, d);
}

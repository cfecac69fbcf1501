//! The model blob: round trip, and corrupt, truncated or mismatched blobs give
//! `Error::InvalidModel` without panicking; bad call arguments give their errors.

use flowmppi_core::field::{Field, Mlp, Transformer, VelocityField, blob};
use flowmppi_core::rng::Xoshiro128pp;
use flowmppi_core::{Error, Vec2};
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
            assert_eq!(Field::from_blob(&b[..n]).err(), Some(Error::InvalidModel), "truncated to {n}");
        }
        let mut longer = b.clone();
        longer.push(0);
        assert_eq!(Field::from_blob(&longer).err(), Some(Error::InvalidModel));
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
            assert_eq!(Field::from_blob(&c).err(), Some(Error::InvalidModel), "byte {i}");
        }
    }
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
    assert_eq!(Field::from_blob(&b).err(), Some(Error::InvalidModel));
    b[6] = blob::ARCH_TRANSFORMER; // MLP body under a transformer tag
    reseal(&mut b);
    assert_eq!(Field::from_blob(&b).err(), Some(Error::InvalidModel));
    b[6] = blob::ARCH_MLP;
    b[4] = 2;
    reseal(&mut b);
    assert_eq!(Field::from_blob(&b).err(), Some(Error::InvalidModel));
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
        assert_eq!(f.eval(&long, g, 0.5, &mut lo, &mut s2), Err(Error::InvalidConfig));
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

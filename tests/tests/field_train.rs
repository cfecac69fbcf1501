//! A tiny model trained for a few steps on synthetic windows: the loss falls, runs are
//! deterministic, and a resumed run continues bit for bit.

use flowmppi_host::scratch::ScratchDir;
use flowmppi_host::train::config::Config;
use flowmppi_host::train::synth::synthetic_windows;
use flowmppi_host::train::trainer::{RunOptions, run};

fn cfg(arch: &str) -> Config {
    Config::parse(&cfg_text(arch)).unwrap()
}

fn cfg_text(arch: &str) -> String {
    format!(
        r#"
name = "tiny-{arch}"
arch = "{arch}"
seed = 3
[mlp]
hidden = 32
layers = 2
n_freq = 4
[transformer]
d_model = 8
layers = 1
heads = 2
d_ff = 16
n_freq = 4
d_time = 8
[train]
steps = 400
batch = 64
lr = 3e-3
lr_final = 1e-3
warmup = 10
val_every = 20
checkpoint_every = 100
"#
    )
}

fn opts(dir: &std::path::Path, resume: bool, max_steps: Option<u64>) -> RunOptions {
    RunOptions { dir: dir.to_path_buf(), resume, progress: false, max_steps, max_minutes: None }
}

#[test]
fn loss_falls_and_training_is_deterministic() {
    let ws = synthetic_windows(600, 4);
    let base = ScratchDir::new("train-test").unwrap();
    for arch in ["mlp", "transformer"] {
        let c = cfg(arch);
        let steps = if arch == "mlp" { 400 } else { 100 };
        let a = base.join(format!("{arch}-a"));
        let st = run(&c, &ws, &opts(&a, false, Some(steps))).unwrap();
        let first = st.history.first().unwrap().2;
        let last = st.history.last().unwrap().2;
        println!("{arch}: validation loss {first:.4} -> {last:.4}");
        assert!(last < first * 0.8, "{arch}: validation loss did not fall: {first} -> {last}");
        if arch == "mlp" {
            // Same seed, same bits; split in two sessions, same bits.
            let b = base.join("mlp-b");
            run(&c, &ws, &opts(&b, false, Some(150))).unwrap();
            run(&c, &ws, &opts(&b, true, Some(250))).unwrap();
            let wa = std::fs::read(a.join("model.safetensors")).unwrap();
            let wb = std::fs::read(b.join("model.safetensors")).unwrap();
            assert!(wa == wb, "resumed run differs from an uninterrupted one");
        }
    }
}

#[test]
fn a_moving_average_resumes_bit_for_bit_and_leaves_the_training_alone() {
    let ws = synthetic_windows(600, 4);
    let base = ScratchDir::new("train-ema").unwrap();
    let plain = cfg("mlp");
    let with =
        Config::parse(&cfg_text("mlp").replace("checkpoint_every = 100", "checkpoint_every = 100\nema_decay = 0.99"))
            .unwrap();
    let (p, a, b) = (base.join("plain"), base.join("ema-a"), base.join("ema-b"));
    run(&plain, &ws, &opts(&p, false, Some(200))).unwrap();
    let st = run(&with, &ws, &opts(&a, false, Some(200))).unwrap();
    run(&with, &ws, &opts(&b, false, Some(70))).unwrap();
    run(&with, &ws, &opts(&b, true, Some(130))).unwrap();
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert!(read(&p, "model.safetensors") == read(&a, "model.safetensors"), "the average changed the training");
    assert!(!p.join("ema.safetensors").exists(), "ema_decay = 0 keeps no average");
    assert!(read(&a, "ema.safetensors") == read(&b, "ema.safetensors"), "resumed average differs");
    assert!(read(&a, "ema.safetensors") != read(&a, "model.safetensors"), "the average is the weights");
    // Validated at every validation, and (with these few steps) not far from the weights.
    assert_eq!(st.ema_history.len(), st.history.len());
    let (v, e) = (st.history.last().unwrap().2, st.ema_history.last().unwrap().1);
    assert!(e.is_finite() && e < 2.0 * v, "average's validation loss {e} against {v}");
    // A run trained without an average cannot be resumed with one.
    let err = run(&with, &ws, &opts(&p, true, Some(10))).err().unwrap().to_string();
    assert!(err.contains("ema_decay") && err.contains("ema.safetensors"), "{err}");
    // Nor a run trained with one resumed without (its average would go stale).
    let err = run(&plain, &ws, &opts(&a, true, Some(10))).err().unwrap().to_string();
    assert!(err.contains("ema_decay = 0") && err.contains("stale"), "{err}");
    // Out of range values are refused by name.
    for bad in ["1.0", "-0.1", "nan"] {
        let t =
            cfg_text("mlp").replace("checkpoint_every = 100", &format!("checkpoint_every = 100\nema_decay = {bad}"));
        let err = format!("{:#}", Config::parse(&t).err().unwrap());
        assert!(err.contains("train.ema_decay"), "{bad}: {err}");
    }
}

#[test]
fn a_diffusion_objective_trains_exports_a_tagged_blob_and_denoises_toward_the_data() {
    use flowmppi_core::prior::{DiffusionSchedule, Field, Objective, VelocityField};
    use flowmppi_host::train::check::sample;
    // The tiny MLP of the test above, with the diffusion objective (a top-level key, so first).
    let s = format!("objective = \"ddpm-x0\"\n{}[diffusion]\nsteps = 1000\ncosine_s = 0.008\n", cfg_text("mlp"));
    let c = Config::parse(&s).unwrap();
    assert_eq!(c.objective().unwrap(), Objective::Diffusion(DiffusionSchedule::REFERENCE));
    let (_, hp) = c.blob_hparams().unwrap();
    assert_eq!(&hp[4..], &[2, 1000, 8000]);
    let ws = synthetic_windows(600, 4);
    let dir = ScratchDir::new("train-ddpm").unwrap();
    let st = run(&c, &ws, &opts(&dir, false, None)).unwrap();
    let (first, last) = (st.history.first().unwrap().2, st.history.last().unwrap().2);
    assert!(last < first * 0.8, "validation loss did not fall: {first} -> {last}");
    // Exported (as `flowmppi export` does), the blob says it is a diffusion model, and DDIM
    // from noise lands near the synthetic data's speeds (scaled ≈ 0.13), far from the noise's
    // (|ε| ≈ 1.25).
    let tensors = flowmppi_host::train::export::checkpoint_tensors(&c, &dir.join("model.safetensors")).unwrap();
    drop(dir);
    let tagged =
        flowmppi_host::train::export::build_blob(flowmppi_core::prior::blob::ARCH_MLP, &hp, &tensors, false).unwrap();
    let f = Field::from_blob(&tagged).unwrap();
    assert!(matches!(f.objective(), Objective::Diffusion(_)));
    let z = sample(&f, 20, flowmppi_core::Vec2::new(0.26, 0.0), 16, &[0.0; 11], 5).unwrap();
    let mean_speed = z.iter().map(|u| u.norm()).sum::<f32>() / z.len() as f32;
    assert!(mean_speed < 0.4, "DDIM samples still look like noise: mean |u| {mean_speed}");
}

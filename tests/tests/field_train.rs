//! A tiny model trained for a few steps on synthetic windows: the loss falls, runs are
//! deterministic, and a resumed run continues bit for bit.

use flowmppi_host::train::config::Config;
use flowmppi_host::train::synth::synthetic_windows;
use flowmppi_host::train::trainer::{RunOptions, run};

fn cfg(arch: &str) -> Config {
    let s = format!(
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
    );
    Config::parse(&s).unwrap()
}

fn opts(dir: &std::path::Path, resume: bool, max_steps: Option<u64>) -> RunOptions {
    RunOptions { dir: dir.to_path_buf(), resume, progress: false, max_steps, max_minutes: None }
}

#[test]
fn loss_falls_and_training_is_deterministic() {
    let ws = synthetic_windows(600, 4);
    let base = std::env::temp_dir().join(format!("fm-train-test-{}", std::process::id()));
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
    let _ = std::fs::remove_dir_all(&base);
}

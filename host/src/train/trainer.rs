//! The training loop: conditional flow matching (or x0-predicting diffusion) on training windows, AdamW, validation,
//! atomic checkpoints and exact resume.
//!
//! ## Determinism
//! Everything random (initial weights, which windows form a batch, the length L, flow times
//! τ, noise z0) comes from the core's portable xoshiro128++/Gaussian generators, seeded from
//! `(seed, step)`: step `s` draws the same batch whether or not the run was resumed. candle's
//! CPU kernels are deterministic with one thread (`RAYON_NUM_THREADS=1`, what our runs use):
//! two runs of the same config give the same loss bits, and a resumed run continues with the
//! bits an uninterrupted one would have (the optimiser moments are checkpointed too). With more
//! threads the matrix products split differently and the last bits may differ. The moving
//! average of `train.ema_decay` ([`super::ema`]) is checkpointed and resumed the same way, and
//! never feeds back into the trained weights.
//!
//! The validation split is in [`super::split`], the optimiser in [`super::optim`], the
//! checkpoints in [`super::checkpoint`].

pub use super::checkpoint::{CkptPaths, RunState, load_net, save_checkpoint};
use super::config::{Arch, Config, MAX_LEN, MIN_LEN};
use super::ema::{EMA_FILE, Ema};
use super::model::{Cond, Net};
pub use super::optim::{AdamW, lr_at};
pub use super::split::{MAX_SHIFT, groups, is_validation, split};
use crate::data::windows::TrainingWindow;
use crate::output::write_atomic_via;
use anyhow::{Result, bail};
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{VarBuilder, VarMap};
use flowmppi_core::prior::{Objective, SCALE};
use flowmppi_core::rng::{Gaussian, Xoshiro128pp};
use std::path::PathBuf;

/// Windows sorted by decreasing length: those of length ≥ L are a prefix.
pub struct Pool<'a> {
    sorted: Vec<&'a TrainingWindow>,
    /// `count[l]` = windows of length ≥ l.
    count: [usize; MAX_LEN + 1],
}

impl<'a> Pool<'a> {
    /// Builds the pool.
    pub fn new(ws: &[&'a TrainingWindow]) -> Self {
        let mut sorted: Vec<&TrainingWindow> = ws.to_vec();
        sorted.sort_by_key(|w| std::cmp::Reverse(w.vel.len()));
        let mut count = [0usize; MAX_LEN + 1];
        for (l, c) in count.iter_mut().enumerate() {
            *c = sorted.iter().filter(|w| w.vel.len() >= l).count();
        }
        Self { sorted, count }
    }

    /// Number of windows.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// `true` without windows.
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }
}

/// One training batch in model space.
pub struct Batch {
    /// Sequence length.
    pub len: usize,
    /// z_τ, (B, L, 2).
    pub z_tau: Tensor,
    /// Target z1 − z0, (B, L, 2).
    pub target: Tensor,
    /// Conditioning.
    pub cond: Cond,
}

/// Mixes a seed and a counter into one `u64` seed.
pub fn mix(seed: u64, a: u64, b: u64) -> u64 {
    let mut h = seed ^ 0x9E37_79B9_7F4A_7C15;
    for v in [a, b] {
        h ^= v.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h = h.rotate_left(27).wrapping_mul(0x94D0_49BB_1331_11EB);
    }
    h
}

/// Draws a batch: one L (from `len` or uniformly in 10..=80 among lengths some window has),
/// `batch` windows with replacement among those at least L long, τ ~ U(0,1), z0 ~ N(0, I).
///
/// For a flow objective the input is `z_τ = τ·z1 + (1−τ)·z0` and the target `z1 − z0` (an
/// end-point flow: `z1`). For a
/// diffusion objective τ is mapped to a noise level `t = ⌈(1−τ)·T⌉ ∈ 1..=T` (uniform), the
/// input is `x_t = √ᾱ_t·z1 + √(1−ᾱ_t)·z0`, the network's time input `1 − t/T`, and the
/// target `z1` itself (x0 prediction).
#[allow(clippy::too_many_arguments)]
pub fn draw_batch(
    pool: &Pool,
    arch: &Arch,
    objective: &Objective,
    batch: usize,
    seed: u64,
    len: Option<usize>,
    dev: &Device,
) -> Result<Batch> {
    let mut u = Xoshiro128pp::from_u64(seed);
    let mut g = Gaussian::new(mix(seed, 1, 0));
    let len = match len {
        Some(l) => l,
        None => {
            let longest = (MIN_LEN..=MAX_LEN).rev().find(|&l| pool.count[l] > 0).unwrap_or(MIN_LEN);
            MIN_LEN + (u.next_word() as usize) % (longest - MIN_LEN + 1)
        }
    };
    let n = pool.count[len.min(MAX_LEN)];
    if n == 0 {
        bail!("no training window is {len} steps long");
    }
    let mut zt = Vec::with_capacity(batch * len * 2);
    let mut tg = Vec::with_capacity(batch * len * 2);
    let mut goals = Vec::with_capacity(batch);
    let mut taus = Vec::with_capacity(batch);
    for _ in 0..batch {
        let w = pool.sorted[(u.next_word() as usize) % n];
        let mut tau = u.uniform(0.0, 1.0);
        // Diffusion: the noise level and its mixing coefficients (flow: unused).
        let (mut ca, mut cn) = (0.0f32, 0.0f32);
        if let Objective::Diffusion(s) = objective {
            let t = (((1.0 - tau) * s.steps as f32).ceil() as u32).clamp(1, s.steps);
            let a = s.alpha_bar(t);
            (ca, cn) = (a.sqrt(), (1.0 - a).sqrt());
            tau = s.flow_time(t);
        }
        let mut p = [0.0f32; 2];
        for v in &w.vel[..len] {
            let z1 = [v[0] / SCALE, v[1] / SCALE];
            p[0] += z1[0] * flowmppi_core::DT;
            p[1] += z1[1] * flowmppi_core::DT;
            for c in z1 {
                let z0 = g.standard();
                let (input, target) = match objective {
                    Objective::Flow => (tau * c + (1.0 - tau) * z0, c - z0),
                    Objective::FlowEndpoint => (tau * c + (1.0 - tau) * z0, c),
                    Objective::Diffusion(_) => (ca * c + cn * z0, c),
                };
                zt.push(input);
                tg.push(target);
            }
        }
        goals.push(p);
        taus.push(tau);
    }
    Ok(Batch {
        len,
        z_tau: Tensor::from_vec(zt, (batch, len, 2), dev)?,
        target: Tensor::from_vec(tg, (batch, len, 2), dev)?,
        cond: Cond::new(arch, &goals, &taus, len, dev)?,
    })
}

/// Flow-matching MSE of `net` on a batch.
pub fn batch_loss(net: &Net, b: &Batch) -> candle_core::Result<Tensor> {
    let pred = net.forward(&b.z_tau, &b.cond)?;
    (pred - &b.target)?.sqr()?.mean_all()
}

/// Names and variables of a VarMap, sorted by name.
pub fn sorted_vars(vm: &VarMap) -> Vec<(String, Var)> {
    let data = vm.data().lock().expect("varmap lock");
    let mut v: Vec<(String, Var)> = data.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// A new network with weights drawn from the seeded generator: weight matrices
/// U(±1/√fan_in) (PyTorch's default bound), biases 0, norms 1/0.
pub fn init_net(arch: &Arch, seed: u64, dev: &Device) -> Result<(VarMap, Net)> {
    let vm = VarMap::new();
    let vb = VarBuilder::from_varmap(&vm, DType::F32, dev);
    let net = Net::new(arch, vb)?;
    let mut u = Xoshiro128pp::from_u64(mix(seed, 0xFEED, 0));
    for (name, var) in sorted_vars(&vm) {
        let dims = var.dims().to_vec();
        let t = match dims.as_slice() {
            [o, i] => {
                let bound = 1.0 / (*i as f32).sqrt();
                let v: Vec<f32> = (0..o * i).map(|_| u.uniform(-bound, bound)).collect();
                Tensor::from_vec(v, (*o, *i), dev)?
            }
            [n] if name.ends_with("bias") => Tensor::zeros(*n, DType::F32, dev)?,
            [n] => Tensor::ones(*n, DType::F32, dev)?,
            _ => bail!("unexpected variable shape {dims:?} of {name}"),
        };
        var.set(&t)?;
    }
    Ok((vm, net))
}

/// Lengths of the fixed validation batches.
pub const VAL_LENS: [usize; 8] = [10, 20, 30, 40, 50, 60, 70, 80];

/// Mean loss (flow matching or x0 regression) on fixed validation batches (same draws every call).
#[allow(clippy::too_many_arguments)]
pub fn validate(
    net: &Net,
    pool: &Pool,
    arch: &Arch,
    objective: &Objective,
    seed: u64,
    batch: usize,
    dev: &Device,
) -> Result<f32> {
    let mut s = 0.0f32;
    let mut k = 0;
    for (i, &l) in VAL_LENS.iter().enumerate() {
        if pool.count[l] == 0 {
            continue;
        }
        let b = draw_batch(pool, arch, objective, batch, mix(seed, 0x7A1, i as u64), Some(l), dev)?;
        s += batch_loss(net, &b)?.to_scalar::<f32>()?;
        k += 1;
    }
    if k == 0 {
        bail!("validation split is empty");
    }
    Ok(s / k as f32)
}

/// Options of one training run.
pub struct RunOptions {
    /// Run directory (checkpoints, loss log).
    pub dir: PathBuf,
    /// Continue from the checkpoint in `dir`.
    pub resume: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Stop after this many steps in this session (tests), whatever the config says.
    pub max_steps: Option<u64>,
    /// Stop (with a checkpoint) after this many minutes of this session.
    pub max_minutes: Option<f64>,
}

/// Trains `cfg` on `windows`; returns the final state (also written to `dir`).
pub fn run(cfg: &Config, windows: &[TrainingWindow], o: &RunOptions) -> Result<RunState> {
    let dev = Device::Cpu;
    let arch = cfg.arch()?;
    let objective = cfg.objective()?;
    let tc = cfg.train;
    let (tr, va) = split(windows);
    let (pool, vpool) = (Pool::new(&tr), Pool::new(&va));
    if pool.is_empty() || vpool.is_empty() {
        bail!("need windows in both splits (train {}, validation {})", pool.len(), vpool.len());
    }
    let p = CkptPaths::new(&o.dir);
    let (vm, net, mut opt, mut st) = if o.resume && p.state.exists() {
        let st: RunState = toml::from_str(&std::fs::read_to_string(&p.state)?)?;
        let (vm, net) = load_net(&arch, &p.weights, &dev)?;
        let mut opt = AdamW::new(&vm, tc.weight_decay)?;
        opt.load(&candle_core::safetensors::load(&p.optim, &dev)?, st.step)?;
        (vm, net, opt, st)
    } else {
        let (vm, net) = init_net(&arch, cfg.seed, &dev)?;
        let opt = AdamW::new(&vm, tc.weight_decay)?;
        let st = RunState { n_train: pool.len(), n_val: vpool.len(), name: cfg.name.clone(), ..Default::default() };
        (vm, net, opt, st)
    };
    let d = tc.ema_decay;
    let mut ema = if d <= 0.0 {
        if o.resume && st.step > 0 && p.ema.exists() {
            bail!(
                "train.ema_decay = 0, but the checkpoint in {} keeps an average ({EMA_FILE}) that would go stale; resume with its decay",
                o.dir.display()
            );
        }
        None
    } else if o.resume && p.ema.exists() {
        Some(Ema::load(&vm, d, &p.ema, &dev)?)
    } else if st.step > 0 {
        bail!(
            "train.ema_decay = {d}, but the checkpoint in {} has no {EMA_FILE} (it was trained without an average)",
            o.dir.display()
        );
    } else {
        Some(Ema::new(&vm, d)?)
    };
    std::fs::create_dir_all(&o.dir)?;
    let end = match o.max_steps {
        Some(m) => (st.step + m).min(tc.steps),
        None => tc.steps,
    };
    let bar = if o.progress { indicatif::ProgressBar::new(tc.steps) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} eta {eta} {msg}")
            .expect("template")
            .progress_chars("=> "),
    );
    bar.set_position(st.step);
    let t0 = std::time::Instant::now();
    let secs0 = st.seconds;
    let (mut acc, mut nacc) = (0.0f64, 0u64);
    let mut last_val = st.history.last().map(|h| h.2).unwrap_or(f32::NAN);
    while st.step < end {
        let b = draw_batch(&pool, &arch, &objective, tc.batch, mix(cfg.seed, 0xBA7C, st.step), None, &dev)?;
        let loss = batch_loss(&net, &b)?;
        let lv = loss.to_scalar::<f32>()?;
        if !lv.is_finite() {
            bail!("loss became {lv} at step {}", st.step);
        }
        opt.step(&loss, lr_at(&tc, st.step))?;
        st.step += 1;
        if let Some(e) = ema.as_mut() {
            e.update(st.step)?;
        }
        acc += lv as f64;
        nacc += 1;
        bar.set_position(st.step);
        if st.step % 50 == 0 {
            bar.set_message(format!("loss {:.4} val {:.4}", acc / nacc as f64, last_val));
        }
        let val_now = st.step % tc.val_every == 0 || st.step == end;
        if val_now {
            last_val = validate(&net, &vpool, &arch, &objective, cfg.seed, tc.batch, &dev)?;
            st.history.push((st.step, (acc / nacc.max(1) as f64) as f32, last_val));
            (acc, nacc) = (0.0, 0);
            if let Some(e) = &ema {
                let v = e.with_averaged(|| validate(&net, &vpool, &arch, &objective, cfg.seed, tc.batch, &dev))?;
                st.ema_history.push((st.step, v));
            }
            if st.best.is_none_or(|b| last_val < b.1) {
                st.best = Some((st.step, last_val));
                write_atomic_via(&o.dir.join("best.safetensors"), |t| Ok(vm.save(t)?))?;
            }
            if !o.progress {
                let h = st.history.last().expect("pushed");
                let ev = match st.ema_history.last() {
                    Some(e) if e.0 == h.0 => format!(" ema val {:.5}", e.1),
                    _ => String::new(),
                };
                eprintln!("step {} train {:.5} val {:.5}{ev} ({:.0} s)", h.0, h.1, h.2, t0.elapsed().as_secs_f64());
            }
        }
        let out_of_time = o.max_minutes.is_some_and(|m| t0.elapsed().as_secs_f64() > 60.0 * m);
        if st.step % tc.checkpoint_every == 0 || st.step == end || out_of_time {
            st.seconds = secs0 + t0.elapsed().as_secs_f64();
            save_checkpoint(&o.dir, &vm, &opt, ema.as_ref(), &st)?;
        }
        if out_of_time {
            eprintln!("stopping at step {} after --max-minutes", st.step);
            break;
        }
    }
    bar.finish();
    st.seconds = secs0 + t0.elapsed().as_secs_f64();
    save_checkpoint(&o.dir, &vm, &opt, ema.as_ref(), &st)?;
    Ok(st)
}

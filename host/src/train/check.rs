//! `flowmppi model-check`: unguided sampling quality of a model blob on held-out windows.
//!
//! For every held-out window at least L long (the validation split of
//! [`super::trainer::is_validation`]), the model is conditioned on the window's end point
//! after L steps and draws N samples from N(0, I) with Euler steps over a schedule (the
//! reference cold schedule and 20 uniform steps). Figures, in metres and m/s:
//! - **goal error**: mean ‖Σ u·dt − goal‖ of the generated sequences;
//! - **smoothness**: mean ‖u_{t+1} − u_t‖ (the real windows' value is printed alongside);
//! - **minADE**: best-of-N average displacement of the positions from the real window's;
//! - **MMD²**: unbiased squared maximum mean discrepancy with an RBF kernel (bandwidth: median
//!   real–real distance) between the positions of one generated sample per window and the
//!   real held-out windows; `real` is the same figure for training windows vs held-out
//!   windows (the floor that finite samples give).

use super::synth::windows_or_synthetic;
use super::trainer::{mix, split};
use crate::data::windows::TrainingWindow;
use anyhow::{Result, bail};
use flowmppi_core::prior::{COLD_SCHEDULE, Field, Objective, SCALE, VelocityField, endpoint_to_velocity, goal_of};
use flowmppi_core::rng::Gaussian;
use flowmppi_core::{DT, Vec2};
use std::path::PathBuf;

/// Arguments of `flowmppi model-check`.
#[derive(clap::Args, Debug)]
pub struct ModelCheckArgs {
    /// Model blob(s) to check (f32 or int8); repeat to compare.
    #[arg(long, required = true)]
    pub model: Vec<PathBuf>,
    /// Training-window file; the held-out (validation) windows are used. Without it, synthetic.
    #[arg(long)]
    pub windows: Option<PathBuf>,
    /// Held-out windows to condition on (at most).
    #[arg(long, default_value_t = 200)]
    pub max_windows: usize,
    /// Samples per window (best-of-N ADE uses all; the other figures average over all).
    #[arg(long, default_value_t = 8)]
    pub samples: usize,
    /// Sequence lengths to check (the first L steps of windows at least L long).
    #[arg(long, value_delimiter = ',', default_value = "80,40")]
    pub lens: Vec<usize>,
    /// Noise seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
}

/// One model's figures at one length and schedule.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quality {
    /// Mean end-point error, m.
    pub goal_err: f64,
    /// Mean ‖u_{t+1} − u_t‖ of the samples, m/s.
    pub smooth: f64,
    /// Same for the real windows, m/s.
    pub smooth_real: f64,
    /// Best-of-N ADE, m.
    pub min_ade: f64,
    /// MMD² (positions, RBF) generated vs real.
    pub mmd: f64,
    /// MMD² training windows vs held-out windows (floor).
    pub mmd_real: f64,
    /// Held-out windows used.
    pub windows: usize,
}

/// The 20-step uniform schedule.
pub fn uniform_schedule(n: usize) -> Vec<f32> {
    (0..=n).map(|i| i as f32 / n as f32).collect()
}

/// Unguided sampling of `n` sequences of length `len` toward scaled `goal`; returns the
/// B·len scaled velocities. A flow field takes Euler steps over `schedule`; a diffusion
/// model takes `schedule.len() − 1` DDIM steps (η = 0) instead, the schedule's values unused.
pub fn sample(field: &Field, len: usize, goal: Vec2, n: usize, schedule: &[f32], seed: u64) -> Result<Vec<Vec2>> {
    let mut g = Gaussian::new(seed);
    let mut z: Vec<Vec2> = (0..n * len).map(|_| Vec2::new(g.standard(), g.standard())).collect();
    let mut v = vec![Vec2::zeros(); n * len];
    let mut scratch = vec![0.0f32; field.scratch_len(len)];
    if let Objective::Diffusion(d) = field.objective() {
        let steps = schedule.len().saturating_sub(1);
        for i in 0..steps {
            let step = d.ddim_step(i, steps);
            field.eval_batch(&z, len, goal, step.tau, &mut v, &mut scratch).map_err(|e| anyhow::anyhow!("{e}"))?;
            for (x, x0) in z.iter_mut().zip(&v) {
                *x = step.next(*x, *x0, *x0);
            }
        }
        return Ok(z);
    }
    let endpoint = field.objective() == Objective::FlowEndpoint;
    for w in schedule.windows(2) {
        field.eval_batch(&z, len, goal, w[0], &mut v, &mut scratch).map_err(|e| anyhow::anyhow!("{e}"))?;
        if endpoint {
            endpoint_to_velocity(&z, &mut v, w[0]);
        }
        let h = w[1] - w[0];
        for (zi, vi) in z.iter_mut().zip(&v) {
            *zi += vi * h;
        }
    }
    Ok(z)
}

fn positions(u: &[Vec2]) -> Vec<f32> {
    let mut p = Vec2::zeros();
    let mut out = Vec::with_capacity(2 * u.len());
    for v in u {
        p += v * DT;
        out.push(p.x);
        out.push(p.y);
    }
    out
}

fn smoothness(u: &[Vec2]) -> f64 {
    if u.len() < 2 {
        return 0.0;
    }
    u.windows(2).map(|w| (w[1] - w[0]).norm() as f64).sum::<f64>() / (u.len() - 1) as f64
}

fn sqd(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum()
}

/// Unbiased MMD² with an RBF kernel of bandwidth `h` (exp(−d²/(2h²))).
pub fn mmd2(x: &[Vec<f32>], y: &[Vec<f32>], h: f64) -> f64 {
    let k = |a: &[f32], b: &[f32]| (-sqd(a, b) / (2.0 * h * h)).exp();
    let (m, n) = (x.len() as f64, y.len() as f64);
    let mut kxx = 0.0;
    for i in 0..x.len() {
        for j in 0..x.len() {
            if i != j {
                kxx += k(&x[i], &x[j]);
            }
        }
    }
    let mut kyy = 0.0;
    for i in 0..y.len() {
        for j in 0..y.len() {
            if i != j {
                kyy += k(&y[i], &y[j]);
            }
        }
    }
    let mut kxy = 0.0;
    for a in x {
        for b in y {
            kxy += k(a, b);
        }
    }
    kxx / (m * (m - 1.0)) + kyy / (n * (n - 1.0)) - 2.0 * kxy / (m * n)
}

fn median_dist(x: &[Vec<f32>]) -> f64 {
    let mut d = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            d.push(sqd(&x[i], &x[j]).sqrt());
        }
    }
    d.sort_by(|a, b| a.total_cmp(b));
    d.get(d.len() / 2).copied().unwrap_or(1.0).max(1e-6)
}

/// Evenly spaced pick of at most `k` windows at least `len` long.
fn pick<'a>(ws: &[&'a TrainingWindow], len: usize, k: usize) -> Vec<&'a TrainingWindow> {
    let elig: Vec<&TrainingWindow> = ws.iter().copied().filter(|w| w.vel.len() >= len).collect();
    if elig.len() <= k {
        return elig;
    }
    (0..k).map(|i| elig[i * elig.len() / k]).collect()
}

/// Checks one model at one length and schedule.
#[allow(clippy::too_many_arguments)]
pub fn quality(
    field: &Field,
    val: &[&TrainingWindow],
    train: &[&TrainingWindow],
    len: usize,
    schedule: &[f32],
    n: usize,
    max_windows: usize,
    seed: u64,
) -> Result<Quality> {
    let ws = pick(val, len, max_windows);
    if ws.len() < 2 {
        bail!("fewer than 2 held-out windows are {len} steps long");
    }
    let mut q = Quality { windows: ws.len(), ..Default::default() };
    let mut gen_pos = Vec::new();
    let mut real_pos = Vec::new();
    for (wi, w) in ws.iter().enumerate() {
        let real: Vec<Vec2> = w.vel[..len].iter().map(|v| Vec2::new(v[0], v[1])).collect();
        let real_scaled: Vec<Vec2> = real.iter().map(|v| v / SCALE).collect();
        let goal_s = goal_of(&real_scaled);
        let goal_m = goal_s * SCALE;
        let rp = positions(&real);
        let z = sample(field, len, goal_s, n, schedule, mix(seed, wi as u64, len as u64))?;
        let mut best = f64::INFINITY;
        for (si, zs) in z.chunks_exact(len).enumerate() {
            let u: Vec<Vec2> = zs.iter().map(|v| v * SCALE).collect();
            let p = positions(&u);
            let end = Vec2::new(p[2 * len - 2], p[2 * len - 1]);
            q.goal_err += (end - goal_m).norm() as f64;
            q.smooth += smoothness(&u);
            let ade =
                (0..len).map(|t| sqd(&p[2 * t..2 * t + 2], &rp[2 * t..2 * t + 2]).sqrt()).sum::<f64>() / len as f64;
            best = best.min(ade);
            if si == 0 {
                gen_pos.push(p);
            }
        }
        q.min_ade += best;
        q.smooth_real += smoothness(&real);
        real_pos.push(rp);
    }
    let (nw, ns) = (ws.len() as f64, (ws.len() * n) as f64);
    q.goal_err /= ns;
    q.smooth /= ns;
    q.smooth_real /= nw;
    q.min_ade /= nw;
    let h = median_dist(&real_pos);
    q.mmd = mmd2(&gen_pos, &real_pos, h);
    let tr: Vec<Vec<f32>> = pick(train, len, ws.len())
        .iter()
        .map(|w| positions(&w.vel[..len].iter().map(|v| Vec2::new(v[0], v[1])).collect::<Vec<_>>()))
        .collect();
    q.mmd_real = if tr.len() >= 2 { mmd2(&tr, &real_pos, h) } else { f64::NAN };
    Ok(q)
}

/// CPU time of the calling thread in seconds (Linux `/proc/thread-self/schedstat`, so the
/// figure does not count time the thread waited for a core), or wall time elsewhere.
pub fn thread_cpu_seconds() -> f64 {
    static T0: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    if let Ok(s) = std::fs::read_to_string("/proc/thread-self/schedstat")
        && let Some(ns) = s.split_whitespace().next().and_then(|v| v.parse::<u64>().ok())
    {
        return ns as f64 * 1e-9;
    }
    T0.get_or_init(std::time::Instant::now).elapsed().as_secs_f64()
}

/// Mean CPU time (see [`thread_cpu_seconds`]) of one `eval_batch` over `b` sequences of
/// length `len`, seconds.
pub fn time_eval(field: &Field, b: usize, len: usize) -> Result<f64> {
    let mut g = Gaussian::new(1);
    let z: Vec<Vec2> = (0..b * len).map(|_| Vec2::new(g.standard(), g.standard())).collect();
    let mut out = vec![Vec2::zeros(); b * len];
    let mut scratch = vec![0.0f32; field.scratch_len(len)];
    let goal = Vec2::new(0.9, 0.1);
    field.eval_batch(&z, len, goal, 0.5, &mut out, &mut scratch).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut reps = 0u32;
    let t0 = thread_cpu_seconds();
    while reps < 3 || thread_cpu_seconds() - t0 < 0.5 {
        field.eval_batch(&z, len, goal, 0.5, &mut out, &mut scratch).map_err(|e| anyhow::anyhow!("{e}"))?;
        reps += 1;
    }
    Ok((thread_cpu_seconds() - t0) / reps as f64)
}

/// Runs `flowmppi model-check`.
pub fn run(a: &ModelCheckArgs) -> Result<()> {
    let windows = windows_or_synthetic(a.windows.as_deref())?;
    let (train, val) = split(&windows);
    println!(
        "| model | weights | L | schedule | goal err m | smooth m/s (real) | minADE@{} m | MMD² (real floor) | windows |",
        a.samples
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut timings = Vec::new();
    for path in &a.model {
        let bytes = std::fs::read(path)?;
        let field = Field::from_blob(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let t = time_eval(&field, 200, 80)?;
        timings.push(format!(
            "{}: {} parameters, {} multiply-adds per evaluation at L=80, {:.1} KiB; eval_batch 200×80: {:.3} ms CPU \
             ({:.2} µs per sequence; 9 cold steps {:.1} ms)",
            path.display(),
            field.param_count(),
            field.macs(80),
            bytes.len() as f64 / 1024.0,
            t * 1e3,
            t * 1e6 / 200.0,
            9.0 * t * 1e3
        ));
        for &len in &a.lens {
            let schedules = match field.objective() {
                Objective::Flow | Objective::FlowEndpoint => {
                    [("cold9", COLD_SCHEDULE.to_vec()), ("uniform20", uniform_schedule(20))]
                }
                Objective::Diffusion(_) => [("ddim50", uniform_schedule(50)), ("ddim10", uniform_schedule(10))],
            };
            for (sname, sched) in schedules {
                let q = quality(&field, &val, &train, len, &sched, a.samples, a.max_windows, a.seed)?;
                println!(
                    "| {} | {} | {len} | {sname} | {:.3} | {:.4} ({:.4}) | {:.3} | {:.4} ({:.4}) | {} |",
                    path.file_name().map(|s| s.to_string_lossy()).unwrap_or_default(),
                    if field.is_int8() { "int8" } else { "f32" },
                    q.goal_err,
                    q.smooth,
                    q.smooth_real,
                    q.min_ade,
                    q.mmd,
                    q.mmd_real,
                    q.windows
                );
            }
        }
    }
    println!();
    for t in timings {
        println!("{t}");
    }
    Ok(())
}

//! The replayed humans' constant-velocity prediction error, per velocity window.
//!
//! For every agent within 3 m of the recorded robot path at step `t` of every scenario of each
//! suite given, the error (metres) of `p_t + v_t·h·0.1 s` against the recorded `p_{t+h}` at
//! h = 5, 10, 20 steps, where `v_t` is the velocity the replay gives the planner with
//! `--replay-velocity-window K` ([`ReplayEnv::with_velocity_window`]).
//!
//! `cargo run --release -p flowmppi-host --example prediction_error -- SUITE...`

use flowmppi_host::data::suite::{STEPS, read_suite};
use flowmppi_host::env::Environment;
use flowmppi_host::env::replay::ReplayEnv;
use std::path::Path;

const HORIZONS: [usize; 3] = [5, 10, 20];
const WINDOWS: [usize; 6] = [1, 2, 3, 4, 6, 8];
/// Only agents this close to the recorded robot path (m) count.
const NEAR_M: f64 = 3.0;

fn main() -> anyhow::Result<()> {
    println!("suite,window,horizon_s,n,mean_m,median_m,p90_m");
    for path in std::env::args().skip(1) {
        let suite = read_suite(Path::new(&path))?;
        for w in WINDOWS {
            let mut errs: [Vec<f64>; 3] = Default::default();
            for sc in &suite.scenarios {
                let mut env = ReplayEnv::with_velocity_window(sc.clone(), w);
                let robot = env.robot_start();
                for t in 0..=STEPS {
                    let r = sc.robot_path[t];
                    for (h, &ai) in env.humans().iter().zip(env.agent_indices()) {
                        let (px, py) = (f64::from(h.pos.x), f64::from(h.pos.y));
                        if (px - r[0]).hypot(py - r[1]) > NEAR_M {
                            continue;
                        }
                        for (e, &k) in errs.iter_mut().zip(&HORIZONS) {
                            if let Some(Some(f)) = sc.agents[ai].pos.get(t + k) {
                                let s = k as f64 * 0.1;
                                let (qx, qy) = (px + f64::from(h.vel.x) * s, py + f64::from(h.vel.y) * s);
                                e.push((qx - f[0]).hypot(qy - f[1]));
                            }
                        }
                    }
                    env.step(&robot);
                }
            }
            for (e, &k) in errs.iter_mut().zip(&HORIZONS) {
                e.sort_by(f64::total_cmp);
                let n = e.len().max(1);
                let mean = e.iter().sum::<f64>() / n as f64;
                let (med, p90) = (e.get(n / 2).copied().unwrap_or(0.0), e.get(n * 9 / 10).copied().unwrap_or(0.0));
                println!("{path},{w},{:.1},{},{mean:.3},{med:.3},{p90:.3}", k as f64 * 0.1, e.len());
            }
        }
    }
    Ok(())
}

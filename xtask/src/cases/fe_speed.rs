//! fe_shell_speed (issue 13): shell updates per second of ditch-fe's element pass on the
//! J2 Belytschko-Tsay plate of its criterion bench (`benches/support/plate.rs`), on one
//! rayon thread and on all, and whether both give the same bits. Parameters in
//! `cases/fe_shell_speed.ron`, limits in `validation/fe_shell_speed/limits.ron` (the
//! speed gates `cargo xtask bench` only).

use std::time::Instant;

use anyhow::Context;
use ditch_fe::{Material, Model};
use rayon::{ThreadPool, ThreadPoolBuilder};
use serde::Deserialize;

use crate::Mode;
use crate::suite::{Ctx, Output};

#[path = "../../../crates/ditch-fe/benches/support/plate.rs"]
mod plate;

/// A case file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// Shells per side of the square plate.
    elements_per_side: usize,
    /// Element passes before the timing, to yield every point.
    warm_up: usize,
    /// Element passes per timed run.
    passes: usize,
    /// Timed runs per thread count; the fastest counts.
    runs: usize,
}

/// Run fe_shell_speed.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let mut spec: Spec = super::fe::params(ctx)?;
    if ctx.mode == Mode::Quick {
        spec.passes = spec.passes.min(ctx.checks.param("quick_passes")? as usize);
        spec.runs = spec.runs.min(ctx.checks.param("quick_runs")? as usize);
    }
    let load = load_average();
    let mut m = plate::plate(spec.elements_per_side, Material::preset("al2024_t3")?, 5, 1.0);
    for _ in 0..spec.warm_up {
        m.update_internal_forces(plate::DT)?;
    }
    let shells = m.n_shells();
    let yielded = (0..shells).filter(|&e| (0..5).all(|k| m.shell_plastic_strain(e, k) > 0.0)).count();
    let (one, all) = (pool(1)?, pool(0)?);
    let mut m_all = m.clone();
    let t_one = fastest(&one, &mut m, &spec)?;
    let t_all = fastest(&all, &mut m_all, &spec)?;
    let threads = all.current_num_threads();
    let rate = |t: f64| (shells * spec.passes) as f64 / t;
    let k = &mut ctx.checks;
    let plate_ref = format!("{shells} BT shells, 5 points, J2, every point yielding; fastest of {} runs", spec.runs);
    k.metric("shell_updates_per_s_per_core", rate(t_one), "1/s", &format!("issue 13; {plate_ref}, 1 thread"));
    k.metric("shell_updates_per_s_all_threads", rate(t_all), "1/s", &format!("{plate_ref}, {threads} threads"));
    k.metric("threads", threads as f64, "-", "rayon threads of the all-threads runs");
    k.metric("parallel_speedup", t_one / t_all, "-", "1-thread time over all-threads time");
    k.metric("same_bits_on_all_threads", f64::from(u8::from(bits(&m) == bits(&m_all))), "-", "issue 13");
    k.metric("points_yielding", yielded as f64 / shells as f64, "-", "shells whose 5 points have yielded");
    if let Some(l) = load {
        k.metric("load_average", l, "-", "1-minute load average at the start (/proc/loadavg)");
    }
    ctx.row(3, shells, spec.passes, t_one).map(Output::from)
}

/// A pool of `n` rayon threads (0: one per core).
fn pool(n: usize) -> anyhow::Result<ThreadPool> {
    ThreadPoolBuilder::new().num_threads(n).build().context("rayon pool")
}

/// The fastest of `spec.runs` runs of `spec.passes` element passes of `m` on `pool` (s).
fn fastest(pool: &ThreadPool, m: &mut Model, spec: &Spec) -> anyhow::Result<f64> {
    pool.install(|| {
        let mut best = f64::INFINITY;
        for _ in 0..spec.runs {
            let t = Instant::now();
            for _ in 0..spec.passes {
                m.update_internal_forces(plate::DT)?;
            }
            best = best.min(t.elapsed().as_secs_f64());
        }
        Ok(best)
    })
}

/// The bits of what the passes leave: internal forces, stresses, energies.
fn bits(m: &Model) -> Vec<u64> {
    let f = m.internal_forces().iter().flat_map(|f| f.to_array());
    let s = (0..m.n_shells()).flat_map(|e| (0..5).flat_map(move |k| m.shell_stress(e, k)));
    let e = m.energies();
    f.chain(s).chain([e.internal, e.plastic, e.hourglass]).map(f64::to_bits).collect()
}

/// The 1-minute load average (Linux), to read the timings by.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg").ok()?.split_whitespace().next()?.parse().ok()
}

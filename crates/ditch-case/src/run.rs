//! Running a case: the dispatch over dimension and kernel, the time loop with its
//! [`Recorder`], and what a run leaves in memory ([`RunOutcome`]).

use std::time::Instant;

use ditch_driver::{RunError as LoopError, Scene, SceneError};
use ditch_io::OutputDir;
use ditch_kernels::{CubicSpline, Kernel, Wendland};
use ditch_math::{DVec2, DVec3, Vector};

use crate::build::build;
use crate::case::{Case, KernelChoice};
use crate::error::RunError;
use crate::geometry::Geometry;
use crate::recorder::Recorder;

/// Options of one run besides the case.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where frames and histories go; `None` keeps results in memory only.
    pub out: Option<OutputDir>,
    /// Stop at this time instead of the case's `t_end`.
    pub t_end: Option<f64>,
    /// Times at which to keep a [`Snapshot`] of the fluid.
    pub snapshots: Vec<f64>,
    /// Print progress to stderr.
    pub progress: bool,
}

/// The fluid at one instant: per fluid particle, position, velocity, pressure and
/// its kernel-smoothed (Shepard-interpolated) pressure.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// Time [s].
    pub t: f64,
    /// Positions (x, y, z) [m].
    pub pos: Vec<[f64; 3]>,
    /// Velocities [m/s].
    pub vel: Vec<[f64; 3]>,
    /// Pressures [Pa].
    pub p: Vec<f64>,
    /// Kernel-smoothed pressure at each particle [Pa].
    pub p_smooth: Vec<f64>,
    /// Volumes m / rho [m^3] (m^2 in 2D).
    pub volume: Vec<f64>,
}

/// What a run produced.
#[derive(Debug)]
pub struct RunOutcome {
    /// History column names and units, `t [s]` first.
    pub columns: Vec<(String, String)>,
    /// History rows.
    pub rows: Vec<Vec<f64>>,
    /// Snapshots at the requested times.
    pub snapshots: Vec<Snapshot>,
    /// Fluid particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the time loop [s].
    pub wall_s: f64,
    /// Why the run stopped early, if it did (what was written until then stays).
    pub error: Option<SceneError>,
    /// Steps whose size each limit set ([`ditch_driver::Scene::dt_limits`]).
    pub dt_limits: Vec<(&'static str, u64)>,
    /// What the parts say a user should know of the run ([`ditch_driver::Scene::warnings`]).
    pub warnings: Vec<String>,
}

impl RunOutcome {
    /// A history column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|(n, _)| n == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// Particle-steps per second / 1e6.
    pub fn mipps(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_s.max(1e-12) / 1e6
    }

    /// What set the step sizes, e.g. `fluid CFL/force 71 %, structure 29 %` (limits
    /// that set none are left out).
    pub fn dt_summary(&self) -> String {
        let total = self.dt_limits.iter().map(|l| l.1).sum::<u64>().max(1) as f64;
        let parts: Vec<String> = self
            .dt_limits
            .iter()
            .filter(|l| l.1 > 0)
            .map(|(name, k)| format!("{name} {:.0} %", 100.0 * *k as f64 / total))
            .collect();
        parts.join(", ")
    }
}

/// Run a case to its end (or `opts.t_end`).
pub fn run_case(case: &Case, opts: RunOptions) -> Result<RunOutcome, RunError> {
    match (case.dim, case.kernel) {
        (2, KernelChoice::Wendland) => run::<DVec2, Wendland>(case, opts),
        (2, KernelChoice::CubicSpline) => run::<DVec2, CubicSpline>(case, opts),
        (_, KernelChoice::Wendland) => run::<DVec3, Wendland>(case, opts),
        (_, KernelChoice::CubicSpline) => run::<DVec3, CubicSpline>(case, opts),
    }
}

fn run<V: Geometry, K: Kernel>(case: &Case, opts: RunOptions) -> Result<RunOutcome, RunError> {
    run_scene(case, build::<V, K>(case)?, opts)
}

/// Run a scene built from `case` (by [`build`], then changed: an initial field the case
/// file cannot state, say) to the case's end, recording as [`run_case`] does.
pub fn run_scene<V: Vector, K: Kernel>(
    case: &Case,
    mut scene: Scene<V, K>,
    opts: RunOptions,
) -> Result<RunOutcome, RunError> {
    let t_end = opts.t_end.unwrap_or(case.t_end);
    let mut rec = Recorder::new(&scene, case, &opts, t_end)?;
    let start = Instant::now();
    let result = scene.run(t_end, &mut rec);
    let wall_s = start.elapsed().as_secs_f64();
    let error = match result {
        Ok(()) => None,
        Err(LoopError::Scene(e)) => Some(e),
        Err(LoopError::Observer(e)) => return Err(e.into()),
    };
    let (columns, rows, snapshots) = rec.finish()?;
    Ok(RunOutcome {
        columns,
        rows,
        snapshots,
        particles: scene.fluid.n_fluid(),
        steps: scene.step,
        wall_s,
        error,
        dt_limits: scene.dt_limits().to_vec(),
        warnings: scene.warnings(),
    })
}

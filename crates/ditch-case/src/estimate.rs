//! What `ditch check` says of a case before it runs: its particles, the step it will
//! take and what sets it, the steps to its end, its memory and run time. The step comes
//! from the scene's own stable-step code ([`ditch_driver::Scene::estimate_step`]) on the
//! built scene, with the water moving at the speed the case will give it: twice the
//! fastest face of any part (the jet at a body's spray root leaves at about twice the
//! body's speed, Wagner 1932) or the front of a collapsing column, 2 sqrt(g H) (Ritter
//! 1892), whichever is larger.

use ditch_driver::Scene;
use ditch_kernels::{CubicSpline, Kernel, Wendland};
use ditch_math::{DVec2, DVec3, Vector};

use crate::build::build;
use crate::case::{Case, KernelChoice};
use crate::error::BuildError;
use crate::geometry::Geometry;

/// Particle-steps per second (millions) of whole runs on the project's 2-core reference
/// machine, as `cargo xtask validate --quick` measured them (issue 12): 1.3 to 2.0 in 2D
/// (ditching_2d_6deg 1.33, plate_slam_2d 2.0), 0.38 for floating_box_3d in 3D (smaller
/// 3D cases run slower). Speed work (issue 16) will raise them.
const MIPPS_2D: f64 = 1.5;
const MIPPS_3D: f64 = 0.35;

/// Bytes per particle (fluid state, neighbour list, ghosts): 2D and 3D.
const BYTES_2D: f64 = 400.0;
const BYTES_3D: f64 = 900.0;

/// The cost of a case.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Fluid particles.
    pub particles: usize,
    /// The speed the water is taken to reach [m/s].
    pub speed: f64,
    /// The step [s].
    pub dt: f64,
    /// What sets it (a name of [`ditch_driver::DT_LIMITS`]).
    pub limit: &'static str,
    /// Steps to the end.
    pub steps: f64,
    /// Memory [bytes].
    pub memory: f64,
    /// Run time on the reference machine [s].
    pub run_s: f64,
    /// The particle-steps per second that run time assumes, in millions.
    pub mipps: f64,
}

/// Build the case's scene and estimate its run.
pub fn estimate(case: &Case) -> Result<Estimate, BuildError> {
    match (case.dim, case.kernel) {
        (2, KernelChoice::Wendland) => of_scene(case, build::<DVec2, Wendland>(case)?),
        (2, KernelChoice::CubicSpline) => of_scene(case, build::<DVec2, CubicSpline>(case)?),
        (_, KernelChoice::Wendland) => of_scene(case, build::<DVec3, Wendland>(case)?),
        (_, KernelChoice::CubicSpline) => of_scene(case, build::<DVec3, CubicSpline>(case)?),
    }
}

fn of_scene<V: Geometry, K: Kernel>(case: &Case, mut scene: Scene<V, K>) -> Result<Estimate, BuildError> {
    let speed = flow_speed(&scene);
    let choice = scene.estimate_step(speed);
    let particles = scene.fluid.n_fluid();
    let (mipps, bytes) = if V::DIM == 2 { (MIPPS_2D, BYTES_2D) } else { (MIPPS_3D, BYTES_3D) };
    let steps = case.t_end / choice.dt;
    Ok(Estimate {
        particles,
        speed,
        dt: choice.dt,
        limit: choice.by.name(),
        steps,
        memory: particles as f64 * bytes,
        run_s: particles as f64 * steps / (mipps * 1e6),
        mipps,
    })
}

/// The speed the water will reach: twice the fastest face node of any part, or the
/// dam-break front 2 sqrt(g H) of the water's height H, or the fastest particle now.
fn flow_speed<V: Vector, K: Kernel>(scene: &Scene<V, K>) -> f64 {
    let p = &scene.fluid.parts;
    let n = p.n_fluid;
    let faces = scene.parts.iter().flat_map(|q| q.surface().node_vel.iter()).map(|v| v.norm()).fold(0.0, f64::max);
    let (lo, hi) = p.pos[..n]
        .iter()
        .map(|x| x.vertical())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
    let g = scene.fluid.gravity.norm();
    let front = if n > 0 { 2.0 * (g * (hi - lo)).sqrt() } else { 0.0 };
    let fastest = p.vel_n[..n].iter().map(|v| v.norm()).fold(0.0, f64::max);
    (2.0 * faces).max(front).max(fastest)
}

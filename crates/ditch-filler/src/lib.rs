//! Particle filling for SPH: a region (box or closed FE surface) filled with
//! particles whose size follows a target field h(x), by the extended weighted
//! Voronoi tessellation (EWVT) of Groenenboom & Siemann (2015), section 3.3,
//! eqs. 11-12, finished by colour-gradient shifting (CGS, eq. 10).
//!
//! The steps of [`fill`]:
//!
//! 1. **Start** ([`Start`]): as many particles as the size field asks for
//!    (the integral of dx^-DIM over the region, dx = h / `h_factor`), placed
//!    by error diffusion on an adaptive grid (a cubic lattice for a uniform
//!    field), optionally jittered; or the same set shrunk around a point and
//!    left to **expand** until it fills the region (the paper's expanding mode).
//! 2. **EWVT**: each particle is pushed away from its neighbours within
//!    2 h_ij by eq. 11 with the f of eq. 12, its h the field at its position
//!    times one global scale that makes the particle volumes fill the region.
//! 3. **CGS** (eq. 10): particles move down the colour gradient so that the
//!    colour C_i = sum_j V_j W_ij is 1 everywhere, also where h varies.
//! 4. **Volumes**: V_i = dx_i^DIM with dx_i = h_i / `h_factor`; the global
//!    scale of h makes sum V_i equal the region's volume to rounding (the
//!    colour, not the volume, is what the relaxation has to get right;
//!    masses are rho V_i, see [`Filled::masses`]).
//!
//! Walls: near a wall the moves are limited so that no particle comes closer
//! than `walls.gap` spacings, and ghost particles (mirror images of the
//! particles within reach of a wall, corners included) are made automatically,
//! so the colour is complete at walls and wall particles settle half a spacing
//! off the wall. [`Quality`] reports the colour error, the volume error and the
//! smallest particle distance.
//!
//! Periodic axes (`periodic`, a box only): the box's faces across them are no
//! walls; the particles near one face see translated images of those near the
//! other and a particle that leaves by one face comes in by the other, so a
//! graded fill of a channel or of a translating window (sizes varying across
//! the periodic axis only) has no seam.
//!
//! Everything is generic over [`FillDim`] (glam `DVec2` in the x-z plane,
//! `DVec3`), runs in parallel with rayon over a Verlet list with a skin, and is
//! deterministic: the same spec gives bit-identical particles whatever the
//! number of threads.
//!
//! Departures from the paper and limits, measured:
//!
//! - Eq. 11 carries a size weight (h_j / h_i)^((DIM - 1) / 2) (see
//!   [`displacement`]): without it the EWVT equilibrium has n ~ h^-(DIM+1)/2
//!   instead of h^-DIM, and a 4:1 ramp in 3D ends with colours 0.6-1.4.
//! - The expanding start fills uniform fields (colour RMS 0.6-0.9 % in small
//!   2D boxes, after about 1000-2000 iterations) but not graded ones: the
//!   cluster expands with the sizes of where it sits, and 80 EWVT iterations
//!   do not move the particles far enough afterwards (colour RMS 15-18 % for a
//!   distance field 2.5:1 in a unit square). Use `Lattice` or `Jittered` there.
//! - The inside test of a surface domain is a winding number over all faces
//!   (cost per query ~ faces): fine for hundreds of faces, slow for large
//!   meshes (it runs for the start cells and for ghost candidates).
//! - The neighbour search is `ditch-neighbours`' single-level Verlet list, so
//!   a size ratio of 4 costs search time (about 35 % of a small 3D ramp fill, by perf).
//!
//! Not for: the time loop's regularisation of a running flow (that is
//! `ditch-sph`'s CGS with its Taylor correction of the fields), free surfaces
//! inside the region.
//!
//! ```
//! use ditch_filler::{fill, DomainSpec, FillSpec, SizeSpec};
//! use ditch_math::DVec2;
//!
//! // A 0.2 x 0.1 box, h = 0.015 (dx = 0.01 with the default h_factor 1.5).
//! let spec = FillSpec::new(
//!     DomainSpec::Box { min: vec![0.0, 0.0], max: vec![0.2, 0.1] },
//!     SizeSpec::Constant(0.015),
//! );
//! let filled = fill::<DVec2>(&spec).unwrap();
//! assert_eq!(filled.pos.len(), 200);
//! assert_eq!(ditch_filler::particle_count::<DVec2>(&spec).unwrap(), 200);
//! let q = &filled.quality;
//! assert!(q.colour_rms < 0.01, "{q:?}");
//! assert!(q.volume_error.abs() < 1e-12 && q.min_distance > 0.5 && q.outside == 0);
//! let mass: f64 = filled.masses(1000.0).iter().sum();
//! assert!((mass - 1000.0 * 0.02).abs() < 1e-9);
//! ```

mod cgs;
mod cloud;
mod domain;
mod error;
mod ewvt;
mod geom;
mod ghosts;
mod quality;
mod size;
mod start;

use ditch_kernels::{Kernel, Wendland};
use serde::{Deserialize, Serialize};

pub use cgs::{colour, shift};
pub use domain::{DomainSpec, SurfaceSpec};
pub use error::FillError;
pub use ewvt::{displacement, f_ewvt};
pub use geom::FillDim;
pub use quality::Quality;
pub use size::SizeSpec;

use crate::cloud::Cloud;
use crate::domain::Domain;
use crate::error::{positive, vector};
use crate::size::Size;

/// The expansion stops when h grows by less than this ratio in an iteration.
const EXPAND_STALL: f64 = 1e-7;

/// What to fill and how (case-file form; every field but `domain` and `size` has a default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FillSpec {
    /// The region.
    pub domain: DomainSpec,
    /// Target smoothing length h(x).
    pub size: SizeSpec,
    /// h / dx (default 1.5, as the ditch case files: with V = dx^DIM the
    /// Wendland colour of a lattice is 1.005 in 2D, 1.003 in 3D; at 1.3 it is 1.01).
    #[serde(default = "default_h_factor")]
    pub h_factor: f64,
    /// Start positions (default a lattice).
    #[serde(default)]
    pub start: Start,
    /// EWVT iterations.
    #[serde(default)]
    pub ewvt: EwvtSpec,
    /// Final CGS iterations.
    #[serde(default)]
    pub cgs: CgsSpec,
    /// Wall treatment.
    #[serde(default)]
    pub walls: WallSpec,
    /// Periodic axes of a `Box` domain (default none): the box's faces across them are no
    /// walls, particles near one face see the images of those near the other, and a
    /// particle that leaves by one face comes in by the other, as in a periodic SPH domain
    /// (e.g. `[0]` for a channel or a translating window periodic in x).
    #[serde(default)]
    pub periodic: Vec<usize>,
    /// Verlet skin over h: the list holds pairs within (2 + skin) h_ij (default 0.3).
    #[serde(default = "default_skin")]
    pub skin: f64,
    /// Refuse fills needing more particles than this (default 20 million).
    #[serde(default = "default_max_particles")]
    pub max_particles: usize,
}

fn default_h_factor() -> f64 {
    1.5
}
fn default_skin() -> f64 {
    0.3
}
fn default_max_particles() -> usize {
    20_000_000
}

impl FillSpec {
    /// A spec with every default.
    pub fn new(domain: DomainSpec, size: SizeSpec) -> Self {
        Self {
            domain,
            size,
            h_factor: default_h_factor(),
            start: Start::default(),
            ewvt: EwvtSpec::default(),
            cgs: CgsSpec::default(),
            walls: WallSpec::default(),
            periodic: Vec::new(),
            skin: default_skin(),
            max_particles: default_max_particles(),
        }
    }
}

/// Where the particles start.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Start {
    /// Cell centres of the adaptive grid (a cubic lattice for a uniform field).
    #[default]
    Lattice,
    /// A random point of each cell (deterministic from `seed`).
    Jittered {
        /// Seed of the generator.
        seed: u64,
    },
    /// The lattice shrunk around `centre` by `scale` (or less, so it stays
    /// clear of the walls), with h shrunk alike; h then grows with the
    /// expansion until the particles fill the region (Groenenboom & Siemann
    /// 2015, section 3.3: h of all particles grows by the ratio of the mean
    /// number density before and after each step, both at the same h; here to
    /// the power 1/DIM so that h follows the spacing). The expansion ends when
    /// h grows by less than 1e-7 in an iteration (the walls hold the cloud) or
    /// after `iterations`; the EWVT iterations follow. Slower than a lattice
    /// start and, for graded fields, less accurate (see the crate docs).
    Expand {
        /// Centre of the start cluster (default: the centre of the bounding box; must be inside).
        #[serde(default)]
        centre: Option<Vec<f64>>,
        /// Linear shrink factor of the start cluster (default 0.5).
        #[serde(default = "default_scale")]
        scale: f64,
        /// Most expansion iterations (default 2000).
        #[serde(default = "default_expand_iterations")]
        iterations: usize,
    },
}

fn default_scale() -> f64 {
    0.5
}
fn default_expand_iterations() -> usize {
    2000
}

/// EWVT iterations (eqs. 11-12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EwvtSpec {
    /// Most iterations (default 80).
    pub iterations: usize,
    /// lambda of eq. 11; default 0.5 / K, K the decay rate per unit lambda of the stiffest
    /// mode of a cubic lattice at this h_factor (0.023 in 2D, 0.018 in 3D at h_factor 1.5).
    pub lambda: Option<f64>,
    /// epsilon of eq. 12 (default 0.1).
    pub epsilon: f64,
    /// Largest move per iteration in local spacings (default 0.1).
    pub max_step: f64,
    /// Stop when the RMS move falls below this many local spacings (default 1e-3).
    pub tolerance: f64,
}

impl Default for EwvtSpec {
    fn default() -> Self {
        Self { iterations: 80, lambda: None, epsilon: 0.1, max_step: 0.1, tolerance: 1e-3 }
    }
}

/// Final CGS iterations (eq. 10).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CgsSpec {
    /// Most iterations (default 30; 0 skips CGS).
    pub iterations: usize,
    /// alpha of eq. 10; default 0.5 / K, K the decay rate per unit alpha of the stiffest
    /// mode of a cubic lattice at this h_factor (0.37 in 2D, 0.36 in 3D at h_factor 1.5).
    pub alpha: Option<f64>,
    /// Largest move per iteration in local spacings (default 0.05).
    pub max_step: f64,
    /// Stop when the RMS move falls below this many local spacings (default 1e-4).
    pub tolerance: f64,
}

impl Default for CgsSpec {
    fn default() -> Self {
        Self { iterations: 30, alpha: None, max_step: 0.05, tolerance: 1e-4 }
    }
}

/// Wall treatment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallSpec {
    /// Smallest distance of a particle to a wall, in local spacings (default 0.35).
    pub gap: f64,
    /// Mirror particles across walls (default true); without them wall
    /// particles lack half their neighbours and the wall colour is low.
    pub ghosts: bool,
}

impl Default for WallSpec {
    fn default() -> Self {
        Self { gap: 0.35, ghosts: true }
    }
}

/// A filled region.
#[derive(Clone, Debug, PartialEq)]
pub struct Filled<V> {
    /// Particle positions.
    pub pos: Vec<V>,
    /// Smoothing lengths.
    pub h: Vec<f64>,
    /// Volumes (dx^DIM, summing to the region's volume).
    pub volume: Vec<f64>,
    /// Colour C_i = sum_j V_j W_ij of each particle at the end (ghosts included).
    pub colour: Vec<f64>,
    /// Positions of the final ghosts (mirror images beyond the walls).
    pub ghosts: Vec<V>,
    /// Source particle of each ghost.
    pub ghost_source: Vec<u32>,
    /// Metrics.
    pub quality: Quality,
}

impl<V> Filled<V> {
    /// Masses rho V_i at density `rho`.
    pub fn masses(&self, rho: f64) -> Vec<f64> {
        self.volume.iter().map(|v| rho * v).collect()
    }
}

/// Fill `spec.domain` following `spec.size`; see the crate docs for the steps.
///
/// # Errors
/// A [`FillError`] naming the field and value when the spec is invalid, the
/// domain surface is not closed, or the fill needs more than `max_particles`.
pub fn fill<V: FillDim>(spec: &FillSpec) -> Result<Filled<V>, FillError> {
    let hf = positive("h_factor", spec.h_factor)?;
    let size = Size::<V>::new(&spec.size, hf)?;
    let h_max = size.bounds().1;
    let skin = positive("skin", spec.skin)?;
    check_fraction("walls.gap", spec.walls.gap, 0.0, 1.0)?;
    check_fraction("ewvt.max_step", spec.ewvt.max_step, 1e-6, 0.3)?;
    check_fraction("cgs.max_step", spec.cgs.max_step, 1e-6, 0.3)?;
    positive("ewvt.epsilon", spec.ewvt.epsilon)?;
    if let Some(l) = spec.ewvt.lambda {
        positive("ewvt.lambda", l)?;
    }
    if let Some(a) = spec.cgs.alpha {
        positive("cgs.alpha", a)?;
    }
    let domain = domain_of::<V>(spec, h_max, hf, skin)?;
    let jitter = if let Start::Jittered { seed } = spec.start { Some(seed) } else { None };
    let mut pos = start::positions(&domain, &size, hf, jitter, spec.max_particles)?;

    let mut quality = Quality {
        particles: pos.len(),
        ghosts: 0,
        colour_rms: 0.0,
        colour_rms_interior: 0.0,
        interior_particles: 0,
        colour_max_deviation: 0.0,
        volume_total: 0.0,
        volume_domain: domain.volume(),
        volume_error: 0.0,
        min_distance: 0.0,
        min_wall_distance: 0.0,
        outside: 0,
        h_scale: 1.0,
        expand_iterations: 0,
        ewvt_iterations: 0,
        cgs_iterations: 0,
        ewvt_last_step: 0.0,
        cgs_last_step: 0.0,
        neighbour_builds: 0,
    };
    let lambda = spec.ewvt.lambda.unwrap_or_else(|| 0.5 / ewvt::stiffness(V::DIM, hf, spec.ewvt.epsilon));
    let alpha = spec.cgs.alpha.unwrap_or_else(|| 0.5 / cgs::stiffness(V::DIM, hf));
    let gap = spec.walls.gap;
    let step = ewvt::Step { lambda, epsilon: spec.ewvt.epsilon, max_step: spec.ewvt.max_step, gap, h_ratio: None };

    // Expanding start: shrink the lattice around its centre.
    let mut g = None;
    if let Start::Expand { centre, scale, .. } = &spec.start {
        check_fraction("start.scale", *scale, 1e-3, 1.0)?;
        let c = match centre {
            Some(c) => vector::<V>("start.centre", c)?,
            None => {
                let b = domain.bbox();
                (b.min + b.max) * 0.5
            }
        };
        if !domain.inside(c) {
            return Err(FillError::invalid("start.centre", format!("{:?}", c), "must lie inside the domain"));
        }
        let wall = domain.walls().faces().iter().map(|f| (ditch_math::Face::closest(f, c).0 - c).norm());
        let wall = wall.fold(f64::INFINITY, f64::min);
        let spread = pos.iter().map(|&x| (x - c).norm()).fold(0.0, f64::max);
        let s = scale.min(0.9 * wall / spread.max(f64::MIN_POSITIVE));
        for x in &mut pos {
            *x = c + (*x - c) * s;
        }
        g = Some(s);
    }

    let mut cloud = Cloud::new(&domain, &size, hf, pos, spec.walls.ghosts, skin);
    if let (Some(s), Start::Expand { iterations, .. }) = (g, &spec.start) {
        // The scale that fills the domain at the lattice start, shrunk like the positions.
        let mut g_now = s * cloud.eval_sizes();
        let (mut g_prev, mut n_prev) = (g_now, 0.0);
        for it in 0..*iterations {
            // The scale that would fill the region with the sizes at the current positions: a
            // safety cap only, since it is low while the cluster sits where the field is large.
            let k_fill = cloud.eval_sizes();
            if g_now >= 1.5 * k_fill {
                break;
            }
            cloud.scale_sizes(g_now);
            cloud.refresh(false);
            let r = ewvt::pass(&mut cloud, &ewvt::Step { h_ratio: Some(g_prev / g_now), ..step });
            cloud.commit();
            quality.expand_iterations = it + 1;
            quality.ewvt_last_step = (r[0] / cloud.n as f64).sqrt();
            // Mean number density before (n_prev) and after the last step at the same h.
            let growth = if it == 0 || r[2] <= 0.0 { 1.0 } else { (n_prev / r[2]).max(1.0) };
            n_prev = r[1];
            g_prev = g_now;
            g_now *= growth.powf(1.0 / V::DIM as f64);
            // The walls hold the cloud: h no longer grows.
            if it > 0 && growth < 1.0 + EXPAND_STALL {
                break;
            }
        }
    }

    for it in 0..spec.ewvt.iterations {
        let k = cloud.eval_sizes();
        cloud.scale_sizes(k);
        cloud.refresh(false);
        let r = ewvt::pass(&mut cloud, &step);
        cloud.commit();
        quality.ewvt_iterations = it + 1;
        quality.ewvt_last_step = (r[0] / cloud.n as f64).sqrt();
        if quality.ewvt_last_step < spec.ewvt.tolerance {
            break;
        }
    }
    let cstep = cgs::Step { alpha, max_step: spec.cgs.max_step, gap };
    for it in 0..spec.cgs.iterations {
        let k = cloud.eval_sizes();
        cloud.scale_sizes(k);
        cloud.refresh(false);
        let r = cgs::pass(&mut cloud, &cstep);
        cloud.commit();
        quality.cgs_iterations = it + 1;
        quality.cgs_last_step = (r[0] / cloud.n as f64).sqrt();
        if quality.cgs_last_step < spec.cgs.tolerance {
            break;
        }
    }

    let k = cloud.eval_sizes();
    cloud.scale_sizes(k);
    cloud.refresh(true);
    quality.h_scale = k;
    quality.neighbour_builds = cloud.rebuilds();
    let n = cloud.n;
    let mut colours = vec![0.0; n];
    quality::measure(&mut cloud, &mut colours, &mut quality);
    let volume = cloud.h[..n].iter().map(|h| (h / hf).powi(V::DIM as i32)).collect();
    Ok(Filled {
        pos: cloud.pos[..n].to_vec(),
        h: cloud.h[..n].to_vec(),
        volume,
        colour: colours,
        ghosts: cloud.pos[n..].to_vec(),
        ghost_source: cloud.ghosts.maps().iter().map(|m| m.source).collect(),
        quality,
    })
}

/// The region of `spec` with its wall grids sized for fields up to `h_max`.
fn domain_of<V: FillDim>(spec: &FillSpec, h_max: f64, hf: f64, skin: f64) -> Result<Domain<V>, FillError> {
    // h may end some percent above the field (the global scale): leave room in the wall reach.
    let reach = 1.5 * (1.2 * Wendland::SUPPORT + skin) * h_max;
    // The limiter looks no farther than gap + one step (in spacings, with the same room).
    let near = 1.5 * (spec.walls.gap + spec.ewvt.max_step.max(spec.cgs.max_step)) * h_max / hf;
    Domain::<V>::new(&spec.domain, &spec.periodic, reach, near)
}

/// The number of particles [`fill`] makes for `spec` (the integral of dx^-DIM over the
/// region, by the start's error diffusion), without filling; no `max_particles` limit.
///
/// # Errors
/// A [`FillError`] when the domain or size field is invalid.
pub fn particle_count<V: FillDim>(spec: &FillSpec) -> Result<usize, FillError> {
    let hf = positive("h_factor", spec.h_factor)?;
    let size = Size::<V>::new(&spec.size, hf)?;
    let skin = positive("skin", spec.skin)?;
    let domain = domain_of::<V>(spec, size.bounds().1, hf, skin)?;
    start::count(&domain, &size, hf)
}

/// `x` must lie in `[lo, hi]`.
fn check_fraction(field: &str, x: f64, lo: f64, hi: f64) -> Result<f64, FillError> {
    if x >= lo && x <= hi { Ok(x) } else { Err(FillError::invalid(field, x, format!("must lie in [{lo}, {hi}]"))) }
}

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

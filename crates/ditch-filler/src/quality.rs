//! Quality metrics of a fill: colour, volume, spacing.

use ditch_kernels::{Kernel, Wendland};
use serde::{Deserialize, Serialize};

use crate::cgs::colour;
use crate::cloud::Cloud;
use crate::geom::FillDim;

/// How good a fill is. The colour is C_i = sum_j V_j W(r_ij, h_ij) over
/// particles and ghosts, self included, with the Wendland kernel (Groenenboom &
/// Siemann 2015, eq. 5) and the volumes of the fill; 1 is exact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// Number of particles.
    pub particles: usize,
    /// Number of ghosts at the end.
    pub ghosts: usize,
    /// RMS of C_i - 1 over all particles (ghosts complete the colour at walls).
    pub colour_rms: f64,
    /// RMS of C_i - 1 over the particles more than one kernel support (2 h_i) from every wall.
    pub colour_rms_interior: f64,
    /// Particles counted in `colour_rms_interior`.
    pub interior_particles: usize,
    /// Largest |C_i - 1|.
    pub colour_max_deviation: f64,
    /// Sum of the particle volumes.
    pub volume_total: f64,
    /// Volume (area in 2D) of the domain.
    pub volume_domain: f64,
    /// (volume_total - volume_domain) / volume_domain.
    pub volume_error: f64,
    /// Smallest pair distance over the mean spacing of the pair, min r_ij / ((dx_i + dx_j) / 2).
    pub min_distance: f64,
    /// Smallest distance to a wall over the local spacing (capped at 2 h / dx).
    pub min_wall_distance: f64,
    /// Particles not strictly inside the domain (0 for a good fill).
    pub outside: usize,
    /// Final h over the target field: the global scale that makes the volumes fill the domain.
    pub h_scale: f64,
    /// Expansion iterations run (0 unless the start expands).
    pub expand_iterations: usize,
    /// EWVT iterations run.
    pub ewvt_iterations: usize,
    /// CGS iterations run.
    pub cgs_iterations: usize,
    /// RMS of the last EWVT moves, in local spacings.
    pub ewvt_last_step: f64,
    /// RMS of the last CGS moves, in local spacings.
    pub cgs_last_step: f64,
    /// Neighbour-list (and ghost) builds.
    pub neighbour_builds: usize,
}

/// Fill in the metrics from the current state of `c` (neighbour list and ghosts up to date).
pub(crate) fn measure<V: FillDim>(c: &mut Cloud<'_, V>, colours: &mut [f64], quality: &mut Quality) {
    let n = c.n;
    let r = c.gather(
        |c, i| {
            let nb = c.list().neighbours(i);
            let (col, _) = colour(i, nb, &c.pos, &c.h, c.h_factor);
            let (xi, hi) = (c.pos[i], c.h[i]);
            let dx = hi / c.h_factor;
            let mut dmin = f64::INFINITY;
            for &j in nb {
                let j = j as usize;
                if j < c.n {
                    let dxj = c.h[j] / c.h_factor;
                    dmin = dmin.min((xi - c.pos[j]).norm() / (0.5 * (dx + dxj)));
                }
            }
            let support = Wendland::SUPPORT * hi;
            let dw = c.domain.wall_distance(xi, support.min(c.domain.walls().reach()));
            let interior = dw >= support;
            let e2 = (col - 1.0) * (col - 1.0);
            let out = c.domain.inside(xi);
            // The colour rides in the position slot's place: see below.
            let mut p = V::ZERO;
            p[0] = col;
            (
                p,
                [
                    e2,
                    if interior { e2 } else { 0.0 },
                    f64::from(u8::from(interior)),
                    (col - 1.0).abs(),
                    dmin,
                    dw / dx,
                    f64::from(u8::from(!out)),
                    dx.powi(V::DIM as i32),
                ],
            )
        },
        |a, b| {
            [
                a[0] + b[0],
                a[1] + b[1],
                a[2] + b[2],
                a[3].max(b[3]),
                a[4].min(b[4]),
                a[5].min(b[5]),
                a[6] + b[6],
                a[7] + b[7],
            ]
        },
    );
    for (k, col) in colours.iter_mut().enumerate() {
        *col = c.next[k][0];
    }
    let nf = n.max(1) as f64;
    quality.particles = n;
    quality.ghosts = c.ghosts.maps().len();
    quality.colour_rms = (r[0] / nf).sqrt();
    quality.interior_particles = r[2] as usize;
    quality.colour_rms_interior = if r[2] > 0.0 { (r[1] / r[2]).sqrt() } else { 0.0 };
    quality.colour_max_deviation = r[3];
    quality.min_distance = r[4];
    quality.min_wall_distance = r[5];
    quality.outside = r[6] as usize;
    quality.volume_total = r[7];
    quality.volume_domain = c.domain.volume();
    quality.volume_error = (r[7] - quality.volume_domain) / quality.volume_domain;
}

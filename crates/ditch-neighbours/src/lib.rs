//! Neighbour search for particle methods (SPH) in 2D and 3D.
//!
//! - [`CellGrid`]: a cell list (counting sort) with a radius query around any
//!   point, for gauges and contact; periodic variant included.
//! - [`VerletSearch`]: a Verlet pair list with a skin for particles of varied
//!   interaction radius `R_i` (pair when `|x_i - x_j| < 0.5 (R_i + R_j)`, the
//!   support of the pair's mean radius), rebuilt only when some particle moved
//!   more than half the skin, in parallel with rayon. Multi-level cells (one
//!   level per factor 2 of radius) keep strongly multi-scale sets (radius
//!   ratios of 16 and more) about as cheap per pair as uniform ones.
//! - [`Periodic`]: a box periodic along any of its axes; with
//!   [`VerletSearch::set_periodic`] the search finds pairs across its faces
//!   (minimum image) and does not count a wrapped particle as moved.
//! - [`NeighbourList`]: the result, a compressed list (CSR per block of
//!   particles); each particle's neighbours are sorted ascending, so sums
//!   over them have a fixed order and results are bit-identical whatever the
//!   thread count.
//! - [`cell_sort_permutation`] and [`apply_permutation`]: reorder particle
//!   arrays by cell for memory locality.
//!
//! Everything is generic over [`ditch_math::Vector`] (glam `DVec2`, `DVec3`);
//! indices are `u32`. Positions and radii are plain slices (structure of arrays).
//!
//! Not for: kernels or physics (see `ditch-kernels`, `ditch-sph`), moving the
//! particles (wrapping them into the box is the caller's, with
//! [`Periodic::wrap`]), boundaries other than periodic ones.
//!
//! ```
//! use ditch_math::DVec2;
//! use ditch_neighbours::{CellGrid, Periodic, VerletSearch};
//!
//! // A 20 x 20 lattice of spacing 1, interaction radius 1.5 (R = 2h).
//! let pos: Vec<DVec2> = (0..400).map(|k| DVec2::new((k % 20) as f64, (k / 20) as f64)).collect();
//! let radius = vec![1.5; pos.len()];
//! let mut search = VerletSearch::new(0.2);
//! assert!(search.update(&pos, &radius)); // first call builds
//! let list = search.list();
//! assert_eq!(list.neighbours(21), &[0, 1, 2, 20, 22, 40, 41, 42]);
//!
//! // Move every particle by less than skin / 2: no rebuild needed.
//! let moved: Vec<DVec2> = pos.iter().map(|&x| x + DVec2::new(0.05, 0.0)).collect();
//! assert!(!search.update(&moved, &radius));
//! assert_eq!(search.n_rebuilds(), 1);
//!
//! // Points within 1.2 of an arbitrary gauge position.
//! let grid = CellGrid::from_points(&pos, 1.5);
//! let mut found = Vec::new();
//! grid.for_each_within(&pos, DVec2::new(0.5, 0.0), 1.2, |j| found.push(j));
//! found.sort();
//! assert_eq!(found, vec![0, 1, 20, 21]);
//!
//! // Periodic along x only: the box [0, 20) x [0, 20) wraps at x = 0 and x = 20.
//! let per = Periodic::new(DVec2::ZERO, DVec2::splat(20.0), [true, false, false]);
//! search.set_periodic(Some(per));
//! assert!(search.update(&pos, &radius));
//! // Particle 0 at (0, 0) now also sees 19 and 39, at x = 19 across the face.
//! assert_eq!(search.list().neighbours(0), &[1, 19, 20, 21, 39]);
//! // Separations are minimum images: take them from `Periodic::delta`.
//! assert_eq!(per.delta(pos[0], pos[19]), DVec2::new(1.0, 0.0));
//! // A particle wrapped by the caller did not move.
//! let mut wrapped = pos.clone();
//! wrapped[0] = per.wrap(DVec2::new(-0.05, 0.0));
//! assert!(!search.update(&wrapped, &radius));
//!
//! // Gauge queries around any point, across the faces too.
//! let mut found = Vec::new();
//! search.grid().for_each_within_periodic(&wrapped, DVec2::new(19.9, 0.0), 1.0, &per, |j| found.push(j));
//! found.sort();
//! assert_eq!(found, vec![0, 19]);
//! ```

mod grid;
mod periodic;
mod verlet;

pub use grid::{CellGrid, apply_permutation, cell_sort_permutation};
pub use periodic::Periodic;
pub use verlet::{NeighbourList, VerletSearch};

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

//! Neighbour search for particle methods (SPH) in 2D and 3D.
//!
//! - [`CellGrid`]: a uniform cell list (counting sort) with a radius query
//!   around any point, for gauges and contact.
//! - [`VerletSearch`]: a Verlet pair list with a skin for particles of varied
//!   interaction radius `R_i` (pair when `|x_i - x_j| < 0.5 (R_i + R_j)`),
//!   rebuilt only when some particle moved more than half the skin, in parallel
//!   with rayon.
//! - [`NeighbourList`]: the result, a compressed (CSR) list; each particle's
//!   neighbours are sorted ascending, so sums over them have a fixed order and
//!   results are bit-identical whatever the thread count.
//! - [`cell_sort_permutation`] and [`apply_permutation`]: reorder particle
//!   arrays by cell for memory locality.
//!
//! Everything is generic over [`ditch_math::Vector`] (glam `DVec2`, `DVec3`);
//! indices are `u32`. Positions and radii are plain slices (structure of arrays).
//!
//! Not for: kernels or physics (see `ditch-kernels`, `ditch-sph`), periodic
//! images (the caller adds ghost particles), strongly multi-scale sets: the
//! cell size follows the largest radius, so a radius ratio much above 4 costs
//! search time (but never correctness).
//!
//! ```
//! use ditch_math::DVec2;
//! use ditch_neighbours::{CellGrid, VerletSearch};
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
//! ```

mod grid;
mod verlet;

pub use grid::{CellGrid, apply_permutation, cell_sort_permutation};
pub use verlet::{NeighbourList, VerletSearch};

//! Dimension-generic vectors and small geometry for ditch.
//!
//! One physics source serves 2D and 3D: solver code is generic over [`Vector`],
//! implemented for [`glam::DVec2`] and [`glam::DVec3`]. By the ditch convention a
//! 2D case is the x-z plane: a `DVec2` holds (x, z), gravity is along its second
//! component, and [`Vector::to_xyz`] writes it as (x, 0, z) so that a 2D run and
//! the centre plane of a 3D run look the same in ParaView.
//!
//! Not for: linear algebra beyond small fixed vectors (use faer), meshes.
//!
//! ```
//! use ditch_math::{Vector, DVec2, Segment};
//! let a = DVec2::new(3.0, 4.0);
//! assert_eq!(a.norm(), 5.0);
//! assert_eq!(a.to_xyz(), [3.0, 0.0, 4.0]);
//! let s = Segment::new(DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0));
//! let (d, n, t) = s.signed_distance(DVec2::new(1.0, 0.5));
//! assert!((d - 0.5).abs() < 1e-15 && (n.y - 1.0).abs() < 1e-15 && (t - 0.5).abs() < 1e-15);
//! ```

mod geometry;
mod vector;

pub use geometry::{Aabb, Face, Segment, Triangle};
pub use glam::{DMat2, DMat3, DVec2, DVec3};
pub use vector::{Matrix, Vector};

/// The span a leap-frog kicks a velocity over at a step `dt` after a step `dt_prev`:
/// from the previous half step to the next, `t(n+1/2) - t(n-1/2) = (dt_prev + dt) / 2`
/// (Belytschko, Liu & Moran 2000, *Nonlinear Finite Elements*, Box 6.1; half the first
/// step at the start, where `dt_prev = 0`). The SPH fluid and the FE structures both kick
/// with it, so a contact force changes their momenta by equal and opposite amounts
/// however the step varies.
///
/// ```
/// assert_eq!(ditch_math::kick(0.0, 2e-5), 1e-5);
/// assert_eq!(ditch_math::kick(1e-5, 3e-5), 2e-5);
/// ```
#[inline]
pub fn kick(dt_prev: f64, dt: f64) -> f64 {
    0.5 * (dt_prev + dt)
}

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

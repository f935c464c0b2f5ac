//! Periodic axes, fixed or translating with a reference point.

use serde::{Deserialize, Serialize};

/// A periodic axis: particles leaving one face re-enter at the opposite one with all
/// their properties (Groenenboom & Siemann 2015, section 3.4). The pair of faces may
/// translate along its axis, following a reference point (a node of the structure),
/// so that the fluid domain stays around a structure that travels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicAxis {
    /// Axis index (0 = x; 1 = z in 2D, y in 3D; 2 = z in 3D).
    pub axis: usize,
    /// Lower face at t = 0 [m].
    pub lo: f64,
    /// Upper face at t = 0 [m].
    pub hi: f64,
    /// The faces move with the reference point along this axis.
    #[serde(default)]
    pub translating: bool,
}

impl PeriodicAxis {
    /// Period length [m].
    pub fn length(&self) -> f64 {
        self.hi - self.lo
    }
}

//! Periodic axes, fixed or translating with a reference point.

use ditch_math::Vector;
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

    /// Bring coordinate `x` of a point into `[lo + shift, hi + shift)`; returns whether it moved.
    #[inline]
    pub fn wrap<V: Vector>(&self, x: &mut V, shift: f64) -> bool {
        let (lo, l) = (self.lo + shift, self.length());
        let a = self.axis;
        if x[a] < lo {
            x[a] += l * ((lo - x[a]) / l).ceil();
            true
        } else if x[a] >= lo + l {
            x[a] -= l * ((x[a] - lo) / l).floor();
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    #[test]
    fn wrap_keeps_points_in_the_shifted_box() {
        let p = PeriodicAxis { axis: 0, lo: 0.0, hi: 2.0, translating: true };
        for (x, shift, want) in [(-0.5, 0.0, 1.5), (2.25, 0.0, 0.25), (4.5, 0.0, 0.5), (0.5, 1.0, 2.5), (1.0, 0.0, 1.0)] {
            let mut v = DVec2::new(x, 7.0);
            p.wrap(&mut v, shift);
            assert!((v.x - want).abs() < 1e-12 && v.y == 7.0, "{x} {shift}: {v}");
        }
    }
}

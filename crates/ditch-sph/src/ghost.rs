//! Free-slip symmetry planes and planar walls by mirrored ghost particles
//! (Libersky et al. 1993; Colagrossi & Landrini 2003, section 3.3).
//!
//! A ghost is the mirror image of a fluid particle through one, two or three
//! planes of different axes (edges and corners get the double and triple
//! images). It carries the source's mass and h, the mirrored velocity (normal
//! component reversed: free slip), and the source's pressure plus the
//! hydrostatic difference rho g . (x_ghost - x_src), so that a hydrostatic
//! field continues smoothly through a floor instead of being reflected.

use ditch_math::Vector;
use serde::{Deserialize, Serialize};

/// An axis-aligned plane `x[axis] = position`; the fluid lies on the side `side` (+1 or -1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MirrorPlane {
    /// Normal axis: 0 = x, 1 = y (3D) or z (2D), 2 = z (3D).
    pub axis: usize,
    /// Plane coordinate [m].
    pub position: f64,
    /// +1 when the fluid is at larger coordinates than the plane, -1 otherwise.
    pub side: f64,
}

impl MirrorPlane {
    /// Distance of `x` from the plane, positive on the fluid side.
    #[inline]
    pub fn distance<V: Vector>(&self, x: V) -> f64 {
        (x[self.axis] - self.position) * self.side
    }

    /// The mirror image of a point.
    #[inline]
    pub fn mirror_point<V: Vector>(&self, mut x: V) -> V {
        x[self.axis] = 2.0 * self.position - x[self.axis];
        x
    }

    /// The mirror image of a velocity (normal component reversed).
    #[inline]
    pub fn mirror_vector<V: Vector>(&self, mut v: V) -> V {
        v[self.axis] = -v[self.axis];
        v
    }
}

/// Ghost bookkeeping: source particle and the set of planes (bit mask) it is mirrored through.
#[derive(Clone, Debug, Default)]
pub struct Ghosts {
    /// Source fluid particle of each ghost.
    pub src: Vec<u32>,
    /// Bit k set: mirrored through plane k.
    pub mask: Vec<u8>,
}

impl Ghosts {
    /// Find the images of every fluid particle within `reach(i)` of the planes.
    /// Images through planes sharing an axis are skipped.
    pub fn generate<V: Vector>(&mut self, planes: &[MirrorPlane], pos: &[V], reach: impl Fn(usize) -> f64) {
        self.src.clear();
        self.mask.clear();
        for (i, &x) in pos.iter().enumerate() {
            let r = reach(i);
            let near: u8 =
                planes.iter().enumerate().filter(|(_, pl)| pl.distance(x) < r).fold(0, |m, (k, _)| m | (1 << k));
            if near == 0 {
                continue;
            }
            // Every non-empty subset of the near planes with distinct axes.
            let mut sub = near;
            while sub != 0 {
                let mut axes = 0u8;
                let ok = (0..planes.len()).filter(|k| sub & (1 << k) != 0).all(|k| {
                    let bit = 1 << planes[k].axis;
                    let fresh = axes & bit == 0;
                    axes |= bit;
                    fresh
                });
                if ok {
                    self.src.push(i as u32);
                    self.mask.push(sub);
                }
                sub = (sub - 1) & near;
            }
        }
    }

    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.src.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.src.is_empty()
    }
}

/// Mirror a point and a vector through the planes in `mask`.
#[inline]
pub fn mirror<V: Vector>(planes: &[MirrorPlane], mask: u8, mut x: V, mut v: V) -> (V, V) {
    for (k, pl) in planes.iter().enumerate() {
        if mask & (1 << k) != 0 {
            x = pl.mirror_point(x);
            v = pl.mirror_vector(v);
        }
    }
    (x, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    #[test]
    fn a_corner_particle_gets_three_images() {
        let planes = [
            MirrorPlane { axis: 0, position: 0.0, side: 1.0 },
            MirrorPlane { axis: 1, position: 0.0, side: 1.0 },
            MirrorPlane { axis: 0, position: 1.0, side: -1.0 },
        ];
        let pos = [DVec2::new(0.05, 0.05), DVec2::new(0.5, 0.5), DVec2::new(0.5, 0.05)];
        let mut g = Ghosts::default();
        g.generate(&planes, &pos, |_| 0.1);
        assert_eq!(g.src, vec![0, 0, 0, 2]);
        let (x, v) = mirror(&planes, 0b011, pos[0], DVec2::new(1.0, 2.0));
        assert_eq!((x, v), (DVec2::new(-0.05, -0.05), DVec2::new(-1.0, -2.0)));
    }
}

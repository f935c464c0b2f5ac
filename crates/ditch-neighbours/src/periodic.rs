//! [`Periodic`]: a box with periodic images along chosen Cartesian axes.

use ditch_math::Vector;

/// An axis-aligned box `[lo, hi)` that repeats along the chosen axes: a point
/// leaving through one face of a periodic axis comes back through the other,
/// and distances are taken between nearest images (minimum image).
///
/// Axes that are not periodic are unbounded: `lo` and `hi` are ignored there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodic<V> {
    lo: V,
    hi: V,
    axes: [bool; 3],
    /// Box length `hi - lo` on periodic axes, 0 elsewhere.
    len: [f64; 3],
}

impl<V: Vector> Periodic<V> {
    /// A box from `lo` to `hi`, periodic along axis `a` when `axes[a]` (axis
    /// `a` is component `a` of the vector; entries from `V::DIM` on are ignored).
    ///
    /// # Panics
    /// If, on a periodic axis, `lo` or `hi` is not finite or `hi <= lo`.
    pub fn new(lo: V, hi: V, axes: [bool; 3]) -> Self {
        let mut len = [0.0; 3];
        let mut kept = [false; 3];
        for a in 0..V::DIM {
            if axes[a] {
                assert!(
                    lo[a].is_finite() && hi[a].is_finite() && hi[a] > lo[a],
                    "periodic axis {a}: need finite lo < hi, got lo {} hi {}",
                    lo[a],
                    hi[a]
                );
                len[a] = hi[a] - lo[a];
                kept[a] = true;
            }
        }
        Self { lo, hi, axes: kept, len }
    }

    /// Lower corner of the box.
    pub fn lo(&self) -> V {
        self.lo
    }

    /// Upper corner of the box.
    pub fn hi(&self) -> V {
        self.hi
    }

    /// Which axes are periodic (false from `V::DIM` on).
    pub fn axes(&self) -> [bool; 3] {
        self.axes
    }

    /// Box length `hi[a] - lo[a]` along periodic axis `a`; infinite on an
    /// axis that is not periodic.
    pub fn length(&self, a: usize) -> f64 {
        if a < 3 && self.axes[a] { self.len[a] } else { f64::INFINITY }
    }

    /// `x` brought into the box along every periodic axis (other components
    /// unchanged). A component already inside `[lo, hi)` is returned bit for
    /// bit; a non-finite one becomes NaN.
    #[inline]
    pub fn wrap(&self, mut x: V) -> V {
        for a in 0..V::DIM {
            if self.axes[a] && !(x[a] >= self.lo[a] && x[a] < self.hi[a]) {
                let t = (x[a] - self.lo[a]).rem_euclid(self.len[a]);
                // rem_euclid may round up to the length itself.
                x[a] = self.lo[a] + if t >= self.len[a] { 0.0 } else { t };
            }
        }
        x
    }

    /// The minimum-image separation `xi - xj`: along a periodic axis the
    /// component is brought into `[-L/2, L/2]` (L the box length).
    #[inline]
    pub fn delta(&self, xi: V, xj: V) -> V {
        let mut d = xi - xj;
        for a in 0..V::DIM {
            // Most pairs are within half a period already: skip the (libm)
            // rounding. Negated so that NaN takes the rounding path too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if self.axes[a] && !(d[a].abs() < 0.5 * self.len[a]) {
                d[a] -= self.len[a] * (d[a] / self.len[a]).round();
            }
        }
        d
    }

    /// Call `f(x + s)` for every image shift `s` (a sum of box lengths along
    /// periodic axes, the zero shift first) whose ball of radius `r` around
    /// `x + s` reaches into the box; `x` should lie in the closed box. Every
    /// point `p` of the closed box within minimum-image distance `r` of `x`
    /// is within plain distance `r` of one of these images.
    #[inline]
    pub(crate) fn for_each_image(&self, x: V, r: f64, mut f: impl FnMut(V)) {
        // up[a] / down[a]: the images x + L and x - L along axis a are needed.
        let (mut up, mut down) = ([false; 3], [false; 3]);
        let mut any = false;
        // Inflated so that rounding never drops an image a distance test passes.
        let r = r * (1.0 + 1e-12);
        for a in 0..V::DIM {
            if self.axes[a] {
                up[a] = x[a] - r <= self.lo[a];
                down[a] = x[a] + r >= self.hi[a];
                any |= up[a] | down[a];
            }
        }
        f(x);
        if !any {
            return;
        }
        // Shift index per axis: 0 none, 1 +L, 2 -L; the all-zero one is done.
        let n: [usize; 3] = std::array::from_fn(|a| 1 + usize::from(up[a]) + usize::from(down[a]));
        for k0 in 0..n[0] {
            for k1 in 0..n[1] {
                for k2 in 0..n[2] {
                    if k0 + k1 + k2 == 0 {
                        continue;
                    }
                    let mut y = x;
                    for (a, k) in [k0, k1, k2].into_iter().enumerate().take(V::DIM) {
                        y[a] += match (k, up[a]) {
                            (0, _) => 0.0,
                            (1, true) => self.len[a],
                            _ => -self.len[a],
                        };
                    }
                    f(y);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::{DVec2, DVec3};

    #[test]
    fn wrap_and_delta() {
        let p = Periodic::new(DVec2::new(-1.0, 0.0), DVec2::new(3.0, 2.0), [true, false, true]);
        assert_eq!(p.axes(), [true, false, false]);
        assert_eq!(p.wrap(DVec2::new(3.5, 7.0)), DVec2::new(-0.5, 7.0));
        assert_eq!(p.wrap(DVec2::new(-9.0, -7.0)), DVec2::new(-1.0, -7.0));
        assert_eq!(p.wrap(DVec2::new(0.3, 1.0)), DVec2::new(0.3, 1.0), "inside: unchanged");
        assert!(p.wrap(DVec2::new(f64::INFINITY, 0.0)).x.is_nan());
        // Just below lo: rem_euclid rounds to the length, the point goes to lo.
        let w = p.wrap(DVec2::new(-1.0 - 1e-17, 0.0)).x;
        assert!((-1.0..3.0).contains(&w));
        assert_eq!(p.delta(DVec2::new(2.9, 0.0), DVec2::new(-0.9, 1.5)), DVec2::new(2.9 - (-0.9) - 4.0, -1.5));
        assert_eq!(p.length(0), 4.0);
        assert_eq!(p.length(1), f64::INFINITY);
    }

    #[test]
    fn images_near_a_corner() {
        let p = Periodic::new(DVec3::ZERO, DVec3::splat(10.0), [true, true, false]);
        let mut seen = Vec::new();
        p.for_each_image(DVec3::new(0.5, 9.75, 0.0), 1.0, |y| seen.push(y));
        assert_eq!(
            seen,
            vec![
                DVec3::new(0.5, 9.75, 0.0),
                DVec3::new(0.5, -0.25, 0.0),
                DVec3::new(10.5, 9.75, 0.0),
                DVec3::new(10.5, -0.25, 0.0)
            ]
        );
        let mut n = 0;
        p.for_each_image(DVec3::new(5.0, 5.0, -100.0), 1.0, |_| n += 1);
        assert_eq!(n, 1);
    }

    #[test]
    #[should_panic(expected = "periodic axis 1")]
    fn empty_box_panics() {
        Periodic::new(DVec2::ZERO, DVec2::new(1.0, 0.0), [false, true, false]);
    }
}

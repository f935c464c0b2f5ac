//! The target size field h(x): the smoothing length a particle at x should have.

use serde::{Deserialize, Serialize};

use crate::domain::SurfaceSpec;
use crate::error::{FillError, positive, vector};
use crate::geom::{FaceGrid, FillDim};

/// Target smoothing length h(x) (case-file form). The particle spacing is
/// dx = h / `h_factor` of the [`crate::FillSpec`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SizeSpec {
    /// The same h everywhere.
    Constant(f64),
    /// h goes linearly from `from` to `to` along the unit vector of `direction`,
    /// over `length` starting at `origin`; constant beyond both ends.
    Ramp {
        /// h at and before `origin`.
        from: f64,
        /// h at and beyond `origin + length * direction`.
        to: f64,
        /// Start of the ramp.
        origin: Vec<f64>,
        /// Direction of the ramp (normalised here).
        direction: Vec<f64>,
        /// Length of the ramp.
        length: f64,
    },
    /// h grows with the distance d from a surface (segments in 2D, triangles or
    /// quads in 3D; need not be closed): each layer of particles is `growth`
    /// times the size of the one before, i.e. dh/dd = (growth - 1) h_factor,
    /// h(d) = min(h_surface + (growth - 1) h_factor max(d - band, 0), h_max):
    /// a zone of uniform h_surface `band` thick around the surface, then the growth.
    Distance {
        /// The surface.
        surface: SurfaceSpec,
        /// h on the surface.
        h_surface: f64,
        /// Size ratio of successive layers (>= 1).
        growth: f64,
        /// Largest h.
        h_max: f64,
        /// Distance from the surface within which h stays h_surface (default 0).
        #[serde(default)]
        band: f64,
    },
}

/// A size field ready for evaluation.
#[derive(Clone, Debug)]
pub(crate) enum Size<V: FillDim> {
    Constant(f64),
    Ramp { from: f64, to: f64, origin: V, dir: V, length: f64 },
    Distance { h0: f64, slope: f64, h_max: f64, band: f64, reach: f64, grid: Box<FaceGrid<V>> },
}

impl<V: FillDim> Size<V> {
    /// Check and prepare `spec`; `h_factor` = h / dx.
    pub(crate) fn new(spec: &SizeSpec, h_factor: f64) -> Result<Self, FillError> {
        Ok(match spec {
            SizeSpec::Constant(h) => Size::Constant(positive("size.Constant", *h)?),
            SizeSpec::Ramp { from, to, origin, direction, length } => {
                let dir = vector::<V>("size.direction", direction)?;
                if dir.norm() == 0.0 {
                    return Err(FillError::invalid("size.direction", format!("{direction:?}"), "must not be zero"));
                }
                Size::Ramp {
                    from: positive("size.from", *from)?,
                    to: positive("size.to", *to)?,
                    origin: vector::<V>("size.origin", origin)?,
                    dir: dir / dir.norm(),
                    length: positive("size.length", *length)?,
                }
            }
            SizeSpec::Distance { surface, h_surface, growth, h_max, band } => {
                let h0 = positive("size.h_surface", *h_surface)?;
                let h_max = positive("size.h_max", *h_max)?;
                if h_max < h0 {
                    return Err(FillError::invalid("size.h_max", h_max, format!("must be >= h_surface = {h0}")));
                }
                if !(*growth >= 1.0 && growth.is_finite()) {
                    return Err(FillError::invalid("size.growth", growth, "must be >= 1 and finite"));
                }
                if !(*band >= 0.0 && band.is_finite()) {
                    return Err(FillError::invalid("size.band", band, "must be >= 0 and finite"));
                }
                let slope = (growth - 1.0) * h_factor;
                // Beyond `reach` from the surface h is h_max.
                let reach = if slope > 0.0 { band + (h_max - h0) / slope } else { 0.0 };
                let faces = surface.build::<V>("size.surface")?;
                let grid = Box::new(FaceGrid::new(faces, reach));
                Size::Distance { h0, slope, h_max, band: *band, reach, grid }
            }
        })
    }

    /// Smallest and largest h the field can take.
    pub(crate) fn bounds(&self) -> (f64, f64) {
        match self {
            Size::Constant(h) => (*h, *h),
            Size::Ramp { from, to, .. } => (from.min(*to), from.max(*to)),
            Size::Distance { h0, h_max, slope, .. } => (*h0, if *slope > 0.0 { *h_max } else { *h0 }),
        }
    }

    /// h(x).
    #[inline]
    pub(crate) fn eval(&self, x: V) -> f64 {
        match self {
            Size::Constant(h) => *h,
            Size::Ramp { from, to, origin, dir, length } => {
                let t = ((x - *origin).dot(*dir) / length).clamp(0.0, 1.0);
                from + (to - from) * t
            }
            Size::Distance { h0, slope, h_max, band, reach, grid } => {
                if *slope == 0.0 {
                    return *h0;
                }
                let d = grid.nearest(x, *reach).map_or(*reach, |(d, _)| d);
                (h0 + slope * (d - band).max(0.0)).min(*h_max)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    #[test]
    fn ramp_and_distance_fields() {
        let spec =
            SizeSpec::Ramp { from: 1.0, to: 4.0, origin: vec![0.0, 0.0], direction: vec![2.0, 0.0], length: 3.0 };
        let s = Size::<DVec2>::new(&spec, 1.3).unwrap();
        assert_eq!(s.eval(DVec2::new(-1.0, 5.0)), 1.0);
        assert!((s.eval(DVec2::new(1.5, 0.0)) - 2.5).abs() < 1e-14);
        assert_eq!(s.eval(DVec2::new(9.0, 0.0)), 4.0);
        let surface = SurfaceSpec { nodes: vec![vec![0.0, 0.0], vec![1.0, 0.0]], faces: vec![vec![0, 1]] };
        let spec =
            SizeSpec::Distance { surface: surface.clone(), h_surface: 0.01, growth: 1.1, h_max: 0.05, band: 0.0 };
        let s = Size::<DVec2>::new(&spec, 1.25).unwrap();
        assert!((s.eval(DVec2::new(0.5, 0.1)) - (0.01 + 0.1 * 1.25 * 0.1)).abs() < 1e-14);
        assert_eq!(s.eval(DVec2::new(0.5, 5.0)), 0.05);
        assert_eq!(s.bounds(), (0.01, 0.05));
        // a uniform band 0.2 thick, then the same growth
        let spec = SizeSpec::Distance { surface, h_surface: 0.01, growth: 1.1, h_max: 0.05, band: 0.2 };
        let s = Size::<DVec2>::new(&spec, 1.25).unwrap();
        assert_eq!(s.eval(DVec2::new(0.5, -0.15)), 0.01);
        assert!((s.eval(DVec2::new(0.5, 0.3)) - (0.01 + 0.1 * 1.25 * 0.1)).abs() < 1e-14);
        assert_eq!(s.eval(DVec2::new(0.5, 0.2 + 0.04 / 0.125 + 0.01)), 0.05);
    }

    #[test]
    fn errors_name_the_field_and_value() {
        let e = Size::<DVec2>::new(&SizeSpec::Constant(-0.1), 1.3).unwrap_err().to_string();
        assert_eq!(e, "size.Constant = -0.1: must be positive and finite");
        let surface = SurfaceSpec { nodes: vec![vec![0.0, 0.0], vec![1.0, 0.0]], faces: vec![vec![0, 1]] };
        let spec =
            SizeSpec::Distance { surface: surface.clone(), h_surface: 0.01, growth: 0.9, h_max: 0.05, band: 0.0 };
        let e = Size::<DVec2>::new(&spec, 1.3).unwrap_err().to_string();
        assert!(e.starts_with("size.growth = 0.9"), "{e}");
        let spec = SizeSpec::Distance { surface, h_surface: 0.01, growth: 1.1, h_max: 0.05, band: -1.0 };
        let e = Size::<DVec2>::new(&spec, 1.3).unwrap_err().to_string();
        assert!(e.starts_with("size.band = -1"), "{e}");
    }
}

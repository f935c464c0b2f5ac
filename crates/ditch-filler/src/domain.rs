//! The region to fill: a box or a closed surface of flat faces, its inside
//! test and volume, the wall limiter of the particle displacements, and the
//! periodic axes of a box (whose two faces are no walls: what leaves by one
//! comes in by the other).

use ditch_math::{Aabb, Face};
use serde::{Deserialize, Serialize};

use crate::error::{FillError, vector};
use crate::geom::{FaceGrid, FillDim};

/// A surface of flat faces as a case file gives it: node coordinates and, per
/// face, its node indices (2 per segment in 2D; 3 per triangle or 4 per
/// quadrilateral in 3D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Node coordinates, `DIM` each.
    pub nodes: Vec<Vec<f64>>,
    /// Node indices of each face.
    pub faces: Vec<Vec<usize>>,
}

impl SurfaceSpec {
    /// The faces, checked; `field` names the surface in errors.
    pub(crate) fn build<V: FillDim>(&self, field: &str) -> Result<Vec<V::Face>, FillError> {
        let nodes: Vec<V> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(k, c)| vector::<V>(&format!("{field}.nodes[{k}]"), c))
            .collect::<Result<_, _>>()?;
        if self.faces.is_empty() {
            return Err(FillError::invalid(format!("{field}.faces"), "[]", "needs at least one face"));
        }
        let mut out = Vec::with_capacity(self.faces.len());
        for (k, ids) in self.faces.iter().enumerate() {
            let f = format!("{field}.faces[{k}]");
            if !V::FACE_NODES.contains(&ids.len()) {
                return Err(FillError::invalid(
                    f,
                    format!("{ids:?}"),
                    format!("a face has {:?} nodes in {}D", V::FACE_NODES, V::DIM),
                ));
            }
            if let Some(&i) = ids.iter().find(|&&i| i >= nodes.len()) {
                return Err(FillError::invalid(f, i, format!("node index beyond the {} nodes", nodes.len())));
            }
            for face in V::faces_of(&nodes, ids) {
                if face.measure().is_nan() || face.measure() <= 0.0 {
                    return Err(FillError::invalid(f, format!("{ids:?}"), "degenerate face (zero size)"));
                }
                out.push(face);
            }
        }
        Ok(out)
    }

    /// Check that every edge (3D) or node (2D) is shared by exactly two faces.
    fn check_closed(&self, field: &str, dim: usize) -> Result<(), FillError> {
        let mut edges: Vec<(usize, usize)> = Vec::new();
        for ids in &self.faces {
            if dim == 2 {
                edges.push((ids[0], ids[0]));
                edges.push((ids[1], ids[1]));
            } else {
                for k in 0..ids.len() {
                    let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
                    edges.push((a.min(b), a.max(b)));
                }
            }
        }
        edges.sort_unstable();
        let mut k = 0;
        while k < edges.len() {
            let mut m = k;
            while m < edges.len() && edges[m] == edges[k] {
                m += 1;
            }
            if m - k != 2 {
                let what = if dim == 2 { format!("node {}", edges[k].0) } else { format!("edge {:?}", edges[k]) };
                return Err(FillError::OpenSurface {
                    field: field.into(),
                    detail: format!("{what} is shared by {} faces, not 2", m - k),
                });
            }
            k = m;
        }
        Ok(())
    }
}

/// The region to fill (case-file form).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DomainSpec {
    /// The axis-aligned box `[min, max]`.
    Box {
        /// Lower corner.
        min: Vec<f64>,
        /// Upper corner.
        max: Vec<f64>,
    },
    /// The inside of a closed surface (a closed polygon in 2D, a closed
    /// triangle/quad mesh in 3D), e.g. the FE mesh of a tank.
    Surface(SurfaceSpec),
}

/// What bounds the region.
#[derive(Clone, Debug)]
enum Shape<V> {
    Box(Aabb<V>),
    Surface,
}

/// A region ready for filling: faces of its boundary (the walls), their
/// planes, the inside test and the volume.
#[derive(Clone, Debug)]
pub(crate) struct Domain<V: FillDim> {
    shape: Shape<V>,
    walls: FaceGrid<V>,
    /// The same faces on a finer grid for the short queries of the limiter.
    near: FaceGrid<V>,
    /// Per face: a point and the unit normal of its plane.
    planes: Vec<(V, V)>,
    volume: f64,
    bbox: Aabb<V>,
    /// Per axis, whether it is periodic (a box's faces across it are no walls).
    periodic: [bool; 3],
}

impl<V: FillDim> Domain<V> {
    /// The region of `spec`, periodic along the axes `periodic` (a box only); `reach` is
    /// the largest distance from a wall that ghost generation will query, `near` the
    /// largest the limiter will.
    pub(crate) fn new(spec: &DomainSpec, periodic: &[usize], reach: f64, near: f64) -> Result<Self, FillError> {
        let (shape, faces) = match spec {
            DomainSpec::Box { min, max } => {
                let (lo, hi) = (vector::<V>("domain.min", min)?, vector::<V>("domain.max", max)?);
                for a in 0..V::DIM {
                    if hi[a] <= lo[a] {
                        return Err(FillError::invalid(
                            format!("domain.max[{a}]"),
                            hi[a],
                            format!("must exceed domain.min[{a}] = {}", lo[a]),
                        ));
                    }
                }
                (Shape::Box(Aabb::new(lo, hi)), V::box_faces(lo, hi))
            }
            DomainSpec::Surface(s) => {
                let faces = s.build::<V>("domain")?;
                s.check_closed("domain", V::DIM)?;
                (Shape::Surface, faces)
            }
        };
        let volume = faces.iter().map(V::cone_volume).sum::<f64>().abs();
        let bbox = Aabb::from_points(faces.iter().flat_map(|f| (0..<V::Face as Face<V>>::NV).map(|k| f.vertex(k))))
            .expect("at least one face");
        if volume.is_nan() || volume <= 0.0 {
            return Err(FillError::invalid("domain", volume, "encloses no volume"));
        }
        let periodic = periodic_axes(spec, periodic, V::DIM)?;
        // The faces across a periodic axis close the volume above but are no walls.
        let faces: Vec<V::Face> =
            faces.into_iter().filter(|f| (0..V::DIM).all(|a| !periodic[a] || f.normal()[a].abs() < 0.5)).collect();
        let planes = faces.iter().map(|f| (f.vertex(0), f.normal())).collect();
        let near = FaceGrid::new(faces.clone(), near.min(reach));
        Ok(Self { shape, walls: FaceGrid::new(faces, reach), near, planes, volume, bbox, periodic })
    }

    /// The period along `axis`, if it is periodic.
    #[inline]
    pub(crate) fn period(&self, axis: usize) -> Option<f64> {
        self.periodic[axis].then(|| self.bbox.max[axis] - self.bbox.min[axis])
    }

    /// `x` brought into the box along the periodic axes.
    #[inline]
    pub(crate) fn wrap(&self, x: V) -> V {
        let mut y = x;
        for a in 0..V::DIM {
            if let Some(l) = self.period(a) {
                let lo = self.bbox.min[a];
                y[a] = lo + (y[a] - lo).rem_euclid(l);
            }
        }
        y
    }

    /// Enclosed volume (area in 2D).
    pub(crate) fn volume(&self) -> f64 {
        self.volume
    }

    /// Bounding box.
    pub(crate) fn bbox(&self) -> Aabb<V> {
        self.bbox
    }

    /// The wall faces on their bucket grid.
    pub(crate) fn walls(&self) -> &FaceGrid<V> {
        &self.walls
    }

    /// The plane (point, unit normal) of face `k`.
    #[inline]
    pub(crate) fn plane(&self, k: usize) -> (V, V) {
        self.planes[k]
    }

    /// True when `x` is strictly inside (on the low face of a periodic axis too): analytic for a box, the generalised
    /// winding number (|w| > 1/2) for a surface, which costs one term per face.
    pub(crate) fn inside(&self, x: V) -> bool {
        match &self.shape {
            // Half open along a periodic axis: a wrapped particle may sit on the low face.
            Shape::Box(b) => {
                (0..V::DIM).all(|a| (x[a] > b.min[a] || self.periodic[a] && x[a] == b.min[a]) && x[a] < b.max[a])
            }
            Shape::Surface => {
                if !self.bbox.contains(x) {
                    return false;
                }
                let w: f64 = self.walls.faces().iter().map(|f| V::winding(x, f)).sum();
                w.abs() > 0.5
            }
        }
    }

    /// Distance from `x` to the nearest wall, or `r` when none is closer than `r` (<= reach).
    #[inline]
    pub(crate) fn wall_distance(&self, x: V, r: f64) -> f64 {
        self.walls.nearest(x, r).map_or(r, |(d, _)| d)
    }

    /// Limit the move `x -> y` of a particle inside the region so that `y`
    /// keeps at least `gap` from every wall: within the search distance
    /// `gap + |y - x|` of a wall, the component of `y` along the wall's normal
    /// (the direction from the nearest wall point to `x`) is raised to `gap`
    /// (Groenenboom & Siemann 2015, section 3.3: displacements "limited to yield
    /// positions that are not closer to the boundary than a given search distance").
    #[inline]
    pub(crate) fn limit(&self, x: V, y: V, gap: f64) -> V {
        let reach = gap + (y - x).norm();
        debug_assert!(reach <= self.near.reach());
        let mut y = y;
        // Twice, so that a push off one wall of a corner is checked against the other.
        for _ in 0..2 {
            let mut moved = false;
            self.near.for_each_candidate(x, |_, face| {
                let (c, _) = face.closest(x);
                let d = x - c;
                let dn = d.norm();
                if dn >= reach || dn == 0.0 {
                    return;
                }
                let n = d / dn;
                let s = (y - c).dot(n);
                if s < gap {
                    y += n * (gap - s);
                    moved = true;
                }
            });
            if !moved {
                break;
            }
        }
        y
    }
}

/// The periodic axes as flags, checked: in range, each once, of a box only.
fn periodic_axes(spec: &DomainSpec, axes: &[usize], dim: usize) -> Result<[bool; 3], FillError> {
    let mut on = [false; 3];
    for (k, &a) in axes.iter().enumerate() {
        let field = format!("periodic[{k}]");
        if a >= dim {
            return Err(FillError::invalid(field, a, format!("an axis of {dim}D is 0..{}", dim - 1)));
        }
        if on[a] {
            return Err(FillError::invalid(field, a, "the axis is given twice"));
        }
        if matches!(spec, DomainSpec::Surface(_)) {
            return Err(FillError::invalid(field, a, "only a Box domain can be periodic"));
        }
        on[a] = true;
    }
    if (0..dim).all(|a| on[a]) {
        return Err(FillError::invalid("periodic", format!("{axes:?}"), "at least one axis must have walls"));
    }
    Ok(on)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    fn polygon(n: usize, r: f64) -> SurfaceSpec {
        SurfaceSpec {
            nodes: (0..n)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / n as f64;
                    vec![r * t.cos(), r * t.sin()]
                })
                .collect(),
            faces: (0..n).map(|k| vec![k, (k + 1) % n]).collect(),
        }
    }

    #[test]
    fn polygon_volume_and_inside() {
        let d = Domain::<DVec2>::new(&DomainSpec::Surface(polygon(64, 1.0)), &[], 0.1, 0.1).unwrap();
        let exact = 0.5 * 64.0 * (std::f64::consts::TAU / 64.0).sin();
        assert!((d.volume() - exact).abs() < 1e-12);
        assert!(d.inside(DVec2::new(0.5, 0.5)));
        assert!(!d.inside(DVec2::new(0.8, 0.8)));
    }

    #[test]
    fn open_polygon_is_refused_naming_the_node() {
        let mut s = polygon(8, 1.0);
        s.faces.pop();
        let e = Domain::<DVec2>::new(&DomainSpec::Surface(s), &[], 0.1, 0.1).unwrap_err();
        assert!(matches!(e, FillError::OpenSurface { .. }), "{e}");
        assert!(e.to_string().contains("node 0"), "{e}");
    }

    #[test]
    fn limiter_keeps_the_gap_in_a_corner() {
        let spec = DomainSpec::Box { min: vec![0.0, 0.0], max: vec![1.0, 1.0] };
        let d = Domain::<DVec2>::new(&spec, &[], 0.2, 0.2).unwrap();
        let y = d.limit(DVec2::new(0.1, 0.1), DVec2::new(-0.05, 0.02), 0.05);
        assert!((y - DVec2::new(0.05, 0.05)).length() < 1e-12, "{y:?}");
        // Far from walls nothing changes.
        let z = DVec2::new(0.52, 0.48);
        assert_eq!(d.limit(DVec2::new(0.5, 0.5), z, 0.05), z);
    }

    #[test]
    fn bad_box_names_the_field() {
        let spec = DomainSpec::Box { min: vec![0.0, 0.0], max: vec![1.0, -1.0] };
        let e = Domain::<DVec2>::new(&spec, &[], 0.2, 0.2).unwrap_err().to_string();
        assert!(e.starts_with("domain.max[1] = -1"), "{e}");
        let spec = DomainSpec::Box { min: vec![0.0, 0.0, 0.0], max: vec![1.0, 1.0] };
        let e = Domain::<DVec2>::new(&spec, &[], 0.2, 0.2).unwrap_err().to_string();
        assert!(e.contains("domain.min has 3 components, expected 2"), "{e}");
    }
}

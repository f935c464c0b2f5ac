//! Dimension-specific geometry the filler needs beyond [`ditch_math::Vector`]:
//! box faces, enclosed volume, winding numbers, and a bucket grid of faces.

use ditch_math::{DVec2, DVec3, Face, Segment, Triangle, Vector};

/// What the filler needs of a 2D or 3D vector beyond [`Vector`]: implemented
/// for [`DVec2`] (faces are segments) and [`DVec3`] (faces are triangles).
pub trait FillDim: Vector {
    /// Nodes per face read from a case file: 2 (segment) in 2D; 3 or 4 in 3D
    /// (a quadrilateral is split into two triangles).
    const FACE_NODES: &'static [usize];
    /// The closed surface of the box `[min, max]`, enclosing a positive volume.
    fn box_faces(min: Self, max: Self) -> Vec<Self::Face>;
    /// The faces of one face record `ids` of a case file (one, or two for a quad).
    fn faces_of(nodes: &[Self], ids: &[usize]) -> Vec<Self::Face>;
    /// Signed volume (area in 2D) of the cone from the origin over `f`
    /// (divergence theorem: summed over a closed surface it is the enclosed volume).
    fn cone_volume(f: &Self::Face) -> f64;
    /// Signed fraction of the full angle (2 pi in 2D, 4 pi in 3D) that `f`
    /// subtends at `p`; summed over a closed surface, the winding number.
    fn winding(p: Self, f: &Self::Face) -> f64;
}

impl FillDim for DVec2 {
    const FACE_NODES: &'static [usize] = &[2];
    fn box_faces(min: Self, max: Self) -> Vec<Segment> {
        let c = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
        // Counter-clockwise in (x, z), so the enclosed area is positive (the normals point in).
        (0..4).map(|k| Segment::new(c[k], c[(k + 1) % 4])).collect()
    }
    fn faces_of(nodes: &[Self], ids: &[usize]) -> Vec<Segment> {
        vec![Segment::new(nodes[ids[0]], nodes[ids[1]])]
    }
    fn cone_volume(f: &Segment) -> f64 {
        0.5 * f.a.perp_dot(f.b)
    }
    fn winding(p: Self, f: &Segment) -> f64 {
        let (a, b) = (f.a - p, f.b - p);
        a.perp_dot(b).atan2(a.dot(b)) / std::f64::consts::TAU
    }
}

impl FillDim for DVec3 {
    const FACE_NODES: &'static [usize] = &[3, 4];
    fn box_faces(min: Self, max: Self) -> Vec<Triangle> {
        let v = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        // Quads with outward normals by the right-hand rule.
        let quads = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
        let mut out = Vec::with_capacity(12);
        for q in quads {
            out.push(Triangle::new(v(q[0]), v(q[1]), v(q[2])));
            out.push(Triangle::new(v(q[0]), v(q[2]), v(q[3])));
        }
        out
    }
    fn faces_of(nodes: &[Self], ids: &[usize]) -> Vec<Triangle> {
        let p = |k: usize| nodes[ids[k]];
        if ids.len() == 4 {
            vec![Triangle::new(p(0), p(1), p(2)), Triangle::new(p(0), p(2), p(3))]
        } else {
            vec![Triangle::new(p(0), p(1), p(2))]
        }
    }
    fn cone_volume(f: &Triangle) -> f64 {
        f.v[0].dot(f.v[1].cross(f.v[2])) / 6.0
    }
    /// Van Oosterom & Strackee (1983), IEEE Trans. Biomed. Eng. 30, eq. 8: the solid angle of a triangle.
    fn winding(p: Self, f: &Triangle) -> f64 {
        let (a, b, c) = (f.v[0] - p, f.v[1] - p, f.v[2] - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        2.0 * num.atan2(den) / (4.0 * std::f64::consts::PI)
    }
}

/// Largest number of cells of a [`FaceGrid`].
const MAX_FACE_CELLS: f64 = 262_144.0;

/// Faces bucketed on a uniform grid: each cell lists the faces that come
/// within `reach` of it, so every face within `reach` of a point is found by
/// reading one cell.
#[derive(Clone, Debug)]
pub(crate) struct FaceGrid<V: FillDim> {
    faces: Vec<V::Face>,
    reach: f64,
    origin: V,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<V: FillDim> FaceGrid<V> {
    /// A grid over `faces` answering queries up to distance `reach`.
    pub(crate) fn new(faces: Vec<V::Face>, reach: f64) -> Self {
        let reach = reach.max(0.0);
        let (mut lo, mut hi) = (V::ZERO, V::ZERO);
        for (k, f) in faces.iter().enumerate() {
            for v in 0..<V::Face as Face<V>>::NV {
                let p = f.vertex(v);
                if k == 0 && v == 0 {
                    (lo, hi) = (p, p);
                }
                lo = lo.min_c(p);
                hi = hi.max_c(p);
            }
        }
        let mut pad = V::ZERO;
        for a in 0..V::DIM {
            pad[a] = reach + 1e-9 * (1.0 + (hi[a] - lo[a]).abs());
        }
        let (lo, hi) = (lo - pad, hi + pad);
        let ext = hi - lo;
        let vol: f64 = (0..V::DIM).map(|a| ext[a]).product();
        let mut cell = reach.max((vol / MAX_FACE_CELLS).powf(1.0 / V::DIM as f64)).max(1e-300);
        let mut dims = [1usize; 3];
        loop {
            for a in 0..V::DIM {
                dims[a] = ((ext[a] / cell).ceil() as usize).max(1);
            }
            if (dims[0] * dims[1] * dims[2]) as f64 <= 2.0 * MAX_FACE_CELLS {
                break;
            }
            cell *= 1.5;
        }
        let mut g = Self { faces, reach, origin: lo, cell, dims, start: Vec::new(), items: Vec::new() };
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut count = vec![0u32; n_cells + 1];
        for pass in 0..2 {
            for k in 0..g.faces.len() {
                let (c0, c1) = g.face_cells(k);
                for i in c0[0]..=c1[0] {
                    for j in c0[1]..=c1[1] {
                        for l in c0[2]..=c1[2] {
                            let c = (i * dims[1] + j) * dims[2] + l;
                            if pass == 0 {
                                count[c + 1] += 1;
                            } else {
                                g.items[count[c] as usize] = k as u32;
                                count[c] += 1;
                            }
                        }
                    }
                }
            }
            if pass == 0 {
                for c in 0..n_cells {
                    count[c + 1] += count[c];
                }
                g.items = vec![0; count[n_cells] as usize];
                g.start = count.clone();
            }
        }
        g
    }

    /// The cell range covered by face `k` inflated by `reach`.
    fn face_cells(&self, k: usize) -> ([usize; 3], [usize; 3]) {
        let f = &self.faces[k];
        let (mut lo, mut hi) = (f.vertex(0), f.vertex(0));
        for v in 1..<V::Face as Face<V>>::NV {
            lo = lo.min_c(f.vertex(v));
            hi = hi.max_c(f.vertex(v));
        }
        let (mut c0, mut c1) = ([0usize; 3], [0usize; 3]);
        for a in 0..V::DIM {
            let i0 = ((lo[a] - self.reach - self.origin[a]) / self.cell).floor().max(0.0) as usize;
            let i1 = ((hi[a] + self.reach - self.origin[a]) / self.cell).floor().max(0.0) as usize;
            c0[a] = i0.min(self.dims[a] - 1);
            c1[a] = i1.min(self.dims[a] - 1);
        }
        (c0, c1)
    }

    /// The faces.
    pub(crate) fn faces(&self) -> &[V::Face] {
        &self.faces
    }

    /// The largest query distance.
    pub(crate) fn reach(&self) -> f64 {
        self.reach
    }

    /// Call `f(k, face)` for a superset of the faces within `reach` of `x`
    /// (in ascending face order); the caller tests the distance.
    #[inline]
    pub(crate) fn for_each_candidate(&self, x: V, mut f: impl FnMut(usize, &V::Face)) {
        let mut c = [0usize; 3];
        for a in 0..V::DIM {
            let t = (x[a] - self.origin[a]) / self.cell;
            if !(t >= 0.0 && t < self.dims[a] as f64) {
                return;
            }
            c[a] = t as usize;
        }
        let id = (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2];
        for &k in &self.items[self.start[id] as usize..self.start[id + 1] as usize] {
            f(k as usize, &self.faces[k as usize]);
        }
    }

    /// The nearest face point within `r` (at most `reach`) of `x`: (distance, point).
    #[inline]
    pub(crate) fn nearest(&self, x: V, r: f64) -> Option<(f64, V)> {
        let mut best: Option<(f64, V)> = None;
        self.for_each_candidate(x, |_, face| {
            let (c, _) = face.closest(x);
            let d = (x - c).norm();
            if d < r && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, c));
            }
        });
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_surfaces_enclose_their_volume_with_winding_one() {
        let f2 = DVec2::box_faces(DVec2::ZERO, DVec2::new(2.0, 1.0));
        let v2: f64 = f2.iter().map(DVec2::cone_volume).sum();
        assert!((v2 - 2.0).abs() < 1e-14, "{v2}");
        let w2: f64 = f2.iter().map(|f| DVec2::winding(DVec2::new(0.3, 0.2), f)).sum();
        assert!((w2 - 1.0).abs() < 1e-12);
        let w2o: f64 = f2.iter().map(|f| DVec2::winding(DVec2::new(3.0, 0.2), f)).sum();
        assert!(w2o.abs() < 1e-12);
        let f3 = DVec3::box_faces(DVec3::ZERO, DVec3::new(2.0, 1.0, 3.0));
        let v3: f64 = f3.iter().map(DVec3::cone_volume).sum();
        assert!((v3 - 6.0).abs() < 1e-13, "{v3}");
        let w3: f64 = f3.iter().map(|f| DVec3::winding(DVec3::new(0.3, 0.2, 2.9), f)).sum();
        assert!((w3 - 1.0).abs() < 1e-12, "{w3}");
        for f in &f3 {
            let c = (f.v[0] + f.v[1] + f.v[2]) / 3.0 - DVec3::new(1.0, 0.5, 1.5);
            assert!(c.dot(f.normal()) > 0.0, "outward normals");
        }
    }

    #[test]
    fn face_grid_finds_every_face_within_reach() {
        let faces = DVec3::box_faces(DVec3::ZERO, DVec3::ONE);
        let g = FaceGrid::<DVec3>::new(faces.clone(), 0.2);
        for k in 0..500 {
            let t = k as f64;
            let x = DVec3::new((t * 0.37).fract() * 1.6 - 0.3, (t * 0.61).fract() * 1.6 - 0.3, (t * 0.13).fract());
            let mut found = Vec::new();
            g.for_each_candidate(x, |i, _| found.push(i));
            for (i, f) in faces.iter().enumerate() {
                if (f.closest(x).0 - x).length() < 0.2 {
                    assert!(found.contains(&i), "{x:?} face {i}");
                }
            }
        }
    }
}

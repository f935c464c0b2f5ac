//! Case geometry as contact faces: 2D outlines (plates, wedges, polylines, boxes)
//! as segments, 3D boxes and plates as triangles, tanks as the named walls, each face
//! at most a given size.

use ditch_driver::RigidBody;
use ditch_math::{DVec2, DVec3, Vector};

use crate::case::Shape;
use crate::error::BuildError;
use crate::fe_parts::StructureGeometry;

/// What a dimension needs to turn case geometry into faces, FE parts and filled water.
pub trait Geometry: Vector + StructureGeometry + ditch_filler::FillDim {
    /// The named tank walls (see [`crate::case::tank_walls`]) as one contact body, normals
    /// toward the water inside.
    fn tank_body(min: Self, max: Self, face: f64, walls: &[&str]) -> RigidBody<Self>;
    /// A body's faces.
    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, BuildError>;
}

/// Points from `a` to `b` (inclusive) at most `face` apart.
fn subdivide(a: DVec2, b: DVec2, face: f64, out: &mut Vec<DVec2>) {
    let n = ((b - a).length() / face).ceil().max(1.0) as usize;
    out.push(a);
    for k in 1..=n {
        out.push(a + (b - a) * (k as f64 / n as f64));
    }
}

/// The corners joined by points at most `face` apart.
pub(crate) fn subdivided(corners: &[DVec2], face: f64) -> Vec<DVec2> {
    let mut pts = Vec::new();
    for w in corners.windows(2) {
        subdivide(w[0], w[1], face, &mut pts);
        pts.pop();
    }
    pts.extend(corners.last());
    pts
}

/// The corners of a 2D shape, drawn clockwise around the solid (normals out); a closed
/// outline repeats its first corner at the end.
pub(crate) fn outline(name: &str, shape: &Shape) -> Result<Vec<DVec2>, BuildError> {
    Ok(match shape {
        Shape::Plate { centre, width, thickness, .. } => {
            let c = DVec2::from_slice(centre);
            let (l, r) = (c.x - 0.5 * width, c.x + 0.5 * width);
            let (b, t) = (c.y, c.y + thickness);
            vec![DVec2::new(l, t), DVec2::new(r, t), DVec2::new(r, b), DVec2::new(l, b), DVec2::new(l, t)]
        }
        Shape::Wedge { apex, deadrise_deg, half_width, half } => {
            let a = DVec2::from_slice(apex);
            let rise = half_width * deadrise_deg.to_radians().tan();
            let right = a + DVec2::new(*half_width, rise);
            let left = a + DVec2::new(-half_width, rise);
            if *half { vec![right, a] } else { vec![right, a, left, right] }
        }
        Shape::Polyline { points, .. } => points.iter().map(|p| DVec2::from_slice(p)).collect(),
        Shape::Box { min, max } => {
            let (lo, hi) = (DVec2::from_slice(min), DVec2::from_slice(max));
            vec![DVec2::new(lo.x, hi.y), hi, DVec2::new(hi.x, lo.y), lo, DVec2::new(lo.x, hi.y)]
        }
        Shape::Triangles { .. } => return Err(BuildError::part(name, "a triangle list is a 3D shape")),
    })
}

impl Geometry for DVec2 {
    fn tank_body(min: Self, max: Self, face: f64, walls: &[&str]) -> RigidBody<Self> {
        // Left wall down, floor to the right, right wall up: normals face the water.
        let (tl, br) = (DVec2::new(min.x, max.y), DVec2::new(max.x, min.y));
        let (mut nodes, mut faces) = (Vec::new(), Vec::new());
        for (name, a, b) in [("x_min", tl, min), ("z_min", min, br), ("x_max", br, max)] {
            if walls.contains(&name) {
                let first = nodes.len() as u32;
                subdivide(a, b, face, &mut nodes);
                faces.extend((first..nodes.len() as u32 - 1).map(|k| [k, k + 1, k]));
            }
        }
        RigidBody::new("tank", nodes, faces, DVec2::ZERO)
    }

    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, BuildError> {
        Ok(RigidBody::polyline(name, &subdivided(&outline(name, shape)?, face), velocity))
    }
}

/// A rectangle `origin + s u + t v` (s, t in [0, 1]) as triangles at most `face` across,
/// normals along u x v, appended to `nodes` and `tris`.
fn quad_grid(origin: DVec3, u: DVec3, v: DVec3, face: f64, nodes: &mut Vec<DVec3>, tris: &mut Vec<[u32; 3]>) {
    let (nu, nv) = ((u.length() / face).ceil().max(1.0) as usize, (v.length() / face).ceil().max(1.0) as usize);
    let base = nodes.len() as u32;
    for j in 0..=nv {
        for i in 0..=nu {
            nodes.push(origin + u * (i as f64 / nu as f64) + v * (j as f64 / nv as f64));
        }
    }
    let id = |i: usize, j: usize| base + (j * (nu + 1) + i) as u32;
    for j in 0..nv {
        for i in 0..nu {
            tris.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
            tris.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
}

/// The named faces (`x_min` ... `z_max`) of the box `lo..hi`, normals out of it
/// (`outward`) or into it.
pub(crate) fn box_faces(lo: DVec3, hi: DVec3, face: f64, outward: bool, names: &[&str]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let d = hi - lo;
    let (ex, ey, ez) = (DVec3::X * d.x, DVec3::Y * d.y, DVec3::Z * d.z);
    // (name, origin, u, v) with u x v pointing out of the box.
    let sides = [
        ("z_min", lo, ey, ex),
        ("y_min", lo, ex, ez),
        ("y_max", lo + ey, ez, ex),
        ("x_min", lo, ez, ey),
        ("x_max", lo + ex, ey, ez),
        ("z_max", lo + ez, ex, ey),
    ];
    let (mut nodes, mut tris) = (Vec::new(), Vec::new());
    for (_, o, u, v) in sides.into_iter().filter(|s| names.contains(&s.0)) {
        let (u, v) = if outward { (u, v) } else { (v, u) };
        quad_grid(o, u, v, face, &mut nodes, &mut tris);
    }
    (nodes, tris)
}

/// A 2D outline `points` ([x, z]) extruded along y over `span`, each segment a strip of
/// triangles at most `face` across with normals u x y: in the x-z plane the 2D
/// segment's normal (to the left of a -> b), so a clockwise outline faces out.
fn extruded(points: &[Vec<f64>], span: &[f64], face: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let at = |p: &[f64]| DVec3::new(p[0], span[0], p[1]);
    let (mut nodes, mut tris) = (Vec::new(), Vec::new());
    for w in points.windows(2) {
        let (a, b) = (at(&w[0]), at(&w[1]));
        quad_grid(a, b - a, DVec3::Y * (span[1] - span[0]), face, &mut nodes, &mut tris);
    }
    (nodes, tris)
}

pub(crate) const ALL_SIDES: &[&str] = &["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];

impl Geometry for DVec3 {
    fn tank_body(min: Self, max: Self, face: f64, walls: &[&str]) -> RigidBody<Self> {
        let (nodes, tris) = box_faces(min, max, face, false, walls);
        RigidBody::triangles("tank", nodes, tris, DVec3::ZERO)
    }

    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, BuildError> {
        let (nodes, tris) = match shape {
            Shape::Plate { centre, width, thickness, depth } => {
                let c = DVec3::from_slice(centre);
                let half = DVec3::new(0.5 * width, 0.5 * depth, 0.0);
                box_faces(c - half, c + half + DVec3::Z * *thickness, face, true, ALL_SIDES)
            }
            Shape::Box { min, max } => box_faces(DVec3::from_slice(min), DVec3::from_slice(max), face, true, ALL_SIDES),
            Shape::Triangles { nodes, triangles } => {
                (nodes.iter().map(|p| DVec3::from_slice(p)).collect(), triangles.clone())
            }
            Shape::Polyline { points, span: Some(span) } => extruded(points, span, face),
            _ => return Err(BuildError::part(name, "wedges and polylines without a span are 2D shapes")),
        };
        Ok(RigidBody::triangles(name, nodes, tris, velocity))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::{Face, Triangle};

    #[test]
    fn box_faces_cover_the_box_with_normals_out_or_in() {
        let (lo, hi) = (DVec3::ZERO, DVec3::new(1.0, 0.5, 0.25));
        let centre = 0.5 * (lo + hi);
        let tank = &ALL_SIDES[..5];
        for (outward, names, area) in [(true, ALL_SIDES, 1.75), (false, tank, 1.25)] {
            let (nodes, tris) = box_faces(lo, hi, 0.1, outward, names);
            let mut total = 0.0;
            for t in &tris {
                let tri = Triangle::new(nodes[t[0] as usize], nodes[t[1] as usize], nodes[t[2] as usize]);
                let c = (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0;
                let out = (c - centre).dot(tri.normal());
                assert!(if outward { out > 0.0 } else { out < 0.0 }, "normal {:?} at {c:?}", tri.normal());
                total += tri.measure();
            }
            assert!((total - area).abs() < 1e-12, "area {total}");
        }
    }

    #[test]
    fn a_2d_box_is_drawn_clockwise() {
        let shape = Shape::Box { min: vec![0.0, 0.0], max: vec![1.0, 0.5] };
        let b = DVec2::body("b", &shape, DVec2::ZERO, 0.25).unwrap();
        for k in 0..b.surface.faces.len() {
            let f = b.surface.face(k);
            let mid = 0.5 * (f.a + f.b);
            assert!((mid - DVec2::new(0.5, 0.25)).dot(f.normal()) > 0.0);
        }
    }

    /// A 3D polyline is its 2D outline extruded: the same normals in the x-z plane, the
    /// lateral area perimeter times span.
    #[test]
    fn an_extruded_polyline_keeps_the_2d_normals() {
        let points = vec![vec![0.0, 0.0], vec![0.0, 0.1], vec![1.0, 0.1], vec![1.0, 0.0], vec![0.0, 0.0]];
        let shape = Shape::Polyline { points: points.clone(), span: Some(vec![-0.1, 0.15]) };
        let b3 = DVec3::body("b", &shape, DVec3::ZERO, 0.05).unwrap();
        let b2 = DVec2::body("b", &Shape::Polyline { points, span: None }, DVec2::ZERO, 0.05).unwrap();
        let mut area = 0.0;
        for k in 0..b3.surface.faces.len() {
            let f = b3.surface.face(k);
            let c = (f.v[0] + f.v[1] + f.v[2]) / 3.0;
            assert!(c.y > -0.1 && c.y < 0.15 && f.normal().y.abs() < 1e-12);
            // the 2D body's segment under this triangle has the same normal
            let off =
                |j: &usize| (0.5 * (b2.surface.face(*j).a + b2.surface.face(*j).b) - DVec2::new(c.x, c.z)).length();
            let near = b2.surface.face((0..b2.surface.faces.len()).min_by(|i, j| off(i).total_cmp(&off(j))).unwrap());
            let n2 = near.normal();
            assert!((f.normal() - DVec3::new(n2.x, 0.0, n2.y)).length() < 1e-12, "{:?} vs {n2:?}", f.normal());
            area += f.measure();
        }
        assert!((area - 2.2 * 0.25).abs() < 1e-12, "{area}");
    }
}

//! From a checked [`Case`] to a runnable [`Scene`].

use ditch_domain::Domain;
use ditch_driver::{Gauge, RigidBody, Scene};
use ditch_kernels::{EquationOfState, Kernel};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;
use ditch_sph::{Fluid, MirrorPlane};

use crate::case::{Case, Follow, Shape, WallKind, tank_walls};
use crate::structure::StructureGeometry;

/// What a dimension needs to turn case geometry into faces, FE parts and filled water.
pub trait Geometry: Vector + StructureGeometry + ditch_filler::FillDim {
    /// The named tank walls (see [`crate::case::tank_walls`]) as one contact body, normals
    /// toward the water inside.
    fn tank_body(min: Self, max: Self, face: f64, walls: &[&str]) -> RigidBody<Self>;
    /// A body's faces.
    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, String>;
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
pub(crate) fn outline(name: &str, shape: &Shape) -> Result<Vec<DVec2>, String> {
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
        Shape::Polyline { points } => points.iter().map(|p| DVec2::from_slice(p)).collect(),
        Shape::Box { min, max } => {
            let (lo, hi) = (DVec2::from_slice(min), DVec2::from_slice(max));
            vec![DVec2::new(lo.x, hi.y), hi, DVec2::new(hi.x, lo.y), lo, DVec2::new(lo.x, hi.y)]
        }
        Shape::Triangles { .. } => return Err(format!("`{name}`: a triangle list is a 3D shape")),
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

    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, String> {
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

pub(crate) const ALL_SIDES: &[&str] = &["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];

impl Geometry for DVec3 {
    fn tank_body(min: Self, max: Self, face: f64, walls: &[&str]) -> RigidBody<Self> {
        let (nodes, tris) = box_faces(min, max, face, false, walls);
        RigidBody::triangles("tank", nodes, tris, DVec3::ZERO)
    }

    fn body(name: &str, shape: &Shape, velocity: Self, face: f64) -> Result<RigidBody<Self>, String> {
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
            _ => return Err(format!("body `{name}`: wedges and polylines are 2D shapes")),
        };
        Ok(RigidBody::triangles(name, nodes, tris, velocity))
    }
}

/// Build the scene of a case in dimension `V` with kernel `K`.
pub fn build<V: Geometry, K: Kernel>(case: &Case) -> Result<Scene<V, K>, String> {
    let dx = case.dx;
    let h = case.h_factor * dx;
    let eos = case.water;
    let g = case.gravity;
    let mut parts = Particles::<V>::default();
    for b in &case.blocks {
        let (lo, hi) = (V::from_slice(&b.min), V::from_slice(&b.max));
        let v0 = b.velocity.as_deref().map_or(V::ZERO, V::from_slice);
        let n: Vec<usize> = (0..V::DIM).map(|a| ((hi[a] - lo[a]) / dx).round().max(1.0) as usize).collect();
        let total: usize = n.iter().product();
        for k in 0..total {
            let (mut x, mut r) = (V::ZERO, k);
            for a in 0..V::DIM {
                x[a] = lo[a] + (r % n[a]) as f64 * dx + 0.5 * dx;
                r /= n[a];
            }
            let rho = if b.hydrostatic { eos.density(eos.rho0 * g * (hi.vertical() - x.vertical())) } else { eos.rho0 };
            parts.push(x, v0, rho, rho * dx.powi(V::DIM as i32), h);
        }
    }
    for f in &case.fills {
        let filled = ditch_filler::fill::<V>(&f.spec).map_err(|e| format!("fill: {e}"))?;
        let v0 = f.velocity.as_deref().map_or(V::ZERO, V::from_slice);
        for i in 0..filled.pos.len() {
            let x = filled.pos[i];
            let rho = f.surface.map_or(eos.rho0, |s| eos.density(eos.rho0 * g * (s - x.vertical())));
            parts.push(x, v0, rho, rho * filled.volume[i], filled.h[i]);
        }
    }
    let mut planes: Vec<MirrorPlane> =
        case.symmetry.iter().map(|s| MirrorPlane { axis: s.axis, position: s.position, side: s.side }).collect();
    let face = |f: f64| if f > 0.0 { f } else { 0.5 * dx };
    let mut bodies = Vec::new();
    if let Some(t) = &case.tank {
        let (lo, hi) = (V::from_slice(&t.min), V::from_slice(&t.max));
        // Walls in tank_walls order: per axis the low side, then the high one but for the open top.
        let mut contact = Vec::new();
        for (k, &name) in tank_walls(V::DIM).iter().enumerate() {
            let (axis, high) = (k / 2, k % 2 == 1);
            match t.wall(name) {
                WallKind::Ghost if high => planes.push(MirrorPlane { axis, position: hi[axis], side: -1.0 }),
                WallKind::Ghost => planes.push(MirrorPlane { axis, position: lo[axis], side: 1.0 }),
                WallKind::Contact => contact.push(name),
            }
        }
        if !contact.is_empty() {
            bodies.push(V::tank_body(lo, hi, face(0.0), &contact));
        }
    }
    if planes.len() > 8 {
        return Err(format!("{} mirror planes: at most 8", planes.len()));
    }
    let bodies_before = bodies.len();
    for b in &case.bodies {
        let v = b.velocity.as_deref().map_or(V::ZERO, V::from_slice);
        bodies.push(V::body(&b.name, &b.shape, v, face(b.face_size))?);
    }
    let gravity = V::unit(V::DIM - 1) * -g;
    let fluid = Fluid::<V, K, _>::new(parts, eos, case.fluid.clone(), gravity, planes);
    let mut scene = Scene::new(fluid, bodies, case.contact, dx);
    scene.dt_floor = case.dt_floor;
    for st in &case.structures {
        scene.add_part(V::fe_part(st, &case.dir, face(0.0), g)?);
    }
    if let Some(d) = &case.domain {
        let domain = Domain::new(d.periodic.clone(), d.zones.clone(), &scene.fluid.parts);
        if let Some(b) = domain.periodic_box() {
            scene.fluid.set_periodic(Some(b));
        }
        scene.domain = Some(domain);
        scene.follow = match &d.follow {
            None => None,
            Some(Follow::Body(name)) => {
                let b = case.bodies.iter().position(|b| &b.name == name).expect("checked");
                Some(ditch_driver::Follow::Body(b + bodies_before))
            }
            Some(Follow::Node { part, point }) => {
                let p = case.structures.iter().position(|s| &s.name == part).expect("checked");
                let node = scene.parts[p].nearest_node(V::from_slice(point));
                Some(ditch_driver::Follow::Node { part: p, node })
            }
        };
    }
    for gs in &case.gauges {
        let body = gs.body.as_ref().and_then(|n| case.bodies.iter().position(|b| &b.name == n));
        let part = gs.body.as_ref().and_then(|n| case.structures.iter().position(|s| &s.name == n));
        let part = part.map(|p| (p, scene.parts[p].nearest_node(V::from_slice(&gs.point))));
        // Case body k is scene body k + 1 when the tank has contact walls.
        scene.gauges.push(Gauge {
            name: gs.name.clone(),
            point: V::from_slice(&gs.point),
            body: body.map(|b| b + bodies_before),
            part,
            window: gs.window,
        });
    }
    Ok(scene)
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
    fn walls_are_chosen_per_wall() {
        let text = r#"(dim: 2, dx: 0.02, t_end: 0.01,
            water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e4),
            blocks: [(min: [0.0, 0.0], max: [0.2, 0.1])],
            tank: Some((min: [0.0, 0.0], max: [0.4, 0.3], per_wall: [("z_min", Contact)])),
            gauges: [(name: "g", point: [0.1, 0.0])])"#;
        let case = Case::parse(std::path::Path::new("t.ron"), text).unwrap();
        let scene = build::<DVec2, ditch_kernels::Wendland>(&case).unwrap();
        assert_eq!(scene.fluid.planes.iter().map(|p| (p.axis, p.side)).collect::<Vec<_>>(), vec![(0, 1.0), (0, -1.0)]);
        let floor = &scene.bodies[0].surface;
        assert!((0..floor.faces.len()).all(|k| floor.face(k).normal() == DVec2::Y && floor.face(k).a.y == 0.0));
        let bad = text.replace("\"z_min\"", "\"roof\"");
        let e = Case::parse(std::path::Path::new("t.ron"), &bad).unwrap_err().to_string();
        assert!(e.contains("per_wall") && e.contains("roof"), "{e}");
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
}
